//! The cheap pass: the ray, the focus triangle's edges, the markers and the gizmo, as marks
//! over a rendered framebuffer.
//!
//! World segments are clipped to the near plane, projected, clipped to the viewport and
//! walked a pixel at a time (DDA); the world point under each pixel comes from
//! perspective-correct interpolation, and its distance along the pixel ray is compared with
//! the framebuffer's depth there. Walks are bounded by the viewport's size, never by how far
//! off-screen a point projects.

use glam::DVec3;

use super::view::Lens;
use super::{ArrowDir, Emphasis, Framebuffer, Mark, Overlay, OverlayInput, View, clamp_size};
use crate::geom::Ray;
use crate::scene::Bounds;

/// Relative depth tolerance of the ray: where it reaches the surface it stays visible.
const RAY_TOL: f64 = 5e-3;
/// Relative depth tolerance of the focus edges, against the farthest surface in the 3×3
/// neighbourhood: edges lying on the surface show, also at silhouettes and grazing angles.
const EDGE_TOL: f64 = 1e-2;

/// Draws the overlay for `input` over `fb`, which `view` rendered (the framebuffer's size is
/// the one used).
///
/// Depth-tested: the ray (`RayVisible` in front of the surface, `RayHidden` behind it) and
/// the focus edges. Always drawn: the origin, the arrowhead (at the far end, or just before
/// the hit point), the hit point, on a miss the plane point, when t < 0 the dashed line back
/// to it, the emphasis (thick) and the gizmo (last, over everything).
pub fn draw_overlay(fb: &Framebuffer, view: &View, input: &OverlayInput) -> Overlay {
    let (w, h) = clamp_size(fb.width, fb.height);
    let view = View { width: w, height: h, ..*view };
    let mut c = Canvas {
        fb,
        lens: Lens::of(&view),
        pixel_aspect: view.pixel_aspect_or_one(),
        w,
        h,
        marks: vec![Mark::None; w * h],
    };
    let mut regions = Vec::new();
    if let Some(t) = input.focus {
        if let Some(reach) = input.sign_lines {
            regions = c.regions(&t, reach);
            for (p, q) in [(t.a, t.b), (t.b, t.c), (t.c, t.a)] {
                let u = (q - p).normalize_or_zero();
                c.on_surface(p - u * reach, q + u * reach, Mark::SignLine);
            }
        }
        for (p, q) in [(t.a, t.b), (t.b, t.c), (t.c, t.a)] {
            c.on_surface(p, q, Mark::FocusEdge);
        }
    }
    let end = input.ray.and_then(|ray| match input.hit_point {
        Some(p) => Some(p),
        None => (input.ray_length.is_finite() && input.ray_length > 0.0).then(|| ray.at(input.ray_length)),
    });
    if let Some(ray) = input.ray {
        if let Some((p, t)) = input.plane_point
            && t < 0.0
        {
            c.behind(ray.origin, p);
        }
        c.ray(&ray, end, input.hit_point);
        if let Some((p, _)) = input.plane_point
            && input.hit_point.is_none()
            && let Some((x, y)) = c.pixel_of(p)
        {
            c.put(x, y, Mark::PlanePoint);
        }
    }
    let emphasised = match input.emphasis {
        Some(Emphasis::EdgeAB) => input.focus.map(|t| (t.a, t.b)),
        Some(Emphasis::EdgeAC) => input.focus.map(|t| (t.a, t.c)),
        Some(Emphasis::EdgeBC) => input.focus.map(|t| (t.b, t.c)),
        Some(Emphasis::EdgeCA) => input.focus.map(|t| (t.c, t.a)),
        Some(Emphasis::Ray) => input.ray.zip(end).map(|(r, e)| (r.origin, e)),
        Some(Emphasis::Behind) => input.ray.zip(input.plane_point).map(|(r, (p, _))| (r.origin, p)),
        None => None,
    };
    if let Some((p, q)) = emphasised {
        c.emphasis(p, q);
    }
    if input.gizmo {
        c.gizmo();
    }
    Overlay { width: c.w, height: c.h, marks: c.marks, regions }
}

