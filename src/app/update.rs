//! `update(&mut App, Action)`: every state change, and everything derived from it.

use std::time::Instant;

use glam::{DQuat, DVec3};

use super::action::{Action, Axis, CamDir};
use super::command::{self, Command, Setting};
use super::{App, Focus, LineEdit, Message, Mode, frame_camera, nav};
use crate::geom::camera::Projection;
use crate::geom::{Camera, Ray, system};
use crate::render::{self, CellMode, ColorMode, OverlayInput, Palette, View};
use crate::walkthrough::Walkthrough;

/// Applies one action and recomputes what depends on it.
pub fn update(app: &mut App, action: Action) {
    app.dirty = true;
    if !matches!(action, Action::Tick(_) | Action::Resize(..) | Action::Message(_)) {
        app.message = None;
    }
    match action {
        Action::Quit => app.quit = true,
        Action::Yaw(sign) => {
            let a = (sign * app.angle_step()).to_radians();
            set_dir(app, DQuat::from_rotation_y(a) * app.ray.dir);
        }
        Action::Pitch(sign) => {
            let d = pitch(app.ray.dir, (sign * app.angle_step()).to_radians());
            set_dir(app, d);
        }
        Action::MoveWorld(axis, sign) => {
            let unit = match axis {
                Axis::X => DVec3::X,
                Axis::Y => DVec3::Y,
                Axis::Z => DVec3::Z,
            };
            set_origin(app, app.ray.origin + unit * sign * app.move_step());
        }
        Action::MoveCamera(dir) => {
            let b = app.camera.basis();
            let unit = match dir {
                CamDir::Right => b.right,
                CamDir::Left => -b.right,
                CamDir::Up => b.up,
                CamDir::Down => -b.up,
                CamDir::Forward => b.forward,
                CamDir::Back => -b.forward,
            };
            set_origin(app, app.ray.origin + unit * app.move_step());
        }
        Action::ToggleStep => {
            app.coarse = !app.coarse;
            info(
                app,
                if app.coarse {
                    "coarse steps: 10°, 10% of the scene"
                } else {
                    "fine steps: 1°, 1% of the scene"
                },
            );
        }
        Action::ResetRay => app.ray = app.ray_home,
        Action::AimAtCentroid => match app.focus {
            Some(f) => {
                let target = app.world.scene().triangle(f).centroid();
                let to = target - app.ray.origin;
                if to.length() > 0.0 {
                    set_dir(app, to.normalize() * app.ray.dir.length());
                } else {
                    error(app, "r is at the centroid already");
                }
            }
            None => error(app, "no focus triangle to aim at"),
        },
        Action::CycleAlongRay(step) => {
            app.along = app.world.all_hits(&app.ray, app.rules, app.nav.mask.as_ref());
            if app.along.is_empty() {
                error(app, "the ray crosses no triangle");
            } else {
                let n = app.along.len() as i64;
                let cur = app.focus.and_then(|f| app.along.iter().position(|h| h.triangle == f));
                let next = match cur {
                    Some(i) => (i as i64 + step as i64).rem_euclid(n) as usize,
                    None if step >= 0 => 0,
                    None => n as usize - 1,
                };
                let tri = app.along[next].triangle;
                app.focus_mode = Focus::Pinned(tri);
                info(app, &format!("triangle {} of {} along the ray", next + 1, n));
            }
        }
        Action::FocusStep(step) => {
            let n = app.world.scene().len() as i64;
            if n > 0 {
                let cur = app.focus.map(|f| f as i64).unwrap_or(-1);
                let next = (cur + step).rem_euclid(n) as usize;
                app.focus_mode = Focus::Pinned(next);
            }
        }
        Action::FocusTriangle(i) => {
            if i < app.world.scene().len() {
                app.focus_mode = Focus::Pinned(i);
            } else {
                error(
                    app,
                    &format!(
                        ":tri {i}: the scene has {} triangles (0..{})",
                        app.world.scene().len(),
                        app.world.scene().len()
                    ),
                );
            }
        }
        Action::FollowHit => app.focus_mode = Focus::Follow,
        Action::ToggleAssignmentRules => {
            app.rules.assignment = !app.rules.assignment;
            info(
                app,
                if app.rules.assignment {
                    "assignment rules: t ≥ 0 is ignored"
                } else {
                    "standard rules: t ≥ 0 required"
                },
            );
        }
        Action::ToggleAnimation => app.animating = !app.animating,
        Action::Tick(n) => {
            if app.animating && n > 0 {
                let deg = super::DEGREES_PER_TICK * n as f64;
                // Reduce the angle first so that long runs stay exact to the tick.
                let a = (deg % 360.0).to_radians();
                set_dir(app, DQuat::from_rotation_y(a) * app.ray.dir);
                app.ticks += n as u64;
            } else {
                app.dirty = false;
                return;
            }
        }
        Action::Orbit(yaw, pitch_deg) => {
            app.view_along_ray = false;
            nav::leave_gltf_view(app);
            app.camera = orbit(app.camera, yaw, pitch_deg);
        }
        Action::Pan(dx, dy) => {
            app.view_along_ray = false;
            nav::leave_gltf_view(app);
            let b = app.camera.basis();
            let h = view_height(&app.camera);
            let shift = b.right * dx * h + b.up * dy * h;
            app.camera.eye += shift;
            app.camera.target += shift;
        }
        Action::Zoom(f) => {
            app.view_along_ray = false;
            nav::leave_gltf_view(app);
            app.camera = zoom(app.camera, f);
        }
        Action::FrameAll => {
            app.view_along_ray = false;
            nav::leave_gltf_view(app);
            if let Some(b) = app.world.scene().bounds {
                let from = app.camera.eye - app.camera.target;
                let fov = match app.camera.projection {
                    Projection::Perspective { yfov } => yfov.to_degrees(),
                    Projection::Orthographic { .. } => 45.0,
                };
                let mut cam = frame_camera(b.center(), b.diagonal().max(1e-30), from, fov);
                cam.up = app.camera.up;
                app.camera = cam;
            }
        }
        Action::ResetCamera => {
            app.view_along_ray = false;
            app.gltf_view = None;
            app.camera = app.camera_home;
        }
        Action::ToggleViewAlongRay => app.view_along_ray = !app.view_along_ray,
        Action::CycleRenderMode => {
            app.cell_mode = match app.cell_mode {
                CellMode::HalfBlock => CellMode::Braille,
                CellMode::Braille => CellMode::Ascii,
                CellMode::Ascii => CellMode::HalfBlock,
            };
            info(app, &format!("render mode: {}", mode_name(app.cell_mode)));
        }
        Action::CycleColorMode => {
            app.color = match app.color {
                ColorMode::TrueColor => ColorMode::Ansi256,
                ColorMode::Ansi256 => ColorMode::Ansi16,
                ColorMode::Ansi16 => ColorMode::Mono,
                ColorMode::Mono => ColorMode::TrueColor,
            };
            info(app, &format!("colours: {}", color_name(app.color)));
        }
        Action::ToggleGrid => app.show_grid = !app.show_grid,
        Action::TogglePanel => app.show_panel = !app.show_panel,
        Action::ToggleHelp => {
            app.mode = if app.mode == Mode::Help { Mode::Normal } else { Mode::Help };
            app.help_scroll = 0;
        }
        Action::Scroll(n) => {
            if app.mode == Mode::Help {
                app.help_scroll = (app.help_scroll as i64 + n as i64).clamp(0, 10_000) as usize;
            } else if let Some(w) = &mut app.walkthrough {
                w.scroll = (w.scroll as i64 + n as i64).clamp(0, 10_000) as usize;
            }
        }
        Action::OpenCommand => {
            app.mode = Mode::Command(LineEdit::default());
            app.history_pos = None;
        }
        Action::CommandInsert(c) => edit(app, |l| {
            let at = byte_at(&l.text, l.cursor);
            l.text.insert(at, c);
            l.cursor += 1;
        }),
        Action::CommandBackspace => {
            let empty = matches!(&app.mode, Mode::Command(l) if l.text.is_empty());
            if empty {
                app.mode = Mode::Normal;
            } else {
                edit(app, |l| {
                    if l.cursor > 0 {
                        let at = byte_at(&l.text, l.cursor - 1);
                        l.text.remove(at);
                        l.cursor -= 1;
                    }
                });
            }
        }
        Action::CommandDelete => edit(app, |l| {
            if l.cursor < l.text.chars().count() {
                let at = byte_at(&l.text, l.cursor);
                l.text.remove(at);
            }
        }),
        Action::CommandCursor(d) => edit(app, |l| {
            let n = l.text.chars().count() as i64;
            l.cursor = (l.cursor as i64 + d as i64).clamp(0, n) as usize;
        }),
        Action::CommandHomeEnd(end) => edit(app, |l| l.cursor = if end { l.text.chars().count() } else { 0 }),
        Action::CommandHistory(d) => {
            if !app.history.is_empty() {
                let n = app.history.len() as i64;
                let pos = match app.history_pos {
                    None if d < 0 => Some(n - 1),
                    None => None,
                    Some(p) => {
                        let q = p as i64 + d as i64;
                        if q >= n { None } else { Some(q.max(0)) }
                    }
                };
                app.history_pos = pos.map(|p| p as usize);
                let text = app.history_pos.map(|p| app.history[p].clone()).unwrap_or_default();
                let cursor = text.chars().count();
                app.mode = Mode::Command(LineEdit { text, cursor });
            }
        }
        Action::CommandSubmit => {
            let text = match &app.mode {
                Mode::Command(l) => l.text.clone(),
                _ => String::new(),
            };
            app.mode = Mode::Normal;
            if !text.trim().is_empty() {
                if app.history.last() != Some(&text) {
                    app.history.push(text.clone());
                    if app.history.len() > 200 {
                        app.history.remove(0);
                    }
                }
                run_command(app, &text);
                return;
            }
        }
        Action::CommandCancel => app.mode = Mode::Normal,
        Action::Run(text) => {
            run_command(app, &text);
            return;
        }
        Action::SetRay { origin, dir } => match Ray::new(origin, dir) {
            Ok(r) => app.ray = r,
            Err(e) => error(app, &format!(":ray: {e}")),
        },
        Action::SetOrigin(o) => set_origin(app, o),
        Action::SetDir(d) => set_dir(app, d),
        Action::SetCamera { eye, target, fov } => {
            app.view_along_ray = false;
            nav::leave_gltf_view(app);
            let fov = fov.unwrap_or(match app.camera.projection {
                Projection::Perspective { yfov } => yfov.to_degrees(),
                Projection::Orthographic { .. } => 45.0,
            });
            let mut cam = Camera::perspective(eye, target, fov);
            cam.up = app.camera.up;
            app.camera = cam;
        }
        Action::AimThroughCell(col, row) => aim_through_cell(app, col, row),
        Action::Resize(w, h) => app.size = (w, h),
        Action::ToggleWalkthrough => {
            app.walkthrough = match app.walkthrough {
                Some(_) => None,
                None => {
                    // Hold the ray still while the learner steps through its system (`a`
                    // starts the animation again).
                    app.animating = false;
                    Some(Walkthrough::new())
                }
            };
        }
        Action::WalkStep(d) => {
            if let Some(w) = &mut app.walkthrough {
                w.step_by(d);
            }
        }
        Action::WalkJump(end) => {
            if let Some(w) = &mut app.walkthrough {
                w.jump(end);
            }
        }
        Action::ToggleFractions => {
            if let Some(w) = &mut app.walkthrough {
                w.exact = !w.exact;
            }
        }
        Action::ToggleMethod => {
            if let Some(w) = &mut app.walkthrough {
                w.cramer = !w.cramer;
            }
        }
        Action::CyclePrecision => {
            if let Some(w) = &mut app.walkthrough {
                w.set_precision(crate::walkthrough::text::next_precision(w.precision));
                let msg = format!("decimals with {} places", w.precision);
                info(app, &msg);
            }
        }
        Action::SetPrecision(n) => match &mut app.walkthrough {
            Some(w) => {
                w.set_precision(n);
                let msg = format!("decimals with {} places", w.precision);
                info(app, &msg);
            }
            None => error(app, ":precision: open the walkthrough first (w)"),
        },
        Action::Message(m) => info(app, &m),
        Action::FocusInMesh(step) => nav::focus_in_mesh(app, step),
        Action::ToggleScenePanel => nav::toggle_panel(app),
        Action::ToggleNodeKeys => nav::toggle_keys(app),
        Action::SelectStep(step) => nav::select_step(app, step),
        Action::SelectEdge(end) => nav::select_edge(app, end),
        Action::SelectNode(n) => nav::select(app, n),
        Action::SelectHitNode => nav::select_hit(app),
        Action::ExpandSelected(open) => nav::expand(app, open),
        Action::ToggleExpand => nav::toggle_expand(app),
        Action::ExpandAll(node, open) => nav::expand_all(app, node, open),
        Action::FrameNode(node) => nav::frame_node(app, node),
        Action::SetHidden(node, hide) => nav::set_hidden(app, node, hide, false),
        Action::ToggleHidden => nav::set_hidden(app, None, true, true),
        Action::Isolate(node) => nav::isolate(app, node),
        Action::ShowAll => nav::show_all(app),
        Action::FindNode(name) => nav::find_node(app, &name),
        Action::SwitchScene(n) => nav::switch_scene(app, n),
        Action::CycleScene(step) => nav::cycle_scene(app, step),
        Action::ViewCamera(n) => nav::view_camera(app, n),
        Action::CycleCamera => nav::cycle_camera(app),
        Action::ViewFree => nav::view_free(app),
        Action::RayFromCamera(n) => nav::ray_from_camera(app, n),
    }
    recompute(app);
}

