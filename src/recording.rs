//! Recording the viewer's session as a script (`trisect SCENE --record FILE`, `:record start
//! FILE` … `:record stop`): every key, click, wheel turn, resize and animation tick the loop
//! applied, in the script notation, so that `trisect script SCENE --script FILE` replays the
//! session and ends on the same screen.
//!
//! The viewer keeps the log of its whole session (a few bytes an event), so that a recording
//! started midway still replays: what came before `:record start` is written first, under a
//! comment that says so. The `:record` commands themselves are left out (a replay does not
//! record), and so is the switch to a scene whose opening was cancelled (a replay, which
//! opens scenes in place, cannot cancel one).
//!
//! The file is written when the recording stops and when the viewer leaves, and rewritten
//! every few seconds meanwhile, so that a connection that drops loses little.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use crate::input::{Key, KeyCode, ScriptItem};

/// The most events a session log keeps (about 16 MB); a session longer than that can no
/// longer be recorded from its start, and says so.
pub const MAX_EVENTS: usize = 1 << 20;

/// How often a running recording rewrites its file.
const WRITE_EVERY: Duration = Duration::from_secs(2);

/// A pause at least this long starts a new line with a comment saying how long it was.
const GAP: Duration = Duration::from_secs(1);

/// The widest a line of ticks grows before a new one starts.
const LINE_WIDTH: usize = 96;

/// How a replay must be run to start where the session started.
#[derive(Debug, Clone, PartialEq)]
pub struct Replay {
    /// The scene as it was named on the command line.
    pub scene: String,
    /// `--scene N`, when given.
    pub scene_index: Option<usize>,
    /// `--max-triangles N`, when given.
    pub max_triangles: Option<u64>,
    /// `--allow-outside-uris`, when given.
    pub allow_outside_uris: bool,
    /// The terminal's size when the viewer started.
    pub size: (u16, u16),
    /// The viewer's colour depth.
    pub color: crate::render::ColorMode,
    /// The config file in effect, if any (its keys, cells and theme).
    pub config: Option<PathBuf>,
}

/// Where a running recording goes.
#[derive(Debug)]
struct Target {
    path: PathBuf,
    /// The log index where it started (0 for `--record`).
    from: usize,
    /// The log length at the last write, and when that was.
    written: Option<(usize, Instant)>,
}

/// The session's log, and the recording that may be running.
#[derive(Debug)]
pub struct Recording {
    replay: Replay,
    began: Instant,
    /// What the loop applied, when, and whether it opened the command line.
    log: Vec<(ScriptItem, Duration, bool)>,
    /// Where the action being typed began: the `:` of a command line, else the last event.
    action: usize,
    /// The log grew past [`MAX_EVENTS`]: it holds no more.
    full: bool,
    target: Option<Target>,
}

impl Recording {
    /// A session log that starts now, recording nothing yet.
    pub fn new(replay: Replay) -> Recording {
        Recording { replay, began: Instant::now(), log: Vec::new(), action: 0, full: false, target: None }
    }

    /// Whether a recording runs.
    pub fn running(&self) -> bool {
        self.target.is_some()
    }

    /// Logs an event the loop applied; `was_command` and `in_command` say whether the command
    /// line was open before and after it (a command's keys are dropped together, and start a
    /// line of their own).
    pub fn push(&mut self, item: ScriptItem, was_command: bool, in_command: bool) {
        if !was_command {
            self.action = self.log.len();
        }
        if self.log.len() >= MAX_EVENTS {
            self.full = true;
            return;
        }
        self.log.push((item, self.began.elapsed(), in_command && !was_command));
    }

    /// Drops the keys of the action just applied (a `:record` command, or a scene switch
    /// whose open was cancelled).
    pub fn drop_action(&mut self) {
        self.log.truncate(self.action);
    }

    /// Starts recording to `path`, writing the file at once (so that a path that cannot be
    /// written is said now). `from_start`: the recording covers the session from its start
    /// (`--record`) rather than from now.
    pub fn start(&mut self, path: PathBuf, force: bool, from_start: bool) -> Result<String, String> {
        if let Some(t) = &self.target {
            return Err(format!("already recording to {}: :record stop first", shown(&t.path)));
        }
        if self.full {
            return Err(format!(
                "the session is longer than {MAX_EVENTS} events: it cannot be replayed from its start any more"
            ));
        }
        let from = if from_start { 0 } else { self.log.len() };
        let mut target = Target { path, from, written: None };
        self.write(&mut target, force)?;
        let said = format!("recording to {} (:record stop ends it)", shown(&target.path));
        self.target = Some(target);
        Ok(said)
    }

    /// Stops the recording and writes its file; what to tell the user.
    pub fn stop(&mut self) -> Result<String, String> {
        let mut target = self.target.take().ok_or("not recording (:record start FILE starts)")?;
        self.write(&mut target, true)?;
        let events = self.log.len() - target.from;
        Ok(format!(
            "recorded {} to {}; replay: {}",
            crate::fmt::count(events, "event", "events"),
            shown(&target.path),
            crate::safe::safe_line(&self.command(&target.path))
        ))
    }

