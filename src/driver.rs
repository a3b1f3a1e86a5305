//! The one loop body, generic over the ratatui backend and the event source: the interactive
//! viewer (crossterm events, the real terminal) and scripts (parsed keys, `TestBackend`) run
//! the very same code.

use std::io;

use ratatui::Terminal;
use ratatui::backend::{Backend, TestBackend};

use crate::app::{Action, App, keymap, update};
use crate::input::Key;

/// Something that happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Event {
    /// A key press.
    Key(Key),
    /// A mouse click at (column, row).
    Click(u16, u16),
    /// The mouse wheel: +1 up (zoom in), −1 down.
    Wheel(i8),
    /// The terminal is now this size.
    Resize(u16, u16),
    /// The animation clock advanced by N ticks.
    Tick(u32),
    /// Emit the current frame (scripts).
    Dump,
}

/// Where events come from.
pub trait EventSource {
    /// The next event, blocking as long as needed (while `animating`, no longer than the next
    /// tick). `Ok(None)` means the source is exhausted (end of script, terminal gone).
    fn next(&mut self, animating: bool) -> io::Result<Option<Event>>;

    /// An event that is already waiting, without blocking (used to absorb bursts before a
    /// redraw).
    fn pending(&mut self) -> io::Result<Option<Event>>;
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

/// Applies one event to the app (and, for resizes, the backend).
pub fn apply<B: Backend + Resizable>(
    terminal: &mut Terminal<B>,
    app: &mut App,
    ev: Event,
) -> Result<(), B::Error> {
    match ev {
        Event::Key(k) => {
            if let Some(a) = keymap::action_for(app, &k) {
                update(app, a);
            }
        }
        Event::Click(col, row) => update(app, Action::AimThroughCell(col, row)),
        Event::Wheel(d) => update(app, Action::Zoom(if d > 0 { 1.25 } else { 0.8 })),
        Event::Resize(w, h) => {
            terminal.backend_mut().set_size(w, h);
            terminal.autoresize()?;
            update(app, Action::Resize(w, h));
        }
        Event::Tick(n) => update(app, Action::Tick(n)),
        Event::Dump => {}
    }
    Ok(())
}

/// Runs until the app quits or the events end. `on_dump` is called with the drawn terminal
/// at each `Event::Dump`.
pub fn run<B, S>(
    terminal: &mut Terminal<B>,
    app: &mut App,
    events: &mut S,
    mut on_dump: impl FnMut(&Terminal<B>, &App),
) -> io::Result<()>
where
    B: Backend + Resizable,
    S: EventSource,
    B::Error: std::error::Error + Send + Sync + 'static,
{
    let err = io::Error::other;
    app.defer_opening = true;
    terminal.draw(|f| crate::ui::draw(f, app)).map_err(err)?;
    app.dirty = false;
    while let Some(first) = events.next(app.animating)? {
        let mut next = Some(first);
        // Absorb a burst: apply everything already waiting, then draw once.
        while let Some(ev) = next {
            if ev == Event::Dump {
                terminal.draw(|f| crate::ui::draw(f, app)).map_err(err)?;
                app.dirty = false;
                on_dump(terminal, app);
            } else {
                apply(terminal, app, ev).map_err(err)?;
                if app.opening.is_some() {
                    // A scene switch: its "opening…" line is drawn before the load blocks.
                    terminal.draw(|f| crate::ui::draw(f, app)).map_err(err)?;
                    app.open_pending();
                }
            }
            if app.quit {
                return Ok(());
            }
            next = events.pending()?;
        }
        if app.dirty {
            terminal.draw(|f| crate::ui::draw(f, app)).map_err(err)?;
            app.dirty = false;
        }
    }
    Ok(())
}
