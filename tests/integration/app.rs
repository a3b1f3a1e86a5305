//! `update`'s effect on the state, action by action, and the drawn screen on exact buffers.

use glam::DVec3;
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::style::Color;
use trisect::app::action::{Action, Axis};
use trisect::app::{App, AppOptions, Focus, Mode, update};
use trisect::render::CellMode;
use trisect::scene::{self, World};

fn assignment(size: (u16, u16)) -> App {
    let s = scene::load("@assignment", &Default::default()).unwrap();
    let bvh = World::new(s.clone());
    App::new(bvh, AppOptions::sized(size))
}

/// Runs a command as the driver would: its effect (a scene switch, an export) carried out.
fn run(app: &mut App, cmd: &str) {
    if let Some(effect) = update(app, Action::Run(cmd.to_string())) {
        trisect::driver::perform(app, effect);
    }
}

fn x(app: &App) -> [f64; 3] {
    app.query.solution.as_ref().unwrap().x.unwrap()
}

#[test]
fn the_assignment_starts_as_specified() {
    let app = assignment((100, 30));
    assert_eq!(app.query.ray.origin, DVec3::new(0.0, -3.0, 2.0));
    assert_eq!(app.query.ray.dir, DVec3::new(4.0, 4.0, 1.0));
    assert_eq!(app.view.camera.eye, DVec3::new(0.0, 0.0, 10.0));
    assert!(app.aim.animating, "the animation starts on for the built-in scene");
    assert_eq!(app.query.focus, Some(0));
    let s = app.query.solution.as_ref().unwrap();
    assert_eq!(s.system.a, [[-4.0, -2.0, 4.0], [0.0, -4.0, 4.0], [0.0, 0.0, 1.0]]);
    assert_eq!(s.system.b, [-2.0, 1.0, -1.0]);
    assert_eq!(x(&app), [0.125, -1.25, -1.0]);
    assert!(!app.is_hit() && app.query.closest.is_none());
}

#[test]
fn commands_set_the_ray_exactly_and_errors_are_shown() {
    let mut app = assignment((100, 30));
    run(&mut app, "ray 0,0,5 0,0,-1");
    assert_eq!(x(&app), [0.25, 0.5, 4.0]);
    assert!(app.is_hit());
    assert_eq!(app.query.closest.unwrap().triangle, 0);
    run(&mut app, "dir 1,2");
    let m = app.input.message.clone().unwrap();
    assert!(m.error && m.text.contains("expected three numbers"), "{m:?}");
    assert_eq!(app.query.ray.dir, DVec3::new(0.0, 0.0, -1.0), "a bad command changes nothing");
    run(&mut app, "origin 1,0,3");
    assert_eq!(app.query.ray.origin, DVec3::new(1.0, 0.0, 3.0));
    run(&mut app, "dir 0,0,0");
    assert!(app.input.message.as_ref().unwrap().text.contains("zero"));
}

#[test]
fn the_command_line_edits_and_remembers() {
    let mut app = assignment((100, 30));
    update(&mut app, Action::OpenCommand);
    for c in "tri 0".chars() {
        update(&mut app, Action::CommandInsert(c));
    }
    update(&mut app, Action::CommandSubmit);
    assert_eq!(app.input.mode, Mode::Normal);
    assert_eq!(app.aim.focus, Focus::Pinned(0));
    update(&mut app, Action::OpenCommand);
    update(&mut app, Action::CommandHistory(-1));
    match &app.input.mode {
        Mode::Command => assert_eq!((app.input.line.text.as_str(), app.input.line.cursor), ("tri 0", 5)),
        m => panic!("{m:?}"),
    }
    update(&mut app, Action::CommandCancel);
    assert_eq!(app.input.mode, Mode::Normal);
    run(&mut app, "tri 9");
    assert!(app.input.message.as_ref().unwrap().error, "triangle 9 does not exist");
}

