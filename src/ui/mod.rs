//! Drawing from `&App`: viewport, system panel (or walkthrough), status line, command line,
//! help. Nothing here computes what a test would want to check; `update` did that.

pub mod panel;
pub mod sweep;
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

/// The smallest screen the viewer lays out; below it a notice says so.
pub const MIN_SIZE: (u16, u16) = (40, 12);

/// Draws the whole screen.
pub fn draw(frame: &mut Frame, app: &App) {
    let area = frame.area();
    let th = Theme::new(app.view.color, app.view.theme);
    if area.width < MIN_SIZE.0 || area.height < MIN_SIZE.1 {
        draw_too_small(frame, &th);
        return;
    }
    let areas = layout_with(area.width, area.height, app.shown());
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

/// Below [`MIN_SIZE`]: what is needed, what there is, how to quit (keys still work).
fn draw_too_small(frame: &mut Frame, th: &Theme) {
    let area = frame.area();
    let text = format!(
        "terminal too small: need {}×{}, have {}×{} · q quits",
        MIN_SIZE.0, MIN_SIZE.1, area.width, area.height
    );
    let lines =
        panel::wrap(&text, area.width as usize).into_iter().map(|l| Line::from(Span::styled(l, th.bad)));
    centred(frame, lines.collect());
}

/// `lines` alone on a cleared screen, centred both ways.
fn centred(frame: &mut Frame, lines: Vec<Line<'static>>) {
    let area = frame.area();
    let y = area.y + area.height.saturating_sub(lines.len() as u16) / 2;
    let rect = Rect { y, height: (lines.len() as u16).min(area.height), ..area };
    Clear.render(area, frame.buffer_mut());
    Paragraph::new(lines).alignment(ratatui::layout::Alignment::Center).render(rect, frame.buffer_mut());
}

/// The screen while a scene opens, before the viewer has it: what is opened, the phase and
/// how far it is, and how to cancel.
pub fn draw_opening(frame: &mut Frame, name: &str, phase: &str, fraction: f64) {
    let th = Theme::for_mode(crate::render::ColorMode::Mono);
    let pct = if fraction > 0.0 { format!(" {:.0} %", fraction * 100.0) } else { String::new() };
    let lines = vec![
        Line::from(Span::styled(format!("opening {name}"), th.text)),
        Line::from(Span::raw(format!("{phase}{pct}…"))),
        Line::from(Span::styled("q, Esc or Ctrl-C cancels", th.dim)),
    ];
    centred(frame, lines);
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
    if app.walk.is_none() && app.view.sweep {
        return sweep::draw(frame, app, th, inner);
    }
    let scroll = app.walk.as_ref().map(|w| w.scroll).unwrap_or(0);
    let lines = match &app.walk {
        Some(w) => walk::lines(w, th, inner.width),
        None if style == PanelStyle::Below => {
            // Two columns: the triangle and its system left, the solution and verdict right.
            let half = inner.width / 2;
            let panel = panel::lines(app, th, half.saturating_sub(1), style);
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
        None => panel::lines_within(app, th, inner.width, inner.height, style),
    };
    // Never past the end of the page: the last line stays at the bottom.
    let height = inner.height as usize;
    let scroll = scroll.min(lines.len().saturating_sub(height));
    let more = lines.len() > scroll + height;
    frame.render_widget(Paragraph::new(lines).scroll((scroll.min(u16::MAX as usize) as u16, 0)), inner);
    if more && height > 0 {
        // The walkthrough goes on below: say so on its last row (↑↓ PgUp PgDn scroll).
        let row = Rect { y: inner.bottom() - 1, height: 1, ..inner };
        frame.render_widget(Clear, row);
        frame.render_widget(Paragraph::new(Line::from(Span::styled("more ↓", th.key))), row);
    }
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
    let line = status_line(app, th, rect.width as usize);
    Paragraph::new(line).style(th.bar).render(Rect { height: 1, ..rect }, buf);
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
        _ => hints(app, th, rect.width as usize),
    };
    Paragraph::new(line).style(th.bar).render(second, buf);
}

/// The first status line, fitted to `width`: the ray, the verdict and what it is about come
/// first (the ray's numbers get fewer digits before anything else is dropped); every later
/// part is shown whole or not at all.
pub fn status_line(app: &App, th: &Theme, width: usize) -> Line<'static> {
    let hit = app.is_hit();
    let q = &app.query;
    let scene = app.world.scene();
    let mut essential: Vec<Vec<Span<'static>>> = vec![vec![
        Span::raw("  "),
        Span::styled(if hit { "HIT" } else { "MISS" }, if hit { th.good } else { th.bad }),
    ]];
    // Hidden nodes change what the ray hits: say so before what it hits.
    let hidden = app.nav.hidden_count();
    if hidden > 0 {
        essential.push(vec![Span::styled(format!("  {hidden} hidden"), th.key)]);
    }
    if let Some(h) = app.nav.through_hidden {
        essential.push(vec![Span::styled(
            format!(", ray through node {}", scene.origin(h.triangle).node),
            th.bad,
        )]);
    }
    // Which triangle the verdict is about, and the closest hit when that is another one.
    let label = |t: usize| {
        let o = scene.origin(t);
        Span::raw(format!(" ({} {})", o.path(), scene.node_label(o.node)))
    };
    let about = |digits: Digits| -> (Vec<Span<'static>>, Option<Span<'static>>) {
        match (q.focus, q.closest) {
            (Some(f), Some(h)) if h.triangle != f && hit => (
                vec![Span::raw(format!(
                    "  focus {f} · hidden behind tri {} at t = {}",
                    h.triangle,
                    digits.num(h.t)
                ))],
                Some(label(h.triangle)),
            ),
            (Some(f), Some(h)) if h.triangle != f => (
                vec![Span::raw(format!("  focus {f} · closest hit tri {}", h.triangle))],
                Some(label(h.triangle)),
            ),
            // Nothing is hit: the verdict is the focus's (the only triangle the panel shows).
            (Some(f), None) => (vec![Span::raw(format!("  tri {f}"))], None),
            (_, Some(h)) => (vec![Span::raw(format!("  tri {}", h.triangle))], Some(label(h.triangle))),
            (_, None) => (vec![Span::raw("  no hit")], None),
        }
    };
    let ray = |d: Digits| {
        vec![
            Span::styled(" r ", th.key),
            Span::raw(d.vec(q.ray.origin)),
            Span::styled("  d ", th.key),
            Span::raw(d.vec(q.ray.dir)),
        ]
    };
    let width_of = |parts: &[Vec<Span<'static>>]| parts.iter().flatten().map(Span::width).sum::<usize>();
    // The state that changes what the ray does, worth a digit of the ray's numbers.
    let mut state: Vec<Vec<Span<'static>>> = Vec::new();
    if q.rules.assignment {
        state.push(vec![Span::styled("  assignment rules", th.key)]);
    }
    if app.aim.animating {
        state.push(vec![Span::styled("  ▶ anim", th.key)]);
    }
    let fits = |d: Digits, extra: usize| {
        let (what, _) = about(d);
        width_of(&[ray(d)]) + width_of(&essential) + width_of(&[what]) + extra <= width
    };
    let digits = LADDER
        .iter()
        .copied()
        .find(|d| fits(*d, width_of(&state)))
        .or_else(|| LADDER.iter().copied().find(|d| fits(*d, 0)));
    let (what, what_label) = about(digits.unwrap_or(Digits::Sig(1)));
    // In the order shown, each with its priority: what the verdict is about first, then the
    // state that changes what the ray does (animation, rules), then the details.
    let mut parts: Vec<(u8, Vec<Span<'static>>)> = Vec::new();
    if let Some(d) = digits {
        parts.push((0, ray(d)));
    }
    parts.extend(essential.into_iter().map(|p| (0, p)));
    parts.push((0, what));
    if let Some(l) = what_label {
        parts.push((3, vec![l]));
    }
    if let Some(g) = app.view.gltf() {
        parts.push((2, vec![Span::styled(format!("  camera {}", g.camera), th.key)]));
    }
    parts
        .push((4, vec![Span::raw(format!("  {}", crate::fmt::count(scene.len(), "triangle", "triangles")))]));
    parts.extend(state.into_iter().map(|p| (1, p)));
    let warnings = scene.warnings.len();
    if warnings > 0 {
        parts.push((
            1,
            vec![Span::styled(
                format!("  {} (:warnings)", crate::fmt::count(warnings, "warning", "warnings")),
                th.bad,
            )],
        ));
    }
    if app.view.clock
        && let Some(t) = app.aim.query_time
    {
        parts.push((5, vec![Span::raw(format!("  {:.2} ms", t.as_secs_f64() * 1e3))]));
    }
    Line::from(fit_parts(parts, width))
}

/// The parts that fit `width`, chosen by priority (0 first; within a priority, in order) and
/// shown in their order; a part is shown whole or not at all.
fn fit_parts(parts: Vec<(u8, Vec<Span<'static>>)>, width: usize) -> Vec<Span<'static>> {
    let widths: Vec<usize> = parts.iter().map(|(_, p)| p.iter().map(Span::width).sum()).collect();
    let mut order: Vec<usize> = (0..parts.len()).collect();
    order.sort_by_key(|&i| parts[i].0);
    let mut keep = vec![false; parts.len()];
    let mut used = 0;
    for i in order {
        if used + widths[i] <= width {
            used += widths[i];
            keep[i] = true;
        }
    }
    parts.into_iter().zip(keep).filter(|(_, k)| *k).flat_map(|((_, p), _)| p).collect()
}

/// How a number is written on screen: fixed decimals, or exponent notation with that many
/// digits after the point. A value that does not fit is written shorter, never cut.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Digits {
    /// `107.280` (exponent notation from 1e9 on, as [`crate::fmt::fixed`]).
    Fixed(usize),
    /// `1.07e2`.
    Sci(usize),
    /// That many significant digits (`107`, `0.127`, `7.1e-15`), as [`crate::fmt::sig`].
    Sig(usize),
}

/// The forms tried in order, from the most to the least precise.
pub const LADDER: [Digits; 6] =
    [Digits::Fixed(3), Digits::Fixed(2), Digits::Fixed(1), Digits::Sig(3), Digits::Sig(2), Digits::Sig(1)];

/// The forms for a value whose size matters more than its digits (a residual).
pub const SCI: [Digits; 3] = [Digits::Sci(2), Digits::Sci(1), Digits::Sci(0)];

impl Digits {
    /// A number in this form.
    pub fn num(self, x: f64) -> String {
        match self {
            Digits::Fixed(n) => crate::fmt::fixed(x, n),
            Digits::Sci(n) => crate::fmt::sci(x, n),
            Digits::Sig(n) => crate::fmt::sig(x, n),
        }
    }

    /// `(x, y, z)` in this form.
    pub fn vec(self, v: glam::DVec3) -> String {
        format!("({}, {}, {})", self.num(v.x), self.num(v.y), self.num(v.z))
    }
}

/// The lines `make` gives for the first form of `ladder` in which every line fits `width`;
/// none when no form fits (a line is dropped whole rather than cut).
pub fn fitted(
    width: usize,
    ladder: &[Digits],
    make: impl Fn(Digits) -> Vec<Line<'static>>,
) -> Vec<Line<'static>> {
    ladder.iter().map(|d| make(*d)).find(|lines| lines.iter().all(|l| l.width() <= width)).unwrap_or_default()
}

/// The key hints, fitted to `width`: help and quit always stay (last), the others are dropped
/// from the end first.
fn hints(app: &App, th: &Theme, width: usize) -> Line<'static> {
    let items = app.keymap.status_hints(app.nav.keys, app.walk.is_some());
    let part = |(k, what): &(String, &str)| {
        vec![Span::styled(k.to_string(), th.key), Span::raw(format!(" {what}  "))]
    };
    // Help and quit stay whatever the width; the others in their order while they fit.
    let mut parts = vec![(0, vec![Span::raw(" ")])];
    for (i, item) in items.iter().enumerate() {
        let priority = if matches!(item.1, "help" | "quit") { 0 } else { 1 + i.min(250) as u8 };
        parts.push((priority, part(item)));
    }
    // The last hint's two trailing spaces need no room.
    Line::from(fit_parts(parts, width + 2))
}

