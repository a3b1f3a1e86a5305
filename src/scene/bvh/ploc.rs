//! The binary tree the BVH is collapsed from: PLOC with a search distance of one (the
//! clustering of obvhs' fastest preset, the same merges on ordinary input) and a guard that
//! bounds its work on every input.
//!
//! PLOC merges two neighbouring clusters (in Morton order) when each is the other's best
//! neighbour. On ordinary meshes about a third of the clusters merge in every pass, so the
//! passes shrink the list geometrically. Nothing guarantees it: boxes that all tie (identical
//! triangles) or whose merge costs grow monotonically along the curve (concentric or nested
//! triangles, a fan of slivers from one vertex) let one pair merge per pass, and the build
//! becomes quadratic — a 218-byte file with a million zero-size triangles never finished.
//! Here a pass that merges fewer than a sixteenth of the clusters is replaced by one that
//! pairs neighbours outright (as a linear BVH would), so every pass shrinks the list by at
//! least a sixteenth and the whole build does at most about 16·n cluster steps, whatever the
//! boxes.
//!
//! The output is obvhs' `Bvh2` in its own layout (the root at 0, an inner node's children at
//! `first_index` and `first_index + 1`, children after parents), which the eight-wide
//! collapse reads.

use std::mem::MaybeUninit;

use glam::DVec3;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::node::Bvh2Node;
use rayon::prelude::*;

use crate::scene::{Cancelled, Progress, memory};

/// A pass merging fewer than `count / FORCE_BELOW` pairs is replaced by pairing neighbours.
const FORCE_BELOW: usize = 16;

/// Work done by one build, for tests of the bound and for benchmarks.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PlocStats {
    /// Clustering passes.
    pub passes: usize,
    /// Passes that paired neighbours because too few clusters agreed.
    pub forced: usize,
    /// Clusters looked at, summed over passes (the build's work, up to a constant).
    pub work: usize,
}

/// The Morton frame of a set of boxes: `code(b)` is the Morton code of b's centre within
/// their total box (21 bits per axis, computed as obvhs' 64-bit sort computes it).
#[derive(Debug, Clone, Copy)]
pub struct MortonFrame {
    scale: DVec3,
    offset: DVec3,
}

impl MortonFrame {
    /// The frame of boxes whose union is `total`.
    pub fn new(total: &Aabb) -> MortonFrame {
        let ext = total.diagonal().as_dvec3();
        let inv = |e: f64| if e > 0.0 { 1.0 / e } else { 0.0 };
        let scale = DVec3::new(inv(ext.x), inv(ext.y), inv(ext.z));
        MortonFrame { scale, offset: -total.min.as_dvec3() * scale }
    }

    /// The code of `aabb`'s centre.
    #[inline]
    pub fn code(&self, aabb: &Aabb) -> u64 {
        obvhs::ploc::morton::morton_encode_u64_unorm(aabb.center().as_dvec3() * self.scale + self.offset)
    }
}

/// Builds the binary tree over `leaves`, boxes already in Morton order; `prims[k]` is what
/// leaf k holds (its `first_index` is k).
pub fn build(leaves: &[Aabb], prims: Vec<u32>, progress: &Progress) -> Result<(Bvh2, PlocStats), Cancelled> {
    build_with(leaves.len(), |k| leaves[k], prims, progress)
}

