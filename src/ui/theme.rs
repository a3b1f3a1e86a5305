//! Text styles for the panels, by colour depth and by the terminal's background. Text is in
//! the terminal's own foreground (with bold and dim); colour is used only where it carries
//! meaning (a hit, a miss, a key, a heading, a highlighted entry), and then chosen for the
//! background: light terminals get darker colours. Monochrome uses only attributes.

use ratatui::style::{Color, Modifier, Style};

pub use crate::render::color::{Background, contrast, luminance};
use crate::render::{ColorMode, Rgb};

/// The styles the panels use.
#[derive(Debug, Clone, Copy)]
pub struct Theme {
    /// Ordinary text: the terminal's foreground.
    pub text: Style,
    /// Labels and secondary text.
    pub dim: Style,
    /// Headings.
    pub heading: Style,
    /// A hit, a condition that holds.
    pub good: Style,
    /// A miss, a failed condition, an error.
    pub bad: Style,
    /// Highlighted matrix entries (changed by a step).
    pub changed: Style,
    /// The pivot.
    pub pivot: Style,
    /// Key names in hints and help.
    pub key: Style,
    /// The status bar.
    pub bar: Style,
}

/// The colours with a meaning, per background (true colour; 256 colours take the nearest
/// entry, and these are entries of the cube). Each keeps a contrast of at least 4.5:1 against
/// its kind of background and against the status bar (tested).
pub struct Palette {
    /// Headings.
    pub heading: Rgb,
    /// Hit, holds.
    pub good: Rgb,
    /// Miss, fails.
    pub bad: Rgb,
    /// Keys.
    pub key: Rgb,
    /// The status bar's text and background.
    pub bar: (Rgb, Rgb),
}

/// The palette for a background.
pub fn palette(bg: Background) -> Palette {
    match bg {
        Background::Dark => Palette {
            heading: Rgb(135, 175, 255),
            good: Rgb(95, 215, 95),
            bad: Rgb(255, 95, 95),
            key: Rgb(255, 215, 95),
            bar: (Rgb(238, 238, 238), Rgb(38, 38, 38)),
        },
        Background::Light => Palette {
            heading: Rgb(0, 0, 175),
            good: Rgb(0, 95, 0),
            bad: Rgb(175, 0, 0),
            key: Rgb(95, 0, 135),
            bar: (Rgb(18, 18, 18), Rgb(218, 218, 218)),
        },
    }
}

impl Theme {
    /// The theme for a colour depth on a dark background.
    pub fn for_mode(mode: ColorMode) -> Theme {
        Theme::new(mode, Background::Dark)
    }

    /// The theme for a colour depth and a background.
    pub fn new(mode: ColorMode, bg: Background) -> Theme {
        let plain = Style::default();
        let bold = plain.add_modifier(Modifier::BOLD);
        let dim = plain.add_modifier(Modifier::DIM);
        match mode {
            ColorMode::Mono => Theme {
                text: plain,
                dim: plain,
                heading: bold,
                good: bold,
                bad: bold.add_modifier(Modifier::UNDERLINED),
                changed: plain.add_modifier(Modifier::REVERSED),
                pivot: bold.add_modifier(Modifier::REVERSED),
                key: bold,
                bar: plain.add_modifier(Modifier::REVERSED),
            },
            ColorMode::Ansi16 => {
                // The 16 colours are the terminal's own: the dark ones read on a light
                // background, the bright ones on a dark background.
                let (heading, good, bad, key) = match bg {
                    Background::Dark => (Color::LightBlue, Color::LightGreen, Color::LightRed, Color::Yellow),
                    Background::Light => (Color::Blue, Color::Green, Color::Red, Color::Magenta),
                };
                Theme {
                    text: plain,
                    dim,
                    heading: bold.fg(heading),
                    good: bold.fg(good),
                    bad: bold.fg(bad),
                    changed: plain.fg(Color::Black).bg(Color::Yellow),
                    pivot: plain.fg(Color::Black).bg(Color::LightMagenta),
                    key: plain.fg(key),
                    bar: plain.add_modifier(Modifier::REVERSED),
                }
            }
            ColorMode::Ansi256 | ColorMode::TrueColor => {
                let c = |rgb: Rgb| mode.map(rgb);
                let p = palette(bg);
                Theme {
                    text: plain,
                    dim,
                    heading: bold.fg(c(p.heading)),
                    good: bold.fg(c(p.good)),
                    bad: bold.fg(c(p.bad)),
                    changed: plain.fg(c(Rgb(18, 18, 18))).bg(c(Rgb(255, 215, 95))),
                    pivot: plain.fg(c(Rgb(18, 18, 18))).bg(c(Rgb(215, 135, 255))),
                    key: plain.fg(c(p.key)),
                    bar: plain.fg(c(p.bar.0)).bg(c(p.bar.1)),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Backgrounds people use: black, VS Code / One Dark, Solarized dark; white, Solarized
    /// light, GitHub light's grey.
    const DARK: [Rgb; 3] = [Rgb(0, 0, 0), Rgb(40, 44, 52), Rgb(0, 43, 54)];
    const LIGHT: [Rgb; 3] = [Rgb(255, 255, 255), Rgb(253, 246, 227), Rgb(238, 238, 238)];

    #[test]
    fn meaningful_colours_keep_4_5_to_1_on_their_backgrounds_and_on_the_bar() {
        for (kind, backgrounds) in [(Background::Dark, DARK), (Background::Light, LIGHT)] {
            let p = palette(kind);
            for (name, c) in [("heading", p.heading), ("good", p.good), ("bad", p.bad), ("key", p.key)] {
                for bg in backgrounds.iter().chain([&p.bar.1]) {
                    let r = contrast(c, *bg);
                    assert!(r >= 4.5, "{kind:?} {name} {c:?} on {bg:?}: {r:.2}:1");
                }
            }
            assert!(contrast(p.bar.0, p.bar.1) >= 7.0, "{kind:?} bar text");
            // Palette entries: 256 colours show them exactly, true colour sends them short.
            for c in [p.heading, p.good, p.bad, p.key, p.bar.0, p.bar.1] {
                assert_eq!(ColorMode::Ansi256.map(c), ColorMode::TrueColor.map(c), "{c:?} is an entry");
            }
        }
    }

    #[test]
    fn text_is_in_the_terminals_own_colour() {
        for mode in [ColorMode::TrueColor, ColorMode::Ansi256, ColorMode::Ansi16, ColorMode::Mono] {
            for bg in [Background::Dark, Background::Light] {
                let t = Theme::new(mode, bg);
                assert_eq!((t.text.fg, t.text.bg), (None, None), "{mode:?} {bg:?}");
                assert_eq!((t.dim.fg, t.dim.bg), (None, None), "{mode:?} {bg:?}");
            }
        }
    }

    #[test]
    fn backgrounds_are_told_apart() {
        for c in DARK {
            assert_eq!(Background::of(c), Background::Dark, "{c:?}");
        }
        for c in LIGHT {
            assert_eq!(Background::of(c), Background::Light, "{c:?}");
        }
    }
}
