//! The 3×3 system `A·x = b` with `A = [a−b | a−c | d]`, `b = a − r`, `x = [β, γ, t]`, solved by
//! Gaussian elimination with partial pivoting on `[A | b]` — the method behind LAPACK's `gesv`
//! and so `np.linalg.solve` — with every elementary operation recorded as data.
//!
//! Outcomes are values: a singular system (ray parallel to the plane, degenerate triangle) is
//! a [`Status`], never a NaN. Whether a system is singular is judged relative to the scale of
//! each column, so the verdict does not change when the scene is scaled by 1e-20 or 1e20.

mod bounds;
mod conditions;

use super::{Ray, Triangle};
pub use bounds::condition_number;
use bounds::{
    classify_singular, condition_estimate, forward_error_bound, inverse_scaled, placeable_without_bounds,
    relative_det_scaled,
};
pub use conditions::{Condition, Conditions, Failure};

/// Unit roundoff of f64.
const EPS: f64 = f64::EPSILON / 2.0;

/// A pivot whose magnitude is below this fraction of its column's norm counts as zero.
///
/// After elimination, `|pivot_k| / ‖column_k‖` is (up to the bounded growth of partial
/// pivoting) the sine of the angle between column k and the span of the previous columns, so
/// this is "parallel or degenerate to within a few hundred roundoffs".
const SINGULAR_PIVOT: f64 = 256.0 * EPS;

/// Below this relative determinant the system is solvable but ill-conditioned ("grazing").
const GRAZING_DET: f64 = 1e-6;

/// Factor of the componentwise forward error bound used as tolerance in the inside test.
const TOLERANCE_FACTOR: f64 = 32.0 * EPS;

/// The largest rounding error bound on β or γ with which the system can still place the
/// point on the triangle: a thousandth of the triangle. Beyond it (a ray from 1e21 away,
/// whose a − r has lost every digit that would place the point) the computed β and γ mean
/// nothing — the benefit of the doubt called a point 44 triangle-widths away a hit — so the
/// inside test fails as "unplaceable".
pub const PLACEABLE_BOUND: f64 = 1e-3;

/// The system of one ray against one triangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct System {
    /// A, row-major: `a[i][j]` is row i, column j (columns are a−b, a−c, d).
    pub a: [[f64; 3]; 3],
    /// The right-hand side a − r.
    pub b: [f64; 3],
}

impl System {
    /// Builds `A = [a−b | a−c | d]` and `b = a − r` exactly as the assignment does.
    pub fn new(tri: &Triangle, ray: &Ray) -> System {
        let c0 = tri.a - tri.b;
        let c1 = tri.a - tri.c;
        let c2 = ray.dir;
        let rhs = tri.a - ray.origin;
        System { a: [[c0.x, c1.x, c2.x], [c0.y, c1.y, c2.y], [c0.z, c1.z, c2.z]], b: [rhs.x, rhs.y, rhs.z] }
    }

    /// The augmented matrix `[A | b]`, rows as the equations.
    pub fn augmented(&self) -> [[f64; 4]; 3] {
        let mut m = [[0.0; 4]; 3];
        for (i, row) in m.iter_mut().enumerate() {
            row[..3].copy_from_slice(&self.a[i]);
            row[3] = self.b[i];
        }
        m
    }

    /// Column j of A.
    pub fn column(&self, j: usize) -> [f64; 3] {
        [self.a[0][j], self.a[1][j], self.a[2][j]]
    }

    /// A·x.
    pub fn apply(&self, x: &[f64; 3]) -> [f64; 3] {
        let mut out = [0.0; 3];
        for (o, row) in out.iter_mut().zip(&self.a) {
            *o = row[0] * x[0] + row[1] * x[1] + row[2] * x[2];
        }
        out
    }

    /// det A by cofactor expansion along the first row (used as an independent check).
    pub fn det_cofactor(&self) -> f64 {
        det3(&self.a)
    }

    /// The solution by Cramer's rule: `x_j = det(A_j) / det(A)` where `A_j` is A with column
    /// j replaced by b. `None` when det A is exactly zero.
    pub fn solve_cramer(&self) -> Option<[f64; 3]> {
        let det = det3(&self.a);
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let mut x = [0.0; 3];
        for (j, xj) in x.iter_mut().enumerate() {
            *xj = det3(&self.replaced_column(j)) / det;
        }
        Some(x)
    }

