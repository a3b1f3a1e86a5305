//! The pages themselves: the equation, the scalar equations, A column by column, b, each
//! elimination step (or Cramer's rule), a grazing warning, the four conditions and the
//! convention translator.

use glam::DVec3;

use super::exact::{self, ExactSolve, Q};
use super::text::{self, NumFmt, Term, combination};
use super::{Block, Mark, Num, Page};
use crate::geom::system::{Failure, StepOp, condition_number, det3};
use crate::geom::{Ray, Solution, Status, System, Triangle};
use crate::render::Emphasis;
use crate::scene::bvh::Rules;

const LABELS: [&str; 3] = ["R1", "R2", "R3"];
/// Column labels of A in matrices.
const COLS: [&str; 3] = ["a−b", "a−c", "d"];
const VARS: [&str; 3] = ["β", "γ", "t"];
const VARS_TEX: [&str; 3] = ["\\beta", "\\gamma", "t"];

/// The exact inputs and the exact replay of the elimination.
pub(super) struct Exact {
    /// a, b, c, r, d.
    inputs: [[Q; 3]; 5],
    /// A.
    a: [[Q; 3]; 3],
    /// b = a − r.
    b: [Q; 3],
    /// The replay, operation for operation the same as the f64 steps.
    solve: ExactSolve,
}

/// The exact replay when every input is a small exact number and it takes the same steps as
/// the f64 elimination; otherwise why not.
pub(super) fn exact_for(tri: &Triangle, ray: &Ray, s: &Solution) -> Result<Exact, String> {
    let q3 = |v: DVec3| Some([Q::from_f64(v.x)?, Q::from_f64(v.y)?, Q::from_f64(v.z)?]);
    let not_exact = || "the inputs are not all small exact numbers".to_string();
    let too_large = || "the fractions grow too large to show".to_string();
    let mut inputs = [[Q::ZERO; 3]; 5];
    for (slot, v) in inputs.iter_mut().zip([tri.a, tri.b, tri.c, ray.origin, ray.dir]) {
        *slot = q3(v).ok_or_else(not_exact)?;
    }
    let [a, b, c, r, d] = inputs;
    let mut m = [[Q::ZERO; 3]; 3];
    let mut rhs = [Q::ZERO; 3];
    for i in 0..3 {
        m[i] = [
            a[i].checked_sub(b[i]).ok_or_else(too_large)?,
            a[i].checked_sub(c[i]).ok_or_else(too_large)?,
            d[i],
        ];
        rhs[i] = a[i].checked_sub(r[i]).ok_or_else(too_large)?;
    }
    let solve = exact::solve_q(&m, &rhs).ok_or_else(too_large)?;
    if let Some(why) = exact::divergence(&s.steps, &solve) {
        return Err(format!("the exact replay parts from the decimals: {why}"));
    }
    Ok(Exact { inputs, a: m, b: rhs, solve })
}

/// `[A | b]` at one moment: in f64, in fractions (when shown), and the row labels.
type Snapshot = ([[f64; 4]; 3], Option<[[Q; 4]; 3]>, [usize; 3]);

/// What every page builder needs.
struct Ctx<'a> {
    tri: &'a Triangle,
    ray: &'a Ray,
    s: &'a Solution,
    rules: Rules,
    ex: Option<&'a Exact>,
    f: NumFmt,
}

