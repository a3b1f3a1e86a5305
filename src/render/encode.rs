//! Pixels (framebuffer + overlay) into terminal cells: half-block, braille or ASCII.
//!
//! Every pixel is first classified — an overlay mark, else the hit, focus or another
//! triangle, else background — with the grid blended in front. Colours come from
//! [`super::color`]; in 16-colour mode the shading is compressed into the upper part of the
//! range, because those palettes have only a dark and a light variant of each hue and a
//! faithfully dark red would otherwise become black.

use ratatui::style::Color;

use super::color::{self, Mapper, Rgb};
use super::{
    AMBIENT, ASCII_RAMP, Cell, CellGrid, CellMode, ColorMode, Framebuffer, Mark, NO_TRIANGLE, Overlay,
    Palette, mark_char,
};

/// What a pixel shows, in increasing importance (for braille's one colour per cell).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Background,
    Other,
    Focus,
    Hit,
}

/// One classified pixel.
#[derive(Debug, Clone, Copy)]
struct Px {
    kind: Kind,
    mark: Mark,
    shade: u8,
    grid: u8,
}

impl Px {
    const BACKGROUND: Px = Px { kind: Kind::Background, mark: Mark::None, shade: 0, grid: 0 };

    /// Nothing at all: no surface, no mark, no grid.
    fn is_empty(&self) -> bool {
        self.kind == Kind::Background && self.mark == Mark::None && self.grid == 0
    }
}

/// The framebuffer and overlay, read with bounds checks (outside = background; an overlay
/// of another size is ignored).
struct Pixels<'a> {
    fb: &'a Framebuffer,
    marks: Option<&'a [Mark]>,
    hit: Option<u32>,
    focus: Option<u32>,
}

impl<'a> Pixels<'a> {
    fn new(fb: &'a Framebuffer, overlay: &'a Overlay, palette: &Palette) -> Pixels<'a> {
        let same = overlay.width == fb.width && overlay.height == fb.height;
        Pixels { fb, marks: same.then_some(&overlay.marks[..]), hit: palette.hit, focus: palette.focus }
    }

    fn get(&self, x: usize, y: usize) -> Px {
        if x >= self.fb.width || y >= self.fb.height {
            return Px::BACKGROUND;
        }
        let i = y * self.fb.width + x;
        let tri = self.fb.tri.get(i).copied().unwrap_or(NO_TRIANGLE);
        let kind = if tri == NO_TRIANGLE {
            Kind::Background
        } else if Some(tri) == self.hit {
            Kind::Hit
        } else if Some(tri) == self.focus {
            Kind::Focus
        } else {
            Kind::Other
        };
        Px {
            kind,
            mark: self.marks.and_then(|m| m.get(i).copied()).unwrap_or_default(),
            shade: if kind == Kind::Background { 0 } else { self.fb.shade.get(i).copied().unwrap_or(0) },
            grid: grid_level(self.fb.grid.get(i).copied().unwrap_or(0)),
        }
    }
}

/// A shade in steps of 20 (full light stays full): neighbouring cells of a curved surface
/// share a colour more often (each colour change costs an escape sequence on a slow link),
/// with banding too faint to see at half-block resolution. Colours only: the characters of
/// braille and ASCII use the shade itself.
pub fn shade_level(shade: u8) -> u8 {
    ((shade as u32 + 10) / 20 * 20).min(255) as u8
}

/// The grid drawn or not, without anti-aliasing: a quieter grid in one grey, so that the
/// background and the grid cost no colour change from cell to cell (on a slow link a colour
/// change is an escape sequence; an anti-aliased grid changed colour in almost every cell).
pub fn grid_level(coverage: u8) -> u8 {
    if coverage >= 40 { 255 } else { 0 }
}

/// The true colour of a mark, with the default scene colours.
pub fn mark_rgb(mark: Mark) -> Rgb {
    mark_rgb_in(mark, &color::SceneColors::default())
}

