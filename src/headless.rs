//! `trisect script`: the viewer run headless — the same loop, fed by a script, drawn into
//! ratatui's `TestBackend` — printing frames as text, ANSI or JSON, and checking them against
//! saved snapshots. Output depends only on the inputs: no clock, no environment, one float
//! formatter.

use std::path::{Path, PathBuf};

use clap::ValueEnum;
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::style::{Color, Modifier};

use crate::app::{App, AppOptions};
use crate::driver::{self, Event, EventSource};
use crate::error::{Error, Result};
use crate::input::{self, ScriptItem};
use crate::render::ColorMode;
use crate::safe::safe;
use crate::scene::LoadOptions;

/// `trisect script`.
#[derive(Debug, clap::Args)]
pub struct ScriptArgs {
    /// The scene (a .gltf/.glb path or @assignment; default @assignment, or the one a
    /// snapshot being checked names).
    pub scene: Option<String>,
    /// The script inline, e.g. ':ray 0,0,5 0,0,-1<Enter><dump>'.
    #[arg(long, conflicts_with = "script", allow_hyphen_values = true)]
    pub keys: Option<String>,
    /// The script in a file ('#' lines are comments; line breaks are not keys).
    #[arg(long, value_name = "FILE")]
    pub script: Option<PathBuf>,
    /// Terminal size, COLSxROWS (default 100x30).
    #[arg(long, value_name = "COLSxROWS")]
    pub size: Option<String>,
    /// Output: the screen as text, with ANSI colours, or the state as JSON.
    #[arg(long, value_enum)]
    pub format: Option<ScriptFormat>,
    /// Colour depth to render with (default truecolor; never taken from the environment).
    #[arg(long, value_name = "MODE")]
    pub color: Option<String>,
    /// Compare with saved snapshots (files, folders or globs) and exit 1 on a difference.
    #[arg(long, value_name = "SNAPSHOT", num_args = 1.., conflicts_with = "update")]
    pub check: Vec<String>,
    /// Write the output as a snapshot file (with the scene, size and script it came from).
    #[arg(long, value_name = "SNAPSHOT")]
    pub update: Option<PathBuf>,
}

/// Output formats of `script`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ScriptFormat {
    /// The screen as plain text.
    Text,
    /// The screen with colours as SGR escapes.
    Ansi,
    /// The state at each dump, in the shape of `cast --format json`.
    Json,
}

impl ScriptFormat {
    fn name(self) -> &'static str {
        match self {
            ScriptFormat::Text => "text",
            ScriptFormat::Ansi => "ansi",
            ScriptFormat::Json => "json",
        }
    }
}

/// Everything a run depends on.
#[derive(Debug, Clone, PartialEq)]
pub struct ScriptRun {
    /// Scene name.
    pub scene: String,
    /// The script.
    pub items: Vec<ScriptItem>,
    /// Starting size.
    pub size: (u16, u16),
    /// Output format.
    pub format: ScriptFormat,
    /// Colour depth.
    pub color: ColorMode,
}

struct ScriptEvents {
    items: std::vec::IntoIter<ScriptItem>,
}

impl ScriptEvents {
    fn convert(item: ScriptItem) -> Event {
        match item {
            ScriptItem::Key(k) => Event::Key(k),
            ScriptItem::Dump => Event::Dump,
            ScriptItem::Tick(n) => Event::Tick(n),
            ScriptItem::Resize(w, h) => Event::Resize(w, h),
        }
    }
}

impl EventSource for ScriptEvents {
    fn next(&mut self, _animating: bool) -> std::io::Result<Option<Event>> {
        Ok(self.items.next().map(Self::convert))
    }

    fn pending(&mut self) -> std::io::Result<Option<Event>> {
        // One event at a time, so that every key is drawn exactly as in a slow terminal.
        Ok(None)
    }
}

/// Runs a script and returns the output text (every dump, or the last frame).
pub fn run(run: &ScriptRun, opts: &LoadOptions) -> Result<String> {
    run_loading(run, opts, &run.scene)
}

