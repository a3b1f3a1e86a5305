//! Gaussian elimination step by step (with the row swaps and the determinant from the
//! pivots), back substitution, the page that says why a singular system stops, and the
//! grazing warning.

use super::{Ctx, LABELS, VARS, VARS_TEX, aug_block, cell};
use crate::geom::Status;
use crate::geom::system::{Singularity, Step, StepOp, condition_number};
use crate::render::Emphasis;
use crate::walkthrough::exact::Q;
use crate::walkthrough::text::{self, NumFmt, Term, combination};
use crate::walkthrough::{Block, Mark, Num, Page};

/// The entries that differ between two matrices: in fractions when shown as fractions, else
/// in the f64 values.
fn diff(
    prev: &[[f64; 4]; 3],
    prev_q: Option<[[Q; 4]; 3]>,
    cur: &[[f64; 4]; 3],
    cur_q: Option<[[Q; 4]; 3]>,
) -> impl Fn(usize, usize) -> Mark {
    let (prev, cur) = (*prev, *cur);
    move |i, j| {
        let changed = match (prev_q, cur_q) {
            (Some(p), Some(c)) => p[i][j] != c[i][j],
            _ => prev[i][j] != cur[i][j],
        };
        if changed { Mark::Changed } else { Mark::None }
    }
}

/// What holds once the elimination of column `col` is complete.
fn column_done(col: usize, eliminated: bool) -> String {
    let what = if eliminated {
        format!("column {} is cleared below the pivot", col + 1)
    } else {
        format!("column {} is already 0 below the pivot: nothing to eliminate", col + 1)
    };
    match col {
        0 => what,
        1 => format!("{what} — A is upper triangular"),
        _ => "A is upper triangular with three nonzero pivots: back substitution can start".into(),
    }
}

