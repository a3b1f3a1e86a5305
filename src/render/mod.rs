//! The software renderer: a scene into a framebuffer, the ray on top, and both into terminal
//! cells.
//!
//! Two passes, so that moving the ray stays cheap:
//!
//! ```text
//! Scene + Bvh + View (+ Grid) ──render_scene──▶ Framebuffer   per pixel: triangle, depth,
//!   (expensive: one primary ray per pixel,        │              shade, grid coverage
//!    rows in parallel; cached by the caller)      │
//! ray, hit point, focus, emphasis ──draw_overlay──▶ Overlay     per pixel: a Mark
//!   (cheap: a few depth-tested lines)             │
//! Palette (hit, focus, colours, cell mode) ──encode──▶ CellGrid  char + fg + bg per cell
//! ```
//!
//! Pixel coordinates: `(0, 0)` is the top-left corner of the top-left pixel, x to the right,
//! y down; pixel `(i, j)` covers `[i, i+1) × [j, j+1)` and its centre is `(i + 0.5, j + 0.5)`.
//! Buffers are row-major, `index = y · width + x`.
//!
//! Determinism: every pixel is computed on its own from the same inputs with basic IEEE
//! arithmetic and square roots only (the field of view's tangent is a fixed series, not the
//! platform's `tan`), so the same inputs give bit-identical buffers and cells on any machine
//! and any number of threads.

mod cast;
pub mod color;
mod encode;
mod overlay;
mod view;

#[cfg(test)]
mod tests;

pub use cast::{render_scene, render_scene_as};
pub use color::{ColorMode, Rgb};
pub use encode::{encode, encode_pixel_grid, mark_rgb};
pub use overlay::{draw_overlay, reach_past};
pub use view::View;

use glam::DVec3;
use ratatui::style::Color;

use crate::geom::{Ray, Triangle};

/// What the viewport's surfaces show (`:shade`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, clap::ValueEnum)]
pub enum Shading {
    /// The file's look: base colour factor, vertex colours and texture, lit along smooth
    /// vertex normals; a surface the file gives no colour keeps the theme's triangle colour.
    #[default]
    Material,
    /// One colour, face normals: the assignment's look.
    Flat,
    /// The shading normal as a colour (x, y, z → red, green, blue).
    Normals,
    /// Each triangle its own colour: what a pick will name.
    #[value(name = "triangle-id")]
    TriangleId,
    /// Distance from the camera, near bright.
    Depth,
}

impl Shading {
    /// The canonical name.
    pub fn name(self) -> &'static str {
        match self {
            Shading::Material => "material",
            Shading::Flat => "flat",
            Shading::Normals => "normals",
            Shading::TriangleId => "triangle-id",
            Shading::Depth => "depth",
        }
    }

    /// The next one, as `:shade` without an argument cycles.
    pub fn next(self) -> Shading {
        match self {
            Shading::Material => Shading::Flat,
            Shading::Flat => Shading::Normals,
            Shading::Normals => Shading::TriangleId,
            Shading::TriangleId => Shading::Depth,
            Shading::Depth => Shading::Material,
        }
    }
}

impl std::str::FromStr for Shading {
    type Err = String;

    fn from_str(s: &str) -> Result<Shading, String> {
        <Shading as clap::ValueEnum>::from_str(s, true)
            .map_err(|_| format!("'{s}': expected material, flat, normals, triangle-id or depth"))
    }
}

/// The triangle id of a pixel that shows no triangle.
pub const NO_TRIANGLE: u32 = u32::MAX;

/// Largest framebuffer (in pixels) the renderer allocates; a larger request renders an
/// empty 0×0 framebuffer instead of exhausting memory.
pub const MAX_PIXELS: usize = 1 << 26;

/// How cells are built from pixels. Its names (`halfblock`, `braille`, `ascii`, with the
/// aliases `half-block`, `half`) are the same for every option and `:mode`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, clap::ValueEnum)]
pub enum CellMode {
    /// `'▀'` with fg = top pixel, bg = bottom pixel: 1×2 pixels per cell.
    #[default]
    #[value(name = "halfblock", alias = "half-block", alias = "half")]
    HalfBlock,
    /// Braille dots: 2×4 pixels per cell, one fg colour per cell.
    Braille,
    /// One character per pixel whose shape carries the meaning (see [`ASCII_LEGEND`]).
    Ascii,
}