/// The true colour of a mark with `colors` for the ray.
fn mark_rgb_in(mark: Mark, colors: &color::SceneColors) -> Rgb {
    match mark {
        Mark::None => color::BACKGROUND,
        Mark::RayVisible => colors.ray,
        Mark::RayHidden => colors.ray_hidden,
        Mark::Origin => color::ORIGIN,
        Mark::Arrow(_) => color::ARROW,
        Mark::HitPoint => color::HIT_POINT,
        Mark::PlanePoint => color::PLANE_POINT,
        Mark::Behind => colors.ray_hidden,
        Mark::SignLine => color::FOCUS_EDGE.scale(150),
        Mark::FocusEdge => color::FOCUS_EDGE,
        Mark::Emphasis => color::EMPHASIS,
        Mark::AxisX => color::AXIS_X,
        Mark::AxisY => color::AXIS_Y,
        Mark::AxisZ => color::AXIS_Z,
    }
}

/// The brightness factor (0..=255) for a shade in a colour mode.
fn brightness(shade: u8, mode: ColorMode) -> u8 {
    match mode {
        ColorMode::Ansi16 => (140 + shade as u32 * 115 / 255) as u8,
        _ => shade,
    }
}

/// The base colour of a surface kind.
fn kind_rgb(kind: Kind, colors: &color::SceneColors) -> Rgb {
    match kind {
        Kind::Background => color::BACKGROUND,
        Kind::Other => colors.triangle,
        Kind::Focus => colors.focus,
        Kind::Hit => colors.hit,
    }
}

/// The true colour of a pixel.
fn px_rgb(p: &Px, pal: &Palette) -> Rgb {
    if p.mark != Mark::None {
        return mark_rgb_in(p.mark, &pal.colors);
    }
    let surface = match p.kind {
        Kind::Background => color::BACKGROUND,
        k => kind_rgb(k, &pal.colors).scale(brightness(shade_level(p.shade), pal.color)),
    };
    if p.grid > 0 { surface.mix(color::GRID, p.grid) } else { surface }
}

/// The true colour of every pixel, row-major (what half-block shows in true colour; for
/// exports and previews). Empty when `width · height` exceeds [`super::MAX_PIXELS`].
pub fn encode_pixel_grid(fb: &Framebuffer, overlay: &Overlay, palette: &Palette) -> Vec<Rgb> {
    let px = Pixels::new(fb, overlay, palette);
    let (w, h) = super::clamp_size(fb.width, fb.height);
    let mut out = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            out.push(px_rgb(&px.get(x, y), palette));
        }
    }
    out
}

/// Encodes the framebuffer and overlay into cells for the palette's cell mode and colours.
/// The grid has `⌈width / px⌉ × ⌈height / py⌉` cells (see [`CellMode::pixels_per_cell`]).
pub fn encode(fb: &Framebuffer, overlay: &Overlay, palette: &Palette) -> CellGrid {
    let (cw, ch) = palette.mode.pixels_per_cell();
    let (w, h) = super::clamp_size(fb.width, fb.height);
    let (cols, rows) = (w.div_ceil(cw), h.div_ceil(ch));
    let px = Pixels::new(fb, overlay, palette);
    let mut map = Mapper::new(palette.color);
    let mut cells = Vec::with_capacity(cols * rows);
    let mut classes = Vec::with_capacity(cols * rows);
    for row in 0..rows {
        for col in 0..cols {
            let cell = match palette.mode {
                CellMode::HalfBlock => half_block(&px, col, row, palette, &mut map),
                CellMode::Braille => braille(&px, col, row, palette, &mut map),
                CellMode::Ascii => ascii(px.get(col, row), palette, &mut map),
            };
            cells.push(cell);
            classes.push(class(&px, col * cw..(col + 1) * cw, row * ch..(row + 1) * ch));
        }
    }
    CellGrid { cols, rows, cells, classes }
}

