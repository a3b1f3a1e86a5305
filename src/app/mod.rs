//! The viewer's state, in owned parts: the world, the query (the ray and what it hits: a
//! [`CastReport`], as `cast` reports it), how it is aimed, how it is seen, the keyboard's
//! state, the scene panel, the walkthrough and the cached render. `update(&mut App, Action)`
//! changes it and recomputes what depends on the change; `ui::draw(&App)` only draws; what
//! is not a change of state comes back as an [`Effect`] for the driver.

pub mod action;
mod aim;
mod cache;
pub mod camera;
pub mod cameras;
pub mod command;
pub mod effect;
pub mod keymap;
pub mod layout;
pub mod line_edit;
pub mod nav;
pub mod scenes;
mod update;

pub use action::{Action, AnswerKey, Setting};
pub use cache::Cache;
pub use camera::frame_camera;
pub use effect::Effect;
pub use line_edit::LineEdit;
pub use nav::Nav;
pub use update::update;

use std::time::Duration;

use glam::DVec3;

use crate::geom::{Camera, Ray, Rules};
use crate::render::{CellMode, ColorMode, Grid};
use crate::report::CastReport;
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
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// The viewer.
    Normal,
    /// The `:` command line (its text is [`Input::line`]).
    Command,
    /// The help screen.
    Help,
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

/// Which camera the viewport looks through.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ViewMode {
    /// The free camera ([`View::camera`]).
    Free,
    /// From r along d.
    AlongRay,
    /// One of the file's cameras.
    Gltf(GltfView),
}

/// How the scene was opened (switching scenes opens the file again with another `scene`).
#[derive(Debug, Clone, Copy)]
pub struct Opened {
    /// The options it was loaded with.
    pub options: LoadOptions,
    /// It is the built-in assignment scene (its camera, ray, grid and animation).
    pub assignment: bool,
}

/// How the ray is aimed and which triangle is followed.
#[derive(Debug, Clone)]
pub struct Aim {
    /// Where `ResetRay` puts the ray.
    pub home: Ray,
    /// How the focus is chosen.
    pub focus: Focus,
    /// The triangles along the ray, by t (filled by `Tab`).
    pub along: Vec<Hit>,
    /// Coarse steps (10° / 10% of the scene) instead of fine (1° / 1%).
    pub coarse: bool,
    /// The animation runs.
    pub animating: bool,
    /// Ticks elapsed since start (the animation clock).
    pub ticks: u64,
    /// Degrees d has turned about y since the home ray — the animation's ticks, the ← → keys,
    /// the sweep's jumps; 0 after `r` — in [0, 360): the rotation sweep's cursor.
    pub angle: f64,
    /// How long the last hit query and solve took.
    pub query_time: Option<Duration>,
}

/// How the scene is seen.
#[derive(Debug, Clone)]
pub struct View {
    /// Which camera the viewport uses.
    pub mode: ViewMode,
    /// The free camera.
    pub camera: Camera,
    /// Where `ResetCamera` puts it.
    pub home: Camera,
    /// The ground grid.
    pub grid: Option<Grid>,
    /// Show the grid.
    pub show_grid: bool,
    /// Cell encoding.
    pub cells: CellMode,
    /// What surfaces show (`:shade`).
    pub shading: crate::render::Shading,
    /// Colour depth.
    pub color: ColorMode,
    /// The terminal's background, which the panels' colours are chosen for.
    pub theme: crate::render::color::Background,
    /// The viewport's triangle, hit and ray colours.
    pub colors: crate::render::color::SceneColors,
    /// Show the system panel.
    pub panel: bool,
    /// Terminal size (columns, rows).
    pub size: (u16, u16),
    /// The scene's size, for movement steps.
    pub scale: f64,
    /// Show timings (false in scripts, whose output must not depend on the clock).
    pub clock: bool,
    /// The rotation sweep is shown in the panel (`d`).
    pub sweep: bool,
    /// The focus triangle's edge lines drawn across the plane (`b`).
    pub sign_lines: bool,
    /// The hit test passes where an alphaMode MASK material cuts its surface out (`:alpha`;
    /// off by default, so that the maths sees triangles only).
    pub alpha: bool,
}

impl View {
    /// The glTF camera looked through, if any.
    pub fn gltf(&self) -> Option<GltfView> {
        match self.mode {
            ViewMode::Gltf(g) => Some(g),
            _ => None,
        }
    }
}

/// The keyboard's state: its mode, the command line, the help's scroll, the status message.
#[derive(Debug, Clone)]
pub struct Input {
    /// Keyboard mode.
    pub mode: Mode,
    /// The command line and its history.
    pub line: LineEdit,
    /// Help scroll offset.
    pub help_scroll: usize,
    /// Status-line message.
    pub message: Option<Message>,
}