pub(super) fn info(app: &mut App, text: &str) {
    app.message = Some(Message { text: text.to_string(), error: false });
}

pub(super) fn error(app: &mut App, text: &str) {
    app.message = Some(Message { text: text.to_string(), error: true });
}

fn edit(app: &mut App, f: impl FnOnce(&mut LineEdit)) {
    if let Mode::Command(l) = &mut app.mode {
        f(l);
    }
}

fn byte_at(s: &str, chars: usize) -> usize {
    s.char_indices().nth(chars).map(|(i, _)| i).unwrap_or(s.len())
}

fn set_dir(app: &mut App, d: DVec3) {
    match Ray::new(app.ray.origin, d) {
        Ok(r) => app.ray = r,
        Err(e) => error(app, &e.to_string()),
    }
}

fn set_origin(app: &mut App, o: DVec3) {
    match Ray::new(o, app.ray.dir) {
        Ok(r) => app.ray = r,
        Err(e) => error(app, &e.to_string()),
    }
}

/// Tilts `d` by `a` radians towards +Y (negative: towards −Y), keeping |d| and the heading,
/// stopping at 89° so that the heading is never lost.
fn pitch(d: DVec3, a: f64) -> DVec3 {
    let len = d.length();
    let h = d.x.hypot(d.z);
    let heading = if h > 0.0 { DVec3::new(d.x / h, 0.0, d.z / h) } else { DVec3::NEG_Z };
    let elev = d.y.atan2(h);
    let limit = 89f64.to_radians();
    let target = elev + a;
    let e = if target.abs() <= limit {
        target
    } else if elev.abs() > limit {
        elev // already steeper than the limit (set by a command): never steeper still
    } else {
        limit.copysign(target)
    };
    (heading * e.cos() + DVec3::Y * e.sin()) * len
}

