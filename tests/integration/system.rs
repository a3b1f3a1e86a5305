//! The 3×3 solver against its oracles: Cramer's rule, the residual and the cofactor
//! determinant on seeded random systems; a replay of the recorded elimination steps; row
//! swaps and their labels; singular and grazing systems as states, never NaN; verdicts that
//! do not change with the scene's scale; and the four conditions on the assignment triangle.

use crate::support as common;

use common::Rng;
use glam::DVec3;
use trisect::geom::system::{self, Failure, Singularity, StepOp, System, det3, norm3};
use trisect::geom::{Ray, Solution, Status, Triangle};
use trisect::scene::bvh::Rules;
use trisect::scene::{self, LoadOptions, World};

fn assignment_triangle() -> Triangle {
    Triangle::new(DVec3::new(-2.0, -2.0, 1.0), DVec3::new(2.0, -2.0, 1.0), DVec3::new(0.0, 2.0, 1.0))
}

fn ray(o: [f64; 3], d: [f64; 3]) -> Ray {
    Ray::new(o.into(), d.into()).unwrap()
}

/// A random system: entries in [−1, 1), each column scaled by 10^[−3, 3).
fn random_system(rng: &mut Rng) -> System {
    let scale = [0, 1, 2].map(|_| 10f64.powf(rng.f64() * 6.0 - 3.0));
    let mut a = [[0.0; 3]; 3];
    for row in a.iter_mut() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (rng.f64() * 2.0 - 1.0) * scale[j];
        }
    }
    let b = [0, 1, 2].map(|_| rng.f64() * 2.0 - 1.0);
    System { a, b }
}