impl std::str::FromStr for CellMode {
    type Err = String;

    /// `halfblock`, `braille` or `ascii` (and the aliases), in any case.
    fn from_str(s: &str) -> Result<CellMode, String> {
        <CellMode as clap::ValueEnum>::from_str(s, true)
            .map_err(|_| format!("'{s}': expected halfblock, braille or ascii"))
    }
}

impl std::fmt::Display for CellMode {
    /// The canonical name.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = clap::ValueEnum::to_possible_value(self).expect("no variant is skipped");
        f.write_str(v.get_name())
    }
}

impl CellMode {
    /// The name for people: "half-block", "braille", "ASCII".
    pub fn label(self) -> &'static str {
        match self {
            CellMode::HalfBlock => "half-block",
            CellMode::Braille => "braille",
            CellMode::Ascii => "ASCII",
        }
    }

    /// The next mode (half-block → braille → ASCII → half-block), as `m` cycles.
    pub fn next(self) -> CellMode {
        match self {
            CellMode::HalfBlock => CellMode::Braille,
            CellMode::Braille => CellMode::Ascii,
            CellMode::Ascii => CellMode::HalfBlock,
        }
    }

    /// Pixels per cell as (columns, rows): (1, 2), (2, 4) or (1, 1).
    pub fn pixels_per_cell(self) -> (usize, usize) {
        match self {
            CellMode::HalfBlock => (1, 2),
            CellMode::Braille => (2, 4),
            CellMode::Ascii => (1, 1),
        }
    }

    /// Pixel height / pixel width, assuming a terminal cell is twice as tall as wide:
    /// 1 for half-block and braille, 2 for ASCII.
    pub fn pixel_aspect(self) -> f64 {
        match self {
            CellMode::HalfBlock | CellMode::Braille => 1.0,
            CellMode::Ascii => 2.0,
        }
    }
}

/// A ground grid: lines every `spacing` on the plane `axis = offset`, `half_count` lines on
/// each side of `center`. The lines are those at `center ± k·spacing` (k = 0..=half_count)
/// along both in-plane axes, each drawn across the square of half-side
/// `half_count · spacing`: the assignment's 20×20 grid on z = 0 is
/// `Grid { axis: 2, offset: 0.0, center: DVec3::ZERO, spacing: 1.0, half_count: 10 }`.
///
/// A grid with `axis > 2`, a spacing that is not finite and positive, or a non-finite
/// offset or centre draws nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// The axis normal to the plane: 0 = x, 1 = y (glTF files, +Y up), 2 = z (assignment).
    pub axis: usize,
    /// The plane's coordinate on `axis`, world units.
    pub offset: f64,
    /// The grid's centre; its `axis` component is ignored (the plane is `axis = offset`).
    pub center: DVec3,
    /// Distance between neighbouring lines, world units (> 0).
    pub spacing: f64,
    /// Lines on each side of the centre line.
    pub half_count: u32,
}

impl Grid {
    /// The assignment's grid: spacing 1, 10 lines each side of the origin, on z = 0.
    pub fn assignment() -> Grid {
        Grid { axis: 2, offset: 0.0, center: DVec3::ZERO, spacing: 1.0, half_count: 10 }
    }
}

/// The result of the expensive pass: per pixel, row-major, `width · height` entries each.
///
/// Invariant: all five vectors have length `width · height`.
#[derive(Debug, Clone, PartialEq)]
pub struct Framebuffer {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Global triangle index seen by the pixel's centre ray, [`NO_TRIANGLE`] for none.
    pub tri: Vec<u32>,
    /// Distance along the pixel's unit ray to that triangle (world units, from the pixel
    /// ray's origin); `INFINITY` for background.
    pub depth: Vec<f32>,
    /// Lambert-style shade 0..=255 of the surface (two-sided `|n·v|` over an ambient floor
    /// of [`AMBIENT`]); 0 for background.
    pub shade: Vec<u8>,
    /// Grid coverage 0..=255 where the grid lies in front of the surface (or of the
    /// background); 0 elsewhere.
    pub grid: Vec<u8>,
    /// The surface's own colour (sRGB, before shading) where the [`Shading`] gives one;
    /// `None` keeps the theme's triangle colour (always, for [`Shading::Flat`]).
    pub albedo: Vec<Option<color::Rgb>>,
}

