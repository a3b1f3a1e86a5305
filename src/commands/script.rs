//! `trisect script`: run a script and print its frames, record them as a snapshot, or check
//! snapshots.

use std::path::PathBuf;

use super::Context;
use crate::error::{Error, Result};
use crate::headless::snapshot::{self, Snapshot};
use crate::headless::{self, ScriptFormat, ScriptRun};
use crate::input;
use crate::render::ColorMode;
use crate::safe::safe;

/// `trisect script`.
#[derive(Debug, clap::Args)]
pub struct ScriptArgs {
    /// The scene (a .gltf/.glb path or @assignment; default @assignment). Not with --check:
    /// a snapshot names its own.
    pub scene: Option<String>,
    /// The script inline, e.g. `:ray 0,0,5 0,0,-1<Enter><dump>`.
    #[arg(long, conflicts_with = "script", allow_hyphen_values = true)]
    pub keys: Option<String>,
    /// The script in a file ('#' lines are comments; line breaks are not keys).
    #[arg(long, value_name = "FILE")]
    pub script: Option<PathBuf>,
    /// Terminal size, COLSxROWS (default 100x30).
    #[arg(long, value_name = "COLSxROWS", value_parser = input::parse_size)]
    pub size: Option<(u16, u16)>,
    /// Output: the screen as text, with ANSI colours, or the state as JSON.
    #[arg(long, value_enum)]
    pub format: Option<ScriptFormat>,
    /// Colour depth to render with (default truecolor; never taken from the environment).
    #[arg(long, value_enum)]
    pub color: Option<ColorMode>,
    /// Compare with saved snapshots (files, folders or globs): a line per snapshot and a
    /// summary on stdout; exit 1 on a difference, 2 when one cannot run. The snapshot gives
    /// the scene, size, format, colour and script: none of those may be given beside it.
    #[arg(long, value_name = "SNAPSHOT", num_args = 1.., conflicts_with = "update")]
    pub check: Vec<String>,
    /// Write the output as a snapshot file (with the scene, size and script it came from).
    #[arg(long, value_name = "SNAPSHOT")]
    pub update: Option<PathBuf>,
    /// With --update of a JSON snapshot: how far its numbers may move and still match, relative
    /// to the larger (absolute below 1), e.g. 1e-12 for the last bits a CPU may change; stated in
    /// the snapshot's header. Default: exact, or what the snapshot states when re-recorded.
    #[arg(long, value_name = "TOL", requires = "update", value_parser = snapshot::parse_tolerance)]
    pub tolerance: Option<f64>,
}