impl Ctx<'_> {
    fn sys(&self) -> &System {
        &self.s.system
    }

    /// Entry (i, j) of A.
    fn a(&self, i: usize, j: usize) -> Num {
        Num::new(self.sys().a[i][j], self.ex.map(|e| e.a[i][j]))
    }

    /// Entry i of b.
    fn b(&self, i: usize) -> Num {
        Num::new(self.sys().b[i], self.ex.map(|e| e.b[i]))
    }

    /// Column j of A.
    fn col(&self, j: usize) -> [Num; 3] {
        [self.a(0, j), self.a(1, j), self.a(2, j)]
    }

    /// Input k: 0 = a, 1 = b, 2 = c, 3 = r, 4 = d.
    fn input(&self, k: usize) -> [Num; 3] {
        let v = [self.tri.a, self.tri.b, self.tri.c, self.ray.origin, self.ray.dir][k];
        let q = self.ex.map(|e| e.inputs[k]);
        [0, 1, 2].map(|i| Num::new(v[i], q.map(|q| q[i])))
    }

    fn n(&self, x: Num) -> String {
        text::num(x, self.f)
    }

    fn t(&self, x: Num) -> String {
        text::tex_num(x, self.f)
    }

    fn vec(&self, v: [Num; 3]) -> String {
        text::vec3(v, self.f)
    }

    fn tex_col(&self, v: [Num; 3]) -> String {
        text::tex_col(v, self.f)
    }

    /// `[A | b]` before any step.
    fn initial(&self) -> ([[f64; 4]; 3], Option<[[Q; 4]; 3]>) {
        let mut m = [[0.0; 4]; 3];
        for i in 0..3 {
            m[i][..3].copy_from_slice(&self.sys().a[i]);
            m[i][3] = self.sys().b[i];
        }
        let q = self.ex.map(|e| {
            let mut q = [[Q::ZERO; 4]; 3];
            for i in 0..3 {
                q[i][..3].copy_from_slice(&e.a[i]);
                q[i][3] = e.b[i];
            }
            q
        });
        (m, q)
    }

    /// `[A | b]` after step k (before any step for `None`).
    fn after(&self, k: Option<usize>) -> Snapshot {
        match k {
            None => {
                let (m, q) = self.initial();
                (m, q, [0, 1, 2])
            }
            Some(k) => {
                let st = &self.s.steps[k];
                (st.matrix, self.ex.map(|e| e.solve.matrices[k]), st.labels)
            }
        }
    }
}

fn cell(m: &[[f64; 4]; 3], q: Option<[[Q; 4]; 3]>, i: usize, j: usize) -> Num {
    Num::new(m[i][j], q.map(|q| q[i][j]))
}

fn aug_block(
    m: &[[f64; 4]; 3],
    q: Option<[[Q; 4]; 3]>,
    labels: [usize; 3],
    mark: impl Fn(usize, usize) -> Mark,
) -> Block {
    Block::Matrix {
        cols: COLS.iter().chain(&["b"]).map(|s| s.to_string()).collect(),
        rows: labels.iter().map(|l| LABELS[*l].to_string()).collect(),
        cells: (0..3).map(|i| (0..4).map(|j| cell(m, q, i, j)).collect()).collect(),
        marks: (0..3).map(|i| (0..4).map(|j| mark(i, j)).collect()).collect(),
        augmented: true,
    }
}

pub(super) fn build_pages(
    tri: &Triangle,
    ray: &Ray,
    s: &Solution,
    rules: Rules,
    ex: Option<&Exact>,
    f: NumFmt,
    cramer: bool,
) -> Vec<Page> {
    let cx = Ctx { tri, ray, s, rules, ex, f };
    let mut pages = vec![equation_page(&cx), scalar_page(&cx)];
    column_pages(&cx, &mut pages);
    pages.push(rhs_page(&cx));
    if cramer {
        cramer_pages(&cx, &mut pages);
    } else {
        elimination_pages(&cx, &mut pages);
    }
    if let Status::Grazing { digits_lost } = s.status {
        pages.push(grazing_page(&cx, digits_lost));
    }
    if matches!(s.status, Status::Singular(_)) {
        return pages;
    }
    if let Some(p) = conditions_page(&cx) {
        pages.push(p);
    }
    if cramer && let Some(p) = translator_page(&cx) {
        pages.push(p);
    }
    pages
}