/// [`run`] with the scene loaded from `from` while the frames and the state name it as
/// `run.scene` (a snapshot's scene path is relative to the snapshot, not to where the check
/// runs).
pub fn run_loading(run: &ScriptRun, opts: &LoadOptions, from: &str) -> Result<String> {
    let mut scene = crate::scene::load(from, opts)?;
    scene.name = run.scene.clone();
    let bvh = crate::scene::Bvh::build_localized(&mut scene);
    let assignment = run.scene == "@assignment";
    let app_opts = AppOptions { size: run.size, color: run.color, clock: false };
    let mut app = App::new(scene, bvh, assignment, app_opts);
    app.load_options = *opts;
    let mut terminal = Terminal::new(TestBackend::new(run.size.0, run.size.1))
        .map_err(|e| Error::io("terminal", std::io::Error::other(e)))?;
    let mut frames: Vec<String> = Vec::new();
    let format = run.format;
    let mut events = ScriptEvents { items: run.items.clone().into_iter() };
    let dumps = run.items.iter().filter(|i| **i == ScriptItem::Dump).count();
    driver::run(&mut terminal, &mut app, &mut events, |t, app| {
        frames.push(frame(t.backend().buffer(), app, format, frames.len() + 1))
    })
    .map_err(|e| Error::io("script", e))?;
    if dumps == 0 {
        terminal
            .draw(|f| crate::ui::draw(f, &app))
            .map_err(|e| Error::io("terminal", std::io::Error::other(e)))?;
        frames.push(frame(terminal.backend().buffer(), &app, format, 1));
    }
    Ok(join_frames(&frames, format))
}

fn join_frames(frames: &[String], format: ScriptFormat) -> String {
    if frames.len() == 1 || format == ScriptFormat::Json {
        return frames.concat();
    }
    let mut out = String::new();
    for (i, f) in frames.iter().enumerate() {
        out.push_str(&format!("--- frame {} ---\n", i + 1));
        out.push_str(f);
    }
    out
}

fn frame(buf: &Buffer, app: &App, format: ScriptFormat, n: usize) -> String {
    match format {
        ScriptFormat::Text => buffer_text(buf),
        ScriptFormat::Ansi => buffer_ansi(buf),
        ScriptFormat::Json => {
            let mut v = state_json(app);
            v["frame"] = serde_json::json!(n);
            let mut s = crate::safe::json_pretty(&v);
            s.push('\n');
            s
        }
    }
}

/// The state at a dump: `cast --format json`'s object plus the camera and the view.
pub fn state_json(app: &App) -> serde_json::Value {
    let report = app.report();
    let mut v = report.to_json(&app.scene);
    let cam = app.view_camera();
    let fov = match cam.projection {
        crate::geom::camera::Projection::Perspective { yfov } => crate::fmt::json_num(yfov.to_degrees()),
        crate::geom::camera::Projection::Orthographic { .. } => serde_json::Value::Null,
    };
    v["camera"] = serde_json::json!({
        "eye": crate::fmt::json_vec(cam.eye),
        "target": crate::fmt::json_vec(cam.target),
        "fov": fov,
        "view_along_ray": app.view_along_ray,
    });
    v["scene"] = serde_json::json!({
        "name": app.scene.name,
        "triangles": app.scene.len(),
        "index": app.scene.document.scene,
        "scenes": app.scene.document.scenes.len(),
    });
    let nav = &app.nav;
    v["nodes"] = serde_json::json!({
        "panel": nav.show,
        "selected": nav.selected,
        "hit_node": nav.hit_node,
        "hidden": (0..nav.hidden.len()).filter(|n| nav.hidden[*n]).collect::<Vec<_>>(),
        "through_hidden": nav.through_hidden.map(|h| app.scene.origin(h.triangle).node),
    });
    v["camera"]["gltf_camera"] = serde_json::json!(app.gltf_view.map(|g| g.camera));
    v["size"] = serde_json::json!([app.size.0, app.size.1]);
    v["animating"] = serde_json::json!(app.animating);
    v["ticks"] = serde_json::json!(app.ticks);
    v["walkthrough"] = match &app.walkthrough {
        Some(w) => {
            serde_json::json!({"step": w.index + 1, "steps": w.pages.len(), "title": w.page().map(|p| p.title.clone())})
        }
        None => serde_json::Value::Null,
    };
    v
}

