//! Möller–Trumbore (1997), the intersection test most ray tracers use, in f64: a second
//! derivation of the same hit, for the walkthrough's convention translator and as an oracle.
//!
//! With e1 = b − a, e2 = c − a, P = d × e2, Q = (r − a) × e1 and det = e1·P, it gives
//! u = (r − a)·P / det, v = d·Q / det and t = e2·Q / det. Its (u, v) are this system's
//! (β, γ), and its det is −det A: e1·(d × e2) = −det[e1 | e2 | d], and det[e1 | e2 | d] =
//! det A because negating both edge columns of A = [a−b | a−c | d] leaves it unchanged.

use super::{Ray, Triangle};

/// Möller–Trumbore's numbers for one ray and triangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mt {
    /// e1·(d × e2) = −det A.
    pub det: f64,
    /// Distance along the ray, in units of d.
    pub t: f64,
    /// The weight of b (= β).
    pub u: f64,
    /// The weight of c (= γ).
    pub v: f64,
}

/// Möller–Trumbore on `tri` and `ray`, two-sided, with no inside test (u, v and t are
/// returned whatever their signs); `None` when its determinant is zero or not finite (the
/// ray is parallel to the plane, or the triangle is degenerate).
pub fn intersect(tri: &Triangle, ray: &Ray) -> Option<Mt> {
    let e1 = tri.b - tri.a;
    let e2 = tri.c - tri.a;
    let p = ray.dir.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = ray.origin - tri.a;
    let q = s.cross(e1);
    Some(Mt { det, t: e2.dot(q) * inv, u: s.dot(p) * inv, v: ray.dir.dot(q) * inv })
}
