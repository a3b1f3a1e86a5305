//! A pinhole (or orthographic) camera built from its basis, in f64.
//!
//! glam 0.34 has no `look_at_rh`/`perspective_rh`; rays and projections are built from the
//! camera's orthonormal basis instead, which is also what the renderer and "view along the
//! ray" need.

use glam::DVec3;

/// How the camera projects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// Perspective with a vertical field of view in radians.
    Perspective { yfov: f64 },
    /// Orthographic with a vertical half-height in world units (glTF's `ymag`).
    Orthographic { ymag: f64 },
}

/// A camera looking from `eye` at `target`.
///
/// Invariants: `eye != target`; `up` is not parallel to the view direction (the basis
/// falls back to another up vector when it is).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Position, world space.
    pub eye: DVec3,
    /// The point looked at (the orbit centre).
    pub target: DVec3,
    /// Approximate up direction (world +Y by default, as glTF).
    pub up: DVec3,
    /// Projection.
    pub projection: Projection,
    /// A glTF camera's authored frame (aspect ratio, clipping planes), when looked through.
    pub frame: Option<Frame>,
}

/// What a glTF camera says beyond its projection: the image's aspect ratio (shown
/// letterboxed in a viewport of another shape) and its clipping planes (along forward).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Width / height of the image (`aspectRatio`, or `xmag / ymag`).
    pub aspect: Option<f64>,
    /// `znear`: nothing nearer along forward is drawn.
    pub znear: f64,
    /// `zfar`: nothing farther is drawn (`None`: infinite).
    pub zfar: Option<f64>,
}

/// The camera's orthonormal basis: `forward` points from eye to target, `right × up` =
/// `−forward` (right-handed, like glTF's camera looking down −Z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Basis {
    /// Unit view direction.
    pub forward: DVec3,
    /// Unit right vector.
    pub right: DVec3,
    /// Unit up vector, orthogonal to both.
    pub up: DVec3,
}

impl Camera {
    /// A perspective camera with a vertical field of view in degrees.
    pub fn perspective(eye: DVec3, target: DVec3, yfov_degrees: f64) -> Camera {
        Camera {
            eye,
            target,
            up: DVec3::Y,
            projection: Projection::Perspective { yfov: yfov_degrees.to_radians() },
            frame: None,
        }
    }

    /// The orthonormal basis of the view.
    pub fn basis(&self) -> Basis {
        let forward = (self.target - self.eye).try_normalize().unwrap_or(DVec3::NEG_Z);
        let mut right = forward.cross(self.up);
        if right.length_squared() < 1e-20 {
            // Looking straight along `up`: pick another reference.
            let alt = if forward.y.abs() < 0.9 { DVec3::Y } else { DVec3::Z };
            right = forward.cross(alt);
        }
        let right = right.normalize();
        let up = right.cross(forward);
        Basis { forward, right, up }
    }

    /// Distance from eye to target.
    pub fn distance(&self) -> f64 {
        (self.target - self.eye).length()
    }

    /// The ray through the normalised image point `(u, v)`, both in [−1, 1] (v up), for an
    /// image of the given aspect (width / height). Returns origin and unit direction.
    pub fn ray_through(&self, u: f64, v: f64, aspect: f64) -> (DVec3, DVec3) {
        let b = self.basis();
        match self.projection {
            Projection::Perspective { yfov } => {
                let h = (yfov * 0.5).tan();
                let dir = (b.forward + b.right * (u * h * aspect) + b.up * (v * h)).normalize();
                (self.eye, dir)
            }
            Projection::Orthographic { ymag } => {
                let origin = self.eye + b.right * (u * ymag * aspect) + b.up * (v * ymag);
                (origin, b.forward)
            }
        }
    }
}
