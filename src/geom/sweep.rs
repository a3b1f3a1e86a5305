//! The rotation sweep: β, γ, β + γ and t as d turns about the world y axis through r (the
//! animation's motion, and the ← → keys'), and the angles where a condition changes sign.
//!
//! Each of Cramer's determinants is linear in d: det A = (e × f)·d, det A_β = (b × f)·d,
//! det A_γ = (e × b)·d with e = a − b, f = a − c, b = a − r, while det A_t = (e × f)·b does not
//! depend on d at all. With d(θ) = R_y(θ)·d₀ each is P cos θ + Q sin θ + R, whose zeros are
//! found in closed form: β = 0, γ = 0 and β + γ = 1 where their numerators vanish, and where
//! det A does, d is parallel to the plane and t jumps through infinity (its sign flips).

use glam::DVec3;

use super::Triangle;

/// What changes sign at a transition.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Crossing {
    /// β = 0: the plane point crosses the line through c and a.
    Beta,
    /// γ = 0: it crosses the line through a and b.
    Gamma,
    /// β + γ = 1: it crosses the line through b and c.
    Sum,
    /// det A = 0: d is parallel to the plane; t goes through ±∞ and changes sign.
    Parallel,
}

impl Crossing {
    /// The short form, for a narrow list.
    pub fn short(self) -> &'static str {
        match self {
            Crossing::Beta => "β = 0 (ca)",
            Crossing::Gamma => "γ = 0 (ab)",
            Crossing::Sum => "β+γ = 1 (bc)",
            Crossing::Parallel => "d ∥ plane",
        }
    }

    /// How it is said beside its angle.
    pub fn label(self) -> &'static str {
        match self {
            Crossing::Beta => "β = 0 (line ca)",
            Crossing::Gamma => "γ = 0 (line ab)",
            Crossing::Sum => "β + γ = 1 (line bc)",
            Crossing::Parallel => "det A = 0 (d ∥ plane)",
        }
    }
}

/// An angle where a condition changes sign, and the verdict on either side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition {
    /// Degrees, in [0, 360).
    pub angle: f64,
    /// What changes sign there.
    pub crossing: Crossing,
    /// Hit just before and just after (under the sweep's rules).
    pub hit: (bool, bool),
}

/// The sweep of one triangle and ray origin, d turning about y from `base` (θ = 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The direction at θ = 0.
    pub base: DVec3,
    /// Linear forms of det A, det A_β, det A_γ in d, and det A_t.
    det: DVec3,
    beta: DVec3,
    gamma: DVec3,
    det_t: f64,
    /// Under the assignment's rules (t ≥ 0 not required).
    pub assignment: bool,
    /// Every transition in [0, 360), by angle.
    pub transitions: Vec<Transition>,
}

/// β, γ and t at one angle (`None` where det A = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Values {
    /// β.
    pub beta: f64,
    /// γ.
    pub gamma: f64,
    /// t.
    pub t: f64,
}

impl Values {
    /// Inside the triangle, and in front of r unless the assignment's rules are on.
    pub fn hit(&self, assignment: bool) -> bool {
        self.beta >= 0.0
            && self.gamma >= 0.0
            && self.beta + self.gamma <= 1.0
            && (assignment || self.t >= 0.0)
    }
}

impl Sweep {
    /// The sweep for `tri` seen from `origin`, d turning about y from `base`.
    pub fn new(tri: &Triangle, origin: DVec3, base: DVec3, assignment: bool) -> Sweep {
        let (e, f, b) = (tri.a - tri.b, tri.a - tri.c, tri.a - origin);
        let det = e.cross(f);
        let mut s = Sweep {
            base,
            det,
            beta: b.cross(f),
            gamma: e.cross(b),
            det_t: det.dot(b),
            assignment,
            transitions: Vec::new(),
        };
        let sum = s.det - s.beta - s.gamma;
        let mut found = Vec::new();
        for (form, crossing) in [
            (s.beta, Crossing::Beta),
            (s.gamma, Crossing::Gamma),
            (sum, Crossing::Sum),
            (s.det, Crossing::Parallel),
        ] {
            for angle in s.zeros(form) {
                found.push((angle, crossing));
            }
        }
        found.sort_by(|x, y| x.0.total_cmp(&y.0));
        // Just either side of it, far enough for the sign to show.
        const SIDE: f64 = 1e-6;
        s.transitions = found
            .into_iter()
            .map(|(angle, crossing)| {
                let at = |a: f64| s.at(a).is_some_and(|v| v.hit(assignment));
                Transition { angle, crossing, hit: (at(angle - SIDE), at(angle + SIDE)) }
            })
            .collect();
        s
    }