fn inf_norm(v: &[f64; 3]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Everything about a solution that must never be NaN.
fn assert_no_nan(s: &Solution, what: &str) {
    assert!(!s.det.is_nan() && !s.det_relative.is_nan() && !s.condition.is_nan(), "{what}: {s:?}");
    if let Some(x) = s.x {
        assert!(x.iter().all(|v| v.is_finite()), "{what}: x = {x:?}");
    }
    if let Some(c) = s.conditions {
        for k in [c.beta, c.gamma, c.sum, c.t] {
            assert!(k.value.is_finite() && !k.tolerance.is_nan(), "{what}: {k:?}");
        }
    }
    if let Some(r) = s.residual {
        assert!(r.is_finite(), "{what}: residual {r}");
    }
    for st in &s.steps {
        assert!(st.matrix.iter().flatten().all(|v| !v.is_nan()), "{what}: step {st:?}");
    }
}

#[test]
fn elimination_agrees_with_cramer_residual_and_cofactor_det() {
    let mut rng = Rng::new(2024);
    let mut well = 0;
    for case in 0..20_000 {
        let sys = random_system(&mut rng);
        let s = system::solve_system(sys, true);
        assert_no_nan(&s, &format!("case {case}"));
        let scale = (0..3).map(|j| norm3(sys.column(j))).product::<f64>();
        // det is the signed product of the pivots; the cofactor expansion is independent.
        let cof = sys.det_cofactor();
        assert!(
            (s.det - cof).abs() <= 1e-13 * scale,
            "case {case}: det {} vs cofactor {cof} (scale {scale}), {sys:?}",
            s.det
        );
        if s.det_relative < 1e-2 {
            continue; // not well conditioned: the 1e-12 agreement is not promised
        }
        well += 1;
        assert_eq!(s.status, Status::Regular, "case {case}");
        let x = s.x.expect("regular systems are solved");
        let c = sys.solve_cramer().expect("det ≠ 0");
        // Relative agreement, per unknown, in the units of its column (x_j·‖col_j‖).
        for j in 0..3 {
            let unit = norm3(sys.column(j));
            let err = (x[j] - c[j]).abs() * unit;
            let size = (0..3).map(|k| (c[k] * norm3(sys.column(k))).abs()).fold(inf_norm(&sys.b), f64::max);
            assert!(err <= 1e-12 * size, "case {case}: x{j} {} vs Cramer {} ({sys:?})", x[j], c[j]);
        }
        // The residual is tiny relative to |A||x| + |b| and is what the solution reports.
        let ax = sys.apply(&x);
        let r = [ax[0] - sys.b[0], ax[1] - sys.b[1], ax[2] - sys.b[2]];
        let mut w = 0.0f64;
        for i in 0..3 {
            w = w.max((0..3).map(|j| (sys.a[i][j] * x[j]).abs()).sum::<f64>() + sys.b[i].abs());
        }
        assert!(inf_norm(&r) <= 1e-14 * w, "case {case}: residual {r:?} for |A||x|+|b| = {w}");
        assert_eq!(s.residual, Some(norm3(r)), "case {case}");
        assert!(s.condition >= 1.0 && s.condition.is_finite(), "case {case}: κ {}", s.condition);
    }
    assert!(well > 10_000, "only {well} well-conditioned cases");
}

#[test]
fn the_quiet_solve_is_the_same_arithmetic() {
    let mut rng = Rng::new(7);
    for _ in 0..2000 {
        let sys = random_system(&mut rng);
        let loud = system::solve_system(sys, true);
        let quiet = system::solve_system(sys, false);
        assert!(quiet.steps.is_empty() && !loud.steps.is_empty());
        assert_eq!((loud.x, loud.det, loud.status), (quiet.x, quiet.det, quiet.status));
        assert_eq!(loud.conditions, quiet.conditions);
    }
    let (tri, r) = (assignment_triangle(), ray([0.0, -3.0, 2.0], [4.0, 4.0, 1.0]));
    assert_eq!(system::solve(&tri, &r).x, system::solve_quiet(&tri, &r).x);
}

/// Replays every recorded step on our own copy of `[A | b]` and checks it against the
/// recorded matrix, the labels, the pivoting rule and the back substitution.
fn replay(sys: &System, s: &Solution) {
    let mut m = [[0.0; 4]; 3];
    for i in 0..3 {
        m[i][..3].copy_from_slice(&sys.a[i]);
        m[i][3] = sys.b[i];
    }
    let mut labels = [0usize, 1, 2];
    let mut x = [0.0; 3];
    let mut expected_col = 0;
    let mut back = Vec::new();
    for (k, st) in s.steps.iter().enumerate() {
        match st.op {
            StepOp::Pivot { col, row, label, value } => {
                assert_eq!(col, expected_col, "step {k}: pivots come column by column");
                assert!(row >= col && label == labels[row] && value == m[row][col], "step {k}: {st:?}");
                for r in col..3 {
                    // Partial pivoting: the largest magnitude, ties to the upper row.
                    assert!(
                        m[r][col].abs() < value.abs() || (m[r][col].abs() == value.abs() && r >= row),
                        "step {k}"
                    );
                }
                expected_col += 1;
            }
            StepOp::Swap { col, i, j } => {
                assert!(i == col && j > i, "step {k}: {st:?}");
                m.swap(i, j);
                labels.swap(i, j);
            }
            StepOp::Eliminate { col, target, pivot_row, multiplier } => {
                assert!(pivot_row == col && target > col, "step {k}: {st:?}");
                assert_eq!(multiplier, m[target][col] / m[col][col], "step {k}");
                m[target][col] = 0.0;
                for c in col + 1..4 {
                    m[target][c] -= multiplier * m[col][c];
                }
            }
            StepOp::BackSubstitute { var, row, numerator, pivot, value } => {
                assert_eq!(row, var);
                let mut n = m[var][3];
                for j in var + 1..3 {
                    n -= m[var][j] * x[j];
                }
                assert_eq!((numerator, pivot), (n, m[var][var]), "step {k}");
                assert_eq!(value, n / pivot);
                x[var] = value;
                back.push(var);
            }
            StepOp::Stop { col, value, threshold } => {
                assert_eq!(k, s.steps.len() - 1, "stop is the last step");
                assert!(value.abs() <= threshold || !value.is_finite(), "step {k}: {st:?}");
                assert_eq!(col + 1, expected_col);
                assert!(s.x.is_none());
            }
        }
        assert_eq!(st.matrix, m, "step {k}: recorded matrix differs from the replay");
        assert_eq!(st.labels, labels, "step {k}");
    }
    if let Some(sx) = s.x {
        assert_eq!(back, vec![2, 1, 0]);
        assert_eq!(sx, x);
        for i in 0..3 {
            for j in 0..i {
                assert_eq!(m[i][j], 0.0, "not upper triangular at ({i}, {j})");
            }
        }
    }
}

#[test]
fn recorded_steps_replay_exactly() {
    let mut rng = Rng::new(99);
    for _ in 0..5000 {
        let sys = random_system(&mut rng);
        replay(&sys, &system::solve_system(sys, true));
    }
    let (tri, r) = (assignment_triangle(), ray([0.0, 0.0, 5.0], [1.0, 0.5, 0.0]));
    let sys = System::new(&tri, &r);
    replay(&sys, &system::solve_system(sys, true));
}

#[test]
fn row_swaps_are_recorded_with_their_labels() {
    // Column 0's largest entry is in R3; after eliminating, column 1's is in R1.
    let sys = System { a: [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 10.0]], b: [1.0, 1.0, 1.0] };
    let s = system::solve_system(sys, true);
    let swaps: Vec<(StepOp, [usize; 3])> = s
        .steps
        .iter()
        .filter(|st| matches!(st.op, StepOp::Swap { .. }))
        .map(|st| (st.op, st.labels))
        .collect();
    assert_eq!(
        swaps,
        vec![
            (StepOp::Swap { col: 0, i: 0, j: 2 }, [2, 1, 0]),
            (StepOp::Swap { col: 1, i: 1, j: 2 }, [2, 0, 1])
        ]
    );
    assert_eq!(s.steps.last().unwrap().labels, [2, 0, 1]);
    let pivots: Vec<(usize, usize)> = s
        .steps
        .iter()
        .filter_map(|st| match st.op {
            StepOp::Pivot { row, label, .. } => Some((row, label)),
            _ => None,
        })
        .collect();
    assert_eq!(pivots, vec![(2, 2), (2, 0), (2, 1)]);
    // Two swaps: the determinant's sign is restored.
    assert!((s.det - sys.det_cofactor()).abs() < 1e-12, "{} vs {}", s.det, sys.det_cofactor());
    replay(&sys, &s);
    let c = sys.solve_cramer().unwrap();
    let x = s.x.unwrap();
    for j in 0..3 {
        assert!((x[j] - c[j]).abs() < 1e-12 * c[j].abs().max(1.0), "{x:?} vs {c:?}");
    }

    // A zero on the diagonal forces a swap even though the matrix is a permutation.
    let sys = System { a: [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], b: [2.0, 3.0, 4.0] };
    let s = system::solve_system(sys, true);
    assert_eq!(s.x, Some([3.0, 2.0, 4.0]));
    assert_eq!(s.det, -1.0);
    assert!(s.steps.iter().any(|st| st.op == StepOp::Swap { col: 0, i: 0, j: 1 } && st.labels == [1, 0, 2]));
    replay(&sys, &s);

    // The assignment's system is already upper triangular: no swap, no elimination.
    let s = system::solve(&assignment_triangle(), &ray([0.0, -3.0, 2.0], [4.0, 4.0, 1.0]));
    assert!(s.steps.iter().all(|st| matches!(st.op, StepOp::Pivot { .. } | StepOp::BackSubstitute { .. })));
    assert!(s.steps.iter().all(|st| st.labels == [0, 1, 2]));
}