/// The class character of the pixels `xs × ys` (see [`super::CLASS_LEGEND`]).
fn class(px: &Pixels, xs: std::ops::Range<usize>, ys: std::ops::Range<usize>) -> char {
    let (mut mark, mut kind, mut grid) = (Mark::None, Kind::Background, false);
    for y in ys {
        for x in xs.clone() {
            let p = px.get(x, y);
            if p.mark.priority() > mark.priority() {
                mark = p.mark;
            }
            kind = kind.max(p.kind);
            grid |= p.grid >= 128;
        }
    }
    match (mark, kind) {
        (Mark::None, Kind::Hit) => '#',
        (Mark::None, Kind::Focus) => '%',
        (Mark::None, Kind::Other) => '+',
        (Mark::None, Kind::Background) if grid => '·',
        (m, _) => mark_char(m),
    }
}

/// A cell with the given character in monochrome.
fn mono(ch: char) -> Cell {
    Cell { ch, fg: Color::Reset, bg: Color::Reset }
}

fn half_block(px: &Pixels, col: usize, row: usize, pal: &Palette, map: &mut Mapper) -> Cell {
    let mode = pal.color;
    let top = px.get(col, 2 * row);
    let bottom = px.get(col, 2 * row + 1);
    if mode == ColorMode::Mono {
        return mono(half_block_mono(&top, &bottom));
    }
    if top.is_empty() && bottom.is_empty() {
        let bg = map.map(color::BACKGROUND);
        return Cell { ch: ' ', fg: bg, bg };
    }
    let (t, b) = (map.map(px_rgb(&top, pal)), map.map(px_rgb(&bottom, pal)));
    // The background stays the cell's background where it shows (a lower half on the
    // background is `▄`): across the background and the grid, the colours then stay the
    // same from cell to cell.
    if b != t && t == map.map(color::BACKGROUND) {
        Cell { ch: '▄', fg: b, bg: t }
    } else {
        Cell { ch: '▀', fg: t, bg: b }
    }
}

/// Half-block without colour: marks by their ASCII character, the hit triangle solid, other
/// surfaces by a shade ramp, grid-only cells as a dot.
fn half_block_mono(top: &Px, bottom: &Px) -> char {
    let mark = if bottom.mark.priority() > top.mark.priority() { bottom.mark } else { top.mark };
    if mark != Mark::None {
        return mark_char(mark);
    }
    if top.kind == Kind::Hit || bottom.kind == Kind::Hit {
        return '█';
    }
    let value = |p: &Px| {
        if p.kind == Kind::Background { 0 } else { 64 + level(p.shade, 128) }
    };
    let sum = value(top) + value(bottom);
    if sum == 0 {
        return if top.grid >= 128 || bottom.grid >= 128 { '·' } else { ' ' };
    }
    match sum {
        0..150 => '░',
        150..280 => '▒',
        _ => '▓',
    }
}

/// A shade above the ambient floor scaled to `0..=max`.
fn level(shade: u8, max: u32) -> u32 {
    let floor = (AMBIENT * 255.0).round() as u32;
    let above = (shade as u32).saturating_sub(floor);
    (above * max / (255 - floor)).min(max)
}

/// Ordered-dither thresholds of the 2×4 dots of a braille cell, `[row][column]`.
const DITHER: [[u8; 2]; 4] = [[16, 144], [208, 80], [48, 176], [240, 112]];

/// The bit of each dot in U+2800.., `[row][column]`.
const DOT: [[u32; 2]; 4] = [[0x01, 0x08], [0x02, 0x10], [0x04, 0x20], [0x40, 0x80]];

