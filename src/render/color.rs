//! Colours: the palette in true colour, the terminal's colour depth, and nearest-colour
//! mapping to the 256- and 16-colour palettes.
//!
//! Nearest means nearest in OKLab (a perceptual space): a dark red stays red instead of
//! turning into black or grey. The conversion uses basic arithmetic only (the sRGB curve and
//! the cube roots by Newton's method), so the choice is the same on every machine. The
//! 256-colour mapping searches the 6×6×6 cube and the grey ramp (16..=255), never the first
//! 16 entries, whose values depend on the terminal's theme.

use std::collections::HashMap;
use std::sync::OnceLock;

use ratatui::style::Color;

/// A true-colour value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// Each channel times `k / 255`, rounded.
    pub fn scale(self, k: u8) -> Rgb {
        let f = |c: u8| ((c as u32 * k as u32 + 127) / 255) as u8;
        Rgb(f(self.0), f(self.1), f(self.2))
    }

    /// `self` blended towards `other` by `k / 255` (0 = self, 255 = other), rounded.
    pub fn mix(self, other: Rgb, k: u8) -> Rgb {
        let f = |a: u8, b: u8| ((a as u32 * (255 - k as u32) + b as u32 * k as u32 + 127) / 255) as u8;
        Rgb(f(self.0, other.0), f(self.1, other.1), f(self.2, other.2))
    }

    /// Relative luminance 0..=255 (Rec. 709 weights on the encoded values).
    pub fn luma(self) -> u8 {
        ((self.0 as u32 * 54 + self.1 as u32 * 183 + self.2 as u32 * 19 + 128) >> 8) as u8
    }
}

/// The colours of what the viewport is about — the triangles, the hit, the focus, the ray —
/// which a config file may change; the defaults are the constants below.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SceneColors {
    /// Triangles other than the hit and the focus ([`TRIANGLE`]).
    pub triangle: Rgb,
    /// The hit triangle ([`HIT`]).
    pub hit: Rgb,
    /// The focus triangle when it is not the hit ([`FOCUS`]).
    pub focus: Rgb,
    /// The ray where it is visible ([`RAY`]).
    pub ray: Rgb,
    /// The ray behind a surface ([`RAY_HIDDEN`]; a custom ray colour at 40 % otherwise).
    pub ray_hidden: Rgb,
}

impl Default for SceneColors {
    fn default() -> SceneColors {
        SceneColors { triangle: TRIANGLE, hit: HIT, focus: FOCUS, ray: RAY, ray_hidden: RAY_HIDDEN }
    }
}

impl Rgb {
    /// `#rrggbb` (or `rrggbb`), as config files write colours.
    pub fn parse_hex(s: &str) -> Option<Rgb> {
        let h = s.strip_prefix('#').unwrap_or(s);
        if h.len() != 6 || !h.bytes().all(|b| b.is_ascii_hexdigit()) {
            return None;
        }
        let c = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).ok();
        Some(Rgb(c(0)?, c(2)?, c(4)?))
    }
}

/// Background: very dark grey (entry 233 of the 256-colour ramp, so that it costs a short
/// escape in true colour too).
pub const BACKGROUND: Rgb = Rgb(18, 18, 18);
/// Triangles other than the hit and the focus: blue, times the shade (a blue whose 256- and
/// 16-colour neighbours are blues too, not the cyan-blues of the cube's 0/95/175 column).
pub const TRIANGLE: Rgb = Rgb(40, 70, 230);
/// The hit triangle: red, times the shade.
pub const HIT: Rgb = Rgb(235, 40, 40);
/// The focus triangle when it is not the hit: a lighter cyan-blue, times the shade.
pub const FOCUS: Rgb = Rgb(80, 200, 255);
/// Grid lines at full coverage: dim grey (entry 240 of the ramp; each coverage step over the
/// background is another ramp entry).
pub const GRID: Rgb = Rgb(88, 88, 88);
// The ray and the marks are entries of the 256-colour cube (the animation redraws them every
// frame: in true colour they then cost a short escape).

