//! The system panel (SPEC §3): a, b, c; A with labelled columns; b = a − r; det A; β, γ, t
//! and α; the four conditions; a large HIT/MISS; the hit point; the residual; on a miss what
//! failed and what it means.

use ratatui::style::Style;
use ratatui::text::{Line, Span};

use super::theme::Theme;
use super::{Digits, LADDER, SCI, fitted};
use crate::app::App;
use crate::app::layout::PanelStyle;
use crate::geom::Status;
use crate::geom::system::Failure;

/// The big HIT / MISS banner: three rows of block glyphs.
pub fn banner(hit: bool) -> [&'static str; 3] {
    if hit {
        ["█ █ █ ▀█▀", "█▀█ █  █ ", "▀ ▀ ▀  ▀ "]
    } else {
        ["█▄ ▄█ █ ▄▀▀ ▄▀▀", "█ ▀ █ █  ▀▄  ▀▄", "▀   ▀ ▀ ▀▀  ▀▀ "]
    }
}

/// The panel's lines in two parts, which a wide-and-short layout shows side by side.
pub struct Panel {
    /// The triangle and its system (and why a singular one has no solution).
    pub system: Vec<Line<'static>>,
    /// The solution: β, γ, t, the four conditions, the verdict and the hit point.
    pub solution: Vec<Line<'static>>,
}

impl Panel {
    /// Both parts, one after the other.
    pub fn into_lines(self) -> Vec<Line<'static>> {
        let mut lines = self.system;
        lines.extend(self.solution);
        lines
    }
}

/// The panel for the given width and style. Every line fits `width`: numbers get fewer digits
/// (or exponent notation) before a line is dropped, and no number is ever cut.
pub fn lines(app: &App, th: &Theme, width: u16, style: PanelStyle) -> Panel {
    lines_with(app, th, width, style, false)
}

/// The panel fitted to `height` rows as well: when it does not fit, the big banner becomes
/// the one-word verdict and blank lines go; what still does not fit is cut with a "more ↓"
/// row (`p` hides the panel, a taller terminal shows it all).
pub fn lines_within(app: &App, th: &Theme, width: u16, height: u16, style: PanelStyle) -> Vec<Line<'static>> {
    let height = height as usize;
    let full = lines(app, th, width, style).into_lines();
    if full.len() <= height {
        return full;
    }
    let blank = |l: &Line| l.spans.iter().all(|s| s.content.trim().is_empty());
    let mut out: Vec<Line<'static>> =
        lines_with(app, th, width, style, true).into_lines().into_iter().filter(|l| !blank(l)).collect();
    if out.len() > height && height > 0 {
        out.truncate(height - 1);
        out.push(Line::from(Span::styled("more ↓", th.key)));
    }
    out
}

