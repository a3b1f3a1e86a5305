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
    /// The sign region seen here (0: none), see [`super::SIGN_REGIONS`].
    region: u8,
    /// The surface's own colour, for a triangle other than the hit and the focus.
    albedo: Option<Rgb>,
    /// The shade times the surface colour's luminance: what characters (ASCII, mono,
    /// braille's dots) draw, since they have no colour to show it.
    ink: u8,
}

impl Px {
    const BACKGROUND: Px =
        Px { kind: Kind::Background, mark: Mark::None, shade: 0, grid: 0, region: 0, albedo: None, ink: 0 };

    /// Nothing at all: no surface, no mark, no grid, no region.
    fn is_empty(&self) -> bool {
        self.kind == Kind::Background && self.mark == Mark::None && self.grid == 0 && self.region == 0
    }
}

/// The framebuffer and overlay, read with bounds checks (outside = background; an overlay
/// of another size is ignored).
struct Pixels<'a> {
    fb: &'a Framebuffer,
    marks: Option<&'a [Mark]>,
    regions: Option<&'a [u8]>,
    hit: Option<u32>,
    focus: Option<u32>,
}

impl<'a> Pixels<'a> {
    fn new(fb: &'a Framebuffer, overlay: &'a Overlay, palette: &Palette) -> Pixels<'a> {
        let same = overlay.width == fb.width && overlay.height == fb.height;
        let regions = (same && overlay.regions.len() == overlay.marks.len()).then_some(&overlay.regions[..]);
        Pixels {
            fb,
            marks: same.then_some(&overlay.marks[..]),
            regions,
            hit: palette.hit,
            focus: palette.focus,
        }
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
        let shade = if kind == Kind::Background { 0 } else { self.fb.shade.get(i).copied().unwrap_or(0) };
        let albedo = if kind == Kind::Other { self.fb.albedo.get(i).copied().flatten() } else { None };
        // Luminance lifted from the ambient floor, so that black stays visible as the floor.
        let ink = match albedo {
            Some(a) => {
                let floor = (AMBIENT * 255.0) as u32;
                let l = floor + a.luma() as u32 * (255 - floor) / 255;
                (shade as u32 * l / 255) as u8
            }
            None => shade,
        };
        Px {
            kind,
            mark: self.marks.and_then(|m| m.get(i).copied()).unwrap_or_default(),
            shade,
            albedo,
            ink,
            grid: grid_level(self.fb.grid.get(i).copied().unwrap_or(0)),
            region: self.regions.and_then(|r| r.get(i).copied()).unwrap_or(0),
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
        k => p.albedo.unwrap_or(kind_rgb(k, &pal.colors)).scale(brightness(shade_level(p.shade), pal.color)),
    };
    let seen = if p.grid > 0 { surface.mix(color::GRID, p.grid) } else { surface };
    tint(seen, p.region)
}

/// How strongly a sign region tints what is seen through it: enough for the six hues to stay
/// apart in 256 colours (at 80 they all round to the same grey there).
const REGION_TINT: u8 = 140;

/// `rgb` seen through sign region `region` (unchanged for 0).
fn tint(rgb: Rgb, region: u8) -> Rgb {
    match super::SIGN_REGIONS.get((region as usize).wrapping_sub(1)) {
        Some((_, c)) => rgb.mix(*c, REGION_TINT),
        None => rgb,
    }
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
    let (mut mark, mut kind, mut grid, mut region) = (Mark::None, Kind::Background, false, 0u8);
    for y in ys {
        for x in xs.clone() {
            let p = px.get(x, y);
            if p.mark.priority() > mark.priority() {
                mark = p.mark;
            }
            kind = kind.max(p.kind);
            grid |= p.grid >= 128;
            region = region.max(p.region);
        }
    }
    match (mark, kind) {
        (Mark::None, Kind::Hit) => '#',
        (Mark::None, Kind::Focus) => '%',
        (Mark::None, Kind::Other) => '+',
        (Mark::None, Kind::Background) if region > 0 => char::from(b'0' + region),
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
        if p.kind == Kind::Background { 0 } else { 64 + level(p.ink, 128) }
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
    let mut albedo_sum = [0u32; 3];
    let mut albedo_n = 0u32;
    for (dy, dither_row) in DITHER.iter().enumerate() {
        for (dx, &threshold) in dither_row.iter().enumerate() {
            let p = px.get(2 * col + dx, 4 * row + dy);
            let surface = p.kind != Kind::Background && p.ink > threshold;
            let grid = p.grid > threshold;
            let rank = if p.mark != Mark::None {
                10 + p.mark.priority()
            } else if surface {
                shade_sum[p.kind as usize] += p.shade as u32;
                shade_n[p.kind as usize] += 1;
                if let Some(a) = p.albedo {
                    albedo_sum =
                        [albedo_sum[0] + a.0 as u32, albedo_sum[1] + a.1 as u32, albedo_sum[2] + a.2 as u32];
                    albedo_n += 1;
                }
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
    // A cell's background shows the sign region of its first pixel that has one.
    let region =
        (0..8).map(|k| px.get(2 * col + k % 2, 4 * row + k / 2).region).find(|r| *r > 0).unwrap_or(0);
    let Some((rank, mark, kind)) = best else {
        if mode == ColorMode::Mono {
            return mono(' ');
        }
        let bg = map.map(tint(color::BACKGROUND, region));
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
        let base = if kind == Kind::Other && albedo_n > 0 {
            let avg = |s: u32| ((s + albedo_n / 2) / albedo_n) as u8;
            Rgb(avg(albedo_sum[0]), avg(albedo_sum[1]), avg(albedo_sum[2]))
        } else {
            kind_rgb(kind, &pal.colors)
        };
        base.scale(brightness(mean.min(255) as u8, mode))
    };
    Cell { ch, fg: map.map(rgb), bg: map.map(tint(color::BACKGROUND, region)) }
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
        Kind::Other => ASCII_RAMP[level(p.ink, ASCII_RAMP.len() as u32 - 1) as usize],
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
mod tests;
