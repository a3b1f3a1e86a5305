//! Aiming: the ray (turning d, moving r, setting them exactly, the animation), the focus
//! triangle, the rules — and the query they decide: the closest hit, the focus and its
//! system, recomputed once per action that changes them.

use std::time::Instant;

use glam::{DQuat, DVec3};

use super::update::{Change, error, info};
use super::{Action, App, DEGREES_PER_TICK, Focus, nav};
use crate::geom::{Ray, system};

/// Applies an aiming action.
pub(super) fn apply(app: &mut App, action: Action) -> Change {
    use super::action::{Axis, CamDir};
    let ray = app.query.ray;
    match action {
        Action::Yaw(sign) => {
            let deg = sign * app.angle_step();
            set_dir(app, DQuat::from_rotation_y(deg.to_radians()) * ray.dir);
            app.aim.angle = (app.aim.angle + deg).rem_euclid(360.0);
        }
        Action::Pitch(sign) => set_dir(app, pitch(ray.dir, (sign * app.angle_step()).to_radians())),
        Action::MoveWorld(axis, sign) => {
            let unit = match axis {
                Axis::X => DVec3::X,
                Axis::Y => DVec3::Y,
                Axis::Z => DVec3::Z,
            };
            set_origin(app, ray.origin + unit * sign * app.move_step());
        }
        Action::MoveCamera(dir) => {
            let b = app.view.camera.basis();
            let unit = match dir {
                CamDir::Right => b.right,
                CamDir::Left => -b.right,
                CamDir::Up => b.up,
                CamDir::Down => -b.up,
                CamDir::Forward => b.forward,
                CamDir::Back => -b.forward,
            };
            set_origin(app, ray.origin + unit * app.move_step());
        }
        Action::ToggleStep => {
            app.aim.coarse = !app.aim.coarse;
            let what = if app.aim.coarse {
                "coarse steps: 10°, 10% of the scene"
            } else {
                "fine steps: 1°, 1% of the scene"
            };
            info(app, what);
            return Change::NONE;
        }
        Action::ResetRay => {
            app.query.ray = app.aim.home;
            app.aim.angle = 0.0;
        }
        Action::SweepJump(step) => sweep_jump(app, step),
        Action::AimAtCentroid => match app.query.focus {
            Some(f) => {
                let to = app.world.scene().triangle(f).centroid() - ray.origin;
                if to.length() > 0.0 {
                    set_dir(app, to.normalize() * ray.dir.length());
                } else {
                    error(app, "r is at the centroid already");
                }
            }
            None => error(app, "no focus triangle to aim at"),
        },
        Action::CycleAlongRay(step) => cycle_along(app, step),
        Action::FocusStep(step) => {
            let n = app.world.scene().len() as i64;
            if n > 0 {
                let cur = app.query.focus.map(|f| f as i64).unwrap_or(-1);
                app.aim.focus = Focus::Pinned((cur + step).rem_euclid(n) as usize);
            }
        }
        Action::FocusTriangle(i) => focus_triangle(app, i),
        Action::FocusByOrigin(o) => match app.world.scene().find(&o) {
            Some(i) => focus_triangle(app, i),
            None => {
                error(app, &format!(":tri {}: no such triangle in the scene shown", o.path()));
            }
        },
        Action::FollowHit => app.aim.focus = Focus::Follow,
        Action::FocusInMesh(step) => nav::focus_in_mesh(app, step),
        Action::ToggleAssignmentRules => {
            app.query.rules.assignment = !app.query.rules.assignment;
            let what = if app.query.rules.assignment {
                "assignment rules: t ≥ 0 is ignored"
            } else {
                "standard rules: t ≥ 0 required"
            };
            info(app, what);
        }
        Action::ToggleAnimation => {
            app.aim.animating = !app.aim.animating;
            return Change::NONE;
        }
        Action::Tick(n) => {
            if !app.aim.animating || n == 0 {
                return Change::NONE;
            }
            // Reduce the angle first so that long runs stay exact to the tick.
            let deg = (DEGREES_PER_TICK * n as f64) % 360.0;
            set_dir(app, DQuat::from_rotation_y(deg.to_radians()) * ray.dir);
            app.aim.ticks += n as u64;
            app.aim.angle = (app.aim.angle + deg).rem_euclid(360.0);
        }
        Action::SetRay { origin, dir } => match Ray::new(origin, dir) {
            Ok(r) => app.query.ray = r,
            Err(e) => error(app, &format!(":ray: {e}")),
        },
        Action::SetOrigin(o) => set_origin(app, o),
        Action::SetDir(d) => set_dir(app, d),
        Action::AimThroughCell(col, row) => aim_through_cell(app, col, row),
        other => unreachable!("not an aiming action: {other:?}"),
    }
    Change::QUERY
}

/// The rotation sweep of the focus triangle for the ray as it is: d turning about y through
/// r, θ = 0 where the sweep's angle says d started (`None` without a focus triangle).
pub(super) fn sweep_of(app: &App) -> Option<crate::geom::sweep::Sweep> {
    let f = app.query.focus?;
    let ray = app.query.ray;
    let base = crate::geom::sweep::rotate_y(ray.dir, -app.aim.angle);
    Some(crate::geom::sweep::Sweep::new(
        &app.world.scene().triangle(f),
        ray.origin,
        base,
        app.query.rules.assignment,
    ))
}

