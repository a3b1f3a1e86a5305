//! The queries: the closest hit (exactly the brute force's), every hit along the ray, and
//! the f32 first surface the viewport draws.

use std::mem::MaybeUninit;

use glam::{DVec3, Vec3A};

use super::leaf::{self, Filter};
use super::walk::{self, GroupLeaves, Leaves, WalkRay};
use super::{Bvh, Hit, PAD, Rules, TIE, to_f32, triangle_at};
use crate::geom::{Ray, system};
use crate::scene::{Scene, TriangleMask};

/// The walk's ray of a query, with the parameter it starts at and the length of the world
/// direction (t = (t0 + s)·scale / len).
struct TraversalRay {
    ob: WalkRay,
    t0: f64,
    len: f64,
}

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

/// What [`Bvh::closest_group`] keeps from one group to the next: the walks (each with its
/// stack) and the rays' best hits.
#[derive(Default)]
pub(super) struct Scratch {
    walks: Vec<walk::Walk>,
    bests: Vec<Best>,
}

/// The leaves of a group of closest-hit walks: the filter, then the f64 verdict, each hit
/// offered to its ray's [`Best`].
struct Closest<'a> {
    bvh: &'a Bvh,
    scene: &'a Scene,
    rays: &'a [Ray],
    rules: Rules,
    hidden: Option<&'a TriangleMask>,
    passes: Vec<Pass>,
    bests: Vec<Best>,
}

impl GroupLeaves for Closest<'_> {
    #[inline(always)]
    fn prefetch(&self, block: u32) {
        self.bvh.prefetch(block);
    }

    #[inline(always)]
    fn filter(&mut self, k: usize, block: u32) -> (u32, bool) {
        let b = &self.bvh.blocks[block as usize];
        let mask = self.passes[k].filter.may_hit(b);
        let mut m = mask;
        while m != 0 {
            let slot = 4 * block as usize + m.trailing_zeros() as usize;
            m &= m - 1;
            for v in self.bvh.verts[slot] {
                walk::prefetch_bytes(self.scene.vertices.as_ptr().wrapping_add(v as usize), 1);
            }
        }
        (mask, b.more())
    }

    #[inline(always)]
    fn hit(&mut self, k: usize, slot: u32, _: f32) -> f32 {
        let pass = &self.passes[k];
        let (ray, best) = (&self.rays[pass.query], &mut self.bests[pass.query]);
        self.bvh.leaf_hit(self.scene, ray, pass, slot as usize, self.rules, self.hidden, best)
    }
}

/// The leaves of the display's walk: f32 Möller–Trumbore, the nearest visible triangle.
struct Display<'a> {
    bvh: &'a Bvh,
    ray: WalkRay,
    hidden: Option<&'a TriangleMask>,
    /// The last filtered block's parameters, per lane.
    ts: [f32; 4],
    found: Option<(usize, f32)>,
}

impl Leaves for Display<'_> {
    #[inline(always)]
    fn prefetch(&self, block: u32) {
        self.bvh.prefetch(block);
    }

    #[inline(always)]
    fn filter(&mut self, block: u32) -> (u32, bool) {
        let b = &self.bvh.blocks[block as usize];
        let tmax = self.found.map_or(self.ray.tmax, |(_, t)| t);
        self.ts = leaf::intersect_f32(b, &self.ray, tmax);
        let mask = (0..4).fold(0, |m, l| m | ((self.ts[l] < tmax) as u32) << l);
        (mask, b.more())
    }

    #[inline(always)]
    fn hit(&mut self, slot: u32, tmax: f32) -> f32 {
        let t = self.ts[slot as usize % 4];
        match self.bvh.visible(slot as usize, self.hidden) {
            Some(id) if t < tmax => {
                self.found = Some((id, t));
                t
            }
            _ => f32::INFINITY,
        }
    }
}

/// The leaves of an every-hit walk: every triangle the f64 system says the ray crosses.
struct Every<'a> {
    bvh: &'a Bvh,
    scene: &'a Scene,
    ray: &'a Ray,
    filter: Filter,
    rules: Rules,
    hidden: Option<&'a TriangleMask>,
    out: &'a mut Vec<Hit>,
}

