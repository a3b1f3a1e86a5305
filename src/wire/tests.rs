use ratatui::buffer::Buffer;
use ratatui::layout::Rect;

use super::*;
use crate::rng::SplitMix64;

/// A model terminal: what each cell shows (symbol, the foreground when it shows, background,
/// attributes) after a stream of the escapes [`encode`] writes.
#[derive(Clone)]
struct Model {
    w: u16,
    cells: Vec<(String, Color, Color, Modifier)>,
    x: u16,
    y: u16,
    fg: Color,
    bg: Color,
    modifier: Modifier,
}

impl Model {
    fn new(w: u16, h: u16) -> Model {
        let blank = (" ".to_string(), Color::Reset, Color::Reset, Modifier::empty());
        Model {
            w,
            cells: vec![blank; w as usize * h as usize],
            x: 0,
            y: 0,
            fg: Color::Reset,
            bg: Color::Reset,
            modifier: Modifier::empty(),
        }
    }

    fn feed(&mut self, bytes: &[u8]) {
        let s = std::str::from_utf8(bytes).expect("UTF-8");
        let mut chars = s.chars().peekable();
        while let Some(c) = chars.next() {
            if c != '\x1b' {
                let i = self.y as usize * self.w as usize + self.x as usize;
                self.cells[i] = (c.to_string(), self.fg, self.bg, self.modifier);
                self.x += 1;
                continue;
            }
            assert_eq!(chars.next(), Some('['), "only CSI sequences");
            let mut params = String::new();
            let f = loop {
                let c = chars.next().expect("a complete sequence");
                if c.is_ascii_alphabetic() {
                    break c;
                }
                params.push(c);
            };
            let nums: Vec<u16> = params.split(';').map(|p| p.parse().unwrap_or(0)).collect();
            match f {
                'H' => {
                    self.y = nums[0] - 1;
                    self.x = nums[1] - 1;
                }
                'C' => self.x += nums[0].max(1),
                'm' => self.sgr(&nums),
                other => panic!("unexpected CSI {other}"),
            }
        }
    }

    fn sgr(&mut self, p: &[u16]) {
        let mut i = 0;
        while i < p.len() {
            let named = |n: u16| {
                [
                    Color::Black,
                    Color::Red,
                    Color::Green,
                    Color::Yellow,
                    Color::Blue,
                    Color::Magenta,
                    Color::Cyan,
                    Color::Gray,
                ][n as usize]
            };
            let bright = |n: u16| {
                [
                    Color::DarkGray,
                    Color::LightRed,
                    Color::LightGreen,
                    Color::LightYellow,
                    Color::LightBlue,
                    Color::LightMagenta,
                    Color::LightCyan,
                    Color::White,
                ][n as usize]
            };
            let extended = |i: &mut usize| -> Color {
                if p[*i + 1] == 5 {
                    *i += 2;
                    Color::Indexed(p[*i] as u8)
                } else {
                    *i += 4;
                    Color::Rgb(p[*i - 2] as u8, p[*i - 1] as u8, p[*i] as u8)
                }
            };
            match p[i] {
                0 => {
                    self.fg = Color::Reset;
                    self.bg = Color::Reset;
                    self.modifier = Modifier::empty();
                }
                1 => self.modifier |= Modifier::BOLD,
                2 => self.modifier |= Modifier::DIM,
                3 => self.modifier |= Modifier::ITALIC,
                4 => self.modifier |= Modifier::UNDERLINED,
                7 => self.modifier |= Modifier::REVERSED,
                9 => self.modifier |= Modifier::CROSSED_OUT,
                n @ 30..=37 => self.fg = named(n - 30),
                38 => self.fg = extended(&mut i),
                39 => self.fg = Color::Reset,
                n @ 40..=47 => self.bg = named(n - 40),
                48 => self.bg = extended(&mut i),
                49 => self.bg = Color::Reset,
                n @ 90..=97 => self.fg = bright(n - 90),
                n @ 100..=107 => self.bg = bright(n - 100),
                n => panic!("unexpected SGR {n}"),
            }
            i += 1;
        }
    }

    /// What a person sees in cell `i`: the symbol, the foreground only where it shows.
    fn seen(&self, i: usize) -> (String, Option<String>, String, Modifier) {
        let (s, fg, bg, m) = self.cells[i].clone();
        seen(&s, fg, bg, m)
    }
}

