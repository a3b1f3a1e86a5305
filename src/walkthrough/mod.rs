//! The walkthrough: from "the ray and the triangle" to "β, γ, t and the verdict", one
//! operation at a time, tied to the real hit. Steps are data ([`Page`]s of [`Block`]s), so
//! the TUI, the Markdown and the LaTeX exports all show the same thing.

pub mod exact;
pub mod export;
pub mod text;

use glam::DVec3;

use crate::geom::system::{Failure, StepOp, det3};
use crate::geom::{Ray, Solution, Status, Triangle};
use crate::render::Emphasis;
use crate::scene::Scene;
use crate::scene::bvh::Rules;
use exact::Q;

/// A number shown two ways: its f64 value and, when the inputs are small exact numbers, the
/// exact fraction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num {
    /// The computed value.
    pub f: f64,
    /// The exact value, when known.
    pub q: Option<Q>,
}

impl Num {
    fn new(f: f64, q: Option<Q>) -> Num {
        Num { f, q }
    }

    fn approx(f: f64) -> Num {
        Num { f, q: None }
    }
}

/// How a matrix entry is marked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    /// Nothing special.
    None,
    /// Changed by this step.
    Changed,
    /// The pivot.
    Pivot,
    /// Not filled in yet.
    Pending,
}

/// One piece of a page.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A sentence.
    Text(String),
    /// An equation: plain (Unicode) and LaTeX forms.
    Eq { plain: String, latex: String },
    /// A matrix with optional column labels and row labels, entries marked.
    Matrix {
        /// Column labels (e.g. a−b, a−c, d | b).
        cols: Vec<String>,
        /// Row labels (R1, R2, R3 by origin).
        rows: Vec<String>,
        /// Entries.
        cells: Vec<Vec<Num>>,
        /// Marks per entry.
        marks: Vec<Vec<Mark>>,
        /// Draw a bar before the last column (an augmented matrix).
        augmented: bool,
    },
    /// What now holds (an invariant of the elimination).
    Holds(String),
    /// One condition of the inside test.
    Check { label: String, value: Num, holds: bool, meaning: String },
    /// The verdict.
    Verdict { hit: bool, text: String },
}

/// One step of the walkthrough.
#[derive(Debug, Clone, PartialEq)]
pub struct Page {
    /// Short title.
    pub title: String,
    /// Content.
    pub blocks: Vec<Block>,
    /// What the viewport highlights.
    pub emphasis: Option<Emphasis>,
}

/// The walkthrough's state: the pages for the current ray and focus, and where the learner is.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Walkthrough {
    /// Current page.
    pub index: usize,
    /// Show exact fractions (when available).
    pub exact: bool,
    /// Show Cramer's rule instead of elimination.
    pub cramer: bool,
    /// Scroll offset within the page.
    pub scroll: usize,
    /// The pages.
    pub pages: Vec<Page>,
    /// Exact fractions are available for this system.
    pub exact_available: bool,
}

impl Walkthrough {
    /// An empty walkthrough; [`Walkthrough::rebuild`] fills it.
    pub fn new() -> Walkthrough {
        Walkthrough { exact: true, ..Walkthrough::default() }
    }

    /// Moves by `d` pages, staying in range.
    pub fn step_by(&mut self, d: i32) {
        let last = self.pages.len().saturating_sub(1) as i64;
        self.index = (self.index as i64 + d as i64).clamp(0, last) as usize;
        self.scroll = 0;
    }

    /// Jumps to the first or last page.
    pub fn jump(&mut self, end: bool) {
        self.index = if end { self.pages.len().saturating_sub(1) } else { 0 };
        self.scroll = 0;
    }

    /// The current page.
    pub fn page(&self) -> Option<&Page> {
        self.pages.get(self.index)
    }

    /// What the viewport should highlight now.
    pub fn emphasis(&self) -> Option<Emphasis> {
        self.page().and_then(|p| p.emphasis)
    }

