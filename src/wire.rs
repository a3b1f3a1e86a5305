//! What a frame costs on the wire: the ratatui backend of the interactive viewer. ratatui's
//! diff says which cells changed; this writes them with as few bytes as it can, which is
//! what a slow SSH link feels (crossterm's own backend sets both colours whenever either
//! changes and moves the cursor with a full `CUP` after every gap):
//!
//! - a colour is sent only when it changes, the foreground and the background each on its
//!   own, and the foreground not at all for a cell that does not show it (a space, or a half
//!   block whose two halves have the same colour, which is written as a space);
//! - a half block is written as `▀` or `▄`, and a cell of one colour as a space or `█`,
//!   whichever keeps more of the colours already set;
//! - a short gap on the same row is crossed with `CUF` (`ESC [ n C`), a longer one with `CUP`;
//! - every frame ends with the attributes reset, so that nothing leaks into the shell.
//!
//! [`encode`] is the pure part (cells in, bytes out), tested against a model terminal.

use std::io::{self, Write};

use ratatui::backend::{Backend, ClearType, CrosstermBackend, WindowSize};
use ratatui::buffer::Cell;
use ratatui::layout::{Position, Size};
use ratatui::style::{Color, Modifier};

/// The viewer's backend: [`encode`] for drawing, crossterm for everything else.
pub struct Wire<W: Write> {
    inner: CrosstermBackend<W>,
    buf: Vec<u8>,
    pacing: Pacing,
    written: u64,
}

/// Whether a frame waits until the terminal has shown the one before.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Pacing {
    /// Never (tests writing to a buffer).
    Off,
    /// Yes: `sent` once a frame has gone out (the first has nothing to wait for),
    /// `answered` once the terminal has answered a query.
    On { sent: bool, answered: bool },
}

impl<W: Write> Wire<W> {
    /// A backend writing to `out`.
    pub fn new(out: W) -> Wire<W> {
        Wire { inner: CrosstermBackend::new(out), buf: Vec::new(), pacing: Pacing::Off, written: 0 }
    }

    /// Frames are paced by the terminal (the interactive viewer on stdout): before a frame
    /// is written, a cursor-position query goes out and its answer is awaited. The answer
    /// comes back only once the terminal has read everything before it, so at most one
    /// frame is ever on its way: over a slow link the keys typed meanwhile are applied
    /// together and only the newest state is drawn (without this, an SSH connection buffers
    /// frame after frame and the screen falls seconds behind the keys). A terminal that
    /// never answers turns pacing off after one timeout.
    pub fn paced(mut self) -> Wire<W> {
        self.pacing = Pacing::On { sent: false, answered: false };
        self
    }

    /// Waits (at most crossterm's two seconds) until the terminal has shown what was sent.
    fn wait_for_terminal(&mut self) {
        let Pacing::On { sent, answered } = &mut self.pacing else { return };
        if !std::mem::replace(sent, true) {
            return; // nothing sent yet
        }
        match ratatui::crossterm::cursor::position() {
            Ok(_) => *answered = true,
            // A slow link can take longer than the timeout; a terminal that never answered
            // does not answer.
            Err(_) if !*answered => self.pacing = Pacing::Off,
            Err(_) => {}
        }
    }

    /// The bytes the frames drawn so far took (what a link carries; the tests' and the
    /// benchmarks' measure).
    pub fn written(&self) -> u64 {
        self.written
    }
}

/// The attributes that show on a space (a space with any other attribute looks the same
/// whatever its foreground).
const SHOWS_ON_SPACE: Modifier = Modifier::UNDERLINED.union(Modifier::REVERSED).union(Modifier::CROSSED_OUT);

/// What the terminal has now, as far as the bytes written so far say.
struct Pen {
    fg: Color,
    bg: Color,
    modifier: Modifier,
    /// Where the next character goes, when known.
    at: Option<(u16, u16)>,
}

