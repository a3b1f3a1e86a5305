//! The command line (SPEC §2), and the one function `main` calls.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use clap::{Parser, Subcommand, ValueEnum};
use glam::DVec3;

use crate::batch::{self, BatchFormat, Timings};
use crate::error::{Error, Result};
use crate::generate::{self, Container, GenKind};
use crate::geom::Ray;
use crate::report::CastReport;
use crate::scene::bvh::Rules;
use crate::scene::{self, Bvh, LoadOptions, Scene};

/// trisect: aim a ray at a glTF scene and see the 3×3 system that decides the hit.
#[derive(Debug, Parser)]
#[command(name = "trisect", version, about, subcommand_precedence_over_arg = true)]
pub struct Cli {
    /// A .gltf or .glb file to open in the interactive viewer; none opens the built-in
    /// assignment scene (@assignment).
    pub scene: Option<String>,
    /// Allow buffer URIs outside the scene's folder (absolute paths, `..`, symlinks).
    #[arg(long, global = true)]
    pub allow_outside_uris: bool,
    /// Show this scene of the file instead of its default.
    #[arg(long = "scene", value_name = "N", global = true)]
    pub scene_index: Option<usize>,
    /// The most world triangles a scene may expand to (default 20,000,000). Given at all,
    /// it also lifts the bound a file's size sets on what it may expand to (instancing).
    #[arg(long, value_name = "N", global = true)]
    pub max_triangles: Option<u64>,
    #[command(subcommand)]
    pub command: Option<Command>,
}

impl Cli {
    /// Parses the process arguments. A usage error is printed as one line on stderr
    /// (`trisect: invalid value 'yaml' for '--format <FORMAT>'; possible values: …`) and
    /// exits with code 2, as SPEC §2 asks of every error; `--help` and `--version` print
    /// clap's text and exit 0.
    pub fn parse_or_exit() -> Cli {
        match Cli::try_parse() {
            Ok(cli) => cli,
            Err(e) if !e.use_stderr() => e.exit(),
            Err(e) => {
                eprintln!("trisect: {}", crate::safe::safe_line(&one_line(&e.render().to_string())));
                std::process::exit(2);
            }
        }
    }
}

/// clap's multi-line error as one line: the message, then its hints and the usage, joined
/// with "; " (the "For more information" pointer is dropped).
fn one_line(text: &str) -> String {
    let mut parts: Vec<String> = Vec::new();
    for line in text.lines().map(str::trim).filter(|l| !l.is_empty()) {
        if line.starts_with("For more information") {
            continue;
        }
        let line = line.strip_prefix("error: ").unwrap_or(line);
        let line = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')).unwrap_or(line);
        let line = match line.strip_prefix("Usage: ") {
            Some(usage) => format!("usage: {usage}"),
            None => line.to_string(),
        };
        match parts.last_mut() {
            // "the following required arguments were not provided:" lists them below.
            Some(last) if last.ends_with(':') => {
                last.push(' ');
                last.push_str(&line);
            }
            _ => parts.push(line),
        }
    }
    parts.join("; ")
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Cast one ray (--origin/--dir) or many (--rays FILE) and report the hit and its system.
    Cast(CastArgs),
    /// Describe a scene: nodes, meshes, primitives, triangle count, bounds, warnings.
    Inspect(InspectArgs),
    /// Write a generated scene (.glb, or .gltf with an embedded buffer).
    Gen(GenArgs),
    /// Run the viewer headless on a script of keys and print frames (see the README).
    Script(crate::headless::ScriptArgs),
}

/// `trisect cast`.
#[derive(Debug, clap::Args)]
pub struct CastArgs {
    /// The scene: a .gltf/.glb path or @assignment.
    pub scene: String,
    /// Ray origin r as X,Y,Z.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, required_unless_present = "rays")]
    pub origin: Option<String>,
    /// Ray direction d as X,Y,Z (kept as given, never normalised: t is in units of d).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, required_unless_present = "rays")]
    pub dir: Option<String>,
    /// Report on this triangle (global index) instead of the closest hit.
    #[arg(long, value_name = "N", conflicts_with = "rays")]
    pub triangle: Option<usize>,
    /// Ignore t ≥ 0, as the assignment did (the closest hit along the whole line counts).
    #[arg(long)]
    pub assignment_rules: bool,
    /// A rays file: one ray per line, `ox oy oz dx dy dz` ('-' reads standard input).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["origin", "dir"])]
    pub rays: Option<String>,
    /// Output format: text|json|markdown|latex for one ray; jsonl|csv|summary for --rays.
    #[arg(long, value_name = "FORMAT")]
    pub format: Option<String>,
    /// Threads for --rays (default: all cores).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
}