    /// What `:record` says.
    pub fn status(&self) -> String {
        match &self.target {
            Some(t) => format!(
                "recording to {}: {} so far (:record stop ends it)",
                shown(&t.path),
                crate::fmt::count(self.log.len() - t.from, "event", "events")
            ),
            None => "not recording (:record start FILE starts)".into(),
        }
    }

    /// Rewrites the file if the log grew and the last write is two seconds old. A failure is
    /// returned once, and ends the recording.
    pub fn flush(&mut self) -> Result<(), String> {
        let Some(mut target) = self.target.take() else { return Ok(()) };
        let due = match target.written {
            Some((len, at)) => len != self.log.len() && at.elapsed() >= WRITE_EVERY,
            None => true,
        };
        if due {
            self.write(&mut target, true)?;
        }
        self.target = Some(target);
        Ok(())
    }

    fn write(&self, target: &mut Target, overwrite: bool) -> Result<(), String> {
        let text = self.script(target.from, &target.path);
        crate::fsx::write_atomic(&target.path, text.as_bytes(), overwrite).map_err(|e| {
            let why = if e.kind() == std::io::ErrorKind::AlreadyExists {
                "the file exists (:record! start overwrites)".to_string()
            } else {
                e.to_string()
            };
            format!(":record {}: {why}", shown(&target.path))
        })?;
        target.written = Some((self.log.len(), Instant::now()));
        Ok(())
    }

    /// The script: a header that says how to replay it, the start size, then the log — the
    /// part before `from` under a comment of its own.
    pub fn script(&self, from: usize, path: &std::path::Path) -> String {
        let r = &self.replay;
        let mut out = format!("{HEADER} keys, clicks, resizes and animation ticks of a viewer session.\n");
        out += "# Replay it (the last frame is the screen the session ended on):\n";
        out += &format!("#   {}\n", crate::safe::safe_max(&self.command(path), usize::MAX));
        if self.full {
            out += &format!("# The session went on past {MAX_EVENTS} events: only those are here.\n");
        }
        out += &format!("<resize:{}x{}>\n", r.size.0, r.size.1);
        if from > 0 {
            out += "# Before `:record start`: what brings the viewer to where the recording began.\n";
        }
        let mut lines = Lines::default();
        for (i, &(item, at, opens_command)) in self.log.iter().enumerate() {
            if i == from && from > 0 {
                lines.finish(&mut out);
                out += "# :record start\n";
                lines.last = Some(at);
            }
            if opens_command {
                lines.finish(&mut out);
            }
            lines.push(&mut out, item, at);
        }
        lines.finish(&mut out);
        out
    }

    /// The command line that replays the recording at `path`.
    fn command(&self, path: &std::path::Path) -> String {
        let r = &self.replay;
        let mut cmd = format!("trisect script {}", quote(&r.scene));
        if let Some(n) = r.scene_index {
            cmd += &format!(" --scene {n}");
        }
        if let Some(n) = r.max_triangles {
            cmd += &format!(" --max-triangles {n}");
        }
        if r.allow_outside_uris {
            cmd += " --allow-outside-uris";
        }
        if let Some(c) = &r.config {
            cmd += &format!(" --config {}", quote(&c.display().to_string()));
        }
        cmd += &format!(
            " --size {}x{} --color {} --script {}",
            r.size.0,
            r.size.1,
            r.color,
            quote(&path.display().to_string())
        );
        cmd
    }
}

/// The lines of a script being written: one per burst of keys, a command ending with its
/// Enter, ticks on lines of their own, pauses as comments.
#[derive(Default)]
struct Lines {
    line: Vec<ScriptItem>,
    width: usize,
    last: Option<Duration>,
}

impl Lines {
    fn push(&mut self, out: &mut String, item: ScriptItem, at: Duration) {
        let gap = self.last.map_or(Duration::ZERO, |l| at.saturating_sub(l));
        self.last = Some(at);
        let is_tick = matches!(item, ScriptItem::Tick(_));
        let kind_changes = self.line.last().is_some_and(|l| matches!(l, ScriptItem::Tick(_)) != is_tick);
        if gap >= GAP || kind_changes || self.width >= LINE_WIDTH || matches!(item, ScriptItem::Resize(..)) {
            self.finish(out);
        }
        if gap >= GAP {
            *out += &format!("# {:.1} s later\n", gap.as_secs_f64());
        }
        self.width += item.to_string().chars().count();
        self.line.push(item);
        if matches!(item, ScriptItem::Key(Key { code: KeyCode::Enter, .. }) | ScriptItem::Resize(..)) {
            self.finish(out);
        }
    }