/// Appends the bytes that draw `cells` (ratatui's diff: positions and cells, in row order)
/// to `out`, starting from reset attributes and an unknown cursor, ending with the attributes
/// reset; nothing at all for no cells.
pub fn encode<'a>(cells: impl Iterator<Item = (u16, u16, &'a Cell)>, out: &mut Vec<u8>) {
    let mut pen = Pen { fg: Color::Reset, bg: Color::Reset, modifier: Modifier::empty(), at: None };
    let start = out.len();
    for (x, y, cell) in cells {
        move_to(&mut pen, x, y, out);
        if cell.modifier != pen.modifier {
            set_modifier(&mut pen, cell.modifier, out);
        }
        let (symbol, fg, bg) = choose(&pen, cell);
        let fg_shows = symbol != " " || cell.modifier.intersects(SHOWS_ON_SPACE);
        let fg = (fg_shows && fg != pen.fg).then_some(fg);
        let bg = (bg != pen.bg).then_some(bg);
        set_colors(&mut pen, fg, bg, out);
        out.extend_from_slice(symbol.as_bytes());
        let width = unicode_width(symbol);
        pen.at = Some((x.saturating_add(width), y));
    }
    // Nothing changed: nothing to send.
    if out.len() > start {
        out.extend_from_slice(b"\x1b[0m");
    }
}

/// The cell as written: a half block shows two colours, one as the foreground and one as the
/// background, and either way round (`▀` or `▄`) looks the same; a half block whose halves
/// match is a space. The way that needs the fewest colour changes from the pen is taken.
fn choose<'a>(pen: &Pen, cell: &'a Cell) -> (&'a str, Color, Color) {
    let symbol = cell.symbol();
    let plain = !cell.modifier.intersects(SHOWS_ON_SPACE);
    let halves = match symbol {
        "▀" if plain => Some((cell.fg, cell.bg)),
        "▄" if plain => Some((cell.bg, cell.fg)),
        " " if plain => Some((cell.bg, cell.bg)),
        _ => None,
    };
    let Some((top, bottom)) = halves else { return (symbol, cell.fg, cell.bg) };
    // The default colours are two different colours (the terminal's foreground and its
    // background): they cannot change sides.
    if top == Color::Reset || bottom == Color::Reset {
        return if symbol == " " { (" ", pen.fg, cell.bg) } else { (symbol, cell.fg, cell.bg) };
    }
    if top == bottom {
        // One colour: a space in the background, or a full block in the foreground when that
        // is the colour already set (a grid line's cell amid the background).
        return if pen.bg != top && pen.fg == top { ("█", top, pen.bg) } else { (" ", pen.fg, top) };
    }
    let cost = |fg: Color, bg: Color| usize::from(fg != pen.fg) + usize::from(bg != pen.bg);
    if cost(bottom, top) < cost(top, bottom) { ("▄", bottom, top) } else { ("▀", top, bottom) }
}

/// Display width of a cell's symbol (ratatui gives wide characters one cell and skips the
/// next).
fn unicode_width(s: &str) -> u16 {
    use unicode_width::UnicodeWidthStr;
    s.width().max(1).min(u16::MAX as usize) as u16
}

fn move_to(pen: &mut Pen, x: u16, y: u16, out: &mut Vec<u8>) {
    match pen.at {
        Some((cx, cy)) if cy == y && cx == x => {}
        // Forward on the same row: `ESC [ n C` is shorter than `ESC [ row ; col H`.
        Some((cx, cy)) if cy == y && cx + 1 == x => out.extend_from_slice(b"\x1b[C"),
        Some((cx, cy)) if cy == y && cx < x => {
            let _ = write!(out, "\x1b[{}C", x - cx);
        }
        _ => {
            let _ = write!(out, "\x1b[{};{}H", y + 1, x + 1);
        }
    }
    pen.at = Some((x, y));
}

fn set_modifier(pen: &mut Pen, to: Modifier, out: &mut Vec<u8>) {
    let removed = pen.modifier - to;
    if !removed.is_empty() {
        // Turning attributes off one by one has pitfalls (22 ends bold and dim together):
        // reset and set what stays. A reset also resets the colours.
        out.extend_from_slice(b"\x1b[0m");
        pen.modifier = Modifier::empty();
        pen.fg = Color::Reset;
        pen.bg = Color::Reset;
    }
    let added = to - pen.modifier;
    for (m, code) in [
        (Modifier::BOLD, 1),
        (Modifier::DIM, 2),
        (Modifier::ITALIC, 3),
        (Modifier::UNDERLINED, 4),
        (Modifier::SLOW_BLINK, 5),
        (Modifier::RAPID_BLINK, 6),
        (Modifier::REVERSED, 7),
        (Modifier::HIDDEN, 8),
        (Modifier::CROSSED_OUT, 9),
    ] {
        if added.contains(m) {
            let _ = write!(out, "\x1b[{code}m");
        }
    }
    pen.modifier = to;
}