/// Runs `script`.
pub fn run(args: ScriptArgs, ctx: &Context) -> Result<()> {
    let opts = &ctx.load;
    // A script reads no config unless told to, and a snapshot none at all: it must replay
    // the same on every machine.
    let config = match &ctx.config {
        Some(_) if !args.check.is_empty() || args.update.is_some() => {
            let flag = if args.update.is_some() { "--update" } else { "--check" };
            return Err(Error::Usage(format!(
                "script: {flag} takes no --config (a snapshot replays without the user's config); drop --config"
            )));
        }
        Some(path) => crate::config::load(path)
            .map_err(|e| Error::BadInput { location: "--config".into(), message: e.to_string() })?,
        None => crate::config::Config::default(),
    };
    if !args.check.is_empty() {
        // The snapshot says what to run: another source of it would be silently ignored.
        let given = [
            (args.keys.is_some(), "--keys"),
            (args.script.is_some(), "--script"),
            (args.size.is_some(), "--size"),
            (args.format.is_some(), "--format"),
            (args.color.is_some(), "--color"),
            (args.scene.is_some(), "a SCENE"),
        ];
        super::refuse_given(&given, |flag| {
            format!("--check takes its script from the snapshot; drop {flag}")
        })?;
        return check(&args, ctx);
    }
    if let Some(target) = &args.update
        && args.keys.is_none()
        && args.script.is_none()
    {
        return update_all(&args, target, ctx);
    }
    let items = match (&args.keys, &args.script) {
        (Some(k), _) => input::parse_script(k)
            .map_err(|e| Error::BadInput { location: "--keys".into(), message: e.to_string() })?,
        (None, Some(f)) if f.as_os_str() == "-" => {
            if args.scene.as_deref() == Some("-") {
                return Err(Error::Usage("script: the scene and --script cannot both be stdin (-)".into()));
            }
            let mut text = String::new();
            std::io::Read::read_to_string(&mut std::io::stdin().lock(), &mut text).map_err(|e| {
                Error::BadInput { location: "stdin".into(), message: format!("cannot read: {e}") }
            })?;
            input::parse_script(&text).map_err(|e| Error::BadInput {
                location: format!("stdin:{}:{}", e.line, e.column),
                message: e.message.clone(),
            })?
        }
        (None, Some(f)) => {
            let text = std::fs::read_to_string(f).map_err(|e| Error::BadInput {
                location: f.display().to_string(),
                message: format!("cannot read: {e}"),
            })?;
            input::parse_script(&text).map_err(|e| Error::BadInput {
                location: format!("{}:{}:{}", f.display(), e.line, e.column),
                message: e.message.clone(),
            })?
        }
        (None, None) => {
            return Err(Error::Usage(
                "script: give --keys KEYS or --script FILE (or --check SNAPSHOT)".into(),
            ));
        }
    };
    let run_spec = ScriptRun {
        scene: args.scene.clone().unwrap_or_else(|| "@assignment".into()),
        items,
        size: args.size.unwrap_or((100, 30)),
        format: args.format.unwrap_or(ScriptFormat::Text),
        color: args.color.or(config.color).unwrap_or(ColorMode::TrueColor),
    };
    refuse_tolerance(args.tolerance, run_spec.format)?;
    match &args.update {
        Some(path) => {
            let from = run_spec.scene.clone();
            let shown = crate::safe::safe(&path.display().to_string()).to_string();
            if record(run_spec, &from, path, opts, args.tolerance.unwrap_or(0.0))? {
                ctx.note(format_args!("wrote {shown}"));
            } else {
                ctx.note(format_args!("unchanged {shown} (the file is left as it was)"));
            }
            Ok(())
        }
        None => {
            use std::io::Write;
            let output = headless::run_configured(&run_spec, opts, &run_spec.scene, &config)?;
            let mut out = std::io::stdout().lock();
            out.write_all(output.as_bytes()).map_err(|e| Error::io("stdout", e))?;
            out.flush().map_err(|e| Error::io("stdout", e))
        }
    }
}

fn check(args: &ScriptArgs, ctx: &Context) -> Result<()> {
    let opts = &ctx.load;
    let files = snapshot::snapshot_files(&args.check)?;
    if files.is_empty() {
        return Err(Error::Usage("--check: no snapshot files found".into()));
    }
    let mut failed = Vec::new();
    let mut broken = 0;
    for f in &files {
        let name = safe(&f.display().to_string()).to_string();
        let result = (|| -> Result<(Snapshot, String, serde_json::Value)> {
            let snap = read_snapshot(f)?;
            let from = snapshot::snapshot_scene(&snap, f, opts.allow_outside_uris)?;
            let (actual, state) = headless::run_snapshot(&snap.run, opts, &from)?;
            Ok((snap, actual, state))
        })();
        // One line per snapshot on stdout, in order with the diffs; one that cannot run (its
        // scene moved, say) does not stop the others.
        let (snap, actual, state) = match result {
            Ok(r) => r,
            Err(e) => {
                super::print(&format!("could not run {name}: {e}\n"))?;
                failed.push(name);
                broken += 1;
                continue;
            }
        };
        if snap.matches(&actual) {
            if !ctx.quiet {
                super::print(&format!("ok      {name}\n"))?;
            }
        } else {
            super::print(&snap.report(&actual, &state, &name))?;
            super::print(&format!("DIFFERS {name}\n"))?;
            failed.push(name);
        }
    }
    if !ctx.quiet || !failed.is_empty() {
        super::print(&format!(
            "checked {}: {} ok, {} differ, {broken} could not run\n",
            crate::fmt::count(files.len(), "snapshot", "snapshots"),
            files.len() - failed.len(),
            failed.len() - broken
        ))?;
    }
    match (failed.is_empty(), broken) {
        (true, _) => Ok(()),
        (false, 0) => Err(Error::CheckFailed(format!("snapshots differ: {}", failed.join(", ")))),
        (false, _) => {
            Err(Error::CheckBroken(format!("snapshots differ or could not run: {}", failed.join(", "))))
        }
    }
}

/// Reads and parses the snapshot file `f`.
fn read_snapshot(f: &std::path::Path) -> Result<Snapshot> {
    let name = f.display().to_string();
    let mut text = String::new();
    use std::io::Read as _;
    crate::fsx::open_regular(f)
        .and_then(|mut file| file.read_to_string(&mut text))
        .map_err(|e| Error::io(&name, e))?;
    // A checkout that turned line ends into CRLF (Windows) holds the same snapshot.
    if text.contains("\r\n") {
        text = text.replace("\r\n", "\n");
    }
    Snapshot::parse(&text, &name)
}

