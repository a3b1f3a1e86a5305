//! `trisect cast`: one ray (a report as text, JSON, Markdown or LaTeX) or a rays file (a
//! line per ray).

use std::time::{Duration, Instant};

use crate::batch::{self, BatchFormat};
use clap::ValueEnum;

use crate::error::{Error, Result};
use glam::DVec3;

use crate::geom::{Ray, Rules, parse_vec3};
use crate::report::CastReport;
use crate::scene::{self, World};

use super::Context;

/// `trisect cast`.
#[derive(Debug, clap::Args)]
pub struct CastArgs {
    /// The scene: a .gltf/.glb path or @assignment.
    pub scene: String,
    /// Ray origin r as X,Y,Z.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, required_unless_present = "rays", value_parser = vector)]
    pub origin: Option<DVec3>,
    /// Ray direction d as X,Y,Z (kept as given, never normalised: t is in units of d).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, required_unless_present = "rays", value_parser = vector)]
    pub dir: Option<DVec3>,
    /// Report on this triangle (global index) instead of the closest hit.
    #[arg(long, value_name = "N", conflicts_with = "rays")]
    pub triangle: Option<usize>,
    /// Ignore t ≥ 0, as the assignment did (the closest hit along the whole line counts).
    #[arg(long)]
    pub assignment_rules: bool,
    /// A rays file: one ray per line, `ox oy oz dx dy dz` ('-' reads standard input).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["origin", "dir"])]
    pub rays: Option<String>,
    /// Output format: text, json, markdown or latex for one ray; jsonl, csv or summary for
    /// --rays.
    #[arg(long, value_enum)]
    pub format: Option<CastFormat>,
    /// Threads for --rays (default: all cores).
    #[arg(long, value_name = "N", requires = "rays")]
    pub threads: Option<usize>,
}

/// Output formats of `cast`: the first four for one ray, the last three for `--rays`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CastFormat {
    /// The report as text (one ray).
    Text,
    /// One JSON object (one ray).
    Json,
    /// The walkthrough as Markdown (one ray).
    Markdown,
    /// The walkthrough as LaTeX (one ray).
    Latex,
    /// One JSON object per ray (--rays).
    Jsonl,
    /// A CSV header, then a row per ray (--rays).
    Csv,
    /// Totals and timings (--rays).
    Summary,
}

impl CastFormat {
    /// Whether this is a format of `--rays`.
    pub fn is_batch(self) -> bool {
        matches!(self, CastFormat::Jsonl | CastFormat::Csv | CastFormat::Summary)
    }
}

/// The most threads `--threads` takes.
const MAX_THREADS: usize = 256;

/// `--origin` and `--dir`: three numbers `X,Y,Z` (clap says which option and value).
fn vector(s: &str) -> std::result::Result<DVec3, String> {
    parse_vec3(s, "").map_err(|_| "expected three numbers X,Y,Z".to_string())
}

/// Runs `cast`.
pub fn run(args: CastArgs, ctx: &Context) -> Result<()> {
    let rules = Rules { assignment: args.assignment_rules };
    if let Some(rays_file) = &args.rays {
        return many(&args, rays_file, rules, ctx);
    }
    let need = |v: Option<DVec3>, what: &str| {
        v.ok_or_else(|| Error::Usage(format!("{what} is needed without --rays")))
    };
    let origin = need(args.origin, "--origin")?;
    let dir = need(args.dir, "--dir")?;
    let ray = Ray::new(origin, dir).map_err(|e| Error::Usage(format!("--origin/--dir: {e}")))?;
    let format = args.format.unwrap_or(CastFormat::Text);
    if format.is_batch() {
        return Err(Error::Usage(
            format!("--format {format:?}: for one ray use text, json, markdown or latex").to_lowercase(),
        ));
    }
    // clap's `requires = "rays"` on --threads does not refuse this (a test checks it is refused).
    if args.threads.is_some() {
        return Err(Error::Usage("--threads is for --rays: one ray is cast on one thread".into()));
    }
    let (world, _) = super::open_with_progress(&args.scene, ctx)?;
    let scene = world.scene();
    if let Some(t) = args.triangle
        && t >= scene.len()
    {
        return Err(Error::Usage(format!(
            "--triangle {t}: the scene has {} ({})",
            crate::fmt::count(scene.len(), "triangle", "triangles"),
            crate::fmt::range(scene.len(), "triangles")
        )));
    }
    let report = CastReport::new(&world, ray, args.triangle, rules);
    let text = match format {
        CastFormat::Json => {
            let mut s = crate::safe::json_pretty(&report.to_json(scene));
            s.push('\n');
            s
        }
        CastFormat::Markdown => crate::walkthrough::export::markdown(scene, &report, Default::default()),
        CastFormat::Latex => crate::walkthrough::export::latex(scene, &report, Default::default()),
        _ => report.to_text(scene),
    };
    super::print(&text)
}

