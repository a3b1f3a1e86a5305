//! The questions of practice and predict mode, built beside the pages they are asked on:
//! each pivot, each elimination (its multiplier in practice, an entry it changes in
//! predict), each unknown of the back substitution, and the verdict.

use super::{Ctx, aug_block, cell};
use crate::geom::system::{Failure, StepOp};
use crate::walkthrough::quiz::{Ask, Question, QuizMode};
use crate::walkthrough::{Block, Mark, Num, Page};

/// The questions of `mode` for `pages`, whose elimination steps start at page `first_step`
/// (`None` in Cramer mode: then only the verdict is asked).
pub(super) fn questions(
    cx: &Ctx,
    pages: &[Page],
    first_step: Option<usize>,
    mode: QuizMode,
) -> Vec<Question> {
    let mut out = Vec::new();
    let all = |page: usize| (0..pages.get(page).map(|p| p.blocks.len()).unwrap_or(0)).collect::<Vec<_>>();
    if let Some(first) = first_step {
        for (k, st) in cx.s.steps.iter().enumerate() {
            let page = first + k;
            let (prev, prev_q, _) = cx.after(k.checked_sub(1));
            let (cur, cur_q, labels) = cx.after(Some(k));
            match st.op {
                StepOp::Pivot { col, row, value, .. } if col < 2 && value != 0.0 => {
                    let candidates = (col..3).map(|i| (labels[i], cell(&cur, cur_q, i, col))).collect();
                    out.push(Question {
                        page,
                        ask: Ask::Pivot { col, label: labels[row], candidates },
                        hide: all(page),
                        context: vec![aug_block(&cur, cur_q, labels, |_, _| Mark::None)],
                    });
                }
                StepOp::Eliminate { col, target, pivot_row, multiplier } => {
                    let m = Num::new(multiplier, cx.ex.and_then(|e| e.solve.multipliers[k]));
                    let (t, p) = (labels[target], labels[pivot_row]);
                    match mode {
                        QuizMode::Practice => out.push(Question {
                            page,
                            ask: Ask::Multiplier {
                                col,
                                target: t,
                                pivot: p,
                                entry: cell(&prev, prev_q, target, col),
                                pivot_value: cell(&prev, prev_q, pivot_row, col),
                                m,
                            },
                            hide: all(page),
                            context: vec![aug_block(&prev, prev_q, labels, |i, j| {
                                if i == pivot_row && j == col {
                                    Mark::Pivot
                                } else if i == target && j == col {
                                    Mark::Changed
                                } else {
                                    Mark::None
                                }
                            })],
                        }),
                        QuizMode::Predict => {
                            let changed = |j: usize| match (prev_q, cur_q) {
                                (Some(a), Some(b)) => a[target][j] != b[target][j],
                                _ => prev[target][j] != cur[target][j],
                            };
                            let j = (col + 1..4).find(|j| changed(*j)).unwrap_or(3);
                            // The operation and its multiplier stay; the new matrix waits.
                            let hide = pages[page]
                                .blocks
                                .iter()
                                .enumerate()
                                .filter(|(_, b)| matches!(b, Block::Matrix { .. } | Block::Holds(_)))
                                .map(|(i, _)| i)
                                .collect();
                            out.push(Question {
                                page,
                                ask: Ask::Entry {
                                    row: t,
                                    pivot: p,
                                    col: j,
                                    old: cell(&prev, prev_q, target, j),
                                    m,
                                    pivot_entry: cell(&prev, prev_q, pivot_row, j),
                                    new: cell(&cur, cur_q, target, j),
                                },
                                hide,
                                context: vec![aug_block(&prev, prev_q, labels, |_, _| Mark::None)],
                            });
                        }
                    }
                }
                StepOp::BackSubstitute { var, row, numerator, pivot, value } => {
                    let q = cx.ex.map(|e| e.solve.matrices[k]);
                    let last_eq = pages[page].blocks.iter().rposition(|b| matches!(b, Block::Eq { .. }));
                    out.push(Question {
                        page,
                        ask: Ask::Unknown {
                            var,
                            numerator: Num::new(numerator, cx.ex.map(|e| e.solve.numerators[var])),
                            pivot: Num::new(pivot, q.map(|q| q[row][var])),
                            value: Num::new(value, cx.ex.and_then(|e| e.solve.x).map(|x| x[var])),
                        },
                        hide: last_eq.into_iter().collect(),
                        context: Vec::new(),
                    });
                }
                _ => {}
            }
        }
    }
    if first_step.is_none() {
        out.extend(cramer_questions(cx, pages));
    }
    if let Some(q) = verdict_question(cx, pages) {
        out.push(q);
    }
    if mode == QuizMode::Predict
        && let Some(q) = failing_question(cx, pages)
    {
        out.push(q);
    }
    out
}

