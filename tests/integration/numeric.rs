//! Numeric edge cases: rays with zero, tiny, huge components; rays exactly along an edge,
//! through a vertex, in the plane of a triangle; scenes at 1e-20 and 1e20. The f64 system
//! says singular or grazing instead of showing a NaN, a hit is the same after d is scaled
//! by a power of two (which is exact), and the BVH's closest hit is the brute-force one.

use crate::support as common;

use common::{Rng, generated};
use glam::DVec3;
use trisect::generate::GenKind;
use trisect::geom::system::{self, StepOp};
use trisect::geom::{Ray, Solution, Status, Triangle};
use trisect::scene::bvh::{Rules, brute_force};
use trisect::scene::{Scene, World};

/// Every number a solution shows is a number (no NaN anywhere, infinity only where the
/// struct documents it: the condition number of a singular system).
fn assert_no_garbage(s: &Solution, what: &str) {
    let finite = |v: f64, name: &str| assert!(v.is_finite(), "{what}: {name} is {v}: {s:?}");
    finite(s.det, "det");
    finite(s.det_relative, "det_relative");
    match s.status {
        Status::Singular(_) => {
            assert!(s.x.is_none() && s.conditions.is_none() && s.residual.is_none(), "{what}: {s:?}")
        }
        Status::Grazing { digits_lost } => finite(digits_lost, "digits_lost"),
        Status::Regular => {}
    }
    if let Some(x) = s.x {
        x.iter().for_each(|v| finite(*v, "x"));
        let c = s.conditions.unwrap();
        for (cond, name) in [(c.beta, "β"), (c.gamma, "γ"), (c.sum, "β+γ"), (c.t, "t")] {
            finite(cond.value, name);
            finite(cond.tolerance, "a tolerance");
        }
        finite(s.residual.unwrap(), "residual");
        finite(s.condition, "condition");
    }
    for st in &s.steps {
        st.matrix.iter().flatten().for_each(|v| finite(*v, "a step's matrix entry"));
        let nums: Vec<f64> = match st.op {
            StepOp::Pivot { value, .. } => vec![value],
            StepOp::Swap { .. } => vec![],
            StepOp::Eliminate { multiplier, .. } => vec![multiplier],
            StepOp::BackSubstitute { numerator, pivot, value, .. } => vec![numerator, pivot, value],
            StepOp::Stop { value, threshold, .. } => vec![value, threshold],
        };
        nums.iter().for_each(|v| finite(*v, "a step's number"));
    }
}

/// The verdict that scaling d by a positive factor must not change.
fn verdict(s: &Solution) -> Option<bool> {
    match s.status {
        Status::Singular(_) => None,
        _ => Some(s.hit(false)),
    }
}

/// Power-of-two factors: the scaled direction is exact, so the geometry is the same ray.
/// 2^±300 ≈ 1e±90 stays inside the range rays may have ([`trisect::geom::RAY_LIMIT`]).
const SCALES: [f64; 5] = [0.0, -100.0, 100.0, -300.0, 300.0];

fn pow2(e: f64) -> f64 {
    2f64.powi(e as i32)
}

fn assert_same_hit(scene: &Scene, bvh: &World, ray: &Ray, what: &str) {
    for rules in [Rules::default(), Rules { assignment: true }] {
        let fast = bvh.closest_hit(ray, rules, None);
        let slow = brute_force(scene, ray, rules, None);
        assert_eq!(
            fast.map(|h| h.triangle),
            slow.map(|h| h.triangle),
            "{what}: {}: ray {ray:?} ({rules:?}): bvh {fast:?}, brute force {slow:?}",
            scene.name
        );
    }
}