fn braille(px: &Pixels, col: usize, row: usize, pal: &Palette, map: &mut Mapper) -> Cell {
    let mode = pal.color;
    let mut bits = 0u32;
    // The most important inked content: (rank, mark, kind), and shade sums by kind.
    let mut best: Option<(u8, Mark, Kind)> = None;
    let mut shade_sum = [0u32; 4];
    let mut shade_n = [0u32; 4];
    for (dy, dither_row) in DITHER.iter().enumerate() {
        for (dx, &threshold) in dither_row.iter().enumerate() {
            let p = px.get(2 * col + dx, 4 * row + dy);
            let surface = p.kind != Kind::Background && p.shade > threshold;
            let grid = p.grid > threshold;
            let rank = if p.mark != Mark::None {
                10 + p.mark.priority()
            } else if surface {
                shade_sum[p.kind as usize] += p.shade as u32;
                shade_n[p.kind as usize] += 1;
                1 + p.kind as u8
            } else if grid {
                1
            } else {
                continue;
            };
            bits |= DOT[dy][dx];
            if best.is_none_or(|(r, _, _)| rank > r) {
                best = Some((rank, p.mark, p.kind));
            }
        }
    }
    let Some((rank, mark, kind)) = best else {
        if mode == ColorMode::Mono {
            return mono(' ');
        }
        let bg = map.map(color::BACKGROUND);
        return Cell { ch: ' ', fg: bg, bg };
    };
    let ch = char::from_u32(0x2800 + bits).unwrap_or(' ');
    if mode == ColorMode::Mono {
        return mono(ch);
    }
    let rgb = if mark != Mark::None && rank >= 10 {
        mark_rgb_in(mark, &pal.colors)
    } else if rank == 1 {
        color::GRID
    } else {
        let k = kind as usize;
        let mean = (shade_sum[k] + shade_n[k] / 2) / shade_n[k].max(1);
        kind_rgb(kind, &pal.colors).scale(brightness(mean.min(255) as u8, mode))
    };
    Cell { ch, fg: map.map(rgb), bg: map.map(color::BACKGROUND) }
}

/// The ASCII character of a pixel (see [`super::ASCII_LEGEND`]).
fn ascii_char(p: &Px) -> char {
    if p.mark != Mark::None {
        return mark_char(p.mark);
    }
    if p.grid >= 128 {
        return '·';
    }
    match p.kind {
        Kind::Background => ' ',
        Kind::Hit => '#',
        Kind::Focus => '%',
        Kind::Other => ASCII_RAMP[level(p.shade, ASCII_RAMP.len() as u32 - 1) as usize],
    }
}

fn ascii(p: Px, pal: &Palette, map: &mut Mapper) -> Cell {
    let ch = ascii_char(&p);
    if pal.color == ColorMode::Mono {
        return mono(ch);
    }
    let bg = map.map(color::BACKGROUND);
    let fg = if ch == ' ' { bg } else { map.map(px_rgb(&p, pal)) };
    Cell { ch, fg, bg }
}

#[cfg(test)]
mod tests {
    use ratatui::style::Color;

    use crate::render::color::{self, Rgb, xterm_rgb};
    use crate::render::*;