#[test]
fn singular_systems_are_a_status_never_nan() {
    let tri = assignment_triangle();
    let cases: Vec<(Triangle, Ray, Singularity)> = vec![
        (tri, ray([0.0, 0.0, 5.0], [1.0, 0.5, 0.0]), Singularity::ParallelRay),
        (tri, ray([0.0, 0.0, 5.0], [-3.0, 0.0, 0.0]), Singularity::ParallelRay),
        (tri, ray([0.0, -5.0, 1.0], [0.0, 1.0, 0.0]), Singularity::RayInPlane),
        (tri, ray([-2.0, -2.0, 1.0], [4.0, 0.0, 0.0]), Singularity::RayInPlane), // along edge ab from a
        (
            Triangle::new(DVec3::ZERO, DVec3::X, DVec3::X * 2.0),
            ray([0.5, 0.0, 1.0], [0.0, 0.0, -1.0]),
            Singularity::DegenerateTriangle,
        ),
        (
            Triangle::new(DVec3::ONE, DVec3::ONE, DVec3::Y),
            ray([0.0, 0.0, 5.0], [0.0, 0.0, -1.0]),
            Singularity::DegenerateTriangle,
        ),
        (
            Triangle::new(DVec3::ONE, DVec3::ONE, DVec3::ONE),
            ray([0.0, 0.0, 5.0], [0.0, 0.0, -1.0]),
            Singularity::DegenerateTriangle,
        ),
        (
            Triangle::new(DVec3::ZERO, DVec3::ZERO, DVec3::ZERO),
            ray([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
            Singularity::DegenerateTriangle,
        ),
    ];
    for (k, (t, r, why)) in cases.iter().enumerate() {
        let s = system::solve(t, r);
        assert_eq!(s.status, Status::Singular(*why), "case {k}");
        assert!(s.x.is_none() && s.conditions.is_none() && s.residual.is_none(), "case {k}");
        assert!(!s.hit(false) && !s.hit(true), "case {k}");
        assert!(matches!(s.steps.last().unwrap().op, StepOp::Stop { .. }), "case {k}");
        assert_eq!(s.condition, f64::INFINITY);
        assert_no_nan(&s, &format!("case {k}"));
        assert!(!why.explain().is_empty());
        // The report's JSON says singular and has no numbers where there is no solution.
        let j = trisect::report::system_json(&s);
        assert_eq!(j["singular"], true, "case {k}");
        assert!(j["beta"].is_null() && j["t"].is_null());
    }
}

/// Rays that approach the plane ever more closely: solved (grazing, with lost digits) or
/// singular, but never NaN, and the verdict does not flicker to a false hit.
#[test]
fn near_singular_systems_graze_without_nan() {
    let tri = assignment_triangle();
    let mut grazing = 0;
    let mut singular = 0;
    for e in 1..=20 {
        let eps = 10f64.powi(-e);
        // From off the plane, aimed almost parallel to it, through the triangle's interior.
        let r = ray([0.0, -5.0, 1.0 + eps], [0.0, 1.0, -eps / 5.0]);
        let s = system::solve(&tri, &r);
        assert_no_nan(&s, &format!("eps {eps}"));
        match s.status {
            Status::Regular => assert!(eps > 1e-6, "eps {eps} should not be regular"),
            Status::Grazing { digits_lost } => {
                grazing += 1;
                assert!(digits_lost.is_finite() && digits_lost > 0.0, "eps {eps}: {digits_lost}");
                let x = s.x.unwrap();
                // The exact intersection is (0, 0, 1): β = 0.25, γ = 0.5 and t = 5.
                if eps >= 1e-12 {
                    assert!((x[0] - 0.25).abs() < 1e-3 && (x[1] - 0.5).abs() < 1e-3, "eps {eps}: {x:?}");
                    assert!(s.hit(false), "eps {eps}");
                }
            }
            Status::Singular(why) => {
                singular += 1;
                assert!(eps < 1e-12, "eps {eps} judged singular too early");
                assert!(matches!(why, Singularity::ParallelRay | Singularity::RayInPlane), "{why:?}");
            }
        }
    }
    assert!(grazing >= 5 && singular >= 1, "{grazing} grazing, {singular} singular");

    // Random nearly-dependent columns: d = u·(a−b) + v·(a−c) + ε·n.
    let mut rng = Rng::new(5);
    for _ in 0..5000 {
        let t = Triangle::new(rng.vec_signed(), rng.vec_signed(), rng.vec_signed());
        let n = t.normal();
        let eps = 10f64.powf(-rng.f64() * 18.0);
        let d = (t.a - t.b) * (rng.f64() - 0.5) + (t.a - t.c) * (rng.f64() - 0.5) + n * eps;
        let Ok(r) = Ray::new(rng.vec_signed() * 2.0, d) else { continue };
        assert_no_nan(&system::solve(&t, &r), &format!("{t:?} {r:?}"));
    }
}

/// A coarse, scale-free summary of a solution.
#[derive(Debug, PartialEq)]
enum Verdict {
    Singular(Singularity),
    Solved { regular: bool, hit: bool, hit_assignment: bool, failure: Option<Failure> },
}

fn verdict(s: &Solution) -> Verdict {
    match s.status {
        Status::Singular(why) => Verdict::Singular(why),
        status => {
            let c = s.conditions.unwrap();
            Verdict::Solved {
                regular: status == Status::Regular,
                hit: s.hit(false),
                hit_assignment: s.hit(true),
                failure: c.first_failure(false),
            }
        }
    }
}

#[test]
fn verdicts_do_not_change_with_scale() {
    let mut rng = Rng::new(31);
    let tri = assignment_triangle();
    let mut cases: Vec<(Triangle, Ray)> = vec![
        (tri, ray([0.0, -3.0, 2.0], [4.0, 4.0, 1.0])),
        (tri, ray([0.0, 0.0, 5.0], [0.0, 0.0, -1.0])),
        (tri, ray([0.0, 0.0, 5.0], [1.0, 0.5, 0.0])),
        (tri, ray([0.0, -5.0, 1.0], [0.0, 1.0, 0.0])),
        (Triangle::new(DVec3::ZERO, DVec3::X, DVec3::X * 2.0), ray([0.5, 0.0, 1.0], [0.0, 0.0, -1.0])),
    ];
    while cases.len() < 3000 {
        let t = Triangle::new(rng.vec_signed(), rng.vec_signed(), rng.vec_signed());
        let target = t.point(rng.f64() * 1.4 - 0.2, rng.f64() * 1.4 - 0.2);
        let origin = rng.vec_signed() * 3.0;
        if let Ok(r) = Ray::new(origin, (target - origin) * (0.2 + rng.f64())) {
            cases.push((t, r));
        }
    }
    let mut compared = 0;
    for (t, r) in &cases {
        let base = system::solve(t, r);
        let x0 = base.x;
        // Skip the rare random case within rounding of a bound (its verdict may honestly flip).
        if let Some(x) = x0
            && [x[0], x[1], 1.0 - x[0] - x[1], x[2]].iter().any(|v| v.abs() < 1e-9)
        {
            continue;
        }
        if base.det_relative > 0.5e-6 && base.det_relative < 2e-6 {
            continue; // on the grazing threshold
        }
        compared += 1;
        for scale in [1e-20, 1e20] {
            // The whole scene scaled: the same system up to a factor, the same x.
            let ts = Triangle::new(t.a * scale, t.b * scale, t.c * scale);
            let rs = Ray::new(r.origin * scale, r.dir * scale).unwrap();
            let s = system::solve(&ts, &rs);
            assert_eq!(verdict(&s), verdict(&base), "scale {scale}: {t:?} {r:?}");
            if let (Some(a), Some(b)) = (s.x, x0) {
                for j in 0..3 {
                    assert!(
                        (a[j] - b[j]).abs() <= 1e-10 * b[j].abs().max(1.0),
                        "scale {scale}: {a:?} vs {b:?}"
                    );
                }
            }
            // Only d scaled: β and γ unchanged, t in units of d scales by 1/scale.
            let rd = Ray::new(r.origin, r.dir * scale).unwrap();
            let s = system::solve(t, &rd);
            assert_eq!(verdict(&s), verdict(&base), "d scaled by {scale}: {t:?} {r:?}");
            if let (Some(a), Some(b)) = (s.x, x0) {
                assert!((a[0] - b[0]).abs() <= 1e-10 * b[0].abs().max(1.0));
                assert!((a[2] * scale - b[2]).abs() <= 1e-10 * b[2].abs().max(1.0), "{a:?} vs {b:?}");
            }
        }
    }
    assert!(compared > 2500, "only {compared} cases compared");
}

/// The four conditions and the first failure for each kind of miss, on the assignment's
/// triangle a = (−2,−2,1), b = (2,−2,1), c = (0,2,1) (point = a + β(b−a) + γ(c−a)).
#[test]
fn each_kind_of_miss_on_the_assignment_triangle() {
    let tri = assignment_triangle();
    let down = [0.0, 0.0, -1.0];
    // (ray, β, γ, t, first failure, geometric meaning)
    let cases = [
        (ray([0.0, 0.0, 5.0], down), 0.25, 0.5, 4.0, None, ""),
        (ray([-2.0, 0.0, 5.0], down), -0.25, 0.5, 4.0, Some(Failure::Beta), "the ray passes outside edge ca"),
        (
            ray([-0.5, -3.0, 5.0], down),
            0.5,
            -0.25,
            4.0,
            Some(Failure::Gamma),
            "the ray passes outside edge ab",
        ),
        (ray([2.0, 0.0, 5.0], down), 0.75, 0.5, 4.0, Some(Failure::Sum), "the ray passes outside edge bc"),
        (
            ray([0.0, 0.0, 5.0], [0.0, 0.0, 1.0]),
            0.25,
            0.5,
            -4.0,
            Some(Failure::T),
            "the triangle is behind the ray's origin",
        ),
        // The assignment's own ray: γ < 0 (and t < 0 too); γ is reported first.
        (
            ray([0.0, -3.0, 2.0], [4.0, 4.0, 1.0]),
            0.125,
            -1.25,
            -1.0,
            Some(Failure::Gamma),
            "the ray passes outside edge ab",
        ),
    ];
    for (r, beta, gamma, t, failure, meaning) in cases {
        let s = system::solve(&tri, &r);
        assert_eq!(s.status, Status::Regular);
        assert_eq!(s.x, Some([beta, gamma, t]), "{r:?}");
        let c = s.conditions.unwrap();
        assert_eq!((c.beta.value, c.gamma.value, c.sum.value, c.t.value), (beta, gamma, beta + gamma, t));
        assert_eq!(
            (c.beta.holds, c.gamma.holds, c.sum.holds, c.t.holds),
            (beta >= 0.0, gamma >= 0.0, beta + gamma <= 1.0, t >= 0.0),
            "{r:?}"
        );
        assert_eq!(c.first_failure(false), failure, "{r:?}");
        assert_eq!(c.inside(), beta >= 0.0 && gamma >= 0.0 && beta + gamma <= 1.0);
        assert_eq!(s.hit(false), failure.is_none());
        if let Some(f) = failure {
            assert_eq!(f.meaning(), meaning);
            let line = trisect::report::verdict_line(&s, Rules::default());
            assert_eq!(line, format!("MISS — {}: {meaning}", f.inequality()));
        }
        // Assignment rules ignore t: only the three barycentric conditions decide.
        assert_eq!(s.hit(true), c.inside(), "{r:?}");
        assert_eq!(c.first_failure(true), failure.filter(|f| *f != Failure::T));
    }
}

#[test]
fn edges_and_vertices_count_as_inside() {
    let tri = assignment_triangle();
    for (p, beta, gamma) in [
        (tri.a, 0.0, 0.0),
        (tri.b, 1.0, 0.0),
        (tri.c, 0.0, 1.0),
        ((tri.a + tri.b) * 0.5, 0.5, 0.0),
        ((tri.b + tri.c) * 0.5, 0.5, 0.5),
        ((tri.a + tri.c) * 0.5, 0.0, 0.5),
    ] {
        let r = Ray::new(p + DVec3::new(0.0, 0.0, 2.0), DVec3::new(0.0, 0.0, -1.0)).unwrap();
        let s = system::solve(&tri, &r);
        assert_eq!(s.x, Some([beta, gamma, 2.0]), "{p:?}");
        assert!(s.hit(false), "{p:?}: {:?}", s.conditions);
    }
}

/// `--assignment-rules` accepts a triangle behind the ray (t < 0), in the solver and in the
/// scene's closest hit.
#[test]
fn assignment_rules_accept_t_below_zero() {
    let s = scene::load("@assignment", &LoadOptions::default()).unwrap();
    let bvh = World::new(s.clone());
    let behind = ray([0.0, 0.0, 5.0], [0.0, 0.0, 1.0]);
    assert_eq!(bvh.closest_hit(&behind, Rules::default(), None), None);
    let hit = bvh.closest_hit(&behind, Rules { assignment: true }, None).expect("hit under assignment rules");
    assert_eq!((hit.triangle, hit.t, hit.beta, hit.gamma), (0, -4.0, 0.25, 0.5));
    let sol = system::solve(&s.triangle(0), &behind);
    assert!(!sol.hit(false) && sol.hit(true));
    assert!(
        trisect::report::verdict_line(&sol, Rules { assignment: true })
            .starts_with("HIT under assignment rules")
    );
    // The assignment's starting ray misses either way: γ < 0.
    let start = ray([0.0, -3.0, 2.0], [4.0, 4.0, 1.0]);
    assert_eq!(bvh.closest_hit(&start, Rules { assignment: true }, None), None);
    // The system is the assignment's: A = [a−b | a−c | d], b = a − r.
    let sys = System::new(&s.triangle(0), &start);
    assert_eq!(sys.a, [[-4.0, -2.0, 4.0], [0.0, -4.0, 4.0], [0.0, 0.0, 1.0]]);
    assert_eq!(sys.b, [-2.0, 1.0, -1.0]);
    assert_eq!(det3(&sys.a), 16.0);
}

/// A ray from 1e21 away whose a − r has lost every digit that would place the point: the
/// error bound on γ is 1e8 triangle-widths, and the benefit of that doubt called a point 44
/// widths away a hit (found by the rays fuzz target). A bound over a thousandth of the
/// triangle now makes the point unplaceable, a miss — in the full solve, in the BVH's cheap
/// verdict, and for the neighbouring triangle whose computed β = γ = 0 is plain garbage.
#[test]
fn an_unplaceable_point_gets_no_benefit_of_the_doubt() {
    let tri = Triangle {
        a: DVec3::new(-0.5, 0.5, -0.5),
        b: DVec3::new(-0.5, 0.5, 0.5),
        c: DVec3::new(0.5, 0.5, 0.5),
    };
    let r = ray([6.1e21, 1e60, 5.0], [6.1e21, 1e60, 50.0]);
    let s = system::solve(&tri, &r);
    let x = s.x.expect("solvable");
    assert_eq!(x[0], -44.5);
    let c = s.conditions.expect("conditions");
    assert!(c.beta.tolerance.max(c.gamma.tolerance) > 1e6, "{c:?}");
    assert!(c.unplaceable() && !c.beta.holds && !c.inside(), "{c:?}");
    assert_eq!(c.first_failure(true), Some(Failure::Unplaceable));
    assert!(!s.hit(true), "no hit even under assignment rules");
    // The cheap verdict the BVH uses says the same.
    assert!(!system::verdict(&tri, &r).expect("solvable").inside);
    let garbage = Triangle { a: tri.a, b: DVec3::new(0.5, 0.5, 0.5), c: DVec3::new(0.5, 0.5, -0.5) };
    let s = system::solve(&garbage, &r);
    assert_eq!(
        s.x.map(|x| [x[0], x[1]]),
        Some([0.0, 0.0]),
        "computed β, γ inside, residual {:?}",
        s.residual
    );
    assert!(!s.hit(true) && !system::verdict(&garbage, &r).expect("solvable").inside);
    // An ordinary near-edge ray keeps its (tiny) tolerance: the cap never tightens those.
    let near = ray([0.0, 0.0, 0.0], [1e-17, 0.5, 0.25]);
    let tri2 = Triangle {
        a: DVec3::new(0.0, 1.0, -1.0),
        b: DVec3::new(0.0, 1.0, 1.0),
        c: DVec3::new(2.0, 1.0, 1.0),
    };
    let s2 = system::solve(&tri2, &near);
    let c2 = s2.conditions.expect("conditions");
    assert!(c2.beta.tolerance < 1e-12 && c2.gamma.tolerance < 1e-12, "{c2:?}");
}

/// The BVH's cheap verdict (bounds computed only when needed) decides exactly as the full
/// solve, on seeded rays aimed at, near and beside random triangles, from near and from up
/// to 1e30 away, grazing and head-on — the regimes where its shortcut does or does not apply.
#[test]
fn the_cheap_verdict_decides_as_the_full_solve() {
    let mut rng = Rng::new(2027);
    let mut counts = [0usize; 3]; // hits, unplaceable, other misses
    for k in 0..60_000 {
        let size = 10f64.powf(rng.f64() * 8.0 - 4.0);
        let c = rng.vec_signed() * size * 10.0;
        let tri = Triangle::new(
            c + rng.vec_signed() * size,
            c + rng.vec_signed() * size,
            c + rng.vec_signed() * size,
        );
        // Aim at a point on or near the triangle (barycentrics slightly outside [0, 1] too).
        let (u, v) = (rng.f64() * 1.2 - 0.1, rng.f64() * 1.2 - 0.1);
        let target = tri.point(u, v);
        let far = 10f64.powf(rng.f64() * 30.0) * size;
        let dir = if k % 5 == 0 {
            // Grazing: nearly in the plane.
            let n = (tri.b - tri.a).cross(tri.c - tri.a).normalize_or_zero();
            ((tri.b - tri.a).normalize_or_zero() + n * 10f64.powf(-rng.f64() * 9.0)).normalize_or_zero()
        } else {
            rng.unit_vector()
        };
        let Ok(r) = Ray::new(target - dir * far, dir * (0.5 + rng.f64())) else { continue };
        let full = system::solve(&tri, &r);
        let cheap = system::verdict(&tri, &r);
        match (full.x, full.conditions, cheap) {
            (Some(x), Some(c), Some(v)) => {
                assert_eq!(v.x, x, "{tri:?} {r:?}");
                assert_eq!((v.inside, v.t_holds), (c.inside(), c.t.holds), "{tri:?} {r:?}: {c:?}");
                counts[if c.inside() {
                    0
                } else if c.unplaceable() {
                    1
                } else {
                    2
                }] += 1;
            }
            (None, _, None) => {}
            other => panic!("{tri:?} {r:?}: solve and verdict disagree on solvability: {other:?}"),
        }
    }
    assert!(counts.iter().all(|&n| n > 1000), "every regime is exercised: {counts:?}");
}