/// The shade floor: a surface seen edge-on still gets this fraction of full brightness.
pub const AMBIENT: f64 = 0.3;

impl Framebuffer {
    /// An all-background framebuffer (no triangles, infinite depth, no grid); 0×0 when
    /// `width · height` exceeds [`MAX_PIXELS`].
    pub fn empty(width: usize, height: usize) -> Framebuffer {
        let (width, height) = clamp_size(width, height);
        let n = width * height;
        Framebuffer {
            width,
            height,
            tri: vec![NO_TRIANGLE; n],
            depth: vec![f32::INFINITY; n],
            shade: vec![0; n],
            grid: vec![0; n],
            albedo: vec![None; n],
        }
    }
}

/// The size itself when `width · height` is at most [`MAX_PIXELS`], else 0×0.
fn clamp_size(width: usize, height: usize) -> (usize, usize) {
    match width.checked_mul(height) {
        Some(n) if n <= MAX_PIXELS => (width, height),
        _ => (0, 0),
    }
}

/// What the cheap pass draws on top of the framebuffer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OverlayInput {
    /// The ray `r + t·d`, if one is shown.
    pub ray: Option<Ray>,
    /// How far to draw the ray, in units of d, when it hits nothing (see [`reach_past`] for
    /// a value that reaches past the scene). Ignored when `hit_point` is set; a value that
    /// is not finite and positive draws only the origin.
    pub ray_length: f64,
    /// The closest hit, world space: the ray is drawn up to here and marked.
    pub hit_point: Option<DVec3>,
    /// Where the line of the ray meets the focus triangle's plane, `r + t·d` for the
    /// system's t: marked when there is no hit (the point the conditions judged), and joined
    /// to r by a dashed line when t < 0 (behind the origin, where the ray does not go).
    pub plane_point: Option<(DVec3, f64)>,
    /// The focus triangle, whose three edges are drawn.
    pub focus: Option<Triangle>,
    /// What the walkthrough highlights.
    pub emphasis: Option<Emphasis>,
    /// Draw the focus triangle's three edge lines extended this far past its vertices (world
    /// units): the lines β = 0, γ = 0, β + γ = 1 across the plane (`b`, the sign lines).
    pub sign_lines: Option<f64>,
    /// Draw the axes gizmo in the bottom-left corner.
    pub gizmo: bool,
}

/// What the walkthrough highlights as each column of `A = [a−b | a−c | d]` appears.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Emphasis {
    /// The focus triangle's edge from a to b (column a−b).
    EdgeAB,
    /// The focus triangle's edge from a to c (column a−c).
    EdgeAC,
    /// The ray segment along d (column d).
    Ray,
    /// The focus triangle's edge from b to c (β + γ > 1 is outside it).
    EdgeBC,
    /// The focus triangle's edge from c to a (β < 0 is outside it).
    EdgeCA,
    /// The line from r back to the plane point (t < 0).
    Behind,
}

/// What the overlay put on a pixel. When two marks land on one pixel the one with the
/// higher [`Mark::priority`] stays; the gizmo's axes are drawn last, over everything.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Mark {
    /// Nothing: the framebuffer shows through.
    #[default]
    None,
    /// The ray, in front of the surface (or over background).
    RayVisible,
    /// The ray, behind the surface at this pixel (drawn dimmer).
    RayHidden,
    /// The ray origin r.
    Origin,
    /// The arrowhead at the ray's far end, pointing the way the ray goes on screen.
    Arrow(ArrowDir),
    /// The hit point.
    HitPoint,
    /// Where the ray's line meets the focus triangle's plane, on a miss.
    PlanePoint,
    /// The ray's line behind r, dashed, up to the plane point (t < 0).
    Behind,
    /// A focus edge's line extended past the triangle (the sign lines).
    SignLine,
    /// An edge of the focus triangle, where it is not hidden.
    FocusEdge,
    /// The emphasised edge or ray segment (not depth tested, drawn thick).
    Emphasis,
    /// The gizmo's X axis.
    AxisX,
    /// The gizmo's Y axis.
    AxisY,
    /// The gizmo's Z axis.
    AxisZ,
}