fn set_colors(pen: &mut Pen, fg: Option<Color>, bg: Option<Color>, out: &mut Vec<u8>) {
    if fg.is_none() && bg.is_none() {
        return;
    }
    out.extend_from_slice(b"\x1b[");
    if let Some(c) = fg {
        color_params(c, false, out);
        pen.fg = c;
    }
    if let Some(c) = bg {
        if fg.is_some() {
            out.push(b';');
        }
        color_params(c, true, out);
        pen.bg = c;
    }
    out.push(b'm');
}

/// The SGR parameters of a colour (`38;2;r;g;b`, `48;5;n`, `31`, `49` …).
fn color_params(c: Color, bg: bool, out: &mut Vec<u8>) {
    let base: u8 = if bg { 40 } else { 30 };
    let named = |n: u8, bright: bool| if bright { base + 60 + n } else { base + n };
    let _ = match c {
        Color::Reset => write!(out, "{}", base + 9),
        Color::Black => write!(out, "{}", named(0, false)),
        Color::Red => write!(out, "{}", named(1, false)),
        Color::Green => write!(out, "{}", named(2, false)),
        Color::Yellow => write!(out, "{}", named(3, false)),
        Color::Blue => write!(out, "{}", named(4, false)),
        Color::Magenta => write!(out, "{}", named(5, false)),
        Color::Cyan => write!(out, "{}", named(6, false)),
        Color::Gray => write!(out, "{}", named(7, false)),
        Color::DarkGray => write!(out, "{}", named(0, true)),
        Color::LightRed => write!(out, "{}", named(1, true)),
        Color::LightGreen => write!(out, "{}", named(2, true)),
        Color::LightYellow => write!(out, "{}", named(3, true)),
        Color::LightBlue => write!(out, "{}", named(4, true)),
        Color::LightMagenta => write!(out, "{}", named(5, true)),
        Color::LightCyan => write!(out, "{}", named(6, true)),
        Color::White => write!(out, "{}", named(7, true)),
        Color::Indexed(n) => write!(out, "{};5;{n}", base + 8),
        Color::Rgb(r, g, b) => write!(out, "{};2;{r};{g};{b}", base + 8),
    };
}

impl<W: Write> Backend for Wire<W> {
    type Error = io::Error;

    fn draw<'a, I>(&mut self, content: I) -> io::Result<()>
    where
        I: Iterator<Item = (u16, u16, &'a Cell)>,
    {
        self.wait_for_terminal();
        self.buf.clear();
        encode(content, &mut self.buf);
        self.written += self.buf.len() as u64;
        self.inner.write_all(&self.buf)
    }

    fn hide_cursor(&mut self) -> io::Result<()> {
        self.inner.hide_cursor()
    }

    fn show_cursor(&mut self) -> io::Result<()> {
        self.inner.show_cursor()
    }

    fn get_cursor_position(&mut self) -> io::Result<Position> {
        self.inner.get_cursor_position()
    }

    fn set_cursor_position<P: Into<Position>>(&mut self, position: P) -> io::Result<()> {
        self.inner.set_cursor_position(position)
    }

    fn clear(&mut self) -> io::Result<()> {
        self.inner.clear()
    }

    fn clear_region(&mut self, clear_type: ClearType) -> io::Result<()> {
        self.inner.clear_region(clear_type)
    }

    fn size(&self) -> io::Result<Size> {
        self.inner.size()
    }

    fn window_size(&mut self) -> io::Result<WindowSize> {
        self.inner.window_size()
    }

    fn flush(&mut self) -> io::Result<()> {
        Backend::flush(&mut self.inner)
    }
}

/// What each action's frame costs on the wire: the viewer drawn through [`Wire`] into
/// memory at its size, a first full frame, then one frame per action, and the bytes each
/// took. The byte budgets of a slow link are measured with it (tests, `cargo bench --bench
/// wire`).
pub fn frame_costs(app: &mut crate::app::App, actions: &[crate::app::Action]) -> io::Result<Vec<u64>> {
    use ratatui::{Terminal, TerminalOptions, Viewport};
    let area = ratatui::layout::Rect::new(0, 0, app.view.size.0, app.view.size.1);
    let mut term =
        Terminal::with_options(Wire::new(io::sink()), TerminalOptions { viewport: Viewport::Fixed(area) })?;
    term.draw(|f| crate::ui::draw(f, app))?;
    let mut out = Vec::with_capacity(actions.len());
    for a in actions {
        let before = term.backend().written();
        crate::app::update(app, a.clone());
        term.draw(|f| crate::ui::draw(f, app))?;
        out.push(term.backend().written() - before);
    }
    Ok(out)
}

#[cfg(test)]
mod tests;