/// The screen as plain text, one line per row, trailing spaces removed.
pub fn buffer_text(buf: &Buffer) -> String {
    let area = buf.area;
    let mut out = String::with_capacity((area.width as usize + 1) * area.height as usize);
    for y in 0..area.height {
        let mut line = String::new();
        for x in 0..area.width {
            if let Some(c) = buf.cell((x, y)) {
                line.push_str(c.symbol());
            }
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

/// The screen with SGR colour escapes (for a terminal or `less -R`).
pub fn buffer_ansi(buf: &Buffer) -> String {
    let area = buf.area;
    let mut out = String::new();
    for y in 0..area.height {
        let mut last: Option<(Color, Color, Modifier)> = None;
        for x in 0..area.width {
            let Some(c) = buf.cell((x, y)) else { continue };
            let style = (c.fg, c.bg, c.modifier);
            if last != Some(style) {
                out.push_str("\x1b[0");
                sgr(&mut out, c.fg, true);
                sgr(&mut out, c.bg, false);
                if c.modifier.contains(Modifier::BOLD) {
                    out.push_str(";1");
                }
                if c.modifier.contains(Modifier::UNDERLINED) {
                    out.push_str(";4");
                }
                if c.modifier.contains(Modifier::REVERSED) {
                    out.push_str(";7");
                }
                out.push('m');
                last = Some(style);
            }
            out.push_str(c.symbol());
        }
        out.push_str("\x1b[0m\n");
    }
    out
}

fn sgr(out: &mut String, c: Color, fg: bool) {
    let base = if fg { 30 } else { 40 };
    let s = match c {
        Color::Reset => return,
        Color::Black => format!("{}", base),
        Color::Red => format!("{}", base + 1),
        Color::Green => format!("{}", base + 2),
        Color::Yellow => format!("{}", base + 3),
        Color::Blue => format!("{}", base + 4),
        Color::Magenta => format!("{}", base + 5),
        Color::Cyan => format!("{}", base + 6),
        Color::Gray => format!("{}", base + 7),
        Color::DarkGray => format!("{}", base + 60),
        Color::LightRed => format!("{}", base + 61),
        Color::LightGreen => format!("{}", base + 62),
        Color::LightYellow => format!("{}", base + 63),
        Color::LightBlue => format!("{}", base + 64),
        Color::LightMagenta => format!("{}", base + 65),
        Color::LightCyan => format!("{}", base + 66),
        Color::White => format!("{}", base + 67),
        Color::Indexed(i) => format!("{};5;{i}", base + 8),
        Color::Rgb(r, g, b) => format!("{};2;{r};{g};{b}", base + 8),
    };
    out.push(';');
    out.push_str(&s);
}

/// The first line of a snapshot: v2 names its scene relative to the snapshot's folder.
const HEADER: &str = "# trisect snapshot v2";
/// The first line of a snapshot whose scene is named relative to the folder it was made in.
const HEADER_V1: &str = "# trisect snapshot v1";
/// What every snapshot's first line starts with (all that is read of a file found in a
/// folder to tell a snapshot from other files).
const HEADER_PREFIX: &str = "# trisect snapshot v";

/// A snapshot file: what produced it and what it printed.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// The run.
    pub run: ScriptRun,
    /// The output.
    pub output: String,
    /// Its scene path is relative to the snapshot's folder (v2), not to the folder the
    /// snapshot was made in (v1).
    pub scene_beside: bool,
}

impl Snapshot {
    /// The file's text.
    pub fn to_text(&self) -> String {
        format!(
            "{HEADER}\n# scene: {}\n# size: {}x{}\n# format: {}\n# color: {}\n# script: {}\n{}",
            self.run.scene,
            self.run.size.0,
            self.run.size.1,
            self.run.format.name(),
            color_name(self.run.color),
            input::format_script(&self.run.items),
            self.output
        )
    }

    /// Parses a snapshot file.
    pub fn parse(text: &str, name: &str) -> Result<Snapshot> {
        fn bad_at(name: &str, line: usize, m: &str) -> Error {
            Error::BadInput { location: format!("{name}:{line}"), message: m.to_string() }
        }
        let bad = |line: usize, m: &str| bad_at(name, line, m);
        let mut lines = text.split_inclusive('\n');
        let scene_beside = match lines.next().map(str::trim_end) {
            Some(HEADER) => true,
            Some(HEADER_V1) => false,
            _ => {
                return Err(bad(1, "not a trisect snapshot (the first line must be '# trisect snapshot v2')"));
            }
        };
        let mut field = |key: &str, line: usize| -> Result<String> {
            let l = lines.next().ok_or_else(|| bad(line, &format!("missing '# {key}:' line")))?;
            l.trim_end_matches('\n')
                .strip_prefix(&format!("# {key}: "))
                .map(str::to_string)
                .ok_or_else(|| bad(line, &format!("expected '# {key}: …'")))
        };
        let scene = field("scene", 2)?;
        let size = input::parse_size(&field("size", 3)?).map_err(|e: String| bad(3, e.as_str()))?;
        let format = match field("format", 4)?.as_str() {
            "text" => ScriptFormat::Text,
            "ansi" => ScriptFormat::Ansi,
            "json" => ScriptFormat::Json,
            other => return Err(bad(4, &format!("unknown format '{other}'"))),
        };
        let color = parse_color(&field("color", 5)?).map_err(|e: String| bad(5, e.as_str()))?;
        let script = field("script", 6)?;
        let items = input::parse_script(&script)
            .map_err(|e| bad(6, &format!("script column {}: {}", e.column, e.message)))?;
        let output: String = lines.collect();
        Ok(Snapshot { run: ScriptRun { scene, items, size, format, color }, output, scene_beside })
    }
}

fn color_name(c: ColorMode) -> &'static str {
    match c {
        ColorMode::TrueColor => "truecolor",
        ColorMode::Ansi256 => "256",
        ColorMode::Ansi16 => "16",
        ColorMode::Mono => "mono",
    }
}

fn parse_color(s: &str) -> std::result::Result<ColorMode, String> {
    match s {
        "truecolor" | "24bit" => Ok(ColorMode::TrueColor),
        "256" => Ok(ColorMode::Ansi256),
        "16" => Ok(ColorMode::Ansi16),
        "mono" => Ok(ColorMode::Mono),
        other => Err(format!("--color {other}: expected truecolor, 256, 16 or mono")),
    }
}

/// A unified diff of two outputs, for a failed check.
pub fn diff(expected: &str, actual: &str, name: &str) -> String {
    similar::TextDiff::from_lines(expected, actual)
        .unified_diff()
        .context_radius(3)
        .header(&format!("{name} (expected)"), "actual")
        .to_string()
}

/// The snapshot files named by `--check` arguments: files, folders (every regular file in
/// them that starts with the snapshot header, recursively, in name order), or globs (`*` and
/// `?` in the last component). Folder walks do not follow symlinks (a link to `..` would
/// loop, or count a file many times), skip FIFOs and devices, skip the temporary files of
/// interrupted writes (`.NAME.tmp-*`) and read only the first bytes of each file.
pub fn snapshot_files(args: &[String]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for a in args {
        let p = Path::new(a);
        if p.is_dir() {
            collect_dir(p, &mut out)?;
        } else if a.contains(['*', '?']) {
            let dir = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
            let pattern = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
                .map_err(|e| Error::io(dir.display(), e))?
                .filter_map(|e| e.ok())
                .filter(|e| {
                    e.file_type().is_ok_and(|t| t.is_file()) && !crate::fsx::is_temp_name(&e.file_name())
                })
                .map(|e| e.path())
                .filter(|p| p.file_name().is_some_and(|n| glob_match(&pattern, &n.to_string_lossy())))
                .collect();
            found.sort();
            if found.is_empty() {
                return Err(Error::Usage(format!("--check {a}: no file matches")));
            }
            out.extend(found);
        } else {
            out.push(p.to_path_buf());
        }
    }
    Ok(out)
}

fn collect_dir(dir: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
    let walk = walkdir::WalkDir::new(dir)
        .follow_links(false)
        .sort_by_file_name()
        .into_iter()
        .filter_entry(|e| e.depth() == 0 || !crate::fsx::is_temp_name(e.file_name()));
    for entry in walk {
        let entry = entry.map_err(|e| {
            let path = e.path().unwrap_or(dir).display().to_string();
            Error::io(path, e.into_io_error().unwrap_or_else(|| std::io::Error::other("a folder loop")))
        })?;
        if entry.file_type().is_file() && starts_like_a_snapshot(entry.path()) {
            out.push(entry.into_path());
        }
    }
    Ok(())
}

/// Whether the file begins with the snapshot header (only its first bytes are read).
fn starts_like_a_snapshot(path: &Path) -> bool {
    use std::io::Read as _;
    let Ok(file) = crate::fsx::open_regular(path) else { return false };
    let mut head = Vec::with_capacity(HEADER_PREFIX.len());
    file.take(HEADER_PREFIX.len() as u64).read_to_end(&mut head).is_ok() && head == HEADER_PREFIX.as_bytes()
}

/// The path a snapshot's scene is loaded from: a built-in as named; a path relative to the
/// snapshot's folder (v2; v1: to the folder the check runs in), which must stay inside the
/// folder the check runs in, as buffer URIs stay in their asset's, unless
/// `--allow-outside-uris` is given (a snapshot from elsewhere cannot have a check read
/// `/dev/zero` or `~/.ssh`).
fn snapshot_scene(snap: &Snapshot, file: &Path, allow_outside: bool) -> Result<String> {
    let scene = &snap.run.scene;
    if scene.starts_with('@') {
        return Ok(scene.clone());
    }
    let at = |why: String| Error::BadInput { location: format!("{}:2", file.display()), message: why };
    let given = Path::new(scene);
    if given.is_absolute() && !allow_outside {
        return Err(at(format!(
            "scene '{scene}' is an absolute path: refused (pass --allow-outside-uris to allow it)"
        )));
    }
    let base = if snap.scene_beside {
        file.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
    } else {
        Path::new(".")
    };
    let path = base.join(given);
    if !allow_outside {
        let real = path.canonicalize().map_err(|e| at(format!("scene '{}': {e}", path.display())))?;
        let here = std::env::current_dir()
            .and_then(|d| d.canonicalize())
            .map_err(|e| Error::io("the current folder", e))?;
        if !real.starts_with(&here) {
            return Err(at(format!(
                "scene '{scene}' resolves to '{}', outside the folder the check runs in: refused (pass --allow-outside-uris to allow it)",
                real.display()
            )));
        }
    }
    Ok(path.display().to_string())
}

/// The scene as a snapshot at `snapshot` names it: a built-in as is, a file by its path
/// relative to the snapshot's folder (with `/` between components).
fn scene_beside(scene: &str, snapshot: &Path) -> Result<String> {
    if scene.starts_with('@') {
        return Ok(scene.to_string());
    }
    let real = |p: &Path| p.canonicalize().map_err(|e| Error::io(p.display(), e));
    let target = real(Path::new(scene))?;
    let dir = real(snapshot.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new(".")))?;
    let (t, d): (Vec<_>, Vec<_>) = (target.components().collect(), dir.components().collect());
    let common = t.iter().zip(&d).take_while(|(a, b)| a == b).count();
    let mut parts: Vec<String> = vec!["..".to_string(); d.len() - common];
    for c in &t[common..] {
        match c.as_os_str().to_str() {
            Some(s) => parts.push(s.to_string()),
            None => return Err(Error::Usage(format!("{scene}: a snapshot's scene path must be UTF-8"))),
        }
    }
    let rel = parts.join("/");
    if rel.contains(['\n', '\r']) {
        return Err(Error::Usage(format!("{scene}: a snapshot's scene path cannot hold a line break")));
    }
    Ok(rel)
}