pub(super) fn elimination_pages(cx: &Ctx, pages: &mut Vec<Page>) {
    let steps = &cx.s.steps;
    let f = cx.f;
    for (k, st) in steps.iter().enumerate() {
        let (prev, prev_q, prev_labels) = cx.after(k.checked_sub(1));
        let (cur, cur_q, labels) = cx.after(Some(k));
        let lab = |pos: usize| LABELS[labels[pos]];
        // The last step of a column's elimination says what now holds.
        let col_of = |op: &StepOp| match *op {
            StepOp::Pivot { col, .. } | StepOp::Swap { col, .. } | StepOp::Eliminate { col, .. } => Some(col),
            _ => None,
        };
        let next = steps.get(k + 1).map(|n| n.op);
        let done = col_of(&st.op).filter(|c| {
            !matches!(next, Some(StepOp::Stop { .. })) && next.as_ref().and_then(col_of) != Some(*c)
        });
        let eliminated =
            |col: usize| steps.iter().any(|s| matches!(s.op, StepOp::Eliminate { col: c, .. } if c == col));
        let (title, mut blocks, emphasis) = match st.op {
            StepOp::Pivot { col, row, value, .. } => {
                let cands: Vec<String> = (col..3)
                    .map(|i| {
                        let n = cell(&cur, cur_q, i, col);
                        let mag = if n.f < 0.0 { -n } else { n };
                        format!("|{}| = {} in {}", text::num(n, f), text::num(mag, f), lab(i))
                    })
                    .collect();
                let pivot = Num::new(value, cur_q.map(|q| q[row][col]));
                let mut b = vec![
                    Block::Text(format!(
                        "Partial pivoting takes the entry of largest magnitude at or below the diagonal of column {}: {}.",
                        col + 1,
                        cands.join(", ")
                    )),
                    Block::Text(if value == 0.0 || pivot.q.is_some_and(|q| q.num == 0) {
                        format!(
                            "The largest is 0 (in {}): column {} has no non-zero entry at or below the diagonal{}, so there is no pivot to divide by.",
                            lab(row),
                            col + 1,
                            if value == 0.0 {
                                String::new()
                            } else {
                                format!(
                                    " (exactly; f64 holds {} of rounding error)",
                                    text::decimal(value, 17)
                                )
                            }
                        )
                    } else {
                        format!(
                            "The pivot is {} in {}: {} The largest pivot keeps every multiplier at most 1 in size, so rounding errors are not amplified.",
                            text::num(pivot, f),
                            lab(row),
                            if row == col {
                                "it is on the diagonal already, no swap needed.".to_string()
                            } else {
                                format!("it is in row {}, so it is swapped up to row {}.", row + 1, col + 1)
                            }
                        )
                    }),
                    aug_block(&cur, cur_q, labels, |i, j| {
                        if i == row && j == col { Mark::Pivot } else { Mark::None }
                    }),
                ];
                if col == 2 && row == col && !matches!(next, Some(StepOp::Stop { .. })) {
                    b.push(det_from_pivots(cx, k));
                }
                (format!("Column {}: choose the pivot", col + 1), b, None)
            }
            StepOp::Swap { col, i, j } => {
                let mut b = vec![
                    Block::Text(format!(
                        "Bring the pivot up to the diagonal: {} moves up to row {} and {} down to row {}; the labels travel with the rows. A swap changes the sign of det A.",
                        lab(i),
                        i + 1,
                        lab(j),
                        j + 1
                    )),
                    aug_block(&cur, cur_q, labels, diff(&prev, prev_q, &cur, cur_q)),
                    Block::Holds(format!("the pivot of column {} is on the diagonal", col + 1)),
                ];
                if col == 2 {
                    b.push(det_from_pivots(cx, k));
                }
                (format!("Swap rows {} and {}", i + 1, j + 1), b, None)
            }
            StepOp::Eliminate { col, target, pivot_row, multiplier } => {
                let m = Num::new(multiplier, cx.ex.and_then(|e| e.solve.multipliers[k]));
                let entry = cell(&prev, prev_q, target, col);
                let piv = cell(&prev, prev_q, pivot_row, col);
                let (t_lab, p_lab) = (labels[target] + 1, labels[pivot_row] + 1);
                debug_assert_eq!(labels, prev_labels);
                let b = vec![
                    // R2 ← R2 − (−1/8)·R3 reads R2 ← R2 + (1/8)·R3.
                    {
                        let (sign, sign_tex, mag) = if m.f < 0.0 { ("+", "+", -m) } else { ("−", "-", m) };
                        Block::Eq {
                            plain: format!(
                                "R{t_lab} ← R{t_lab} {sign} {}·R{p_lab}",
                                text::num_factor(mag, f)
                            ),
                            latex: format!(
                                "R_{t_lab} \\leftarrow R_{t_lab} {sign_tex} {} \\cdot R_{p_lab}",
                                cx.t(mag)
                            ),
                        }
                    },
                    Block::Text(format!(
                        "The multiplier is the entry to clear divided by the pivot, so that column {} of R{t_lab} becomes 0; the rest of R{t_lab} changes by −m times R{p_lab}:",
                        col + 1
                    )),
                    Block::Eq {
                        plain: format!(
                            "m = {} / {} {} {}",
                            text::fraction_factor(entry, f),
                            text::num_factor(piv, f),
                            text::equals(m, f),
                            text::num(m, f)
                        ),
                        latex: format!("m = \\frac{{{}}}{{{}}} {}", cx.t(entry), cx.t(piv), cx.is_t(m)),
                    },
                    aug_block(&cur, cur_q, labels, diff(&prev, prev_q, &cur, cur_q)),
                ];
                (format!("Eliminate: clear column {} of R{t_lab}", col + 1), b, None)
            }
            StepOp::BackSubstitute { var, row, numerator, pivot, value } => {
                back_substitution(cx, k, var, row, numerator, pivot, value)
            }
            StepOp::Stop { col, value, threshold } => stop_page(cx, k, col, value, threshold),
        };
        if let Some(col) = done {
            blocks.push(Block::Holds(column_done(col, eliminated(col))));
        }
        pages.push(Page { title, blocks, emphasis });
    }
}