    /// A with column j replaced by b (the matrices of Cramer's rule).
    pub fn replaced_column(&self, j: usize) -> [[f64; 3]; 3] {
        let mut m = self.a;
        for (row, bi) in m.iter_mut().zip(&self.b) {
            row[j] = *bi;
        }
        m
    }
}

/// Determinant of a 3×3 matrix by cofactor expansion along the first row.
pub fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// Euclidean norm without overflow or underflow for any finite vector.
pub fn norm3(v: [f64; 3]) -> f64 {
    let m = v[0].abs().max(v[1].abs()).max(v[2].abs());
    if m == 0.0 || !m.is_finite() {
        return m;
    }
    let (x, y, z) = (v[0] / m, v[1] / m, v[2] / m);
    m * (x * x + y * y + z * z).sqrt()
}

/// One elementary operation of the elimination, in the order performed.
///
/// Rows are named two ways: `row`/`target`/`pivot_row` are *positions* (0..3, top to bottom,
/// as the matrix is printed after the step) and `label` is the original equation the row
/// came from (0 = R1 = the x equation, 1 = R2 = y, 2 = R3 = z); labels travel with swaps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOp {
    /// The pivot of column `col` is the entry of largest magnitude at positions `col..3`.
    Pivot { col: usize, row: usize, label: usize, value: f64 },
    /// Rows at positions `i` and `j` exchange places (to bring the pivot up).
    Swap { col: usize, i: usize, j: usize },
    /// `R_target ← R_target − multiplier · R_pivot_row`, which zeroes entry `(target, col)`.
    Eliminate { col: usize, target: usize, pivot_row: usize, multiplier: f64 },
    /// `x_var = (b'_row − Σ_{j>var} U_row,j · x_j) / U_row,var`.
    BackSubstitute { var: usize, row: usize, numerator: f64, pivot: f64, value: f64 },
    /// Elimination stopped: the best pivot of column `col` is zero or tiny relative to the
    /// column (`|value| ≤ threshold`), so A is singular to working precision.
    Stop { col: usize, value: f64, threshold: f64 },
}

/// A recorded step: the operation and the augmented matrix `[A | b]` right after it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// What was done.
    pub op: StepOp,
    /// `[A | b]` after the operation, rows by position.
    pub matrix: [[f64; 4]; 3],
    /// The original equation label (0..3) of the row at each position after the operation.
    pub labels: [usize; 3],
}

/// The verdict on A's solvability.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Status {
    /// Well conditioned.
    Regular,
    /// Solvable but ill-conditioned: the ray grazes the triangle's plane (or the triangle is
    /// a sliver). About `digits_lost` of the 16 significant digits are not trustworthy.
    Grazing { digits_lost: f64 },
    /// det A is zero to working precision.
    Singular(Singularity),
}

/// Why A is singular.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Singularity {
    /// a, b and c are collinear or repeated: the columns a−b and a−c are dependent.
    DegenerateTriangle,
    /// d lies in the triangle's plane direction, and r is off the plane: no intersection.
    ParallelRay,
    /// d lies in the plane direction and r lies in the plane too: the ray runs inside the
    /// triangle's plane (infinitely many or no solutions, never a single hit point).
    RayInPlane,
}

impl Singularity {
    /// A one-line explanation for the panel.
    pub fn explain(self) -> &'static str {
        match self {
            Singularity::DegenerateTriangle => {
                "the triangle is degenerate (its vertices lie on one line, or coincide): a−b and a−c are parallel or zero"
            }
            Singularity::ParallelRay => {
                "the ray is parallel to the triangle's plane (to working precision): d is, within rounding, a combination of a−b and a−c"
            }
            Singularity::RayInPlane => {
                "the ray lies in the triangle's plane, to within 1e-9 of its distance |a − r| (to working precision): no single intersection point exists"
            }
        }
    }
}