/// `*` matches any run of characters, `?` one character.
fn glob_match(pattern: &str, name: &str) -> bool {
    let p: Vec<char> = pattern.chars().collect();
    let n: Vec<char> = name.chars().collect();
    let (mut pi, mut ni, mut star, mut mark) = (0, 0, None, 0);
    while ni < n.len() {
        if pi < p.len() && (p[pi] == '?' || p[pi] == n[ni]) {
            pi += 1;
            ni += 1;
        } else if pi < p.len() && p[pi] == '*' {
            star = Some(pi);
            mark = ni;
            pi += 1;
        } else if let Some(s) = star {
            pi = s + 1;
            mark += 1;
            ni = mark;
        } else {
            return false;
        }
    }
    while pi < p.len() && p[pi] == '*' {
        pi += 1;
    }
    pi == p.len()
}

/// `trisect script …`.
pub fn run_script_command(args: ScriptArgs, opts: &LoadOptions) -> Result<()> {
    if !args.check.is_empty() {
        return check(&args, opts);
    }
    let items = match (&args.keys, &args.script) {
        (Some(k), _) => input::parse_script(k)
            .map_err(|e| Error::BadInput { location: "--keys".into(), message: e.to_string() })?,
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
        size: match &args.size {
            Some(s) => input::parse_size(s).map_err(|e| Error::Usage(format!("--size {s}: {e}")))?,
            None => (100, 30),
        },
        format: args.format.unwrap_or(ScriptFormat::Text),
        color: match &args.color {
            Some(c) => parse_color(c).map_err(Error::Usage)?,
            None => ColorMode::TrueColor,
        },
    };
    match &args.update {
        Some(path) => {
            // The frames name the scene as the snapshot will: relative to its folder.
            let from = run_spec.scene.clone();
            let run_spec = ScriptRun { scene: scene_beside(&from, path)?, ..run_spec };
            let output = run_loading(&run_spec, opts, &from)?;
            let snap = Snapshot { run: run_spec, output, scene_beside: true };
            crate::fsx::write_atomic(path, snap.to_text().as_bytes(), true)
                .map_err(|e| Error::io(path.display(), e))?;
            eprintln!("wrote {}", crate::safe::safe(&path.display().to_string()));
            Ok(())
        }
        None => {
            use std::io::Write;
            let output = run(&run_spec, opts)?;
            let mut out = std::io::stdout().lock();
            out.write_all(output.as_bytes()).map_err(|e| Error::io("stdout", e))?;
            out.flush().map_err(|e| Error::io("stdout", e))
        }
    }
}