/// det A as the signed product of the pivots, on the page of the last pivot.
fn det_from_pivots(cx: &Ctx, k: usize) -> Block {
    let st = &cx.s.steps[k];
    let swaps = cx.s.steps[..=k].iter().filter(|s| matches!(s.op, StepOp::Swap { .. })).count();
    let q = cx.ex.map(|e| e.solve.matrices[k]);
    let pivots: Vec<Num> = (0..3).map(|i| cell(&st.matrix, q, i, i)).collect();
    let det = Num::new(cx.s.det, cx.ex.map(|e| e.solve.det));
    let sign = if swaps % 2 == 1 { "−" } else { "" };
    let sign_tex = if swaps % 2 == 1 { "-" } else { "" };
    Block::Eq {
        plain: format!(
            "det A = {sign}{} = {}   ({} row swap{})",
            pivots.iter().map(|p| text::num_factor(*p, cx.f)).collect::<Vec<_>>().join("·"),
            cx.n(det),
            swaps,
            if swaps == 1 { "" } else { "s" }
        ),
        latex: format!(
            "\\det A = {sign_tex}{} = {} \\qquad \\text{{({} row swap{})}}",
            pivots.iter().map(|p| text::tex_factor(*p, cx.f)).collect::<Vec<_>>().join("\\cdot "),
            cx.t(det),
            swaps,
            if swaps == 1 { "" } else { "s" }
        ),
    }
}

fn back_substitution(
    cx: &Ctx,
    k: usize,
    var: usize,
    row: usize,
    numerator: f64,
    pivot: f64,
    value: f64,
) -> (String, Vec<Block>, Option<Emphasis>) {
    let f = cx.f;
    let st = &cx.s.steps[k];
    let q = cx.ex.map(|e| e.solve.matrices[k]);
    let u = |j: usize| cell(&st.matrix, q, row, j);
    let xs = |j: usize| -> Num {
        let v = cx.s.steps.iter().find_map(|s| match s.op {
            StepOp::BackSubstitute { var: w, value, .. } if w == j => Some(value),
            _ => None,
        });
        Num::new(v.unwrap_or(f64::NAN), cx.ex.and_then(|e| e.solve.x).map(|x| x[j]))
    };
    let label = LABELS[st.labels[row]];
    let rhs = u(3);
    let known: Vec<usize> = (var + 1..3).filter(|j| text::num(u(*j), f) != "0").collect();
    let mut terms = vec![Term { coef: u(var), plain: VARS[var], latex: VARS_TEX[var] }];
    terms.extend(known.iter().map(|j| Term { coef: u(*j), plain: VARS[*j], latex: VARS_TEX[*j] }));
    let (row_eq, row_tex) = combination(&terms, f, false);
    let mut blocks = vec![
        Block::Text(if var == 2 {
            format!("The last row, {label}, has one unknown left:")
        } else {
            format!("Row {}, {label}, has {} and unknowns already found:", row + 1, VARS[var])
        }),
        Block::Eq { plain: format!("{row_eq} {}", cx.is(rhs)), latex: format!("{row_tex} {}", cx.is_t(rhs)) },
    ];
    let values: Vec<(String, String)> =
        known.iter().map(|j| (text::num_factor(xs(*j), f), text::tex_factor(xs(*j), f))).collect();
    if !known.is_empty() {
        let mut sub = vec![Term { coef: u(var), plain: VARS[var], latex: VARS_TEX[var] }];
        sub.extend(known.iter().zip(&values).map(|(j, (p, l))| Term {
            coef: u(*j),
            plain: p.as_str(),
            latex: l.as_str(),
        }));
        let (sub_eq, sub_tex) = combination(&sub, f, false);
        let given: Vec<String> = known.iter().map(|j| format!("{} {}", VARS[*j], cx.is(xs(*j)))).collect();
        blocks.push(Block::Text(format!("Put in {}:", given.join(" and "))));
        blocks.push(Block::Eq {
            plain: format!("{sub_eq} {}", cx.is(rhs)),
            latex: format!("{sub_tex} {}", cx.is_t(rhs)),
        });
    }
    let num = Num::new(numerator, cx.ex.map(|e| e.solve.numerators[var]));
    let piv = Num::new(pivot, q.map(|q| q[row][var]));
    let val = Num::new(value, cx.ex.and_then(|e| e.solve.x).map(|x| x[var]));
    let mut expr = text::num(rhs, f);
    let mut expr_tex = cx.t(rhs);
    for (j, (p, l)) in known.iter().zip(&values) {
        expr.push_str(&format!(" − {}·{p}", text::num_factor(u(*j), f)));
        expr_tex.push_str(&format!(" - {}\\cdot {l}", text::tex_factor(u(*j), f)));
    }
    let (plain, latex) = if known.is_empty() {
        (
            format!(
                "{} = {} / {} {} {}",
                VARS[var],
                text::fraction_factor(num, f),
                text::num_factor(piv, f),
                text::equals(val, f),
                text::num(val, f)
            ),
            format!("{} = \\frac{{{}}}{{{}}} {}", VARS_TEX[var], cx.t(num), cx.t(piv), cx.is_t(val)),
        )
    } else {
        (
            format!(
                "{} = ({expr}) / {} = {} / {} {} {}",
                VARS[var],
                text::num_factor(piv, f),
                text::fraction_factor(num, f),
                text::num_factor(piv, f),
                text::equals(val, f),
                text::num(val, f)
            ),
            format!(
                "{} = \\frac{{{expr_tex}}}{{{}}} = \\frac{{{}}}{{{}}} {}",
                VARS_TEX[var],
                cx.t(piv),
                cx.t(num),
                cx.t(piv),
                cx.is_t(val)
            ),
        )
    };
    blocks.push(Block::Text(if known.is_empty() {
        "Divide by the pivot:".to_string()
    } else {
        "Move the known terms to the right and divide by the pivot:".to_string()
    }));
    blocks.push(Block::Eq { plain, latex });
    blocks.push(aug_block(&st.matrix, q, st.labels, |i, j| {
        if i == row && j == var { Mark::Pivot } else { Mark::None }
    }));
    (format!("Back substitution: {}", VARS[var]), blocks, None)
}

