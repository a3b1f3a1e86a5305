//! Snapshot files: the run that made a frame (scene, size, format, colour, script) and what
//! it printed; finding them in folders; their diffs.

use std::path::{Path, PathBuf};

use super::ScriptFormat;
use super::ScriptRun;
use crate::error::{Error, Result};
use crate::input;
use crate::render::ColorMode;

/// The first line of a snapshot: v2 names its scene relative to the snapshot's folder.
const HEADER: &str = "# trisect snapshot v2";
/// The first line of a snapshot whose scene is named relative to the folder it was made in.
const HEADER_V1: &str = "# trisect snapshot v1";
/// What every snapshot's first line starts with (all that is read of a file found in a
/// folder to tell a snapshot from other files).
const HEADER_PREFIX: &str = "# trisect snapshot v";

/// What a text snapshot's legend line starts with.
const LEGEND: &str = "# legend: ";

/// The legend line of a text snapshot: what each viewport character stands for.
fn legend() -> String {
    let parts: Vec<String> =
        crate::render::CLASS_LEGEND.iter().map(|(c, what)| format!("{c} {what}")).collect();
    format!("{LEGEND}{} (viewport cells; ascii mode: its own characters)\n", parts.join(", "))
}

/// What a JSON snapshot's tolerance line starts with.
const TOLERANCE: &str = "# tolerance: ";
/// What a text or ANSI snapshot's state line starts with.
const STATE: &str = "# state: ";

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
    /// How far a JSON snapshot's numbers may move and still match, relative to the larger
    /// (absolute below 1); 0 is exact. Its header states it when it is not 0.
    pub tolerance: f64,
    /// The state at the end (a text or ANSI snapshot's, [`super::diff::summary_state`]):
    /// what a failed check's summary compares. A JSON snapshot's is its last dump.
    pub state: Option<serde_json::Value>,
}

impl Snapshot {
    /// Whether `actual` (a run's output) matches: exactly, or for JSON within the tolerance.
    pub fn matches(&self, actual: &str) -> bool {
        actual == self.output || self.aligned(actual).is_some_and(|a| a == self.output)
    }

    /// `actual` with the numbers within the tolerance of the stored ones written as those.
    pub fn aligned(&self, actual: &str) -> Option<String> {
        let jsonl = self.run.format == ScriptFormat::Jsonl;
        super::diff::within_tolerance(&self.output, actual, jsonl, self.tolerance)
    }

    /// The summary state of an output of this snapshot's format: a JSON output's last dump,
    /// else `state` (the header's, or a run's final one).
    fn summary_state(&self, output: &str, state: Option<&serde_json::Value>) -> Option<serde_json::Value> {
        if self.run.format.is_json() {
            super::diff::last_value(output).map(|v| super::diff::summary_state(&v))
        } else {
            state.cloned()
        }
    }

    /// What a failed check prints: the summary line, then the diff (the stored body is
    /// foreign text — an ANSI snapshot holds escapes by design — so its control characters
    /// are shown escaped). `state` is the run's summary state at its end.
    pub fn report(&self, actual: &str, state: &serde_json::Value, name: &str) -> String {
        let summary = match self.summary_state(actual, Some(state)) {
            Some(s) => {
                super::diff::summary(self.summary_state(&self.output, self.state.as_ref()).as_ref(), &s)
            }
            None => "summary: the run dumped no state".into(),
        };
        let shown = self.aligned(actual).unwrap_or_else(|| actual.to_string());
        let diff = super::diff::unified(&self.output, &shown, name);
        crate::safe::safe_text(&format!("{summary}\n{diff}"))
    }
}

