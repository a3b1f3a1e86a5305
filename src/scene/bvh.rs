//! The acceleration structure: closest hit as `Option<Hit>` with our triangle ids.
//!
//! obvhs builds a binary PLOC tree, which [`wide`] collapses into eight-wide nodes and walks;
//! the triangles are stored in the tree's slot order, which nothing outside this module
//! sees. The BVH works in f32 in a normalised frame (the scene's
//! bounds mapped to about [−1, 1]³ by a power-of-two scale, so any scene from 1e−20 to 1e20
//! metres fits f32 well). Its tests are conservative — padded boxes and a triangle filter
//! that only rejects what its own rounding-error bound proves to be a miss — and every
//! candidate is decided by the f64 system, so the result is exactly the brute-force one:
//!
//! * the hit is the smallest t (t ≥ 0 within rounding, or smallest |t| under assignment
//!   rules) among triangles whose f64 system says hit;
//! * triangles whose t is within a relative 1e−12 of that minimum tie, and the lowest
//!   triangle index wins.

use std::time::Duration;

use glam::{DVec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
use obvhs::ploc::PlocBuilder;
use rayon::prelude::*;

use super::wide::{self, WalkRay};
use super::{Bounds, Scene, TriangleMask, pages, ploc};
use crate::geom::{Ray, system};

/// A closest hit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Global triangle index.
    pub triangle: usize,
    /// Ray parameter, in units of d (not a distance unless |d| = 1).
    pub t: f64,
    /// Barycentric β (weight of b), re-solved in f64.
    pub beta: f64,
    /// Barycentric γ (weight of c), re-solved in f64.
    pub gamma: f64,
}

/// Which hits count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Rules {
    /// Ignore t ≥ 0, as the assignment did: the closest hit along the whole line (smallest
    /// |t|) counts.
    pub assignment: bool,
}

/// Box padding and triangle-filter slack in the normalised frame (scene ≈ [−1, 1]³).
const PAD: f32 = 1.0 / 32768.0;
/// Absolute error bound of a projected coordinate in the triangle filter (normalised frame,
/// coordinates ≤ 2.5 in magnitude): 64 f32 roundoffs, far above the handful that occur.
const FILTER_E: f32 = 64.0 * (f32::EPSILON / 2.0) * 2.5;
/// Relative tie tolerance on t.
const TIE: f64 = 1e-12;

/// A triangle in the normalised frame, f32, in BVH order.
#[derive(Debug, Clone, Copy)]
struct Packed {
    v: [[f32; 3]; 3],
}

/// The walk's ray of a query, with the parameter it starts at and the length of the world
/// direction (t = (t0 + s)·scale / len).
struct TraversalRay {
    ob: WalkRay,
    t0: f64,
    len: f64,
}

/// How many rays [`Bvh::cast_many`] walks together on one thread.
const GROUP: usize = 32;

/// What a closest-hit walk's leaf test needs: the conservative filter, the walk's start
/// (`t0`) and the world direction's length, which half-line it walks, and which of the
/// group's rays it serves.
struct Pass {
    filter: Filter,
    t0: f64,
    len: f64,
    backwards: bool,
    query: usize,
}

/// What a candidate needs besides its f32 copy: the triangle's id and vertex indices (so
/// that the f64 vertices are fetched without going through the scene's triangle table).
#[derive(Debug, Clone, Copy)]
struct Meta {
    id: u32,
    v: [u32; 3],
}

/// Maps world space to the BVH's normalised frame: `p' = (p − center) · inv_scale`.
#[derive(Debug, Clone, Copy)]
struct Frame {
    center: DVec3,
    scale: f64,
}

impl Frame {
    fn of(bounds: Option<Bounds>) -> Frame {
        let Some(b) = bounds else { return Frame { center: DVec3::ZERO, scale: 1.0 } };
        let half = ((b.max - b.min) * 0.5).max_element();
        // A power of two at or above the half-extent: exact to apply, keeps coordinates ≤ 1.
        let scale = if half > 0.0 && half.is_finite() { 2f64.powi(half.log2().ceil() as i32) } else { 1.0 };
        Frame { center: b.center(), scale }
    }