impl Mark {
    /// Which mark wins when two land on one pixel (higher wins).
    pub fn priority(self) -> u8 {
        match self {
            Mark::None => 0,
            Mark::RayHidden | Mark::Behind | Mark::SignLine => 1,
            Mark::FocusEdge => 2,
            Mark::RayVisible => 3,
            Mark::Emphasis => 4,
            Mark::Arrow(_) => 5,
            Mark::Origin => 6,
            Mark::HitPoint | Mark::PlanePoint => 7,
            Mark::AxisX | Mark::AxisY | Mark::AxisZ => 8,
        }
    }
}

/// A screen direction (y up on screen, as the user sees it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ArrowDir {
    /// ←
    Left,
    /// →
    Right,
    /// ↑
    Up,
    /// ↓
    Down,
    /// ↖
    UpLeft,
    /// ↗
    UpRight,
    /// ↙
    DownLeft,
    /// ↘
    DownRight,
}

/// The result of the cheap pass: one [`Mark`] per pixel, row-major.
///
/// Invariant: `marks.len() == width · height`, the framebuffer's size.
#[derive(Debug, Clone, PartialEq)]
pub struct Overlay {
    /// Pixels per row (the framebuffer's).
    pub width: usize,
    /// Rows (the framebuffer's).
    pub height: usize,
    /// The mark of each pixel.
    pub marks: Vec<Mark>,
    /// With the sign lines on, the sign region of the focus triangle's plane seen at each
    /// pixel: 0 for none (or inside the triangle, which shows itself), else 1 + its index in
    /// [`SIGN_REGIONS`]; empty when the sign lines are off.
    pub regions: Vec<u8>,
}

/// The six sign regions outside a triangle, by the signs of (α, β, γ), with their tint:
/// past one edge in three hues, past a vertex (two edges) in the mix of its two edges' hues.
pub const SIGN_REGIONS: [(&str, color::Rgb); 6] = [
    ("++-", color::Rgb(230, 140, 60)),
    ("+-+", color::Rgb(200, 90, 200)),
    ("-++", color::Rgb(60, 180, 170)),
    ("+--", color::Rgb(215, 115, 130)),
    ("-+-", color::Rgb(145, 160, 115)),
    ("--+", color::Rgb(130, 135, 185)),
];

/// The region (1 + index in [`SIGN_REGIONS`]) of the point at barycentric (β, γ); 0 inside.
pub fn sign_region(beta: f64, gamma: f64) -> u8 {
    let key: String =
        [1.0 - beta - gamma, beta, gamma].iter().map(|v| if *v < 0.0 { '-' } else { '+' }).collect();
    SIGN_REGIONS.iter().position(|(k, _)| *k == key).map_or(0, |i| i as u8 + 1)
}

/// How to colour and encode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Palette {
    /// The hit triangle, drawn red.
    pub hit: Option<u32>,
    /// The focus triangle, drawn a lighter cyan-blue when it is not the hit (its edges come
    /// from the overlay).
    pub focus: Option<u32>,
    /// The terminal's colour depth.
    pub color: ColorMode,
    /// How pixels become cells.
    pub mode: CellMode,
    /// The triangles', the hit's and the ray's colours.
    pub colors: color::SceneColors,
}

/// One terminal cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cell {
    /// The character.
    pub ch: char,
    /// Foreground colour ([`Color::Reset`] in monochrome).
    pub fg: Color,
    /// Background colour ([`Color::Reset`] in monochrome).
    pub bg: Color,
}

/// Cells, row-major.
///
/// Invariant: `cells.len() == cols · rows`; `cols = ⌈width / px⌉`, `rows = ⌈height / py⌉` for
/// the mode's `(px, py)` pixels per cell (pixels past the framebuffer count as background).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct CellGrid {
    /// Cells per row.
    pub cols: usize,
    /// Rows.
    pub rows: usize,
    /// The cells.
    pub cells: Vec<Cell>,
    /// What each cell shows, as one character of [`CLASS_LEGEND`] (the most telling thing
    /// among its pixels): a text snapshot's viewport, which sees the hit turn red although
    /// every half-block cell is `▀`.
    pub classes: Vec<char>,
}