/// The ray where it is visible: bright green (cube entry 83).
pub const RAY: Rgb = Rgb(95, 255, 95);
/// The ray behind a surface: dim green (entry 22).
pub const RAY_HIDDEN: Rgb = Rgb(0, 95, 0);
/// The ray origin: bright, pale green (entry 157).
pub const ORIGIN: Rgb = Rgb(175, 255, 175);
/// The arrowhead: a lime yellow, so that the tip stands out from the ray's green (entry 191).
pub const ARROW: Rgb = Rgb(215, 255, 95);
/// The hit point: white (entry 231).
pub const HIT_POINT: Rgb = Rgb(255, 255, 255);
/// The plane point of a miss: orange, apart from the hit point's white.
pub const PLANE_POINT: Rgb = Rgb(255, 150, 40);
/// Focus triangle edges: yellow (entry 220).
pub const FOCUS_EDGE: Rgb = Rgb(255, 215, 0);
/// The walkthrough's emphasis: magenta.
pub const EMPHASIS: Rgb = Rgb(255, 60, 255);
/// Gizmo X: a light red, brighter and paler than the hit red.
pub const AXIS_X: Rgb = Rgb(255, 140, 140);
/// Gizmo Y: a muted green, between the hidden and the visible ray's.
pub const AXIS_Y: Rgb = Rgb(120, 185, 120);
/// Gizmo Z: a light blue, brighter and paler than the triangles' blue.
pub const AXIS_Z: Rgb = Rgb(130, 160, 255);

/// The terminal's background, as detected (OSC 11), configured (`--theme`, `TRISECT_THEME`,
/// `:theme`) or assumed (dark).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Background {
    /// A dark background (the default).
    #[default]
    Dark,
    /// A light background.
    Light,
}

impl Background {
    /// `dark` or `light`.
    pub fn label(self) -> &'static str {
        match self {
            Background::Dark => "dark",
            Background::Light => "light",
        }
    }

    /// From `dark` or `light`, in any case (as `--theme` parses it).
    pub fn parse(s: &str) -> Option<Background> {
        <Background as clap::ValueEnum>::from_str(s.trim(), true).ok()
    }

    /// The kind of a background colour: light when its relative luminance is above that of
    /// a middle grey.
    pub fn of(c: Rgb) -> Background {
        if luminance(c) > 0.18 { Background::Light } else { Background::Dark }
    }
}

/// Relative luminance (WCAG 2): 0 for black, 1 for white.
pub fn luminance(c: Rgb) -> f64 {
    let lin = |v: u8| {
        let s = v as f64 / 255.0;
        if s <= 0.04045 { s / 12.92 } else { ((s + 0.055) / 1.055).powf(2.4) }
    };
    0.2126 * lin(c.0) + 0.7152 * lin(c.1) + 0.0722 * lin(c.2)
}

/// WCAG contrast ratio of two colours, 1 to 21.
pub fn contrast(a: Rgb, b: Rgb) -> f64 {
    let (la, lb) = (luminance(a), luminance(b));
    (la.max(lb) + 0.05) / (la.min(lb) + 0.05)
}

/// Colour depth of the terminal. Its names (`truecolor`, `256`, `16`, `mono`, with the
/// aliases `24bit`, `true`, `none`) are the same for `--color` and `:color`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, clap::ValueEnum)]
pub enum ColorMode {
    /// 24-bit colour.
    #[default]
    #[value(name = "truecolor", alias = "24bit", alias = "true")]
    TrueColor,
    /// The xterm 256-colour palette.
    #[value(name = "256")]
    Ansi256,
    /// The 16 named ANSI colours.
    #[value(name = "16")]
    Ansi16,
    /// No colour: characters carry the picture.
    #[value(name = "mono", alias = "none", alias = "monochrome")]
    Mono,
}

impl std::str::FromStr for ColorMode {
    type Err = String;

    /// `truecolor`, `256`, `16` or `mono` (and the aliases), in any case.
    fn from_str(s: &str) -> Result<ColorMode, String> {
        <ColorMode as clap::ValueEnum>::from_str(s, true)
            .map_err(|_| format!("'{s}': expected truecolor, 256, 16 or mono"))
    }
}

impl std::fmt::Display for ColorMode {
    /// The canonical name (`truecolor`, `256`, `16`, `mono`), as a snapshot header keeps it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = clap::ValueEnum::to_possible_value(self).expect("no variant is skipped");
        f.write_str(v.get_name())
    }
}