/// [`lines`], with the verdict as a word instead of the banner when `tight`.
fn lines_with(app: &App, th: &Theme, width: u16, style: PanelStyle, tight: bool) -> Panel {
    let width = width as usize;
    // The banner needs its width; a tight panel gives it none (the verdict is a word).
    let banner_width = if tight { 0 } else { width };
    let compact = style == PanelStyle::Compact;
    let mut out: Vec<Line<'static>> = Vec::new();
    let text = |s: String| Span::styled(s, th.text);
    let dim = |s: String| Span::styled(s, th.dim);
    let wrapped = |s: &str, st: Style| -> Vec<Line<'static>> {
        wrap(s, width).into_iter().map(|l| Line::from(Span::styled(l, st))).collect()
    };
    let Some(focus) = app.query.focus else {
        out.push(Line::from(Span::styled("No triangle", th.heading)));
        out.extend(wrapped(
            "The ray hits nothing and no triangle is focused. Aim at the scene, or pick one with :tri N or ] / [.",
            th.dim,
        ));
        out.push(Line::default());
        out.extend(banner_lines(false, th.bad, banner_width));
        return Panel { system: out, solution: Vec::new() };
    };
    let scene = app.world.scene();
    let o = scene.origin(focus);
    let pinned = matches!(app.aim.focus, crate::app::Focus::Pinned(_));
    let closest = app.query.closest.map(|h| h.triangle);
    let title = format!(
        "Triangle {focus}{}",
        if pinned {
            " (pinned)"
        } else if closest == Some(focus) {
            ""
        } else {
            " (last focus)"
        }
    );
    out.extend(wrapped(&title, th.heading));
    let node_name = scene.document.nodes.get(o.node).and_then(|n| n.name.clone()).unwrap_or_default();
    let mut parts = if compact {
        vec![
            format!("node {}", o.node),
            format!("mesh {}", o.mesh),
            format!("prim {}", o.primitive),
            format!("#{}", o.local),
        ]
    } else {
        let mesh_name = scene.document.meshes.get(o.mesh).and_then(|m| m.name.clone()).unwrap_or_default();
        vec![
            format!("node {}{}", o.node, quote(&node_name)),
            format!("mesh {}{}", o.mesh, quote(&mesh_name)),
            format!("primitive {}", o.primitive),
            format!("triangle {} of the primitive", o.local),
        ]
    };
    if let Some(k) = o.instance {
        parts.insert(1, if compact { format!("inst {k}") } else { format!("instance {k}") });
    }
    out.extend(pack(parts.into_iter().map(|p| vec![dim(p)]).collect(), &dim(" · ".into()), width));
    let tri = scene.triangle(focus);
    out.extend(fitted(width, &LADDER, |d| {
        [("a", tri.a), ("b", tri.b), ("c", tri.c)]
            .into_iter()
            .map(|(n, p)| Line::from(vec![Span::styled(format!("{n} "), th.key), text(d.vec(p))]))
            .collect()
    }));
    let Some(s) = &app.query.solution else { return Panel { system: out, solution: Vec::new() } };
    if !compact {
        out.push(Line::default());
        out.extend(wrapped("A = [a−b | a−c | d]   b = a − r", th.dim));
    }
    out.extend(fitted(width, &LADDER, |d| matrix_lines(&s.system.a, &s.system.b, th, d)));
    out.extend(fitted(width, &LADDER, |d| {
        vec![Line::from(vec![dim("det A ".into()), text(det_num(s.det, d))])]
    }));
    match s.status {
        Status::Singular(why) => {
            out.push(Line::default());
            out.extend(banner_lines(false, th.bad, banner_width));
            // det A = 0 exactly, or only to working precision (−16 with r at 1e14).
            let singular = if s.det == 0.0 {
                "singular: det A = 0"
            } else {
                "singular to working precision: det A ≈ 0 next to its columns"
            };
            out.extend(wrapped(singular, th.bad));
            out.extend(wrapped(why.explain(), th.text));
            return Panel { system: out, solution: Vec::new() };
        }
        Status::Grazing { digits_lost } => {
            out.extend(wrapped(&format!("grazing: ~{digits_lost:.0} digits lost"), th.bad));
        }
        Status::Regular => {}
    }
    let (Some(x), Some(c)) = (s.x, s.conditions) else { return Panel { system: out, solution: Vec::new() } };
    if !compact {
        out.push(Line::default());
    }
    let system = std::mem::take(&mut out);
    // β, γ, t on one line when they fit, else one per line.
    let named = |d: Digits, one_line: bool| -> Vec<Line<'static>> {
        let names = [("β", x[0]), ("γ", x[1]), ("t", x[2])];
        let spans = |(n, v): (&str, f64), last: bool| {
            let v = d.num(v);
            vec![Span::styled(format!("{n} "), th.key), text(if last { v } else { pad(&v, 8) })]
        };
        if one_line {
            let spans: Vec<Span<'static>> =
                names.into_iter().enumerate().flat_map(|(i, nv)| spans(nv, i == 2)).collect();
            vec![Line::from(spans)]
        } else {
            names.into_iter().map(|nv| Line::from(spans(nv, true))).collect()
        }
    };
    let mut solved = fitted(width, &LADDER, |d| named(d, true));
    if solved.is_empty() {
        solved = fitted(width, &LADDER, |d| named(d, false));
    }
    out.extend(solved);
    if !compact {
        let dist = x[2] * app.query.ray.dir.length();
        out.extend(fitted(width, &LADDER, |d| {
            vec![Line::from(vec![
                Span::styled("α ", th.key),
                text(pad(&d.num(1.0 - x[0] - x[1]), 8)),
                dim(format!("t·|d| {}", d.num(dist))),
            ])]
        }));
    }
    let rules = app.query.rules.assignment;
    let conds = [("β ≥ 0", c.beta), ("γ ≥ 0", c.gamma), ("β + γ ≤ 1", c.sum), ("t ≥ 0", c.t)];
    // What is known of each condition: an unplaceable point fails them as a whole, but a
    // value settled beyond its error bound still shows ✓ or ✗, and one that is not shows ?.
    let mark = |cond: &crate::geom::system::Condition| match cond.known() {
        Some(true) => "✓",
        Some(false) => "✗",
        None => "?",
    };
    let cond_style = |i: usize, cond: &crate::geom::system::Condition| {
        if i == 3 && rules {
            th.dim
        } else if cond.known() == Some(true) {
            th.good
        } else {
            th.bad
        }
    };
    if compact {
        let parts: Vec<Vec<Span<'static>>> = conds
            .iter()
            .enumerate()
            .map(|(i, (label, cond))| {
                let head = format!("{}{}", mark(cond), label.replace(' ', ""));
                vec![Span::styled(head, cond_style(i, cond)), Span::raw(" ")]
            })
            .collect();
        out.extend(pack(parts, &Span::raw(""), width));
    } else {
        for (i, (label, cond)) in conds.iter().enumerate() {
            let ignored = i == 3 && rules;
            let head = Span::styled(format!("{} {label:<10}", mark(cond)), cond_style(i, cond));
            let line = fitted(width, &LADDER, |d| {
                let mut spans = vec![head.clone(), text(pad(&d.num(cond.value), 9))];
                if ignored {
                    spans.push(dim(" ignored".into()));
                }
                vec![Line::from(spans)]
            });
            // A condition is never dropped: without room for its value it keeps its mark.
            out.extend(if line.is_empty() { vec![Line::from(head)] } else { line });
        }
    }
    let hidden = app.query.hidden;
    let hit = c.hit(rules) && !hidden;
    out.push(Line::default());
    let st = if hit { th.good } else { th.bad };
    out.extend(banner_lines(hit, st, banner_width));
    let at = app.query.ray.at(x[2]);
    let explain = match c.first_failure(rules) {
        _ if hidden => format!(
            "node {} is hidden: the ray passes through this triangle{}",
            o.node,
            if c.hit(rules) { " (its system alone says hit)" } else { "" }
        ),
        Some(fail) => format!("{}: {}", fail.inequality(), fail.meaning()),
        None if rules && !c.t.holds => "inside, but t < 0: behind the origin (a real ray misses)".to_string(),
        None => String::new(),
    };
    let ex_style = if hit { th.text } else { th.bad };
    if explain.is_empty() {
        out.extend(fitted(width, &LADDER, |d| {
            vec![Line::from(Span::styled(format!("at {}", d.vec(at)), ex_style))]
        }));
    } else {
        out.extend(wrapped(&explain, ex_style));
    }
    // The triangle the ray really stops at, when it is another one.
    match (app.query.occluded_by(), app.query.closest) {
        (Some(k), Some(h)) => out.extend(fitted(width, &LADDER, |d| {
            let s = format!("but tri {k} is in front, at t = {}: the ray stops there", d.num(h.t));
            wrap(&s, width).into_iter().map(|l| Line::from(Span::styled(l, th.key))).collect()
        })),
        (None, Some(h)) if h.triangle != focus => {
            out.extend(wrapped(&format!("the ray's closest hit is tri {}", h.triangle), th.key));
        }
        _ => {}
    }
    if c.first_failure(rules).is_some_and(|f| f != Failure::T) || !hit {
        let label = if hit { "point " } else { "plane point " };
        out.extend(fitted(width, &LADDER, |d| vec![Line::from(vec![dim(label.into()), text(d.vec(at))])]));
    }
    if let Some(r) = s.residual {
        out.extend(fitted(width, &SCI, |d| {
            vec![Line::from(vec![dim("residual ‖Ax−b‖ ".into()), text(d.num(r))])]
        }));
    }
    Panel { system, solution: out }
}

