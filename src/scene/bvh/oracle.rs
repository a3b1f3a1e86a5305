//! The oracle every BVH query is tested against: every triangle's f64 system, the same
//! choice rule.

use super::query::Best;
use super::{Hit, Rules};
use crate::geom::{Ray, system};
use crate::scene::{Scene, TriangleMask};

/// The reference for [`Bvh::closest_hit`](super::Bvh::closest_hit): every triangle not in
/// `hidden`, its f64 system, the same choice rule.
pub fn brute_force(scene: &Scene, ray: &Ray, rules: Rules, hidden: Option<&TriangleMask>) -> Option<Hit> {
    let mut best = Best::default();
    for id in 0..scene.len() {
        if hidden.is_some_and(|m| m.contains(id)) {
            continue;
        }
        let s = system::solve_quiet(&scene.triangle(id), ray);
        let (Some(x), Some(c)) = (s.x, s.conditions) else { continue };
        if !c.hit(rules.assignment) {
            continue;
        }
        let key = if rules.assignment { x[2].abs() } else { x[2] };
        best.offer(key, Hit { triangle: id, t: x[2], beta: x[0], gamma: x[1] });
    }
    best.winner()
}