#[test]
fn turning_keeps_the_length_of_d() {
    let mut app = assignment((100, 30));
    let len = app.query.ray.dir.length();
    for _ in 0..7 {
        update(&mut app, Action::Yaw(1.0));
        update(&mut app, Action::Pitch(-1.0));
    }
    assert_close!(app.query.ray.dir.length(), len, rel = 1e-12, "{} vs {len}", app.query.ray.dir.length());
    // 36 coarse turns make a full circle.
    update(&mut app, Action::ResetRay);
    update(&mut app, Action::ToggleStep);
    for _ in 0..36 {
        update(&mut app, Action::Yaw(1.0));
    }
    assert!((app.query.ray.dir - DVec3::new(4.0, 4.0, 1.0)).length() < 1e-12, "{:?}", app.query.ray.dir);
    // Pitch stops short of vertical instead of flipping over.
    for _ in 0..40 {
        update(&mut app, Action::Pitch(1.0));
    }
    assert!(app.query.ray.dir.y > 0.0 && app.query.ray.dir.x.hypot(app.query.ray.dir.z) > 0.0);
}

#[test]
fn moving_r_uses_round_steps() {
    let mut app = assignment((100, 30));
    update(&mut app, Action::MoveWorld(Axis::X, 1.0));
    assert_eq!(app.query.ray.origin, DVec3::new(0.05, -3.0, 2.0));
    update(&mut app, Action::ToggleStep);
    update(&mut app, Action::MoveWorld(Axis::Z, -1.0));
    assert_eq!(app.query.ray.origin, DVec3::new(0.05, -3.0, 1.5));
    update(&mut app, Action::ResetRay);
    assert_eq!(app.query.ray, app.aim.home);
}

#[test]
fn aiming_at_the_centroid_hits_it() {
    let mut app = assignment((100, 30));
    run(&mut app, "origin 0,0,5");
    update(&mut app, Action::AimAtCentroid);
    let [b, g, t] = x(&app);
    assert_close!(b, 1.0 / 3.0, rel = 1e-12, "β {b} γ {g} t {t}");
    assert_close!(g, 1.0 / 3.0, rel = 1e-12, "β {b} γ {g} t {t}");
    assert!(t > 0.0, "{b} {g} {t}");
    assert!(app.is_hit());
    assert_close!(app.query.ray.dir.length(), DVec3::new(4.0, 4.0, 1.0).length(), rel = 1e-12, "|d| is kept");
}

#[test]
fn the_last_focus_stays_when_the_ray_misses_and_pins_hold() {
    let s = trisect::generate::generate(&trisect::generate::GenKind::SharedEdge).unwrap();
    let path = std::env::temp_dir().join(format!("trisect-app-{}.gltf", std::process::id()));
    trisect::generate::write(&s, &path, trisect::generate::Container::GltfEmbedded).unwrap();
    let scene = scene::load_path(&path, &Default::default()).unwrap();
    let bvh = World::new(scene.clone());
    let mut app = App::new(bvh, AppOptions::sized((100, 30)));
    run(&mut app, "ray 0.8,0.8,1 0,0,-1");
    assert_eq!(app.query.focus, Some(1));
    run(&mut app, "ray 5,5,1 0,0,-1");
    assert_eq!(app.query.closest, None);
    assert_eq!(app.query.focus, Some(1), "the last focus stays on a miss");
    update(&mut app, Action::FocusTriangle(0));
    run(&mut app, "ray 0.8,0.8,1 0,0,-1");
    assert_eq!(app.query.focus, Some(0), "a pinned focus stays while the ray moves");
    update(&mut app, Action::FollowHit);
    assert_eq!(app.query.focus, Some(1));
    update(&mut app, Action::FocusStep(1));
    assert_eq!(app.query.focus, Some(0), "stepping wraps around");
    run(&mut app, "ray 0.5,0.5,1 0,0,-1");
    update(&mut app, Action::FollowHit);
    assert_eq!(app.query.focus, Some(0), "a ray through the shared edge goes to the lower index");
    let _ = std::fs::remove_file(path);
}

#[test]
fn assignment_rules_accept_a_triangle_behind_the_origin() {
    let mut app = assignment((100, 30));
    run(&mut app, "ray 0,0,-5 0,0,-1");
    assert!(!app.is_hit());
    assert_eq!(x(&app)[2], -6.0);
    update(&mut app, Action::ToggleAssignmentRules);
    assert!(app.is_hit(), "t ≥ 0 ignored");
    assert_eq!(app.query.closest.unwrap().t, -6.0);
    run(&mut app, "rules standard");
    assert!(!app.is_hit());
}