impl Leaves for Every<'_> {
    fn prefetch(&self, block: u32) {
        self.bvh.prefetch(block);
    }

    fn filter(&mut self, block: u32) -> (u32, bool) {
        let b = &self.bvh.blocks[block as usize];
        (self.filter.may_hit(b), b.more())
    }

    fn hit(&mut self, slot: u32, _: f32) -> f32 {
        let slot = slot as usize;
        if let Some((_, v)) = self.bvh.verdict_at(self.scene, self.ray, slot, self.hidden)
            && v.inside
            && (self.rules.assignment || v.t_holds)
        {
            let x = v.x;
            let rep = self.bvh.id_at(slot);
            // The triangle and its duplicates: the same system, the same hit.
            for id in std::iter::once(rep).chain(self.bvh.dups.of(rep).iter().copied()) {
                if !self.hidden.is_some_and(|h| h.contains(id as usize)) {
                    self.out.push(Hit { triangle: id as usize, t: x[2], beta: x[0], gamma: x[1] });
                }
            }
        }
        f32::INFINITY
    }
}

impl Bvh {
    /// Requests the f32 block and the vertex indices of `block` (a hint).
    #[inline(always)]
    fn prefetch(&self, block: u32) {
        let b = block as usize;
        walk::prefetch_bytes(self.blocks.as_ptr().wrapping_add(b), 1);
        walk::prefetch_bytes(self.verts.as_ptr().wrapping_add(4 * b), 4);
    }

    /// The closest hit of `ray` under `rules` among the triangles not in `hidden`: exactly
    /// [`brute_force`](super::brute_force)'s answer.
    pub fn closest_hit(
        &self,
        scene: &Scene,
        ray: &Ray,
        rules: Rules,
        hidden: Option<&TriangleMask>,
    ) -> Option<Hit> {
        let mut out = [None];
        self.closest_group(
            scene,
            std::slice::from_ref(ray),
            rules,
            hidden,
            &mut out,
            &mut Scratch::default(),
        );
        out[0]
    }

    /// The closest hits of a few rays (at most 32), into `out`: their walks (one per
    /// half-line: two per ray under assignment rules) run interleaved on this thread, in
    /// `scratch` (storage reused from group to group).
    pub(super) fn closest_group(
        &self,
        scene: &Scene,
        rays: &[Ray],
        rules: Rules,
        hidden: Option<&TriangleMask>,
        out: &mut [Option<Hit>],
        scratch: &mut Scratch,
    ) {
        let walks = &mut scratch.walks;
        let halves = if rules.assignment { 2 } else { 1 };
        let mut used = 0;
        let mut passes = Vec::with_capacity(halves * rays.len());
        for (query, ray) in rays.iter().enumerate() {
            for along in [ray.dir, -ray.dir].into_iter().take(halves) {
                if let Some(TraversalRay { ob, t0, len }) = self.traversal_ray(ray.origin, along, 0.0) {
                    let backwards = along != ray.dir;
                    passes.push(Pass { filter: Filter::new(&ob), t0, len, backwards, query });
                    if used < walks.len() {
                        walks[used].reset(&ob);
                    } else {
                        walks.push(walk::Walk::new(&ob));
                    }
                    used += 1;
                }
            }
        }
        let mut bests = std::mem::take(&mut scratch.bests);
        bests.iter_mut().take(rays.len()).for_each(|b| b.n = 0);
        bests.resize_with(bests.len().max(rays.len()), Best::default);
        let mut leaves = Closest { bvh: self, scene, rays, rules, hidden, passes, bests };
        walk::run(&self.nodes, &mut walks[..used], self.wide, &mut leaves);
        for (o, best) in out.iter_mut().zip(&leaves.bests) {
            *o = best.winner();
        }
        scratch.bests = leaves.bests;
    }

    /// A closest-hit walk's test of a triangle the filter kept: offers it to `best` when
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

    /// The first surface along `origin + s·dir` among the triangles not in `hidden`, for
    /// display (the viewport's primary rays): f32 only, no f64 verification, so it may differ
    /// from [`Bvh::closest_hit`] at edges. Returns the triangle and `s` in units of `dir`.
    /// `dir` need not be normalised.
    pub fn first_hit_f32(
        &self,
        origin: DVec3,
        dir: DVec3,
        hidden: Option<&TriangleMask>,
    ) -> Option<(usize, f64)> {
        // `tmin` keeps the surfaces behind the true origin out (the traversal starts a little
        // before it).
        let TraversalRay { ob, t0, len } = self.traversal_ray(origin, dir, f32::NAN)?;
        let mut display = Display { bvh: self, ray: ob, hidden, ts: [f32::INFINITY; 4], found: None };
        walk::walk(&self.nodes, &ob, self.wide, &mut display);
        let found = display.found;
        found.map(|(id, t)| (id, (t0 + t as f64) * self.frame.scale / len))
    }