    fn point(&self, p: DVec3) -> DVec3 {
        (p - self.center) / self.scale
    }
}

/// The acceleration structure over a scene's triangles.
pub struct Bvh {
    nodes: Vec<wide::Node>,
    tris: Vec<Packed>,
    meta: Vec<Meta>,
    frame: Frame,
    /// Padded bounds in the normalised frame.
    lo: DVec3,
    hi: DVec3,
    /// Node tests take eight lanes of AVX2 (found at run time) rather than a portable loop.
    wide: bool,
    /// Triangles found through an identical lower-numbered one.
    dups: Duplicates,
    stats: BuildStats,
}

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

/// Build timings and work, for benchmarks, tests of the bound and the progress line.
#[derive(Debug, Clone, Copy, Default)]
pub struct BuildStats {
    /// Time of the tree itself (the triangles it holds found, the binary tree, our collapse to
    /// eight-wide).
    pub core: Duration,
    /// The binary tree's work ([`ploc`]; zero for obvhs' presets).
    pub ploc: ploc::PlocStats,
    /// Degenerate triangles (two equal vertices) left out: no ray can hit them.
    pub degenerate: usize,
    /// Triangles left out as exact duplicates of a lower-numbered one, found through it.
    pub duplicates: usize,
}

fn to_f32(p: DVec3) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

impl Bvh {
    /// Builds the BVH over every triangle of `scene`.
    pub fn build(scene: &Scene) -> Bvh {
        Bvh::build_with_stats(scene).0
    }