/// The banner, or the verdict as a word when the banner does not fit.
fn banner_lines(hit: bool, st: Style, width: usize) -> Vec<Line<'static>> {
    let rows = banner(hit);
    if rows.iter().all(|r| r.chars().count() <= width) {
        rows.iter().map(|r| Line::from(Span::styled(r.to_string(), st))).collect()
    } else {
        vec![Line::from(Span::styled(if hit { "HIT" } else { "MISS" }, st))]
    }
}

/// A determinant: in exponent notation when tiny or huge (where fixed decimals would read 0
/// or run long).
fn det_num(x: f64, d: Digits) -> String {
    match d {
        Digits::Fixed(n) if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e9) => Digits::Sci(n).num(x),
        d => d.num(x),
    }
}

/// Groups of spans packed greedily into lines of at most `width` columns, `sep` between two
/// groups on one line.
fn pack(parts: Vec<Vec<Span<'static>>>, sep: &Span<'static>, width: usize) -> Vec<Line<'static>> {
    let mut out: Vec<Vec<Span<'static>>> = Vec::new();
    let mut used = 0;
    for p in parts {
        let w: usize = p.iter().map(Span::width).sum();
        match out.last_mut() {
            Some(l) if used + sep.width() + w <= width => {
                if !sep.content.is_empty() {
                    l.push(sep.clone());
                }
                l.extend(p);
                used += sep.width() + w;
            }
            _ => {
                out.push(p);
                used = w;
            }
        }
    }
    out.into_iter().map(Line::from).collect()
}

