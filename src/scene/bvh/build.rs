//! Building the BVH: the triangles it holds (degenerate ones out, duplicates once), the
//! binary tree ([`super::ploc`], or one of obvhs' presets), its collapse to eight-wide
//! nodes, and the slot-ordered copies a query reads.

use glam::{DVec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
use obvhs::ploc::PlocBuilder;
use rayon::prelude::*;

use super::leaf::{self, Block};
use super::{BuildStats, Bvh, Duplicates, Frame, PAD, ploc, release_free_memory, to_f32, walk, wide};
use crate::scene::{Cancelled, Progress, Scene, memory};

/// obvhs build presets, fastest build first (slower traversal) to best traversal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BuildQuality {
    /// PLOC with the minimal search, no reinsertion (the default: on the 1.3M-triangle
    /// icosphere, once collapsed to eight-wide nodes, it casts as fast as the others within
    /// the noise and builds about a quarter faster than the next).
    #[default]
    Fastest,
    /// Minimal search, a little reinsertion.
    VeryFast,
    /// Low search, some reinsertion.
    Fast,
    /// Medium search and reinsertion.
    Medium,
}

impl BuildQuality {
    fn params(self) -> BvhBuildParams {
        match self {
            BuildQuality::Fastest => BvhBuildParams::fastest_build(),
            BuildQuality::VeryFast => BvhBuildParams::very_fast_build(),
            BuildQuality::Fast => BvhBuildParams::fast_build(),
            BuildQuality::Medium => BvhBuildParams::medium_build(),
        }
    }
}

impl Bvh {
    /// Builds the BVH and renumbers the scene's vertices in the order the BVH's leaves first
    /// use them, so that a candidate's three f64 vertices — and its neighbours' — are close in
    /// memory. Triangle numbering, origins and every vertex position are unchanged; only the
    /// internal vertex indices move. (Only [`crate::scene::World`] builds one.)
    pub(in crate::scene) fn build_localized(
        scene: &mut Scene,
        quality: BuildQuality,
        progress: &Progress,
    ) -> Result<Bvh, Cancelled> {
        let mut bvh = Bvh::build_impl(scene, quality, progress)?;
        let n = scene.vertices.len();
        let mut new_index = vec![u32::MAX; n];
        let mut next = 0u32;
        for m in &bvh.verts {
            for &v in m {
                let slot = &mut new_index[v as usize];
                if *slot == u32::MAX {
                    *slot = next;
                    next += 1;
                }
            }
        }
        for slot in new_index.iter_mut().filter(|s| **s == u32::MAX) {
            *slot = next;
            next += 1;
        }
        let mut vertices = memory::huge_vec(n);
        vertices.resize(n, DVec3::ZERO);
        for (old, &new) in new_index.iter().enumerate() {
            vertices[new as usize] = scene.vertices[old];
        }
        scene.vertices = vertices;
        let remap = |t: &mut [u32; 3]| *t = t.map(|v| new_index[v as usize]);
        scene.triangles.par_iter_mut().with_min_len(4096).for_each(remap);
        bvh.verts.par_iter_mut().with_min_len(4096).for_each(remap);
        release_free_memory();
        Ok(bvh)
    }

