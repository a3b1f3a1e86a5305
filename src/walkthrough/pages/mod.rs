//! The pages themselves, each builder reading one [`Ctx`]: [`setup`] (the equation, the
//! scalar equations, A column by column, b), [`elimination`] (each step, back substitution,
//! why a singular system stops, the grazing warning) or [`cramer`], and [`verdict`] (the four
//! conditions, the same hit in other conventions). Here: the exact replay and the shared
//! pieces.

mod cramer;
mod elimination;
mod pivoting;
mod quiz;
mod setup;
pub mod signs;
mod ulps;
mod verdict;

use glam::DVec3;

use super::exact::{self, ExactSolve, Q};
use super::quiz::{Question, QuizMode};
use super::text::{self, NumFmt};
use super::{Block, Mark, Num, Page};
use crate::geom::Rules;
use crate::geom::{Ray, Solution, Status, System, Triangle};
use cramer::cramer_pages;
pub use cramer::{Cramer, cramer};
use elimination::{elimination_pages, grazing_page};
use setup::{column_pages, equation_page, rhs_page, scalar_page};
pub use verdict::{Conventions, conventions};
use verdict::{conditions_page, translator_page};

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
    let q3 = |v: DVec3| Some([Q::from_typed(v.x)?, Q::from_typed(v.y)?, Q::from_typed(v.z)?]);
    let not_exact = || "the inputs are not all small exact numbers".to_string();
    let too_large = || "the fractions grow too large to show".to_string();
    let mut inputs = [[Q::ZERO; 3]; 5];
    for ((slot, v), name) in inputs.iter_mut().zip([tri.a, tri.b, tri.c, ray.origin, ray.dir]).zip(INPUTS) {
        *slot = q3(v).ok_or_else(|| f32_rounding(v, name).unwrap_or_else(not_exact))?;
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

/// β, γ and t of the exact replay, when there is one.
pub(super) fn exact_x(tri: &Triangle, ray: &Ray, s: &Solution) -> Option<[Q; 3]> {
    exact_for(tri, ray, s).ok().and_then(|e| e.solve.x)
}

const INPUTS: [&str; 5] = ["vertex a", "vertex b", "vertex c", "r", "d"];

/// When a component of `v` is not a short decimal only because it went through f32 (as a
/// glTF file stores vertices), says so: which value, what it was meant to be, what it is.
fn f32_rounding(v: DVec3, name: &str) -> Option<String> {
    v.to_array().into_iter().find_map(|x| {
        let narrow = x as f32;
        if Q::from_typed(x).is_some() || narrow as f64 != x {
            return None;
        }
        let meant: f64 = narrow.to_string().parse().ok()?;
        Q::from_f64(meant)?;
        Some(format!(
            "{name} has {meant}, stored as an f32 (as glTF stores vertices): in binary it is {}, not the decimal {meant}. A triangle typed with :tri a b c keeps its decimals exact",
            text::decimal(x, 17)
        ))
    })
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

    /// `= x`, or `≈ x` when x is shown rounded.
    fn is(&self, x: Num) -> String {
        format!("{} {}", text::equals(x, self.f), self.n(x))
    }

    /// [`Ctx::is`] in LaTeX (`= x` or `\approx x`).
    fn is_t(&self, x: Num) -> String {
        let eq = if text::equals(x, self.f) == "=" { "=" } else { "\\approx" };
        format!("{eq} {}", self.t(x))
    }

    fn vec(&self, v: [Num; 3]) -> String {
        text::vec3(v, self.f)
    }

    fn tex_col(&self, v: [Num; 3]) -> String {
        text::tex_col(v, self.f)
    }

    /// `[A | b]` before any step.
    fn initial(&self) -> ([[f64; 4]; 3], Option<[[Q; 4]; 3]>) {
        let m = self.sys().augmented();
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

/// The pages, and the questions of practice and of predict mode on them.
pub(super) struct Pages {
    pub pages: Vec<Page>,
    pub practice: Vec<Question>,
    pub predict: Vec<Question>,
}

pub(super) fn build_pages(
    tri: &Triangle,
    ray: &Ray,
    s: &Solution,
    rules: Rules,
    ex: Option<&Exact>,
    f: NumFmt,
    cramer: bool,
) -> Pages {
    let cx = Ctx { tri, ray, s, rules, ex, f };
    let (pages, first_step) = pages_of(&cx, cramer);
    Pages {
        practice: quiz::questions(&cx, &pages, first_step, QuizMode::Practice),
        predict: quiz::questions(&cx, &pages, first_step, QuizMode::Predict),
        pages,
    }
}

/// "Why partial pivoting": this system and a classic one without row exchanges.
pub(super) fn pivoting_page(s: &Solution, f: NumFmt) -> Page {
    pivoting::page(s, f)
}

/// The pages, and where the elimination's steps start (`None` for Cramer's rule).
fn pages_of(cx: &Ctx, cramer: bool) -> (Vec<Page>, Option<usize>) {
    let s = cx.s;
    let mut pages = vec![equation_page(cx), scalar_page(cx)];
    column_pages(cx, &mut pages);
    pages.push(rhs_page(cx));
    let first_step = (!cramer).then_some(pages.len());
    if cramer {
        cramer_pages(cx, &mut pages);
    } else {
        elimination_pages(cx, &mut pages);
    }
    if let Status::Grazing { digits_lost } = s.status {
        pages.push(grazing_page(cx, digits_lost));
    }
    if !cramer && let Some(p) = ulps::page(cx) {
        pages.push(p);
    }
    if matches!(s.status, Status::Singular(_)) {
        return (pages, first_step);
    }
    // Where the point is, then what that means for the four conditions.
    if let Some(p) = signs::sign_map_page(cx) {
        pages.push(p);
    }
    if let Some(p) = conditions_page(cx) {
        pages.push(p);
    }
    if cramer && let Some(p) = translator_page(cx) {
        pages.push(p);
    }
    (pages, first_step)
}