#[test]
fn the_animation_turns_d_about_y_at_90_degrees_per_second() {
    let mut app = assignment((100, 30));
    update(&mut app, Action::Tick(30));
    let d = app.query.ray.dir;
    // 90° about +y maps (x, y, z) to (z, y, −x).
    assert!((d - DVec3::new(1.0, 4.0, -4.0)).length() < 1e-12, "{d:?}");
    assert_eq!(app.aim.ticks, 30);
    update(&mut app, Action::ToggleAnimation);
    update(&mut app, Action::Tick(30));
    assert_eq!(app.query.ray.dir, d, "ticks do nothing while stopped");
}

#[test]
fn camera_actions_move_the_camera_and_reset_restores_it() {
    let mut app = assignment((100, 30));
    let home = app.view.camera;
    update(&mut app, Action::Orbit(15.0, 0.0));
    assert_ne!(app.view.camera.eye, home.eye);
    assert_close!(app.view.camera.distance(), home.distance(), rel = 1e-12, "orbiting keeps the distance");
    update(&mut app, Action::Zoom(2.0));
    assert_close!(app.view.camera.distance(), home.distance() / 2.0, rel = 1e-12);
    update(&mut app, Action::Pan(0.1, 0.0));
    assert_ne!(app.view.camera.target, home.target);
    update(&mut app, Action::ResetCamera);
    assert_eq!(app.view.camera, home);
    update(&mut app, Action::ToggleViewAlongRay);
    assert_eq!(app.view_camera().eye, app.query.ray.origin);
    run(&mut app, "cam 0,0,20 0,0,0 30");
    assert_eq!(app.view.camera.eye, DVec3::new(0.0, 0.0, 20.0));
    assert_eq!(app.view.mode, trisect::app::ViewMode::Free);
}

#[test]
fn the_viewport_follows_size_and_mode() {
    let mut app = assignment((100, 30));
    let w = app.cache.cells.cols;
    update(&mut app, Action::Resize(160, 48));
    assert!(app.cache.cells.cols > w, "{} vs {w}", app.cache.cells.cols);
    update(&mut app, Action::CycleRenderMode);
    assert_eq!(app.view.cells, CellMode::Braille);
    let (view, fb) = app.cache.framebuffer.as_ref().unwrap();
    assert_eq!(fb.width, app.cache.cells.cols * 2);
    assert_eq!(view.height, app.cache.cells.rows * 4);
    update(&mut app, Action::TogglePanel);
    assert_eq!(app.cache.cells.cols, 160, "without the panel the viewport takes the width");
}

#[test]
fn a_click_on_the_triangle_aims_the_ray_there() {
    let mut app = assignment((100, 30));
    run(&mut app, "origin 0,0,5");
    // The triangle is at the centre of the viewport.
    let cols = app.cache.cells.cols as u16;
    let rows = app.cache.cells.rows as u16;
    update(&mut app, Action::AimThroughCell(cols / 2, rows / 2));
    assert!(app.is_hit(), "ray {:?}", app.query.ray);
}

fn draw(app: &App) -> Buffer {
    let mut t = Terminal::new(TestBackend::new(app.view.size.0, app.view.size.1)).unwrap();
    t.draw(|f| trisect::ui::draw(f, app)).unwrap();
    t.backend().buffer().clone()
}

fn text(buf: &Buffer) -> String {
    trisect::headless::frames::buffer_text(buf)
}

#[test]
fn the_panel_shows_the_starting_system_and_why_it_misses() {
    let app = assignment((100, 30));
    let t = text(&draw(&app));
    for want in [
        "-4.000 -2.000 4.000",
        "0.000 -4.000 4.000",
        "0.000  0.000 1.000",
        "-2.000",
        "det A 16.000",
        "β 0.125",
        "γ -1.250",
        "t -1.000",
        "γ < 0: the ray passes outside edge ab",
        "✗ γ ≥ 0",
        "✓ β ≥ 0",
        "█▄ ▄█ █ ▄▀▀ ▄▀▀",
    ] {
        assert!(t.contains(want), "missing {want:?} in\n{t}");
    }
}