/// Rays through the assignment triangle's interior, vertices, edges, and in and parallel to
/// its plane, with d scaled over the whole f64 range.
#[test]
fn scaled_directions_keep_their_verdict() {
    let tri =
        Triangle::new(DVec3::new(-2.0, -2.0, 1.0), DVec3::new(2.0, -2.0, 1.0), DVec3::new(0.0, 2.0, 1.0));
    let mut cases: Vec<(DVec3, DVec3)> = vec![
        (DVec3::new(0.0, 0.0, 5.0), DVec3::new(0.0, 0.0, -1.0)), // interior
        (DVec3::new(0.0, -3.0, 2.0), DVec3::new(4.0, 4.0, 1.0)), // the assignment's miss
        (DVec3::new(0.0, 0.0, 5.0), DVec3::new(1.0, 0.0, -1.0)), // outside edge bc
        (DVec3::new(-2.0, -2.0, 5.0), DVec3::new(0.0, 0.0, -1.0)), // through vertex a
        (DVec3::new(0.0, 2.0, 5.0), DVec3::new(0.0, 0.0, -2.0)), // through vertex c
        (DVec3::new(0.0, -2.0, 5.0), DVec3::new(0.0, 0.0, -1.0)), // through the middle of ab
        (DVec3::new(1.0, 0.0, 5.0), DVec3::new(0.0, 0.0, -4.0)), // through the middle of bc
        (DVec3::new(-2.0, -2.0, 1.0), DVec3::new(4.0, 0.0, 0.0)), // along edge ab, in the plane
        (DVec3::new(0.0, -5.0, 1.0), DVec3::new(0.0, 1.0, 0.0)), // in the plane, through it
        (DVec3::new(0.0, 0.0, 5.0), DVec3::new(1.0, 0.5, 0.0)),  // parallel to the plane
        (DVec3::new(0.0, 0.0, 1.0), DVec3::new(0.0, 0.0, 1.0)),  // from the surface, away
    ];
    let mut rng = Rng::new(11);
    while cases.len() < 400 {
        let target = tri.point(rng.f64() * 1.6 - 0.3, rng.f64() * 1.6 - 0.3);
        let origin = rng.vec_signed() * 6.0;
        cases.push((origin, target - origin));
    }
    for (k, (o, d)) in cases.iter().enumerate() {
        let base = system::solve(&tri, &Ray::new(*o, *d).unwrap());
        assert_no_garbage(&base, &format!("case {k}"));
        for e in SCALES {
            let ray = Ray::new(*o, *d * pow2(e)).unwrap();
            let s = system::solve(&tri, &ray);
            let what = format!("case {k}, d × 2^{e}");
            assert_no_garbage(&s, &what);
            assert_eq!(verdict(&s), verdict(&base), "{what}: {ray:?}\nbase {base:?}\nscaled {s:?}");
        }
    }
}

/// A scene scaled by `k` about the origin.
fn scaled(scene: &Scene, k: f64) -> Scene {
    let mut s = scene.clone();
    for v in &mut s.vertices {
        *v *= k;
    }
    s.bounds = s.bounds.map(|b| trisect::scene::Bounds { min: b.min * k, max: b.max * k });
    s
}