/// The help text, generated from the keymap table itself.
pub fn help_lines(
    th: &Theme,
    keys: &keymap::Keymap,
    warnings: &[String],
    width: usize,
) -> Vec<Line<'static>> {
    let mut out = Vec::new();
    if !warnings.is_empty() {
        out.push(Line::from(Span::styled(
            format!(
                "Loading the scene: {} (as `trisect inspect` lists)",
                crate::fmt::count(warnings.len(), "warning", "warnings")
            ),
            th.heading,
        )));
        for w in warnings {
            let text = format!("- {}", crate::safe::safe(w));
            out.extend(
                panel::wrap(&text, width.max(20)).into_iter().map(|l| Line::from(Span::styled(l, th.bad))),
            );
        }
        out.push(Line::default());
    }
    out.push(Line::from(Span::styled("trisect — keys (generated from the keymap)", th.heading)));
    out.push(Line::default());
    let mut groups: Vec<(&str, Vec<(String, &str)>)> = Vec::new();
    for b in keys.all() {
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
    let lines = help_lines(th, &app.keymap, &app.world.scene().warnings, w.saturating_sub(2) as usize);
    let max_scroll = lines.len().saturating_sub(h.saturating_sub(2) as usize);
    let scroll = app.input.help_scroll.min(max_scroll);
    let block = Block::default()
        .borders(Borders::ALL)
        .border_style(th.dim)
        .title(Span::styled(" help — Esc closes, ↑↓ PgUp PgDn scroll ", th.heading));
    frame.render_widget(Paragraph::new(lines).block(block).scroll((scroll as u16, 0)), rect);
}
