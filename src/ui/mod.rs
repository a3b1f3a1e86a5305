//! Drawing from `&App`: viewport, system panel (or walkthrough), status line, command line,
//! help. Nothing here computes what a test would want to check; `update` did that.

pub mod panel;
pub mod theme;
pub mod tree;
pub mod walk;

use ratatui::Frame;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Clear, Paragraph, Widget};

use crate::app::keymap::{self, COMMANDS};
use crate::app::layout::{PanelStyle, layout_with};
use crate::app::{App, Mode};
use theme::Theme;

/// Draws the whole screen.
pub fn draw(frame: &mut Frame, app: &App) {
    let area = frame.area();
    let th = Theme::for_mode(app.view.color);
    let areas = layout_with(area.width, area.height, app.view.panel, app.nav.show);
    Viewport(app).render(areas.viewport, frame.buffer_mut());
    if let Some((rect, style)) = areas.panel {
        draw_panel(frame, app, &th, rect, style);
    }
    if let Some((rect, style)) = areas.tree {
        draw_tree(frame, app, &th, rect, style);
    }
    draw_status(frame, app, &th, areas.status);
    if app.input.mode == Mode::Help {
        draw_help(frame, app, &th, area);
    }
}

/// The screen while a scene opens, before the viewer has it: what is opened, the phase and
/// how far it is, and how to cancel.
pub fn draw_opening(frame: &mut Frame, name: &str, phase: &str, fraction: f64) {
    let area = frame.area();
    let th = Theme::for_mode(crate::render::ColorMode::Mono);
    let pct = if fraction > 0.0 { format!(" {:.0} %", fraction * 100.0) } else { String::new() };
    let lines = vec![
        Line::from(Span::styled(format!("opening {name}"), th.text)),
        Line::from(Span::raw(format!("{phase}{pct}…"))),
        Line::from(Span::styled("q, Esc or Ctrl-C cancels", th.dim)),
    ];
    let y = area.y + area.height.saturating_sub(lines.len() as u16) / 2;
    let rect = Rect { y, height: (lines.len() as u16).min(area.height), ..area };
    Clear.render(area, frame.buffer_mut());
    Paragraph::new(lines).alignment(ratatui::layout::Alignment::Center).render(rect, frame.buffer_mut());
}

/// The viewport: the cells `update` encoded.
struct Viewport<'a>(&'a App);

impl Widget for Viewport<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let cells = &self.0.cache.cells;
        for y in 0..area.height {
            for x in 0..area.width {
                let Some(c) = cells.get(x as usize, y as usize) else { continue };
                if let Some(cell) = buf.cell_mut((area.x + x, area.y + y)) {
                    cell.set_char(c.ch).set_fg(c.fg).set_bg(c.bg);
                }
            }
        }
    }
}

fn draw_panel(frame: &mut Frame, app: &App, th: &Theme, rect: Rect, style: PanelStyle) {
    let block = match style {
        PanelStyle::Below => Block::default().borders(Borders::TOP).border_style(th.dim),
        _ => Block::default().borders(Borders::LEFT).border_style(th.dim),
    };
    let inner = block.inner(rect);
    frame.render_widget(block, rect);
    let inner = Rect { x: inner.x + 1, width: inner.width.saturating_sub(1), ..inner };
    let scroll = app.walk.as_ref().map(|w| w.scroll).unwrap_or(0);
    let lines = match &app.walk {
        Some(w) => walk::lines(w, th, inner.width),
        None if style == PanelStyle::Below => {
            // Two columns: the triangle and its system left, the solution and verdict right.
            let panel = panel::lines(app, th, inner.width, style);
            let half = inner.width / 2;
            // A column of space between the two, so that a clipped left line never runs into
            // the right one.
            frame
                .render_widget(Paragraph::new(panel.system), Rect { width: half.saturating_sub(1), ..inner });
            frame.render_widget(
                Paragraph::new(panel.solution),
                Rect { x: inner.x + half, width: inner.width - half, ..inner },
            );
            return;
        }
        None => panel::lines(app, th, inner.width, style).into_lines(),
    };
    // Never past the end of the page: the last line stays at the bottom.
    let scroll = scroll.min(lines.len().saturating_sub(inner.height as usize));
    frame.render_widget(Paragraph::new(lines).scroll((scroll.min(u16::MAX as usize) as u16, 0)), inner);
}

