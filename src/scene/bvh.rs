//! The one wrapper around obvhs: closest hit as `Option<Hit>` with our triangle ids.
//!
//! obvhs reorders primitives (`primitive_indices`) and reports misses as `INFINITY`; nothing
//! outside this module sees either. The BVH works in f32 in a normalised frame (the scene's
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
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::bvh2_to_cwbvh::bvh2_to_cwbvh;
use obvhs::ploc::PlocBuilder;
use obvhs::ray::{Ray as ObRay, RayHit};
use rayon::prelude::*;

use super::{Bounds, Scene};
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
    cw: CwBvh,
    tris: Vec<Packed>,
    ids: Vec<u32>,
    frame: Frame,
    /// Padded bounds in the normalised frame.
    lo: DVec3,
    hi: DVec3,
}

/// Build timings, for benchmarks and the progress line.
#[derive(Debug, Clone, Copy, Default)]
pub struct BuildStats {
    /// Time inside obvhs (PLOC, reinsertion, CWBVH conversion).
    pub core: Duration,
}

fn to_f32(p: DVec3) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

/// A direction for obvhs, with zero components as +0.0. obvhs takes a ray's octant from
/// `d < 0` but inverts −0.0 to −1/ε, so a −0.0 component (a user's `-0`, the negated zero
/// of the backward half-line, or a tiny f64 that rounds to −0 in f32) puts the two out of
/// step and the traversal misses every box.
fn ob_direction(d: DVec3) -> Vec3A {
    Vec3A::from_array(to_f32(d).map(|c| if c == 0.0 { 0.0 } else { c }))
}

impl Bvh {
    /// Builds the BVH over every triangle of `scene`.
    pub fn build(scene: &Scene) -> Bvh {
        Bvh::build_with_stats(scene).0
    }

    /// Builds and reports timings.
    pub fn build_with_stats(scene: &Scene) -> (Bvh, BuildStats) {
        let frame = Frame::of(scene.bounds);
        let packed: Vec<Packed> = scene
            .triangles
            .par_iter()
            .with_min_len(4096)
            .map(|t| Packed {
                v: [
                    to_f32(frame.point(scene.vertices[t[0] as usize])),
                    to_f32(frame.point(scene.vertices[t[1] as usize])),
                    to_f32(frame.point(scene.vertices[t[2] as usize])),
                ],
            })
            .collect();
        let pad = Vec3A::splat(PAD);
        let aabbs: Vec<Aabb> = packed
            .par_iter()
            .with_min_len(4096)
            .map(|p| {
                let a = Vec3A::from_array(p.v[0]);
                let b = Vec3A::from_array(p.v[1]);
                let c = Vec3A::from_array(p.v[2]);
                Aabb::new(a.min(b).min(c) - pad, a.max(b).max(c) + pad)
            })
            .collect();
        let start = std::time::Instant::now();
        let cw = if aabbs.is_empty() {
            CwBvh::default()
        } else {
            let params = BvhBuildParams::fast_build();
            let mut bvh2 = PlocBuilder::with_capacity(aabbs.len()).build(
                params.ploc_search_distance,
                &aabbs,
                (0..aabbs.len() as u32).collect(),
                params.sort_precision,
                params.search_depth_threshold,
            );
            ReinsertionOptimizer::default().run(&mut bvh2, params.reinsertion_batch_ratio, None);
            bvh2_to_cwbvh(&bvh2, params.max_prims_per_leaf.clamp(1, 3), true, false)
        };
        let core = start.elapsed();
        drop(aabbs);
        let ids = cw.primitive_indices.clone();
        let tris = ids.par_iter().map(|&i| packed[i as usize]).collect();
        let (lo, hi) = match scene.bounds {
            Some(b) => {
                let pad = 2.0 * PAD as f64;
                (frame.point(b.min) - pad, frame.point(b.max) + pad)
            }
            None => (DVec3::ONE, -DVec3::ONE),
        };
        (Bvh { cw, tris, ids, frame, lo, hi }, BuildStats { core })
    }

    /// Bytes held (approximate), for the memory figures.
    pub fn heap_bytes(&self) -> usize {
        std::mem::size_of_val(&self.cw.nodes[..])
            + self.cw.primitive_indices.len() * 4
            + self.tris.len() * std::mem::size_of::<Packed>()
            + self.ids.len() * 4
    }

    /// The closest hit of `ray` under `rules`.
    pub fn closest_hit(&self, scene: &Scene, ray: &Ray, rules: Rules) -> Option<Hit> {
        let mut best = Best::default();
        self.traverse(scene, ray, ray.dir, rules, &mut best);
        if rules.assignment {
            self.traverse(scene, ray, -ray.dir, rules, &mut best);
        }
        best.winner()
    }