    fn build_impl(scene: &Scene, quality: BuildQuality, progress: &Progress) -> Result<Bvh, Cancelled> {
        let frame = Frame::of(scene.bounds);
        let pack = |t: &[u32; 3]| t.map(|v| to_f32(frame.point(scene.vertices[v as usize])));
        let pad = Vec3A::splat(PAD);
        let aabb_of = |t: &[u32; 3]| {
            let [a, b, c] = pack(t).map(Vec3A::from_array);
            Aabb::new(a.min(b).min(c) - pad, a.max(b).max(c) + pad)
        };
        let start = std::time::Instant::now();
        let (entries, dups, degenerate) = entries(scene, &frame, &aabb_of);
        progress.check()?;
        progress.fraction(0.25);
        let mut stats = BuildStats { degenerate, duplicates: dups.members.len(), ..Default::default() };
        // The leaves' boxes, made where they are needed (PLOC's first clusters) rather than
        // held as a list beside them.
        let leaf = |k: usize| aabb_of(&scene.triangles[entries[k] as usize]);
        let tree = if entries.is_empty() {
            wide::Tree::default()
        } else {
            let slots = (0..entries.len() as u32).collect();
            let bvh2 = match quality {
                BuildQuality::Fastest => {
                    let (bvh2, ploc) = ploc::build_with(entries.len(), leaf, slots, progress)?;
                    stats.ploc = ploc;
                    bvh2
                }
                other => {
                    let params = other.params();
                    let leaves: Vec<Aabb> =
                        (0..entries.len()).into_par_iter().with_min_len(4096).map(leaf).collect();
                    let mut bvh2 = PlocBuilder::with_capacity(leaves.len()).build(
                        params.ploc_search_distance,
                        &leaves,
                        slots,
                        params.sort_precision,
                        params.search_depth_threshold,
                    );
                    ReinsertionOptimizer::default().run(&mut bvh2, params.reinsertion_batch_ratio, None);
                    bvh2
                }
            };
            progress.check()?;
            progress.fraction(0.75);
            let n = bvh2.primitive_indices.len();
            // Room for a node per four triangles, more than a collapsed tree usually needs
            // (one per nine on the icosphere); the vector grows if a tree needs more.
            let mut tree =
                wide::Tree::collapse(&bvh2, memory::huge_vec(n / 4 + 1), Vec::with_capacity(n + n / 2));
            tree.order
                .par_iter_mut()
                .with_min_len(4096)
                .filter(|slot| **slot != leaf::EMPTY)
                .for_each(|slot| *slot = entries[*slot as usize]);
            tree
        };
        stats.core = start.elapsed();
        progress.check()?;
        progress.fraction(0.9);
        // Traversal hands us blocks; everything a candidate needs is stored by slot, so a
        // leaf's triangles are read from consecutive memory.
        let order = tree.order;
        let mut blocks = memory::huge_vec(order.len() / 4);
        order
            .par_chunks(4)
            .with_min_len(1024)
            .map(|ids| {
                let mut b = Block::UNUSED;
                for (lane, &id) in ids.iter().enumerate().filter(|(_, id)| **id != leaf::EMPTY) {
                    b.set(lane, id, pack(&scene.triangles[id as usize]));
                }
                b
            })
            .collect_into_vec(&mut blocks);
        // A leaf of several blocks (not one the builders make) flags all but its last.
        for node in &tree.nodes {
            for lane in (0..8).filter(|&lane| node.count[lane] > 1) {
                let first = (node.child[lane] & !wide::LEAF) as usize;
                for b in &mut blocks[first..first + node.count[lane] as usize - 1] {
                    b.ids[3] |= leaf::MORE;
                }
            }
        }
        let mut verts = memory::huge_vec(order.len());
        order
            .par_iter()
            .with_min_len(4096)
            .map(|&i| if i == leaf::EMPTY { [0; 3] } else { scene.triangles[i as usize] })
            .collect_into_vec(&mut verts);
        let nodes = tree.nodes;
        let (lo, hi) = match scene.bounds {
            Some(b) => {
                let pad = 2.0 * PAD as f64;
                (frame.point(b.min) - pad, frame.point(b.max) + pad)
            }
            None => (DVec3::ONE, -DVec3::ONE),
        };
        Ok(Bvh { nodes, blocks, verts, frame, lo, hi, wide: walk::available(), dups, stats })
    }
}

/// The triangles the BVH holds, in Morton order of their boxes: all but the degenerate ones
/// (two vertices exactly equal, so a column of A is zero or two are equal: the f64 system is
/// singular for every ray, and the triangle can never be hit) and but the duplicates of
/// another. Also the duplicates and the number of degenerate triangles left out.
///
/// Sorting by (Morton code, a hash of the f64 vertices, index) puts identical triangles next
/// to each other with the lowest index first, so one pass finds them.
fn entries(
    scene: &Scene,
    frame: &Frame,
    aabb_of: &(impl Fn(&[u32; 3]) -> Aabb + Sync),
) -> (Vec<u32>, Duplicates, usize) {
    let total = match scene.bounds {
        Some(b) => {
            let pad = Vec3A::splat(PAD);
            let lo = Vec3A::from_array(to_f32(frame.point(b.min))) - pad;
            let hi = Vec3A::from_array(to_f32(frame.point(b.max))) + pad;
            Aabb::new(lo, hi)
        }
        None => return (Vec::new(), Duplicates::default(), 0),
    };
    let morton = ploc::MortonFrame::new(&total);
    // (Morton code, 32 bits of the vertex hash, index) packed into one integer, so that the
    // sort compares one number.
    let mut keys: Vec<u128> = scene
        .triangles
        .par_iter()
        .enumerate()
        .with_min_len(4096)
        .filter_map(|(i, t)| {
            let [a, b, c] = t.map(|v| scene.vertices[v as usize]);
            if a == b || b == c || a == c {
                return None;
            }
            let code = morton.code(&aabb_of(t)) as u128;
            Some(code << 64 | (vertex_hash([a, b, c]) as u128 & 0xFFFF_FFFF) << 32 | i as u128)
        })
        .collect();
    let degenerate = scene.len() - keys.len();
    keys.par_sort_unstable();
    let same = |i: u32, j: u32| {
        let (s, t) = (scene.triangles[i as usize], scene.triangles[j as usize]);
        (0..3).all(|k| {
            let bits = |v: u32| scene.vertices[v as usize].to_array().map(f64::to_bits);
            bits(s[k]) == bits(t[k])
        })
    };
    let mut kept = Vec::with_capacity(keys.len());
    let mut pairs = Vec::new();
    let mut rep = u32::MAX;
    for (k, &key) in keys.iter().enumerate() {
        let id = key as u32;
        if k > 0 && keys[k - 1] >> 32 == key >> 32 && same(rep, id) {
            pairs.push((rep, id));
            continue;
        }
        rep = id;
        kept.push(id);
    }
    (kept, Duplicates::from_pairs(pairs), degenerate)
}

/// A hash of a triangle's f64 vertex bits (only ever compared with `==` before the vertices
/// themselves are).
fn vertex_hash(v: [DVec3; 3]) -> u64 {
    let mut h = 0x243F_6A88_85A3_08D3u64;
    for p in v {
        for x in p.to_array() {
            h = (h.rotate_left(23) ^ x.to_bits()).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        }
    }
    h ^ (h >> 29)
}