fn stop_page(
    cx: &Ctx,
    k: usize,
    col: usize,
    value: f64,
    threshold: f64,
) -> (String, Vec<Block>, Option<Emphasis>) {
    let st = &cx.s.steps[k];
    let q = cx.ex.map(|e| e.solve.matrices[k]);
    let why = match cx.s.status {
        Status::Singular(w) => w.explain().to_string(),
        _ => "A is singular".to_string(),
    };
    let det = Num::new(cx.s.det, cx.ex.map(|e| e.solve.det));
    let kappa = condition_number(cx.sys());
    let pivot = if cx.ex.is_some() {
        "exactly 0".to_string()
    } else {
        format!(
            "{} — zero, or tiny next to the column (|pivot| ≤ {})",
            text::sci(value),
            text::sci(threshold)
        )
    };
    let cond = if kappa.is_finite() {
        format!(
            "The condition number of A (columns scaled to unit length) is about {}: all of the ~16 significant digits would be lost.",
            text::sci(kappa)
        )
    } else {
        "The condition number of A is infinite: no digit of a solution could be trusted.".to_string()
    };
    let blocks = vec![
        Block::Text(format!(
            "The best pivot of column {} is {pivot}. The threshold is 256 roundoffs times the length of the column, so the verdict does not depend on the scene's scale.",
            col + 1
        )),
        Block::Text(format!("Elimination cannot go on: {why}.")),
        Block::Eq {
            plain: format!(
                "det A {}   (relative to its columns: {})",
                cx.is(det),
                text::sci(cx.s.det_relative)
            ),
            latex: format!("\\det A {}", cx.is_t(det)),
        },
        Block::Text(cond),
        Block::Text(if cx.s.det == 0.0 {
            "np.linalg.solve would raise \"Singular matrix\": there is no single intersection point."
                .to_string()
        } else {
            format!(
                "det A = {} is not 0, so np.linalg.solve would return numbers; but f64 cannot vouch for any of their digits (a rounding error anywhere in the inputs or the steps may be amplified by κ), so trisect treats the system as singular to working precision and calls it a miss. For inputs that happen to be exact in binary the numbers may still come out right; nothing in f64 says so.",
                text::sci(cx.s.det)
            )
        }),
        aug_block(
            &st.matrix,
            q,
            st.labels,
            |i, j| if i >= col && j == col { Mark::Pivot } else { Mark::None },
        ),
    ];
    let mut blocks = blocks;
    if let Some(read) = last_row(cx, st, q, col) {
        blocks.push(Block::Text(read));
    }
    blocks.push(Block::Verdict { hit: false, text: format!("MISS — singular system: {why}") });
    let title =
        if cx.s.det == 0.0 { "Stop: A is singular" } else { "Stop: A is singular to working precision" };
    (title.to_string(), blocks, Some(Emphasis::Ray))
}

