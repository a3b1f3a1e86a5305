//! How far the computed solution can be trusted: the scaled determinant and inverse, the
//! condition number, the componentwise forward error bound that becomes the inside test's
//! tolerance, and why a singular system is singular.

use glam::DVec3;

use super::{PLACEABLE_BOUND, SINGULAR_PIVOT, Singularity, System, TOLERANCE_FACTOR, det3, norm3};

/// A cheap sufficient test that the error bounds of β and γ are within [`PLACEABLE_BOUND`],
/// so that the exact bounds need not be computed. With S = A·D⁻¹ (unit columns), every
/// entry of S⁻¹ is a cofactor (at most 2) over det S, so the bound of [`forward_error_bound`]
/// is at most `32u·6·max(w)/(|det S|·‖col_j‖)`; half the limit leaves room for the
/// rounding of this estimate. Far or grazing rays fail it and take the exact bounds.
#[inline]
pub(super) fn placeable_without_bounds(sys: &System, x: &[f64; 3], det: f64, col_norms: &[f64; 3]) -> bool {
    let det_rel = (det / col_norms[0] / col_norms[1] / col_norms[2]).abs();
    let w = magnitudes(sys, x).into_iter().fold(0.0, f64::max);
    let edge = col_norms[0].min(col_norms[1]);
    // Written so that NaN or an overflow fails the test.
    TOLERANCE_FACTOR * 6.0 * w <= 0.5 * PLACEABLE_BOUND * det_rel * edge
}

/// w = |A||x̂| + |b|, row by row: the magnitudes the rounding of A·x = b is relative to, in
/// the units of b.
pub(super) fn magnitudes(sys: &System, x: &[f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| {
        sys.a[i][0].abs() * x[0].abs()
            + sys.a[i][1].abs() * x[1].abs()
            + sys.a[i][2].abs() * x[2].abs()
            + sys.b[i].abs()
    })
}

/// The relative determinant computed on the column-normalised matrix, for scales whose
/// product over- or underflows.
pub(super) fn relative_det_scaled(sys: &System, col_norms: &[f64; 3]) -> f64 {
    if col_norms.iter().any(|n| *n == 0.0 || !n.is_finite()) {
        return 0.0;
    }
    let mut m = sys.a;
    for row in m.iter_mut() {
        for (j, v) in row.iter_mut().enumerate() {
            *v /= col_norms[j];
        }
    }
    det3(&m).abs().min(1.0)
}

/// The inverse of A with unit-norm columns, `(A·D⁻¹)⁻¹` where D = diag(‖c_j‖), by the
/// adjugate. Working with unit columns keeps every entry within f64 range.
pub(super) fn inverse_scaled(sys: &System, col_norms: &[f64; 3]) -> [[f64; 3]; 3] {
    let mut m = sys.a;
    for row in m.iter_mut() {
        for (j, v) in row.iter_mut().enumerate() {
            *v /= col_norms[j];
        }
    }
    let det = det3(&m);
    let mut inv = [[0.0; 3]; 3];
    for (i, inv_row) in inv.iter_mut().enumerate() {
        for (j, v) in inv_row.iter_mut().enumerate() {
            // inv[i][j] = cofactor(j, i) / det
            let (r0, r1) = others(j);
            let (c0, c1) = others(i);
            let minor = m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
            let sign = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
            *v = sign * minor / det;
        }
    }
    inv
}

pub(super) fn others(k: usize) -> (usize, usize) {
    match k {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    }
}

/// κ∞ of A with its columns scaled to unit length, for any system: what
/// [`super::Solution::condition`] holds for a solvable one, and for a singular one the estimate
/// the walkthrough shows beside its stop (infinite when a column is zero or the scaled matrix
/// is exactly singular).
pub fn condition_number(sys: &System) -> f64 {
    let col_norms = [norm3(sys.column(0)), norm3(sys.column(1)), norm3(sys.column(2))];
    if col_norms.iter().any(|n| *n == 0.0 || !n.is_finite()) {
        return f64::INFINITY;
    }
    let mut scaled = sys.a;
    for row in scaled.iter_mut() {
        for (j, v) in row.iter_mut().enumerate() {
            *v /= col_norms[j];
        }
    }
    if det3(&scaled) == 0.0 {
        return f64::INFINITY;
    }
    condition_estimate(sys, &col_norms, &inverse_scaled(sys, &col_norms))
}

/// κ∞ of A·D⁻¹ (columns scaled to unit length).
pub(super) fn condition_estimate(sys: &System, col_norms: &[f64; 3], inv: &[[f64; 3]; 3]) -> f64 {
    let norm_inf =
        |m: &[[f64; 3]; 3]| m.iter().map(|r| r.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
    let mut scaled = sys.a;
    for row in scaled.iter_mut() {
        for (j, v) in row.iter_mut().enumerate() {
            *v /= col_norms[j];
        }
    }
    let k = norm_inf(&scaled) * norm_inf(inv);
    if k.is_finite() { k } else { f64::INFINITY }
}

/// First-order componentwise forward error bound of the computed x (Skeel):
/// `|x − x̂| ≲ c·u·|A⁻¹|(|A||x̂| + |b|)`, evaluated with the column scaling folded in so that
/// nothing overflows: with A = S·D (S unit columns), A⁻¹ = D⁻¹·S⁻¹.
pub(super) fn forward_error_bound(
    sys: &System,
    x: &[f64; 3],
    col_norms: &[f64; 3],
    inv_scaled: &[[f64; 3]; 3],
) -> [f64; 3] {
    let w = magnitudes(sys, x);
    let mut bound = [0.0; 3];
    for (j, bj) in bound.iter_mut().enumerate() {
        let s: f64 = (0..3).map(|i| inv_scaled[j][i].abs() * w[i]).sum();
        *bj = TOLERANCE_FACTOR * s / col_norms[j];
        if !bj.is_finite() {
            *bj = f64::INFINITY;
        }
    }
    bound
}

/// How far from the triangle's plane, relative to |a − r|, the origin of a ray along the
/// plane may be and still count as in it.
pub const IN_PLANE: f64 = 1e-9;

/// Why a singular system is singular.
pub(super) fn classify_singular(sys: &System, col_norms: &[f64; 3]) -> Singularity {
    let e1 = DVec3::from_array(sys.column(0));
    let e2 = DVec3::from_array(sys.column(1));
    if col_norms[0] == 0.0 || col_norms[1] == 0.0 {
        return Singularity::DegenerateTriangle;
    }
    let u1 = e1 / col_norms[0];
    let u2 = e2 / col_norms[1];
    let n = u1.cross(u2);
    if n.length() <= SINGULAR_PIVOT * 4.0 {
        return Singularity::DegenerateTriangle;
    }
    // The triangle is fine, so d is (nearly) in the plane. Is r in the plane too?
    let n = n.normalize();
    let rhs = DVec3::from_array(sys.b);
    let rhs_norm = norm3(sys.b);
    if rhs_norm == 0.0 {
        return Singularity::RayInPlane;
    }
    // r's distance from the plane, relative to |a − r| (IN_PLANE): an origin given in world
    // coordinates far from zero carries their rounding, so a tighter test would call rays
    // that are in the plane parallel; the explanation says how close "in" is.
    let off_plane = (rhs / rhs_norm).dot(n).abs();
    if off_plane <= IN_PLANE { Singularity::RayInPlane } else { Singularity::ParallelRay }
}