fn quote(s: &str) -> String {
    if s.is_empty() { String::new() } else { format!(" \"{}\"", crate::safe::safe(s)) }
}

/// `s` padded to `w` columns, and always followed by a space (a long value never runs into
/// the next label).
fn pad(s: &str, w: usize) -> String {
    let w = w.saturating_sub(1);
    format!("{s:<w$} ")
}

/// `[A | b]` as four aligned lines: labels, then three bracketed rows.
pub fn matrix_lines(a: &[[f64; 3]; 3], b: &[f64; 3], th: &Theme, d: Digits) -> Vec<Line<'static>> {
    let cells: Vec<Vec<String>> =
        (0..3).map(|i| (0..3).map(|j| d.num(a[i][j])).chain([d.num(b[i])]).collect()).collect();
    let w: Vec<usize> =
        (0..4).map(|j| cells.iter().map(|r| r[j].chars().count()).max().unwrap_or(1).max(3)).collect();
    let labels = ["a−b", "a−c", "d", "b"];
    let head = format!(
        "  {}   {}",
        (0..3).map(|j| format!("{:>w$}", labels[j], w = w[j])).collect::<Vec<_>>().join(" "),
        format_args!("{:>w$}", labels[3], w = w[3])
    );
    let mut out = vec![Line::from(Span::styled(head, th.dim))];
    let br = [("┌", "┐"), ("│", "│"), ("└", "┘")];
    for i in 0..3 {
        let (l, r) = br[i];
        let row = (0..3).map(|j| format!("{:>w$}", cells[i][j], w = w[j])).collect::<Vec<_>>().join(" ");
        out.push(Line::from(vec![
            Span::styled(format!("{l} "), th.dim),
            Span::styled(row, th.text),
            Span::styled(format!(" {r} {l}"), th.dim),
            Span::styled(format!("{:>w$}", cells[i][3], w = w[3]), th.text),
            Span::styled(r.to_string(), th.dim),
        ]));
    }
    out
}

/// Greedy word wrap to `width` columns.
pub fn wrap(s: &str, width: usize) -> Vec<String> {
    let width = width.max(8);
    // A line that fits keeps its spacing.
    if !s.contains('\n') && s.chars().count() <= width {
        return if s.trim().is_empty() { Vec::new() } else { vec![s.to_string()] };
    }
    let mut out = Vec::new();
    let mut line = String::new();
    for word in s.split_whitespace() {
        let need = line.chars().count() + word.chars().count() + usize::from(!line.is_empty());
        if need > width && !line.is_empty() {
            out.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        out.push(line);
    }
    out
}