/// Orbits a camera around its target: yaw about world Y, pitch about the camera's right axis,
/// never flipping over the poles.
fn orbit(cam: Camera, yaw_deg: f64, pitch_deg: f64) -> Camera {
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

fn zoom(cam: Camera, f: f64) -> Camera {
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
fn view_height(cam: &Camera) -> f64 {
    match cam.projection {
        Projection::Perspective { yfov } => 2.0 * cam.distance() * (yfov * 0.5).tan(),
        Projection::Orthographic { ymag } => 2.0 * ymag,
    }
}

fn mode_name(m: CellMode) -> &'static str {
    match m {
        CellMode::HalfBlock => "half-block",
        CellMode::Braille => "braille",
        CellMode::Ascii => "ASCII",
    }
}

fn color_name(c: ColorMode) -> &'static str {
    match c {
        ColorMode::TrueColor => "true colour",
        ColorMode::Ansi256 => "256 colours",
        ColorMode::Ansi16 => "16 colours",
        ColorMode::Mono => "monochrome",
    }
}

fn run_command(app: &mut App, text: &str) {
    match command::parse(text) {
        Err(e) => {
            error(app, &e);
            recompute(app);
        }
        Ok(Command::Actions(actions)) => {
            for a in actions {
                update(app, a);
            }
        }
        Ok(Command::TriangleByOrigin([node, mesh, primitive, local])) => {
            let o = crate::scene::TriangleOrigin { node, mesh, primitive, local };
            match app.world.scene().find(&o) {
                Some(i) => update(app, Action::FocusTriangle(i)),
                None => {
                    error(
                        app,
                        &format!(
                            ":tri {node}/{mesh}/{primitive}/{local}: no such triangle in the scene shown"
                        ),
                    );
                    recompute(app);
                }
            }
        }
        Ok(Command::Set(setting, value)) => {
            let current = match setting {
                Setting::AssignmentRules => app.rules.assignment,
                Setting::Animation => app.animating,
                Setting::Coarse => app.coarse,
                Setting::Grid => app.show_grid,
                Setting::Panel => app.show_panel,
                Setting::ViewAlongRay => app.view_along_ray,
                Setting::Walkthrough => app.walkthrough.is_some(),
                Setting::Fractions => app.walkthrough.as_ref().is_some_and(|w| w.exact),
                Setting::ScenePanel => app.nav.show,
                Setting::Cramer => app.walkthrough.as_ref().is_some_and(|w| w.cramer),
            };
            if value.unwrap_or(!current) != current {
                let action = match setting {
                    Setting::AssignmentRules => Action::ToggleAssignmentRules,
                    Setting::Animation => Action::ToggleAnimation,
                    Setting::Coarse => Action::ToggleStep,
                    Setting::Grid => Action::ToggleGrid,
                    Setting::Panel => Action::TogglePanel,
                    Setting::ViewAlongRay => Action::ToggleViewAlongRay,
                    Setting::Walkthrough => Action::ToggleWalkthrough,
                    Setting::Fractions => Action::ToggleFractions,
                    Setting::ScenePanel => Action::ToggleScenePanel,
                    Setting::Cramer => Action::ToggleMethod,
                };
                update(app, action);
            } else {
                recompute(app);
            }
        }
        Ok(Command::Mode(name)) => {
            let mode = match name.as_str() {
                "halfblock" | "half-block" | "half" => Some(CellMode::HalfBlock),
                "braille" => Some(CellMode::Braille),
                "ascii" => Some(CellMode::Ascii),
                _ => None,
            };
            match mode {
                Some(m) => app.cell_mode = m,
                None => error(app, &format!(":mode {name}: expected halfblock, braille or ascii")),
            }
            recompute(app);
        }
        Ok(Command::Color(name)) => {
            let c = match name.as_str() {
                "truecolor" | "24bit" | "true" => Some(ColorMode::TrueColor),
                "256" => Some(ColorMode::Ansi256),
                "16" => Some(ColorMode::Ansi16),
                "mono" | "none" => Some(ColorMode::Mono),
                _ => None,
            };
            match c {
                Some(c) => app.color = c,
                None => error(app, &format!(":color {name}: expected truecolor, 256, 16 or mono")),
            }
            recompute(app);
        }
        Ok(Command::Export { path, force }) => {
            let fmt = app
                .walkthrough
                .as_ref()
                .map(|w| crate::walkthrough::text::NumFmt { exact: w.exact, decimals: w.precision })
                .unwrap_or_default();
            let result = crate::walkthrough::export::export_to_file(
                app.world.scene(),
                &app.report(),
                fmt,
                &path,
                force,
            );
            match result {
                Ok(msg) => info(app, &msg),
                Err(e) => error(app, &e),
            }
            recompute(app);
        }
    }
}