fn equation_page(cx: &Ctx) -> Page {
    let [a, r, d] = [cx.input(0), cx.input(3), cx.input(4)];
    let ba = cx.col(0).map(std::ops::Neg::neg);
    let ca = cx.col(1).map(std::ops::Neg::neg);
    Page {
        title: "Where the ray meets the triangle's plane".into(),
        blocks: vec![
            Block::Text("A point on the ray is r + t·d; a point of the triangle's plane is a + β(b − a) + γ(c − a). They meet where".into()),
            Block::Eq {
                plain: "r + t·d = a + β(b − a) + γ(c − a)".into(),
                latex: "\\mathbf r + t\\,\\mathbf d = \\mathbf a + \\beta(\\mathbf b - \\mathbf a) + \\gamma(\\mathbf c - \\mathbf a)".into(),
            },
            Block::Text("With the numbers of this ray and triangle:".into()),
            Block::Eq {
                plain: format!(
                    "{} + t·{} = {} + β·{} + γ·{}",
                    cx.vec(r),
                    cx.vec(d),
                    cx.vec(a),
                    cx.vec(ba),
                    cx.vec(ca)
                ),
                latex: format!(
                    "{} + t\\,{} = {} + \\beta\\,{} + \\gamma\\,{}",
                    cx.tex_col(r),
                    cx.tex_col(d),
                    cx.tex_col(a),
                    cx.tex_col(ba),
                    cx.tex_col(ca)
                ),
            },
            Block::Text("Collect the unknowns on the left:".into()),
            Block::Eq {
                plain: "β(a − b) + γ(a − c) + t·d = a − r".into(),
                latex: "\\beta(\\mathbf a - \\mathbf b) + \\gamma(\\mathbf a - \\mathbf c) + t\\,\\mathbf d = \\mathbf a - \\mathbf r".into(),
            },
        ],
        emphasis: None,
    }
}

fn row_terms(cx: &Ctx, i: usize) -> [Term<'static>; 3] {
    [0, 1, 2].map(|j| Term { coef: cx.a(i, j), plain: VARS[j], latex: VARS_TEX[j] })
}

fn scalar_page(cx: &Ctx) -> Page {
    let axes = ["x", "y", "z"];
    let [a, r, d] = [cx.input(0), cx.input(3), cx.input(4)];
    let ba = cx.col(0).map(std::ops::Neg::neg);
    let ca = cx.col(1).map(std::ops::Neg::neg);
    let mut blocks = vec![Block::Text(
        "One equation per coordinate, r_i + t·d_i = a_i + β(b − a)_i + γ(c − a)_i, then the unknowns moved to the left:"
            .into(),
    )];
    for i in 0..3 {
        let (lhs, lhs_tex) = combination(&row_terms(cx, i), cx.f, false);
        let factor = |n: Num| text::num_factor(n, cx.f);
        let tfactor = |n: Num| text::tex_factor(n, cx.f);
        blocks.push(Block::Eq {
            plain: format!(
                "{}:  {} + {}·t = {} + {}·β + {}·γ   ⇒   {lhs} = {}",
                axes[i],
                cx.n(r[i]),
                factor(d[i]),
                cx.n(a[i]),
                factor(ba[i]),
                factor(ca[i]),
                cx.n(cx.b(i))
            ),
            latex: format!(
                "{} + {}\\,t = {} + {}\\,\\beta + {}\\,\\gamma \\;\\Longrightarrow\\; {lhs_tex} = {}",
                cx.t(r[i]),
                tfactor(d[i]),
                cx.t(a[i]),
                tfactor(ba[i]),
                tfactor(ca[i]),
                cx.t(cx.b(i))
            ),
        });
    }
    blocks.push(Block::Text(
        "In matrix form A·x = b with x = [β, γ, t]: the coefficients of each unknown form a column of A, and R1, R2, R3 name the x, y and z equations."
            .into(),
    ));
    Page { title: "Three scalar equations".into(), blocks, emphasis: None }
}