/// Turns d to the next or previous transition of the sweep, and holds it there.
fn sweep_jump(app: &mut App, step: i32) {
    let Some(sweep) = sweep_of(app) else {
        return error(app, "no focus triangle to sweep");
    };
    let found =
        if step >= 0 { sweep.next_after(app.aim.angle) } else { sweep.previous_before(app.aim.angle) };
    let Some(t) = found.copied() else {
        return error(app, "no transition: no condition changes sign as d turns about y");
    };
    app.aim.animating = false;
    set_dir(app, sweep.dir(t.angle));
    app.aim.angle = t.angle;
    let verdict = |hit: bool| if hit { "HIT" } else { "MISS" };
    let text =
        format!("θ = {:.2}°: {} — {} → {}", t.angle, t.crossing.label(), verdict(t.hit.0), verdict(t.hit.1));
    info(app, &text);
}

fn focus_triangle(app: &mut App, i: usize) {
    let len = app.world.scene().len();
    if i < len {
        app.aim.focus = Focus::Pinned(i);
    } else {
        error(app, &format!(":tri {i}: the scene has {len} triangles (0..{len})"));
    }
}

fn cycle_along(app: &mut App, step: i32) {
    app.aim.along = app.world.all_hits(&app.query.ray, app.query.rules, app.nav.mask.as_ref());
    if app.aim.along.is_empty() {
        error(app, "the ray crosses no triangle");
        return;
    }
    let n = app.aim.along.len() as i64;
    let cur = app.query.focus.and_then(|f| app.aim.along.iter().position(|h| h.triangle == f));
    let next = match cur {
        Some(i) => (i as i64 + step as i64).rem_euclid(n) as usize,
        None if step >= 0 => 0,
        None => n as usize - 1,
    };
    app.aim.focus = Focus::Pinned(app.aim.along[next].triangle);
    info(app, &format!("triangle {} of {} along the ray", next + 1, n));
}

fn set_dir(app: &mut App, d: DVec3) {
    match Ray::new(app.query.ray.origin, d) {
        Ok(r) => app.query.ray = r,
        Err(e) => error(app, &e.to_string()),
    }
}

fn set_origin(app: &mut App, o: DVec3) {
    match Ray::new(o, app.query.ray.dir) {
        Ok(r) => app.query.ray = r,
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

/// Aims d from r at what the viewport shows through cell (`col`, `row`), keeping |d|.
fn aim_through_cell(app: &mut App, col: u16, row: u16) {
    let Some((view, _)) = &app.cache.framebuffer else { return };
    let vp = app.areas().viewport;
    if col < vp.x || row < vp.y || col >= vp.right() || row >= vp.bottom() {
        return;
    }
    let (px, py) = app.view.cells.pixels_per_cell();
    let x = ((col - vp.x) as usize * px) as f64 + px as f64 * 0.5;
    let y = ((row - vp.y) as usize * py) as f64 + py as f64 * 0.5;
    let (o, d) = view.pixel_ray(x, y);
    // Aim at what the pixel shows; with nothing there, at the depth of the camera's target.
    let target = match app.world.first_hit_f32(o, d, app.nav.mask.as_ref()) {
        Some((_, s)) => o + d * s,
        None => o + d * view.camera.distance(),
    };
    let to = target - app.query.ray.origin;
    if to.length() > 0.0 {
        set_dir(app, to.normalize() * app.query.ray.dir.length());
    }
}

/// How many cut-out surfaces the hit test looks through before it gives up.
const MAX_CUTOUTS: usize = 64;

/// The closest hit that is not cut out by its material (alphaMode MASK below its cutoff at
/// the hit's barycentrics), among the triangles not hidden.
fn past_cutouts(app: &App) -> Option<crate::scene::Hit> {
    let scene = app.world.scene();
    let q = &app.query;
    // The hidden triangles and the cut-outs passed so far: copied only once one is passed.
    let mut passed: Option<crate::scene::TriangleMask> = None;
    for _ in 0..MAX_CUTOUTS {
        let h = app.world.closest_hit(&q.ray, q.rules, passed.as_ref().or(app.nav.mask.as_ref()))?;
        let prim = scene.instance_index(h.triangle);
        let bary = [1.0 - h.beta - h.gamma, h.beta, h.gamma];
        if !scene.appearance.surface(prim, scene.triangles[h.triangle], bary, 0.0).cut {
            return Some(h);
        }
        passed
            .get_or_insert_with(|| {
                app.nav.mask.clone().unwrap_or_else(|| crate::scene::TriangleMask::new(scene.len()))
            })
            .insert_range(h.triangle..h.triangle + 1);
    }
    None
}

/// Recomputes the closest hit, the focus and its system (with steps), and the hit node.
pub(super) fn recompute(app: &mut App) {
    let start = Instant::now();
    app.query.closest = if app.view.alpha {
        past_cutouts(app)
    } else {
        app.world.closest_hit(&app.query.ray, app.query.rules, app.nav.mask.as_ref())
    };
    app.nav.through_hidden = nav::through_hidden(app);
    let q = &mut app.query;
    q.focus = match app.aim.focus {
        Focus::Pinned(i) if i < app.world.scene().len() => Some(i),
        _ => q.closest.map(|h| h.triangle).or(q.focus),
    };
    q.solution = q.focus.map(|f| system::solve(&app.world.scene().triangle(f), &q.ray));
    q.hidden = q.focus.is_some_and(|f| app.nav.mask.as_ref().is_some_and(|m| m.contains(f)));
    app.aim.query_time = Some(start.elapsed());
    nav::after_hit(app);
}
