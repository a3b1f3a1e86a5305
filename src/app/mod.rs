//! The viewer's state. `update(&mut App, Action)` computes everything — the hit, the system,
//! the steps, the framebuffer and its cells — and `ui::draw(&App)` only draws.

pub mod action;
pub mod command;
pub mod keymap;
pub mod layout;
pub mod nav;
mod update;

pub use action::Action;
pub use nav::Nav;
pub use update::update;

use std::time::Duration;

use glam::DVec3;

use crate::geom::Rules;
use crate::geom::{Camera, Ray, Solution};
use crate::render::{CellGrid, CellMode, ColorMode, Framebuffer, Grid, View};
use crate::scene::{Hit, LoadOptions, Scene, World, builtin};
use crate::walkthrough::Walkthrough;

/// Animation ticks per second (the assignment's 90°/s is 3° per tick).
pub const TICKS_PER_SECOND: u32 = 30;
/// Degrees d turns per tick while animating.
pub const DEGREES_PER_TICK: f64 = 90.0 / TICKS_PER_SECOND as f64;

/// Which triangle the panel shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Focus {
    /// The closest hit; when the ray misses, the last focus stays so its system can be read.
    Follow,
    /// A triangle the user picked; it stays while the ray moves.
    Pinned(usize),
}

/// What the keyboard is talking to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Mode {
    /// The viewer.
    Normal,
    /// The `:` command line.
    Command(LineEdit),
    /// The help screen.
    Help,
}

/// The command line's text and cursor (in characters).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct LineEdit {
    /// The text typed after ':'.
    pub text: String,
    /// Cursor position in characters, 0..=len.
    pub cursor: usize,
}

/// A status-line message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Message {
    /// The text.
    pub text: String,
    /// An error (drawn in red) rather than information.
    pub error: bool,
}

/// Looking through one of the file's cameras.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GltfView {
    /// The camera's index in the file.
    pub camera: usize,
    /// The node it is on (the first carrying it, in scene order).
    pub node: usize,
    /// The camera as the viewer uses it.
    pub cam: Camera,
}

/// The viewer's state.
pub struct App {
    /// The scene shown, with its BVH.
    pub world: World,
    /// The scene is the built-in assignment scene.
    pub assignment: bool,
    /// How the scene was loaded (switching scenes reloads it with another `scene`).
    pub load_options: LoadOptions,
    /// The scene panel (node tree) and the hidden nodes.
    pub nav: Nav,
    /// Looking through a glTF camera instead of the free one.
    pub gltf_view: Option<GltfView>,
    /// The ray r + t·d.
    pub ray: Ray,
    /// Where `ResetRay` puts it.
    pub ray_home: Ray,
    /// Assignment rules (t ≥ 0 ignored).
    pub rules: Rules,
    /// The closest hit.
    pub hit: Option<Hit>,
    /// How the focus is chosen.
    pub focus_mode: Focus,
    /// The triangle shown in the panel.
    pub focus: Option<usize>,
    /// The focus triangle's system, solved with steps.
    pub solution: Option<Solution>,
    /// Triangles along the ray (t ≥ 0, or the whole line under assignment rules), by t.
    pub along: Vec<Hit>,
    /// Coarse steps (10° / 10% of the scene) instead of fine (1° / 1%).
    pub coarse: bool,
    /// The scene's size, for movement steps.
    pub scale: f64,
    /// The animation runs.
    pub animating: bool,
    /// Ticks elapsed since start (animation clock).
    pub ticks: u64,
    /// The free camera.
    pub camera: Camera,
    /// Where `ResetCamera` puts it.
    pub camera_home: Camera,
    /// Look from r along d instead.
    pub view_along_ray: bool,
    /// The ground grid.
    pub grid: Option<Grid>,
    /// Show the grid.
    pub show_grid: bool,
    /// Terminal size (columns, rows).
    pub size: (u16, u16),
    /// Cell encoding.
    pub cell_mode: CellMode,
    /// Colour depth.
    pub color: ColorMode,
    /// Show the system panel.
    pub show_panel: bool,
    /// Keyboard mode.
    pub mode: Mode,
    /// Help scroll offset.
    pub help_scroll: usize,
    /// Command history, oldest first.
    pub history: Vec<String>,
    /// Position while browsing history.
    pub history_pos: Option<usize>,
    /// Status-line message.
    pub message: Option<Message>,
    /// Show timings (false in scripts, whose output must not depend on the clock).
    pub clock: bool,
    /// How long the last hit query + solve took.
    pub query_time: Option<Duration>,
    /// The walkthrough, when open.
    pub walkthrough: Option<Walkthrough>,
    /// The cached scene render and the view it was made for.
    pub framebuffer: Option<(View, Framebuffer)>,
    /// The grid the cached render was made with.
    pub framebuffer_grid: Option<Grid>,
    /// The hidden-triangle mask generation the cached render was made with.
    pub framebuffer_mask: u64,
    /// The viewport as cells (scene + overlay), ready to draw.
    pub cells: CellGrid,
    /// Leave the loop.
    pub quit: bool,
    /// Something changed since the last draw.
    pub dirty: bool,
    /// Scene switches wait in `opening` for the loop to draw the "opening…" line first
    /// (set by the loop; without it a switch loads at once, inside `update`).
    pub defer_opening: bool,
    /// A scene of the file waiting to be opened by [`App::open_pending`].
    pub opening: Option<usize>,
}