    /// d at `deg` degrees.
    pub fn dir(&self, deg: f64) -> DVec3 {
        rotate_y(self.base, deg)
    }

    /// β, γ and t at `deg` degrees, or `None` where d is parallel to the plane.
    pub fn at(&self, deg: f64) -> Option<Values> {
        let d = self.dir(deg);
        let det = self.det.dot(d);
        (det != 0.0 && det.is_finite()).then(|| Values {
            beta: self.beta.dot(d) / det,
            gamma: self.gamma.dot(d) / det,
            t: self.det_t / det,
        })
    }

    /// The next transition after `deg` (going round), if there is any.
    pub fn next_after(&self, deg: f64) -> Option<&Transition> {
        let deg = deg.rem_euclid(360.0);
        // Not the one it stands on.
        self.transitions.iter().find(|t| t.angle > deg + 1e-9).or(self.transitions.first())
    }

    /// The transition before `deg` (going round), if there is any.
    pub fn previous_before(&self, deg: f64) -> Option<&Transition> {
        let deg = deg.rem_euclid(360.0);
        self.transitions.iter().rev().find(|t| t.angle < deg - 1e-9).or(self.transitions.last())
    }

    /// The angles in [0, 360) where `w·d(θ)` changes sign: the zeros of P cos θ + Q sin θ + R
    /// that are not tangencies.
    fn zeros(&self, w: DVec3) -> Vec<f64> {
        let d0 = self.base;
        let (p, q, r) = (w.x * d0.x + w.z * d0.z, w.x * d0.z - w.z * d0.x, w.y * d0.y);
        let rho = p.hypot(q);
        if rho.is_nan() || rho <= 0.0 || !rho.is_finite() {
            return Vec::new();
        }
        let k = -r / rho;
        if k.is_nan() || k.abs() >= 1.0 {
            return Vec::new(); // no zero, or only a touch (no change of sign)
        }
        let (phi, spread) = (q.atan2(p), k.acos());
        [phi - spread, phi + spread].iter().map(|a| a.to_degrees().rem_euclid(360.0)).collect()
    }
}

