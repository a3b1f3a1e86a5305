//! The file's scenes: asking for another one (the driver opens it: a load that can take
//! seconds, shown with its progress and cancellable) and starting the viewer over on it.

use super::effect::Effect;
use super::update::{Change, error, info};
use super::{Action, App, Focus, Nav, ViewMode, initial_view};
use crate::scene::{LoadOptions, World};

/// Applies a scene action: `Some(Effect::OpenScene)` when a scene is to be opened.
pub(super) fn apply(app: &mut App, action: Action) -> (Change, Option<Effect>) {
    let count = app.world.scene().document.scenes.len();
    let n = match action {
        Action::SwitchScene(n) => n,
        Action::CycleScene(step) => {
            if count < 2 {
                error(
                    app,
                    if count == 0 { "the file defines no scenes" } else { "the file has only one scene" },
                );
                return (Change::NONE, None);
            }
            let cur = app.world.scene().document.scene.unwrap_or(0) as i64;
            (cur + step as i64).rem_euclid(count as i64) as usize
        }
        other => unreachable!("not a scene action: {other:?}"),
    };
    if n >= count {
        let have = if count == 0 { "no scenes".to_string() } else { format!("scenes 0..{}", count - 1) };
        error(app, &format!(":scene {n}: the file has {have}"));
        return (Change::NONE, None);
    }
    info(app, &format!("opening scene {n} ({})…", crate::fmt::range(count, "scenes")));
    (Change::NONE, Some(Effect::OpenScene(n)))
}

/// What opening scene `n` of the file takes: its name and the options.
pub fn request(app: &App, n: usize) -> (String, LoadOptions) {
    (app.world.scene().name.clone(), LoadOptions { scene: Some(n), ..app.opened.options })
}

impl App {
    /// Puts `world` in place: the scene panel (keeping whether it shows), the query's hit and
    /// focus, the camera and grid framed as `initial_view` says; returns the ray it would
    /// start with (the caller decides whether to take it).
    fn replace_world(&mut self, world: World, assignment: bool) -> crate::geom::Ray {
        let (ray, camera, grid, scale) = initial_view(&world, assignment);
        let show = self.nav.show;
        self.nav = Nav::new(world.scene());
        self.nav.show = show;
        self.world = world;
        self.query.focus = None;
        self.query.closest = None;
        self.query.solution = None;
        self.aim.focus = Focus::Follow;
        self.aim.along.clear();
        self.view.camera = camera;
        self.view.home = camera;
        self.view.grid = grid;
        self.view.scale = scale;
        self.view.mode = ViewMode::Free;
        self.cache.framebuffer = None;
        ray
    }

    /// Puts a typed triangle (`:tri a b c`) in place of the scene: the camera frames it, the
    /// ray stays (and stops turning), the triangle is the focus; display settings kept.
    pub fn install_typed(&mut self, world: World) {
        self.replace_world(world, false);
        // A typed triangle is there to be studied: the ray holds still (`a` turns it again).
        self.aim.animating = false;
        self.query.focus = Some(0);
        let t = self.world.scene().triangle(0);
        let v = |p: glam::DVec3| crate::fmt::vec_short(p);
        info(self, &format!("typed triangle a = {}, b = {}, c = {}", v(t.a), v(t.b), v(t.c)));
    }

    /// Starts the viewer over on `world`, scene `n` of the same file (opened as
    /// [`request`] says): focus, hidden nodes and the panel's selection reset, the view
    /// framed; display settings kept.
    pub fn install_scene(&mut self, world: World, n: usize) {
        let ray = self.replace_world(world, self.opened.assignment);
        self.query.focus = (self.world.scene().len() == 1).then_some(0);
        self.opened.options.scene = Some(n);
        self.query.ray = ray;
        self.aim.home = ray;
        self.aim.angle = 0.0;
        let count = self.world.scene().document.scenes.len();
        let name = self.world.scene().document.scenes[n]
            .name
            .as_deref()
            .map(|s| format!(" \"{}\"", crate::safe::safe(s)))
            .unwrap_or_default();
        let tris = crate::fmt::count(self.world.scene().len(), "triangle", "triangles");
        info(self, &format!("scene {n}{name} ({}): {tris}", crate::fmt::range(count, "scenes")));
        super::update::refresh(self, Change::QUERY);
    }
}
