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
    let mut ov = Overlay { width: 2, height: 4, marks: vec![Mark::None; 8], regions: Vec::new() };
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
    let mut ov = Overlay { width: 4, height: 4, marks: vec![Mark::None; 16], regions: Vec::new() };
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
    let mut ov = Overlay { width: w, height: 2, marks: vec![Mark::None; 2 * w], regions: Vec::new() };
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
fn sign_regions_tint_the_background_and_name_their_cells() {
    // Two cells of background in half-block: the left one in region 1, the right in 6.
    let fb = Framebuffer::empty(2, 2);
    let ov = Overlay { width: 2, height: 2, marks: vec![Mark::None; 4], regions: vec![1, 6, 1, 6] };
    let pal = Palette {
        hit: None,
        focus: None,
        color: ColorMode::TrueColor,
        mode: CellMode::HalfBlock,
        colors: Default::default(),
    };
    let g = encode(&fb, &ov, &pal);
    assert_eq!(g.classes, vec!['1', '6']);
    let expect = |c: Rgb| super::Mapper::new(ColorMode::TrueColor).map(c);
    let tinted = color::BACKGROUND.mix(super::super::SIGN_REGIONS[0].1, super::REGION_TINT);
    assert_eq!(g.cells[0].fg, expect(tinted));
    assert_ne!(g.cells[0].fg, g.cells[1].fg, "regions differ in colour");
    assert_ne!(g.cells[0].fg, expect(color::BACKGROUND));
    // In 256 colours the six tints stay six colours.
    let in256: std::collections::HashSet<Color> = crate::render::SIGN_REGIONS
        .iter()
        .map(|(_, c)| ColorMode::Ansi256.map(color::BACKGROUND.mix(*c, super::REGION_TINT)))
        .collect();
    assert_eq!(in256.len(), 6, "{in256:?}");
    // Without regions, plain background.
    let plain = encode(&fb, &Overlay { regions: Vec::new(), ..ov.clone() }, &pal);
    assert_eq!(plain.classes, vec![' ', ' ']);
    assert_eq!(plain.cells[0].fg, expect(color::BACKGROUND));
    // Braille tints its blank cells' background too.
    let br = encode(&fb, &ov, &Palette { mode: CellMode::Braille, ..pal });
    assert_eq!(br.cells[0].bg, expect(tinted));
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
    let ov = Overlay { width: 1, height: 2, marks: vec![Mark::None; 2], regions: Vec::new() };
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

#[test]
fn surface_colours_show_in_colour_and_as_luminance_in_characters() {
    // Two pixels of other triangles at full light: one black, one white material colour.
    let mut fb = Framebuffer::empty(2, 1);
    fb.tri = vec![1, 2];
    fb.shade = vec![255, 255];
    fb.albedo = vec![Some(Rgb(0, 0, 0)), Some(Rgb(255, 255, 255))];
    let ov = Overlay { width: 2, height: 1, marks: vec![Mark::None; 2], regions: Vec::new() };
    let pal = |color, mode| Palette { hit: None, focus: None, color, mode, colors: Default::default() };
    // True colour: the material's colours, not the theme's triangle colour.
    let px = encode_pixel_grid(&fb, &ov, &pal(ColorMode::TrueColor, CellMode::HalfBlock));
    assert_eq!(px, vec![Rgb(0, 0, 0), Rgb(255, 255, 255)]);
    // ASCII in monochrome: black is drawn lighter than white (the ramp follows luminance).
    let cells = encode(&fb, &ov, &pal(ColorMode::Mono, CellMode::Ascii));
    let rank = |c: char| ASCII_RAMP.iter().position(|r| *r == c).expect("a ramp character");
    assert!(rank(cells.cells[0].ch) < rank(cells.cells[1].ch), "{:?}", cells.cells);
    // Without a material colour the shade alone decides, as before.
    fb.albedo = vec![None, None];
    let cells = encode(&fb, &ov, &pal(ColorMode::Mono, CellMode::Ascii));
    assert_eq!(cells.cells[0].ch, cells.cells[1].ch);
}
