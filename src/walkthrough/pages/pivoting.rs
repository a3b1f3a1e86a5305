//! Why partial pivoting exists: the system on screen and a classic one, eliminated without
//! row exchanges ("naive") and with them, in f64 and in f32 (the precision of glTF's
//! vertices and of most GPU code), with each result's error.

use std::ops::{Div, Mul, Sub};

use glam::DVec3;

use crate::geom::system::{StepOp, System, condition_number};
use crate::geom::{Ray, Solution, Triangle};
use crate::walkthrough::text::{self, NumFmt};
use crate::walkthrough::{Block, Page};

/// The tiny entry of the classic example.
const EPS: f64 = 1e-7;

trait Real: Copy + PartialOrd + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> {
    const ZERO: Self;
    fn of(x: f64) -> Self;
    fn to(self) -> f64;
}

impl Real for f32 {
    const ZERO: f32 = 0.0;
    fn of(x: f64) -> f32 {
        x as f32
    }
    fn to(self) -> f64 {
        self as f64
    }
}

impl Real for f64 {
    const ZERO: f64 = 0.0;
    fn of(x: f64) -> f64 {
        x
    }
    fn to(self) -> f64 {
        self
    }
}

/// Gaussian elimination of `[A | b]` in `T`, with or without partial pivoting; `Err(col)`
/// when the pivot of column `col` is exactly zero.
fn eliminate<T: Real>(sys: &System, pivoting: bool) -> Result<[f64; 3], usize> {
    let mut m = sys.augmented().map(|row| row.map(T::of));
    let abs = |x: T| if x < T::ZERO { T::ZERO - x } else { x };
    for col in 0..3 {
        if pivoting {
            let mut p = col;
            for r in col + 1..3 {
                if abs(m[r][col]) > abs(m[p][col]) {
                    p = r;
                }
            }
            m.swap(p, col);
        }
        if m[col][col] == T::ZERO {
            return Err(col);
        }
        for r in col + 1..3 {
            let f = m[r][col] / m[col][col];
            for j in col..4 {
                m[r][j] = m[r][j] - f * m[col][j];
            }
        }
    }
    let mut x = [T::ZERO; 3];
    for i in (0..3).rev() {
        let mut s = m[i][3];
        for j in i + 1..3 {
            s = s - m[i][j] * x[j];
        }
        x[i] = s / m[i][i];
    }
    Ok(x.map(T::to))
}

/// The four runs of one system as equation lines, errors against the pivoted f64 run.
fn runs(sys: &System, f: NumFmt) -> Vec<Block> {
    let reference = eliminate::<f64>(sys, true).ok();
    let mut out = Vec::new();
    for (name, tex, run) in [
        ("with pivoting, f64", "pivoting, f64", eliminate::<f64>(sys, true)),
        ("naive, f64", "naive, f64", eliminate::<f64>(sys, false)),
        ("with pivoting, f32", "pivoting, f32", eliminate::<f32>(sys, true)),
        ("naive, f32", "naive, f32", eliminate::<f32>(sys, false)),
    ] {
        let (plain, latex) = match (run, reference) {
            (Ok(x), Some(r)) => {
                let err = (0..3).map(|i| (x[i] - r[i]).abs()).fold(0.0, f64::max);
                let err = if err == 0.0 { "0".to_string() } else { text::sci(err) };
                let shown = |v: f64| text::decimal(v, f.decimals.max(6));
                (
                    format!(
                        "{name}:  β = {}, γ = {}, t = {}   (off by {err})",
                        shown(x[0]),
                        shown(x[1]),
                        shown(x[2])
                    ),
                    format!(
                        "\\text{{{tex}:}}\\; \\beta = {}, \\gamma = {}, t = {} \\quad (\\text{{off by }} {err})",
                        shown(x[0]),
                        shown(x[1]),
                        shown(x[2])
                    ),
                )
            }
            (Err(col), _) => (
                format!("{name}:  the pivot of column {} is 0 — it divides by zero and stops", col + 1),
                format!("\\text{{{tex}: the pivot of column {} is 0: it divides by zero}}", col + 1),
            ),
            (Ok(_), None) => continue,
        };
        out.push(Block::Eq { plain, latex });
    }
    out
}

/// Whether pivoting changes anything for a solution: did its elimination swap rows?
fn swapped(s: &Solution) -> bool {
    s.steps.iter().any(|st| matches!(st.op, StepOp::Swap { .. }))
}