/// On a miss, in predict mode: which condition fails first, asked on the conditions page.
fn failing_question(cx: &Ctx, pages: &[Page]) -> Option<Question> {
    let c = cx.s.conditions?;
    let f = c.first_failure(cx.rules.assignment)?;
    let key = match f {
        Failure::Beta => 'b',
        Failure::Gamma => 'g',
        Failure::Sum => 's',
        Failure::T => 't',
        Failure::Unplaceable => return None,
    };
    let page = pages.iter().position(|p| p.blocks.iter().any(|b| matches!(b, Block::Verdict { .. })))?;
    Some(Question {
        page,
        ask: Ask::Failing { key, inequality: f.inequality(), why: f.meaning().to_string() },
        hide: (1..pages[page].blocks.len()).collect(),
        context: Vec::new(),
    })
}

/// Hit or miss, asked on the sign map (which would give it away) or else on the conditions.
fn verdict_question(cx: &Ctx, pages: &[Page]) -> Option<Question> {
    let (x, c) = (cx.s.x?, cx.s.conditions?);
    let page = pages
        .iter()
        .position(|p| p.blocks.iter().any(|b| matches!(b, Block::Figure(_) | Block::Verdict { .. })))?;
    let assignment = cx.rules.assignment;
    let why = match c.first_failure(assignment) {
        None if assignment && !c.t.holds => {
            "β ≥ 0, γ ≥ 0 and β + γ ≤ 1 hold, and assignment rules ignore t < 0.".to_string()
        }
        None => "β ≥ 0, γ ≥ 0, β + γ ≤ 1 and t ≥ 0 all hold.".to_string(),
        Some(f) => format!("{}: {}.", f.inequality(), f.meaning()),
    };
    let xq = cx.ex.and_then(|e| e.solve.x);
    let v = |j: usize| cx.n(Num::new(x[j], xq.map(|q| q[j])));
    let rules =
        if assignment { "assignment rules: t ≥ 0 is not required" } else { "a ray needs t ≥ 0 too" };
    Some(Question {
        page,
        ask: Ask::Verdict { hit: c.hit(assignment), why },
        hide: (1..pages[page].blocks.len()).collect(),
        context: vec![Block::Text(format!(
            "β = {}, γ = {}, t = {} ({rules}). Inside needs β ≥ 0, γ ≥ 0 and β + γ ≤ 1.",
            v(0),
            v(1),
            v(2)
        ))],
    })
}

/// In Cramer's rule: det A on its page, then det A_β, det A_γ and det A_t on theirs, each
/// with its expansion (and the quotient) hidden until answered.
fn cramer_questions(cx: &Ctx, pages: &[Page]) -> Vec<Question> {
    let c = super::cramer::cramer_of(cx.sys(), cx.ex);
    let mut out = Vec::new();
    let names = ["det A", "det A_β", "det A_γ", "det A_t"];
    let titles = ["Cramer's rule: det A", "Cramer's rule: β", "Cramer's rule: γ", "Cramer's rule: t"];
    for (k, title) in titles.iter().enumerate() {
        let Some(page) = pages.iter().position(|p| p.title == *title) else { continue };
        let value = if k == 0 { c.det } else { c.dets[k - 1] };
        // The matrix and the sentence before it stay: the student expands it.
        let hide = pages[page]
            .blocks
            .iter()
            .enumerate()
            .filter(|(_, b)| !matches!(b, Block::Matrix { .. }) && !is_intro(b))
            .map(|(i, _)| i)
            .collect();
        out.push(Question {
            page,
            ask: Ask::Determinant { name: names[k].to_string(), value },
            hide,
            context: Vec::new(),
        });
    }
    out
}

/// The first sentence of a Cramer page (what A_j is, or Cramer's rule itself).
fn is_intro(b: &Block) -> bool {
    matches!(b, Block::Text(t) if t.starts_with("Cramer's rule: x_j") || t.contains("replaced by b:"))
}
