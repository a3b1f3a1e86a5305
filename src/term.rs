//! The only module that touches the real terminal: raw mode, the alternate screen, mouse
//! capture, crossterm events, and restoring all of it on quit, on error, on panic and on
//! SIGTERM/SIGINT/SIGHUP (an SSH connection that drops).

use std::io::{self, IsTerminal, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use ratatui::crossterm::cursor::Show;
use ratatui::crossterm::event::{
    self, DisableMouseCapture, EnableMouseCapture, Event as CtEvent, KeyCode as CtKey, KeyEventKind,
    KeyModifiers, MouseButton, MouseEventKind,
};
use ratatui::crossterm::execute;
use ratatui::crossterm::terminal::{LeaveAlternateScreen, disable_raw_mode};

use crate::app::{App, AppOptions, TICKS_PER_SECOND};
use crate::driver::{self, Event, EventSource};
use crate::error::{Error, Result};
use crate::input::{Key, KeyCode, Mods};
use crate::render::{ColorMode, Rgb};
use crate::scene::{LoadOptions, World};
use crate::ui::theme::Background;

/// Frames per second of the animation in a live terminal.
pub const ANIMATION_FPS: u32 = 10;

/// Set once the terminal is in raw mode, so that the signal thread knows to restore it.
static ACTIVE: AtomicBool = AtomicBool::new(false);

/// Puts the terminal back: mouse capture off, alternate screen left, raw mode off, cursor
/// shown. Safe to call more than once and from any thread.
pub fn restore() {
    if ACTIVE.swap(false, Ordering::SeqCst) {
        let mut out = io::stdout();
        // The cursor's visibility is not part of the alternate screen: a signal that ends the
        // process before the terminal is dropped would otherwise leave the shell without one.
        // Errors are ignored (ratatui::restore would print them): a terminal that hung up
        // cannot be restored, and the one line that says why comes from the caller.
        let _ = execute!(out, DisableMouseCapture, Show, LeaveAlternateScreen);
        let _ = disable_raw_mode();
        let _ = out.flush();
    }
}

/// Raw mode, the alternate screen, mouse capture and a hidden cursor: the viewer's terminal
/// (at start and after a suspend).
fn take_terminal() -> io::Result<()> {
    use ratatui::crossterm::cursor::Hide;
    use ratatui::crossterm::terminal::{EnterAlternateScreen, enable_raw_mode};
    enable_raw_mode()?;
    ACTIVE.store(true, Ordering::SeqCst);
    execute!(io::stdout(), EnterAlternateScreen, EnableMouseCapture, Hide)
}

/// Restores the terminal and exits when SIGTERM, SIGINT or SIGHUP arrives. A thread blocks
/// on the signals, so an idle viewer gets no wake-ups.
fn watch_signals() -> io::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGTERM, SIGINT, SIGHUP])?;
    std::thread::Builder::new().name("signals".into()).spawn(move || {
        if let Some(sig) = signals.forever().next() {
            crate::fsx::remove_temps();
            restore();
            std::process::exit(128 + sig);
        }
    })?;
    Ok(())
}

/// Restores what it can and exits when the terminal hangs up (POLLHUP on stdin), as on
/// SIGHUP: when the viewer is not its terminal's controlling process no SIGHUP comes, and
/// crossterm could stay blocked in a read of the dead terminal. The thread blocks in poll(2)
/// asking for no input, so it never wakes while the terminal is there.
fn watch_hangup() -> io::Result<()> {
    use std::os::fd::AsRawFd;
    let fd = io::stdin().as_raw_fd();
    std::thread::Builder::new().name("hangup".into()).spawn(move || {
        loop {
            let mut p = libc::pollfd { fd, events: 0, revents: 0 };
            // SAFETY: one valid pollfd; stdin stays open for the life of the process.
            let r = unsafe { libc::poll(&mut p, 1, -1) };
            if r > 0 && p.revents & (libc::POLLHUP | libc::POLLERR | libc::POLLNVAL) != 0 {
                restore();
                std::process::exit(128 + libc::SIGHUP);
            }
            if r < 0 && io::Error::last_os_error().kind() != io::ErrorKind::Interrupted {
                return;
            }
        }
    })?;
    Ok(())
}