/// Everything known about one ray against one triangle.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The system as built.
    pub system: System,
    /// The elimination, step by step (empty when solved without recording).
    pub steps: Vec<Step>,
    /// det A, as the signed product of the pivots (what LAPACK's LU gives).
    pub det: f64,
    /// `|det A| / (‖a−b‖·‖a−c‖·‖d‖)` ∈ [0, 1]: 1 when the columns are orthogonal, 0 when
    /// singular (Hadamard's bound makes this scale-free).
    pub det_relative: f64,
    /// Regular, grazing or singular.
    pub status: Status,
    /// x = [β, γ, t]; `None` when singular.
    pub x: Option<[f64; 3]>,
    /// The inside test; `None` when singular.
    pub conditions: Option<Conditions>,
    /// ‖A·x − b‖₂; `None` when singular.
    pub residual: Option<f64>,
    /// Estimated condition number of A with its columns scaled to unit length (κ∞); infinite
    /// when singular.
    pub condition: f64,
}

impl Solution {
    /// β, γ, t as a tuple, when solvable.
    pub fn beta_gamma_t(&self) -> Option<(f64, f64, f64)> {
        self.x.map(|x| (x[0], x[1], x[2]))
    }

    /// Hit under the given rules; false when singular.
    pub fn hit(&self, assignment_rules: bool) -> bool {
        self.conditions.is_some_and(|c| c.hit(assignment_rules))
    }
}

/// A sink for elimination steps, so that the recorded and the fast solve run the very same
/// arithmetic (and so always reach the same verdict).
trait Recorder {
    fn record(&mut self, op: StepOp, m: &[[f64; 4]; 3], labels: &[usize; 3]);
}

impl Recorder for Vec<Step> {
    fn record(&mut self, op: StepOp, m: &[[f64; 4]; 3], labels: &[usize; 3]) {
        self.push(Step { op, matrix: *m, labels: *labels });
    }
}

struct Discard;

impl Recorder for Discard {
    #[inline(always)]
    fn record(&mut self, _: StepOp, _: &[[f64; 4]; 3], _: &[usize; 3]) {}
}

/// The result of the elimination proper.
struct Elimination {
    det: f64,
    x: Option<[f64; 3]>,
    /// True when a pivot was tiny relative to its column.
    tiny_pivot: bool,
}

fn eliminate<R: Recorder>(sys: &System, col_norms: &[f64; 3], rec: &mut R) -> Elimination {
    let mut m = sys.augmented();
    let mut labels = [0, 1, 2];
    let mut det = 1.0;
    for col in 0..3 {
        // Partial pivoting: the largest |entry| at or below the diagonal; ties go to the
        // upper row, as LAPACK's idamax does.
        let mut p = col;
        for r in col + 1..3 {
            if m[r][col].abs() > m[p][col].abs() {
                p = r;
            }
        }
        let pivot = m[p][col];
        let threshold = SINGULAR_PIVOT * col_norms[col];
        rec.record(StepOp::Pivot { col, row: p, label: labels[p], value: pivot }, &m, &labels);
        if pivot.abs() <= threshold || !pivot.is_finite() {
            rec.record(StepOp::Stop { col, value: pivot, threshold }, &m, &labels);
            return Elimination { det: det * pivot, x: None, tiny_pivot: true };
        }
        if p != col {
            m.swap(p, col);
            labels.swap(p, col);
            det = -det;
            rec.record(StepOp::Swap { col, i: col, j: p }, &m, &labels);
        }
        det *= pivot;
        for r in col + 1..3 {
            let multiplier = m[r][col] / pivot;
            // An entry that is already zero needs no operation (LAPACK skips it too).
            if multiplier == 0.0 {
                continue;
            }
            m[r][col] = 0.0;
            for k in col + 1..4 {
                m[r][k] -= multiplier * m[col][k];
            }
            rec.record(StepOp::Eliminate { col, target: r, pivot_row: col, multiplier }, &m, &labels);
        }
    }
    let mut x = [0.0; 3];
    for var in (0..3).rev() {
        let mut numerator = m[var][3];
        for j in var + 1..3 {
            numerator -= m[var][j] * x[j];
        }
        let pivot = m[var][var];
        x[var] = numerator / pivot;
        rec.record(StepOp::BackSubstitute { var, row: var, numerator, pivot, value: x[var] }, &m, &labels);
    }
    Elimination { det, x: Some(x), tiny_pivot: false }
}