/// The classic example: an ordinary triangle whose system has a tiny first pivot.
pub(super) fn classic() -> (Triangle, Ray) {
    let tri = Triangle::new(DVec3::ZERO, DVec3::new(-EPS, -1.0, 0.0), DVec3::new(-1.0, -1.0, 0.0));
    // β = 1/4, γ = 1/2, t = 1: b = A·x = (ε/4 + 1/2, 3/4, −1), r = a − b.
    let ray = Ray { origin: DVec3::new(-(0.25 * EPS + 0.5), -0.75, 1.0), dir: DVec3::new(0.0, 0.0, -1.0) };
    (tri, ray)
}

pub(super) fn page(s: &Solution, f: NumFmt) -> Page {
    let mut blocks = vec![Block::Text(
        "Why partial pivoting? Naive elimination takes each pivot from the diagonal as it is, however small. Here is this system both ways, in f64 and in f32 (the precision of glTF's vertices and of most GPU code); each error is the largest difference from the pivoted f64 run:".into(),
    )];
    blocks.extend(runs(&s.system, f));
    if !swapped(s) {
        blocks.push(Block::Text(
            "This system needs no row exchange (each pivot is already the largest in its column), so both ways take the same steps. A classic example shows the difference:".into(),
        ));
    } else {
        blocks.push(Block::Text("And a classic example, where the difference is plain:".into()));
    }
    let (tri, ray) = classic();
    let sys = System::new(&tri, &ray);
    blocks.push(Block::Text(format!(
        "a = (0, 0, 0), b = (−ε, −1, 0), c = (−1, −1, 0) with ε = 10⁻⁷, r = (−1/2 − ε/4, −3/4, 1), d = (0, 0, −1): A's first column is (ε, 1, 0) and the exact solution is β = 1/4, γ = 1/2, t = 1. The triangle is an ordinary one and A is well conditioned (κ ≈ {}): nothing about the problem is delicate.",
        text::decimal(condition_number(&sys), 1)
    )));
    blocks.extend(runs(&sys, f));
    blocks.push(Block::Text(
        "Without pivoting the first multiplier is 1/ε = 10⁷: R2 ← R2 − 10⁷·R1 swamps R2's entries, about 1, with 10⁷ times R1's, and the digits that carry β are rounded away (f32 keeps about 7 significant digits, f64 about 16: f64 hides the damage, f32 shows it). Partial pivoting swaps R2 up first; then the multiplier is ε, every multiplier is at most 1 in size, and even f32 gets β right.".into(),
    ));
    Page { title: "Why partial pivoting".into(), blocks, emphasis: None }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn naive_f32_loses_beta_on_the_classic_example_and_pivoting_keeps_it() {
        let (tri, ray) = classic();
        let sys = System::new(&tri, &ray);
        let pivoted = eliminate::<f32>(&sys, true).unwrap();
        let naive = eliminate::<f32>(&sys, false).unwrap();
        let naive64 = eliminate::<f64>(&sys, false).unwrap();
        assert!((pivoted[0] - 0.25).abs() < 1e-6, "{pivoted:?}");
        assert!((naive[0] - 0.25).abs() > 0.1, "naive f32 should lose β: {naive:?}");
        assert!((naive64[0] - 0.25).abs() > 1e-12 && (naive64[0] - 0.25).abs() < 1e-6, "{naive64:?}");
        assert!(swapped(&crate::geom::system::solve_system(sys, true)));
        // The exact solution is what the pivoted f64 run finds.
        let x = eliminate::<f64>(&sys, true).unwrap();
        for (got, want) in x.iter().zip([0.25, 0.5, 1.0]) {
            assert!((got - want).abs() < 1e-15, "{x:?}");
        }
    }

    #[test]
    fn a_zero_leading_entry_stops_naive_elimination_only() {
        // A = [[0, 1, 0], [1, 0, 0], [0, 0, 1]]: one solution, but no pivot on the diagonal.
        let sys = System { a: [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], b: [2.0, 3.0, 4.0] };
        assert_eq!(eliminate::<f64>(&sys, false), Err(0));
        assert_eq!(eliminate::<f64>(&sys, true), Ok([3.0, 2.0, 4.0]));
        let blocks = runs(&sys, NumFmt::default());
        assert!(blocks[1].plain().contains("divides by zero"), "{:?}", blocks[1]);
    }
}
