//! The walkthrough panel: the current page's blocks as styled lines.

use ratatui::text::{Line, Span};

use super::panel::wrap;
use super::theme::Theme;
use crate::walkthrough::{Block, Mark, NumFmt, Walkthrough, text};

/// The lines of the current page (title, content, key hints), wrapped to `width`.
pub fn lines(w: &Walkthrough, th: &Theme, width: u16) -> Vec<Line<'static>> {
    let width = width as usize;
    let mut out = Vec::new();
    let Some(page) = w.page() else { return out };
    let fmt = w.fmt();
    let step = format!("Step {}/{} ", w.index + 1, w.pages.len());
    let title = wrap(&format!("{step}{}", page.title), width);
    for (i, l) in title.into_iter().enumerate() {
        out.push(match l.strip_prefix(&step).filter(|_| i == 0) {
            Some(rest) => Line::from(vec![
                Span::styled(step.clone(), th.key),
                Span::styled(rest.to_string(), th.heading),
            ]),
            None => Line::from(Span::styled(l, th.heading)),
        });
    }
    let numbers = match (&w.exact_unavailable, fmt.exact) {
        (_, true) => "exact fractions".to_string(),
        (Some(why), false) if w.exact => format!("{} decimals: {why}", w.precision),
        _ => format!("{} decimals", w.precision),
    };
    let mode = format!("{} · {numbers}", if w.cramer { "Cramer's rule" } else { "Gaussian elimination" });
    out.extend(wrap(&mode, width).into_iter().map(|l| Line::from(Span::styled(l, th.dim))));
    if let Some(score) = w.score() {
        out.extend(wrap(&score, width).into_iter().map(|l| Line::from(Span::styled(l, th.key))));
    }
    out.push(Line::default());
    let open = w.open_question();
    for (i, b) in page.blocks.iter().enumerate() {
        if open.is_some_and(|(_, q)| q.hide.contains(&i)) {
            continue;
        }
        block(b, th, fmt, width, &mut out);
    }
    match (open, &w.quiz) {
        (Some((_, q)), Some(quiz)) => {
            for b in &q.context {
                block(b, th, fmt, width, &mut out);
            }
            out.extend(
                wrap(&format!("▸ {}", q.ask.prompt(fmt)), width)
                    .into_iter()
                    .map(|l| Line::from(Span::styled(l, th.heading))),
            );
            out.push(Line::from(vec![
                Span::styled("> ", th.key),
                Span::styled(format!("{}_", quiz.input), th.text),
            ]));
            if let Some((_, why)) = &quiz.tries {
                out.extend(
                    wrap(&format!("✗ {why}"), width).into_iter().map(|l| Line::from(Span::styled(l, th.bad))),
                );
            }
            let keys = if q.ask.one_key() { "type it" } else { "type it, Enter checks" };
            out.extend(
                wrap(&format!("{keys} · ? reveals · u takes back"), width)
                    .into_iter()
                    .map(|l| Line::from(Span::styled(l, th.dim))),
            );
        }
        _ => {
            for o in w.settled_here() {
                let (mark, st) = match (o.right, o.revealed) {
                    (true, _) => ("✓", th.good),
                    (false, true) => ("·", th.dim),
                    (false, false) => ("✗", th.bad),
                };
                out.extend(
                    wrap(&format!("{mark} {}", o.text), width)
                        .into_iter()
                        .map(|l| Line::from(Span::styled(l, st))),
                );
            }
        }
    }
    out
}