/// How far to draw a ray that hits nothing, in units of its d: far enough that
/// `r + t·d` is past every point of `bounds` (with a margin); 1 / |d| (one world unit)
/// without bounds.
pub fn reach_past(bounds: Option<Bounds>, ray: &Ray) -> f64 {
    let len = ray.dir.length();
    if !(len > 0.0 && len.is_finite()) {
        return 1.0;
    }
    let reach = bounds.map_or(0.0, |b| ((b.center() - ray.origin).length() + 0.5 * b.diagonal()) * 1.25);
    let reach = if reach > 0.0 && reach.is_finite() { reach } else { 1.0 };
    reach / len
}

/// One pixel of a walked segment, with the distance of the segment's point along the
/// pixel ray.
#[derive(Debug, Clone, Copy)]
struct Sample {
    x: usize,
    y: usize,
    dist: f64,
}

/// A walked segment: its pixels in order, and its direction on screen in pixels.
struct Trace {
    samples: Vec<Sample>,
    dx: f64,
    dy: f64,
}

struct Canvas<'a> {
    fb: &'a Framebuffer,
    lens: Lens,
    pixel_aspect: f64,
    w: usize,
    h: usize,
    marks: Vec<Mark>,
}

impl Canvas<'_> {
    /// Sets a mark unless a higher-priority one is there.
    fn put(&mut self, x: usize, y: usize, m: Mark) {
        if x < self.w && y < self.h {
            let slot = &mut self.marks[y * self.w + x];
            if m.priority() >= slot.priority() {
                *slot = m;
            }
        }
    }

    /// Sets a mark whatever is there.
    fn force(&mut self, x: usize, y: usize, m: Mark) {
        if x < self.w && y < self.h {
            self.marks[y * self.w + x] = m;
        }
    }

    /// The surface distance at a pixel (`INFINITY` for background or outside).
    fn surface(&self, x: usize, y: usize) -> f64 {
        if x < self.w && y < self.h {
            self.fb.depth.get(y * self.w + x).map_or(f64::INFINITY, |&d| d as f64)
        } else {
            f64::INFINITY
        }
    }

    /// The farthest surface in the 3×3 neighbourhood of a pixel.
    fn surface_around(&self, x: usize, y: usize) -> f64 {
        let mut far = self.surface(x, y);
        for yy in y.saturating_sub(1)..=y + 1 {
            for xx in x.saturating_sub(1)..=x + 1 {
                if xx < self.w && yy < self.h {
                    far = far.max(self.surface(xx, yy));
                }
            }
        }
        far
    }

    /// The pixel `p` projects to, when it is in front of the camera and inside the viewport.
    fn pixel_of(&self, p: DVec3) -> Option<(usize, usize)> {
        let (x, y, z) = self.lens.project(p)?;
        let inside = z >= 0.0 && x >= 0.0 && y >= 0.0 && x < self.w as f64 && y < self.h as f64;
        inside.then_some((x as usize, y as usize))
    }

    /// Walks the segment `p0 → p1`: near-plane clip, projection, viewport clip, DDA.
    fn trace(&self, p0: DVec3, p1: DVec3) -> Option<Trace> {
        if self.w == 0 || self.h == 0 {
            return None;
        }
        let lens = &self.lens;
        let (mut a, mut b) = (p0, p1);
        let (za, zb) = (lens.depth(a), lens.depth(b));
        let near = if lens.perspective { lens.near } else { 0.0 };
        if !(za >= near || zb >= near) {
            return None;
        }
        if za < near {
            a += (b - a) * ((near - za) / (zb - za));
        } else if zb < near {
            b += (a - b) * ((near - zb) / (za - zb));
        }
        let (ax, ay, az) = lens.project(a)?;
        let (bx, by, bz) = lens.project(b)?;
        let (dx, dy) = (bx - ax, by - ay);
        // Liang–Barsky against [0, w] × [0, h].
        let (w, h) = (self.w as f64, self.h as f64);
        let (mut s0, mut s1) = (0.0f64, 1.0f64);
        for (p, q) in [(-dx, ax), (dx, w - ax), (-dy, ay), (dy, h - ay)] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    s0 = s0.max(r);
                } else {
                    s1 = s1.min(r);
                }
            }
        }
        if s0.is_nan() || s1.is_nan() || s0 > s1 {
            return None;
        }
        let span = dx.abs().max(dy.abs()) * (s1 - s0);
        let cap = 2 * (self.w + self.h) + 2;
        let n = if span.is_finite() { (span.ceil() as usize).clamp(1, cap) } else { cap };
        let mut samples: Vec<Sample> = Vec::with_capacity(n + 1);
        for i in 0..=n {
            let s = s0 + (s1 - s0) * (i as f64 / n as f64);
            let x = (ax + dx * s).floor().clamp(0.0, w - 1.0) as usize;
            let y = (ay + dy * s).floor().clamp(0.0, h - 1.0) as usize;
            if samples.last().is_some_and(|l| l.x == x && l.y == y) {
                continue;
            }
            // 1/z is linear on screen: the world parameter of screen parameter s.
            let tau = if lens.perspective {
                let den = (1.0 - s) * bz + s * az;
                if den > 0.0 { (s * az / den).clamp(0.0, 1.0) } else { s }
            } else {
                s
            };
            samples.push(Sample { x, y, dist: lens.distance(a + (b - a) * tau) });
        }
        Some(Trace { samples, dx, dy })
    }

    /// A segment lying on the surface (a focus edge, or its line across the plane), shown
    /// where no nearer surface hides it.
    /// The sign region of the triangle's plane under each pixel, where the plane is in front
    /// of the surface there (or over the background) and within `reach` of the triangle.
    fn regions(&self, t: &crate::geom::Triangle, reach: f64) -> Vec<u8> {
        let (e1, e2) = (t.b - t.a, t.c - t.a);
        let n = t.normal();
        let (d00, d01, d11) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
        let den = d00 * d11 - d01 * d01;
        let mut out = vec![0u8; self.w * self.h];
        if !(den > 0.0 && den.is_finite() && n.length() > 0.0) {
            return out;
        }
        let centre = t.centroid();
        let size = e1.length().max(e2.length()).max((t.c - t.b).length());
        for y in 0..self.h {
            for x in 0..self.w {
                let (o, dir) = self.lens.pixel_ray(x as f64 + 0.5, y as f64 + 0.5);
                let along = n.dot(dir);
                if along == 0.0 {
                    continue;
                }
                let s = n.dot(t.a - o) / along;
                let p = o + dir * s;
                if !(s > 0.0 && s.is_finite()) || (p - centre).length() > reach + size {
                    continue;
                }
                if s > self.surface(x, y) * (1.0 + EDGE_TOL) {
                    continue;
                }
                let w = p - t.a;
                let (d20, d21) = (w.dot(e1), w.dot(e2));
                let beta = (d11 * d20 - d01 * d21) / den;
                let gamma = (d00 * d21 - d01 * d20) / den;
                out[y * self.w + x] = super::sign_region(beta, gamma);
            }
        }
        out
    }

    fn on_surface(&mut self, p: DVec3, q: DVec3, mark: Mark) {
        let Some(tr) = self.trace(p, q) else { return };
        for s in tr.samples {
            if s.dist <= self.surface_around(s.x, s.y) * (1.0 + EDGE_TOL) {
                self.put(s.x, s.y, mark);
            }
        }
    }

    fn ray(&mut self, ray: &Ray, end: Option<DVec3>, hit: Option<DVec3>) {
        let hit_px = hit.and_then(|p| self.pixel_of(p));
        if let Some(end) = end
            && let Some(tr) = self.trace(ray.origin, end)
        {
            for s in &tr.samples {
                let visible = s.dist <= self.surface(s.x, s.y) * (1.0 + RAY_TOL);
                self.put(s.x, s.y, if visible { Mark::RayVisible } else { Mark::RayHidden });
            }
            // The arrowhead at the far end, or on the last pixel before the hit marker; not
            // when the ray is seen end-on (less than a pixel long on screen).
            let long_enough = tr.dx.abs().max(tr.dy.abs()) >= 1.0;
            let tip = tr.samples.iter().rev().find(|s| Some((s.x, s.y)) != hit_px);
            if let Some(tip) = tip.copied()
                && long_enough
            {
                self.put(tip.x, tip.y, Mark::Arrow(arrow_dir(tr.dx, tr.dy * self.pixel_aspect)));
            }
        }
        if let Some((x, y)) = self.pixel_of(ray.origin) {
            self.put(x, y, Mark::Origin);
        }
        if let Some((x, y)) = hit_px {
            self.put(x, y, Mark::HitPoint);
        }
    }

    /// The ray's line behind its origin, dashed (two pixels on, two off), not depth tested:
    /// it is not the ray, only where its line meets the plane.
    fn behind(&mut self, origin: DVec3, p: DVec3) {
        let Some(tr) = self.trace(origin, p) else { return };
        for (i, s) in tr.samples.iter().enumerate() {
            if i % 4 < 2 {
                self.put(s.x, s.y, Mark::Behind);
            }
        }
    }

    /// The emphasised segment, two pixels thick, not depth tested.
    fn emphasis(&mut self, p: DVec3, q: DVec3) {
        let Some(tr) = self.trace(p, q) else { return };
        let flat = tr.dx.abs() >= tr.dy.abs();
        for s in tr.samples {
            self.put(s.x, s.y, Mark::Emphasis);
            if flat {
                self.put(s.x, s.y + 1, Mark::Emphasis);
            } else {
                self.put(s.x + 1, s.y, Mark::Emphasis);
            }
        }
    }

    /// The world axes in the camera's orientation, in the bottom-left corner: the axis
    /// pointing farthest into the screen first, so nearer axes are drawn over it.
    fn gizmo(&mut self) {
        let pa = self.pixel_aspect;
        let (w, h) = (self.w as f64, self.h as f64 * pa);
        let len = (w.min(h) / 8.0).clamp(3.0, 8.0);
        if w < 4.0 * len || h < 4.0 * len {
            return;
        }
        let (cx, cy) = (len + 1.5, self.h as f64 - len / pa - 1.5);
        let b = self.lens.basis;
        let mut axes = [(DVec3::X, Mark::AxisX), (DVec3::Y, Mark::AxisY), (DVec3::Z, Mark::AxisZ)];
        axes.sort_by(|p, q| q.0.dot(b.forward).total_cmp(&p.0.dot(b.forward)));
        for (e, mark) in axes {
            let (vx, vy) = (e.dot(b.right) * len, -e.dot(b.up) * len / pa);
            let n = vx.abs().max(vy.abs()).ceil().max(1.0) as usize;
            for i in 0..=n {
                let s = i as f64 / n as f64;
                let (x, y) = (cx + vx * s, cy + vy * s);
                if x >= 0.0 && y >= 0.0 {
                    self.force(x as usize, y as usize, mark);
                }
            }
        }
    }
}