#[test]
fn a_narrow_tall_terminal_shows_the_system_left_and_the_solution_right() {
    let app = assignment((90, 60));
    let t = text(&draw(&app));
    let rows: Vec<&str> = t.lines().collect();
    let half = 90 / 2; // the panel's inner area starts a column or two in: the right half starts after it
    let col = |needle: &str| {
        rows.iter().enumerate().find_map(|(y, r)| r.find(needle).map(|x| (y, r[..x].chars().count())))
    };
    let (det_y, det_x) = col("det A 16.000").expect("det A shown");
    let (beta_y, beta_x) = col("β 0.125").expect("β shown");
    let (verdict_y, verdict_x) = col("✗ γ ≥ 0").expect("the failed condition shown");
    assert!(det_x < half && beta_x >= half && verdict_x >= half, "det at {det_x}, β at {beta_x}\n{t}");
    // The right column starts at the top of the panel.
    let (head_y, _) = col("Triangle 0").expect("heading");
    assert_eq!(beta_y, head_y, "β beside the triangle's heading\n{t}");
    assert!(det_y > beta_y && verdict_y > beta_y, "{t}");
}

#[test]
fn the_panel_shows_a_hit() {
    let mut app = assignment((100, 30));
    run(&mut app, "ray 0,0,5 0,0,-1");
    let t = text(&draw(&app));
    for want in ["β 0.250", "γ 0.500", "t 4.000", "✓ t ≥ 0", "█ █ █ ▀█▀", "at (0.000, 0.000, 1.000)"]
    {
        assert!(t.contains(want), "missing {want:?} in\n{t}");
    }
}

fn reddish(c: Color) -> bool {
    matches!(c, Color::Rgb(r, g, b) if r > 120 && r > 2 * g.max(b))
}

fn bluish(c: Color) -> bool {
    matches!(c, Color::Rgb(r, _, b) if b > 100 && b > r + 40)
}

#[test]
fn the_hit_triangle_is_red_and_others_blue() {
    let mut app = assignment((100, 30));
    run(&mut app, "ray 3,3,5 0,0,-1"); // misses: the triangle is blue
    let buf = draw(&app);
    let vp = trisect::app::layout::layout(100, 30, true).viewport;
    let cell = |b: &Buffer| b.cell((vp.width / 2, vp.height / 2)).unwrap().clone();
    let c = cell(&buf);
    assert!(bluish(c.fg) || bluish(c.bg), "triangle centre {c:?} should be blue before a hit");
    run(&mut app, "ray 0,0.5,5 0,0,-1");
    let c = cell(&draw(&app));
    assert!(reddish(c.fg) || reddish(c.bg), "triangle centre {c:?} should be red on a hit");
}

#[test]
fn help_is_generated_from_the_keymap() {
    let mut app = assignment((100, 40));
    update(&mut app, Action::ToggleHelp);
    let t = text(&draw(&app));
    for b in trisect::app::keymap::normal().iter().take(12) {
        assert!(t.contains(b.help), "help lacks {:?}", b.help);
    }
    assert!(t.contains("<Left> <Right>"), "keys with the same help are listed together:\n{t}");
}

#[test]
fn the_readme_lists_every_key() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let keymap = trisect::app::keymap::normal()
        .into_iter()
        .chain(trisect::app::keymap::nodes())
        .chain(trisect::app::keymap::walkthrough());
    for b in keymap {
        let key = format!("`{}`", b.key);
        assert!(readme.contains(&key), "README.md does not mention {key} ({})", b.help);
    }
}