/// Rays whose direction has zero, tiny (subnormal) and huge components, from near and far,
/// against closed meshes at 1e-30, 1 and 1e90: the BVH agrees with brute force and every
/// system shows numbers. Rays outside the range are refused with a message instead.
#[test]
fn extreme_rays_agree_with_brute_force() {
    let cube = generated("cube.glb", GenKind::Cube);
    let ico = generated("icosphere.glb", GenKind::Icosphere { subdivisions: 1, radius: 1.0 });
    let scenes = [scaled(&cube, 1.0), scaled(&ico, 1.0), scaled(&cube, 1e-30), scaled(&ico, 1e90)];
    let magnitudes = [0.0, 5e-324, 1e-310, 1e-200, 1e-100, 1e-20, 1.0, 1e20, 1e100, 1e200, f64::MAX];
    let mut rng = Rng::new(23);
    let (mut cast, mut refused) = (0, 0);
    for scene in &scenes {
        let bvh = World::new(scene.clone());
        let size = scene.bounds.unwrap().diagonal();
        for k in 0..2000 {
            let mut d = DVec3::ZERO;
            for j in 0..3 {
                let m = magnitudes[(rng.u64() % magnitudes.len() as u64) as usize];
                d[j] = if rng.f64() < 0.5 { -m } else { m };
            }
            let origin = match k % 4 {
                0 => rng.vec_signed() * 0.4 * size,
                1 => rng.vec_signed() * 3.0 * size,
                2 => rng.vec_signed() * 1e20 * size,
                _ => rng.vec_signed() * 1e100,
            };
            let ray = match Ray::new(origin, d) {
                Ok(r) => r,
                Err(e) => {
                    let m = d.abs().max_element();
                    let out =
                        m == 0.0 || !(1e-100..=1e100).contains(&m) || origin.abs().max_element() > 1e100;
                    assert!(out, "refused a ray inside the range: {origin:?} {d:?}: {e}");
                    assert!(e.to_string().contains("zero") || e.to_string().contains("1e100"), "{e}");
                    refused += 1;
                    continue;
                }
            };
            cast += 1;
            assert_same_hit(scene, &bvh, &ray, &format!("ray {k}"));
            for i in 0..scene.len() {
                assert_no_garbage(
                    &system::solve(&scene.triangle(i), &ray),
                    &format!("ray {k}, triangle {i}"),
                );
            }
        }
    }
    assert!(cast > 2000 && refused > 1000, "{cast} rays cast, {refused} refused");
}

/// Rays exactly along every edge of a cube (from one end to the other, lying in two faces'
/// planes), through every vertex from outside, and in each face's plane: no NaN, and the
/// BVH agrees with brute force.
#[test]
fn rays_along_edges_through_vertices_and_in_planes() {
    let scene = generated("cube.glb", GenKind::Cube);
    let bvh = World::new(scene.clone());
    let mut rays = Vec::new();
    for t in &scene.triangles {
        for k in 0..3 {
            let (a, b) = (scene.vertices[t[k] as usize], scene.vertices[t[(k + 1) % 3] as usize]);
            rays.push(Ray::new(a, b - a).unwrap()); // along the edge, from its end
            rays.push(Ray::new(a - (b - a), b - a).unwrap()); // along its line, from before it
            rays.push(Ray::new((a + b) * 0.5, b - a).unwrap()); // from its midpoint
            rays.push(Ray::new(a * 3.0, a - a * 3.0).unwrap()); // through the vertex from outside
        }
        let (a, b, c) =
            (scene.vertices[t[0] as usize], scene.vertices[t[1] as usize], scene.vertices[t[2] as usize]);
        let inside = (a + b + c) / 3.0;
        rays.push(Ray::new(inside + (a - b) * 4.0, b - a).unwrap()); // in the face's plane
    }
    for (k, ray) in rays.iter().enumerate() {
        assert_same_hit(&scene, &bvh, ray, &format!("ray {k}"));
        for i in 0..scene.len() {
            assert_no_garbage(&system::solve(&scene.triangle(i), ray), &format!("ray {k}, triangle {i}"));
        }
    }
}

/// A line from far away along an axis through the centres of two cube faces: under
/// assignment rules all four triangles on those diagonals have the same |t| in f64 (1e20 ±
/// 0.5 rounds to 1e20), so the lowest index must win. The BVH pruned the traversal at the
/// first hit's distance from the entry point, which for such an origin is lost to
/// cancellation, and culled the tied triangles. (Found by the `rays` fuzz target.)
#[test]
fn far_origins_keep_ties() {
    let scene = generated("cube.glb", GenKind::Cube);
    let bvh = World::new(scene.clone());
    for (o, d) in [
        (DVec3::new(1e-20, 1e20, -0.0), DVec3::new(0.0, 5.0, -1e-300)),
        (DVec3::new(1e20, 0.0, 0.0), DVec3::new(-1.0, 0.0, 0.0)),
        (DVec3::new(0.0, 0.0, -1e18), DVec3::new(0.0, 0.0, 3.0)),
    ] {
        assert_same_hit(&scene, &bvh, &Ray::new(o, d).unwrap(), "far origin");
    }
}