    #[test]
    fn half_block_cells_are_exact() {
        // 2×4 pixels → 2×2 cells.
        let mut fb = Framebuffer::empty(2, 4);
        fb.tri[0] = 5; // (0,0) another triangle, full shade
        fb.shade[0] = 255;
        fb.tri[1] = 7; // (1,0) the hit, half shade
        fb.shade[1] = 128;
        fb.grid[3] = 255; // (1,1) grid only
        fb.tri[6] = 9; // (0,3) the focus triangle
        fb.shade[6] = 255;
        let mut ov = Overlay { width: 2, height: 4, marks: vec![Mark::None; 8] };
        ov.marks[2] = Mark::RayVisible; // (0,1)
        let pal = Palette {
            hit: Some(7),
            focus: Some(9),
            color: ColorMode::TrueColor,
            mode: CellMode::HalfBlock,
            colors: Default::default(),
        };
        let cells = encode(&fb, &ov, &pal);
        assert_eq!((cells.cols, cells.rows), (2, 2));
        let rgb = |c: Rgb| ColorMode::TrueColor.map(c);
        let bg = rgb(color::BACKGROUND);
        // Shades in steps of 20 (128 is drawn as 120); a lower half on the background is `▄`
        // (the background stays the cell's background).
        let want = [
            Cell { ch: '▀', fg: rgb(color::TRIANGLE), bg: rgb(color::RAY) },
            Cell { ch: '▀', fg: rgb(color::HIT.scale(120)), bg: rgb(color::GRID) },
            Cell { ch: '▄', fg: rgb(color::FOCUS), bg },
            Cell { ch: ' ', fg: bg, bg },
        ];
        assert_eq!(cells.cells, want);
        assert_eq!(color::HIT.scale(120), Rgb(111, 19, 19));
        // Colours that are palette entries are sent as entries; others as true colour.
        assert_eq!(
            (bg, rgb(color::GRID), rgb(color::RAY)),
            (Color::Indexed(233), Color::Indexed(240), Color::Indexed(83))
        );
        assert_eq!(rgb(color::TRIANGLE), Color::Rgb(40, 70, 230));

        // Monochrome: marks by character, the hit solid, surfaces by shade, no colours.
        let mono = encode(&fb, &ov, &Palette { color: ColorMode::Mono, ..pal });
        let chars: String = mono.cells.iter().map(|c| c.ch).collect();
        assert_eq!(chars, "*█▒ ");
        assert!(mono.cells.iter().all(|c| c.fg == Color::Reset && c.bg == Color::Reset));
    }

    #[test]
    fn braille_dots_are_exact() {
        let mut fb = Framebuffer::empty(4, 4);
        let mut ov = Overlay { width: 4, height: 4, marks: vec![Mark::None; 16] };
        let i = |x: usize, y: usize| y * 4 + x;
        // Cell 0 (pixels x 0..2): ray marks at (0,0) and (1,3); a bright surface at (1,1); a
        // dark one at (0,2) below its dither threshold (48).
        ov.marks[i(0, 0)] = Mark::RayVisible;
        ov.marks[i(1, 3)] = Mark::RayHidden;
        fb.tri[i(1, 1)] = 3;
        fb.shade[i(1, 1)] = 255;
        fb.tri[i(0, 2)] = 3;
        fb.shade[i(0, 2)] = 40;
        // Cell 1 (pixels x 2..4): the hit triangle at shade 100 everywhere.
        for y in 0..4 {
            for x in 2..4 {
                fb.tri[i(x, y)] = 1;
                fb.shade[i(x, y)] = 100;
            }
        }
        let pal = Palette {
            hit: Some(1),
            focus: None,
            color: ColorMode::TrueColor,
            mode: CellMode::Braille,
            colors: Default::default(),
        };
        let cells = encode(&fb, &ov, &pal);
        assert_eq!((cells.cols, cells.rows), (2, 1));
        let c0 = cells.cells[0];
        assert_eq!(c0.ch, char::from_u32(0x2800 + (0x01 | 0x80 | 0x10)).expect("braille"), "{:?}", c0);
        // The marks beat the surface; the higher-priority mark (visible ray) gives the colour.
        assert_eq!(c0.fg, ColorMode::TrueColor.map(color::RAY));
        let c1 = cells.cells[1];
        // Thresholds [[16,144],[208,80],[48,176],[240,112]]: 100 exceeds 16, 80 and 48.
        assert_eq!(c1.ch, char::from_u32(0x2800 + (0x01 | 0x10 | 0x04)).expect("braille"));
        let red = color::HIT.scale(100);
        assert_eq!(c1.fg, Color::Rgb(red.0, red.1, red.2));
        assert_eq!(c1.bg, ColorMode::TrueColor.map(color::BACKGROUND));
        // Fully lit: every dot.
        fb.shade.iter_mut().for_each(|s| *s = 255);
        assert_eq!(encode(&fb, &ov, &pal).cells[1].ch, '\u{28FF}');
    }