fn aim_through_cell(app: &mut App, col: u16, row: u16) {
    let Some((view, _)) = &app.framebuffer else { return };
    let areas = app.areas();
    let vp = areas.viewport;
    if col < vp.x || row < vp.y || col >= vp.right() || row >= vp.bottom() {
        return;
    }
    let (px, py) = app.cell_mode.pixels_per_cell();
    let x = ((col - vp.x) as usize * px) as f64 + px as f64 * 0.5;
    let y = ((row - vp.y) as usize * py) as f64 + py as f64 * 0.5;
    let (o, d) = view.pixel_ray(x, y);
    // Aim at what the pixel shows; with nothing there, at the depth of the camera's target.
    let target = match app.world.first_hit_f32(o, d, app.nav.mask.as_ref()) {
        Some((_, s)) => o + d * s,
        None => o + d * view.camera.distance(),
    };
    let to = target - app.ray.origin;
    if to.length() > 0.0 {
        set_dir(app, to.normalize() * app.ray.dir.length());
    }
}

/// Recomputes the hit, the focus, its system, the walkthrough and the viewport cells.
pub(super) fn recompute(app: &mut App) {
    let start = Instant::now();
    app.hit = app.world.closest_hit(&app.ray, app.rules, app.nav.mask.as_ref());
    app.nav.through_hidden = nav::through_hidden(app);
    app.focus = match app.focus_mode {
        Focus::Pinned(i) if i < app.world.scene().len() => Some(i),
        _ => app.hit.map(|h| h.triangle).or(app.focus),
    };
    app.solution = app.focus.map(|f| system::solve(&app.world.scene().triangle(f), &app.ray));
    app.query_time = Some(start.elapsed());
    nav::after_hit(app);
    if let Some(w) = &mut app.walkthrough {
        w.rebuild(app.world.scene(), app.focus, app.solution.as_ref(), &app.ray, app.rules);
    }
    refresh_view(app);
}