fn column_pages(cx: &Ctx, pages: &mut Vec<Page>) {
    let col_names = ["a − b", "a − c", "d"];
    let col_what = [
        "the edge from b to a: how the point moves as β grows",
        "the edge from c to a: how the point moves as γ grows",
        "the ray's direction, kept as given (never normalised), so t is in units of d",
    ];
    let emph = [Emphasis::EdgeAB, Emphasis::EdgeAC, Emphasis::Ray];
    for k in 0..3 {
        let cells = (0..3).map(|i| (0..3).map(|j| cx.a(i, j)).collect()).collect();
        let marks = (0..3)
            .map(|_| {
                (0..3)
                    .map(|j| match j.cmp(&k) {
                        std::cmp::Ordering::Less => Mark::None,
                        std::cmp::Ordering::Equal => Mark::Changed,
                        std::cmp::Ordering::Greater => Mark::Pending,
                    })
                    .collect()
            })
            .collect();
        pages.push(Page {
            title: format!("Column {} of A: {}", k + 1, col_names[k]),
            blocks: vec![
                Block::Text(format!("{} = {}: {}.", col_names[k], cx.vec(cx.col(k)), col_what[k])),
                Block::Matrix {
                    cols: col_names.iter().map(|s| s.to_string()).collect(),
                    rows: vec![],
                    cells,
                    marks,
                    augmented: false,
                },
            ],
            emphasis: Some(emph[k]),
        });
    }
}

fn rhs_page(cx: &Ctx) -> Page {
    let b = [0, 1, 2].map(|i| cx.b(i));
    let (m, q) = cx.initial();
    Page {
        title: "The right-hand side b = a − r".into(),
        blocks: vec![
            Block::Text(format!(
                "b = a − r = {} − {} = {}: from the ray's origin to the vertex a.",
                cx.vec(cx.input(0)),
                cx.vec(cx.input(3)),
                cx.vec(b)
            )),
            Block::Text("The augmented matrix [A | b], rows labelled by the equation they came from:".into()),
            aug_block(&m, q, [0, 1, 2], |i, j| if j == 3 && i < 3 { Mark::Changed } else { Mark::None }),
        ],
        emphasis: None,
    }
}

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

fn elimination_pages(cx: &Ctx, pages: &mut Vec<Page>) {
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
                    Block::Text(format!(
                        "The pivot is {} in {}: {} A large pivot keeps every multiplier at most 1 in size, so rounding errors are not amplified.",
                        text::num(pivot, f),
                        lab(row),
                        if row == col {
                            "it is on the diagonal already, no swap needed.".to_string()
                        } else {
                            format!("it is in row {}, so it is swapped up to row {}.", row + 1, col + 1)
                        }
                    )),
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
                    Block::Eq {
                        plain: format!("R{t_lab} ← R{t_lab} − ({})·R{p_lab}", text::num(m, f)),
                        latex: format!(
                            "R_{t_lab} \\leftarrow R_{t_lab} - \\left({}\\right) R_{p_lab}",
                            cx.t(m)
                        ),
                    },
                    Block::Text(format!(
                        "The multiplier is the entry to clear divided by the pivot, so that column {} of R{t_lab} becomes 0; the rest of R{t_lab} changes by −m times R{p_lab}:",
                        col + 1
                    )),
                    Block::Eq {
                        plain: format!(
                            "m = {} / {} = {}",
                            text::num(entry, f),
                            text::num_factor(piv, f),
                            text::num(m, f)
                        ),
                        latex: format!("m = \\frac{{{}}}{{{}}} = {}", cx.t(entry), cx.t(piv), cx.t(m)),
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
            "\\det A = {sign_tex}{} = {}",
            pivots.iter().map(|p| text::tex_factor(*p, cx.f)).collect::<Vec<_>>().join("\\cdot "),
            cx.t(det)
        ),
    }
}