/// Runs `run` on the scene loaded from `from` and writes it as a (v2) snapshot at `path`,
/// unless that file already holds exactly it; returns whether it wrote. The frames name the
/// scene as the snapshot does: relative to the snapshot's folder.
fn record(
    run: ScriptRun,
    from: &str,
    path: &std::path::Path,
    load: &crate::scene::LoadOptions,
    tolerance: f64,
) -> Result<bool> {
    let run = ScriptRun { scene: snapshot::scene_beside(from, path)?, ..run };
    let (output, state) = headless::run_snapshot(&run, load, from)?;
    // A JSON snapshot's state is its own last dump; the others keep it in the header.
    let state = (!run.format.is_json()).then_some(state);
    write_if_changed(path, &Snapshot { run, output, scene_beside: true, tolerance, state }.to_text())
}

/// A tolerance is for numbers: only JSON snapshots take one.
fn refuse_tolerance(tolerance: Option<f64>, format: ScriptFormat) -> Result<()> {
    match tolerance {
        Some(t) if t > 0.0 && !format.is_json() => Err(Error::Usage(format!(
            "--tolerance is for json and jsonl snapshots (their numbers); a {format} snapshot matches exactly"
        ))),
        _ => Ok(()),
    }
}

/// Writes `text` to `path` atomically unless the file already holds exactly it (then the
/// file, and its modification time, are left alone); returns whether it wrote.
fn write_if_changed(path: &std::path::Path, text: &str) -> Result<bool> {
    // Only a regular file is read (a FIFO would block), and no more of it than could match.
    if crate::fsx::read_head(path, text.len() + 1).is_some_and(|old| old == text.as_bytes()) {
        return Ok(false);
    }
    crate::fsx::write_atomic(path, text.as_bytes(), true).map_err(|e| Error::io(path.display(), e))?;
    Ok(true)
}

/// `--update SNAPSHOTS` without a script: every snapshot re-recorded from its own header (the
/// accept step after an intended change); one that did not change is left untouched.
fn update_all(args: &ScriptArgs, target: &std::path::Path, ctx: &Context) -> Result<()> {
    let given = [
        (args.size.is_some(), "--size"),
        (args.format.is_some(), "--format"),
        (args.color.is_some(), "--color"),
        (args.scene.is_some(), "a SCENE"),
    ];
    super::refuse_given(&given, |flag| {
        format!(
            "--update without --keys or --script re-records snapshots from their own headers; drop {flag}"
        )
    })?;
    let files = snapshot::snapshot_files(&[target.display().to_string()])?;
    if files.is_empty() {
        return Err(Error::Usage(format!(
            "--update {}: no snapshot files found (give --keys or --script to record a new one)",
            safe(&target.display().to_string())
        )));
    }
    let (mut updated, mut broken) = (Vec::new(), Vec::new());
    for f in &files {
        let name = safe(&f.display().to_string()).to_string();
        let result = (|| -> Result<bool> {
            let snap = read_snapshot(f)?;
            let from = snapshot::snapshot_scene(&snap, f, ctx.load.allow_outside_uris)?;
            // A v1 snapshot (scene relative to where it was made) is rewritten as v2.
            let tolerance = args.tolerance.unwrap_or(snap.tolerance);
            refuse_tolerance(Some(tolerance), snap.run.format)?;
            record(snap.run, &from, f, &ctx.load, tolerance)
        })();
        match result {
            Ok(true) => {
                super::print(&format!("updated   {name}\n"))?;
                updated.push(name);
            }
            Ok(false) => {
                if !ctx.quiet {
                    super::print(&format!("unchanged {name}\n"))?;
                }
            }
            Err(e) => {
                super::print(&format!("could not run {name}: {e}\n"))?;
                broken.push(name);
            }
        }
    }
    if !ctx.quiet || !broken.is_empty() || !updated.is_empty() {
        super::print(&format!(
            "updated {} of {}: {} unchanged, {} could not run\n",
            updated.len(),
            crate::fmt::count(files.len(), "snapshot", "snapshots"),
            files.len() - updated.len() - broken.len(),
            broken.len()
        ))?;
    }
    if broken.is_empty() {
        Ok(())
    } else {
        Err(Error::CheckBroken(format!("snapshots that could not run: {}", broken.join(", "))))
    }
}
