//! Leaves as blocks of four triangles, structure of arrays in f32 (the normalised frame), and
//! the tests a walk runs on a whole block at once: the conservative filter that sends only
//! possible hits on to the f64 verdict, and the display's f32 Möller–Trumbore.
//!
//! A leaf of up to four triangles is one block; lanes it does not fill hold NaN vertices,
//! which every comparison of both tests rejects, and the id [`EMPTY`]. A larger leaf (not one
//! the builders make) takes consecutive blocks, each but the last flagged [`MORE`].

use glam::Vec4;

use super::FILTER_E;
use super::walk::WalkRay;

/// The id of an unused lane.
pub const EMPTY: u32 = u32::MAX;
/// Set on lane 3's id when the next block belongs to the same leaf.
pub const MORE: u32 = 1 << 31;

/// Four triangles: `v[vertex][axis][lane]`, and their triangle ids (lane 3's with [`MORE`]
/// perhaps set).
#[derive(Debug, Clone, Copy)]
#[repr(C, align(32))]
pub struct Block {
    pub v: [[[f32; 4]; 3]; 3],
    pub ids: [u32; 4],
}

impl Block {
    /// A block with every lane unused.
    pub const UNUSED: Block = Block { v: [[[f32::NAN; 4]; 3]; 3], ids: [EMPTY; 4] };

    /// The triangle id in `lane`, or `None` for an unused lane.
    #[inline(always)]
    pub fn id(&self, lane: usize) -> Option<u32> {
        let raw = self.ids[lane];
        (raw != EMPTY).then_some(raw & !MORE)
    }

    /// Whether the next block belongs to the same leaf.
    #[inline(always)]
    pub fn more(&self) -> bool {
        self.ids[3] != EMPTY && self.ids[3] & MORE != 0
    }

    /// Puts triangle `id` with vertices `v` (normalised frame) in `lane`.
    pub fn set(&mut self, lane: usize, id: u32, v: [[f32; 3]; 3]) {
        debug_assert!(id & MORE == 0, "triangle ids stay below 2^31");
        for (vertex, p) in v.iter().enumerate() {
            for axis in 0..3 {
                self.v[vertex][axis][lane] = p[axis];
            }
        }
        self.ids[lane] = id;
    }
}

/// A conservative f32 ray/triangle filter (Woop–Benthin–Wald's shear formulation) run on the
/// four lanes of a block at once: a lane is rejected only when its signed edge functions
/// provably exclude the ray's line even after their worst-case rounding error, so every true
/// hit (edges and vertices included) passes to the f64 system.
pub struct Filter {
    org: [f32; 3],
    k: [usize; 3],
    sx: f32,
    sy: f32,
}

impl Filter {
    pub fn new(r: &WalkRay) -> Filter {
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

    /// A bit per lane that may be hit (unused lanes never are). Four lanes at once in
    /// `Vec4` (SSE where the target has it), each lane's operations those of a scalar test.
    #[inline(always)]
    pub fn may_hit(&self, b: &Block) -> u32 {
        let [kx, ky, kz] = self.k;
        let (ox, oy, oz) = (Vec4::splat(self.org[kx]), Vec4::splat(self.org[ky]), Vec4::splat(self.org[kz]));
        let (sx, sy) = (Vec4::splat(self.sx), Vec4::splat(self.sy));
        let proj = |v: &[[f32; 4]; 3]| {
            let z = Vec4::from_array(v[kz]) - oz;
            ((Vec4::from_array(v[kx]) - ox) - sx * z, (Vec4::from_array(v[ky]) - oy) - sy * z)
        };
        let (ax, ay) = proj(&b.v[0]);
        let (bx, by) = proj(&b.v[1]);
        let (cx, cy) = proj(&b.v[2]);
        let e = Vec4::splat(FILTER_E);
        let rel = Vec4::splat(4.0 * f32::EPSILON);
        let u = cx * by - cy * bx;
        let v = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        let eu =
            e * (cx.abs() + cy.abs() + bx.abs() + by.abs() + e) + rel * ((cx * by).abs() + (cy * bx).abs());
        let ev =
            e * (ax.abs() + ay.abs() + cx.abs() + cy.abs() + e) + rel * ((ax * cy).abs() + (ay * cx).abs());
        let ew =
            e * (bx.abs() + by.abs() + ax.abs() + ay.abs() + e) + rel * ((bx * ay).abs() + (by * ax).abs());
        let nonneg = u.cmpge(-eu) & v.cmpge(-ev) & w.cmpge(-ew);
        let nonpos = u.cmple(eu) & v.cmple(ev) & w.cmple(ew);
        (nonneg | nonpos).bitmask()
    }
}

/// Möller–Trumbore in f32 on the four lanes, two-sided, with a hair of slack so that the
/// viewport shows no cracks between triangles: each lane's parameter within
/// `(r.tmin, tmax)`, or ∞ on a miss.
#[inline(always)]
pub fn intersect_f32(b: &Block, r: &WalkRay, tmax: f32) -> [f32; 4] {
    const SLACK: f32 = 1e-5;
    let (o, d) = (r.origin.to_array(), r.direction.to_array());
    let mut out = [f32::INFINITY; 4];
    for (l, out) in out.iter_mut().enumerate() {
        let a = [b.v[0][0][l], b.v[0][1][l], b.v[0][2][l]];
        let e1 = [b.v[1][0][l] - a[0], b.v[1][1][l] - a[1], b.v[1][2][l] - a[2]];
        let e2 = [b.v[2][0][l] - a[0], b.v[2][1][l] - a[1], b.v[2][2][l] - a[2]];
        let p = cross(d, e2);
        let det = dot(e1, p);
        let inv = 1.0 / det;
        let s = [o[0] - a[0], o[1] - a[1], o[2] - a[2]];
        let u = dot(s, p) * inv;
        let q = cross(s, e1);
        let v = dot(d, q) * inv;
        let t = dot(e2, q) * inv;
        let inside = det.abs() >= 1e-20
            && (-SLACK..=1.0 + SLACK).contains(&u)
            && v >= -SLACK
            && u + v <= 1.0 + SLACK
            && t > r.tmin
            && t < tmax;
        if inside {
            *out = t;
        }
    }
    out
}

#[inline(always)]
fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

#[inline(always)]
fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