    /// Walks the BVH along `along` (= d, or −d for the backward half of a line) and offers
    /// every f64-verified hit to `best`.
    fn traverse(&self, scene: &Scene, ray: &Ray, along: DVec3, rules: Rules, best: &mut Best) {
        if self.tris.is_empty() {
            return;
        }
        let o = self.frame.point(ray.origin);
        let len = along.length();
        let len = if len.is_finite() && len > 0.0 { len } else { system::norm3(along.to_array()) };
        let dir = along / len;
        // Clip to the padded bounds in f64, so that the f32 traversal starts close to the
        // geometry (rounding in the slab tests then stays far below the padding).
        let Some((t_in, t_out)) = slab(o, dir, self.lo, self.hi) else { return };
        if t_out < 0.0 {
            return;
        }
        // Start a little before the entry (or before the origin), so that hits at t ≈ 0 stay
        // strictly ahead of obvhs' EPSILON near limit.
        let (t0, start) = start_before(o, dir, t_in, self.lo, self.hi);
        // The traversal parameter of a world t (units of d).
        let to_trav = |t: f64| (t * len / self.frame.scale - t0) as f32;
        let ob = ObRay::new(
            Vec3A::new(start.x as f32, start.y as f32, start.z as f32),
            ob_direction(dir),
            0.0,
            f32::INFINITY,
        );
        let filter = Filter::new(&ob);
        let backwards = along != ray.dir;
        let mut hit = RayHit::none();
        self.cw.ray_traverse(ob, &mut hit, |_, slot| {
            if !filter.may_hit(&self.tris[slot]) {
                return f32::INFINITY;
            }
            let id = self.ids[slot] as usize;
            let s = system::solve_quiet(&scene.triangle(id), ray);
            let (Some(x), Some(c)) = (s.x, s.conditions) else { return f32::INFINITY };
            if !c.inside() {
                return f32::INFINITY;
            }
            let t = x[2];
            let key = if rules.assignment {
                // The backward pass only owns t < 0, the forward pass t ≥ 0.
                if backwards == (t >= 0.0) {
                    return f32::INFINITY;
                }
                t.abs()
            } else {
                if !c.t.holds {
                    return f32::INFINITY;
                }
                t
            };
            best.offer(key, Hit { triangle: id, t, beta: x[0], gamma: x[1] });
            // Prune beyond this hit, generously: ties and rounding must not be culled. Ties
            // are relative to t, which for a far origin is much larger than the distance
            // from `start` (a small difference of large numbers): the margin covers both.
            let s_trav = to_trav(key);
            let tie = (key.abs() * len / self.frame.scale * 8.0 * TIE) as f32;
            s_trav + s_trav.abs() * 1e-4 + 8.0 * PAD + tie
        });
    }

    /// The first surface along `origin + s·dir` for display (the viewport's primary rays):
    /// f32 only, no f64 verification, so it may differ from [`Bvh::closest_hit`] at edges.
    /// Returns the triangle and `s` in units of `dir`. `dir` need not be normalised.
    pub fn first_hit_f32(&self, origin: DVec3, dir: DVec3) -> Option<(usize, f64)> {
        if self.tris.is_empty() {
            return None;
        }
        let len = dir.length();
        if !(len > 0.0 && len.is_finite()) {
            return None;
        }
        let o = self.frame.point(origin);
        let d = dir / len;
        let (t_in, t_out) = slab(o, d, self.lo, self.hi)?;
        if t_out < 0.0 {
            return None;
        }
        // As in `traverse`: start a little before the entry, because obvhs culls every box
        // that the ray leaves within its 1e-4 near limit, and the first face may lie on the
        // bounds. `tmin` keeps the surfaces behind the true origin out.
        let t0 = t_in.max(0.0) - 4.0 * PAD as f64;
        let start = o + d * t0;
        let ob = ObRay::new(
            Vec3A::new(start.x as f32, start.y as f32, start.z as f32),
            ob_direction(d),
            (-t0).max(0.0) as f32,
            f32::INFINITY,
        );
        let mut hit = RayHit::none();
        let found = self.cw.ray_traverse(ob, &mut hit, |r, slot| intersect_f32(&self.tris[slot], r));
        found.then(|| {
            let id = self.ids[hit.primitive_id as usize] as usize;
            (id, (t0 + hit.t as f64) * self.frame.scale / len)
        })
    }

    /// Every triangle the ray crosses (t ≥ 0 within rounding; the whole line under assignment
    /// rules), decided by the f64 system, sorted by t and then index.
    pub fn all_hits(&self, scene: &Scene, ray: &Ray, rules: Rules) -> Vec<Hit> {
        let mut out = Vec::new();
        if self.tris.is_empty() {
            return out;
        }
        let mut visit = |along: DVec3| {
            let o = self.frame.point(ray.origin);
            let len = along.length();
            let dir = along / len;
            let Some((t_in, t_out)) = slab(o, dir, self.lo, self.hi) else { return };
            if t_out < 0.0 {
                return;
            }
            let (_, start) = start_before(o, dir, t_in, self.lo, self.hi);
            let ob = ObRay::new(
                Vec3A::new(start.x as f32, start.y as f32, start.z as f32),
                ob_direction(dir),
                0.0,
                f32::INFINITY,
            );
            let filter = Filter::new(&ob);
            self.cw.ray_traverse_anyhit(ob, |_, slot| {
                if !filter.may_hit(&self.tris[slot]) {
                    return;
                }
                let id = self.ids[slot] as usize;
                let s = system::solve_quiet(&scene.triangle(id), ray);
                if let (Some(x), true) = (s.x, s.hit(rules.assignment)) {
                    out.push(Hit { triangle: id, t: x[2], beta: x[0], gamma: x[1] });
                }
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

    /// Casts many rays in parallel; results in input order.
    pub fn cast_many(&self, scene: &Scene, rays: &[Ray], rules: Rules) -> Vec<Option<Hit>> {
        rays.par_iter().with_min_len(256).map(|r| self.closest_hit(scene, r, rules)).collect()
    }
}

/// The reference: every triangle's f64 system, the same choice rule.
pub fn brute_force(scene: &Scene, ray: &Ray, rules: Rules) -> Option<Hit> {
    let mut best = Best::default();
    for id in 0..scene.len() {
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
fn intersect_f32(t: &Packed, r: &ObRay) -> f32 {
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
    fn new(r: &ObRay) -> Filter {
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