impl ColorMode {
    /// The name for people: "true colour", "256 colours", "16 colours", "monochrome".
    pub fn label(self) -> &'static str {
        match self {
            ColorMode::TrueColor => "true colour",
            ColorMode::Ansi256 => "256 colours",
            ColorMode::Ansi16 => "16 colours",
            ColorMode::Mono => "monochrome",
        }
    }

    /// The next depth down (true colour → 256 → 16 → mono → true colour), as `M` cycles.
    pub fn next(self) -> ColorMode {
        match self {
            ColorMode::TrueColor => ColorMode::Ansi256,
            ColorMode::Ansi256 => ColorMode::Ansi16,
            ColorMode::Ansi16 => ColorMode::Mono,
            ColorMode::Mono => ColorMode::TrueColor,
        }
    }

    /// From the environment: `no_color` (NO_COLOR set and non-empty) → Mono;
    /// `COLORTERM` = `truecolor` or `24bit` → TrueColor; `TERM` containing `256color` →
    /// Ansi256; `TERM` = `dumb` → Mono; otherwise Ansi16.
    pub fn detect(colorterm: Option<&str>, term: Option<&str>, no_color: bool) -> ColorMode {
        if no_color {
            return ColorMode::Mono;
        }
        if let Some(ct) = colorterm {
            let ct = ct.trim().to_ascii_lowercase();
            if ct == "truecolor" || ct == "24bit" {
                return ColorMode::TrueColor;
            }
        }
        match term.map(|t| t.trim().to_ascii_lowercase()) {
            Some(t) if t.contains("256color") => ColorMode::Ansi256,
            Some(t) if t == "dumb" => ColorMode::Mono,
            _ => ColorMode::Ansi16,
        }
    }

    /// The terminal colour for a true-colour value in this mode.
    pub fn map(self, c: Rgb) -> Color {
        match self {
            // A colour that is exactly an entry of the xterm palette's cube or grey ramp is
            // sent as that entry: the same colour in about half the bytes.
            ColorMode::TrueColor => exact_256(c).map_or(Color::Rgb(c.0, c.1, c.2), Color::Indexed),
            ColorMode::Ansi256 => Color::Indexed(nearest_256(c)),
            ColorMode::Ansi16 => nearest_16(c),
            ColorMode::Mono => Color::Reset,
        }
    }
}

/// [`ColorMode::map`] with a cache, for one encoding pass (a frame has few distinct colours).
pub(crate) struct Mapper {
    mode: ColorMode,
    cache: HashMap<Rgb, Color>,
}

impl Mapper {
    pub fn new(mode: ColorMode) -> Mapper {
        Mapper { mode, cache: HashMap::new() }
    }

    pub fn map(&mut self, c: Rgb) -> Color {
        match self.mode {
            ColorMode::TrueColor | ColorMode::Mono => self.mode.map(c),
            mode => *self.cache.entry(c).or_insert_with(|| mode.map(c)),
        }
    }
}

/// The palette entry 16..=255 whose xterm value is exactly `c`, if any (the first 16 are
/// never used: terminals theme them).
/// Arithmetic, not a lookup: true colour maps every pixel's colour through it.
pub fn exact_256(c: Rgb) -> Option<u8> {
    let level = |v: u8| CUBE_LEVELS.iter().position(|&l| l == v).map(|i| i as u8);
    if let (Some(r), Some(g), Some(b)) = (level(c.0), level(c.1), level(c.2)) {
        return Some(16 + 36 * r + 6 * g + b);
    }
    let Rgb(r, g, b) = c;
    (r == g && g == b && (8..=238).contains(&r) && (r - 8).is_multiple_of(10)).then(|| 232 + (r - 8) / 10)
}

/// The six levels of each channel of the 6×6×6 cube (entries 16..=231).
const CUBE_LEVELS: [u8; 6] = [0, 95, 135, 175, 215, 255];

/// The xterm value of palette entry 16..=255.
pub fn xterm_rgb(index: u8) -> Rgb {
    match index {
        0..=15 => ANSI16[index as usize].1,
        16..=231 => {
            let i = index - 16;
            Rgb(
                CUBE_LEVELS[(i / 36) as usize],
                CUBE_LEVELS[(i / 6 % 6) as usize],
                CUBE_LEVELS[(i % 6) as usize],
            )
        }
        _ => {
            let g = 8 + 10 * (index - 232);
            Rgb(g, g, g)
        }
    }
}