/// A dividend: in parentheses when it is itself a fraction (`(-1/2) / (-4)`).
fn fraction_factor(n: Num, f: NumFmt) -> String {
    let s = text::num(n, f);
    if s.contains('/') { format!("({s})") } else { s }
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
        Block::Eq {
            plain: format!("{row_eq} = {}", text::num(rhs, f)),
            latex: format!("{row_tex} = {}", cx.t(rhs)),
        },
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
        let given: Vec<String> =
            known.iter().map(|j| format!("{} = {}", VARS[*j], text::num(xs(*j), f))).collect();
        blocks.push(Block::Text(format!("Put in {}:", given.join(" and "))));
        blocks.push(Block::Eq {
            plain: format!("{sub_eq} = {}", text::num(rhs, f)),
            latex: format!("{sub_tex} = {}", cx.t(rhs)),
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
                "{} = {} / {} = {}",
                VARS[var],
                fraction_factor(num, f),
                text::num_factor(piv, f),
                text::num(val, f)
            ),
            format!("{} = \\frac{{{}}}{{{}}} = {}", VARS_TEX[var], cx.t(num), cx.t(piv), cx.t(val)),
        )
    } else {
        (
            format!(
                "{} = ({expr}) / {} = {} / {} = {}",
                VARS[var],
                text::num_factor(piv, f),
                fraction_factor(num, f),
                text::num_factor(piv, f),
                text::num(val, f)
            ),
            format!(
                "{} = \\frac{{{expr_tex}}}{{{}}} = \\frac{{{}}}{{{}}} = {}",
                VARS_TEX[var],
                cx.t(piv),
                cx.t(num),
                cx.t(piv),
                cx.t(val)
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
            plain: format!("det A = {}   (relative to its columns: {})", cx.n(det), text::sci(cx.s.det_relative)),
            latex: format!("\\det A = {}", cx.t(det)),
        },
        Block::Text(cond),
        Block::Text("np.linalg.solve would raise \"Singular matrix\" (or return meaningless numbers): there is no single intersection point.".into()),
        aug_block(&st.matrix, q, st.labels, |i, j| if i >= col && j == col { Mark::Pivot } else { Mark::None }),
        Block::Verdict { hit: false, text: format!("MISS — singular system: {why}") },
    ];
    ("Stop: A is singular".to_string(), blocks, Some(Emphasis::Ray))
}