    #[test]
    fn ascii_characters_follow_the_legend() {
        let marks = [
            Mark::RayVisible,
            Mark::RayHidden,
            Mark::Origin,
            Mark::Arrow(ArrowDir::Right),
            Mark::Arrow(ArrowDir::UpLeft),
            Mark::HitPoint,
            Mark::PlanePoint,
            Mark::Behind,
            Mark::SignLine,
            Mark::FocusEdge,
            Mark::Emphasis,
            Mark::AxisX,
            Mark::AxisY,
            Mark::AxisZ,
        ];
        let w = marks.len();
        let mut fb = Framebuffer::empty(w, 2);
        let mut ov = Overlay { width: w, height: 2, marks: vec![Mark::None; 2 * w] };
        ov.marks[..w].copy_from_slice(&marks);
        // Row 1: background, other bright, other dark, hit, focus, grid.
        let row = w;
        for (k, (tri, shade)) in [(1, 255), (2, 77), (3, 200), (4, 200)].into_iter().enumerate() {
            fb.tri[row + 1 + k] = tri;
            fb.shade[row + 1 + k] = shade;
        }
        fb.grid[row + 5] = 255;
        let pal = Palette {
            hit: Some(3),
            focus: Some(4),
            color: ColorMode::Mono,
            mode: CellMode::Ascii,
            colors: Default::default(),
        };
        let cells = encode(&fb, &ov, &pal);
        let line = |r: usize| cells.cells[r * w..(r + 1) * w].iter().map(|c| c.ch).collect::<String>();
        assert_eq!(line(0), "*'O>\\XP,;~@xyz");
        assert_eq!(line(1), " +.#%·        ");
        let meaning = |ch: char| ASCII_LEGEND.iter().find(|(c, _)| *c == ch).map(|(_, m)| *m);
        let expect = [
            (cells.cells[0].ch, "ray"),
            (cells.cells[1].ch, "ray, hidden behind a surface"),
            (cells.cells[2].ch, "ray origin r"),
            (cells.cells[3].ch, "ray direction, right"),
            (cells.cells[5].ch, "hit point"),
            (cells.cells[6].ch, "plane point: where the ray's line meets the plane (a miss)"),
            (cells.cells[7].ch, "the ray's line behind r, up to the plane (t < 0)"),
            (cells.cells[8].ch, "an edge's line extended across the plane: β = 0, γ = 0, β + γ = 1 (b)"),
            (cells.cells[9].ch, "focus triangle edge"),
            (cells.cells[11].ch, "X axis"),
            (cells.cells[row].ch, "background"),
            (cells.cells[row + 1].ch, "triangle, lightest shade"),
            (cells.cells[row + 2].ch, "triangle, darkest shade"),
            (cells.cells[row + 3].ch, "hit triangle"),
            (cells.cells[row + 4].ch, "focus triangle (not hit)"),
            (cells.cells[row + 5].ch, "ground grid"),
        ];
        for (ch, want) in expect {
            assert_eq!(meaning(ch), Some(want), "{ch:?}");
        }
        // Every character in the legend means one thing.
        for (i, (c, _)) in ASCII_LEGEND.iter().enumerate() {
            assert!(ASCII_LEGEND[i + 1..].iter().all(|(d, _)| d != c), "{c:?} twice in the legend");
        }
        // The same triangle drawn as hit and as another differs.
        let as_other = encode(&fb, &ov, &Palette { hit: None, focus: None, ..pal });
        assert_ne!(as_other.cells[row + 3].ch, cells.cells[row + 3].ch);
        assert!(ASCII_RAMP.contains(&as_other.cells[row + 3].ch));
    }