/// The viewer's state.
pub struct App {
    /// The scene shown, with its BVH.
    pub world: World,
    /// How it was opened.
    pub opened: Opened,
    /// The ray, the rules, the closest hit, the focus triangle and its system: what `cast`
    /// would report.
    pub query: CastReport,
    /// How the ray is aimed.
    pub aim: Aim,
    /// How the scene is seen.
    pub view: View,
    /// The keyboard's state.
    pub input: Input,
    /// The scene panel (node tree) and the hidden nodes.
    pub nav: Nav,
    /// The walkthrough, when open.
    pub walk: Option<Walkthrough>,
    /// The rotation sweep of the focus triangle (`d`), when shown.
    pub sweep: Option<crate::geom::sweep::Sweep>,
    /// The viewport as drawn.
    pub cache: Cache,
    /// What the keys do (the defaults, or remapped by a config file).
    pub keymap: keymap::Keymap,
}

/// Options for a new viewer.
#[derive(Debug, Clone, Copy)]
pub struct AppOptions {
    /// Terminal size.
    pub size: (u16, u16),
    /// Colour depth.
    pub color: ColorMode,
    /// The terminal's background.
    pub theme: crate::render::color::Background,
    /// Show timings.
    pub clock: bool,
    /// How the world was loaded (a scene switch loads the file again with these).
    pub load: LoadOptions,
    /// The cell mode to start in (default: half blocks, ASCII in monochrome).
    pub cells: Option<CellMode>,
    /// The viewport's triangle, hit and ray colours.
    pub colors: crate::render::color::SceneColors,
}

impl AppOptions {
    /// A viewer of `size` in true colour, without timings (as scripts run it).
    pub fn sized(size: (u16, u16)) -> AppOptions {
        AppOptions {
            size,
            color: ColorMode::TrueColor,
            theme: Default::default(),
            clock: false,
            load: LoadOptions::default(),
            cells: None,
            colors: Default::default(),
        }
    }
}

impl App {
    /// A viewer on `world`; the built-in assignment scene (SPEC §4) starts with the
    /// assignment's camera, ray, grid and animation, a file framed.
    pub fn new(world: World, opts: AppOptions) -> App {
        let assignment = builtin::is_assignment(&world.scene().name);
        let (ray, camera, grid, scale) = initial_view(&world, assignment);
        let nav = Nav::new(world.scene());
        let cells = opts.cells.unwrap_or(if opts.color == ColorMode::Mono {
            CellMode::Ascii
        } else {
            CellMode::HalfBlock
        });
        let focus = (world.scene().len() == 1).then_some(0);
        let mut app = App {
            world,
            opened: Opened { options: opts.load, assignment },
            query: CastReport {
                ray,
                rules: Rules::default(),
                closest: None,
                focus,
                solution: None,
                hidden: false,
            },
            aim: Aim {
                home: ray,
                focus: Focus::Follow,
                along: Vec::new(),
                coarse: false,
                animating: assignment,
                ticks: 0,
                angle: 0.0,
                query_time: None,
            },
            view: View {
                mode: ViewMode::Free,
                camera,
                home: camera,
                grid,
                show_grid: true,
                cells,
                shading: crate::render::Shading::default(),
                color: opts.color,
                theme: opts.theme,
                colors: opts.colors,
                panel: true,
                size: opts.size,
                scale,
                clock: opts.clock,
                sweep: false,
                sign_lines: false,
                alpha: false,
            },
            input: Input { mode: Mode::Normal, line: LineEdit::default(), help_scroll: 0, message: None },
            nav,
            walk: None,
            sweep: None,
            cache: Cache::default(),
            keymap: keymap::Keymap::default(),
        };
        update::refresh(&mut app, update::Change::QUERY);
        app
    }

    /// The scene shown.
    pub fn scene(&self) -> &Scene {
        self.world.scene()
    }

    /// What is open besides the viewport.
    pub fn shown(&self) -> layout::Shown {
        layout::Shown {
            panel: self.view.panel,
            tree: self.nav.show,
            walk: self.walk.is_some() || self.view.sweep,
        }
    }

    /// Where things go on screen now.
    pub fn areas(&self) -> layout::Areas {
        layout::layout_with(self.view.size.0, self.view.size.1, self.shown())
    }

    /// The camera the viewport uses now (the free camera, from r along d, or a glTF camera).
    pub fn view_camera(&self) -> Camera {
        match self.view.mode {
            ViewMode::Free => self.view.camera,
            ViewMode::AlongRay => camera::along_ray(self),
            ViewMode::Gltf(g) => g.cam,
        }
    }

    /// Step for turning d, in degrees.
    pub fn angle_step(&self) -> f64 {
        if self.aim.coarse { 10.0 } else { 1.0 }
    }

    /// Step for moving r, in scene units: a round number near 1% (fine) or 10% (coarse) of the
    /// scene's size, so that coordinates stay readable.
    pub fn move_step(&self) -> f64 {
        nice(self.view.scale * if self.aim.coarse { 0.1 } else { 0.01 })
    }

    /// The focus triangle is hit under the current rules (and not hidden).
    pub fn is_hit(&self) -> bool {
        self.query.hit()
    }

    /// How the walkthrough shows numbers (for exports of what is on screen).
    pub fn number_format(&self) -> crate::walkthrough::text::NumFmt {
        self.walk
            .as_ref()
            .map(|w| crate::walkthrough::text::NumFmt { exact: w.exact, decimals: w.precision })
            .unwrap_or_default()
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