/// `trisect inspect`.
#[derive(Debug, clap::Args)]
pub struct InspectArgs {
    /// The scene: a .gltf/.glb path or @assignment.
    pub scene: String,
    /// Output format.
    #[arg(long, value_enum, default_value_t = InspectFormat::Text)]
    pub format: InspectFormat,
}

/// Formats of `inspect`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum InspectFormat {
    /// Human-readable text.
    Text,
    /// One JSON object.
    Json,
    /// Markdown tables.
    Markdown,
}

/// Kinds of generated scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum GenKindArg {
    /// The assignment triangle.
    Assignment,
    /// Two triangles sharing an edge.
    SharedEdge,
    /// A closed unit cube, 12 triangles.
    Cube,
    /// A closed icosphere: 20·4^s triangles (s = 8 gives 1,310,720).
    Icosphere,
    /// A heightfield grid: 2·cells² triangles.
    Terrain,
    /// Independent small triangles in the unit cube.
    Soup,
    /// A node hierarchy with shared meshes, TRS and matrix nodes, a mirror.
    Nested,
}

/// `trisect gen`.
#[derive(Debug, clap::Args)]
pub struct GenArgs {
    /// What to generate.
    #[arg(value_enum)]
    pub kind: GenKindArg,
    /// Output file: .glb, or .gltf (buffer embedded as a data: URI).
    #[arg(long, value_name = "PATH")]
    pub out: PathBuf,
    /// Icosphere subdivisions.
    #[arg(long, default_value_t = 3)]
    pub subdivisions: u32,
    /// Icosphere radius.
    #[arg(long, default_value_t = 1.0)]
    pub radius: f64,
    /// Terrain cells per side.
    #[arg(long, default_value_t = 1000)]
    pub cells: u32,
    /// Terrain extent (side length).
    #[arg(long, default_value_t = 10.0)]
    pub extent: f64,
    /// Soup triangle count.
    #[arg(long, default_value_t = 1_000_000)]
    pub count: u32,
    /// Soup triangle size.
    #[arg(long, default_value_t = 0.01)]
    pub size: f64,
    /// Seed for terrain and soup.
    #[arg(long, default_value_t = 20240601)]
    pub seed: u64,
    /// Write the buffer as a separate .bin next to a .gltf.
    #[arg(long)]
    pub separate_bin: bool,
    /// Replace the output file(s) if they exist (otherwise an existing file is an error).
    #[arg(long)]
    pub force: bool,
}

/// Parses `X,Y,Z` (spaces allowed, optional parentheses).
pub fn parse_vec3(s: &str, what: &str) -> Result<DVec3> {
    let body = s.trim().trim_start_matches(['(', '[']).trim_end_matches([')', ']']);
    let parts: Vec<&str> = body.split(',').map(str::trim).collect();
    let bad = || Error::Usage(format!("{what}: expected three numbers X,Y,Z, got '{s}'"));
    if parts.len() != 3 {
        return Err(bad());
    }
    let mut v = [0.0; 3];
    for (slot, p) in v.iter_mut().zip(&parts) {
        *slot = p.parse::<f64>().map_err(|_| bad())?;
    }
    Ok(DVec3::from_array(v))
}

/// Loads a scene.
pub fn open_scene(name: &str, opts: &LoadOptions) -> Result<Scene> {
    scene::load(name, opts)
}

/// Loads a scene and builds its BVH, showing progress on stderr when that takes longer than
/// a moment (a quarter of a second).
pub fn open_with_progress(name: &str, opts: &LoadOptions) -> Result<(Scene, Bvh)> {
    let progress = crate::progress::Progress::start(name);
    let scene = scene::load(name, opts);
    let scene = match scene {
        Ok(s) => s,
        Err(e) => {
            progress.finish();
            return Err(e);
        }
    };
    progress.stage(&format!("building the BVH over {} triangles", scene.len()));
    let mut scene = scene;
    let bvh = Bvh::build_localized(&mut scene);
    progress.finish();
    Ok((scene, bvh))
}

fn load_opts(cli: &Cli) -> LoadOptions {
    LoadOptions {
        allow_outside_uris: cli.allow_outside_uris,
        scene: cli.scene_index,
        describe: false,
        max_triangles: cli.max_triangles,
    }
}