    /// The assignment's blue stays blue in 256 and 16 colours at every lit shade (once it
    /// read as cyan), and the 16-colour grid is quieter than any triangle.
    #[test]
    fn blue_stays_blue_in_fewer_colours() {
        for shade in (AMBIENT * 255.0) as u8..=255 {
            let c = color::TRIANGLE.scale(super::shade_level(shade));
            let Color::Indexed(i) = ColorMode::Ansi256.map(c) else { panic!("256 colours give an entry") };
            let Rgb(r, g, b) = color::xterm_rgb(i);
            assert!(
                2 * r as u32 <= b as u32 && 2 * g as u32 <= b as u32,
                "shade {shade}: {c:?} becomes {i} {:?}",
                (r, g, b)
            );
            let lit16 = super::brightness(super::shade_level(shade), ColorMode::Ansi16);
            let sixteen = ColorMode::Ansi16.map(color::TRIANGLE.scale(lit16));
            assert!(matches!(sixteen, Color::Blue | Color::LightBlue), "shade {shade}: {sixteen:?}");
        }
        // The grid in the terminal's dark grey, one level, under the geometry's blues.
        assert_eq!(ColorMode::Ansi16.map(color::GRID), Color::DarkGray);
        assert_eq!(ColorMode::Ansi16.map(color::BACKGROUND), Color::Black);
    }

    #[test]
    fn red_stays_reddish_in_fewer_colours() {
        for shade in [255u8, 200, 128, 77] {
            let c = color::HIT.scale(shade);
            let Color::Indexed(i) = ColorMode::Ansi256.map(c) else { panic!("not indexed") };
            let p = xterm_rgb(i);
            assert!(i >= 16, "index {i} is theme-dependent");
            assert!(
                p.0 as i32 > p.1 as i32 + 40 && p.0 as i32 > p.2 as i32 + 40,
                "shade {shade}: {c:?} → {i} = {p:?}"
            );
        }
        // Through the encoder: the 16-colour hit triangle is red even at the ambient floor.
        let mut fb = Framebuffer::empty(1, 2);
        fb.tri = vec![0, 0];
        fb.shade = vec![77, 255];
        let ov = Overlay { width: 1, height: 2, marks: vec![Mark::None; 2] };
        let pal = Palette {
            hit: Some(0),
            focus: None,
            color: ColorMode::Ansi16,
            mode: CellMode::HalfBlock,
            colors: Default::default(),
        };
        let cell = encode(&fb, &ov, &pal).cells[0];
        for c in [cell.fg, cell.bg] {
            assert!(matches!(c, Color::Red | Color::LightRed), "{c:?}");
        }
        // Other triangles stay blue, the background dark, the grid grey.
        let other = encode(&fb, &ov, &Palette { hit: None, ..pal }).cells[0];
        assert!(matches!(other.fg, Color::Blue | Color::LightBlue), "{:?}", other.fg);
        assert_eq!(ColorMode::Ansi16.map(color::BACKGROUND), Color::Black);
        assert_eq!(ColorMode::Ansi16.map(color::GRID), Color::DarkGray);
        assert_eq!(ColorMode::Ansi16.map(color::RAY), Color::LightGreen);
        assert_eq!(ColorMode::Mono.map(color::HIT), Color::Reset);
    }

    #[test]
    fn color_mode_detection() {
        use ColorMode::*;
        let cases = [
            (Some("truecolor"), Some("xterm-256color"), true, Mono),
            (Some("truecolor"), Some("xterm"), false, TrueColor),
            (Some("24bit"), None, false, TrueColor),
            (Some("TrueColor"), None, false, TrueColor),
            (Some("yes"), Some("screen-256color"), false, Ansi256),
            (None, Some("xterm-256color"), false, Ansi256),
            (None, Some("xterm"), false, Ansi16),
            (None, Some("linux"), false, Ansi16),
            (None, None, false, Ansi16),
            (None, Some("dumb"), false, Mono),
        ];
        for (ct, term, no_color, want) in cases {
            assert_eq!(ColorMode::detect(ct, term, no_color), want, "{ct:?} {term:?} {no_color}");
        }
    }
}