/// Terminal events from crossterm, with animation ticks from a clock.
struct TerminalEvents {
    last_tick: Instant,
}

impl TerminalEvents {
    fn tick_period() -> Duration {
        Duration::from_secs(1) / TICKS_PER_SECOND
    }

    /// How often the animation draws: the clock still runs at [`TICKS_PER_SECOND`] (the
    /// ray turns as fast), but a frame takes every tick that came since the last one, so
    /// that the animation costs a slow link about a third of the bytes.
    fn frame_period() -> Duration {
        Duration::from_secs(1) / ANIMATION_FPS
    }

    fn convert(ev: CtEvent) -> Option<Event> {
        match ev {
            CtEvent::Key(k) if k.kind != KeyEventKind::Release => {
                convert_key(k.code, k.modifiers).map(Event::Key)
            }
            CtEvent::Mouse(m) => match m.kind {
                MouseEventKind::Down(MouseButton::Left) => Some(Event::Click(m.column, m.row)),
                MouseEventKind::ScrollUp => Some(Event::Wheel(1)),
                MouseEventKind::ScrollDown => Some(Event::Wheel(-1)),
                _ => None,
            },
            CtEvent::Resize(w, h) => Some(Event::Resize(w, h)),
            _ => None,
        }
    }
}

impl EventSource for TerminalEvents {
    fn next(&mut self, animating: bool) -> io::Result<Option<Event>> {
        loop {
            if animating {
                let period = Self::tick_period();
                let due = self.last_tick + Self::frame_period().max(period);
                let now = Instant::now();
                if now >= due {
                    let n = (now - self.last_tick).as_nanos() / period.as_nanos();
                    self.last_tick += period * n as u32;
                    return Ok(Some(Event::Tick(n.min(u32::MAX as u128) as u32)));
                }
                if !event::poll(due - now)? {
                    continue;
                }
            } else {
                self.last_tick = Instant::now();
            }
            // Blocks when idle: no timer, no CPU. A terminal that goes away returns an error
            // here and ends the loop instead of spinning (crossterm's `use-dev-tty` source;
            // the default one retried the failing read forever).
            if let Some(ev) = Self::convert(event::read()?) {
                return Ok(Some(ev));
            }
        }
    }

    fn live(&self) -> bool {
        true
    }

    fn wait(&mut self, timeout: Duration) -> io::Result<Option<Event>> {
        let until = Instant::now() + timeout;
        loop {
            let left = until.saturating_duration_since(Instant::now());
            if !event::poll(left)? {
                return Ok(None);
            }
            if let Some(ev) = Self::convert(event::read()?) {
                return Ok(Some(ev));
            }
        }
    }

    fn suspend(&mut self) -> io::Result<bool> {
        restore();
        // The shell's job control stops the viewer here, and `fg` continues it (in a
        // process group without one, the signal is discarded and the viewer goes on).
        // SAFETY: raise(3) on this process.
        unsafe { libc::raise(libc::SIGTSTP) };
        take_terminal()?;
        self.last_tick = Instant::now();
        Ok(true)
    }

    fn pending(&mut self) -> io::Result<Option<Event>> {
        // Not zero: crossterm's poll(2) source then returns without looking at the events it
        // has already parsed, and a burst would be drawn key by key. A millisecond returns at
        // once while events are queued.
        while event::poll(Duration::from_millis(1))? {
            if let Some(ev) = Self::convert(event::read()?) {
                return Ok(Some(ev));
            }
        }
        Ok(None)
    }
}