/// Solves the system of `tri` and `ray`, recording every step.
pub fn solve(tri: &Triangle, ray: &Ray) -> Solution {
    solve_system(System::new(tri, ray), true)
}

/// Solves without recording the steps (the same arithmetic, for batch use).
pub fn solve_quiet(tri: &Triangle, ray: &Ray) -> Solution {
    solve_system(System::new(tri, ray), false)
}

/// Solves a given system; `record` keeps the elimination steps.
pub fn solve_system(sys: System, record: bool) -> Solution {
    let col_norms = [norm3(sys.column(0)), norm3(sys.column(1)), norm3(sys.column(2))];
    let mut steps = Vec::new();
    let elim = if record {
        eliminate(&sys, &col_norms, &mut steps)
    } else {
        eliminate(&sys, &col_norms, &mut Discard)
    };
    let scale = col_norms[0] * col_norms[1] * col_norms[2];
    let det_relative = if scale > 0.0 && scale.is_finite() {
        (elim.det.abs() / scale).min(1.0)
    } else {
        relative_det_scaled(&sys, &col_norms)
    };

    let x = match elim.x {
        Some(x) if !elim.tiny_pivot && x.iter().all(|v| v.is_finite()) => x,
        _ => {
            return Solution {
                system: sys,
                steps,
                det: elim.det,
                det_relative,
                status: Status::Singular(classify_singular(&sys, &col_norms)),
                x: None,
                conditions: None,
                residual: None,
                condition: f64::INFINITY,
            };
        }
    };

    let inv = inverse_scaled(&sys, &col_norms);
    let condition = condition_estimate(&sys, &col_norms, &inv);
    let status = if det_relative < GRAZING_DET {
        Status::Grazing { digits_lost: condition.log10().max(0.0) }
    } else {
        Status::Regular
    };
    let conditions = conditions_with(&sys, &x, &col_norms, &inv);
    let ax = sys.apply(&x);
    let residual = norm3([ax[0] - sys.b[0], ax[1] - sys.b[1], ax[2] - sys.b[2]]);
    Solution {
        system: sys,
        steps,
        det: elim.det,
        det_relative,
        status,
        x: Some(x),
        conditions: Some(conditions),
        residual: Some(residual),
        condition,
    }
}

/// The four conditions of a solved system, with their rounding tolerances.
fn conditions_with(sys: &System, x: &[f64; 3], col_norms: &[f64; 3], inv: &[[f64; 3]; 3]) -> Conditions {
    let tol = forward_error_bound(sys, x, col_norms, inv);
    let mut c = Conditions {
        beta: Condition::at_least(x[0], 0.0, tol[0]),
        gamma: Condition::at_least(x[1], 0.0, tol[1]),
        sum: Condition::at_most(x[0] + x[1], 1.0, tol[0] + tol[1]),
        t: Condition::at_least(x[2], 0.0, tol[2]),
    };
    if c.unplaceable() {
        c.beta.holds = false;
        c.gamma.holds = false;
        c.sum.holds = false;
    }
    c
}

/// The verdict of one ray against one triangle, without steps, status or residual — what
/// the BVH needs for every candidate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    /// x = [β, γ, t].
    pub x: [f64; 3],
    /// β ≥ 0, γ ≥ 0 and β + γ ≤ 1 hold (within their tolerances).
    pub inside: bool,
    /// t ≥ 0 holds (within its tolerance).
    pub t_holds: bool,
}