/// One block's lines, appended to `out` (with a blank line after it).
fn block(b: &Block, th: &Theme, fmt: NumFmt, width: usize, out: &mut Vec<Line<'static>>) {
    {
        match b {
            Block::Text(t) => {
                out.extend(wrap(t, width).into_iter().map(|l| Line::from(Span::styled(l, th.text))));
            }
            Block::Figure(lines) => {
                // As drawn: a row wider than the panel is cut, never wrapped.
                out.extend(lines.iter().map(|l| Line::from(Span::styled(l.clone(), th.heading))));
            }
            Block::Eq { plain, .. } => {
                out.extend(
                    wrap(plain, width.saturating_sub(2))
                        .into_iter()
                        .map(|l| Line::from(Span::styled(format!("  {l}"), th.heading))),
                );
            }
            Block::Holds(h) => {
                out.extend(
                    wrap(&format!("now: {h}"), width)
                        .into_iter()
                        .map(|l| Line::from(Span::styled(l, th.good))),
                );
            }
            Block::Check { label, value, holds, meaning } => {
                let st = if *holds { th.good } else { th.bad };
                out.push(Line::from(vec![
                    Span::styled(format!("{} {label:<10}", if *holds { "✓" } else { "✗" }), st),
                    Span::styled(text::num(*value, fmt), th.text),
                ]));
                out.extend(
                    wrap(meaning, width.saturating_sub(4))
                        .into_iter()
                        .map(|l| Line::from(Span::styled(format!("    {l}"), th.dim))),
                );
            }
            Block::Verdict { hit, text } => {
                out.push(Line::default());
                let st = if *hit { th.good } else { th.bad };
                out.extend(
                    super::panel::banner(*hit).iter().map(|r| Line::from(Span::styled(r.to_string(), st))),
                );
                out.extend(wrap(text, width).into_iter().map(|l| Line::from(Span::styled(l, st))));
            }
            Block::Matrix { .. } => out.extend(matrix(b, th, fmt)),
        }
        out.push(Line::default());
    }
}

fn matrix(b: &Block, th: &Theme, fmt: NumFmt) -> Vec<Line<'static>> {
    let Block::Matrix { cols, rows, cells, marks, augmented } = b else { return Vec::new() };
    let n = cells.first().map(|r| r.len()).unwrap_or(0);
    let strs: Vec<Vec<String>> = cells
        .iter()
        .zip(marks)
        .map(|(r, m)| {
            r.iter()
                .zip(m)
                .map(|(v, mk)| if *mk == Mark::Pending { "·".to_string() } else { text::num(*v, fmt) })
                .collect()
        })
        .collect();
    let w: Vec<usize> = (0..n)
        .map(|j| {
            strs.iter()
                .map(|r| r[j].chars().count())
                .chain(cols.get(j).map(|c| c.chars().count()))
                .max()
                .unwrap_or(1)
        })
        .collect();
    let lab_w = rows.iter().map(|r| r.chars().count()).max().unwrap_or(0);
    let mut out = Vec::new();
    let mut head = vec![Span::raw(" ".repeat(lab_w + if lab_w > 0 { 3 } else { 2 }))];
    for j in 0..n {
        if *augmented && j + 1 == n {
            head.push(Span::raw("  "));
        }
        let c = cols.get(j).cloned().unwrap_or_default();
        head.push(Span::styled(format!("{c:>w$}", w = w[j]), th.dim));
        head.push(Span::raw(" "));
    }
    out.push(Line::from(head));
    let br = [("┌", "┐"), ("│", "│"), ("└", "┘")];
    for (i, row) in strs.iter().enumerate() {
        let (l, r) = br[i.min(2)];
        let mut spans = Vec::new();
        if lab_w > 0 {
            spans
                .push(Span::styled(format!("{:<lab_w$} ", rows.get(i).cloned().unwrap_or_default()), th.key));
        }
        spans.push(Span::styled(format!("{l} "), th.dim));
        for j in 0..n {
            if *augmented && j + 1 == n {
                spans.push(Span::styled("│ ".to_string(), th.dim));
            }
            let st = match marks[i][j] {
                Mark::Pivot => th.pivot,
                Mark::Changed => th.changed,
                Mark::Pending => th.dim,
                Mark::None => th.text,
            };
            spans.push(Span::styled(format!("{:>w$}", row[j], w = w[j]), st));
            spans.push(Span::raw(" "));
        }
        spans.push(Span::styled(r.to_string(), th.dim));
        out.push(Line::from(spans));
    }
    out
}