fn grazing_page(cx: &Ctx, digits_lost: f64) -> Page {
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

/// Cramer's rule for one system: det A, the three determinants with a column replaced by b,
/// and their quotients — exact when the inputs are.
#[derive(Debug, Clone, PartialEq)]
pub struct Cramer {
    /// det A.
    pub det: Num,
    /// det A_j, A with column j replaced by b.
    pub dets: [Num; 3],
    /// det A_j / det A (`None` when det A is zero).
    pub x: Option<[Num; 3]>,
    /// The matrices A_j.
    pub matrices: [[[Num; 3]; 3]; 3],
}

/// Cramer's rule on the system of `tri` and `ray`, with fractions when every input is a small
/// exact number.
pub fn cramer(tri: &Triangle, ray: &Ray) -> Cramer {
    let s = crate::geom::system::solve(tri, ray);
    let ex = exact_for(tri, ray, &s).ok();
    cramer_of(&s.system, ex.as_ref())
}

fn cramer_of(sys: &System, ex: Option<&Exact>) -> Cramer {
    let det = det3(&sys.a);
    let det_q = ex.and_then(|e| exact::det3_q(&e.a));
    let mut dets = [Num::approx(0.0); 3];
    let mut matrices = [[[Num::approx(0.0); 3]; 3]; 3];
    for j in 0..3 {
        let m = sys.replaced_column(j);
        let mq = ex.map(|e| {
            let mut q = e.a;
            for i in 0..3 {
                q[i][j] = e.b[i];
            }
            q
        });
        dets[j] = Num::new(det3(&m), mq.as_ref().and_then(exact::det3_q));
        matrices[j] = [0, 1, 2].map(|r| [0, 1, 2].map(|c| Num::new(m[r][c], mq.map(|q| q[r][c]))));
    }
    let x = (det != 0.0 && det.is_finite()).then(|| {
        [0, 1, 2].map(|j| {
            let q = match (dets[j].q, det_q) {
                (Some(n), Some(d)) => n.checked_div(d),
                _ => None,
            };
            Num::new(dets[j].f / det, q)
        })
    });
    Cramer { det: Num::new(det, det_q), dets, x, matrices }
}

fn cramer_pages(cx: &Ctx, pages: &mut Vec<Page>) {
    let c = cramer_of(cx.sys(), cx.ex);
    let a_block = Block::Matrix {
        cols: ["a − b", "a − c", "d"].iter().map(|s| s.to_string()).collect(),
        rows: vec![],
        cells: (0..3).map(|i| (0..3).map(|j| cx.a(i, j)).collect()).collect(),
        marks: vec![vec![Mark::None; 3]; 3],
        augmented: false,
    };
    let mut blocks = vec![
        Block::Text(
            "Cramer's rule: x_j = det(A_j) / det(A), where A_j is A with column j replaced by b. It needs det A ≠ 0."
                .into(),
        ),
        a_block,
        Block::Eq { plain: format!("det A = {}", cx.n(c.det)), latex: format!("\\det A = {}", cx.t(c.det)) },
    ];
    let Some(x) = c.x.filter(|_| !matches!(cx.s.status, Status::Singular(_))) else {
        let why = match cx.s.status {
            Status::Singular(w) => w.explain().to_string(),
            _ => "A is singular".to_string(),
        };
        blocks.push(Block::Text(format!(
            "det A is zero (to working precision): Cramer's rule would divide by zero — {why}."
        )));
        blocks.push(Block::Verdict { hit: false, text: format!("MISS — singular system: {why}") });
        pages.push(Page { title: "Cramer's rule: det A".into(), blocks, emphasis: None });
        return;
    };
    pages.push(Page { title: "Cramer's rule: det A".into(), blocks, emphasis: None });
    for j in 0..3 {
        let cols: Vec<String> = (0..3)
            .map(|k| if k == j { "b".to_string() } else { ["a − b", "a − c", "d"][k].to_string() })
            .collect();
        pages.push(Page {
            title: format!("Cramer's rule: {}", VARS[j]),
            blocks: vec![
                Block::Text(format!("A_{} is A with column {} replaced by b:", VARS[j], j + 1)),
                Block::Matrix {
                    cols,
                    rows: vec![],
                    cells: c.matrices[j].iter().map(|r| r.to_vec()).collect(),
                    marks: (0..3)
                        .map(|_| (0..3).map(|k| if k == j { Mark::Changed } else { Mark::None }).collect())
                        .collect(),
                    augmented: false,
                },
                Block::Eq {
                    plain: format!(
                        "{} = det(A_{}) / det(A) = {} / {} = {}",
                        VARS[j],
                        VARS[j],
                        cx.n(c.dets[j]),
                        text::num_factor(c.det, cx.f),
                        cx.n(x[j])
                    ),
                    latex: format!(
                        "{} = \\frac{{\\det A_{}}}{{\\det A}} = \\frac{{{}}}{{{}}} = {}",
                        VARS_TEX[j],
                        VARS_TEX[j],
                        cx.t(c.dets[j]),
                        cx.t(c.det),
                        cx.t(x[j])
                    ),
                },
            ],
            emphasis: Some([Emphasis::EdgeAB, Emphasis::EdgeAC, Emphasis::Ray][j]),
        });
    }
}

fn conditions_page(cx: &Ctx) -> Option<Page> {
    let (Some(x), Some(c)) = (cx.s.x, cx.s.conditions) else { return None };
    let rules = cx.rules;
    let xq = cx.ex.and_then(|e| e.solve.x);
    let sum_q = xq.and_then(|x| x[0].checked_add(x[1]));
    let alpha_q = sum_q.and_then(|s| Q::ONE.checked_sub(s));
    let v = |j: usize| Num::new(x[j], xq.map(|q| q[j]));
    let sum = Num::new(x[0] + x[1], sum_q);
    let alpha = Num::new(1.0 - x[0] - x[1], alpha_q);
    let tol_note = |cond: &crate::geom::system::Condition, bound: f64, lower: bool| {
        if cond.holds_by_tolerance(bound, lower) {
            format!(
                " (on the wrong side by less than its rounding tolerance {}: counted as on the edge)",
                text::sci(cond.tolerance)
            )
        } else {
            String::new()
        }
    };
    let unplaceable = format!(
        "unplaceable: β and γ are known only to within {} (more than {} of the triangle): {}",
        text::sci(c.placement_error()),
        crate::geom::system::PLACEABLE_BOUND,
        Failure::Unplaceable.meaning()
    );
    let mut blocks = vec![
        Block::Eq {
            plain: format!(
                "β = {};  γ = {};  t = {};  α = 1 − β − γ = {}",
                cx.n(v(0)),
                cx.n(v(1)),
                cx.n(v(2)),
                cx.n(alpha)
            ),
            latex: format!(
                "\\beta = {},\\quad \\gamma = {},\\quad t = {},\\quad \\alpha = 1 - \\beta - \\gamma = {}",
                cx.t(v(0)),
                cx.t(v(1)),
                cx.t(v(2)),
                cx.t(alpha)
            ),
        },
        Block::Check {
            label: "β ≥ 0".into(),
            value: v(0),
            holds: c.beta.holds,
            meaning: if c.beta.holds {
                format!("not outside edge ca{}", tol_note(&c.beta, 0.0, true))
            } else if c.unplaceable() {
                unplaceable.clone()
            } else {
                format!("{}: {}", Failure::Beta.inequality(), Failure::Beta.meaning())
            },
        },
        Block::Check {
            label: "γ ≥ 0".into(),
            value: v(1),
            holds: c.gamma.holds,
            meaning: if c.gamma.holds {
                format!("not outside edge ab{}", tol_note(&c.gamma, 0.0, true))
            } else if c.unplaceable() {
                unplaceable.clone()
            } else {
                format!("{}: {}", Failure::Gamma.inequality(), Failure::Gamma.meaning())
            },
        },
        Block::Check {
            label: "β + γ ≤ 1".into(),
            value: sum,
            holds: c.sum.holds,
            meaning: if c.sum.holds {
                format!("not outside edge bc{}", tol_note(&c.sum, 1.0, false))
            } else if c.unplaceable() {
                unplaceable.clone()
            } else {
                format!("{}: {}", Failure::Sum.inequality(), Failure::Sum.meaning())
            },
        },
        Block::Check {
            label: "t ≥ 0".into(),
            value: v(2),
            holds: c.t.holds,
            meaning: match (c.t.holds, rules.assignment) {
                (true, _) => format!("the point is not behind the ray's origin{}", tol_note(&c.t, 0.0, true)),
                (false, false) => "t < 0: the triangle is behind the ray's origin".into(),
                (false, true) => "t < 0: behind the origin — ignored under assignment rules".into(),
            },
        },
    ];
    let hit = c.hit(rules.assignment);
    let text = match c.first_failure(rules.assignment) {
        None if rules.assignment && !c.t.holds => {
            "HIT under assignment rules — but t < 0: a real ray would miss, the triangle is behind its origin"
                .to_string()
        }
        None => format!(
            "HIT at {} (r + t·d; a + β(b−a) + γ(c−a) = {})",
            text::dvec3(cx.ray.at(x[2]), cx.f.decimals),
            text::dvec3(cx.tri.point(x[0], x[1]), cx.f.decimals)
        ),
        Some(f) => format!("MISS — {}: {}", f.inequality(), f.meaning()),
    };
    if let Some(f) = c.first_failure(rules.assignment)
        && f != Failure::T
        && !c.t.holds
        && !rules.assignment
    {
        blocks.push(Block::Text("(t < 0 as well: the plane is behind the origin.)".into()));
    }
    if !rules.assignment && c.inside() && !c.t.holds {
        blocks.push(Block::Text("Under the assignment's rules (β ≥ 0, γ ≥ 0, β + γ ≤ 1 only) this would count as a hit: t ≥ 0 is what makes it a ray.".into()));
    }
    if rules.assignment && c.inside() && !c.t.holds {
        blocks.push(Block::Text("Assignment rules are on: t < 0 is accepted here, although the triangle is behind the ray's origin; the standard rules require t ≥ 0.".into()));
    }
    blocks.push(Block::Verdict { hit, text });
    Some(Page { title: "The four conditions and the verdict".into(), blocks, emphasis: None })
}

/// The same hit in other libraries' conventions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conventions {
    /// Möller–Trumbore's determinant e1·(d × e2) with e1 = b − a, e2 = c − a (it is −det A).
    pub mt_det: f64,
    /// Möller–Trumbore's (t, u, v); u = β, v = γ.
    pub mt: (f64, f64, f64),
    /// Embree's and Open3D's (u, v) for vertices (v0, v1, v2) = (a, b, c): (β, γ).
    pub embree_uv: (f64, f64),
}