    /// Every triangle not in `hidden` the ray crosses (t ≥ 0 within rounding; the whole line
    /// under assignment rules), decided by the f64 system, sorted by t and then index.
    pub fn all_hits(
        &self,
        scene: &Scene,
        ray: &Ray,
        rules: Rules,
        hidden: Option<&TriangleMask>,
    ) -> Vec<Hit> {
        let mut out = Vec::new();
        if self.blocks.is_empty() {
            return out;
        }
        let mut visit = |along: DVec3| {
            let Some(TraversalRay { ob, .. }) = self.traversal_ray(ray.origin, along, 0.0) else { return };
            let filter = Filter::new(&ob);
            let mut every = Every { bvh: self, scene, ray, filter, rules, hidden, out: &mut out };
            walk::walk(&self.nodes, &ob, self.wide, &mut every);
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
        if self.blocks.is_empty() {
            return None;
        }
        let len = along.length();
        let len = if len.is_finite() && len > 0.0 { len } else { system::norm3(along.to_array()) };
        if !(len > 0.0 && len.is_finite()) {
            return None;
        }
        let o = self.frame.point(origin);
        let dir = along / len;
        // Start a little before the entry (or before the origin), so that hits at t ≈ 0 stay
        // strictly ahead of the walk's near limit. An origin within the bounds needs no clip.
        let (t0, start) = if o.cmpge(self.lo).all() && o.cmple(self.hi).all() {
            let t0 = -4.0 * PAD as f64;
            (t0, o + dir * t0)
        } else {
            let (t_in, t_out) = slab(o, dir, self.lo, self.hi)?;
            if t_out < 0.0 {
                return None;
            }
            start_before(o, dir, t_in, self.lo, self.hi)
        };
        let tmin = if tmin.is_nan() { (-t0).max(0.0) as f32 } else { tmin };
        let ob = WalkRay::new(
            Vec3A::new(start.x as f32, start.y as f32, start.z as f32),
            Vec3A::from_array(to_f32(dir)),
            tmin,
            f32::INFINITY,
        );
        Some(TraversalRay { ob, t0, len })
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
        system::verdict(&triangle_at(scene, self.verts[slot]), ray).map(|v| (id, v))
    }

    /// The triangle in `slot` (a used lane).
    #[inline(always)]
    fn id_at(&self, slot: usize) -> u32 {
        self.blocks[slot / 4].ids[slot % 4] & !leaf::MORE
    }

    /// The triangle the ray meets in `slot` among those not hidden: the slot's own, or, when
    /// that one is hidden, its lowest visible duplicate (the same system, so the same hit).
    #[inline(always)]
    fn visible(&self, slot: usize, hidden: Option<&TriangleMask>) -> Option<usize> {
        let id = self.blocks[slot / 4].id(slot % 4)?;
        match hidden {
            Some(h) if h.contains(id as usize) => {
                self.dups.of(id).iter().copied().find(|&m| !h.contains(m as usize)).map(|m| m as usize)
            }
            _ => Some(id as usize),
        }
    }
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
/// matter in which order they were found. (Its items are left uninitialised until offered:
/// a walk sets one up per ray.)
pub(super) struct Best {
    min: f64,
    n: usize,
    items: [MaybeUninit<(f64, Hit)>; 16],
}

impl Default for Best {
    fn default() -> Best {
        Best { min: 0.0, n: 0, items: [MaybeUninit::uninit(); 16] }
    }
}

impl Best {
    fn tol(min: f64) -> f64 {
        min.abs() * TIE
    }

    /// The items offered and kept.
    fn kept(&self) -> impl Iterator<Item = (f64, Hit)> + '_ {
        // SAFETY: items below `n` were written by `offer`.
        self.items[..self.n].iter().map(|i| unsafe { i.assume_init() })
    }

    pub(super) fn offer(&mut self, key: f64, hit: Hit) {
        if self.n == 0 {
            self.min = key;
        } else if key > self.min + Best::tol(self.min) {
            return;
        } else if key < self.min {
            self.min = key;
            let limit = key + Best::tol(key);
            let mut kept = 0;
            for i in 0..self.n {
                // SAFETY: items below `n` were written by `offer`.
                let item = unsafe { self.items[i].assume_init() };
                if item.0 <= limit {
                    self.items[kept].write(item);
                    kept += 1;
                }
            }
            self.n = kept;
        }
        if self.n < self.items.len() {
            self.items[self.n].write((key, hit));
            self.n += 1;
        } else if let Some((worst, item)) = self.kept().enumerate().max_by_key(|(_, (_, h))| h.triangle)
            && item.1.triangle > hit.triangle
        {
            self.items[worst].write((key, hit));
        }
    }

    pub(super) fn winner(&self) -> Option<Hit> {
        let limit = self.min + Best::tol(self.min);
        self.kept().filter(|(k, _)| *k <= limit).map(|(_, h)| h).min_by_key(|h| h.triangle)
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