/// Options for a new viewer.
#[derive(Debug, Clone, Copy)]
pub struct AppOptions {
    /// Terminal size.
    pub size: (u16, u16),
    /// Colour depth.
    pub color: ColorMode,
    /// Show timings.
    pub clock: bool,
}

impl App {
    /// The scene shown.
    pub fn scene(&self) -> &Scene {
        self.world.scene()
    }

    /// Opens the scene a switch left waiting (see `defer_opening`), if any.
    pub fn open_pending(&mut self) {
        if let Some(n) = self.opening.take() {
            nav::open_scene(self, n);
            self.dirty = true;
        }
    }

    /// A viewer on `scene`; `assignment` selects the assignment's camera, ray, grid and
    /// animation (SPEC §4), otherwise everything is framed on the scene.
    pub fn new(world: World, opts: AppOptions) -> App {
        let assignment = builtin::is_assignment(&world.scene().name);
        let (ray, camera, grid, scale) = initial_view(&world, assignment);
        let nav = Nav::new(world.scene());
        let cell_mode = if opts.color == ColorMode::Mono { CellMode::Ascii } else { CellMode::HalfBlock };
        let mut app = App {
            world,
            assignment,
            load_options: LoadOptions::default(),
            nav,
            gltf_view: None,
            ray,
            ray_home: ray,
            rules: Rules::default(),
            hit: None,
            focus_mode: Focus::Follow,
            focus: None,
            solution: None,
            along: Vec::new(),
            coarse: false,
            scale,
            animating: assignment,
            ticks: 0,
            camera,
            camera_home: camera,
            view_along_ray: false,
            grid,
            show_grid: true,
            size: opts.size,
            cell_mode,
            color: opts.color,
            show_panel: true,
            mode: Mode::Normal,
            help_scroll: 0,
            history: Vec::new(),
            history_pos: None,
            message: None,
            clock: opts.clock,
            query_time: None,
            walkthrough: None,
            framebuffer: None,
            framebuffer_grid: None,
            framebuffer_mask: 0,
            cells: CellGrid { cols: 0, rows: 0, cells: Vec::new() },
            quit: false,
            dirty: true,
            defer_opening: false,
            opening: None,
        };
        if app.world.scene().len() == 1 {
            app.focus = Some(0);
        }
        update::recompute(&mut app);
        app
    }

    /// Where things go on screen now.
    pub fn areas(&self) -> layout::Areas {
        layout::layout_with(self.size.0, self.size.1, self.show_panel, self.nav.show)
    }

    /// The camera the viewport uses now (the free camera, from r along d, or a glTF camera).
    pub fn view_camera(&self) -> Camera {
        if self.view_along_ray {
            let dir = self.ray.dir.normalize();
            let mut cam =
                Camera::perspective(self.ray.origin, self.ray.origin + dir * self.scale.max(1e-30), 60.0);
            // Keep "up" sensible when d is vertical.
            if dir.cross(DVec3::Y).length_squared() < 1e-12 {
                cam.up = DVec3::NEG_Z;
            }
            cam
        } else if let Some(g) = &self.gltf_view {
            g.cam
        } else {
            self.camera
        }
    }

    /// Step for turning d, in degrees.
    pub fn angle_step(&self) -> f64 {
        if self.coarse { 10.0 } else { 1.0 }
    }

    /// Step for moving r, in scene units: a round number near 1% (fine) or 10% (coarse) of the
    /// scene's size, so that coordinates stay readable.
    pub fn move_step(&self) -> f64 {
        nice(self.scale * if self.coarse { 0.1 } else { 0.01 })
    }

    /// The focus solution is a hit under the current rules.
    pub fn is_hit(&self) -> bool {
        !self.focus_hidden() && self.solution.as_ref().is_some_and(|s| s.hit(self.rules.assignment))
    }

    /// What `cast` would report for the current ray and focus (for JSON dumps and exports).
    pub fn report(&self) -> crate::report::CastReport {
        crate::report::CastReport {
            ray: self.ray,
            rules: self.rules,
            closest: self.hit,
            focus: self.focus,
            solution: self.solution.clone(),
            hidden: self.focus_hidden(),
        }
    }

