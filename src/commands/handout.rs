//! `trisect handout [SCENE] -o FILE`: exercises with an answer key, as LaTeX or Markdown —
//! the canonical cases of one triangle, or the rays a teacher gives (`--rays FILE`).

use std::path::{Path, PathBuf};

use clap::ValueEnum;

use super::Context;
use crate::error::{Error, Result};
use crate::report::CastReport;
use crate::safe::safe;
use crate::scene::bvh::Rules;
use crate::walkthrough::handout::{self, Case, Handout};

/// A handout's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum HandoutFormat {
    /// LaTeX (figures as base-LaTeX pictures).
    Latex,
    /// Markdown (figures as SVG files beside it).
    Markdown,
}

/// `trisect handout`.
#[derive(Debug, clap::Args)]
pub struct HandoutArgs {
    /// The scene (a .gltf/.glb path or @assignment; default @assignment).
    pub scene: Option<String>,
    /// The output file (.tex or .md; Markdown's figures go beside it as FILE-N.svg).
    #[arg(long, short = 'o', value_name = "FILE")]
    pub out: PathBuf,
    /// The exercises' rays, one a line (`ox oy oz dx dy dz`), each against the triangle it
    /// hits (or --triangle N); without it, the canonical cases of --triangle (default 0).
    #[arg(long, value_name = "FILE")]
    pub rays: Option<String>,
    /// The triangle (global index) the exercises are about.
    #[arg(long, value_name = "N")]
    pub triangle: Option<usize>,
    /// LaTeX or Markdown (default: from the output's extension).
    #[arg(long, value_enum)]
    pub format: Option<HandoutFormat>,
    /// The title.
    #[arg(long, default_value = "Rays and triangles: exercises")]
    pub title: String,
    /// The author.
    #[arg(long)]
    pub author: Option<String>,
    /// Write the answer key to this file instead of after the exercises.
    #[arg(long, value_name = "FILE")]
    pub answers: Option<PathBuf>,
    /// Ignore t ≥ 0, as the assignment did.
    #[arg(long)]
    pub assignment_rules: bool,
    /// Replace existing files.
    #[arg(long)]
    pub force: bool,
}

fn format_of(path: &Path, given: Option<HandoutFormat>) -> Result<HandoutFormat> {
    if let Some(f) = given {
        return Ok(f);
    }
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("tex" | "latex") => Ok(HandoutFormat::Latex),
        Some("md" | "markdown") => Ok(HandoutFormat::Markdown),
        _ => Err(Error::Usage(format!(
            "handout: {} must end in .tex or .md (or give --format)",
            safe(&path.display().to_string())
        ))),
    }
}

/// Runs `handout`.
pub fn run(args: HandoutArgs, ctx: &Context) -> Result<()> {
    let format = format_of(&args.out, args.format)?;
    let scene_name = args.scene.clone().unwrap_or_else(|| "@assignment".into());
    let rays = match &args.rays {
        Some(file) => Some(crate::batch::parse_rays(&super::read_text(file)?, file)?),
        None => None,
    };
    let (world, _) = super::open_with_progress(&scene_name, ctx)?;
    let scene = world.scene();
    if let Some(t) = args.triangle
        && t >= scene.len()
    {
        return Err(Error::Usage(format!(
            "--triangle {t}: the scene has {}",
            crate::fmt::count(scene.len(), "triangle", "triangles")
        )));
    }
    if scene.is_empty() {
        return Err(Error::Usage(format!("handout: {} has no triangles", safe(&scene_name))));
    }
    let rules = Rules { assignment: args.assignment_rules };
    let cases: Vec<Case> = match rays {
        None => {
            let index = args.triangle.unwrap_or(0);
            handout::canonical(&scene.triangle(index), index, &safe(&scene_name).to_string())
        }
        Some(rays) => rays
            .iter()
            .enumerate()
            .map(|(k, ray)| {
                let report = CastReport::new(&world, *ray, args.triangle, rules);
                let focus = report.focus.ok_or_else(|| Error::BadInput {
                    location: format!("{}:{}", safe(args.rays.as_deref().unwrap_or("")), k + 1),
                    message: "the ray hits no triangle: give --triangle N".into(),
                })?;
                Ok(Case {
                    kind: None,
                    tri: scene.triangle(focus),
                    ray: *ray,
                    source: format!("triangle {focus} of {}", safe(&scene_name)),
                })
            })
            .collect::<Result<_>>()?,
    };
    let h = Handout { title: args.title.clone(), author: args.author.clone(), cases, rules };
    let separate = args.answers.is_some();
    let write = |path: &Path, text: &str| {
        crate::fsx::write_atomic(path, text.as_bytes(), args.force)
            .map_err(|e| Error::io(safe(&path.display().to_string()), e))
    };
    let (doc, key, figures) = match format {
        HandoutFormat::Latex => {
            let (doc, key) = handout::latex(&h, separate);
            (doc, key, Vec::new())
        }
        HandoutFormat::Markdown => {
            let stem = args.out.file_stem().and_then(|s| s.to_str()).unwrap_or("handout").to_string();
            handout::markdown(&h, &stem, separate)
        }
    };
    let dir = args.out.parent().map(Path::to_path_buf).unwrap_or_default();
    for (name, svg) in &figures {
        write(&dir.join(name), svg)?;
    }
    write(&args.out, &doc)?;
    if let (Some(path), Some(key)) = (&args.answers, &key) {
        write(path, key)?;
    }
    ctx.note(format_args!(
        "wrote {}: {} exercises{}{}",
        safe(&args.out.display().to_string()),
        h.cases.len(),
        args.answers
            .as_ref()
            .map(|p| format!(", the key in {}", safe(&p.display().to_string())))
            .unwrap_or_default(),
        if figures.is_empty() { String::new() } else { format!(", {} figures beside it", figures.len()) }
    ));
    Ok(())
}
