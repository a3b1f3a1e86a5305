//! Many rays at once: sorted for coherence, walked in interleaved groups on every core.

use rayon::prelude::*;

use super::{Bvh, Hit, Rules};
use crate::geom::Ray;
use crate::scene::Scene;

/// How many rays [`Bvh::cast_many`] walks together on one thread.
const GROUP: usize = 32;

impl Bvh {
    /// Casts many rays in parallel; results in input order. The rays are cast sorted by a
    /// Morton key of their origin and direction, so that neighbours in the order visit
    /// similar nodes and the caches stay warm, in groups of `GROUP` whose walks each
    /// thread interleaves (one waits for memory while the others work); each result is the
    /// same as `closest_hit`'s.
    pub fn cast_many(&self, scene: &Scene, rays: &[Ray], rules: Rules) -> Vec<Option<Hit>> {
        let cast = |rays: &[Ray]| {
            let mut hits = vec![None; rays.len()];
            hits.par_chunks_mut(GROUP).zip(rays.par_chunks(GROUP)).with_min_len(32).for_each(
                |(out, group)| {
                    self.closest_group(scene, group, rules, None, out);
                },
            );
            hits
        };
        if rays.len() < 4096 {
            return cast(rays);
        }
        let mut order: Vec<(u64, u32)> =
            rays.par_iter().enumerate().map(|(i, r)| (self.coherence_key(r), i as u32)).collect();
        order.par_sort_unstable();
        // The rays copied in that order (a gather whose reads do not wait on each other), so
        // that the walks read them from consecutive memory.
        let sorted: Vec<Ray> = order.par_iter().with_min_len(4096).map(|&(_, i)| rays[i as usize]).collect();
        let hits = cast(&sorted);
        drop(sorted);
        let mut out = vec![None; rays.len()];
        for (&(_, i), h) in order.iter().zip(hits) {
            out[i as usize] = h;
        }
        out
    }

    /// Interleaved bits of the ray's origin (in the normalised frame) and direction: rays
    /// close in both get close keys.
    fn coherence_key(&self, r: &Ray) -> u64 {
        let o = self.frame.point(r.origin);
        let d = r.dir.normalize_or_zero();
        // 10 bits per origin axis over [−4, 4], 10 bits per direction axis over [−1, 1].
        let q = |v: f64, lo: f64, hi: f64| (((v - lo) / (hi - lo)).clamp(0.0, 1.0) * 1023.0) as u64;
        let mut key = 0u64;
        let coords = [
            q(d.x, -1.0, 1.0),
            q(d.y, -1.0, 1.0),
            q(d.z, -1.0, 1.0),
            q(o.x, -4.0, 4.0),
            q(o.y, -4.0, 4.0),
            q(o.z, -4.0, 4.0),
        ];
        for bit in (0..10).rev() {
            for c in coords {
                key = (key << 1) | ((c >> bit) & 1);
            }
        }
        key
    }
}