/// Re-renders the scene if the view changed, then redraws the overlay and encodes the cells.
fn refresh_view(app: &mut App) {
    let areas = app.areas();
    let (px, py) = app.cell_mode.pixels_per_cell();
    let view = View {
        camera: app.view_camera(),
        width: areas.viewport.width as usize * px,
        height: areas.viewport.height as usize * py,
        pixel_aspect: app.cell_mode.pixel_aspect(),
    };
    let grid = app.grid.filter(|_| app.show_grid);
    let stale = match &app.framebuffer {
        Some((v, _)) => {
            *v != view || app.framebuffer_grid != grid || app.framebuffer_mask != app.nav.mask_generation
        }
        None => true,
    };
    if stale {
        let fb = render::render_scene(&app.world, &view, grid.as_ref(), app.nav.mask.as_ref());
        app.framebuffer = Some((view, fb));
        app.framebuffer_grid = grid;
        app.framebuffer_mask = app.nav.mask_generation;
    }
    let Some((view, fb)) = &app.framebuffer else { return };
    let hit_point = app.hit.map(|h| app.ray.at(h.t));
    let emphasis = app.walkthrough.as_ref().and_then(|w| w.emphasis());
    let input = OverlayInput {
        ray: Some(app.ray),
        ray_length: render::reach_past(app.world.scene().bounds, &app.ray),
        hit_point,
        focus: app.focus.map(|f| app.world.scene().triangle(f)),
        emphasis,
        gizmo: true,
    };
    let overlay = render::draw_overlay(fb, view, &input);
    let palette = Palette {
        hit: app.hit.map(|h| h.triangle as u32),
        focus: app.focus.map(|f| f as u32),
        color: app.color,
        mode: app.cell_mode,
    };
    app.cells = render::encode(fb, &overlay, &palette);
}