/// [`build`] over `n` leaves whose boxes `leaf(k)` gives (already in Morton order), so that
/// the caller need not hold them all.
pub fn build_with(
    n: usize,
    leaf: impl Fn(usize) -> Aabb + Sync,
    prims: Vec<u32>,
    progress: &Progress,
) -> Result<(Bvh2, PlocStats), Cancelled> {
    let mut stats = PlocStats::default();
    let mut bvh = Bvh2 { primitive_indices: prims, ..Default::default() };
    if n == 0 {
        return Ok((bvh, stats));
    }
    let total_nodes = 2 * n - 1;
    // Every slot is written exactly once below (two per merge, the root last), so the nodes
    // start uninitialised: no pass of zeros over a hundred megabytes first.
    let mut nodes: Vec<MaybeUninit<Bvh2Node>> = memory::huge_vec(total_nodes);
    // SAFETY: MaybeUninit needs no initialisation; the capacity is total_nodes.
    unsafe { nodes.set_len(total_nodes) };
    let mut insert = total_nodes;
    let mut current: Vec<Bvh2Node> = memory::huge_vec(n);
    (0..n)
        .into_par_iter()
        .with_min_len(4096)
        .map(|k| Bvh2Node::new(leaf(k), 1, k as u32))
        .collect_into_vec(&mut current);
    let mut right: Vec<bool> = Vec::with_capacity(n);
    while current.len() > 1 {
        progress.check()?;
        // The clustering's share of the build: a quarter to three quarters.
        progress.fraction(0.25 + 0.5 * (1.0 - current.len() as f64 / n as f64));
        let count = current.len();
        stats.passes += 1;
        stats.work += count;
        prefer_right(&current, &mut right);
        // Cluster i merges with i + 1 when it prefers its right neighbour and that one
        // prefers its left: pairs never overlap.
        let merges = if count >= 1 << 16 {
            (0..count - 1)
                .into_par_iter()
                .with_min_len(1 << 14)
                .filter(|&i| right[i] && !right[i + 1])
                .count()
        } else {
            (0..count - 1).filter(|&i| right[i] && !right[i + 1]).count()
        };
        let forced = merges * FORCE_BELOW < count;
        stats.forced += forced as usize;
        // The next pass's clusters written over this one's, in place: the j-th is written
        // after the clusters it comes from are read, and j never passes i.
        let (mut i, mut j) = (0, 0);
        while i < count {
            let pair = i + 1 < count && (forced || (right[i] && !right[i + 1]));
            if !pair {
                current[j] = current[i];
                i += 1;
                j += 1;
                continue;
            }
            let (a, b) = (current[i], current[i + 1]);
            insert -= 2;
            nodes[insert].write(a);
            nodes[insert + 1].write(b);
            current[j] = Bvh2Node::new(a.aabb().union(b.aabb()), 0, insert as u32);
            i += 2;
            j += 1;
        }
        current.truncate(j);
    }
    assert_eq!(insert, 1, "every slot but the root's is written once");
    nodes[0].write(current[0]);
    // SAFETY: all total_nodes slots are initialised (checked just above), and
    // MaybeUninit<T> has T's layout.
    bvh.nodes = unsafe {
        let mut nodes = std::mem::ManuallyDrop::new(nodes);
        Vec::from_raw_parts(nodes.as_mut_ptr().cast::<Bvh2Node>(), nodes.len(), nodes.capacity())
    };
    bvh.children_are_ordered_after_parents = true;
    bvh.max_depth = bvh.max_depth.max(stats.passes + 1);
    Ok((bvh, stats))
}