fn convert_key(code: CtKey, m: KeyModifiers) -> Option<Key> {
    let mut mods = Mods {
        ctrl: m.contains(KeyModifiers::CONTROL),
        alt: m.contains(KeyModifiers::ALT),
        shift: m.contains(KeyModifiers::SHIFT),
    };
    let code = match code {
        CtKey::Char(c) => {
            mods.shift = false; // the character already says it
            KeyCode::Char(c)
        }
        CtKey::Enter => KeyCode::Enter,
        CtKey::Esc => KeyCode::Esc,
        CtKey::Tab => KeyCode::Tab,
        CtKey::BackTab => {
            mods.shift = false;
            KeyCode::BackTab
        }
        CtKey::Backspace => KeyCode::Backspace,
        CtKey::Delete => KeyCode::Delete,
        CtKey::Insert => KeyCode::Insert,
        CtKey::Left => KeyCode::Left,
        CtKey::Right => KeyCode::Right,
        CtKey::Up => KeyCode::Up,
        CtKey::Down => KeyCode::Down,
        CtKey::Home => KeyCode::Home,
        CtKey::End => KeyCode::End,
        CtKey::PageUp => KeyCode::PageUp,
        CtKey::PageDown => KeyCode::PageDown,
        CtKey::F(n) => KeyCode::F(n),
        _ => return None,
    };
    Some(Key { code, mods })
}

/// `TRISECT_THEME` (`dark` or `light`), if set.
fn theme_from_env() -> Result<Option<Background>> {
    match std::env::var("TRISECT_THEME") {
        Ok(v) if !v.trim().is_empty() => Background::parse(&v).map(Some).ok_or_else(|| {
            Error::Usage(format!("TRISECT_THEME: '{}' is not dark or light", crate::safe::safe(&v)))
        }),
        _ => Ok(None),
    }
}

/// The background from rxvt's `COLORFGBG` (`15;0`: light text on a dark background): the
/// last field is the background's colour number.
pub fn colorfgbg(v: &str) -> Option<Background> {
    let bg: u8 = v.rsplit(';').next()?.trim().parse().ok()?;
    Some(if matches!(bg, 7 | 9..=15) { Background::Light } else { Background::Dark })
}

/// Asks the terminal for its background colour (OSC 11) and waits for the answer, fenced by
/// a device-attributes query (DA1) that every terminal answers: a terminal that does not
/// know OSC 11 answers only the second, and the wait ends then (the timeout is for one that
/// answers neither). Works over SSH (the queries travel with the output). Must run before
/// anything else reads the terminal's input.
fn query_background(timeout: Duration) -> Option<Rgb> {
    use std::os::fd::AsRawFd;
    let mut out = io::stdout();
    out.write_all(b"\x1b]11;?\x07\x1b[c").ok()?;
    out.flush().ok()?;
    let fd = io::stdin().as_raw_fd();
    let deadline = Instant::now() + timeout;
    let mut got: Vec<u8> = Vec::new();
    while !answered_da1(&got) && got.len() < 4096 {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            break;
        }
        let mut p = libc::pollfd { fd, events: libc::POLLIN, revents: 0 };
        // SAFETY: one valid pollfd.
        if unsafe { libc::poll(&mut p, 1, left.as_millis().max(1) as libc::c_int) } <= 0 {
            break;
        }
        let mut buf = [0u8; 512];
        // SAFETY: reads into a buffer of the given length.
        let n = unsafe { libc::read(fd, buf.as_mut_ptr().cast(), buf.len()) };
        if n <= 0 {
            break;
        }
        got.extend_from_slice(&buf[..n as usize]);
    }
    parse_osc11(&got)
}

/// Whether `b` holds a DA1 answer (`ESC [ ? digits and semicolons c`).
fn answered_da1(b: &[u8]) -> bool {
    (0..b.len()).any(|i| {
        b[i..].starts_with(b"\x1b[?")
            && b[i + 3..].iter().find(|c| !(c.is_ascii_digit() || **c == b';')) == Some(&b'c')
    })
}