    /// Rebuilds the pages for the focus triangle and ray, keeping the position.
    pub fn rebuild(
        &mut self,
        scene: &Scene,
        focus: Option<usize>,
        solution: Option<&Solution>,
        ray: &Ray,
        rules: Rules,
    ) {
        self.pages = match (focus, solution) {
            (Some(f), Some(s)) => {
                let tri = scene.triangle(f);
                let ex = exact_for(&tri, ray, s);
                self.exact_available = ex.is_some();
                build_pages(&tri, ray, s, rules, if self.exact { ex.as_ref() } else { None }, self.cramer)
            }
            _ => {
                self.exact_available = false;
                vec![Page {
                    title: "No triangle".into(),
                    blocks: vec![Block::Text(
                        "The ray hits no triangle and none is focused: aim at the scene, or pick one with :tri N.".into(),
                    )],
                    emphasis: None,
                }]
            }
        };
        self.index = self.index.min(self.pages.len().saturating_sub(1));
    }
}

/// The exact replay, when every input is a small exact number and it takes the same steps.
fn exact_for(tri: &Triangle, ray: &Ray, s: &Solution) -> Option<Exact> {
    let inputs = [tri.a, tri.b, tri.c, ray.origin, ray.dir];
    let qs: Option<Vec<[Q; 3]>> =
        inputs.iter().map(|v| Some([Q::from_f64(v.x)?, Q::from_f64(v.y)?, Q::from_f64(v.z)?])).collect();
    let qs = qs?;
    let [a, b, c, r, d] = [qs[0], qs[1], qs[2], qs[3], qs[4]];
    let mut m = [[Q::ZERO; 3]; 3];
    let mut rhs = [Q::ZERO; 3];
    for i in 0..3 {
        m[i] = [a[i].checked_sub(b[i])?, a[i].checked_sub(c[i])?, d[i]];
        rhs[i] = a[i].checked_sub(r[i])?;
    }
    let solved = exact::solve_q(&m, &rhs)?;
    (solved.matrices.len() == s.steps.len()).then_some(Exact { a: m, b: rhs, solve: solved })
}

struct Exact {
    a: [[Q; 3]; 3],
    b: [Q; 3],
    solve: exact::ExactSolve,
}

const LABELS: [&str; 3] = ["R1", "R2", "R3"];
/// Column labels of A in matrices.
const COLS: [&str; 3] = ["a−b", "a−c", "d"];
const VARS: [&str; 3] = ["β", "γ", "t"];
const VARS_TEX: [&str; 3] = ["\\beta", "\\gamma", "t"];

fn fmt_vec(v: DVec3) -> String {
    text::vec3(v)
}

