//! The frames a script prints: the screen as text, with SGR colours, or the state as JSON.

use ratatui::buffer::Buffer;
use ratatui::style::{Color, Modifier};

use super::{ScriptFormat, state_json};
use crate::app::App;

pub(super) fn join_frames(frames: &[String], format: ScriptFormat) -> String {
    if frames.len() == 1 || format.is_json() {
        return frames.concat();
    }
    let mut out = String::new();
    for (i, f) in frames.iter().enumerate() {
        out.push_str(&format!("--- frame {} ---\n", i + 1));
        out.push_str(f);
    }
    out
}

pub(super) fn frame(buf: &Buffer, app: &App, format: ScriptFormat, n: usize) -> String {
    match format {
        ScriptFormat::Text => buffer_text(&with_classes(buf, app)),
        ScriptFormat::Ansi => buffer_ansi(buf),
        ScriptFormat::Json | ScriptFormat::Jsonl => {
            let mut v = state_json(app);
            v["frame"] = serde_json::json!(n);
            let mut s = match format {
                ScriptFormat::Json => crate::safe::json_pretty(&v),
                _ => crate::safe::json_compact(&v),
            };
            s.push('\n');
            s
        }
    }
}

/// The screen with each viewport cell that shows the render replaced by its class character
/// ([`crate::render::CLASS_LEGEND`]): in half-block and braille cells colour is what tells
/// the hit from the rest, and plain text has none. Cells drawn over the viewport (help, labels)
/// stay as they are; ASCII cells already are their meaning.
fn with_classes(buf: &Buffer, app: &App) -> Buffer {
    let mut out = buf.clone();
    if app.view.cells == crate::render::CellMode::Ascii {
        return out;
    }
    let vp = app.areas().viewport;
    let cells = &app.cache.cells;
    for y in 0..vp.height {
        for x in 0..vp.width {
            let (Some(drawn), Some(class)) =
                (cells.get(x as usize, y as usize), cells.class(x as usize, y as usize))
            else {
                continue;
            };
            if let Some(cell) = out.cell_mut((vp.x + x, vp.y + y))
                && cell.symbol().chars().eq([drawn.ch])
            {
                cell.set_char(class);
            }
        }
    }
    out
}

/// The screen as plain text, one line per row, trailing spaces removed.
pub fn buffer_text(buf: &Buffer) -> String {
    let area = buf.area;
    let mut out = String::with_capacity((area.width as usize + 1) * area.height as usize);
    for y in 0..area.height {
        let mut line = String::new();
        for x in 0..area.width {
            if let Some(c) = buf.cell((x, y)) {
                line.push_str(c.symbol());
            }
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

/// The screen with SGR colour escapes (for a terminal or `less -R`).
pub fn buffer_ansi(buf: &Buffer) -> String {
    let area = buf.area;
    let mut out = String::new();
    for y in 0..area.height {
        let mut last: Option<(Color, Color, Modifier)> = None;
        for x in 0..area.width {
            let Some(c) = buf.cell((x, y)) else { continue };
            let style = (c.fg, c.bg, c.modifier);
            if last != Some(style) {
                out.push_str("\x1b[0");
                sgr(&mut out, c.fg, true);
                sgr(&mut out, c.bg, false);
                if c.modifier.contains(Modifier::BOLD) {
                    out.push_str(";1");
                }
                if c.modifier.contains(Modifier::UNDERLINED) {
                    out.push_str(";4");
                }
                if c.modifier.contains(Modifier::REVERSED) {
                    out.push_str(";7");
                }
                out.push('m');
                last = Some(style);
            }
            out.push_str(c.symbol());
        }
        out.push_str("\x1b[0m\n");
    }
    out
}

fn sgr(out: &mut String, c: Color, fg: bool) {
    let base = if fg { 30 } else { 40 };
    let s = match c {
        Color::Reset => return,
        Color::Black => format!("{}", base),
        Color::Red => format!("{}", base + 1),
        Color::Green => format!("{}", base + 2),
        Color::Yellow => format!("{}", base + 3),
        Color::Blue => format!("{}", base + 4),
        Color::Magenta => format!("{}", base + 5),
        Color::Cyan => format!("{}", base + 6),
        Color::Gray => format!("{}", base + 7),
        Color::DarkGray => format!("{}", base + 60),
        Color::LightRed => format!("{}", base + 61),
        Color::LightGreen => format!("{}", base + 62),
        Color::LightYellow => format!("{}", base + 63),
        Color::LightBlue => format!("{}", base + 64),
        Color::LightMagenta => format!("{}", base + 65),
        Color::LightCyan => format!("{}", base + 66),
        Color::White => format!("{}", base + 67),
        Color::Indexed(i) => format!("{};5;{i}", base + 8),
        Color::Rgb(r, g, b) => format!("{};2;{r};{g};{b}", base + 8),
    };
    out.push(';');
    out.push_str(&s);
}