/// Runs the command line; returns the process exit code.
pub fn run(cli: Cli) -> Result<()> {
    let opts = load_opts(&cli);
    match cli.command {
        None => crate::term::run_interactive(cli.scene.as_deref().unwrap_or("@assignment"), &opts),
        Some(Command::Cast(args)) => cast(args, &opts),
        Some(Command::Inspect(args)) => inspect(args, &opts),
        Some(Command::Gen(args)) => gen_scene(args),
        Some(Command::Script(args)) => crate::headless::run_script_command(args, &opts),
    }
}

/// The most threads `--threads` takes.
const MAX_THREADS: usize = 256;

/// Runs `f` in `pool` when there is one, else in rayon's global pool.
fn within<R: Send>(pool: Option<&rayon::ThreadPool>, f: impl FnOnce() -> R + Send) -> R {
    match pool {
        Some(p) => p.install(f),
        None => f(),
    }
}

fn stdout() -> std::io::BufWriter<std::io::StdoutLock<'static>> {
    std::io::BufWriter::with_capacity(1 << 16, std::io::stdout().lock())
}

fn cast(args: CastArgs, opts: &LoadOptions) -> Result<()> {
    let rules = Rules { assignment: args.assignment_rules };
    if let Some(rays_file) = &args.rays {
        let format = match args.format.as_deref().unwrap_or("jsonl") {
            "jsonl" => BatchFormat::Jsonl,
            "csv" => BatchFormat::Csv,
            "summary" => BatchFormat::Summary,
            other => {
                return Err(Error::Usage(format!("--format {other}: with --rays use jsonl, csv or summary")));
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
        // A scene that is not there is said before the rays are read (stdin may never end).
        if !args.scene.starts_with('@') {
            std::fs::metadata(&args.scene)
                .map_err(|e| Error::load(&args.scene, format!("cannot open: {e}")))?;
        }
        let read_rays = || -> Result<(Vec<Ray>, Duration)> {
            let t0 = Instant::now();
            let rays = if rays_file == "-" {
                batch::read_rays(std::io::stdin().lock(), "stdin")?
            } else {
                let file = std::fs::File::open(rays_file).map_err(|e| Error::BadInput {
                    location: rays_file.clone(),
                    message: format!("cannot read: {e}"),
                })?;
                batch::read_rays(file, rays_file)?
            };
            Ok((rays, t0.elapsed()))
        };
        let open = || -> Result<(Scene, Bvh, Duration, Duration)> {
            let t1 = Instant::now();
            let progress = crate::progress::Progress::start(&args.scene);
            let mut scene = open_scene(&args.scene, opts)?;
            let load = t1.elapsed();
            progress.stage(&format!("building the BVH over {} triangles", scene.len()));
            let t2 = Instant::now();
            let bvh = Bvh::build_localized(&mut scene);
            progress.finish();
            Ok((scene, bvh, load, t2.elapsed()))
        };
        // The rays are read and parsed while the scene opens (its BVH conversion runs on one
        // core); a bad rays file is still the error reported first.
        // Neither waits inside the pool for the other (a pool of one thread would deadlock).
        let (rays, opened) = std::thread::scope(|s| {
            let reader = s.spawn(|| within(pool, read_rays));
            let opened = within(pool, open);
            (reader.join().unwrap_or_else(|p| std::panic::resume_unwind(p)), opened)
        });
        let (rays, read) = rays?;
        let (scene, bvh, load, build) = opened?;
        let timings = Timings { read, load, build, ..Default::default() };
        return within(pool, || {
            batch::write_results(&mut stdout(), &scene, &bvh, &rays, rules, format, timings)
        });
    }
    let origin = parse_vec3(args.origin.as_deref().unwrap_or_default(), "--origin")?;
    let dir = parse_vec3(args.dir.as_deref().unwrap_or_default(), "--dir")?;
    let ray = Ray::new(origin, dir).map_err(|e| Error::Usage(format!("--origin/--dir: {e}")))?;
    let format = args.format.as_deref().unwrap_or("text");
    if !matches!(format, "text" | "json" | "markdown" | "latex") {
        return Err(Error::Usage(format!("--format {format}: use text, json, markdown or latex")));
    }
    let (scene, bvh) = open_with_progress(&args.scene, opts)?;
    if let Some(t) = args.triangle
        && t >= scene.len()
    {
        return Err(Error::Usage(format!(
            "--triangle {t}: the scene has {} triangles (0..{})",
            scene.len(),
            scene.len()
        )));
    }
    let report = CastReport::new(&scene, &bvh, ray, args.triangle, rules);
    let mut out = stdout();
    let text = match format {
        "json" => {
            let mut s = crate::safe::json_pretty(&report.to_json(&scene));
            s.push('\n');
            s
        }
        "markdown" => crate::walkthrough::export::markdown(&scene, &report, Default::default()),
        "latex" => crate::walkthrough::export::latex(&scene, &report, Default::default()),
        _ => report.to_text(&scene),
    };
    out.write_all(text.as_bytes()).map_err(|e| Error::io("stdout", e))?;
    out.flush().map_err(|e| Error::io("stdout", e))
}

fn inspect(args: InspectArgs, opts: &LoadOptions) -> Result<()> {
    // Describing a file needs no triangle of it: what cannot be decoded is a warning.
    let opts = LoadOptions { describe: true, ..*opts };
    let scene = open_scene(&args.scene, &opts)?;
    let text = match args.format {
        InspectFormat::Text => crate::inspect::to_text(&scene),
        InspectFormat::Json => {
            let mut s = crate::safe::json_pretty(&crate::inspect::to_json(&scene));
            s.push('\n');
            s
        }
        InspectFormat::Markdown => crate::inspect::to_markdown(&scene),
    };
    let mut out = stdout();
    out.write_all(text.as_bytes()).map_err(|e| Error::io("stdout", e))?;
    out.flush().map_err(|e| Error::io("stdout", e))
}

fn gen_scene(args: GenArgs) -> Result<()> {
    let kind = match args.kind {
        GenKindArg::Assignment => GenKind::Assignment,
        GenKindArg::SharedEdge => GenKind::SharedEdge,
        GenKindArg::Cube => GenKind::Cube,
        GenKindArg::Icosphere => GenKind::Icosphere { subdivisions: args.subdivisions, radius: args.radius },
        GenKindArg::Terrain => GenKind::Terrain { cells: args.cells, extent: args.extent, seed: args.seed },
        GenKindArg::Soup => GenKind::Soup { count: args.count, size: args.size, seed: args.seed },
        GenKindArg::Nested => GenKind::Nested,
    };
    let container = match Container::from_path(&args.out).map_err(|e| Error::Usage(e.to_string()))? {
        Container::GltfEmbedded if args.separate_bin => Container::GltfSeparate,
        c => c,
    };
    let scene = generate::generate(&kind).map_err(|e| Error::Usage(e.to_string()))?;
    let write = if args.force { generate::write } else { generate::write_new };
    let summary = write(&scene, &args.out, container).map_err(|e| match e {
        generate::GenError::Exists { .. } => Error::Usage(format!("--out: {e}")),
        e => Error::io(args.out.display(), std::io::Error::other(e.to_string())),
    })?;
    eprintln!(
        "wrote {}: {} triangles and {} vertices in its meshes (instances not counted), {} bytes",
        crate::safe::safe(&Path::new(&args.out).display().to_string()),
        summary.triangles,
        summary.vertices,
        summary.bytes
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vectors_parse_leniently_and_fail_clearly() {
        assert_eq!(parse_vec3("0,-3,2", "--origin").unwrap(), DVec3::new(0.0, -3.0, 2.0));
        assert_eq!(parse_vec3(" (4, 4, 1) ", "--dir").unwrap(), DVec3::new(4.0, 4.0, 1.0));
        let e = parse_vec3("1,2", "--dir").unwrap_err().to_string();
        assert_eq!(e, "--dir: expected three numbers X,Y,Z, got '1,2'");
        assert!(parse_vec3("1,2,x", "--dir").is_err());
    }

    #[test]
    fn usage_errors_are_one_line() {
        let e = Cli::try_parse_from(["trisect", "inspect", "x.glb", "--format", "yaml"]).unwrap_err();
        assert_eq!(
            one_line(&e.render().to_string()),
            "invalid value 'yaml' for '--format <FORMAT>'; possible values: text, json, markdown"
        );
        let e = Cli::try_parse_from(["trisect", "inspect"]).unwrap_err();
        assert_eq!(
            one_line(&e.render().to_string()),
            "the following required arguments were not provided: <SCENE>; usage: trisect inspect <SCENE>"
        );
    }

    #[test]
    fn the_cli_definition_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
