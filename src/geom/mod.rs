//! Geometry in f64: rays, triangles and the 3×3 system that decides a hit.
//!
//! The maths contract (README "Conventions"): a ray is `r + t·d` with `d` kept exactly as
//! given, a triangle is `(a, b, c)` in index order, and the system is
//! `A = [a−b | a−c | d]`, `b = a − r`, solved for `x = [β, γ, t]`.

pub mod camera;
pub mod mt;
pub mod parse;
pub mod sweep;
pub mod system;

pub use camera::Camera;
pub use parse::parse_vec3;
pub use system::{Conditions, Solution, Status, Step, System};

use glam::DVec3;

/// Which hits count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Rules {
    /// Ignore t ≥ 0, as the assignment did: the closest hit along the whole line (smallest
    /// |t|) counts.
    pub assignment: bool,
}

/// Why a ray was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RayError {
    /// The origin has a NaN or infinite component.
    #[error("ray origin {0} is not finite")]
    NonFiniteOrigin(String),
    /// The direction has a NaN or infinite component.
    #[error("ray direction {0} is not finite")]
    NonFiniteDirection(String),
    /// The direction is the zero vector (or so small that its square underflows).
    #[error("ray direction {0} is zero: a ray needs a direction")]
    ZeroDirection(String),
    /// The origin has a component beyond ±[`RAY_LIMIT`].
    #[error("ray origin {0} is too far out: each component must be within ±1e100")]
    OriginOutOfRange(String),
    /// The direction has a component beyond ±[`RAY_LIMIT`], or all below 1/[`RAY_LIMIT`].
    #[error("ray direction {0} is out of range: its largest component must be in 1e-100..1e100")]
    DirectionOutOfRange(String),
}

/// The range of a ray's numbers: origin components within ±1e100, and a direction whose
/// largest component lies between 1e-100 and 1e100. The loader bounds world coordinates by
/// the same number, so that every product and quotient of the 3×3 system (det A, the
/// eliminated entries, t, the error bounds) stays well inside f64's range: no infinity and
/// no NaN.
pub const RAY_LIMIT: f64 = 1e100;

/// A ray `r + t·d`.
///
/// Invariants: `origin` and `dir` are finite and within [`RAY_LIMIT`]'s range, and `dir` is
/// not zero. `dir` is never normalised,
/// so `t` is measured in units of `dir` (as in the assignment); `t·|dir|` is the distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// r, world space, metres.
    pub origin: DVec3,
    /// d, world space; its length is the unit of t.
    pub dir: DVec3,
}

impl Ray {
    /// Builds a ray, refusing a non-finite origin and a zero or non-finite direction, and
    /// numbers outside [`RAY_LIMIT`]'s range.
    pub fn new(origin: DVec3, dir: DVec3) -> Result<Ray, RayError> {
        if !origin.is_finite() {
            return Err(RayError::NonFiniteOrigin(fmt_vec(origin)));
        }
        if !dir.is_finite() {
            return Err(RayError::NonFiniteDirection(fmt_vec(dir)));
        }
        // A direction whose largest component is zero is the zero vector; tiny but non-zero
        // directions are fine because every test below is scale-invariant.
        let size = dir.abs().max_element();
        if size == 0.0 {
            return Err(RayError::ZeroDirection(fmt_vec(dir)));
        }
        if origin.abs().max_element() > RAY_LIMIT {
            return Err(RayError::OriginOutOfRange(fmt_vec(origin)));
        }
        if !(1.0 / RAY_LIMIT..=RAY_LIMIT).contains(&size) {
            return Err(RayError::DirectionOutOfRange(fmt_vec(dir)));
        }
        Ok(Ray { origin, dir })
    }

    /// The point `r + t·d`.
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + self.dir * t
    }
}

fn fmt_vec(v: DVec3) -> String {
    crate::fmt::vec_short(v)
}

/// A triangle `(a, b, c)` in world space, vertices in the order of its indices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triangle {
    /// First vertex.
    pub a: DVec3,
    /// Second vertex.
    pub b: DVec3,
    /// Third vertex.
    pub c: DVec3,
}

impl Triangle {
    /// A triangle from its three vertices.
    pub fn new(a: DVec3, b: DVec3, c: DVec3) -> Triangle {
        Triangle { a, b, c }
    }

    /// The centroid `(a + b + c) / 3`.
    pub fn centroid(&self) -> DVec3 {
        (self.a + self.b + self.c) / 3.0
    }

    /// The point `a + β(b − a) + γ(c − a)`.
    pub fn point(&self, beta: f64, gamma: f64) -> DVec3 {
        self.a + (self.b - self.a) * beta + (self.c - self.a) * gamma
    }

    /// The (unnormalised) normal `(b − a) × (c − a)`; zero for a degenerate triangle.
    pub fn normal(&self) -> DVec3 {
        (self.b - self.a).cross(self.c - self.a)
    }

    /// Twice the area relative to the product of two edge lengths: the sine of the angle at
    /// `a`. Zero for a degenerate triangle (collinear or repeated vertices).
    pub fn sine_at_a(&self) -> f64 {
        let e1 = self.b - self.a;
        let e2 = self.c - self.a;
        let denom = e1.length() * e2.length();
        if denom == 0.0 || !denom.is_finite() {
            return 0.0;
        }
        e1.cross(e2).length() / denom
    }
}