/// `v` turned by `deg` degrees about y (as `DQuat::from_rotation_y`), its y kept exactly.
pub fn rotate_y(v: DVec3, deg: f64) -> DVec3 {
    let (s, c) = deg.to_radians().sin_cos();
    DVec3::new(c * v.x + s * v.z, v.y, c * v.z - s * v.x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{Ray, system};

    fn assignment() -> (Triangle, Ray) {
        let tri =
            Triangle::new(DVec3::new(-2.0, -2.0, 1.0), DVec3::new(2.0, -2.0, 1.0), DVec3::new(0.0, 2.0, 1.0));
        (tri, Ray::new(DVec3::new(0.0, -3.0, 2.0), DVec3::new(4.0, 4.0, 1.0)).unwrap())
    }

    /// The assignment's ray: the four angles of the issue, and the two where d is parallel.
    #[test]
    fn the_assignment_sweep() {
        let (tri, ray) = assignment();
        let s = Sweep::new(&tri, ray.origin, ray.dir, false);
        let angles: Vec<(String, Crossing)> =
            s.transitions.iter().map(|t| (format!("{:.2}", t.angle), t.crossing)).collect();
        let want = [
            ("2.61", Crossing::Beta),
            ("14.04", Crossing::Parallel),
            ("46.22", Crossing::Sum),
            ("90.00", Crossing::Gamma),
            ("118.07", Crossing::Gamma),
            ("161.86", Crossing::Beta),
            ("194.04", Crossing::Parallel),
            ("205.46", Crossing::Sum),
        ];
        assert_eq!(angles, want.map(|(a, c)| (a.to_string(), c)));
        // Under the assignment's rules (t ignored) the triangle is hit from 46.22° to 90° and
        // from 118.07° to 161.86°.
        let s = Sweep::new(&tri, ray.origin, ray.dir, true);
        let flips: Vec<String> =
            s.transitions.iter().filter(|t| t.hit.0 != t.hit.1).map(|t| format!("{:.2}", t.angle)).collect();
        assert_eq!(flips, ["46.22", "90.00", "118.07", "161.86"]);
        let s = Sweep::new(&tri, ray.origin, ray.dir, false);
        // At θ = 0 the values are the panel's: β = 1/8, γ = −5/4, t = −1.
        let v = s.at(0.0).unwrap();
        assert!(
            (v.beta - 0.125).abs() < 1e-12 && (v.gamma + 1.25).abs() < 1e-12 && (v.t + 1.0).abs() < 1e-12
        );
        assert_eq!(s.next_after(0.0).map(|t| format!("{:.2}", t.angle)), Some("2.61".into()));
        assert_eq!(s.previous_before(0.0).map(|t| t.crossing), s.transitions.last().map(|t| t.crossing));
    }

    /// Against the solver, for random triangles and rays: the sweep's values are the
    /// system's, and wherever β, γ, β + γ − 1 or det A changes sign between two nearby
    /// angles there is a transition of that kind between them, and no other.
    #[test]
    fn transitions_are_where_the_signs_change() {
        let mut rng = crate::rng::SplitMix64::new(31);
        for case in 0..200 {
            let v3 = |rng: &mut crate::rng::SplitMix64| {
                DVec3::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), rng.range(-2.0, 2.0))
            };
            let tri = Triangle::new(v3(&mut rng), v3(&mut rng), v3(&mut rng));
            let (origin, base) = (v3(&mut rng) * 2.0, v3(&mut rng));
            let s = Sweep::new(&tri, origin, base, false);
            let n = 720;
            let quantities = |deg: f64| {
                let sol = system::solve(&tri, &Ray::new(origin, s.dir(deg)).unwrap());
                (sol.det, sol.x)
            };
            let mut prev: Option<(f64, f64, Option<[f64; 3]>)> = None;
            for i in 0..=n {
                let deg = i as f64 * 360.0 / n as f64;
                let (det, x) = quantities(deg);
                if let (Some(x), Some(v)) = (x, s.at(deg)) {
                    let tol = 1e-6 * (1.0 + x[2].abs());
                    assert!(
                        (x[0] - v.beta).abs() < tol && (x[1] - v.gamma).abs() < tol,
                        "case {case} at {deg}"
                    );
                }
                if let Some((pdeg, pdet, px)) = prev {
                    let between = |c: Crossing| {
                        s.transitions
                            .iter()
                            .filter(|t| t.crossing == c && t.angle > pdeg && t.angle <= deg)
                            .count()
                    };
                    if pdet.signum() != det.signum() && pdet != 0.0 && det != 0.0 {
                        assert!(
                            between(Crossing::Parallel) % 2 == 1,
                            "case {case}: det A changes sign in ({pdeg}, {deg}]"
                        );
                    }
                    if let (Some(p), Some(x)) = (px, x)
                        && pdet.signum() == det.signum()
                        && between(Crossing::Parallel) == 0
                    {
                        let flips =
                            |a: f64, b: f64| (a < 0.0) != (b < 0.0) && a.abs() > 1e-9 && b.abs() > 1e-9;
                        if flips(p[0], x[0]) {
                            assert!(between(Crossing::Beta) % 2 == 1, "case {case}: β in ({pdeg}, {deg}]");
                        }
                        if flips(p[1], x[1]) {
                            assert!(between(Crossing::Gamma) % 2 == 1, "case {case}: γ in ({pdeg}, {deg}]");
                        }
                        if flips(p[0] + p[1] - 1.0, x[0] + x[1] - 1.0) {
                            assert!(between(Crossing::Sum) % 2 == 1, "case {case}: β + γ in ({pdeg}, {deg}]");
                        }
                    }
                }
                prev = Some((deg, det, x));
            }
            // And at each transition its quantity is zero.
            for t in &s.transitions {
                let d = s.dir(t.angle);
                let det = s.det.dot(d);
                let scale = s.det.length() * d.length()
                    + s.beta.length() * d.length()
                    + s.gamma.length() * d.length();
                let value = match t.crossing {
                    Crossing::Beta => s.beta.dot(d),
                    Crossing::Gamma => s.gamma.dot(d),
                    Crossing::Sum => det - s.beta.dot(d) - s.gamma.dot(d),
                    Crossing::Parallel => det,
                };
                assert!(value.abs() <= 1e-9 * scale.max(1e-300), "case {case}: {t:?} leaves {value}");
            }
        }
    }
}
