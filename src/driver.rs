//! The one loop, generic over the ratatui backend and the event source: the interactive
//! viewer (crossterm events, the real terminal) and scripts (parsed keys, `TestBackend`) run
//! the very same code. It feeds events to `update`, carries out the effects `update` returns
//! (leaving, opening a scene, writing an export, recording) and draws.
//!
//! Opening a scene can take seconds. From a live terminal it runs on a thread of its own
//! while the loop stays in charge: the status line shows the phase and how far it is, and
//! `q`, Esc or Ctrl-C cancel it at once (the open stops at its next check and is dropped; the
//! viewer keeps the scene it had). Scripts open synchronously, so that their frames do not
//! depend on timing.

use std::io;
use std::time::Duration;

use ratatui::Terminal;
use ratatui::backend::{Backend, TestBackend};

use crate::app::effect::RecordRequest;
use crate::app::{Action, App, Effect, Message, Mode, keymap, update};
use crate::error::Error;
use crate::input::{Key, KeyCode};
use crate::recording::Recording;
use crate::scene::{self, LoadOptions, Progress, Timings, World};

/// Something that happened: a key, a click, the wheel, a resize, animation ticks, or (in
/// scripts) a dump — exactly the items of a script, which is what a recording writes.
pub use crate::input::ScriptItem as Event;

/// What `:record` says outside the viewer.
const NO_RECORDING: &str = ":record works in the viewer: a script is a recording already";

/// What the loop keeps beside the app: the session's log (the viewer; scripts are
/// recordings already) and whether effects may write files.
#[derive(Debug, Default)]
pub struct Session {
    /// The log of the session and the recording that may be running (`:record`).
    pub recording: Option<Recording>,
    /// `:export` is refused: a snapshot checked or accepted in bulk came from someone else's
    /// repository, and writes no file.
    pub read_only: bool,
}

/// Where events come from.
pub trait EventSource {
    /// The next event, blocking as long as needed (while `animating`, no longer than the next
    /// tick). `Ok(None)` means the source is exhausted (end of script, terminal gone).
    fn next(&mut self, animating: bool) -> io::Result<Option<Event>>;

    /// An event that is already waiting, without blocking (used to absorb bursts before a
    /// redraw).
    fn pending(&mut self) -> io::Result<Option<Event>>;

    /// A person is at the other end (a terminal): long work runs beside the loop, which
    /// keeps reading events ([`EventSource::wait`]) to show progress and take a cancel.
    /// Scripts are not live: their work is done in place, in order.
    fn live(&self) -> bool {
        false
    }

    /// The next event within `timeout`, or `Ok(None)` when none came (live sources only).
    fn wait(&mut self, _timeout: Duration) -> io::Result<Option<Event>> {
        Ok(None)
    }

    /// Gives the terminal back and stops until resumed (Ctrl-Z; live sources only), then
    /// takes it again. Returns whether the screen must be drawn afresh.
    fn suspend(&mut self) -> io::Result<bool> {
        Ok(false)
    }
}

/// A backend whose size the loop can set (a script's `<resize:…>`); real terminals resize
/// themselves.
pub trait Resizable {
    /// Sets the size, in cells.
    fn set_size(&mut self, cols: u16, rows: u16);
}

impl Resizable for TestBackend {
    fn set_size(&mut self, cols: u16, rows: u16) {
        self.resize(cols, rows);
    }
}

impl<W: io::Write> Resizable for ratatui::backend::CrosstermBackend<W> {
    fn set_size(&mut self, _: u16, _: u16) {}
}

impl<W: io::Write> Resizable for crate::wire::Wire<W> {
    fn set_size(&mut self, _: u16, _: u16) {}
}

/// Applies one event to the app (and, for resizes, the backend); returns what `update`
/// asks for.
pub fn apply<B: Backend + Resizable>(
    terminal: &mut Terminal<B>,
    app: &mut App,
    ev: Event,
) -> Result<Option<Effect>, B::Error> {
    Ok(match ev {
        Event::Key(k) => keymap::action_for(app, &k).and_then(|a| update(app, a)),
        Event::Click(col, row) => update(app, Action::AimThroughCell(col, row)),
        Event::Wheel(d) => update(app, Action::Zoom(if d > 0 { 1.25 } else { 0.8 })),
        Event::Resize(w, h) => {
            terminal.backend_mut().set_size(w, h);
            terminal.autoresize()?;
            update(app, Action::Resize(w, h))
        }
        Event::Tick(n) => update(app, Action::Tick(n)),
        Event::Dump => None,
    })
}