fn check(args: &ScriptArgs, opts: &LoadOptions) -> Result<()> {
    let files = snapshot_files(&args.check)?;
    if files.is_empty() {
        return Err(Error::Usage("--check: no snapshot files found".into()));
    }
    let mut failed = Vec::new();
    let mut broken = 0;
    for f in &files {
        let name = f.display().to_string();
        let result = (|| -> Result<(Snapshot, String)> {
            let mut text = String::new();
            use std::io::Read as _;
            crate::fsx::open_regular(f)
                .and_then(|mut file| file.read_to_string(&mut text))
                .map_err(|e| Error::io(&name, e))?;
            // A checkout that turned line ends into CRLF (Windows) holds the same snapshot.
            if text.contains("\r\n") {
                text = text.replace("\r\n", "\n");
            }
            let snap = Snapshot::parse(&text, &name)?;
            let from = snapshot_scene(&snap, f, opts.allow_outside_uris)?;
            let actual = run_loading(&snap.run, opts, &from)?;
            Ok((snap, actual))
        })();
        // One snapshot that cannot run (its scene moved, say) does not stop the others.
        let (snap, actual) = match result {
            Ok(r) => r,
            Err(e) if files.len() == 1 => return Err(e),
            Err(e) => {
                eprintln!("ERROR   {}: {e}", safe(&name));
                failed.push(name);
                broken += 1;
                continue;
            }
        };
        if actual == snap.output {
            eprintln!("ok      {}", safe(&name));
        } else {
            // The stored body is foreign text (an ANSI snapshot holds escapes by design):
            // the diff shows its control characters escaped.
            print!("{}", crate::safe::safe_text(&diff(&snap.output, &actual, &safe(&name).to_string())));
            eprintln!("DIFFERS {}", safe(&name));
            failed.push(name);
        }
    }
    if files.len() > 1 || !failed.is_empty() {
        eprintln!(
            "checked {} snapshots: {} ok, {} differ, {broken} could not run",
            files.len(),
            files.len() - failed.len(),
            failed.len() - broken
        );
    }
    if failed.is_empty() {
        Ok(())
    } else {
        let what = if broken == 0 { "snapshot differs" } else { "snapshots differ or could not run" };
        Err(Error::CheckFailed(format!("{what}: {}", failed.join(", "))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn globs() {
        assert!(glob_match("*.snap", "a.snap"));
        assert!(glob_match("a?c*", "abcdef"));
        assert!(!glob_match("*.snap", "a.snapx"));
        assert!(glob_match("*", ""));
    }

    #[test]
    fn snapshots_round_trip() {
        let s = Snapshot {
            run: ScriptRun {
                scene: "@assignment".into(),
                items: input::parse_script(":ray 0,0,5 0,0,-1<Enter><dump>").unwrap(),
                size: (80, 24),
                format: ScriptFormat::Text,
                color: ColorMode::Ansi256,
            },
            output: "line 1\nline 2\n".into(),
            scene_beside: true,
        };
        assert_eq!(Snapshot::parse(&s.to_text(), "x").unwrap(), s);
        assert!(Snapshot::parse("hello\n", "x").unwrap_err().to_string().contains("not a trisect snapshot"));
    }
}