/// The nearest of eight directions to a screen vector (x right, y down, in units of equal
/// length on screen).
fn arrow_dir(dx: f64, dy: f64) -> ArrowDir {
    // tan(22.5°): within it of an axis the vector counts as along that axis.
    const T: f64 = 0.414_213_562_373_095_03;
    let (ax, ay) = (dx.abs(), dy.abs());
    let right = dx >= 0.0;
    let up = dy < 0.0;
    if ay <= ax * T {
        if right { ArrowDir::Right } else { ArrowDir::Left }
    } else if ax <= ay * T {
        if up { ArrowDir::Up } else { ArrowDir::Down }
    } else {
        match (up, right) {
            (true, true) => ArrowDir::UpRight,
            (true, false) => ArrowDir::UpLeft,
            (false, true) => ArrowDir::DownRight,
            (false, false) => ArrowDir::DownLeft,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrow_directions_by_octant() {
        let cases = [
            ((1.0, 0.1), ArrowDir::Right),
            ((-1.0, -0.1), ArrowDir::Left),
            ((0.1, -1.0), ArrowDir::Up),
            ((0.0, 1.0), ArrowDir::Down),
            ((1.0, -1.0), ArrowDir::UpRight),
            ((-1.0, -1.0), ArrowDir::UpLeft),
            ((1.0, 1.0), ArrowDir::DownRight),
            ((-1.0, 0.9), ArrowDir::DownLeft),
        ];
        for ((dx, dy), want) in cases {
            assert_eq!(arrow_dir(dx, dy), want, "({dx}, {dy})");
        }
    }
}
