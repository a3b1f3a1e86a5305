//! The camera over a pixel grid: world points to pixels and pixels to primary rays.
//!
//! Both directions are built from the camera's orthonormal basis and the image's half
//! extents (`tan(yfov/2)` for perspective, `ymag` for orthographic), so that they are exact
//! inverses up to rounding. The tangent is a fixed series in basic arithmetic rather than the
//! platform's `tan`, so rays are bit-identical on every machine.

use glam::DVec3;

use super::CellMode;
use crate::geom::camera::{Basis, Camera, Projection};

/// The camera and the pixel grid it renders into.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// The camera.
    pub camera: Camera,
    /// Pixels per row.
    pub width: usize,
    /// Rows of pixels.
    pub height: usize,
    /// Pixel height / pixel width on screen (1 for half-block and braille, 2 for ASCII; see
    /// [`CellMode::pixel_aspect`]). A value that is not finite and positive counts as 1.
    pub pixel_aspect: f64,
}

impl View {
    /// The view for a viewport of `cols × rows` terminal cells in the given cell mode.
    pub fn for_cells(camera: Camera, cols: usize, rows: usize, mode: CellMode) -> View {
        let (px, py) = mode.pixels_per_cell();
        View {
            camera,
            width: cols.saturating_mul(px),
            height: rows.saturating_mul(py),
            pixel_aspect: mode.pixel_aspect(),
        }
    }

    /// [`View::pixel_aspect`] when it is finite and positive, else 1.
    pub fn pixel_aspect_or_one(&self) -> f64 {
        if self.pixel_aspect.is_finite() && self.pixel_aspect > 0.0 { self.pixel_aspect } else { 1.0 }
    }

    /// The image's width / height in world units (1 for an empty image).
    pub fn aspect(&self) -> f64 {
        if self.width == 0 || self.height == 0 {
            return 1.0;
        }
        let a = self.width as f64 / (self.height as f64 * self.pixel_aspect_or_one());
        if a.is_finite() && a > 0.0 { a } else { 1.0 }
    }

    /// Projects `p` to pixel coordinates: `(x, y, depth)` with `(0, 0)` the top-left corner
    /// of the top-left pixel, y down, and depth the distance along the camera's forward axis
    /// (world units). `None` when `p` is not in front of a perspective camera (or the result
    /// is not finite); an orthographic camera projects every point, depth possibly negative.
    pub fn project(&self, p: DVec3) -> Option<(f64, f64, f64)> {
        Lens::of(self).project(p)
    }

    /// The primary ray through pixel coordinates `(x, y)` (pixel centres at `+0.5`): origin
    /// and unit direction. The inverse of [`View::project`]; aim a mouse click with it.
    /// Pixel coordinates `(x, y)` lie in the authored image (not in a letterbox bar of a
    /// glTF camera whose aspect ratio is not the viewport's).
    pub fn in_frame(&self, x: f64, y: f64) -> bool {
        Lens::of(self).in_frame(x, y)
    }

    pub fn pixel_ray(&self, x: f64, y: f64) -> (DVec3, DVec3) {
        Lens::of(self).pixel_ray(x, y)
    }

    /// The distance from the origin of the pixel ray that passes through `p` to `p`, along
    /// that ray: what [`super::Framebuffer::depth`] measures. For a perspective camera the
    /// distance from the eye; for an orthographic one the depth along forward.
    pub fn ray_distance(&self, p: DVec3) -> f64 {
        Lens::of(self).distance(p)
    }
}

/// A view's projection with everything per-view precomputed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Lens {
    pub eye: DVec3,
    pub basis: Basis,
    /// Perspective (rays from the eye) or orthographic (parallel rays).
    pub perspective: bool,
    /// Half-width and half-height of the image: per unit of forward distance (perspective)
    /// or in world units (orthographic).
    pub hx: f64,
    pub hy: f64,
    pub width: f64,
    pub height: f64,
    /// Points nearer than this along forward are clipped (perspective only).
    pub near: f64,
    /// The authored image inside the viewport: the largest |u| and |v| it covers (1, 1 but
    /// for a glTF camera whose aspect ratio differs from the viewport's: the rest is bars).
    pub inside: (f64, f64),
    /// A glTF camera's clipping planes, along forward.
    pub clip: Option<(f64, f64)>,
}

/// The smallest and largest vertical field of view used (radians); others are clamped.
const MIN_FOV: f64 = 1e-6;
const MAX_FOV: f64 = std::f64::consts::PI - 1e-6;