/// [`solve`]'s verdict, computed the same way (same elimination, same tolerances) but
/// cheaply: the error bounds, which only ever widen acceptance, are computed only when a
/// condition fails without them. `None` when the system is singular.
pub fn verdict(tri: &Triangle, ray: &Ray) -> Option<Verdict> {
    let sys = System::new(tri, ray);
    let col_norms = [norm3(sys.column(0)), norm3(sys.column(1)), norm3(sys.column(2))];
    let elim = eliminate(&sys, &col_norms, &mut Discard);
    let x = match elim.x {
        Some(x) if !elim.tiny_pivot && x.iter().all(|v| v.is_finite()) => x,
        _ => return None,
    };
    let inside = x[0] >= 0.0 && x[1] >= 0.0 && x[0] + x[1] <= 1.0;
    if inside && x[2] >= 0.0 && placeable_without_bounds(&sys, &x, elim.det, &col_norms) {
        return Some(Verdict { x, inside, t_holds: true });
    }
    let inv = inverse_scaled(&sys, &col_norms);
    let c = conditions_with(&sys, &x, &col_norms, &inv);
    Some(Verdict { x, inside: c.inside(), t_holds: c.t.holds })
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::*;

    fn assignment() -> (Triangle, Ray) {
        let tri =
            Triangle::new(DVec3::new(-2.0, -2.0, 1.0), DVec3::new(2.0, -2.0, 1.0), DVec3::new(0.0, 2.0, 1.0));
        let ray = Ray::new(DVec3::new(0.0, -3.0, 2.0), DVec3::new(4.0, 4.0, 1.0)).unwrap();
        (tri, ray)
    }

    #[test]
    fn assignment_numbers_match_the_spec() {
        let (tri, ray) = assignment();
        let s = solve(&tri, &ray);
        assert_eq!(s.system.a, [[-4.0, -2.0, 4.0], [0.0, -4.0, 4.0], [0.0, 0.0, 1.0]]);
        assert_eq!(s.system.b, [-2.0, 1.0, -1.0]);
        assert_eq!(s.x, Some([0.125, -1.25, -1.0]));
        assert_eq!(s.det, 16.0);
        assert_eq!(s.status, Status::Regular);
        let c = s.conditions.unwrap();
        assert!(c.beta.holds && !c.gamma.holds && c.sum.holds && !c.t.holds);
        assert_eq!(c.first_failure(false), Some(Failure::Gamma));
        assert!(!s.hit(false) && !s.hit(true));
        assert_eq!(s.residual, Some(0.0));
    }

    #[test]
    fn straight_down_hits_with_the_spec_numbers() {
        let (tri, _) = assignment();
        let ray = Ray::new(DVec3::new(0.0, 0.0, 5.0), DVec3::new(0.0, 0.0, -1.0)).unwrap();
        let s = solve(&tri, &ray);
        assert_eq!(s.x, Some([0.25, 0.5, 4.0]));
        assert!(s.hit(false));
    }

    #[test]
    fn already_upper_triangular_needs_no_swap_or_elimination() {
        let (tri, ray) = assignment();
        let s = solve(&tri, &ray);
        assert!(!s.steps.iter().any(|st| matches!(st.op, StepOp::Swap { .. })));
        assert!(!s.steps.iter().any(|st| matches!(st.op, StepOp::Eliminate { .. })));
        let backs: Vec<usize> = s
            .steps
            .iter()
            .filter_map(|st| match st.op {
                StepOp::BackSubstitute { var, .. } => Some(var),
                _ => None,
            })
            .collect();
        assert_eq!(backs, vec![2, 1, 0]);
    }

    #[test]
    fn row_swap_keeps_labels() {
        // A first column whose largest entry is in row 3 forces a swap of rows 1 and 3.
        let sys = System { a: [[1.0, 2.0, 0.0], [0.0, 1.0, 3.0], [4.0, 0.0, 1.0]], b: [1.0, 2.0, 3.0] };
        let s = solve_system(sys, true);
        let swap = s.steps.iter().find(|st| matches!(st.op, StepOp::Swap { .. })).unwrap();
        assert_eq!(swap.op, StepOp::Swap { col: 0, i: 0, j: 2 });
        assert_eq!(swap.labels, [2, 1, 0]);
        assert_eq!(swap.matrix[0], [4.0, 0.0, 1.0, 3.0]);
        let x = s.x.unwrap();
        let r = sys.apply(&x);
        for i in 0..3 {
            assert!((r[i] - sys.b[i]).abs() < 1e-14, "{r:?} vs {:?}", sys.b);
        }
    }

    #[test]
    fn parallel_ray_is_singular_not_nan() {
        let (tri, _) = assignment();
        let ray = Ray::new(DVec3::new(0.0, 0.0, 5.0), DVec3::new(1.0, 0.5, 0.0)).unwrap();
        let s = solve(&tri, &ray);
        assert_eq!(s.status, Status::Singular(Singularity::ParallelRay));
        assert!(s.x.is_none() && !s.hit(false));
        assert!(matches!(s.steps.last().unwrap().op, StepOp::Stop { col: 2, .. }));
    }

    #[test]
    fn ray_in_plane_and_degenerate_triangle() {
        let (tri, _) = assignment();
        let ray = Ray::new(DVec3::new(0.0, -5.0, 1.0), DVec3::new(0.0, 1.0, 0.0)).unwrap();
        assert_eq!(solve(&tri, &ray).status, Status::Singular(Singularity::RayInPlane));
        let flat = Triangle::new(DVec3::ZERO, DVec3::X, DVec3::X * 2.0);
        let ray = Ray::new(DVec3::new(0.5, 0.0, 1.0), DVec3::new(0.0, 0.0, -1.0)).unwrap();
        assert_eq!(solve(&flat, &ray).status, Status::Singular(Singularity::DegenerateTriangle));
        let point = Triangle::new(DVec3::ONE, DVec3::ONE, DVec3::ONE);
        assert_eq!(solve(&point, &ray).status, Status::Singular(Singularity::DegenerateTriangle));
    }

    /// Rays in the plane of tilted, large and small triangles up to 10⁴ of their size away
    /// from the world origin (origin on the plane, direction along an edge: singular to
    /// rounding) are said to lie in it, and rays one triangle-size off the plane, parallel
    /// to it, are parallel. (Farther out, the vertices' own rounding blurs the plane.)
    #[test]
    fn in_plane_and_parallel_are_told_apart_at_every_scale() {
        let mut rng = crate::rng::SplitMix64::new(7);
        let mut unit = || 2.0 * rng.next_f64() - 1.0;
        let (mut in_plane, mut parallel) = (0, 0);
        for i in 0..20_000 {
            let scale = 10f64.powi(i % 13 - 6);
            let offset = DVec3::new(unit(), unit(), unit()) * scale * 10f64.powi(i % 5);
            let p = |u: &mut dyn FnMut() -> f64| offset + DVec3::new(u(), u(), u()) * scale;
            let tri = Triangle::new(p(&mut unit), p(&mut unit), p(&mut unit));
            let (e1, e2) = (tri.b - tri.a, tri.c - tri.a);
            let n = e1.cross(e2);
            if n.length() < 0.1 * e1.length() * e2.length() {
                continue; // a sliver: its plane is itself uncertain
            }
            let origin = tri.a + e1 * unit() + e2 * unit();
            let Ok(ray) = Ray::new(origin, e1) else { continue };
            if let Status::Singular(why) = solve(&tri, &ray).status {
                assert_eq!(why, Singularity::RayInPlane, "{tri:?} {ray:?}");
                in_plane += 1;
            }
            let off = Ray::new(origin + n.normalize() * e1.length(), e1).unwrap();
            if let Status::Singular(why) = solve(&tri, &off).status {
                assert_eq!(why, Singularity::ParallelRay, "{tri:?} {off:?}");
                parallel += 1;
            }
        }
        assert!(in_plane > 10_000 && parallel > 10_000, "{in_plane} in the plane, {parallel} parallel");
    }

    #[test]
    fn verdict_is_scale_invariant() {
        let (tri, ray) = assignment();
        for scale in [1e-20, 1e-8, 1.0, 1e8, 1e20] {
            let t = Triangle::new(tri.a * scale, tri.b * scale, tri.c * scale);
            let r = Ray::new(ray.origin * scale, ray.dir * scale).unwrap();
            let s = solve(&t, &r);
            let x = s.x.unwrap();
            assert!((x[0] - 0.125).abs() < 1e-12 && (x[1] + 1.25).abs() < 1e-12, "{scale}: {x:?}");
            assert!((x[2] + 1.0).abs() < 1e-12, "{scale}: {x:?}");
            assert_eq!(s.status, Status::Regular, "{scale}");
        }
    }

    #[test]
    fn grazing_ray_reports_lost_digits() {
        let (tri, _) = assignment();
        let ray = Ray::new(DVec3::new(0.0, -5.0, 1.0 + 1e-9), DVec3::new(0.0, 1.0, -1e-9)).unwrap();
        let s = solve(&tri, &ray);
        match s.status {
            Status::Grazing { digits_lost } => assert!(digits_lost > 6.0, "{digits_lost}"),
            other => panic!("expected grazing, got {other:?}"),
        }
    }
}
