//! The queries: the closest hit (exactly the brute force's), every hit along the ray, and
//! the f32 first surface the viewport draws.

use glam::{DVec3, Vec3A};

use super::wide::{self, WalkRay};
use super::{Bvh, FILTER_E, Hit, PAD, Packed, Rules, TIE, to_f32, triangle_at};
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

impl Bvh {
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
        self.closest_group(scene, std::slice::from_ref(ray), rules, hidden, &mut out);
        out[0]
    }

    /// The closest hits of a few rays (at most [`GROUP`]), into `out`: their walks (one per
    /// half-line: two per ray under assignment rules) run interleaved on this thread.
    pub(super) fn closest_group(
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
pub(super) struct Best {
    min: f64,
    n: usize,
    items: [(f64, Option<Hit>); 16],
}

impl Best {
    fn tol(min: f64) -> f64 {
        min.abs() * TIE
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

    pub(super) fn winner(&self) -> Option<Hit> {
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