/// The 16 named colours with xterm's default values.
pub const ANSI16: [(Color, Rgb); 16] = [
    (Color::Black, Rgb(0, 0, 0)),
    (Color::Red, Rgb(205, 0, 0)),
    (Color::Green, Rgb(0, 205, 0)),
    (Color::Yellow, Rgb(205, 205, 0)),
    (Color::Blue, Rgb(0, 0, 238)),
    (Color::Magenta, Rgb(205, 0, 205)),
    (Color::Cyan, Rgb(0, 205, 205)),
    (Color::Gray, Rgb(229, 229, 229)),
    (Color::DarkGray, Rgb(127, 127, 127)),
    (Color::LightRed, Rgb(255, 0, 0)),
    (Color::LightGreen, Rgb(0, 255, 0)),
    (Color::LightYellow, Rgb(255, 255, 0)),
    (Color::LightBlue, Rgb(92, 92, 255)),
    (Color::LightMagenta, Rgb(255, 0, 255)),
    (Color::LightCyan, Rgb(0, 255, 255)),
    (Color::White, Rgb(255, 255, 255)),
];

type Lab = [f64; 3];

fn nearest_256(c: Rgb) -> u8 {
    static TABLE: OnceLock<Vec<Lab>> = OnceLock::new();
    let table = TABLE.get_or_init(|| (16..=255u8).map(|i| oklab(xterm_rgb(i))).collect());
    16 + argmin(table, oklab(c)) as u8
}

fn nearest_16(c: Rgb) -> Color {
    static TABLE: OnceLock<Vec<Lab>> = OnceLock::new();
    let table = TABLE.get_or_init(|| ANSI16.iter().map(|(_, rgb)| oklab(*rgb)).collect());
    ANSI16[argmin(table, oklab(c))].0
}

/// The index of the entry nearest to `p` (the first on a tie).
fn argmin(table: &[Lab], p: Lab) -> usize {
    let mut best = (f64::INFINITY, 0);
    for (i, q) in table.iter().enumerate() {
        let d = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]);
        if d < best.0 {
            best = (d, i);
        }
    }
    best.1
}

/// sRGB to OKLab (Björn Ottosson's matrices).
fn oklab(c: Rgb) -> Lab {
    let lin = crate::srgb::linear_table();
    let (r, g, b) = (lin[c.0 as usize], lin[c.1 as usize], lin[c.2 as usize]);
    let l = cbrt(0.4122214708 * r + 0.5363325363 * g + 0.0514459929 * b);
    let m = cbrt(0.2119034982 * r + 0.6806995451 * g + 0.1073969566 * b);
    let s = cbrt(0.0883024619 * r + 0.2817188376 * g + 0.6299787005 * b);
    [
        0.2104542553 * l + 0.7936177850 * m - 0.0040720468 * s,
        1.9779984951 * l - 2.4285922050 * m + 0.4505937099 * s,
        0.0259040371 * l + 0.7827717662 * m - 0.8086757660 * s,
    ]
}

/// The cube root of `a` ≥ 0 (an exponent-bits guess, then Newton's method).
fn cbrt(a: f64) -> f64 {
    if a <= 0.0 {
        return 0.0;
    }
    let mut y = f64::from_bits(a.to_bits() / 3 + 0x2A9F_7893_782D_A1CE);
    for _ in 0..6 {
        y = (2.0 * y + a / (y * y)) / 3.0;
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_roots_match_libm() {
        for i in 0..=1000 {
            let a = i as f64 / 1000.0;
            assert!((cbrt(a) - a.cbrt()).abs() < 1e-14, "cbrt({a}) = {} vs {}", cbrt(a), a.cbrt());
        }
        for i in 0..=255 {
            let c = i as f64 / 255.0;
            let exact = if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) };
            let got = crate::srgb::linear_table()[i];
            assert!((got - exact).abs() < 1e-12, "linear({i}) = {got} vs {exact}");
        }
    }

    #[test]
    fn exact_entries_are_found_and_nothing_else() {
        // The oracle: search the palette.
        for r in (0..=255u8).step_by(5).chain([8, 18, 28, 238, 95, 135, 175, 215]) {
            for (g, b) in [(r, r), (0, 0), (95, 255), (r, 0), (255, r)] {
                let c = Rgb(r, g, b);
                let want = (16..=255u8).find(|&i| xterm_rgb(i) == c);
                assert_eq!(exact_256(c), want, "{c:?}");
            }
        }
        for i in 16..=255u8 {
            assert_eq!(exact_256(xterm_rgb(i)), Some(i));
        }
    }

    #[test]
    fn palette_entries_map_to_themselves() {
        for i in 16..=255u8 {
            let c = xterm_rgb(i);
            assert_eq!(xterm_rgb(nearest_256(c)), c, "entry {i} = {c:?}");
        }
        for (color, rgb) in ANSI16 {
            assert_eq!(nearest_16(rgb), color, "{rgb:?}");
        }
    }
}
