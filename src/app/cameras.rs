//! The file's cameras: looking through them, stepping through them, putting the ray at one.

use super::update::{Change, error, info};
use super::{Action, App, GltfView, ViewMode};
use crate::geom::camera::{Frame, Projection};
use crate::geom::{Camera, Ray};
use crate::scene::{self, CameraPose, CameraProjection};

/// Applies a glTF-camera action.
pub(super) fn apply(app: &mut App, action: Action) -> Change {
    match action {
        Action::ViewCamera(n) => view_camera(app, n),
        Action::CycleCamera => cycle_camera(app),
        Action::ViewFree => {
            app.view.mode = ViewMode::Free;
            info(app, "free camera");
        }
        Action::RayFromCamera(n) => {
            ray_from_camera(app, n);
            return Change::QUERY;
        }
        other => unreachable!("not a camera action: {other:?}"),
    }
    Change::VIEW
}

/// A glTF camera as the viewer's camera: at the node, looking down its −Z with its +Y up,
/// the file's field of view (or `ymag`); the aspect comes from the viewport. The orbit
/// target is what the camera looks at (or the scene's depth along its view).
pub fn gltf_camera(app: &App, pose: &CameraPose) -> Camera {
    let depth = app.world.scene().bounds.map(|b| (b.center() - pose.eye).dot(pose.forward)).unwrap_or(0.0);
    let dist = match app.world.first_hit_f32(pose.eye, pose.forward, app.nav.mask.as_ref()) {
        Some((_, s)) if s > 0.0 => s,
        _ if depth > 0.0 => depth,
        _ => app.view.scale.max(1e-30),
    };
    let (projection, frame) = match pose.projection {
        CameraProjection::Perspective { yfov, aspect, znear, zfar } => {
            (Projection::Perspective { yfov }, Frame { aspect, znear, zfar })
        }
        CameraProjection::Orthographic { xmag, ymag, znear, zfar } => {
            let aspect = (xmag / ymag).abs();
            let aspect = (aspect.is_finite() && aspect > 0.0).then_some(aspect);
            (Projection::Orthographic { ymag }, Frame { aspect, znear, zfar: Some(zfar) })
        }
    };
    Camera {
        eye: pose.eye,
        target: pose.eye + pose.forward * dist,
        up: pose.up,
        projection,
        frame: Some(frame),
    }
}

fn projection_text(p: &CameraProjection) -> String {
    let r = |x: f64| crate::fmt::rounded(x, 3);
    match p {
        CameraProjection::Perspective { yfov, aspect, znear, zfar } => {
            let aspect = aspect.map(|a| format!(" aspect {}", r(a))).unwrap_or_default();
            let far = zfar.map_or("∞".to_string(), r);
            format!("perspective {:.1}°{aspect} z {}–{far}", yfov.to_degrees(), r(*znear))
        }
        CameraProjection::Orthographic { xmag, ymag, znear, zfar } => {
            format!("orthographic {}×{} z {}–{}", r(*xmag), r(*ymag), r(*znear), r(*zfar))
        }
    }
}

/// The file's cameras in one line (for `:view camera` without a number).
fn camera_list(app: &App) -> String {
    let d = &app.world.scene().document;
    if d.cameras.is_empty() {
        return "the file has no cameras (the free camera is framed on the scene)".into();
    }
    let items: Vec<String> = d
        .cameras
        .iter()
        .enumerate()
        .map(|(i, c)| match c.nodes.first() {
            Some(n) => format!("{i} {} on node {n}", projection_text(&c.projection)),
            None => format!("{i} {} (on no node)", projection_text(&c.projection)),
        })
        .collect();
    format!("cameras: {}", items.join("; "))
}

fn pose(app: &mut App, camera: Option<usize>, what: &str) -> Option<CameraPose> {
    let Some(n) = camera else {
        let list = camera_list(app);
        info(app, &list);
        return None;
    };
    match scene::camera_pose(&app.world.scene().document, n) {
        Ok(p) => Some(p),
        Err(e) => {
            error(app, &format!("{what}: {e}"));
            None
        }
    }
}

fn also_on(p: &CameraPose) -> String {
    match p.other_nodes {
        0 => String::new(),
        k => format!("; it is on {} nodes, the first in scene order is used", k + 1),
    }
}

/// Looks through glTF camera `camera` (`None`: lists the cameras).
fn view_camera(app: &mut App, camera: Option<usize>) {
    let Some(p) = pose(app, camera, ":view camera") else { return };
    let cam = gltf_camera(app, &p);
    app.view.mode = ViewMode::Gltf(GltfView { camera: p.camera, node: p.node, cam });
    info(
        app,
        &format!(
            "looking through camera {} on node {} ({}){}",
            p.camera,
            p.node,
            projection_text(&p.projection),
            also_on(&p)
        ),
    );
}

/// Looks through the next glTF camera, and after the last one through the free camera.
fn cycle_camera(app: &mut App) {
    let count = app.world.scene().document.cameras.len();
    if count == 0 {
        error(app, "the file has no cameras");
        return;
    }
    let next = app.view.gltf().map_or(0, |g| g.camera + 1);
    if next < count {
        view_camera(app, Some(next));
    } else {
        app.view.mode = ViewMode::Free;
        info(app, "free camera");
    }
}

/// Puts r at glTF camera `camera` and d along its view (−Z), keeping |d|.
fn ray_from_camera(app: &mut App, camera: Option<usize>) {
    let Some(p) = pose(app, camera, ":ray camera") else { return };
    let dir = p.forward * app.query.ray.dir.length();
    match Ray::new(p.eye, dir) {
        Ok(r) => {
            app.query.ray = r;
            info(
                app,
                &format!(
                    "r at camera {} (node {}), d along its view, |d| kept{}",
                    p.camera,
                    p.node,
                    also_on(&p)
                ),
            );
        }
        Err(e) => error(app, &format!(":ray camera: {e}")),
    }
}