/// Möller–Trumbore on `tri` and `ray`, and the Embree/Open3D (u, v) of the solution.
/// `None` when the system is singular or Möller–Trumbore's determinant is zero.
pub fn conventions(tri: &Triangle, ray: &Ray, s: &Solution) -> Option<Conventions> {
    let x = s.x?;
    let e1 = tri.b - tri.a;
    let e2 = tri.c - tri.a;
    let p = ray.dir.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let sv = ray.origin - tri.a;
    let q = sv.cross(e1);
    let (u, v, t) = (sv.dot(p) * inv, ray.dir.dot(q) * inv, e2.dot(q) * inv);
    Some(Conventions { mt_det: det, mt: (t, u, v), embree_uv: (x[0], x[1]) })
}

fn translator_page(cx: &Ctx) -> Option<Page> {
    let x = cx.s.x?;
    let c = conventions(cx.tri, cx.ray, cx.s)?;
    let n = |v: f64| text::decimal(v, cx.f.decimals);
    let (t, u, v) = c.mt;
    Some(Page {
        title: "The same hit in other conventions".into(),
        blocks: vec![
            Block::Text(format!(
                "This system: β = {}, γ = {}, t = {} (t in units of d).",
                n(x[0]),
                n(x[1]),
                n(x[2])
            )),
            Block::Text(format!(
                "Möller–Trumbore: e1 = b − a, e2 = c − a, P = d × e2, Q = (r − a) × e1, det = e1·P = {}; u = (r − a)·P / det = {}, v = d·Q / det = {}, t = e2·Q / det = {}.",
                n(c.mt_det),
                n(u),
                n(v),
                n(t)
            )),
            Block::Eq {
                plain: "(t, u, v)_MT = (t, β, γ):   u = β,  v = γ".into(),
                latex: "(t, u, v)_{\\mathrm{MT}} = (t, \\beta, \\gamma)".into(),
            },
            Block::Text(format!(
                "Its det = e1·(d × e2) = −det[e1 | e2 | d] = −det A = {}, since det A = det[a−b | a−c | d] = det[e1 | e2 | d].",
                n(-cx.s.det)
            )),
            Block::Text(format!(
                "Embree and Open3D report (u, v) = (β, γ) = ({}, {}) for vertices (v0, v1, v2) = (a, b, c); the hit is (1 − u − v)·v0 + u·v1 + v·v2, and Embree's t is in units of the direction as given, like ours.",
                n(c.embree_uv.0),
                n(c.embree_uv.1)
            )),
            Block::Text(format!(
                "Barycentric weights of (a, b, c): (α, β, γ) = ({}, {}, {}), α = 1 − β − γ.",
                n(1.0 - x[0] - x[1]),
                n(x[0]),
                n(x[1])
            )),
        ],
        emphasis: None,
    })
}