/// Runs `f` in `pool` when there is one, else in rayon's global pool.
fn within<R: Send>(pool: Option<&rayon::ThreadPool>, f: impl FnOnce() -> R + Send) -> R {
    match pool {
        Some(p) => p.install(f),
        None => f(),
    }
}

fn many(args: &CastArgs, rays_file: &str, rules: Rules, ctx: &Context) -> Result<()> {
    let format = match args.format.unwrap_or(CastFormat::Jsonl) {
        CastFormat::Jsonl => BatchFormat::Jsonl,
        CastFormat::Csv => BatchFormat::Csv,
        CastFormat::Summary => BatchFormat::Summary,
        other => {
            return Err(Error::Usage(
                format!("--format {other:?}: with --rays use jsonl, csv or summary").to_lowercase(),
            ));
        }
    };
    let pool = match args.threads {
        Some(0) => return Err(Error::Usage("--threads must be at least 1".into())),
        Some(n) if n > MAX_THREADS => {
            return Err(Error::Usage(format!("--threads {n} is too large (at most {MAX_THREADS})")));
        }
        Some(n) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| Error::Usage(format!("--threads {n}: {e}")))?,
        ),
        None => None,
    };
    let pool = pool.as_ref();
    if args.scene == "-" && rays_file == "-" {
        return Err(Error::Usage("cast: the scene and --rays cannot both be stdin (-)".into()));
    }
    // A scene that is not there is said before the rays are read (stdin may never end).
    if !args.scene.starts_with('@') && args.scene != "-" {
        std::fs::metadata(&args.scene).map_err(|e| Error::load(&args.scene, format!("cannot open: {e}")))?;
    }
    let read_rays = || -> Result<(Vec<Ray>, Duration)> {
        let t0 = Instant::now();
        let rays = if rays_file == "-" {
            batch::read_rays(std::io::stdin().lock(), "stdin")?
        } else {
            let file = crate::fsx::open_regular(std::path::Path::new(rays_file)).map_err(|e| {
                Error::BadInput { location: rays_file.to_string(), message: format!("cannot read: {e}") }
            })?;
            batch::read_rays(file, rays_file)?
        };
        Ok((rays, t0.elapsed()))
    };
    let open = || -> Result<(World, scene::Timings)> { super::open_with_progress(&args.scene, ctx) };
    // The rays are read and parsed while the scene opens; a bad rays file is still the
    // error reported first. Neither waits inside the pool for the other (a pool of one
    // thread would deadlock).
    let (rays, opened) = std::thread::scope(|s| {
        let reader = s.spawn(|| within(pool, read_rays));
        let opened = within(pool, open);
        (reader.join().unwrap_or_else(|p| std::panic::resume_unwind(p)), opened)
    });
    let (rays, read) = rays?;
    let (world, t) = opened?;
    let timings = batch::Timings { read, load: t.load, build: t.build, ..Default::default() };
    within(pool, || batch::write_results(&mut super::stdout(), &world, &rays, rules, format, timings))
}
