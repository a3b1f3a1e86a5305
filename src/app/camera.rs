//! The free camera: orbit, pan, zoom, framing, placing it exactly, looking along the ray.

use glam::{DQuat, DVec3};

use super::update::Change;
use super::{Action, App, ViewMode, cameras};
use crate::geom::Camera;
use crate::geom::camera::Projection;

/// Applies a camera action.
pub(super) fn apply(app: &mut App, action: Action) -> Change {
    match action {
        Action::Orbit(yaw, pitch) => {
            let cam = free(app);
            app.view.camera = orbit(cam, yaw, pitch);
        }
        Action::Pan(dx, dy) => {
            let cam = free(app);
            let b = cam.basis();
            let h = view_height(&cam);
            let shift = b.right * dx * h + b.up * dy * h;
            app.view.camera = Camera { eye: cam.eye + shift, target: cam.target + shift, ..cam };
        }
        Action::Zoom(f) => {
            let cam = free(app);
            app.view.camera = zoom(cam, f);
        }
        Action::FrameAll => {
            let cam = free(app);
            if let Some(b) = app.world.scene().bounds {
                let mut framed =
                    frame_camera(b.center(), b.diagonal().max(1e-30), cam.eye - cam.target, fov_of(&cam));
                framed.up = cam.up;
                app.view.camera = framed;
            }
        }
        Action::ResetCamera => {
            app.view.mode = ViewMode::Free;
            app.view.camera = app.view.home;
        }
        Action::ToggleViewAlongRay => {
            app.view.mode = match app.view.mode {
                ViewMode::AlongRay => ViewMode::Free,
                _ => ViewMode::AlongRay,
            };
        }
        Action::SetCamera { eye, target, fov } => {
            let cam = free(app);
            let mut placed = Camera::perspective(eye, target, fov.unwrap_or(fov_of(&cam)));
            placed.up = cam.up;
            app.view.camera = placed;
        }
        other => return cameras::apply(app, other),
    }
    Change::VIEW
}

/// Leaves the view along the ray or through a glTF camera for the free camera, which
/// continues from where the glTF camera was; returns it.
pub(super) fn free(app: &mut App) -> Camera {
    if let ViewMode::Gltf(g) = app.view.mode {
        app.view.camera = g.cam;
    }
    app.view.mode = ViewMode::Free;
    app.view.camera
}

/// The vertical field of view of a perspective camera in degrees (45 for an orthographic one).
fn fov_of(cam: &Camera) -> f64 {
    match cam.projection {
        Projection::Perspective { yfov } => yfov.to_degrees(),
        Projection::Orthographic { .. } => 45.0,
    }
}

/// Orbits a camera around its target: yaw about world Y, pitch about the camera's right axis,
/// never flipping over the poles.
pub fn orbit(cam: Camera, yaw_deg: f64, pitch_deg: f64) -> Camera {
    let offset = cam.eye - cam.target;
    let dist = offset.length();
    if dist == 0.0 {
        return cam;
    }
    let up = if cam.up == DVec3::Y { DVec3::Y } else { cam.up.normalize() };
    let yawed = DQuat::from_axis_angle(up, -yaw_deg.to_radians()) * offset;
    let right = yawed.cross(up).normalize_or(DVec3::X);
    let pitched = DQuat::from_axis_angle(right, pitch_deg.to_radians()) * yawed;
    // Stay 5° away from the poles.
    let cos_pole = pitched.normalize().dot(up).abs();
    let next = if cos_pole > 5f64.to_radians().cos() { yawed } else { pitched };
    Camera { eye: cam.target + next, ..cam }
}

/// Moves a perspective camera towards its target by `f` (> 1 closer), or narrows an
/// orthographic one's view.
pub fn zoom(cam: Camera, f: f64) -> Camera {
    match cam.projection {
        Projection::Perspective { .. } => {
            let offset = cam.eye - cam.target;
            Camera { eye: cam.target + offset / f, ..cam }
        }
        Projection::Orthographic { ymag } => {
            Camera { projection: Projection::Orthographic { ymag: ymag / f }, ..cam }
        }
    }
}

/// The world height visible at the target distance.
pub fn view_height(cam: &Camera) -> f64 {
    match cam.projection {
        Projection::Perspective { yfov } => 2.0 * cam.distance() * (yfov * 0.5).tan(),
        Projection::Orthographic { ymag } => 2.0 * ymag,
    }
}

/// A perspective camera looking at `center` from direction `from`, far enough that a sphere
/// of diameter `diag` fits the vertical field of view.
pub fn frame_camera(center: DVec3, diag: f64, from: DVec3, fov_degrees: f64) -> Camera {
    let radius = diag * 0.5;
    let half = (fov_degrees.to_radians() * 0.5).min(1.5);
    let dist = (radius / half.sin()).max(1e-30) * 1.05;
    let from = if from.length() > 0.0 { from } else { DVec3::new(0.35, 0.3, 1.0) };
    Camera::perspective(center + from.normalize() * dist, center, fov_degrees)
}

/// The camera looking from r along d.
pub fn along_ray(app: &App) -> Camera {
    let ray = app.query.ray;
    let dir = ray.dir.normalize();
    let mut cam = Camera::perspective(ray.origin, ray.origin + dir * app.view.scale.max(1e-30), 60.0);
    // Keep "up" sensible when d is vertical.
    if dir.cross(DVec3::Y).length_squared() < 1e-12 {
        cam.up = DVec3::NEG_Z;
    }
    cam
}