/// What a person sees: half blocks, full blocks and spaces by the colours of their two
/// halves, anything else by its symbol, its background and its foreground where that shows.
/// The default colour is named by its side (the terminal's foreground and background differ).
fn seen(s: &str, fg: Color, bg: Color, m: Modifier) -> (String, Option<String>, String, Modifier) {
    let f = |c: Color| if c == Color::Reset { "default fg".to_string() } else { format!("{c:?}") };
    let b = |c: Color| if c == Color::Reset { "default bg".to_string() } else { format!("{c:?}") };
    if !m.intersects(SHOWS_ON_SPACE) {
        match s {
            "▀" => return ("halves".into(), Some(f(fg)), b(bg), m),
            "▄" => return ("halves".into(), Some(b(bg)), f(fg), m),
            " " => return ("halves".into(), Some(b(bg)), b(bg), m),
            "█" => return ("halves".into(), Some(f(fg)), f(fg), m),
            _ => {}
        }
    }
    let shows = s != " " || m.intersects(SHOWS_ON_SPACE);
    (s.to_string(), shows.then(|| f(fg)), b(bg), m)
}

fn random_color(rng: &mut SplitMix64) -> Color {
    match rng.next_u64() % 6 {
        0 => Color::Reset,
        1 => Color::Indexed((rng.next_u64() % 256) as u8),
        2 => [Color::Red, Color::LightBlue, Color::DarkGray, Color::White][(rng.next_u64() % 4) as usize],
        // A few true colours, so that neighbours often share one.
        _ => [Color::Rgb(18, 18, 22), Color::Rgb(50, 100, 235), Color::Rgb(85, 85, 95)]
            [(rng.next_u64() % 3) as usize],
    }
}

fn random_buffer(rng: &mut SplitMix64, area: Rect) -> Buffer {
    let mut buf = Buffer::empty(area);
    for y in 0..area.height {
        for x in 0..area.width {
            let cell = &mut buf[(x, y)];
            let sym = ["▀", " ", "a", "·", "█", "▄"][(rng.next_u64() % 6) as usize];
            cell.set_symbol(sym).set_fg(random_color(rng)).set_bg(random_color(rng));
            if rng.next_u64().is_multiple_of(8) {
                let m = [
                    Modifier::BOLD,
                    Modifier::REVERSED,
                    Modifier::UNDERLINED,
                    Modifier::DIM | Modifier::BOLD,
                ];
                cell.modifier = m[(rng.next_u64() % 4) as usize];
            }
        }
    }
    buf
}

/// Property: drawing a frame and then the diff to the next one leaves the model terminal
/// showing the next frame, cell for cell (symbol, background, attributes, and the foreground
/// wherever it shows), from any frame to any other.
#[test]
fn a_diff_leaves_the_terminal_showing_the_next_frame() {
    let mut rng = SplitMix64::new(7);
    for _ in 0..200 {
        let area = Rect::new(0, 0, 1 + (rng.next_u64() % 30) as u16, 1 + (rng.next_u64() % 8) as u16);
        let prev = random_buffer(&mut rng, area);
        // The next frame changes some cells, in runs and alone.
        let mut next = prev.clone();
        let fresh = random_buffer(&mut rng, area);
        for i in 0..next.content.len() {
            if rng.next_u64().is_multiple_of(3) {
                next.content[i] = fresh.content[i].clone();
            }
        }
        let mut term = Model::new(area.width, area.height);
        let mut bytes = Vec::new();
        encode(Buffer::empty(area).diff(&prev).into_iter(), &mut bytes);
        term.feed(&bytes);
        bytes.clear();
        encode(prev.diff(&next).into_iter(), &mut bytes);
        term.feed(&bytes);
        for (i, c) in next.content.iter().enumerate() {
            assert_eq!(term.seen(i), seen(c.symbol(), c.fg, c.bg, c.modifier), "cell {i} of {area:?}");
        }
        assert_eq!((term.fg, term.bg, term.modifier), (Color::Reset, Color::Reset, Modifier::empty()));
    }
}

/// A run of cells in one colour costs one colour change, a space never sends a foreground,
/// and a short gap is crossed with `CUF`.
#[test]
fn colours_are_sent_once_per_change() {
    let area = Rect::new(0, 0, 20, 1);
    let mut buf = Buffer::empty(area);
    for x in 0..10 {
        buf[(x, 0)].set_symbol("▀").set_fg(Color::Rgb(1, 2, 3)).set_bg(Color::Rgb(1, 2, 3));
    }
    buf[(15, 0)].set_symbol("a").set_fg(Color::Indexed(9)).set_bg(Color::Rgb(1, 2, 3));
    let mut out = Vec::new();
    encode(Buffer::empty(area).diff(&buf).into_iter(), &mut out);
    let s = String::from_utf8(out).unwrap();
    assert_eq!(s, "\x1b[1;1H\x1b[48;2;1;2;3m          \x1b[5C\x1b[38;5;9ma\x1b[0m");
}