impl Lens {
    pub fn of(view: &View) -> Lens {
        let cam = &view.camera;
        let aspect = view.aspect();
        let (perspective, hy) = match cam.projection {
            Projection::Perspective { yfov } => {
                let yfov =
                    if yfov.is_finite() { yfov.clamp(MIN_FOV, MAX_FOV) } else { std::f64::consts::FRAC_PI_3 };
                (true, tan(yfov * 0.5))
            }
            Projection::Orthographic { ymag } => {
                let ymag = ymag.abs();
                (false, if ymag.is_finite() && ymag > 0.0 { ymag } else { 1.0 })
            }
        };
        let distance = cam.distance();
        let near = if distance.is_finite() && distance > 0.0 { distance * 1e-4 } else { 1e-6 };
        // An authored aspect A in a viewport of aspect V: pillarboxed (|u| ≤ A/V) when the
        // viewport is wider, letterboxed when it is narrower (the authored width fills it, so
        // the image grows by A/V vertically and |v| ≤ V/A is the picture).
        let authored = cam.frame.and_then(|f| f.aspect).filter(|a| a.is_finite() && *a > 0.0);
        let (hy, inside) = match authored {
            Some(a) if a > aspect => (hy * a / aspect, (1.0, aspect / a)),
            Some(a) => (hy, (a / aspect, 1.0)),
            None => (hy, (1.0, 1.0)),
        };
        let clip = cam.frame.map(|f| (f.znear.max(0.0), f.zfar.unwrap_or(f64::INFINITY)));
        Lens {
            eye: cam.eye,
            basis: cam.basis(),
            perspective,
            hx: hy * aspect,
            hy,
            width: view.width as f64,
            height: view.height as f64,
            near: near.max(1e-12),
            inside,
            clip,
        }
    }

    /// Normalised image coordinates (u right, v up, both −1..1 across the image) of pixel
    /// coordinates.
    fn uv(&self, x: f64, y: f64) -> (f64, f64) {
        let u = if self.width > 0.0 { 2.0 * x / self.width - 1.0 } else { 0.0 };
        let v = if self.height > 0.0 { 1.0 - 2.0 * y / self.height } else { 0.0 };
        (u, v)
    }

    /// Pixel coordinates `(x, y)` lie in the authored image (not in a letterbox bar).
    pub fn in_frame(&self, x: f64, y: f64) -> bool {
        let (u, v) = self.uv(x, y);
        u.abs() <= self.inside.0 && v.abs() <= self.inside.1
    }

    pub fn pixel_ray(&self, x: f64, y: f64) -> (DVec3, DVec3) {
        let (u, v) = self.uv(x, y);
        let b = &self.basis;
        if self.perspective {
            let dir = b.forward + b.right * (u * self.hx) + b.up * (v * self.hy);
            (self.eye, dir.try_normalize().unwrap_or(b.forward))
        } else {
            (self.eye + b.right * (u * self.hx) + b.up * (v * self.hy), b.forward)
        }
    }

    /// Forward depth of `p` (world units from the eye plane).
    pub fn depth(&self, p: DVec3) -> f64 {
        (p - self.eye).dot(self.basis.forward)
    }

    pub fn distance(&self, p: DVec3) -> f64 {
        if self.perspective { (p - self.eye).length() } else { self.depth(p) }
    }

    pub fn project(&self, p: DVec3) -> Option<(f64, f64, f64)> {
        let q = p - self.eye;
        let b = &self.basis;
        let z = q.dot(b.forward);
        let (u, v) = if self.perspective {
            if z.is_nan() || z <= 0.0 {
                return None;
            }
            (q.dot(b.right) / (z * self.hx), q.dot(b.up) / (z * self.hy))
        } else {
            (q.dot(b.right) / self.hx, q.dot(b.up) / self.hy)
        };
        let x = (u + 1.0) * 0.5 * self.width;
        let y = (1.0 - v) * 0.5 * self.height;
        (x.is_finite() && y.is_finite() && z.is_finite()).then_some((x, y, z))
    }
}

/// `tan(x)` for `0 < x < π/2` from Taylor series of sine and cosine in basic arithmetic
/// (relative error ≈ 1e−16 on that range; identical on every platform).
fn tan(x: f64) -> f64 {
    let x2 = x * x;
    let mut sin = 0.0;
    let mut cos = 0.0;
    // Horner from the x^25 and x^24 terms down.
    for k in (0..=12).rev() {
        let n = 2.0 * k as f64;
        sin = 1.0 - sin * x2 / ((n + 2.0) * (n + 3.0));
        cos = 1.0 - cos * x2 / ((n + 1.0) * (n + 2.0));
    }
    let t = x * sin / cos;
    if t.is_finite() && t > 0.0 { t } else { 1.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_tangent_matches_libm() {
        for i in 1..157 {
            let x = i as f64 * 0.01;
            let (a, b) = (tan(x), x.tan());
            assert!(((a - b) / b).abs() < 1e-13, "tan({x}): series {a}, libm {b}");
        }
    }
}