    /// Writes the line: spaces inside it literally (`:ray 0,0,5 0,0,-1<Enter>`), at its ends
    /// as `<Space>` (an editor would strip them), and a first `#` as `<#>` (not a comment).
    fn finish(&mut self, out: &mut String) {
        let n = self.line.len();
        for (i, item) in self.line.iter().enumerate() {
            match item {
                ScriptItem::Key(k) if *k == Key::char(' ') && i > 0 && i + 1 < n => out.push(' '),
                ScriptItem::Key(k) if *k == Key::char('#') && i == 0 => out.push_str("<#>"),
                other => out.push_str(&other.to_string()),
            }
        }
        if n > 0 {
            out.push('\n');
        }
        self.line.clear();
        self.width = 0;
    }
}

/// The first line of every recording.
const HEADER: &str = "# trisect recording:";

/// Whether `--record FILE` may write `path`: nothing is there, or an earlier recording (which
/// is replaced); any other file is refused, before the viewer takes the terminal.
pub fn may_replace(path: &std::path::Path) -> crate::error::Result<()> {
    let ours = || crate::fsx::read_head(path, HEADER.len()).is_some_and(|h| h == HEADER.as_bytes());
    if path.symlink_metadata().is_err() || ours() {
        return Ok(());
    }
    Err(crate::error::Error::Usage(format!(
        "--record {}: the file exists and is not a trisect recording: refusing to replace it",
        shown(path)
    )))
}

fn shown(p: &std::path::Path) -> String {
    crate::safe::safe(&p.display().to_string()).to_string()
}

/// A word as a POSIX shell reads it back.
fn quote(s: &str) -> String {
    if !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || "@%+=:,./_-".contains(c)) {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::parse_script;

    fn replay() -> Replay {
        Replay {
            scene: "my scene.gltf".into(),
            scene_index: Some(1),
            max_triangles: None,
            allow_outside_uris: false,
            size: (120, 40),
            color: crate::render::ColorMode::Ansi256,
            config: None,
        }
    }

    fn keys(r: &mut Recording, text: &str, at: Duration) {
        for item in parse_script(text).unwrap() {
            r.log.push((item, at, item == ScriptItem::Key(Key::char(':'))));
        }
    }

    /// The script reads back as the log, after the start size; its lines are bursts,
    /// commands and tick runs, with pauses as comments and a header that replays it.
    #[test]
    fn a_recording_reads_back_as_its_events() {
        let mut r = Recording::new(replay());
        let s = Duration::from_secs;
        keys(&mut r, "hh:ray 0,0,5 0,0,-1<Enter>", s(0));
        keys(&mut r, "<tick:3><tick:3>", s(0));
        keys(&mut r, "<Space>#<click:3,4><wheel:down><resize:80x24>#w ", s(5));
        let text = r.script(0, std::path::Path::new("rec.txt"));
        let mut want = vec![ScriptItem::Resize(120, 40)];
        want.extend(r.log.iter().map(|(i, ..)| *i));
        assert_eq!(parse_script(&text).unwrap(), want, "{text}");
        let lines: Vec<&str> = text.lines().collect();
        assert!(
            lines[2].contains(
                "trisect script 'my scene.gltf' --scene 1 --size 120x40 --color 256 --script rec.txt"
            ),
            "{text}"
        );
        assert_eq!(
            &lines[3..],
            [
                "<resize:120x40>",
                "hh",
                ":ray 0,0,5 0,0,-1<Enter>",
                "<tick:3><tick:3>",
                "# 5.0 s later",
                "<Space>#<click:3,4><wheel:down>",
                "<resize:80x24>",
                "<#>w<Space>",
            ],
            "{text}"
        );
    }

    /// A recording started midway writes the session before it under its own comment;
    /// dropping an action takes a whole command line.
    #[test]
    fn a_recording_started_midway_keeps_what_came_before() {
        let mut r = Recording::new(replay());
        for item in parse_script("ll").unwrap() {
            r.push(item, false, false);
        }
        let mut in_command = false;
        for item in parse_script(":record start x<Enter>").unwrap() {
            r.push(item, in_command, true);
            in_command = true;
        }
        r.drop_action();
        assert_eq!(r.log.len(), 2, "the :record command is not in the log");
        let dir = std::env::temp_dir().join(format!("trisect-rec-unit-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("mid.txt");
        let _ = std::fs::remove_file(&path);
        r.start(path.clone(), false, false).unwrap();
        assert!(r.start(path.clone(), false, false).unwrap_err().contains("already recording"));
        for item in parse_script("j").unwrap() {
            r.push(item, false, false);
        }
        assert!(r.stop().unwrap().starts_with("recorded 1 event to "));
        let text = std::fs::read_to_string(&path).unwrap();
        let body: Vec<&str> = text.lines().skip(3).collect();
        assert_eq!(
            body[1..],
            [
                "# Before `:record start`: what brings the viewer to where the recording began.",
                "ll",
                "# :record start",
                "j"
            ]
        );
        let mut again = Recording::new(replay());
        assert!(again.start(path.clone(), false, true).unwrap_err().contains("the file exists"));
        assert!(again.stop().unwrap_err().contains("not recording"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