/// What the row without a pivot says, read as an equation: `0·t = −2` has no solution (the
/// ray is parallel to the plane), `0 = 0` holds for every t (the ray lies in the plane:
/// infinitely many solutions, and why the convention calls that a miss); a column 1 or 2
/// without a pivot is a triangle without area.
fn last_row(cx: &Ctx, st: &Step, q: Option<[[Q; 4]; 3]>, col: usize) -> Option<String> {
    let name = format!("R{}", st.labels[2] + 1);
    if col < 2 {
        return Some(format!(
            "Read the rows: below the pivots, column {} holds only zeros (to working precision), so a−b and a−c are dependent — the triangle has no area — and β and γ cannot be told apart: no single solution, whatever d is.",
            col + 1
        ));
    }
    let rhs = Num::new(st.matrix[2][3], q.map(|m| m[2][3]));
    let exact_zero = q.map(|m| m[2][2] == Q::ZERO);
    let zero_rhs = match q {
        Some(m) => m[2][3] == Q::ZERO,
        None => matches!(cx.s.status, Status::Singular(Singularity::RayInPlane)),
    };
    let reads = if exact_zero == Some(true) {
        format!("0·β + 0·γ + 0·t = {}", text::num(rhs, cx.f))
    } else {
        format!(
            "{}·t = {}, whose coefficient is below the threshold: to working precision it reads 0·t = {}",
            text::sci(st.matrix[2][2]),
            text::num(rhs, cx.f),
            if zero_rhs { "0".to_string() } else { text::num(rhs, cx.f) }
        )
    };
    Some(if zero_rhs {
        format!(
            "Read the last row: {name} says {reads}, which holds for every t. R1 and R2 then give β and γ for each t: infinitely many solutions, one for every point of the ray's line — the whole line lies in the triangle's plane. There is no single intersection point — a ray in the plane meets the triangle, if at all, along a whole segment — so the convention calls it a miss: the test needs one point, any answer about that segment's ends would be decided by rounding, and Möller–Trumbore (det = 0) and Embree report no hit either."
        )
    } else {
        format!(
            "Read the last row: {name} says {reads}. No t makes 0 equal to {}: the system has no solution. The ray's line never meets the plane: it runs parallel to it.",
            text::num(rhs, cx.f)
        )
    })
}

pub(super) fn grazing_page(cx: &Ctx, digits_lost: f64) -> Page {
    let kept = (16.0 - digits_lost).max(0.0);
    Page {
        title: format!("A grazing ray: about {digits_lost:.0} digits lost"),
        blocks: vec![
            Block::Text(format!(
                "det A is tiny relative to its columns ({}): the ray nearly runs along the triangle's plane (or the triangle is a sliver).",
                text::sci(cx.s.det_relative)
            )),
            Block::Eq {
                plain: format!(
                    "κ(A) ≈ {}   ⇒   log10 κ ≈ {digits_lost:.1} digits lost",
                    text::sci(cx.s.condition)
                ),
                latex: format!(
                    "\\kappa(A) \\approx {} \\;\\Longrightarrow\\; \\log_{{10}}\\kappa \\approx {digits_lost:.1}",
                    text::tex_num(Num::approx(cx.s.condition), NumFmt::decimals(2))
                ),
            },
            Block::Text(format!(
                "Of the ~16 significant digits of f64, about {digits_lost:.0} are lost: β, γ and t are good to about {kept:.0} digits, and the inside test allows for that rounding error."
            )),
        ],
        emphasis: Some(Emphasis::Ray),
    }
}