/// Runs until the app quits or the events end. `on_dump` is called with the drawn terminal
/// at each `Event::Dump`. A recording running in `session` is rewritten after a burst at
/// most every two seconds (a failure is said on the status line and ends it); the caller
/// writes it a last time when the loop is over (`Recording::stop`).
pub fn run<B, S>(
    terminal: &mut Terminal<B>,
    app: &mut App,
    events: &mut S,
    session: &mut Session,
    mut on_dump: impl FnMut(&Terminal<B>, &App),
) -> io::Result<()>
where
    B: Backend + Resizable,
    S: EventSource,
    B::Error: std::error::Error + Send + Sync + 'static,
{
    let err = io::Error::other;
    terminal.draw(|f| crate::ui::draw(f, app)).map_err(err)?;
    while let Some(first) = events.next(app.aim.animating)? {
        let mut next = Some(first);
        // Absorb a burst: apply everything already waiting, then draw once.
        while let Some(ev) = next {
            if ev == Event::Dump {
                terminal.draw(|f| crate::ui::draw(f, app)).map_err(err)?;
                on_dump(terminal, app);
                next = events.pending()?;
                continue;
            }
            let in_command = app.input.mode == Mode::Command;
            let effect = apply(terminal, app, ev).map_err(err)?;
            if let Some(rec) = &mut session.recording {
                rec.push(ev, in_command, app.input.mode == Mode::Command);
            }
            match effect {
                None => {}
                Some(Effect::Quit) => return Ok(()),
                // (The guard suspends; it is true when the screen must be drawn afresh.)
                Some(Effect::Suspend) if events.suspend()? => terminal.clear().map_err(err)?,
                Some(Effect::Suspend) => {}
                Some(Effect::Export { .. }) if session.read_only => say(
                    app,
                    ":export: a snapshot check writes no files (run the script with trisect script to export)".into(),
                    true,
                ),
                Some(Effect::Export { path, force }) => export(app, &path, force),
                Some(Effect::Record(request)) => record(app, session, request),
                Some(Effect::OpenScene(n)) => open_scene(terminal, app, events, session, n)?,
            }
            next = events.pending()?;
        }
        if let Some(rec) = &mut session.recording
            && let Err(e) = rec.flush()
        {
            say(app, e, true);
        }
        terminal.draw(|f| crate::ui::draw(f, app)).map_err(err)?;
    }
    Ok(())
}

fn say(app: &mut App, text: String, error: bool) {
    app.input.message = Some(Message { text, error });
}

/// `:record start FILE`, `:record stop`, `:record`: the command itself is left out of the
/// log (a replay does not record).
fn record(app: &mut App, session: &mut Session, request: RecordRequest) {
    let Some(rec) = &mut session.recording else {
        return say(app, NO_RECORDING.into(), true);
    };
    rec.drop_action();
    let result = match request {
        RecordRequest::Start { path, force } => rec.start(path.into(), force, false),
        RecordRequest::Stop => rec.stop(),
        RecordRequest::Status => Ok(rec.status()),
    };
    match result {
        Ok(m) => say(app, m, false),
        Err(e) => say(app, e, true),
    }
}

/// Carries out an effect in place, as for a script (a scene opens synchronously); false for
/// [`Effect::Quit`]. For tests and callers that drive `update` themselves.
pub fn perform(app: &mut App, effect: Effect) -> bool {
    match effect {
        Effect::Quit => return false,
        Effect::Suspend => {}
        Effect::Export { path, force } => export(app, &path, force),
        Effect::Record(_) => say(app, NO_RECORDING.into(), true),
        Effect::OpenScene(n) => {
            let (name, opts) = crate::app::scenes::request(app, n);
            match scene::open(&name, &opts, &Progress::new()) {
                Ok((world, _)) => app.install_scene(world, n),
                Err(e) => {
                    app.input.message =
                        Some(crate::app::Message { text: format!(":scene {n}: {e}"), error: true })
                }
            }
        }
    }
    true
}

/// Writes the walkthrough shown to `path`, and says so in the status line.
fn export(app: &mut App, path: &str, force: bool) {
    let fmt = app.number_format();
    match crate::walkthrough::export::export_to_file(app.world.scene(), &app.query, fmt, path, force) {
        Ok(m) => say(app, m, false),
        Err(e) => say(app, e, true),
    }
}