/// The colour of an OSC 11 answer (`ESC ] 11 ; rgb:RRRR/GGGG/BBBB` ended by BEL or ST; one
/// to four hex digits a component).
pub fn parse_osc11(b: &[u8]) -> Option<Rgb> {
    let s = String::from_utf8_lossy(b);
    let body = s.split("\x1b]11;").nth(1)?;
    let rgb = body.strip_prefix("rgb:")?;
    let end = rgb.find(['\x07', '\x1b']).unwrap_or(rgb.len());
    let parts: Vec<&str> = rgb[..end].split('/').collect();
    let [r, g, b] = parts.as_slice() else { return None };
    let comp = |h: &str| -> Option<u8> {
        if h.is_empty() || h.len() > 4 {
            return None;
        }
        let v = u32::from_str_radix(h, 16).ok()?;
        let max = (1u32 << (4 * h.len())) - 1;
        Some(((v * 255 + max / 2) / max) as u8)
    };
    Some(Rgb(comp(r)?, comp(g)?, comp(b)?))
}

/// The colour depth the environment asks for.
pub fn detect_color() -> ColorMode {
    let colorterm = std::env::var("COLORTERM").ok();
    let term = std::env::var("TERM").ok();
    let no_color = std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty());
    ColorMode::detect(colorterm.as_deref(), term.as_deref(), no_color)
}