fn build_pages(
    tri: &Triangle,
    ray: &Ray,
    s: &Solution,
    rules: Rules,
    ex: Option<&Exact>,
    cramer: bool,
) -> Vec<Page> {
    let mut pages = Vec::new();
    let (a, b, c, r, d) = (tri.a, tri.b, tri.c, ray.origin, ray.dir);
    let sys = &s.system;
    let num = |i: usize, j: usize| Num::new(sys.a[i][j], ex.map(|e| e.a[i][j]));
    let rhs = |i: usize| Num::new(sys.b[i], ex.map(|e| e.b[i]));

    pages.push(Page {
        title: "Where the ray meets the triangle's plane".into(),
        blocks: vec![
            Block::Text("A point on the ray is r + t·d; a point of the triangle's plane is a + β(b − a) + γ(c − a). They meet where".into()),
            Block::Eq { plain: "r + t·d = a + β(b − a) + γ(c − a)".into(), latex: "\\mathbf r + t\\,\\mathbf d = \\mathbf a + \\beta(\\mathbf b - \\mathbf a) + \\gamma(\\mathbf c - \\mathbf a)".into() },
            Block::Text("With the numbers of this ray and triangle:".into()),
            Block::Eq {
                plain: format!("{} + t·{} = {} + β·{} + γ·{}", fmt_vec(r), fmt_vec(d), fmt_vec(a), fmt_vec(b - a), fmt_vec(c - a)),
                latex: format!(
                    "{} + t\\,{} = {} + \\beta\\,{} + \\gamma\\,{}",
                    text::tex_col(r),
                    text::tex_col(d),
                    text::tex_col(a),
                    text::tex_col(b - a),
                    text::tex_col(c - a)
                ),
            },
            Block::Text("Collect the unknowns on the left: β(a − b) + γ(a − c) + t·d = a − r.".into()),
            Block::Eq { plain: "β(a − b) + γ(a − c) + t·d = a − r".into(), latex: "\\beta(\\mathbf a - \\mathbf b) + \\gamma(\\mathbf a - \\mathbf c) + t\\,\\mathbf d = \\mathbf a - \\mathbf r".into() },
        ],
        emphasis: None,
    });

    let axes = ["x", "y", "z"];
    let mut eqs = vec![Block::Text("One equation per coordinate:".into())];
    for i in 0..3 {
        let show = |n: Num| text::num(n, ex.is_some());
        eqs.push(Block::Eq {
            plain: format!(
                "{}:  {}·β + {}·γ + {}·t = {}",
                axes[i],
                show(num(i, 0)),
                show(num(i, 1)),
                show(num(i, 2)),
                show(rhs(i))
            ),
            latex: format!(
                "{}\\beta + {}\\gamma + {}t = {}",
                text::tex_num(num(i, 0), ex.is_some()),
                text::tex_num(num(i, 1), ex.is_some()),
                text::tex_num(num(i, 2), ex.is_some()),
                text::tex_num(rhs(i), ex.is_some())
            ),
        });
    }
    eqs.push(Block::Text(
        "In matrix form A·x = b with x = [β, γ, t]: the coefficients of each unknown form a column of A."
            .into(),
    ));
    pages.push(Page { title: "Three scalar equations".into(), blocks: eqs, emphasis: None });

    let col_names = ["a − b", "a − c", "d"];
    let col_what = [
        "the edge from b to a: how the point moves as β grows",
        "the edge from c to a: how the point moves as γ grows",
        "the ray's direction, kept as given (never normalised), so t is in units of d",
    ];
    let emph = [Emphasis::EdgeAB, Emphasis::EdgeAC, Emphasis::Ray];
    for k in 0..3 {
        let cells = (0..3).map(|i| (0..3).map(|j| num(i, j)).collect()).collect();
        let marks = (0..3)
            .map(|_| {
                (0..3)
                    .map(|j| {
                        if j < k {
                            Mark::None
                        } else if j == k {
                            Mark::Changed
                        } else {
                            Mark::Pending
                        }
                    })
                    .collect()
            })
            .collect();
        let v = DVec3::new(sys.a[0][k], sys.a[1][k], sys.a[2][k]);
        pages.push(Page {
            title: format!("Column {} of A: {}", k + 1, col_names[k]),
            blocks: vec![
                Block::Text(format!("{} = {}: {}.", col_names[k], fmt_vec(v), col_what[k])),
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
    let bvec = DVec3::from_array(sys.b);
    pages.push(Page {
        title: "The right-hand side b = a − r".into(),
        blocks: vec![
            Block::Text(format!("b = a − r = {} − {} = {}.", fmt_vec(a), fmt_vec(r), fmt_vec(bvec))),
            Block::Text("The augmented matrix [A | b], rows labelled by the equation they came from:".into()),
            aug_block(&initial_aug(sys), [0, 1, 2], ex.map(|e| aug_q(&e.a, &e.b)), |_, _| Mark::None),
        ],
        emphasis: None,
    });

    if cramer {
        cramer_pages(&mut pages, s, ex);
    } else {
        elimination_pages(&mut pages, s, ex);
    }
    if let Status::Grazing { digits_lost } = s.status {
        pages.push(Page {
            title: "A grazing ray".into(),
            blocks: vec![
                Block::Text(format!(
                    "det A is tiny relative to its columns ({}): the ray nearly runs along the triangle's plane (or the triangle is a sliver).",
                    text::sci(s.det_relative)
                )),
                Block::Text(format!(
                    "The condition number is about {}: roughly {:.0} of the 16 significant digits are lost, so read the last digits of β, γ and t with care.",
                    text::sci(s.condition),
                    digits_lost
                )),
            ],
            emphasis: Some(Emphasis::Ray),
        });
    }
    if matches!(s.status, Status::Singular(_)) {
        return pages;
    }
    conditions_page(&mut pages, tri, ray, s, rules, ex);
    if cramer {
        translator_page(&mut pages, tri, ray, s);
    }
    pages
}

fn initial_aug(sys: &crate::geom::System) -> [[f64; 4]; 3] {
    let mut m = [[0.0; 4]; 3];
    for i in 0..3 {
        m[i][..3].copy_from_slice(&sys.a[i]);
        m[i][3] = sys.b[i];
    }
    m
}

fn aug_q(a: &[[Q; 3]; 3], b: &[Q; 3]) -> [[Q; 4]; 3] {
    let mut m = [[Q::ZERO; 4]; 3];
    for i in 0..3 {
        m[i][..3].copy_from_slice(&a[i]);
        m[i][3] = b[i];
    }
    m
}

fn aug_block(
    m: &[[f64; 4]; 3],
    labels: [usize; 3],
    q: Option<[[Q; 4]; 3]>,
    mark: impl Fn(usize, usize) -> Mark,
) -> Block {
    Block::Matrix {
        cols: COLS.iter().chain(&["b"]).map(|s| s.to_string()).collect(),
        rows: labels.iter().map(|l| LABELS[*l].to_string()).collect(),
        cells: (0..3).map(|i| (0..4).map(|j| Num::new(m[i][j], q.map(|q| q[i][j]))).collect()).collect(),
        marks: (0..3).map(|i| (0..4).map(|j| mark(i, j)).collect()).collect(),
        augmented: true,
    }
}

fn elimination_pages(pages: &mut Vec<Page>, s: &Solution, ex: Option<&Exact>) {
    let mut mult_k = 0;
    let steps = &s.steps;
    for (k, st) in steps.iter().enumerate() {
        let q = ex.map(|e| e.solve.matrices[k]);
        let lab = |pos: usize| LABELS[st.labels[pos]];
        let (title, mut blocks, emphasis) = match st.op {
            StepOp::Pivot { col, row, value, .. } => {
                let cands: Vec<String> = (col..3)
                    .map(|i| {
                        format!(
                            "|{}| in {}",
                            text::num(Num::new(st.matrix[i][col], q.map(|q| q[i][col])), ex.is_some()),
                            lab(i)
                        )
                    })
                    .collect();
                (
                    format!("Column {}: choose the pivot", col + 1),
                    vec![
                        Block::Text(format!(
                            "Partial pivoting takes the entry of largest magnitude at or below the diagonal of column {}: {}.",
                            col + 1,
                            cands.join(", ")
                        )),
                        Block::Text(format!(
                            "The pivot is {} in {} — a large pivot keeps the multipliers ≤ 1 and the rounding errors small.",
                            text::num(Num::new(value, q.map(|q| q[row][col])), ex.is_some()),
                            lab(row)
                        )),
                        aug_block(&st.matrix, st.labels, q, |i, j| {
                            if i == row && j == col { Mark::Pivot } else { Mark::None }
                        }),
                    ],
                    None,
                )
            }
            StepOp::Swap { col, i, j } => (
                format!("Swap rows {} and {}", i + 1, j + 1),
                vec![
                    Block::Text(format!(
                        "Bring the pivot up to the diagonal: {} and {} exchange places (the labels travel with the rows).",
                        lab(i),
                        lab(j)
                    )),
                    aug_block(&st.matrix, st.labels, q, |r, c| {
                        if (r == i || r == j) && c >= col { Mark::Changed } else { Mark::None }
                    }),
                    Block::Holds(format!("the pivot of column {} is on the diagonal", col + 1)),
                ],
                None,
            ),
            StepOp::Eliminate { col, target, pivot_row, multiplier } => {
                let m = Num::new(multiplier, ex.map(|e| e.solve.multipliers[mult_k]));
                mult_k += 1;
                let last_in_col = !steps[k + 1..]
                    .iter()
                    .any(|n| matches!(n.op, StepOp::Eliminate { col: c, .. } if c == col));
                let mut b = vec![
                    Block::Eq {
                        plain: format!(
                            "{t} ← {t} − ({})·{p}",
                            text::num(m, ex.is_some()),
                            t = lab(target),
                            p = lab(pivot_row)
                        ),
                        latex: format!(
                            "R_{} \\leftarrow R_{} - \\left({}\\right) R_{}",
                            st.labels[target] + 1,
                            st.labels[target] + 1,
                            text::tex_num(m, ex.is_some()),
                            st.labels[pivot_row] + 1
                        ),
                    },
                    Block::Text(format!(
                        "The multiplier is the entry to clear divided by the pivot, so column {} of {} becomes 0.",
                        col + 1,
                        lab(target)
                    )),
                    aug_block(&st.matrix, st.labels, q, |r, c| {
                        if r == target && c >= col { Mark::Changed } else { Mark::None }
                    }),
                ];
                if last_in_col {
                    b.push(Block::Holds(if col == 1 {
                        "A is upper triangular: every entry below the diagonal is 0".to_string()
                    } else {
                        format!("column {} is cleared below the pivot", col + 1)
                    }));
                }
                (format!("Eliminate: clear column {} of {}", col + 1, lab(target)), b, None)
            }
            StepOp::BackSubstitute { var, row, numerator, pivot, value } => {
                let qv = ex.map(|e| e.solve.x[var]);
                let known: Vec<String> = (var + 1..3).rev().map(|j| VARS[j].to_string()).collect();
                let how = if known.is_empty() {
                    format!("The last row has one unknown: {} = b′ / pivot.", VARS[var])
                } else {
                    format!(
                        "Row {} has {} and the known {}: move the known terms to the right.",
                        row + 1,
                        VARS[var],
                        known.join(", ")
                    )
                };
                (
                    format!("Back substitution: {}", VARS[var]),
                    vec![
                        Block::Text(how),
                        Block::Eq {
                            plain: format!(
                                "{} = {} / {} = {}",
                                VARS[var],
                                text::num(Num::approx(numerator), false),
                                text::num(Num::approx(pivot), false),
                                text::num(Num::new(value, qv), ex.is_some())
                            ),
                            latex: format!(
                                "{} = \\frac{{{}}}{{{}}} = {}",
                                VARS_TEX[var],
                                text::tex_num(Num::approx(numerator), false),
                                text::tex_num(Num::approx(pivot), false),
                                text::tex_num(Num::new(value, qv), ex.is_some())
                            ),
                        },
                        aug_block(&st.matrix, st.labels, q, |_, _| Mark::None),
                    ],
                    None,
                )
            }
            StepOp::Stop { col, value, threshold } => {
                let why = match s.status {
                    Status::Singular(w) => w.explain().to_string(),
                    _ => "A is singular".to_string(),
                };
                (
                    "Stop: A is singular".to_string(),
                    vec![
                        Block::Text(format!(
                            "The best pivot of column {} is {} — zero, or tiny next to the column (|pivot| ≤ {}).",
                            col + 1,
                            text::sci(value),
                            text::sci(threshold)
                        )),
                        Block::Text(format!("Elimination cannot go on: {why}.")),
                        Block::Text(format!(
                            "det A = {} (relative to its columns: {}), the condition number is infinite; np.linalg.solve would raise \"Singular matrix\".",
                            text::sci(s.det),
                            text::sci(s.det_relative)
                        )),
                        aug_block(&st.matrix, st.labels, None, |i, j| {
                            if i >= col && j == col { Mark::Pivot } else { Mark::None }
                        }),
                        Block::Verdict {
                            hit: false,
                            text: "MISS — singular system: there is no single intersection point".into(),
                        },
                    ],
                    Some(Emphasis::Ray),
                )
            }
        };
        if blocks.is_empty() {
            blocks.push(Block::Text(String::new()));
        }
        pages.push(Page { title, blocks, emphasis });
    }
}

fn cramer_pages(pages: &mut Vec<Page>, s: &Solution, ex: Option<&Exact>) {
    let sys = &s.system;
    let det = det3(&sys.a);
    let det_q = ex.map(|e| e.solve.det);
    let mut blocks = vec![
        Block::Text(
            "Cramer's rule: x_j = det(A_j) / det(A), where A_j is A with column j replaced by b.".into(),
        ),
        Block::Eq {
            plain: format!("det A = {}", text::num(Num::new(det, det_q), ex.is_some())),
            latex: format!("\\det A = {}", text::tex_num(Num::new(det, det_q), ex.is_some())),
        },
    ];
    if det == 0.0 || matches!(s.status, Status::Singular(_)) {
        blocks.push(Block::Text(
            "det A is zero (to working precision): Cramer's rule divides by zero — A is singular.".into(),
        ));
        blocks.push(Block::Verdict { hit: false, text: "MISS — singular system".into() });
        pages.push(Page { title: "Cramer's rule: det A".into(), blocks, emphasis: None });
        return;
    }
    pages.push(Page { title: "Cramer's rule: det A".into(), blocks, emphasis: None });
    for j in 0..3 {
        let m = sys.replaced_column(j);
        let dj = det3(&m);
        let xq = ex.map(|e| e.solve.x[j]);
        let djq = match (xq, det_q) {
            (Some(x), Some(d)) => x.checked_mul(d),
            _ => None,
        };
        let cols: Vec<String> = (0..3)
            .map(|k| if k == j { "b".to_string() } else { ["a − b", "a − c", "d"][k].to_string() })
            .collect();
        pages.push(Page {
            title: format!("Cramer's rule: {}", VARS[j]),
            blocks: vec![
                Block::Matrix {
                    cols,
                    rows: vec![],
                    cells: (0..3).map(|r| (0..3).map(|c| Num::approx(m[r][c])).collect()).collect(),
                    marks: (0..3)
                        .map(|_| (0..3).map(|c| if c == j { Mark::Changed } else { Mark::None }).collect())
                        .collect(),
                    augmented: false,
                },
                Block::Eq {
                    plain: format!(
                        "{} = det(A_{}) / det(A) = {} / {} = {}",
                        VARS[j],
                        VARS[j],
                        text::num(Num::new(dj, djq), ex.is_some()),
                        text::num(Num::new(det, det_q), ex.is_some()),
                        text::num(Num::new(dj / det, xq), ex.is_some())
                    ),
                    latex: format!(
                        "{} = \\frac{{\\det A_{}}}{{\\det A}} = \\frac{{{}}}{{{}}} = {}",
                        VARS_TEX[j],
                        VARS_TEX[j],
                        text::tex_num(Num::new(dj, djq), ex.is_some()),
                        text::tex_num(Num::new(det, det_q), ex.is_some()),
                        text::tex_num(Num::new(dj / det, xq), ex.is_some())
                    ),
                },
            ],
            emphasis: Some([Emphasis::EdgeAB, Emphasis::EdgeAC, Emphasis::Ray][j]),
        });
    }
}

fn conditions_page(
    pages: &mut Vec<Page>,
    tri: &Triangle,
    ray: &Ray,
    s: &Solution,
    rules: Rules,
    ex: Option<&Exact>,
) {
    let (Some(x), Some(c)) = (s.x, s.conditions) else { return };
    let xq = ex.map(|e| e.solve.x);
    let sum_q = xq.and_then(|x| x[0].checked_add(x[1]));
    let alpha_q = sum_q.and_then(|s| Q::ONE.checked_sub(s));
    let e = ex.is_some();
    let mut blocks = vec![
        Block::Eq {
            plain: format!(
                "β = {}   γ = {}   t = {}   α = 1 − β − γ = {}",
                text::num(Num::new(x[0], xq.map(|q| q[0])), e),
                text::num(Num::new(x[1], xq.map(|q| q[1])), e),
                text::num(Num::new(x[2], xq.map(|q| q[2])), e),
                text::num(Num::new(1.0 - x[0] - x[1], alpha_q), e)
            ),
            latex: format!(
                "\\beta = {},\\quad \\gamma = {},\\quad t = {},\\quad \\alpha = 1 - \\beta - \\gamma = {}",
                text::tex_num(Num::new(x[0], xq.map(|q| q[0])), e),
                text::tex_num(Num::new(x[1], xq.map(|q| q[1])), e),
                text::tex_num(Num::new(x[2], xq.map(|q| q[2])), e),
                text::tex_num(Num::new(1.0 - x[0] - x[1], alpha_q), e)
            ),
        },
        Block::Check {
            label: "β ≥ 0".into(),
            value: Num::new(x[0], xq.map(|q| q[0])),
            holds: c.beta.holds,
            meaning: if c.beta.holds {
                "inside edge ca".into()
            } else {
                "β < 0: the ray passes outside edge ca".into()
            },
        },
        Block::Check {
            label: "γ ≥ 0".into(),
            value: Num::new(x[1], xq.map(|q| q[1])),
            holds: c.gamma.holds,
            meaning: if c.gamma.holds {
                "inside edge ab".into()
            } else {
                "γ < 0: the ray passes outside edge ab".into()
            },
        },
        Block::Check {
            label: "β + γ ≤ 1".into(),
            value: Num::new(x[0] + x[1], sum_q),
            holds: c.sum.holds,
            meaning: if c.sum.holds {
                "inside edge bc".into()
            } else {
                "β + γ > 1: the ray passes outside edge bc".into()
            },
        },
        Block::Check {
            label: "t ≥ 0".into(),
            value: Num::new(x[2], xq.map(|q| q[2])),
            holds: c.t.holds,
            meaning: match (c.t.holds, rules.assignment) {
                (true, _) => "the point is in front of the origin".into(),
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
        None => {
            let p = ray.at(x[2]);
            format!(
                "HIT at {} (r + t·d; a + β(b−a) + γ(c−a) = {})",
                text::vec3(p),
                text::vec3(tri.point(x[0], x[1]))
            )
        }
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
    blocks.push(Block::Verdict { hit, text });
    pages.push(Page { title: "The four conditions and the verdict".into(), blocks, emphasis: None });
}

fn translator_page(pages: &mut Vec<Page>, tri: &Triangle, ray: &Ray, s: &Solution) {
    let Some(x) = s.x else { return };
    let e1 = tri.b - tri.a;
    let e2 = tri.c - tri.a;
    let p = ray.dir.cross(e2);
    let det = e1.dot(p);
    let sv = ray.origin - tri.a;
    let (u, v, t) = if det != 0.0 {
        let inv = 1.0 / det;
        let q = sv.cross(e1);
        (sv.dot(p) * inv, ray.dir.dot(q) * inv, e2.dot(q) * inv)
    } else {
        (f64::NAN, f64::NAN, f64::NAN)
    };
    let n = |v: f64| text::num(Num::approx(v), false);
    pages.push(Page {
        title: "The same hit in other conventions".into(),
        blocks: vec![
            Block::Text(format!("This system: β = {}, γ = {}, t = {} (t in units of d).", n(x[0]), n(x[1]), n(x[2]))),
            Block::Text(format!(
                "Möller–Trumbore: e1 = b − a, e2 = c − a, P = d × e2, det = e1·P = {}; u = (r − a)·P / det = {}, v = d·Q / det = {}, t = e2·Q / det = {} with Q = (r − a) × e1.",
                n(det),
                n(u),
                n(v),
                n(t)
            )),
            Block::Text(format!(
                "So (t, u, v) = (t, β, γ): u is β and v is γ. Its det = e1·(d × e2) = −det A = {} (det A = det[a−b | a−c | d] = det[e1 | e2 | d]).",
                n(-s.det)
            )),
            Block::Text(format!(
                "Embree and Open3D report (u, v) = (β, γ) = ({}, {}) for vertices (v0, v1, v2) = (a, b, c); the hit is (1 − u − v)·v0 + u·v1 + v·v2.",
                n(x[0]),
                n(x[1])
            )),
            Block::Text(format!(
                "Barycentric weights of (a, b, c): (α, β, γ) = ({}, {}, {}), α = 1 − β − γ.",
                n(1.0 - x[0] - x[1]),
                n(x[0]),
                n(x[1])
            )),
        ],
        emphasis: None,
    });
}