/// Opens scene `n` of the file and starts the viewer over on it; a failure or a cancel
/// leaves the scene shown as it was, with a message. A cancelled switch is left out of the
/// session's log (a replay opens in place and cannot cancel); the resizes that came meanwhile
/// are in it as one, after the switch, as the app learns them.
fn open_scene<B, S>(
    terminal: &mut Terminal<B>,
    app: &mut App,
    events: &mut S,
    session: &mut Session,
    n: usize,
) -> io::Result<()>
where
    B: Backend + Resizable,
    S: EventSource,
    B::Error: std::error::Error + Send + Sync + 'static,
{
    let (name, opts) = crate::app::scenes::request(app, n);
    let count = app.world.scene().document.scenes.len();
    let opened = open_beside(terminal, events, &name, &opts, |terminal, phase, fraction| {
        let pct = if fraction > 0.0 { format!(" {:.0} %", fraction * 100.0) } else { String::new() };
        app.input.message = Some(crate::app::Message {
            text: format!(
                "opening scene {n} ({}): {phase}{pct}… (q, Esc or Ctrl-C cancels)",
                crate::fmt::range(count, "scenes")
            ),
            error: false,
        });
        terminal.draw(|f| crate::ui::draw(f, app)).map(|_| ()).map_err(io::Error::other)
    })?;
    match opened {
        Some(Ok((world, _))) => app.install_scene(world, n),
        Some(Err(e)) => say(app, format!(":scene {n}: {e}"), true),
        None => {
            if let Some(rec) = &mut session.recording {
                rec.drop_action();
            }
            let shown = app.world.scene().document.scene.unwrap_or(0);
            say(app, format!("opening scene {n} cancelled: still showing scene {shown}"), false)
        }
    }
    // Resizes that came meanwhile: the terminal has them, the app learns them now.
    if let Ok(size) = terminal.size()
        && (size.width, size.height) != app.view.size
    {
        update(app, Action::Resize(size.width, size.height));
        if let Some(rec) = &mut session.recording {
            rec.push(Event::Resize(size.width, size.height), false, false);
        }
    }
    Ok(())
}

/// How often the progress is drawn while a scene opens beside the loop.
const PROGRESS_EVERY: Duration = Duration::from_millis(100);

/// Opens `name`: in place when the events are not live (scripts); otherwise on a thread of
/// its own, calling `show(terminal, phase, fraction)` as it goes, until it is done or a
/// cancel key comes (`None`: cancelled — the open stops at its next check; its result is
/// dropped). Resizes that arrive meanwhile resize the terminal.
pub fn open_beside<B, S>(
    terminal: &mut Terminal<B>,
    events: &mut S,
    name: &str,
    opts: &LoadOptions,
    mut show: impl FnMut(&mut Terminal<B>, &str, f64) -> io::Result<()>,
) -> io::Result<Option<crate::Result<(World, Timings)>>>
where
    B: Backend + Resizable,
    S: EventSource,
    B::Error: std::error::Error + Send + Sync + 'static,
{
    let progress = Progress::new();
    if !events.live() {
        return Ok(Some(scene::open(name, opts, &progress)));
    }
    let (tx, rx) = std::sync::mpsc::channel();
    let (name, opts, p) = (name.to_string(), *opts, progress.clone());
    std::thread::Builder::new().name("open".into()).spawn(move || {
        let _ = tx.send(scene::open(&name, &opts, &p));
    })?;
    loop {
        let (phase, fraction) = progress.read();
        show(terminal, &phase, fraction)?;
        match rx.try_recv() {
            Ok(Err(Error::Cancelled)) => return Ok(None),
            Ok(result) => return Ok(Some(result)),
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                return Err(io::Error::other("the open stopped without a result"));
            }
            Err(std::sync::mpsc::TryRecvError::Empty) => {}
        }
        match events.wait(PROGRESS_EVERY)? {
            Some(Event::Key(k)) if is_cancel(&k) => {
                progress.cancel();
                return Ok(None);
            }
            Some(Event::Resize(w, h)) => {
                terminal.backend_mut().set_size(w, h);
                terminal.autoresize().map_err(io::Error::other)?;
            }
            _ => {}
        }
    }
}

/// `q`, Esc and Ctrl-C stop an open.
fn is_cancel(k: &Key) -> bool {
    matches!(k.code, KeyCode::Esc)
        || (k.code == KeyCode::Char('q') && !k.mods.ctrl && !k.mods.alt)
        || (k.code == KeyCode::Char('c') && k.mods.ctrl)
}