    /// The focus triangle belongs to a hidden node: the ray passes through it.
    pub fn focus_hidden(&self) -> bool {
        self.focus.is_some_and(|f| self.nav.mask.as_ref().is_some_and(|m| m.contains(f)))
    }
}

/// The largest 1, 2 or 5 × 10^k not above `x` (x > 0), or 1 for nonsense input.
pub fn nice(x: f64) -> f64 {
    if !(x > 0.0 && x.is_finite()) {
        return 1.0;
    }
    let e = x.log10().floor();
    let base = 10f64.powf(e);
    let m = x / base;
    let n = if m >= 5.0 {
        5.0
    } else if m >= 2.0 {
        2.0
    } else {
        1.0
    };
    n * base
}

/// The starting ray, camera, grid and size: the assignment's (SPEC §4), or the default view
/// framed on the scene.
pub(crate) fn initial_view(world: &World, assignment: bool) -> (Ray, Camera, Option<Grid>, f64) {
    if assignment {
        let ray = Ray::new(builtin::ASSIGNMENT_ORIGIN, builtin::ASSIGNMENT_DIR)
            .expect("the assignment ray is valid");
        let cam = Camera::perspective(
            builtin::ASSIGNMENT_EYE,
            builtin::ASSIGNMENT_TARGET,
            builtin::ASSIGNMENT_FOV_DEGREES,
        );
        let grid = Grid { axis: 2, offset: 0.0, center: DVec3::ZERO, spacing: 1.0, half_count: 10 };
        (ray, cam, Some(grid), 5.0)
    } else {
        default_view(world)
    }
}

/// The default ray, camera, grid and size for a file: the camera in front (+z, glTF's
/// front) and a little above; the ray from the upper left towards what the camera sees at the
/// centre of the view (t = 1 there), or the triangle nearest the centre of the bounds; a grid
/// on the ground plane y = min.
fn default_view(world: &World) -> (Ray, Camera, Option<Grid>, f64) {
    let scene = world.scene();
    let (center, diag, min_y) = match scene.bounds {
        Some(b) => (b.center(), b.diagonal(), b.min.y),
        None => (DVec3::ZERO, 2.0, 0.0),
    };
    let diag = if diag > 0.0 && diag.is_finite() { diag } else { 1.0 };
    let cam = frame_camera(center, diag, DVec3::new(0.35, 0.3, 1.0), 45.0);
    let origin = center + DVec3::new(-0.55, 0.35, 0.6) * diag;
    let look = cam.target - cam.eye;
    let seen = world.first_hit_f32(cam.eye, look, None);
    let aim = match seen {
        Some((_, s)) => cam.eye + look * s,
        None => nearest_centroid(scene, center).unwrap_or(center),
    };
    let towards = |aim: DVec3| Ray::new(origin, aim - origin).unwrap_or(Ray { origin, dir: DVec3::NEG_Z });
    let mut ray = towards(aim);
    // What the camera sees at the centre may lie on an edge that the ray from r, in f64,
    // just misses (a triangle whose hypotenuse crosses the bounds' centre): aim at the
    // centroid of the triangle seen instead, so that the first ray always hits.
    if let Some((id, _)) = seen
        && world.closest_hit(&ray, Rules::default(), None).is_none()
    {
        ray = towards(scene.triangle(id).centroid());
    }
    let spacing = nice(diag / 8.0);
    let grid = Grid {
        axis: 1,
        offset: min_y,
        center: DVec3::new(center.x, min_y, center.z),
        spacing,
        half_count: 10,
    };
    (ray, cam, Some(grid), diag)
}

/// The centroid of the triangle whose centroid is nearest to `p`.
fn nearest_centroid(scene: &Scene, p: DVec3) -> Option<DVec3> {
    (0..scene.len())
        .map(|i| scene.triangle(i).centroid())
        .min_by(|a, b| a.distance_squared(p).total_cmp(&b.distance_squared(p)))
}

/// A perspective camera looking at `center` from direction `from`, far enough that a sphere
/// of diameter `diag` fits the vertical field of view.
pub fn frame_camera(center: DVec3, diag: f64, from: DVec3, fov_degrees: f64) -> Camera {
    let radius = diag * 0.5;
    let half = (fov_degrees.to_radians() * 0.5).min(1.5);
    let dist = (radius / half.sin()).max(1e-30) * 1.05;
    Camera::perspective(center + from.normalize() * dist, center, fov_degrees)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_numbers() {
        assert_eq!(nice(0.0566), 0.05);
        assert_eq!(nice(0.566), 0.5);
        assert_eq!(nice(3.0), 2.0);
        assert_eq!(nice(1.0), 1.0);
        assert_eq!(nice(-1.0), 1.0);
    }
}