impl CellGrid {
    /// The cell at column `x`, row `y`, if inside.
    pub fn get(&self, x: usize, y: usize) -> Option<&Cell> {
        if x < self.cols && y < self.rows { self.cells.get(y * self.cols + x) } else { None }
    }

    /// The class character of the cell at column `x`, row `y`, if inside.
    pub fn class(&self, x: usize, y: usize) -> Option<char> {
        if x < self.cols && y < self.rows { self.classes.get(y * self.cols + x).copied() } else { None }
    }
}

/// The characters of a text snapshot's viewport: per cell, a mark among its pixels (as in
/// ASCII mode, by the marks' priority), else the hit triangle, the focus triangle, another
/// triangle, the ground grid, or nothing.
pub const CLASS_LEGEND: &[(char, &str)] = &[
    ('#', "hit triangle"),
    ('%', "focus triangle"),
    ('+', "other triangle"),
    ('·', "grid"),
    ('*', "ray"),
    ('\'', "hidden ray"),
    ('O', "origin"),
    ('X', "hit point"),
    ('P', "plane point (a miss)"),
    (',', "line behind r (t < 0)"),
    (';', "sign line"),
    ('1', "sign region ++- (outside ab); 2 +-+ (ca), 3 -++ (bc), 4 +-- (past a), 5 -+- (b), 6 --+ (c)"),
    ('~', "focus edge"),
    ('@', "highlight"),
    ('>', "arrowhead (<^v/\\ too)"),
    ('x', "axes (y z too)"),
];

/// The ASCII mode's shading ramp for triangles other than the hit and focus ones, darkest
/// first. None of these characters is used for anything else.
pub const ASCII_RAMP: [char; 5] = ['.', ':', '-', '=', '+'];

/// What each character means in ASCII mode, for the help screen.
pub const ASCII_LEGEND: &[(char, &str)] = &[
    (' ', "background"),
    ('.', "triangle, darkest shade"),
    (':', "triangle, dark shade"),
    ('-', "triangle, middle shade"),
    ('=', "triangle, light shade"),
    ('+', "triangle, lightest shade"),
    ('#', "hit triangle"),
    ('%', "focus triangle (not hit)"),
    ('·', "ground grid"),
    ('*', "ray"),
    ('\'', "ray, hidden behind a surface"),
    ('O', "ray origin r"),
    ('>', "ray direction, right"),
    ('<', "ray direction, left"),
    ('^', "ray direction, up"),
    ('v', "ray direction, down"),
    ('/', "ray direction, up-right or down-left"),
    ('\\', "ray direction, up-left or down-right"),
    ('X', "hit point"),
    ('P', "plane point: where the ray's line meets the plane (a miss)"),
    (',', "the ray's line behind r, up to the plane (t < 0)"),
    (';', "an edge's line extended across the plane: β = 0, γ = 0, β + γ = 1 (b)"),
    ('~', "focus triangle edge"),
    ('@', "highlighted edge or ray (walkthrough)"),
    ('x', "X axis"),
    ('y', "Y axis"),
    ('z', "Z axis"),
];

/// The ASCII character of a mark (`' '` for [`Mark::None`]).
pub fn mark_char(mark: Mark) -> char {
    match mark {
        Mark::None => ' ',
        Mark::RayVisible => '*',
        Mark::RayHidden => '\'',
        Mark::Origin => 'O',
        Mark::Arrow(d) => match d {
            ArrowDir::Right => '>',
            ArrowDir::Left => '<',
            ArrowDir::Up => '^',
            ArrowDir::Down => 'v',
            ArrowDir::UpRight | ArrowDir::DownLeft => '/',
            ArrowDir::UpLeft | ArrowDir::DownRight => '\\',
        },
        Mark::HitPoint => 'X',
        Mark::PlanePoint => 'P',
        Mark::Behind => ',',
        Mark::SignLine => ';',
        Mark::FocusEdge => '~',
        Mark::Emphasis => '@',
        Mark::AxisX => 'x',
        Mark::AxisY => 'y',
        Mark::AxisZ => 'z',
    }
}
