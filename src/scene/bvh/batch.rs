//! Many rays at once: walked in interleaved groups on every core.

use rayon::prelude::*;

use super::query::Scratch;
use super::{Bvh, Hit, Rules};
use crate::geom::Ray;
use crate::scene::Scene;

/// How many rays [`Bvh::cast_many`] walks together on one thread.
const GROUP: usize = 32;

impl Bvh {
    /// Casts many rays in parallel; results in input order. Each thread walks groups of
    /// `GROUP` rays interleaved (one waits for memory while the others work); each result is
    /// the same as `closest_hit`'s.
    ///
    /// The rays are walked in the order given. Sorting them by a Morton key of origin and
    /// direction first (as an earlier version did) no longer pays now that the interleaved
    /// walks request what they read ahead: on the 1.3M-triangle icosphere, one core, it cost
    /// 0.14 s per million incoherent rays and 0.15 s per million camera rays in scan order,
    /// and gained 5 % only on camera rays shuffled at random.
    pub fn cast_many(&self, scene: &Scene, rays: &[Ray], rules: Rules) -> Vec<Option<Hit>> {
        let mut hits = vec![None; rays.len()];
        hits.par_chunks_mut(GROUP)
            .zip(rays.par_chunks(GROUP))
            .with_min_len(32)
            .for_each_init(Scratch::default, |scratch, (out, group)| {
                self.closest_group(scene, group, rules, None, out, scratch)
            });
        hits
    }
}