/// Takes the terminal, opens the scene (its progress on screen; `q`, Esc or Ctrl-C cancel and
/// leave) and runs the viewer until quit.
pub fn run_interactive(
    name: &str,
    load_opts: &LoadOptions,
    theme: Option<Background>,
    config: Option<&std::path::Path>,
    record: Option<&std::path::Path>,
) -> Result<()> {
    // A config that cannot be used is said (here, and on the status line) and the viewer
    // starts with the defaults.
    let config_path = config;
    let (config, config_error) = match crate::config::for_viewer(config_path) {
        Ok(c) => (c, None),
        Err(e) => {
            eprintln!("trisect: config {e}; starting with the defaults");
            // The status line puts what is wrong first: the path may not fit.
            (
                crate::config::Config::default(),
                Some(format!("config: {} ({}); defaults used", e.message, e.place)),
            )
        }
    };
    let configured = match theme {
        Some(t) => Some(t),
        None => theme_from_env()?.or(config.theme),
    };
    if name == "-" {
        return Err(Error::Usage(
            "the viewer reads its keys from the terminal: give it a file, not stdin (-); `trisect inspect -` and `trisect script -` read a scene from stdin".into(),
        ));
    }
    if let Some(path) = record {
        crate::recording::may_replace(path)?;
    }
    if !io::stdout().is_terminal() || !io::stdin().is_terminal() {
        return Err(Error::Usage(
            "the viewer needs a terminal; use `trisect script` for headless frames or `trisect cast` for numbers".into(),
        ));
    }
    // The file a replay must be given (--config): the one read, if it was.
    let config_file = crate::config::locate(config_path)
        .filter(|(p, _)| config_error.is_none() && p.is_file())
        .map(|(p, _)| p);
    crate::fsx::on_signal(restore);
    // A panic restores the terminal before the message is printed.
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        restore();
        previous(info);
    }));
    watch_signals().map_err(|e| Error::io("signals", e))?;
    watch_hangup().map_err(|e| Error::io("terminal", e))?;
    take_terminal().map_err(|e| Error::io("terminal", e))?;
    // Asked before anything reads events, so that the answer is not taken for keys.
    let theme = configured
        .or_else(|| query_background(Duration::from_millis(1000)).map(Background::of))
        .or_else(|| std::env::var("COLORFGBG").ok().and_then(|v| colorfgbg(&v)))
        .unwrap_or_default();
    let mut terminal = ratatui::Terminal::new(crate::wire::Wire::new(io::stdout()).paced())
        .map_err(|e| Error::io("terminal", e))?;
    let mut events = TerminalEvents { last_tick: Instant::now() };
    let mut opened: Option<Result<World>> = None;
    let mut session = driver::Session::default();
    let result = (|| -> io::Result<()> {
        let shown = crate::safe::safe(name).to_string();
        let world =
            match driver::open_beside(&mut terminal, &mut events, name, load_opts, |t, phase, fraction| {
                t.draw(|f| crate::ui::draw_opening(f, &shown, phase, fraction))
                    .map(|_| ())
                    .map_err(io::Error::other)
            })? {
                None => return Ok(()), // cancelled: leave quietly
                Some(Err(e)) => {
                    opened = Some(Err(e));
                    return Ok(());
                }
                Some(Ok((world, _))) => world,
            };
        let size = terminal.size()?;
        let opts = AppOptions {
            size: (size.width, size.height),
            color: config.color.unwrap_or_else(detect_color),
            theme,
            clock: true,
            load: *load_opts,
            cells: config.cells,
            colors: config.colors,
        };
        let mut recording = crate::recording::Recording::new(crate::recording::Replay {
            scene: name.to_string(),
            scene_index: load_opts.scene,
            max_triangles: load_opts.max_triangles,
            allow_outside_uris: load_opts.allow_outside_uris,
            size: opts.size,
            color: opts.color,
            config: config_file.clone(),
        });
        let mut app = App::new(world, opts);
        app.keymap = config.keymap.clone();
        if let Some(line) = &config_error {
            app.input.message = Some(crate::app::Message { text: line.clone(), error: true });
        }
        if let Some(path) = record {
            recording.start(path.to_path_buf(), true, true).map_err(io::Error::other)?;
        }
        session.recording = Some(recording);
        if std::env::var_os("TRISECT_DEBUG_PANIC").is_some() {
            // A hidden trigger for the terminal-restore tests, after a first frame (which
            // hides the cursor) as a panic in the loop would be.
            terminal.draw(|f| crate::ui::draw(f, &app))?;
            panic!("debug panic requested by TRISECT_DEBUG_PANIC");
        }
        driver::run(&mut terminal, &mut app, &mut events, &mut session, |_, _| {})
    })();
    restore();
    // A recording still running is written now, and said.
    if let Some(rec) = &mut session.recording
        && rec.running()
    {
        match rec.stop() {
            Ok(said) => eprintln!("trisect: {said}"),
            Err(e) => eprintln!("trisect: {e}"),
        }
    }
    if result.is_err() {
        // The terminal failed (it hung up): dropping it would try to show the cursor again
        // and print that this failed too.
        std::mem::forget(terminal);
    }
    result.map_err(|e| Error::io("terminal", e))?;
    match opened {
        Some(Err(e)) => Err(e),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn background_answers_are_read() {
        assert_eq!(parse_osc11(b"\x1b]11;rgb:ffff/ffff/ffff\x1b\\\x1b[?62;22c"), Some(Rgb(255, 255, 255)));
        assert_eq!(parse_osc11(b"\x1b]11;rgb:1e/1e/2a\x07"), Some(Rgb(30, 30, 42)));
        assert_eq!(parse_osc11(b"\x1b]11;rgb:f/0/8\x07"), Some(Rgb(255, 0, 136)));
        assert_eq!(parse_osc11(b"\x1b[?62;22c"), None);
        assert_eq!(parse_osc11(b"\x1b]11;rgb:zz/00/00\x07"), None);
        assert!(answered_da1(b"\x1b]11;rgb:0/0/0\x07\x1b[?62;22c"));
        assert!(!answered_da1(b"\x1b]11;rgb:0/0/0\x07\x1b[?62;2"));
        assert_eq!(colorfgbg("15;0"), Some(Background::Dark));
        assert_eq!(colorfgbg("0;default;15"), Some(Background::Light));
        assert_eq!(colorfgbg("x"), None);
    }
}