impl Snapshot {
    /// The file's text.
    pub fn to_text(&self) -> String {
        let mut optional = String::new();
        if self.tolerance > 0.0 {
            optional += &format!("{TOLERANCE}{:e}\n", self.tolerance);
        }
        if let Some(state) = &self.state {
            optional += &format!("{STATE}{}\n", crate::safe::json_compact(state));
        }
        if self.run.format == ScriptFormat::Text {
            optional += &legend();
        }
        format!(
            "{HEADER}\n# scene: {}\n# size: {}x{}\n# format: {}\n# color: {}\n# script: {}\n{optional}{}",
            self.run.scene,
            self.run.size.0,
            self.run.size.1,
            self.run.format,
            self.run.color,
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
                return Err(bad(
                    1,
                    "not a trisect snapshot (the first line must be '# trisect snapshot v2')",
                ));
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
        let format = field("format", 4)?;
        let format = <ScriptFormat as clap::ValueEnum>::from_str(&format, false)
            .map_err(|_| bad(4, &format!("unknown format '{format}' (text, ansi or json)")))?;
        let color = field("color", 5)?.parse::<ColorMode>().map_err(|e| bad(5, &format!("color {e}")))?;
        let script = field("script", 6)?;
        let items = input::parse_script(&script)
            .map_err(|e| bad(6, &format!("script column {}: {}", e.column, e.message)))?;
        // Optional lines, in this order: a JSON snapshot's tolerance, a text or ANSI
        // snapshot's state, a text snapshot's legend (for people; not read).
        let mut lines = lines.enumerate().map(|(i, l)| (i + 7, l)).peekable();
        let mut tolerance = 0.0;
        let json = format.is_json();
        if json && let Some((n, l)) = lines.next_if(|(_, l)| l.starts_with(TOLERANCE)) {
            tolerance = parse_tolerance(l[TOLERANCE.len()..].trim_end()).map_err(|e| bad(n, &e))?;
        }
        let mut state = None;
        if !json && let Some((n, l)) = lines.next_if(|(_, l)| l.starts_with(STATE)) {
            let v = serde_json::from_str(l[STATE.len()..].trim_end())
                .map_err(|e| bad(n, &format!("the state line is not JSON: {e}")))?;
            state = Some(v);
        }
        if format == ScriptFormat::Text {
            lines.next_if(|(_, l)| l.starts_with(LEGEND));
        }
        let output: String = lines.map(|(_, l)| l).collect();
        Ok(Snapshot {
            run: ScriptRun { scene, items, size, format, color },
            output,
            scene_beside,
            tolerance,
            state,
        })
    }
}

/// Parses a tolerance: a number from 0 to 1 (`1e-12`).
pub fn parse_tolerance(s: &str) -> std::result::Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if (0.0..=1.0).contains(&v) => Ok(v),
        _ => Err(format!("tolerance '{s}': expected a number from 0 (exact) to 1, e.g. 1e-12")),
    }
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
    crate::fsx::read_head(path, HEADER_PREFIX.len()).is_some_and(|h| h == HEADER_PREFIX.as_bytes())
}

/// The path a snapshot's scene is loaded from: a built-in as named; a path relative to the
/// snapshot's folder (v2; v1: to the folder the check runs in), which must stay inside the
/// folder the check runs in, as buffer URIs stay in their asset's, unless
/// `--allow-outside-uris` is given (a snapshot from elsewhere cannot have a check read
/// `/dev/zero` or `~/.ssh`).
pub fn snapshot_scene(snap: &Snapshot, file: &Path, allow_outside: bool) -> Result<String> {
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
pub fn scene_beside(scene: &str, snapshot: &Path) -> Result<String> {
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
            tolerance: 0.0,
            state: Some(serde_json::json!({"verdict": "HIT"})),
        };
        assert!(s.to_text().contains("\n# legend: # hit triangle, % focus triangle, + other triangle"));
        assert_eq!(Snapshot::parse(&s.to_text(), "x").unwrap(), s);
        assert!(Snapshot::parse("hello\n", "x").unwrap_err().to_string().contains("not a trisect snapshot"));
        let json = Snapshot {
            run: ScriptRun { format: ScriptFormat::Json, ..s.run.clone() },
            output: "{\n  \"a\": 1.0\n}\n".into(),
            tolerance: 1e-12,
            state: None,
            ..s
        };
        assert!(json.to_text().contains("\n# tolerance: 1e-12\n"));
        assert_eq!(Snapshot::parse(&json.to_text(), "x").unwrap(), json);
        assert!(json.matches("{\n  \"a\": 1.0000000000000002\n}\n"));
        assert!(!json.matches("{\n  \"a\": 1.001\n}\n"));
        assert!(!Snapshot { tolerance: 0.0, ..json }.matches("{\n  \"a\": 1.0000000000000002\n}\n"));
    }
}
