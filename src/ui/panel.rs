//! The system panel (SPEC §3): a, b, c; A with labelled columns; b = a − r; det A; β, γ, t
//! and α; the four conditions; a large HIT/MISS; the hit point; the residual; on a miss what
//! failed and what it means.

use ratatui::text::{Line, Span};

use super::theme::Theme;
use super::{num, vec};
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

/// The panel for the given width and style.
pub fn lines(app: &App, th: &Theme, width: u16, style: PanelStyle) -> Panel {
    let compact = style == PanelStyle::Compact;
    let mut out: Vec<Line<'static>> = Vec::new();
    let text = |s: String| Span::styled(s, th.text);
    let dim = |s: String| Span::styled(s, th.dim);
    let Some(focus) = app.query.focus else {
        out.push(Line::from(Span::styled("No triangle", th.heading)));
        out.push(Line::from(dim("The ray hits nothing and no triangle".into())));
        out.push(Line::from(dim("is focused. Aim at the scene, or".into())));
        out.push(Line::from(dim("pick one with :tri N or ] / [.".into())));
        out.push(Line::default());
        out.extend(banner(false).iter().map(|r| Line::from(Span::styled(r.to_string(), th.bad))));
        return Panel { system: out, solution: Vec::new() };
    };
    let o = app.world.scene().origin(focus);
    let pinned = matches!(app.aim.focus, crate::app::Focus::Pinned(_));
    let title = format!(
        "Triangle {focus}{}",
        if pinned {
            " (pinned)"
        } else if app.query.closest.map(|h| h.triangle) == Some(focus) {
            ""
        } else {
            " (last focus)"
        }
    );
    out.push(Line::from(Span::styled(title, th.heading)));
    let node_name =
        app.world.scene().document.nodes.get(o.node).and_then(|n| n.name.clone()).unwrap_or_default();
    if compact {
        out.push(Line::from(dim(format!(
            "node {} · mesh {} · prim {} · #{}",
            o.node, o.mesh, o.primitive, o.local
        ))));
    } else {
        let mesh_name =
            app.world.scene().document.meshes.get(o.mesh).and_then(|m| m.name.clone()).unwrap_or_default();
        out.push(Line::from(dim(format!(
            "node {} {} · mesh {} {}",
            o.node,
            quote(&node_name),
            o.mesh,
            quote(&mesh_name)
        ))));
        out.push(Line::from(dim(format!(
            "primitive {} · triangle {} of the primitive",
            o.primitive, o.local
        ))));
    }
    let tri = app.world.scene().triangle(focus);
    for (n, p) in [("a", tri.a), ("b", tri.b), ("c", tri.c)] {
        out.push(Line::from(vec![Span::styled(format!("{n} "), th.key), text(vec(p))]));
    }
    let Some(s) = &app.query.solution else { return Panel { system: out, solution: Vec::new() } };
    if !compact {
        out.push(Line::default());
        out.push(Line::from(dim("A = [a−b | a−c | d]   b = a − r".into())));
    }
    out.extend(matrix_lines(&s.system.a, &s.system.b, th));
    out.push(Line::from(vec![dim("det A ".into()), text(short_or_fixed(s.det))]));
    match s.status {
        Status::Singular(why) => {
            out.push(Line::default());
            out.extend(banner(false).iter().map(|r| Line::from(Span::styled(r.to_string(), th.bad))));
            out.push(Line::from(Span::styled("singular: det A ≈ 0".to_string(), th.bad)));
            for l in wrap(why.explain(), width as usize) {
                out.push(Line::from(text(l)));
            }
            return Panel { system: out, solution: Vec::new() };
        }
        Status::Grazing { digits_lost } => {
            out.push(Line::from(Span::styled(format!("grazing: ~{digits_lost:.0} digits lost"), th.bad)));
        }
        Status::Regular => {}
    }
    let (Some(x), Some(c)) = (s.x, s.conditions) else { return Panel { system: out, solution: Vec::new() } };
    if !compact {
        out.push(Line::default());
    }
    let system = std::mem::take(&mut out);
    out.push(Line::from(vec![
        Span::styled("β ", th.key),
        text(pad(&num(x[0]), 8)),
        Span::styled("γ ", th.key),
        text(pad(&num(x[1]), 8)),
        Span::styled("t ", th.key),
        text(num(x[2])),
    ]));
    if !compact {
        out.push(Line::from(vec![
            Span::styled("α ", th.key),
            text(pad(&num(1.0 - x[0] - x[1]), 8)),
            dim(format!("t·|d| {}", num(x[2] * app.query.ray.dir.length()))),
        ]));
    }
    let rules = app.query.rules.assignment;
    let conds = [("β ≥ 0", c.beta), ("γ ≥ 0", c.gamma), ("β + γ ≤ 1", c.sum), ("t ≥ 0", c.t)];
    if compact {
        let mut spans = Vec::new();
        for (i, (label, cond)) in conds.iter().enumerate() {
            let ignored = i == 3 && rules;
            let st = if cond.holds || ignored { th.good } else { th.bad };
            let mark = if cond.holds { "✓" } else { "✗" };
            spans.push(Span::styled(
                format!("{mark}{}", label.replace(' ', "")),
                if ignored { th.dim } else { st },
            ));
            spans.push(Span::raw(" "));
        }
        out.push(Line::from(spans));
    } else {
        for (i, (label, cond)) in conds.iter().enumerate() {
            let ignored = i == 3 && rules;
            let mark = if cond.holds { "✓" } else { "✗" };
            let st = if ignored {
                th.dim
            } else if cond.holds {
                th.good
            } else {
                th.bad
            };
            let mut spans =
                vec![Span::styled(format!("{mark} {label:<10}"), st), text(pad(&num(cond.value), 9))];
            if ignored {
                spans.push(dim(" ignored".into()));
            }
            out.push(Line::from(spans));
        }
    }
    let hidden = app.query.hidden;
    let hit = c.hit(rules) && !hidden;
    out.push(Line::default());
    let st = if hit { th.good } else { th.bad };
    out.extend(banner(hit).iter().map(|r| Line::from(Span::styled(r.to_string(), st))));
    let explain = match c.first_failure(rules) {
        _ if hidden => format!(
            "node {} is hidden: the ray passes through this triangle{}",
            o.node,
            if c.hit(rules) { " (its system alone says hit)" } else { "" }
        ),
        Some(fail) => format!("{}: {}", fail.inequality(), fail.meaning()),
        None if rules && !c.t.holds => "inside, but t < 0: behind the origin (a real ray misses)".to_string(),
        None => format!("at {}", vec(app.query.ray.at(x[2]))),
    };
    for l in wrap(&explain, width as usize) {
        out.push(Line::from(Span::styled(l, if hit { th.text } else { th.bad })));
    }
    if c.first_failure(rules).is_some_and(|f| f != Failure::T) || !hit {
        let label = if hit { "point " } else { "plane point " };
        out.push(Line::from(vec![dim(label.into()), text(vec(app.query.ray.at(x[2])))]));
    }
    if let Some(r) = s.residual {
        out.push(Line::from(vec![dim("residual ‖Ax−b‖ ".into()), text(crate::fmt::short(r))]));
    }
    Panel { system, solution: out }
}

fn quote(s: &str) -> String {
    if s.is_empty() { String::new() } else { format!("\"{}\"", crate::safe::safe(s)) }
}

fn pad(s: &str, w: usize) -> String {
    format!("{s:<w$}")
}

fn short_or_fixed(x: f64) -> String {
    if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e9) { format!("{x:.3e}") } else { num(x) }
}

/// `[A | b]` as four aligned lines: labels, then three bracketed rows.
pub fn matrix_lines(a: &[[f64; 3]; 3], b: &[f64; 3], th: &Theme) -> Vec<Line<'static>> {
    let cells: Vec<Vec<String>> =
        (0..3).map(|i| (0..3).map(|j| num(a[i][j])).chain([num(b[i])]).collect()).collect();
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
