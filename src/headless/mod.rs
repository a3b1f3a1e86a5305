//! `trisect script`: the viewer run headless — the same loop, fed by a script, drawn into
//! ratatui's `TestBackend` — printing frames as text, ANSI or JSON ([`frames`]), and the
//! snapshot files that keep them ([`snapshot`]). Output depends only on the inputs: no clock,
//! no environment, one float formatter.

pub mod diff;
pub mod frames;
pub mod snapshot;

use ratatui::Terminal;
use ratatui::backend::TestBackend;

use crate::app::{App, AppOptions};
use crate::config::Config;
use crate::driver::{self, Event, EventSource};
use crate::error::{Error, Result};
use crate::input::ScriptItem;
use crate::render::ColorMode;
use crate::scene::{LoadOptions, Progress};
use clap::ValueEnum;

/// `TRISECT_NODE_TEST=portable` makes `script` test BVH nodes one lane at a time (not with
/// AVX2): the frames must not change.
pub const PORTABLE: &str = "TRISECT_NODE_TEST";

/// Output formats of `script`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ScriptFormat {
    /// The screen as plain text.
    Text,
    /// The screen with colours as SGR escapes.
    Ansi,
    /// The state at each dump, in the shape of `cast --format json`.
    Json,
    /// The same states, one per line (JSON Lines), for tools rather than people.
    Jsonl,
}

impl ScriptFormat {
    /// The state as JSON (`json`, `jsonl`), not the screen: its numbers can take a tolerance,
    /// and its last dump is its state.
    pub fn is_json(self) -> bool {
        matches!(self, ScriptFormat::Json | ScriptFormat::Jsonl)
    }
}

impl std::fmt::Display for ScriptFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.to_possible_value().expect("no variant is skipped").get_name())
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

impl EventSource for ScriptEvents {
    fn next(&mut self, _animating: bool) -> std::io::Result<Option<Event>> {
        Ok(self.items.next())
    }

    fn pending(&mut self) -> std::io::Result<Option<Event>> {
        // One event at a time, so that every key is drawn exactly as in a slow terminal.
        Ok(None)
    }
}

/// Runs a snapshot's script and returns the output text (every dump, or the last frame). A
/// snapshot writes no files: its `:export` is refused on the status line.
pub fn run(run: &ScriptRun, opts: &LoadOptions) -> Result<String> {
    run_snapshot(run, opts, &run.scene).map(|(out, _)| out)
}

/// [`run`] with the scene loaded from `from` while the frames and the state name it as
/// `run.scene` (a snapshot's scene path is relative to the snapshot, not to where the check
/// runs), and the summary state ([`diff::summary_state`]) at the end of the run.
pub fn run_snapshot(run: &ScriptRun, opts: &LoadOptions, from: &str) -> Result<(String, serde_json::Value)> {
    run_in(run, opts, from, &Config::default(), true)
}

/// A script given on the command line, with a config file's theme, cell mode and keys
/// (`script --config`; its colour depth is already in `run.color`); its `:export` writes.
pub fn run_configured(run: &ScriptRun, opts: &LoadOptions, from: &str, config: &Config) -> Result<String> {
    run_in(run, opts, from, config, false).map(|(out, _)| out)
}

fn run_in(
    run: &ScriptRun,
    opts: &LoadOptions,
    from: &str,
    config: &Config,
    read_only: bool,
) -> Result<(String, serde_json::Value)> {
    let (mut world, _) = crate::scene::open(from, opts, &Progress::new())?;
    // The portable node test instead of the AVX2 one, to show that a snapshot does not
    // depend on the CPU's path (both visit the same nodes and give the same hits).
    if std::env::var_os(PORTABLE).is_some_and(|v| v == "portable") {
        world.set_wide(false);
    }
    world.rename(run.scene.clone());
    let app_opts = AppOptions {
        color: run.color,
        load: *opts,
        theme: config.theme.unwrap_or_default(),
        cells: config.cells,
        colors: config.colors,
        ..AppOptions::sized(run.size)
    };
    let mut app = App::new(world, app_opts);
    app.keymap = config.keymap.clone();
    let mut terminal = Terminal::new(TestBackend::new(run.size.0, run.size.1))
        .map_err(|e| Error::io("terminal", std::io::Error::other(e)))?;
    let mut frames: Vec<String> = Vec::new();
    let format = run.format;
    let mut events = ScriptEvents { items: run.items.clone().into_iter() };
    let dumps = run.items.iter().filter(|i| **i == ScriptItem::Dump).count();
    let mut session = driver::Session { recording: None, read_only };
    driver::run(&mut terminal, &mut app, &mut events, &mut session, |t, app| {
        frames.push(frames::frame(t.backend().buffer(), app, format, frames.len() + 1))
    })
    .map_err(|e| Error::io("script", e))?;
    if dumps == 0 {
        terminal
            .draw(|f| crate::ui::draw(f, &app))
            .map_err(|e| Error::io("terminal", std::io::Error::other(e)))?;
        frames.push(frames::frame(terminal.backend().buffer(), &app, format, 1));
    }
    Ok((frames::join_frames(&frames, format), diff::summary_state(&state_json(&app))))
}

/// The state at a dump: `cast --format json`'s object plus the camera and the view.
pub fn state_json(app: &App) -> serde_json::Value {
    let mut v = app.query.to_json(app.world.scene());
    let cam = app.view_camera();
    let fov = match cam.projection {
        crate::geom::camera::Projection::Perspective { yfov } => crate::fmt::json_num(yfov.to_degrees()),
        crate::geom::camera::Projection::Orthographic { .. } => serde_json::Value::Null,
    };
    v["camera"] = serde_json::json!({
        "eye": crate::fmt::json_vec(cam.eye),
        "target": crate::fmt::json_vec(cam.target),
        "fov": fov,
        "view_along_ray": app.view.mode == crate::app::ViewMode::AlongRay,
    });
    v["scene"] = serde_json::json!({
        "name": app.world.scene().name,
        "triangles": app.world.scene().len(),
        "index": app.world.scene().document.scene,
        "scenes": app.world.scene().document.scenes.len(),
    });
    let nav = &app.nav;
    v["nodes"] = serde_json::json!({
        "panel": nav.show,
        "selected": nav.selected,
        "hit_node": nav.hit_node,
        "hidden": (0..nav.hidden.len()).filter(|n| nav.hidden[*n]).collect::<Vec<_>>(),
        "through_hidden": nav.through_hidden.map(|h| app.world.scene().origin(h.triangle).node),
    });
    v["camera"]["gltf_camera"] = serde_json::json!(app.view.gltf().map(|g| g.camera));
    v["size"] = serde_json::json!([app.view.size.0, app.view.size.1]);
    v["animating"] = serde_json::json!(app.aim.animating);
    v["ticks"] = serde_json::json!(app.aim.ticks);
    v["walkthrough"] = match &app.walk {
        Some(w) => {
            serde_json::json!({"step": w.index + 1, "steps": w.pages.len(), "title": w.page().map(|p| p.title.clone())})
        }
        None => serde_json::Value::Null,
    };
    v
}
