//! Text styles for the panels, by colour depth. Monochrome uses only modifiers.

use ratatui::style::{Color, Modifier, Style};

use crate::render::{ColorMode, Rgb};

/// The styles the panels use.
#[derive(Debug, Clone, Copy)]
pub struct Theme {
    /// Ordinary text.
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
    /// The status bar background.
    pub bar: Style,
}

impl Theme {
    /// The theme for a colour depth.
    pub fn for_mode(mode: ColorMode) -> Theme {
        match mode {
            ColorMode::Mono => Theme {
                text: Style::default(),
                dim: Style::default(),
                heading: Style::default().add_modifier(Modifier::BOLD),
                good: Style::default().add_modifier(Modifier::BOLD),
                bad: Style::default().add_modifier(Modifier::BOLD | Modifier::UNDERLINED),
                changed: Style::default().add_modifier(Modifier::REVERSED),
                pivot: Style::default().add_modifier(Modifier::REVERSED | Modifier::BOLD),
                key: Style::default().add_modifier(Modifier::BOLD),
                bar: Style::default().add_modifier(Modifier::REVERSED),
            },
            ColorMode::Ansi16 => Theme {
                text: Style::default().fg(Color::White),
                dim: Style::default().fg(Color::DarkGray),
                heading: Style::default().fg(Color::Cyan).add_modifier(Modifier::BOLD),
                good: Style::default().fg(Color::LightGreen).add_modifier(Modifier::BOLD),
                bad: Style::default().fg(Color::LightRed).add_modifier(Modifier::BOLD),
                changed: Style::default().fg(Color::Black).bg(Color::Yellow),
                pivot: Style::default().fg(Color::Black).bg(Color::LightMagenta),
                key: Style::default().fg(Color::Yellow),
                bar: Style::default().fg(Color::White).bg(Color::Blue),
            },
            ColorMode::Ansi256 | ColorMode::TrueColor => {
                let rgb = |r, g, b| mode.map(Rgb(r, g, b));
                Theme {
                    text: Style::default().fg(rgb(220, 220, 220)),
                    dim: Style::default().fg(rgb(130, 130, 140)),
                    heading: Style::default().fg(rgb(120, 200, 255)).add_modifier(Modifier::BOLD),
                    good: Style::default().fg(rgb(90, 230, 110)).add_modifier(Modifier::BOLD),
                    bad: Style::default().fg(rgb(255, 90, 80)).add_modifier(Modifier::BOLD),
                    changed: Style::default().fg(rgb(20, 20, 20)).bg(rgb(250, 210, 90)),
                    pivot: Style::default().fg(rgb(20, 20, 20)).bg(rgb(230, 130, 250)),
                    key: Style::default().fg(rgb(250, 210, 90)),
                    bar: Style::default().fg(rgb(230, 230, 230)).bg(rgb(40, 44, 60)),
                }
            }
        }
    }
}