fn draw_tree(frame: &mut Frame, app: &App, th: &Theme, rect: Rect, style: PanelStyle) {
    let block = match style {
        PanelStyle::Below => Block::default().borders(Borders::TOP).border_style(th.dim),
        _ => Block::default().borders(Borders::LEFT).border_style(th.dim),
    };
    let inner = block.inner(rect);
    frame.render_widget(block, rect);
    let inner = Rect { x: inner.x + 1, width: inner.width.saturating_sub(1), ..inner };
    let lines = tree::lines(app, th, inner.width, inner.height as usize);
    frame.render_widget(Paragraph::new(lines), inner);
}

fn draw_status(frame: &mut Frame, app: &App, th: &Theme, rect: Rect) {
    if rect.height == 0 {
        return;
    }
    let buf = frame.buffer_mut();
    buf.set_style(rect, th.bar);
    let hit = app.is_hit();
    let mut spans = vec![
        Span::styled(" r ", th.key),
        Span::raw(vec(app.query.ray.origin)),
        Span::styled("  d ", th.key),
        Span::raw(vec(app.query.ray.dir)),
        Span::raw("  "),
        Span::styled(if hit { "HIT" } else { "MISS" }, if hit { th.good } else { th.bad }),
    ];
    // Hidden nodes change what the ray hits: say so first, before anything is cut off.
    let hidden = app.nav.hidden_count();
    if hidden > 0 {
        spans.push(Span::styled(format!("  {hidden} hidden"), th.key));
    }
    if let Some(h) = app.nav.through_hidden {
        spans.push(Span::styled(
            format!(", ray through node {}", app.world.scene().origin(h.triangle).node),
            th.bad,
        ));
    }
    match app.query.closest {
        Some(h) => {
            let o = app.world.scene().origin(h.triangle);
            spans.push(Span::raw(format!(
                "  tri {} ({}/{}/{}/{} {})",
                h.triangle,
                o.node,
                o.mesh,
                o.primitive,
                o.local,
                app.world.scene().node_label(o.node)
            )));
        }
        None => spans.push(Span::raw("  no hit")),
    }
    if let Some(g) = app.view.gltf() {
        spans.push(Span::styled(format!("  camera {}", g.camera), th.key));
    }
    spans.push(Span::raw(format!("  {} tris", app.world.scene().len())));
    if app.query.rules.assignment {
        spans.push(Span::styled("  assignment rules", th.key));
    }
    if app.aim.animating {
        spans.push(Span::styled("  ▶ anim", th.key));
    }
    if app.view.clock
        && let Some(t) = app.aim.query_time
    {
        spans.push(Span::raw(format!("  {:.2} ms", t.as_secs_f64() * 1e3)));
    }
    Paragraph::new(Line::from(spans)).style(th.bar).render(Rect { height: 1, ..rect }, buf);
    if rect.height < 2 {
        return;
    }
    let second = Rect { y: rect.y + 1, height: 1, ..rect };
    let line = match (&app.input.mode, &app.input.message) {
        (Mode::Command, _) => {
            let l = &app.input.line;
            let (before, after): (String, String) = {
                let chars: Vec<char> = l.text.chars().collect();
                (chars[..l.cursor].iter().collect(), chars[l.cursor..].iter().collect())
            };
            let cursor_char = after.chars().next().map(|c| c.to_string()).unwrap_or_else(|| " ".into());
            let rest: String = after.chars().skip(1).collect();
            Line::from(vec![
                Span::raw(":"),
                Span::raw(before),
                Span::styled(cursor_char, Style::default().add_modifier(ratatui::style::Modifier::REVERSED)),
                Span::raw(rest),
            ])
        }
        (_, Some(m)) => {
            Line::from(Span::styled(format!(" {}", m.text), if m.error { th.bad } else { th.text }))
        }
        _ => hints(app, th),
    };
    Paragraph::new(line).style(th.bar).render(second, buf);
}