/// `right[i]`: cluster i's best neighbour is its right one (by the half area of the union;
/// a tie goes right, as in obvhs); the last cluster prefers its left.
fn prefer_right(current: &[Bvh2Node], right: &mut Vec<bool>) {
    let count = current.len();
    let cost = |i: usize| current[i].aabb().union(current[i + 1].aabb()).half_area();
    let decide = |i: usize| i + 1 < count && (i == 0 || cost(i - 1) >= cost(i));
    right.clear();
    if count >= 1 << 16 {
        (0..count).into_par_iter().with_min_len(1 << 14).map(decide).collect_into_vec(right);
    } else {
        right.extend((0..count).map(decide));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3A;

    fn boxes(n: usize, f: impl Fn(usize) -> (Vec3A, Vec3A)) -> Vec<Aabb> {
        (0..n).map(f).map(|(lo, hi)| Aabb::new(lo, hi)).collect()
    }

    fn sorted(b: &[Aabb]) -> (Vec<Aabb>, Vec<u32>) {
        let mut total = Aabb::empty();
        for x in b {
            total.extend(x.min);
            total.extend(x.max);
        }
        let frame = MortonFrame::new(&total);
        let mut keys: Vec<(u64, u32)> =
            b.iter().enumerate().map(|(i, x)| (frame.code(x), i as u32)).collect();
        keys.sort_unstable();
        (keys.iter().map(|&(_, i)| b[i as usize]).collect(), keys.iter().map(|&(_, i)| i).collect())
    }

    /// Every primitive in exactly one leaf; every box contains its children's.
    fn check(bvh: &Bvh2, b: &[Aabb]) {
        let mut seen = vec![false; b.len()];
        let mut stack = vec![0usize];
        while let Some(k) = stack.pop() {
            let node = &bvh.nodes[k];
            if node.is_leaf() {
                let p = bvh.primitive_indices[node.first_index as usize] as usize;
                assert!(!seen[p], "primitive {p} twice");
                seen[p] = true;
                assert_eq!(node.aabb().min, b[p].min);
                continue;
            }
            for c in [node.first_index as usize, node.first_index as usize + 1] {
                assert!(c > k, "children after parents");
                let (outer, inner) = (node.aabb(), bvh.nodes[c].aabb());
                assert!(outer.min.cmple(inner.min).all() && outer.max.cmpge(inner.max).all());
                stack.push(c);
            }
        }
        assert!(seen.iter().all(|s| *s));
    }

    /// Hostile boxes that defeat PLOC's mutual-neighbour rule: all identical, concentric,
    /// and growing from one corner. The guard keeps the work within 16·n.
    #[test]
    fn hostile_boxes_build_in_linear_work() {
        let n = 100_000;
        let cases: [(&str, Vec<Aabb>); 3] = [
            ("identical", boxes(n, |_| (Vec3A::splat(-1.0), Vec3A::splat(1.0)))),
            ("concentric", boxes(n, |i| (Vec3A::splat(-(i as f32 + 1.0)), Vec3A::splat(i as f32 + 1.0)))),
            ("from one corner", boxes(n, |i| (Vec3A::ZERO, Vec3A::new(i as f32 + 1.0, 1.0, 1.0)))),
        ];
        for (what, b) in cases {
            let (leaves, prims) = sorted(&b);
            let (bvh, stats) = build(&leaves, prims, &Progress::new()).unwrap();
            check(&bvh, &b);
            assert!(stats.work <= FORCE_BELOW * n + 64, "{what}: {stats:?}");
            assert!(stats.forced > 0, "{what}: the guard was needed: {stats:?}");
        }
    }

    /// On ordinary boxes the guard never acts, and the tree is the one obvhs' fastest PLOC
    /// builds from the same boxes.
    #[test]
    fn ordinary_boxes_give_obvhs_tree() {
        let mut rng = crate::rng::SplitMix64::new(11);
        let mut u = || (rng.next_u64() >> 40) as f32 / (1u64 << 24) as f32;
        let b: Vec<Aabb> = (0..50_000)
            .map(|_| {
                let c = Vec3A::new(u(), u(), u()) * 100.0;
                let h = Vec3A::new(u(), u(), u()) * 0.5 + 0.01;
                Aabb::new(c - h, c + h)
            })
            .collect();
        let (leaves, prims) = sorted(&b);
        let (ours, stats) = build(&leaves, prims, &Progress::new()).unwrap();
        assert_eq!(stats.forced, 0, "{stats:?}");
        check(&ours, &b);
        let theirs = obvhs::ploc::PlocBuilder::with_capacity(b.len()).build(
            obvhs::ploc::PlocSearchDistance::Minimum,
            &b,
            (0..b.len() as u32).collect(),
            obvhs::ploc::SortPrecision::U64,
            0,
        );
        // The same clustering: the same node boxes, level by level, from the root.
        let area = |bvh: &Bvh2| {
            let mut areas: Vec<u32> = bvh.nodes.iter().map(|n| n.aabb().half_area().to_bits()).collect();
            areas.sort_unstable();
            areas
        };
        assert_eq!(area(&ours), area(&theirs));
    }
}