/// The walkthrough's method and steps, and the focus along the ray, are reachable by
/// commands as by keys, with the same effect.
#[test]
fn walkthrough_and_along_ray_keys_have_commands() {
    let mut by_key = assignment((120, 40));
    let mut by_cmd = assignment((120, 40));
    update(&mut by_key, Action::ToggleWalkthrough);
    run(&mut by_cmd, "walk on");
    update(&mut by_key, Action::ToggleMethod);
    run(&mut by_cmd, "method cramer");
    run(&mut by_cmd, "method cramer"); // setting, not toggling
    let w = |a: &App| a.walk.as_ref().map(|w| (w.cramer, w.index));
    assert_eq!(w(&by_key), w(&by_cmd));
    assert_eq!(w(&by_cmd).map(|w| w.0), Some(true));
    update(&mut by_key, Action::WalkJump(true));
    run(&mut by_cmd, "page last");
    assert_eq!(w(&by_key), w(&by_cmd));
    assert!(w(&by_cmd).unwrap().1 > 0);
    update(&mut by_key, Action::WalkStep(-1));
    run(&mut by_cmd, "page prev");
    assert_eq!(w(&by_key), w(&by_cmd));
    run(&mut by_cmd, "page first");
    assert_eq!(w(&by_cmd).map(|w| w.1), Some(0));
    run(&mut by_cmd, "method elimination");
    assert_eq!(w(&by_cmd).map(|w| w.0), Some(false));
    run(&mut by_cmd, "page sideways");
    assert!(by_cmd.input.message.as_ref().is_some_and(|m| m.error && m.text.contains(":page takes")));
    // Along the ray (a cube seen through two faces): Tab and :along next agree.
    let cube = scene::load("scenes/cube.glb", &Default::default()).unwrap();
    let new = |s: &scene::Scene| App::new(World::new(s.clone()), AppOptions::sized((100, 30)));
    let (mut a, mut b) = (new(&cube), new(&cube));
    for app in [&mut a, &mut b] {
        run(app, "ray 0.1,0.2,5 0,0,-1");
    }
    let first = a.query.focus;
    update(&mut a, Action::CycleAlongRay(1));
    run(&mut b, "along next");
    assert_eq!(a.query.focus, b.query.focus);
    assert_ne!(a.query.focus, first, "the next triangle along the ray is another one");
    run(&mut b, "along prev");
    assert_eq!(b.query.focus, first);
}

/// Aiming redraws only the overlay: the scene's render is kept (the same buffer) while the
/// ray turns, moves or is set, and made anew when the camera moves or the size changes.
#[test]
fn aiming_keeps_the_scene_render_and_the_camera_renews_it() {
    let mut app = assignment((120, 40));
    update(&mut app, Action::ToggleAnimation);
    let render =
        |a: &App| a.cache.framebuffer.as_ref().map(|(_, fb)| fb.tri.as_ptr() as usize).expect("rendered");
    let first = render(&app);
    update(&mut app, Action::Yaw(1.0));
    update(&mut app, Action::Pitch(1.0));
    run(&mut app, "ray 0,0,5 0,0,-1");
    run(&mut app, "origin 0.5,0,5");
    assert_eq!(render(&app), first, "aiming re-rendered the scene");
    update(&mut app, Action::Orbit(-15.0, 0.0));
    let orbited = render(&app);
    assert_ne!(orbited, first, "the camera moved but the old render is shown");
    update(&mut app, Action::Resize(100, 30));
    assert_ne!(render(&app), orbited, "a new size needs a new render");
}

/// The ray is drawn green (the assignment's colour): a ray across the view in front of the
/// triangle colours a run of cells with exactly the ray's colour, along its row; behind the
/// triangle, it is dimmed where hidden.
#[test]
fn the_ray_is_green_across_the_view() {
    let mut app = assignment((100, 30));
    update(&mut app, Action::ToggleAnimation);
    let vp = trisect::app::layout::layout(100, 30, true).viewport;
    // The ray's colours are palette entries (83 bright green, 22 dim green): true colour sends
    // them as entries.
    let green = |c: Color| c == Color::Indexed(83);
    let dim = |c: Color| c == Color::Indexed(22);
    let count = |app: &App, f: &dyn Fn(Color) -> bool| {
        let buf = draw(app);
        let mut rows = std::collections::BTreeSet::new();
        let mut n = 0;
        for y in vp.y..vp.bottom() {
            for x in vp.x..vp.right() {
                let c = buf.cell((x, y)).unwrap();
                if f(c.fg) || f(c.bg) {
                    n += 1;
                    rows.insert(y);
                }
            }
        }
        (n, rows.len())
    };
    run(&mut app, "ray -3,0.3,2 1,0,0"); // in front of the triangle (z = 1), across the view
    let (n, rows) = count(&app, &green);
    assert!(n >= 20 && rows <= 2, "{n} green cells on {rows} rows");
    assert_eq!(count(&app, &dim).0, 0, "nothing hides a ray in front");
    run(&mut app, "ray -3,0.3,0 1,0,0"); // behind it: the middle part is hidden
    let (hidden, _) = count(&app, &dim);
    assert!(hidden >= 5, "only {hidden} dimmed cells where the triangle hides the ray");
}