/// Decimals of numbers on screen (the walkthrough has its own precision).
pub const DECIMALS: usize = 3;

/// A number as the screen shows it.
fn num(x: f64) -> String {
    crate::fmt::fixed(x, DECIMALS)
}

/// A vector as the screen shows it.
fn vec(v: glam::DVec3) -> String {
    crate::fmt::vec_fixed(v, DECIMALS)
}

fn hints(app: &App, th: &Theme) -> Line<'static> {
    let items = keymap::status_hints(app.nav.keys, app.walk.is_some());
    let mut spans = vec![Span::raw(" ")];
    for (k, what) in items {
        spans.push(Span::styled(k.to_string(), th.key));
        spans.push(Span::raw(format!(" {what}  ")));
    }
    Line::from(spans)
}

/// The help text, generated from the keymap table itself.
pub fn help_lines(th: &Theme) -> Vec<Line<'static>> {
    let mut out = vec![
        Line::from(Span::styled("trisect — keys (generated from the keymap)", th.heading)),
        Line::default(),
    ];
    let mut groups: Vec<(&str, Vec<(String, &str)>)> = Vec::new();
    for b in keymap::normal().into_iter().chain(keymap::nodes()).chain(keymap::walkthrough()) {
        let g = match groups.iter_mut().find(|(name, _)| *name == b.group) {
            Some(g) => g,
            None => {
                groups.push((b.group, Vec::new()));
                groups.last_mut().expect("just pushed")
            }
        };
        match g.1.iter_mut().find(|(_, h)| *h == b.help) {
            Some((keys, _)) => {
                keys.push(' ');
                keys.push_str(&b.key.to_string());
            }
            None => g.1.push((b.key.to_string(), b.help)),
        }
    }
    // A key (or command, or character) column, already padded, then its text.
    let row = |left: String, right: &str| {
        Line::from(vec![Span::styled(left, th.key), Span::styled(right.to_string(), th.text)])
    };
    for (name, rows) in groups {
        out.push(Line::from(Span::styled(name.to_string(), th.heading)));
        for (keys, help) in rows {
            out.push(row(format!("  {keys:<22} "), help));
        }
        out.push(Line::default());
    }
    out.push(Line::from(Span::styled("Commands (type : then Enter)", th.heading)));
    for (syntax, what) in COMMANDS {
        out.push(row(format!("  {syntax:<34} "), what));
    }
    out.push(Line::default());
    out.push(Line::from(Span::styled("ASCII mode characters", th.heading)));
    for (c, what) in crate::render::ASCII_LEGEND {
        out.push(row(format!("  {c}  "), what));
    }
    out.push(Line::default());
    out.push(Line::from(Span::styled(
        "Mouse (optional): click aims the ray through that pixel; the wheel zooms.",
        th.dim,
    )));
    out
}

fn draw_help(frame: &mut Frame, app: &App, th: &Theme, area: Rect) {
    let w = area.width.min(96).max(area.width.min(20));
    let h = area.height.saturating_sub(2).max(area.height.min(3));
    let rect =
        Rect { x: area.x + (area.width - w) / 2, y: area.y + (area.height - h) / 2, width: w, height: h };
    frame.render_widget(Clear, rect);
    let lines = help_lines(th);
    let max_scroll = lines.len().saturating_sub(h.saturating_sub(2) as usize);
    let scroll = app.input.help_scroll.min(max_scroll);
    let block = Block::default()
        .borders(Borders::ALL)
        .border_style(th.dim)
        .title(Span::styled(" help — Esc closes, ↑↓ PgUp PgDn scroll ", th.heading));
    frame.render_widget(Paragraph::new(lines).block(block).scroll((scroll as u16, 0)), rect);
}