    /// Builds the BVH and renumbers the scene's vertices in the order the BVH's leaves first
    /// use them, so that a candidate's three f64 vertices — and its neighbours' — are close in
    /// memory. Triangle numbering, origins and every vertex position are unchanged; only the
    /// internal vertex indices move. What the viewer and `cast` use.
    pub fn build_localized(scene: &mut Scene) -> Bvh {
        let mut bvh = Bvh::build(scene);
        let n = scene.vertices.len();
        let mut new_index = vec![u32::MAX; n];
        let mut next = 0u32;
        for m in &bvh.meta {
            for &v in &m.v {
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
        let mut vertices = pages::huge_vec(n);
        vertices.resize(n, DVec3::ZERO);
        for (old, &new) in new_index.iter().enumerate() {
            vertices[new as usize] = scene.vertices[old];
        }
        scene.vertices = vertices;
        let remap = |t: &mut [u32; 3]| *t = t.map(|v| new_index[v as usize]);
        scene.triangles.par_iter_mut().with_min_len(4096).for_each(remap);
        bvh.meta.par_iter_mut().with_min_len(4096).for_each(|m| remap(&mut m.v));
        release_free_memory();
        bvh
    }

    /// Builds with a chosen obvhs preset (for benchmarks comparing build time and traversal).
    pub fn build_with(scene: &Scene, quality: BuildQuality) -> Bvh {
        Bvh::build_impl(scene, quality).0
    }

    /// Builds and reports timings.
    pub fn build_with_stats(scene: &Scene) -> (Bvh, BuildStats) {
        Bvh::build_impl(scene, BuildQuality::default())
    }

    fn build_impl(scene: &Scene, quality: BuildQuality) -> (Bvh, BuildStats) {
        let frame = Frame::of(scene.bounds);
        let pack = |t: &[u32; 3]| Packed { v: t.map(|v| to_f32(frame.point(scene.vertices[v as usize]))) };
        let pad = Vec3A::splat(PAD);
        let aabb_of = |t: &[u32; 3]| {
            let p = pack(t);
            let [a, b, c] = p.v.map(Vec3A::from_array);
            Aabb::new(a.min(b).min(c) - pad, a.max(b).max(c) + pad)
        };
        let start = std::time::Instant::now();
        let (entries, dups, degenerate) = entries(scene, &frame, &aabb_of);
        let leaves: Vec<Aabb> =
            entries.par_iter().with_min_len(4096).map(|&id| aabb_of(&scene.triangles[id as usize])).collect();
        let mut stats = BuildStats { degenerate, duplicates: dups.members.len(), ..Default::default() };
        let tree = if leaves.is_empty() {
            wide::Tree::default()
        } else {
            let slots = (0..leaves.len() as u32).collect();
            let bvh2 = match quality {
                BuildQuality::Fastest => {
                    let (bvh2, ploc) = ploc::build(&leaves, slots);
                    stats.ploc = ploc;
                    bvh2
                }
                other => {
                    let params = other.params();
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
            drop(leaves);
            let n = bvh2.primitive_indices.len();
            // Room for a node per four triangles, more than a collapsed tree usually needs
            // (one per nine on the icosphere); the vector grows if a tree needs more.
            let mut tree = wide::Tree::collapse(&bvh2, pages::huge_vec(n / 4 + 1), Vec::with_capacity(n));
            tree.order.par_iter_mut().with_min_len(4096).for_each(|slot| *slot = entries[*slot as usize]);
            tree
        };
        stats.core = start.elapsed();
        // Traversal hands us slots; everything a candidate needs is stored by slot, so a leaf's
        // triangles are read from consecutive memory.
        let order = tree.order;
        let mut tris = pages::huge_vec(order.len());
        order
            .par_iter()
            .with_min_len(4096)
            .map(|&i| pack(&scene.triangles[i as usize]))
            .collect_into_vec(&mut tris);
        let mut meta = pages::huge_vec(order.len());
        order
            .par_iter()
            .with_min_len(4096)
            .map(|&i| Meta { id: i, v: scene.triangles[i as usize] })
            .collect_into_vec(&mut meta);
        let nodes = tree.nodes;
        let (lo, hi) = match scene.bounds {
            Some(b) => {
                let pad = 2.0 * PAD as f64;
                (frame.point(b.min) - pad, frame.point(b.max) + pad)
            }
            None => (DVec3::ONE, -DVec3::ONE),
        };
        (Bvh { nodes, tris, meta, frame, lo, hi, wide: wide::available(), dups, stats }, stats)
    }

    /// What the last build did: its work, and the triangles it left out.
    pub fn stats(&self) -> BuildStats {
        self.stats
    }

    /// Chooses the portable node test (`false`) or the AVX2 one (`true`, the default where
    /// the CPU has AVX2; ignored where it has not). Both visit the same nodes and give the
    /// same hits; the choice exists for benchmarks and the test that checks it.
    pub fn set_wide(&mut self, on: bool) {
        self.wide = on && wide::available();
    }

    /// One ray's walk with every leaf primitive passed to `hit` (which returns the new far
    /// limit, or ∞): the slot and limit of the closest, if any.
    fn walk_one(&self, ob: WalkRay, mut hit: impl FnMut(&WalkRay, usize) -> f32) -> Option<(usize, f32)> {
        let mut walks = [wide::Walk::new(ob)];
        wide::run(
            &self.nodes,
            &mut walks,
            self.wide,
            |a, b| self.prefetch(a, b),
            |_, _, _| true,
            |_, r, slot| hit(r, slot),
        );
        walks[0].result()
    }

    /// Requests the f32 triangles and metadata of slots `first..=last` (a hint).
    #[inline(always)]
    fn prefetch(&self, first: usize, last: usize) {
        let n = last.saturating_sub(first) + 1;
        wide::prefetch_bytes(self.tris.as_ptr().wrapping_add(first), n);
        wide::prefetch_bytes(self.meta.as_ptr().wrapping_add(first), n);
    }

    /// Whether closest-hit queries use the eight-wide node test.
    pub fn is_wide(&self) -> bool {
        self.wide
    }

    /// Bytes held (approximate), for the memory figures.
    pub fn heap_bytes(&self) -> usize {
        std::mem::size_of_val(&self.nodes[..])
            + self.tris.len() * std::mem::size_of::<Packed>()
            + self.meta.len() * std::mem::size_of::<Meta>()
    }

    /// The closest hit of `ray` under `rules`.
    pub fn closest_hit(&self, scene: &Scene, ray: &Ray, rules: Rules) -> Option<Hit> {
        self.closest_hit_masked(scene, ray, rules, None)
    }

    /// The closest hit of `ray` under `rules` among the triangles not in `hidden`: exactly
    /// [`brute_force_masked`]'s answer.
    pub fn closest_hit_masked(
        &self,
        scene: &Scene,
        ray: &Ray,
        rules: Rules,
        hidden: Option<&TriangleMask>,
    ) -> Option<Hit> {
        let mut out = [None];
        self.closest_group(scene, std::slice::from_ref(ray), rules, hidden, &mut out);
        out[0]
    }

    /// The closest hits of a few rays (at most [`GROUP`]), into `out`: their walks (one per
    /// half-line: two per ray under assignment rules) run interleaved on this thread.
    fn closest_group(
        &self,
        scene: &Scene,
        rays: &[Ray],
        rules: Rules,
        hidden: Option<&TriangleMask>,
        out: &mut [Option<Hit>],
    ) {
        let halves = if rules.assignment { 2 } else { 1 };
        let mut walks = Vec::with_capacity(halves * rays.len());
        let mut passes = Vec::with_capacity(halves * rays.len());
        for (query, ray) in rays.iter().enumerate() {
            for along in [ray.dir, -ray.dir].into_iter().take(halves) {
                if let Some(TraversalRay { ob, t0, len }) = self.traversal_ray(ray.origin, along, 0.0) {
                    passes.push(Pass {
                        filter: Filter::new(&ob),
                        t0,
                        len,
                        backwards: along != ray.dir,
                        query,
                    });
                    walks.push(wide::Walk::new(ob));
                }
            }
        }
        let mut bests: Vec<Best> = rays.iter().map(|_| Best::default()).collect();
        wide::run(
            &self.nodes,
            &mut walks,
            self.wide,
            |a, b| self.prefetch(a, b),
            |k, _, slot| self.keep(scene, &passes[k].filter, slot),
            |k, _, slot| {
                let pass = &passes[k];
                self.leaf_hit(scene, &rays[pass.query], pass, slot, rules, hidden, &mut bests[pass.query])
            },
        );
        for (o, best) in out.iter_mut().zip(&bests) {
            *o = best.winner();
        }
    }

    /// A closest-hit walk's first look at the triangle in `slot`: whether it survives the
    /// conservative filter. If it does, its f64 vertices are requested for the verdict that
    /// [`Bvh::leaf_hit`] gives it a step later.
    #[inline(always)]
    fn keep(&self, scene: &Scene, filter: &Filter, slot: usize) -> bool {
        if !filter.may_hit(&self.tris[slot]) {
            return false;
        }
        for v in self.meta[slot].v {
            wide::prefetch_bytes(scene.vertices.as_ptr().wrapping_add(v as usize), 1);
        }
        true
    }

    /// A closest-hit walk's test of a triangle [`Bvh::keep`] kept: offers it to `best` when
    /// its f64 system says hit (and it is not hidden), and returns the walk's new far limit,
    /// or ∞.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn leaf_hit(
        &self,
        scene: &Scene,
        ray: &Ray,
        pass: &Pass,
        slot: usize,
        rules: Rules,
        hidden: Option<&TriangleMask>,
        best: &mut Best,
    ) -> f32 {
        let Some((id, v)) = self.verdict_at(scene, ray, slot, hidden) else {
            return f32::INFINITY;
        };
        if !v.inside {
            return f32::INFINITY;
        }
        let x = v.x;
        let t = x[2];
        let key = if rules.assignment {
            // The backward pass only owns t < 0, the forward pass t ≥ 0.
            if pass.backwards == (t >= 0.0) {
                return f32::INFINITY;
            }
            t.abs()
        } else {
            if !v.t_holds {
                return f32::INFINITY;
            }
            t
        };
        best.offer(key, Hit { triangle: id, t, beta: x[0], gamma: x[1] });
        // Prune beyond this hit, generously: ties and rounding must not be culled. Ties are
        // relative to t, which for a far origin is much larger than the distance from the
        // walk's start (a small difference of large numbers): the margin covers both.
        let s_trav = (key * pass.len / self.frame.scale - pass.t0) as f32;
        let tie = (key.abs() * pass.len / self.frame.scale * 8.0 * TIE) as f32;
        s_trav + s_trav.abs() * 1e-4 + 8.0 * PAD + tie
    }

    /// The first surface along `origin + s·dir` for display (the viewport's primary rays):
    /// f32 only, no f64 verification, so it may differ from [`Bvh::closest_hit`] at edges.
    /// Returns the triangle and `s` in units of `dir`. `dir` need not be normalised.
    pub fn first_hit_f32(&self, origin: DVec3, dir: DVec3) -> Option<(usize, f64)> {
        self.first_hit_f32_masked(origin, dir, None)
    }

    /// [`Bvh::first_hit_f32`] among the triangles not in `hidden`.
    pub fn first_hit_f32_masked(
        &self,
        origin: DVec3,
        dir: DVec3,
        hidden: Option<&TriangleMask>,
    ) -> Option<(usize, f64)> {
        // `tmin` keeps the surfaces behind the true origin out (the traversal starts a little
        // before it).
        let TraversalRay { ob, t0, len } = self.traversal_ray(origin, dir, f32::NAN)?;
        let found = self.walk_one(ob, |r, slot| {
            if self.visible(slot, hidden).is_none() {
                return f32::INFINITY;
            }
            intersect_f32(&self.tris[slot], r)
        });
        found.map(|(slot, t)| {
            let id = self.visible(slot, hidden).expect("only visible triangles are offered");
            (id, (t0 + t as f64) * self.frame.scale / len)
        })
    }

    /// Every triangle the ray crosses (t ≥ 0 within rounding; the whole line under assignment
    /// rules), decided by the f64 system, sorted by t and then index.
    pub fn all_hits(&self, scene: &Scene, ray: &Ray, rules: Rules) -> Vec<Hit> {
        self.all_hits_masked(scene, ray, rules, None)
    }

    /// [`Bvh::all_hits`] among the triangles not in `hidden`.
    pub fn all_hits_masked(
        &self,
        scene: &Scene,
        ray: &Ray,
        rules: Rules,
        hidden: Option<&TriangleMask>,
    ) -> Vec<Hit> {
        let mut out = Vec::new();
        if self.tris.is_empty() {
            return out;
        }
        let mut visit = |along: DVec3| {
            let Some(TraversalRay { ob, .. }) = self.traversal_ray(ray.origin, along, 0.0) else { return };
            let filter = Filter::new(&ob);
            self.walk_one(ob, |_, slot| {
                if let Some((_, v)) = self.candidate(scene, ray, &filter, slot, hidden)
                    && v.inside
                    && (rules.assignment || v.t_holds)
                {
                    let x = v.x;
                    let rep = self.meta[slot].id;
                    // The triangle and its duplicates: the same system, the same hit.
                    for id in std::iter::once(rep).chain(self.dups.of(rep).iter().copied()) {
                        if !hidden.is_some_and(|h| h.contains(id as usize)) {
                            out.push(Hit { triangle: id as usize, t: x[2], beta: x[0], gamma: x[1] });
                        }
                    }
                }
                f32::INFINITY
            });
        };
        visit(ray.dir);
        if rules.assignment {
            visit(-ray.dir);
        }
        out.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.triangle.cmp(&b.triangle)));
        out.dedup_by_key(|h| h.triangle);
        out
    }

    /// The walk's ray for `origin + s·along` in the normalised frame, clipped to the padded
    /// bounds in f64 so that the f32 traversal starts close to the geometry (rounding in the
    /// slab tests then stays far below the padding), and started a little before the entry
    /// (or the origin): faces may lie on the bounds, and hits at t ≈ 0 may come out of f32
    /// rounding a hair behind the origin. `tmin` is the traversal's near limit, or NaN
    /// for "the true origin". `None` when the ray misses the bounds.
    fn traversal_ray(&self, origin: DVec3, along: DVec3, tmin: f32) -> Option<TraversalRay> {
        if self.tris.is_empty() {
            return None;
        }
        let len = along.length();
        let len = if len.is_finite() && len > 0.0 { len } else { system::norm3(along.to_array()) };
        if !(len > 0.0 && len.is_finite()) {
            return None;
        }
        let o = self.frame.point(origin);
        let dir = along / len;
        let (t_in, t_out) = slab(o, dir, self.lo, self.hi)?;
        if t_out < 0.0 {
            return None;
        }
        // Start a little before the entry (or before the origin), so that hits at t ≈ 0 stay
        // strictly ahead of the walk's near limit.
        let (t0, start) = start_before(o, dir, t_in, self.lo, self.hi);
        let tmin = if tmin.is_nan() { (-t0).max(0.0) as f32 } else { tmin };
        let ob = WalkRay::new(
            Vec3A::new(start.x as f32, start.y as f32, start.z as f32),
            Vec3A::from_array(to_f32(dir)),
            tmin,
            f32::INFINITY,
        );
        Some(TraversalRay { ob, t0, len })
    }

    /// A leaf triangle that survives the conservative filter and the mask, with its f64
    /// verdict (`None` when filtered out, hidden or singular).
    #[inline(always)]
    fn candidate(
        &self,
        scene: &Scene,
        ray: &Ray,
        filter: &Filter,
        slot: usize,
        hidden: Option<&TriangleMask>,
    ) -> Option<(usize, system::Verdict)> {
        if !filter.may_hit(&self.tris[slot]) {
            return None;
        }
        self.verdict_at(scene, ray, slot, hidden)
    }

    /// The f64 verdict of the triangle in `slot` (`None` when hidden or singular).
    #[inline(always)]
    fn verdict_at(
        &self,
        scene: &Scene,
        ray: &Ray,
        slot: usize,
        hidden: Option<&TriangleMask>,
    ) -> Option<(usize, system::Verdict)> {
        let id = self.visible(slot, hidden)?;
        system::verdict(&triangle_at(scene, self.meta[slot].v), ray).map(|v| (id, v))
    }

    /// The triangle the ray meets in `slot` among those not hidden: the slot's own, or, when
    /// that one is hidden, its lowest visible duplicate (the same system, so the same hit).
    #[inline(always)]
    fn visible(&self, slot: usize, hidden: Option<&TriangleMask>) -> Option<usize> {
        let id = self.meta[slot].id;
        match hidden {
            Some(h) if h.contains(id as usize) => {
                self.dups.of(id).iter().copied().find(|&m| !h.contains(m as usize)).map(|m| m as usize)
            }
            _ => Some(id as usize),
        }
    }

    /// Casts many rays in parallel; results in input order. The rays are cast sorted by a
    /// Morton key of their origin and direction, so that neighbours in the order visit
    /// similar nodes and the caches stay warm, in groups of [`GROUP`] whose walks each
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

/// Triangles that share their three vertices (exactly, in order) with a lower-numbered one:
/// they have the same system for every ray, so the BVH holds only the lowest of each group
/// (its representative) and the others are found through it.
#[derive(Debug, Default)]
pub struct Duplicates {
    /// Representatives with at least one duplicate, ascending.
    reps: Vec<u32>,
    /// `members[start[k]..start[k + 1]]` are the duplicates of `reps[k]`, ascending.
    start: Vec<u32>,
    members: Vec<u32>,
}

impl Duplicates {
    fn from_pairs(mut pairs: Vec<(u32, u32)>) -> Duplicates {
        pairs.par_sort_unstable();
        let mut d = Duplicates::default();
        for (rep, member) in pairs {
            if d.reps.last() != Some(&rep) {
                d.reps.push(rep);
                d.start.push(d.members.len() as u32);
            }
            d.members.push(member);
        }
        d.start.push(d.members.len() as u32);
        d
    }

    /// The duplicates of representative `rep` (empty for most triangles).
    pub fn of(&self, rep: u32) -> &[u32] {
        match self.reps.binary_search(&rep) {
            Ok(k) => &self.members[self.start[k] as usize..self.start[k + 1] as usize],
            Err(_) => &[],
        }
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

fn triangle_at(scene: &Scene, v: [u32; 3]) -> crate::geom::Triangle {
    let p = |i: u32| scene.vertices[i as usize];
    crate::geom::Triangle::new(p(v[0]), p(v[1]), p(v[2]))
}

/// Gives the memory freed by the build (PLOC's buffers, the AABBs) back to the system, so
/// that the resident size after opening is what the scene and BVH hold.
fn release_free_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only returns free heap pages to the kernel.
    unsafe {
        libc::malloc_trim(0);
    }
}

/// The resident and peak memory of the process, from /proc (Linux), in bytes.
pub fn memory_usage() -> Option<(u64, u64)> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let field = |name: &str| -> Option<u64> {
        let line = status.lines().find(|l| l.starts_with(name))?;
        Some(line.split_whitespace().nth(1)?.parse::<u64>().ok()? * 1024)
    };
    Some((field("VmRSS:")?, field("VmHWM:")?))
}

/// The reference: every triangle's f64 system, the same choice rule.
pub fn brute_force(scene: &Scene, ray: &Ray, rules: Rules) -> Option<Hit> {
    brute_force_masked(scene, ray, rules, None)
}

/// The reference for [`Bvh::closest_hit_masked`]: every triangle not in `hidden`.
pub fn brute_force_masked(
    scene: &Scene,
    ray: &Ray,
    rules: Rules,
    hidden: Option<&TriangleMask>,
) -> Option<Hit> {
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

/// Möller–Trumbore in f32, two-sided, with a hair of slack so that the viewport shows no
/// cracks between triangles. Returns INFINITY on a miss.
#[inline(always)]
fn intersect_f32(t: &Packed, r: &WalkRay) -> f32 {
    let a = Vec3A::from_array(t.v[0]);
    let e1 = Vec3A::from_array(t.v[1]) - a;
    let e2 = Vec3A::from_array(t.v[2]) - a;
    let p = r.direction.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-20 {
        return f32::INFINITY;
    }
    let inv = 1.0 / det;
    let s = r.origin - a;
    let u = s.dot(p) * inv;
    const SLACK: f32 = 1e-5;
    if !(-SLACK..=1.0 + SLACK).contains(&u) {
        return f32::INFINITY;
    }
    let q = s.cross(e1);
    let v = r.direction.dot(q) * inv;
    if v < -SLACK || u + v > 1.0 + SLACK {
        return f32::INFINITY;
    }
    let t = e2.dot(q) * inv;
    if t > r.tmin && t < r.tmax { t } else { f32::INFINITY }
}

/// Ray/box slab test in f64: the parameter interval inside the box, if any.
fn slab(o: DVec3, d: DVec3, lo: DVec3, hi: DVec3) -> Option<(f64, f64)> {
    let mut t_in = f64::NEG_INFINITY;
    let mut t_out = f64::INFINITY;
    for k in 0..3 {
        if d[k] == 0.0 {
            if o[k] < lo[k] || o[k] > hi[k] {
                return None;
            }
            continue;
        }
        let a = (lo[k] - o[k]) / d[k];
        let b = (hi[k] - o[k]) / d[k];
        t_in = t_in.max(a.min(b));
        t_out = t_out.min(a.max(b));
    }
    (t_in <= t_out).then_some((t_in, t_out))
}

/// The point `o + s0·dir` a little before the line's entry `t_in` into the bounds (or before
/// `o` when it is inside), and `s0`. For a far origin `o + dir·s` loses the position along
/// the line to cancellation (never across it) and may land past the first face, so the
/// point is clipped again from where it landed, with small numbers.
fn start_before(o: DVec3, dir: DVec3, t_in: f64, lo: DVec3, hi: DVec3) -> (f64, DVec3) {
    let back = 4.0 * PAD as f64;
    let t0 = t_in.max(0.0) - back;
    let start = o + dir * t0;
    if t_in <= 0.0 {
        return (t0, start);
    }
    match slab(start, dir, lo, hi) {
        Some((again, _)) if again < back * 0.5 || again > back * 2.0 => {
            (t0 + again - back, start + dir * (again - back))
        }
        _ => (t0, start),
    }
}

/// The candidate hits near the minimum key, so that ties resolve to the lowest index no
/// matter in which order they were found.
#[derive(Default)]
struct Best {
    min: f64,
    n: usize,
    items: [(f64, Option<Hit>); 16],
}

impl Best {
    fn tol(min: f64) -> f64 {
        min.abs() * TIE
    }

    fn offer(&mut self, key: f64, hit: Hit) {
        if self.n == 0 {
            self.min = key;
        } else if key > self.min + Best::tol(self.min) {
            return;
        } else if key < self.min {
            self.min = key;
            let limit = key + Best::tol(key);
            let mut kept = 0;
            for i in 0..self.n {
                if self.items[i].0 <= limit {
                    self.items[kept] = self.items[i];
                    kept += 1;
                }
            }
            self.n = kept;
        }
        if self.n < self.items.len() {
            self.items[self.n] = (key, Some(hit));
            self.n += 1;
        } else if let Some(worst) = (0..self.n).max_by_key(|i| self.items[*i].1.map(|h| h.triangle))
            && self.items[worst].1.is_some_and(|h| h.triangle > hit.triangle)
        {
            self.items[worst] = (key, Some(hit));
        }
    }

    fn winner(&self) -> Option<Hit> {
        let limit = self.min + Best::tol(self.min);
        self.items[..self.n]
            .iter()
            .filter(|(k, _)| *k <= limit)
            .filter_map(|(_, h)| *h)
            .min_by_key(|h| h.triangle)
    }
}

/// A conservative f32 ray/triangle filter (Woop–Benthin–Wald's shear formulation): it rejects
/// a triangle only when the signed edge functions provably exclude the ray even after their
/// worst-case rounding error, so every true hit (edges and vertices included) passes to the
/// f64 system.
struct Filter {
    org: [f32; 3],
    k: [usize; 3],
    sx: f32,
    sy: f32,
}

impl Filter {
    fn new(r: &WalkRay) -> Filter {
        let d = r.direction;
        let ad = d.abs();
        let kz = if ad.x >= ad.y && ad.x >= ad.z {
            0
        } else if ad.y >= ad.z {
            1
        } else {
            2
        };
        let (kx, ky) = ((kz + 1) % 3, (kz + 2) % 3);
        let dz = d[kz];
        Filter { org: r.origin.to_array(), k: [kx, ky, kz], sx: d[kx] / dz, sy: d[ky] / dz }
    }

    #[inline(always)]
    fn may_hit(&self, t: &Packed) -> bool {
        let [kx, ky, kz] = self.k;
        let proj = |v: &[f32; 3]| {
            let a = [v[0] - self.org[0], v[1] - self.org[1], v[2] - self.org[2]];
            (a[kx] - self.sx * a[kz], a[ky] - self.sy * a[kz])
        };
        let (ax, ay) = proj(&t.v[0]);
        let (bx, by) = proj(&t.v[1]);
        let (cx, cy) = proj(&t.v[2]);
        let u = cx * by - cy * bx;
        let v = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        let e = FILTER_E;
        let rel = 4.0 * f32::EPSILON;
        let eu =
            e * (cx.abs() + cy.abs() + bx.abs() + by.abs() + e) + rel * ((cx * by).abs() + (cy * bx).abs());
        let ev =
            e * (ax.abs() + ay.abs() + cx.abs() + cy.abs() + e) + rel * ((ax * cy).abs() + (ay * cx).abs());
        let ew =
            e * (bx.abs() + by.abs() + ax.abs() + ay.abs() + e) + rel * ((bx * ay).abs() + (by * ax).abs());
        let nonneg = u >= -eu && v >= -ev && w >= -ew;
        let nonpos = u <= eu && v <= ev && w <= ew;
        nonneg || nonpos
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ties_go_to_the_lowest_index_in_any_order() {
        let h = |i| Hit { triangle: i, t: 1.0, beta: 0.0, gamma: 0.0 };
        let mut a = Best::default();
        a.offer(1.0 + 1e-15, h(7));
        a.offer(1.0, h(3));
        a.offer(1.5, h(1));
        let mut b = Best::default();
        b.offer(1.5, h(1));
        b.offer(1.0, h(3));
        b.offer(1.0 + 1e-15, h(7));
        assert_eq!(a.winner().unwrap().triangle, 3);
        assert_eq!(b.winner().unwrap().triangle, 3);
        let mut c = Best::default();
        c.offer(2.0, h(0));
        c.offer(1.0, h(5));
        assert_eq!(c.winner().unwrap().triangle, 5);
    }

    #[test]
    fn slab_clips() {
        let lo = DVec3::splat(-1.0);
        let hi = DVec3::splat(1.0);
        assert_eq!(slab(DVec3::new(-3.0, 0.0, 0.0), DVec3::X, lo, hi), Some((2.0, 4.0)));
        assert_eq!(slab(DVec3::new(-3.0, 2.0, 0.0), DVec3::X, lo, hi), None);
    }
}
