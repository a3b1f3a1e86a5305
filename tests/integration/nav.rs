//! Scene navigation, action by action: the scene panel (node tree), hidden nodes, scene
//! switching, glTF cameras, finding nodes and triangles — and that `inspect --format json`
//! carries what the panel shows. Most of it runs on the sample corpus and skips without it.

use crate::support as common;

use std::path::PathBuf;

use common::{Rng, sample, samples_dir};
use glam::DVec3;
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::style::{Color, Modifier};
use trisect::app::action::Action;
use trisect::app::{App, AppOptions, Focus, update};
use trisect::geom::Ray;
use trisect::geom::camera::Projection;
use trisect::render::ColorMode;
use trisect::scene::bvh::{Rules, brute_force};
use trisect::scene::{self, LoadOptions, Scene, World};

fn app_for(scene: Scene, size: (u16, u16)) -> App {
    let bvh = World::new(scene.clone());
    App::new(bvh, AppOptions::sized(size))
}

fn corpus(path: &str, size: (u16, u16)) -> Option<App> {
    sample(path).map(|s| app_for(s, size))
}

/// Runs a command as the driver would: its effect (a scene switch, an export) carried out.
fn run(app: &mut App, cmd: &str) {
    if let Some(effect) = update(app, Action::Run(cmd.to_string())) {
        trisect::driver::perform(app, effect);
    }
}

fn message(app: &App) -> String {
    app.input.message.as_ref().map(|m| m.text.clone()).unwrap_or_default()
}

fn assert_no_error(app: &App, what: &str) {
    if let Some(m) = &app.input.message {
        assert!(!m.error, "{what}: {}", m.text);
    }
}

fn hit_node(app: &App) -> Option<usize> {
    app.query.closest.map(|h| app.scene().origin(h.triangle).node)
}

const NEG: &str = "NegativeScaleTest/glTF-Binary/NegativeScaleTest.glb";
const CAMERAS: &str = "Cameras/glTF/Cameras.gltf";
const SCENES: &str = "MultipleScenes/glTF/MultipleScenes.gltf";
const SIMPLE: &str = "SimpleMeshes/glTF/SimpleMeshes.gltf";
const SKELETONS: &str = "RecursiveSkeletons/glTF-Binary/RecursiveSkeletons.glb";

/// NegativeScaleTest's node 5 ("NotShiny1") is an icosphere in front of the background
/// quad (node 1): a ray straight down −z through its centre hits it first.
fn aim_at_not_shiny(app: &mut App) {
    let centre = scene_bounds_of(app, 5);
    run(app, &format!("ray {},{},5 0,0,-1", centre.x, centre.y));
    assert_eq!(hit_node(app), Some(5), "the ray should hit NotShiny1 first: {:?}", app.query.closest);
}

fn scene_bounds_of(app: &App, node: usize) -> DVec3 {
    let r = app.nav.tree.triangles[node].clone();
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for i in r {
        for v in app.scene().triangles[i] {
            lo = lo.min(app.scene().vertices[v as usize]);
            hi = hi.max(app.scene().vertices[v as usize]);
        }
    }
    (lo + hi) * 0.5
}

#[test]
fn hiding_a_node_lets_the_ray_through_and_showing_it_restores_the_hit() {
    let Some(mut app) = corpus(NEG, (100, 30)) else { return };
    aim_at_not_shiny(&mut app);
    let before = app.query.closest.unwrap();
    run(&mut app, "hide 5");
    assert_no_error(&app, ":hide 5");
    assert!(app.nav.hidden[5] && app.nav.hidden_count() == 1);
    let after = app.query.closest.expect("the background is behind the sphere");
    assert_ne!(hit_node(&app), Some(5));
    assert!(after.t > before.t, "the new hit lies behind the hidden one: {after:?} vs {before:?}");
    assert_eq!(app.nav.through_hidden.map(|h| h.triangle), Some(before.triangle), "the panel says so");
    assert_eq!(app.nav.through_hidden.map(|h| app.scene().origin(h.triangle).node), Some(5));
    // The viewport no longer draws the hidden node's triangles (and draws what they hid).
    let in_node = |app: &App| {
        let r = app.nav.tree.triangles[5].clone();
        app.cache.framebuffer.as_ref().unwrap().1.tri.iter().filter(|t| r.contains(&(**t as usize))).count()
    };
    assert_eq!(in_node(&app), 0, "hidden triangles are not drawn");
    run(&mut app, "show 5");
    assert!(in_node(&app) > 0, "shown again, they are drawn again");
    assert_eq!(app.query.closest, Some(before));
    assert_eq!(app.nav.through_hidden, None);
    assert!(app.nav.mask.is_none(), "nothing hidden: no mask at all");
}

#[test]
fn hiding_a_parent_hides_the_nodes_below_it_and_isolate_hides_all_others() {
    let Some(mut app) = corpus(NEG, (100, 30)) else { return };
    aim_at_not_shiny(&mut app);
    // Node 7 "Not Shiny Parent" holds nodes 5 and 6.
    run(&mut app, "hide 7");
    assert!(app.nav.hidden[7] && app.nav.hidden[5] && app.nav.hidden[6] && !app.nav.hidden[1]);
    assert_ne!(hit_node(&app), Some(5));
    run(&mut app, "show all");
    assert_eq!(hit_node(&app), Some(5));
    // Isolating the background leaves only it: the ray now reaches it through the sphere.
    run(&mut app, "isolate 1");
    assert_eq!(app.nav.hidden_count(), app.nav.tree.order.len() - 1);
    assert_eq!(hit_node(&app), Some(1));
    // The hit is exactly brute force over the visible triangles, for seeded rays too.
    let mut rng = Rng::new(11);
    for _ in 0..200 {
        let o = DVec3::new(rng.f64() * 10.0 - 5.0, rng.f64() * 9.0 - 4.5, 4.0);
        let d = DVec3::new(rng.f64() - 0.5, rng.f64() - 0.5, -1.0 - rng.f64());
        update(&mut app, Action::SetRay { origin: o, dir: d });
        let ray = Ray::new(o, d).unwrap();
        let slow = brute_force(app.scene(), &ray, Rules::default(), app.nav.mask.as_ref());
        assert_eq!(app.query.closest.map(|h| h.triangle), slow.map(|h| h.triangle), "ray {ray:?}");
        assert!(app.query.closest.is_none_or(|h| app.scene().origin(h.triangle).node == 1));
    }
    update(&mut app, Action::ShowAll);
    assert_eq!(app.nav.hidden_count(), 0);
}

#[test]
fn the_selection_keys_hide_isolate_and_frame() {
    let Some(mut app) = corpus(NEG, (100, 30)) else { return };
    aim_at_not_shiny(&mut app);
    update(&mut app, Action::ToggleNodeKeys);
    assert!(app.nav.show && app.nav.keys);
    assert_eq!(app.nav.selected, Some(5), "the selection starts at the hit node");
    // Keys now go to the panel: ↓ selects the next row instead of tilting d.
    let d = app.query.ray.dir;
    let down =
        trisect::app::keymap::action_for(&app, &trisect::input::Key::plain(trisect::input::KeyCode::Down));
    assert_eq!(down, Some(Action::SelectStep(1)));
    update(&mut app, down.unwrap());
    assert_eq!(app.query.ray.dir, d);
    assert_eq!(app.nav.selected, Some(6));
    update(&mut app, Action::SelectStep(-1));
    update(&mut app, Action::ToggleHidden);
    assert!(app.nav.hidden[5]);
    update(&mut app, Action::ToggleHidden);
    assert!(!app.nav.hidden[5]);
    update(&mut app, Action::Isolate(None));
    assert_eq!(hit_node(&app), Some(5), "isolating the hit node keeps the hit");
    assert_eq!(app.nav.hidden_count(), app.nav.tree.order.len() - 1);
    update(&mut app, Action::ShowAll);
    // Folding the parent, then unfolding it.
    update(&mut app, Action::ExpandSelected(false));
    assert_eq!(app.nav.selected, Some(7), "folding a leaf selects its parent");
    update(&mut app, Action::ExpandSelected(false));
    assert!(!app.nav.expanded[7] && app.nav.row_of(5).is_none());
    update(&mut app, Action::ToggleExpand);
    assert!(app.nav.row_of(5).is_some());
    update(&mut app, Action::FrameNode(None));
    let target = app.view.camera.target;
    let b = subtree_bounds(&app, 7);
    assert_close!(target, b, rel = 5e-10, "framed on the parent's subtree: {target:?} vs {b:?}");
    update(&mut app, Action::ToggleNodeKeys);
    assert!(!app.nav.keys && app.nav.show, "Esc/n give the keys back; the panel stays");
}

fn subtree_bounds(app: &App, node: usize) -> DVec3 {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for &n in app.nav.tree.subtree(node) {
        for i in app.nav.tree.triangles[n].clone() {
            for v in app.scene().triangles[i] {
                lo = lo.min(app.scene().vertices[v as usize]);
                hi = hi.max(app.scene().vertices[v as usize]);
            }
        }
    }
    (lo + hi) * 0.5
}

#[test]
fn find_node_selects_and_frames_it() {
    let Some(mut app) = corpus(NEG, (100, 30)) else { return };
    run(&mut app, "find node NotShinyMinus1");
    assert_no_error(&app, ":find node");
    assert!(app.nav.show, "the panel opens");
    assert_eq!(app.nav.selected, Some(6));
    assert_close!(app.view.camera.target, subtree_bounds(&app, 6), rel = 5e-10);
    // Part of a name, any case: the first match in scene order.
    run(&mut app, "find node shiny");
    assert_eq!(app.nav.selected, Some(7), "\"Not Shiny Parent\" comes first: {}", message(&app));
    assert!(message(&app).contains("first of"), "{}", message(&app));
    run(&mut app, "find node NoSuchNode");
    assert!(app.input.message.as_ref().unwrap().error);
    assert_eq!(app.nav.selected, Some(7), "a failed search changes nothing");
}

#[test]
fn next_and_previous_triangle_stay_in_the_focus_mesh() {
    let Some(mut app) = corpus(NEG, (100, 30)) else { return };
    let o = scene::TriangleOrigin { node: 5, mesh: 5, primitive: 0, instance: None, local: 0 };
    run(&mut app, "tri 5/5/0/0");
    let first = app.scene().find(&o).unwrap();
    assert_eq!(app.aim.focus, Focus::Pinned(first));
    let range = app.nav.tree.triangles[5].clone();
    assert_eq!((range.start, range.len()), (first, 1280));
    update(&mut app, Action::FocusInMesh(1));
    assert_eq!(app.query.focus, Some(first + 1));
    update(&mut app, Action::FocusInMesh(-1));
    update(&mut app, Action::FocusInMesh(-1));
    assert_eq!(app.query.focus, Some(range.end - 1), "wraps to the mesh's last triangle, not the scene's");
    assert_eq!(app.scene().origin(range.end - 1).node, 5);
    run(&mut app, "tri next");
    assert_eq!(app.query.focus, Some(first), "and back to its first");
    // The keys.
    let k = |c| trisect::app::keymap::lookup(&trisect::input::Key::char(c), false);
    assert_eq!(k('}'), Some(Action::FocusInMesh(1)));
    assert_eq!(k('{'), Some(Action::FocusInMesh(-1)));
}

#[test]
fn tri_by_index_and_by_origin_and_aiming_at_the_centroid() {
    let Some(mut app) = corpus(SIMPLE, (100, 30)) else { return };
    // SimpleMeshes: one mesh on two nodes, the second moved +1 along x.
    run(&mut app, "tri 1");
    assert_eq!(app.query.focus, Some(1));
    assert_eq!(app.scene().origin(1).node, 1);
    run(&mut app, "tri 0/0/0/0");
    assert_eq!(app.query.focus, Some(0));
    run(&mut app, "tri 1/0/0/0");
    assert_eq!(app.query.focus, Some(1));
    run(&mut app, "tri 1/0/0/1");
    assert!(app.input.message.as_ref().unwrap().error, "no such triangle");
    assert_eq!(app.query.focus, Some(1));
    let len = app.query.ray.dir.length();
    run(&mut app, "aim");
    assert_eq!(app.query.closest.map(|h| h.triangle), Some(1), "aiming at the centroid hits the focus");
    let h = app.query.closest.unwrap();
    assert!((h.beta - 1.0 / 3.0).abs() < 1e-9 && (h.gamma - 1.0 / 3.0).abs() < 1e-9, "{h:?}");
    assert!((app.query.ray.dir.length() - len).abs() < 1e-12 * len, "|d| is kept");
    update(&mut app, Action::FocusTriangle(0));
    update(&mut app, Action::AimAtCentroid);
    assert_eq!(app.query.closest.map(|h| h.triangle), Some(0));
}

#[test]
fn switching_scenes_reloads_the_file_and_starts_over() {
    let Some(mut app) = corpus(SCENES, (100, 30)) else { return };
    assert_eq!(app.scene().document.scene, Some(1), "the file's default scene");
    let square = app.scene().clone();
    assert_eq!(square.len(), 2);
    run(&mut app, "tri 1");
    run(&mut app, "scene 0");
    assert_no_error(&app, ":scene 0");
    assert_eq!(app.scene().document.scene, Some(0));
    assert_eq!(app.scene().len(), 1, "scene 0 is the triangle");
    let tri = app.scene().triangle(0);
    // The triangle lies on the square's first half, but it is another node's other mesh.
    let o = app.scene().origin(0);
    assert_eq!((o.node, o.mesh), (0, 0));
    assert!(
        (0..2).all(|i| (square.origin(i).node, square.origin(i).mesh) == (1, 1)),
        "a different triangle set"
    );
    assert_eq!(app.aim.focus, Focus::Follow, "the focus starts over");
    assert_eq!(app.query.focus, Some(0), "a one-triangle scene focuses its triangle");
    assert_eq!(app.nav.tree.order, vec![0]);
    assert_eq!(hit_node(&app), Some(0), "the new scene is framed and the starting ray hits it");
    // The BVH was rebuilt for the new triangles.
    let c = tri.centroid();
    run(&mut app, &format!("ray {},{},2 0,0,-1", c.x, c.y));
    assert_eq!(app.query.closest.map(|h| h.triangle), Some(0));
    // The key cycles back to scene 1.
    assert_eq!(
        trisect::app::keymap::lookup(&trisect::input::Key::char('S'), false),
        Some(Action::CycleScene(1))
    );
    let effect = update(&mut app, Action::CycleScene(1)).expect("a scene to open");
    trisect::driver::perform(&mut app, effect);
    assert_eq!((app.scene().document.scene, app.scene().len()), (Some(1), 2));
    run(&mut app, "scene 2");
    let m = app.input.message.clone().unwrap();
    assert!(m.error && m.text.contains("scenes 0..1"), "{m:?}");
    assert_eq!(app.scene().document.scene, Some(1));
}

#[test]
fn looking_through_the_files_cameras() {
    let Some(mut app) = corpus(CAMERAS, (100, 30)) else { return };
    let free = app.view.camera;
    // Camera 0 is perspective (yfov 0.7) on node 1 at (0.5, 0.5, 3), looking down −z.
    run(&mut app, "view camera 0");
    assert_no_error(&app, ":view camera 0");
    let cam = app.view_camera();
    assert_close!(cam.eye, DVec3::new(0.5, 0.5, 3.0), rel = 5e-10, "{:?}", cam.eye);
    assert_close!(cam.basis().forward, DVec3::NEG_Z, rel = 5e-10, "{:?}", cam.basis().forward);
    assert_close!(cam.basis().up, DVec3::Y, rel = 5e-10);
    match cam.projection {
        Projection::Perspective { yfov } => assert!((yfov - 0.7).abs() < 1e-6, "{yfov}"),
        p => panic!("{p:?}"),
    }
    // What the camera sees: the ray through the viewport's centre hits the quad.
    let (view, fb) = app.cache.framebuffer.as_ref().unwrap();
    assert_eq!(view.camera, cam, "the viewport renders through it");
    let vp = app.areas().viewport;
    let (px, py) = app.view.cells.pixels_per_cell();
    let (w, h) = (vp.width as usize * px, vp.height as usize * py);
    assert_eq!((view.width, view.height), (w, h), "the aspect comes from the viewport");
    assert_ne!(fb.tri[(h / 2) * w + w / 2], trisect::render::NO_TRIANGLE);
    // Camera 1 is orthographic with ymag 1.
    run(&mut app, "view camera 1");
    let cam = app.view_camera();
    assert_eq!(cam.projection, Projection::Orthographic { ymag: 1.0 });
    assert_close!(cam.eye, DVec3::new(0.5, 0.5, 3.0), rel = 5e-10);
    // Orthographic: the quad (y from 0 to 0.707, the camera at y = 0.5, ymag 1) fills the
    // rows whose parallel rays meet it.
    let (view, fb) = app.cache.framebuffer.as_ref().unwrap();
    let covered =
        (0..view.height).filter(|y| fb.tri[y * view.width + view.width / 2] != trisect::render::NO_TRIANGLE);
    let rows = covered.count() as f64 / view.height as f64;
    assert!((rows - 0.7066 / 2.0).abs() < 0.05, "the quad covers {rows} of the height");
    run(&mut app, "view camera 2");
    assert!(app.input.message.as_ref().unwrap().error);
    run(&mut app, "view camera");
    assert!(
        message(&app).contains("0 perspective") && message(&app).contains("1 orthographic"),
        "{}",
        message(&app)
    );
    run(&mut app, "view free");
    assert_eq!(app.view_camera(), free);
    // The key cycles through them and back to the free camera.
    for want in [Some(0), Some(1), None] {
        update(&mut app, Action::CycleCamera);
        assert_eq!(app.view.gltf().map(|g| g.camera), want);
    }
    // Orbiting from a glTF camera continues from it.
    run(&mut app, "view camera 0");
    update(&mut app, Action::Orbit(15.0, 0.0));
    assert!(app.view.gltf().is_none());
    // Its orbit centre is where it looks at the quad (y = 0.5 on the tilted quad: z ≈ −0.5).
    assert!(
        (app.view.camera.target - DVec3::new(0.5, 0.5, -0.50068)).length() < 1e-3,
        "{:?}",
        app.view.camera
    );
}

#[test]
fn the_ray_from_a_camera_starts_at_it_and_looks_along_its_view() {
    let Some(mut app) = corpus(CAMERAS, (100, 30)) else { return };
    let len = app.query.ray.dir.length();
    run(&mut app, "ray camera 1");
    assert_no_error(&app, ":ray camera 1");
    assert_close!(app.query.ray.origin, DVec3::new(0.5, 0.5, 3.0), rel = 5e-10, "{:?}", app.query.ray.origin);
    assert_close!(app.query.ray.dir, DVec3::NEG_Z * len, rel = 5e-10, "{:?}", app.query.ray.dir);
    let h = app.query.closest.expect("the camera looks at the quad");
    assert!(h.t > 0.0);
    run(&mut app, "ray camera 5");
    assert!(app.input.message.as_ref().unwrap().error);
}

#[test]
fn a_file_without_cameras_keeps_the_framed_default() {
    let Some(mut app) = corpus(SIMPLE, (100, 30)) else { return };
    let home = app.view.camera;
    run(&mut app, "view camera 0");
    assert!(app.input.message.as_ref().unwrap().error);
    assert_eq!(app.view_camera(), home);
    update(&mut app, Action::CycleCamera);
    assert_eq!(app.view_camera(), home);
}

/// The hit node's ancestors open and it is selected; large trees scroll to it.
#[test]
fn the_hit_node_is_highlighted_and_revealed_in_a_large_tree() {
    let Some(mut app) = corpus(SKELETONS, (100, 30)) else { return };
    let n = app.nav.tree.order.len();
    assert!(n > 200, "RecursiveSkeletons has {n} nodes");
    update(&mut app, Action::ToggleScenePanel);
    // Aim at the deepest mesh node's first triangle centroid.
    let deepest = *app
        .nav
        .tree
        .order
        .iter()
        .filter(|i| !app.nav.tree.triangles[**i].is_empty())
        .max_by_key(|i| app.nav.tree.depth[**i])
        .unwrap();
    let first = app.nav.tree.triangles[deepest].start;
    update(&mut app, Action::FocusTriangle(first));
    update(&mut app, Action::AimAtCentroid);
    update(&mut app, Action::FollowHit);
    let hit = hit_node(&app).expect("a hit");
    assert_eq!(app.nav.hit_node, Some(hit));
    assert_eq!(app.nav.selected, Some(hit));
    assert!(app.nav.tree.ancestors(hit).all(|a| app.nav.expanded[a]), "its ancestors are open");
    let row = app.nav.row_of(hit).expect("listed");
    let (rect, style) = app.areas().tree.unwrap();
    let (rows, _) = trisect::app::nav::list_rows(trisect::app::nav::inner_height(rect.height, style));
    assert!(app.nav.scroll <= row && row < app.nav.scroll + rows, "row {row} scrolled into view");
    let text = trisect::headless::frames::buffer_text(&draw(&app));
    let label = format!(" {hit} {}", app.scene().node_label(hit));
    assert!(
        text.lines().any(|l| l.contains("›●") && l.contains(&label)),
        "the hit node's row is drawn, selected and marked:\n{text}"
    );
    // Paging through the whole tree keeps the selection in view.
    update(&mut app, Action::ToggleNodeKeys);
    update(&mut app, Action::ExpandAll(None, true));
    assert_eq!(app.nav.rows.len(), n);
    for _ in 0..(n / 10 + 2) {
        update(&mut app, Action::SelectStep(10));
        let row = app.nav.row_of(app.nav.selected.unwrap()).unwrap();
        assert!(app.nav.scroll <= row && row < app.nav.scroll + rows);
    }
    assert_eq!(app.nav.selected, app.nav.rows.last().copied());
    update(&mut app, Action::SelectEdge(false));
    assert_eq!((app.nav.selected, app.nav.scroll), (Some(app.nav.tree.order[0]), 0));
}

/// A chain of 10,000 nodes: walking, listing, selecting, framing, hiding and drawing are
/// iterative and finish (a recursive walk would overflow the stack here).
#[test]
fn a_ten_thousand_deep_chain_neither_hangs_nor_overflows() {
    use trisect::generate::{self, Container, GenMesh, GenNode, GenScene, GenTransform};
    const N: usize = 10_000;
    let mesh = GenMesh {
        name: "tri".into(),
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        indices: vec![0, 1, 2],
    };
    let nodes = (0..N)
        .map(|i| GenNode {
            name: format!("n{i}"),
            mesh: (i % 1000 == 999).then_some(0),
            transform: GenTransform::Trs {
                translation: [0.0, 0.0, 0.001],
                rotation: [0.0, 0.0, 0.0, 1.0],
                scale: [1.0; 3],
            },
            children: if i + 1 < N { vec![i + 1] } else { vec![] },
        })
        .collect();
    let g = GenScene { meshes: vec![mesh], nodes, roots: vec![0] };
    let path: PathBuf = common::scratch("chain").join("chain.gltf");
    generate::write(&g, &path, Container::GltfEmbedded).unwrap();
    let scene = scene::load_path(&path, &LoadOptions::default()).unwrap();
    assert_eq!(scene.len(), 10);
    let mut app = app_for(scene, (100, 30));
    assert_eq!(app.nav.tree.depth[N - 1], N - 1);
    update(&mut app, Action::ToggleNodeKeys);
    run(&mut app, "expand all");
    assert_eq!(app.nav.rows.len(), N);
    update(&mut app, Action::SelectEdge(true));
    assert_eq!(app.nav.selected, Some(N - 1));
    update(&mut app, Action::FrameNode(None));
    update(&mut app, Action::Isolate(None));
    assert_eq!(app.nav.hidden_count(), N - 1);
    run(&mut app, "show all");
    run(&mut app, "hide 0");
    assert_eq!(app.nav.hidden_count(), N);
    assert!(app.nav.mask.as_ref().is_some_and(|m| m.count() == 10));
    run(&mut app, "find node n5999");
    assert_eq!(app.nav.selected, Some(5999));
    run(&mut app, "collapse all");
    assert_eq!(app.nav.rows, vec![0]);
    let text = trisect::headless::frames::buffer_text(&draw(&app));
    assert!(text.contains("10000 nodes · 10 triangles"), "{text}");
    let j = trisect::commands::inspect::to_json(app.scene());
    assert_eq!(j["nodes"][N - 1]["depth"], N - 1);
    let _ = std::fs::remove_file(path);
}

fn draw(app: &App) -> Buffer {
    let mut t = Terminal::new(TestBackend::new(app.view.size.0, app.view.size.1)).unwrap();
    t.draw(|f| trisect::ui::draw(f, app)).unwrap();
    t.backend().buffer().clone()
}

/// The scene panel's rows as text, from the panel's inside left edge.
fn panel_rows(app: &App, buf: &Buffer) -> Vec<String> {
    let (rect, _) = app.areas().tree.expect("the scene panel is shown");
    (rect.y..rect.bottom())
        .map(|y| {
            let s: String = (rect.x + 2..rect.right())
                .filter_map(|x| buf.cell((x, y)).map(|c| c.symbol().to_string()))
                .collect();
            s.trim_end().to_string()
        })
        .collect()
}

#[test]
fn the_scene_panel_lists_names_counts_and_the_hit_node() {
    let Some(mut app) = corpus(NEG, (100, 30)) else { return };
    aim_at_not_shiny(&mut app);
    update(&mut app, Action::ToggleScenePanel);
    let buf = draw(&app);
    let rows = panel_rows(&app, &buf);
    let want = [
        "Scene 0 \"Scene\" (1 of 1)",
        "14 nodes · 7724 triangles",
        "",
        "n: select nodes · s: close",
        "  node                       mesh  p    tris",
        "    0 NegativeScaleBack         0  1       6",
        "    1 BackgroundMesh            1  1       4",
        "    2 Labels                    2  1      20",
        "    3 PositiveScaleTest         3  1      10",
        "    4 NegativeScaleFront        4  1       4",
        "  ▾ 7 Not Shiny Parent                (2560)",
        "›●   5 NotShiny1                5  1    1280",
        "     6 NotShinyMinus1           5  1    1280",
    ];
    assert_eq!(&rows[..want.len()], &want[..], "\n{}", rows.join("\n"));
    let details = &rows[rows.len() - 8..];
    assert_eq!(details[0], "── node 5 \"NotShiny1\"");
    assert_eq!(details[1], "depth 1 · parent 7 \"Not Shiny Parent\"");
    assert_eq!(details[2], "mesh 5 \"Icosphere\" · 1 prim · 1280 tris");
    assert_eq!(details[3], "T (1.000, -1.000, 0.000)");
    // The hit node's row is drawn in the hit colour (red), the others are not.
    let (rect, _) = app.areas().tree.unwrap();
    let y = rect.y + 11;
    // (The theme's colours are palette entries, sent as entries in true colour.)
    let rgb = |c: Color| match c {
        Color::Rgb(r, g, b) => Some((r, g, b)),
        Color::Indexed(i) => Some({
            let c = trisect::render::color::xterm_rgb(i);
            (c.0, c.1, c.2)
        }),
        _ => None,
    };
    let fg = buf.cell((rect.x + 8, y)).unwrap().fg;
    assert!(matches!(rgb(fg), Some((r, g, b)) if r > 200 && g < 120 && b < 120), "hit row {fg:?}");
    let other = buf.cell((rect.x + 8, y + 1)).unwrap().fg;
    assert!(!matches!(rgb(other), Some((r, g, _)) if r > 200 && g < 120), "other row {other:?}");

    // Mirrored nodes show their 3×3 and the determinant's sign.
    run(&mut app, "node 6");
    let rows = panel_rows(&app, &draw(&app));
    let details = &rows[rows.len() - 8..];
    assert_eq!(details[3], "T (3.000, -1.000, 0.000)");
    assert_eq!(details[4], "M ┌ 1.000 0.000  0.000 ┐ det -1.000");
    assert_eq!(details[5], "  │ 0.000 1.000  0.000 │ mirrored");
    assert_eq!(details[6], "  └ 0.000 0.000 -1.000 ┘");

    // Hidden nodes are marked, and the panel and status line say the ray passes through.
    run(&mut app, "hide 5");
    let buf = draw(&app);
    let rows = panel_rows(&app, &buf);
    assert_eq!(rows[2], "ray through hidden node 5 \"NotShiny1\"");
    assert!(rows[11].starts_with(" ◌   5 NotShiny1"), "{}", rows[11]);
    let status = trisect::headless::frames::buffer_text(&buf);
    let status = status.lines().nth(28).unwrap();
    assert!(status.contains("HIT  1 hidden, ray through node 5  tri"), "{status}");
    // In selection mode the selected row is reversed.
    update(&mut app, Action::ToggleNodeKeys);
    let buf = draw(&app);
    let sel_y = rect.y + 5 + app.nav.row_of(app.nav.selected.unwrap()).unwrap() as u16;
    assert!(buf.cell((rect.x + 8, sel_y)).unwrap().modifier.contains(Modifier::REVERSED));
    assert!(panel_rows(&app, &buf)[3].starts_with("↑↓←→  F frame"));
}

#[test]
fn the_scene_panel_sits_beside_the_system_panel_on_a_wide_screen() {
    let Some(mut app) = corpus(CAMERAS, (160, 48)) else { return };
    update(&mut app, Action::ToggleScenePanel);
    let areas = app.areas();
    assert!(areas.tree.is_some() && areas.panel.is_some());
    let rows = panel_rows(&app, &draw(&app));
    assert_eq!(rows[1], "3 nodes · 2 triangles · 2 cameras");
    assert!(rows[6].ends_with("cam0"), "{}", rows[6]);
    assert!(rows[7].ends_with("cam1"), "{}", rows[7]);
    run(&mut app, "view camera 0");
    assert_eq!(panel_rows(&app, &draw(&app))[2], "looking through camera 0 on node 1");
    run(&mut app, "node 2");
    let rows = panel_rows(&app, &draw(&app));
    assert!(rows.iter().any(|r| r == "camera 1: orthographic ymag 1.000"), "{}", rows.join("\n"));
}

/// Everything the scene panel shows is in `inspect --format json` too, and agrees.
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn inspect_json_has_what_the_panel_shows() {
    let Some(dir) = samples_dir() else { return };
    for path in [NEG, CAMERAS, SCENES, SKELETONS] {
        let scene = scene::load_path(&dir.join(path), &LoadOptions::default()).unwrap();
        let j = trisect::commands::inspect::to_json(&scene);
        let mut app = app_for(scene, (100, 30));
        let t = &app.nav.tree;
        let d = &app.scene().document;
        assert_eq!(j["order"].as_array().unwrap().len(), t.order.len(), "{path}");
        for (i, n) in d.nodes.iter().enumerate() {
            let jn = &j["nodes"][i];
            let at = format!("{path}: node {i}");
            assert_eq!(jn["name"].as_str(), n.name.as_deref(), "{at}");
            assert_eq!(jn["depth"].as_u64().map(|v| v as usize), t.pos[i].map(|_| t.depth[i]), "{at}");
            assert_eq!(jn["parent"].as_u64().map(|v| v as usize), t.parent[i], "{at}");
            assert_eq!(jn["triangles"].as_u64().unwrap() as usize, t.triangles[i].len(), "{at}");
            assert_eq!(jn["subtree_triangles"].as_u64().unwrap() as usize, t.subtree_triangles[i], "{at}");
            assert_eq!(
                jn["first_triangle"].as_u64().map(|v| v as usize),
                (!t.triangles[i].is_empty()).then_some(t.triangles[i].start),
                "{at}"
            );
            assert_eq!(
                jn["primitives"].as_u64().map(|v| v as usize),
                n.mesh.map(|m| d.meshes[m].primitives.len()),
                "{at}"
            );
            assert_eq!(jn["mesh"].as_u64().map(|v| v as usize), n.mesh, "{at}");
            let tr: Vec<f64> =
                jn["world_translation"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            assert_eq!(tr, n.world.w_axis.truncate().to_array().to_vec(), "{at}");
            assert_eq!(jn["mirrored"].as_bool(), Some(n.world.determinant() < 0.0), "{at}");
        }
        for c in 0..d.cameras.len() {
            let jc = j["cameras"][c].clone();
            run(&mut app, &format!("view camera {c}"));
            let cam = app.view_camera();
            let eye: Vec<f64> = jc["eye"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            assert_eq!(eye, cam.eye.to_array().to_vec(), "{path}: camera {c}");
            let fwd: Vec<f64> =
                jc["forward"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            assert_close!(DVec3::from_slice(&fwd), cam.basis().forward, rel = 5e-10, "{path}: camera {c}");
            assert_eq!(jc["node"].as_u64().map(|v| v as usize), app.view.gltf().map(|g| g.node));
        }
    }
}

/// Hiding the node of the triangle the ray hits: the triangle stays the focus ("last
/// focus"), but it is not hit — the panel, the status line, the JSON state and an export say
/// the ray passes through it, while its conditions still show what its system alone says.
#[test]
fn a_hidden_focus_triangle_is_not_a_hit() {
    let Some(mut app) = corpus(CAMERAS, (120, 40)) else { return };
    assert!(app.is_hit(), "the camera sample's start ray hits");
    let focus = app.query.focus.expect("a focus");
    let node = app.scene().origin(focus).node;
    run(&mut app, &format!("hide {node}"));
    assert_no_error(&app, ":hide");
    assert_eq!(app.query.focus, Some(focus), "the focus stays");
    assert!(app.query.hidden && !app.is_hit());
    assert!(app.query.solution.as_ref().unwrap().hit(false), "its system alone still says hit");
    let text = trisect::headless::frames::buffer_text(&draw(&app));
    assert!(text.contains(&format!("node {node} is hidden: the ray passes through")), "{text}");
    let status = text.lines().rev().nth(1).unwrap_or_default();
    assert!(!status.contains("HIT") && status.contains("MISS"), "status line: {status}");
    let j = trisect::headless::state_json(&app);
    assert_eq!((j["hit"].as_bool(), j["focus_hidden"].as_bool()), (Some(false), Some(true)));
    assert!(j["verdict"].as_str().unwrap().contains("hidden"), "{}", j["verdict"]);
    // Shown again, it is the hit again.
    run(&mut app, "show all");
    assert!(!app.query.hidden && app.is_hit());
    assert_eq!(trisect::headless::state_json(&app)["hit"].as_bool(), Some(true));
}

/// A scene switch is an effect: `update` says "opening scene n (scenes 0–k)…" and asks the driver to
/// open it (a load that may take seconds and be cancelled); the scene shown stays until the
/// new one is installed. A script's next frame shows the new scene.
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn a_scene_switch_shows_that_it_is_opening_before_it_loads() {
    let Some(mut app) = corpus(SCENES, (100, 30)) else { return };
    let effect = trisect::app::update(&mut app, Action::Run("scene 0".into()));
    assert_eq!(effect, Some(trisect::app::Effect::OpenScene(0)));
    assert_eq!(app.scene().document.scene, Some(1), "not loaded yet");
    assert!(message(&app).contains("opening scene 0 (scenes 0–1)"), "{}", message(&app));
    let mut terminal = Terminal::new(TestBackend::new(100, 30)).unwrap();
    terminal.draw(|f| trisect::ui::draw(f, &app)).unwrap();
    let screen = trisect::headless::frames::buffer_text(terminal.backend().buffer());
    assert!(screen.contains("opening scene 0 (scenes 0–1)"), "{screen}");
    let (name, opts) = trisect::app::scenes::request(&app, 0);
    let (world, _) = scene::open(&name, &opts, &scene::Progress::new()).unwrap();
    app.install_scene(world, 0);
    assert_eq!((app.scene().document.scene, app.scene().len()), (Some(0), 1));
    assert!(message(&app).starts_with("scene 0"), "{}", message(&app));

    // Through the loop, as a script runs it: the dump after the command shows scene 0.
    let Some(path) = samples_dir().map(|d| d.join(SCENES)) else { return };
    let script = trisect::headless::ScriptRun {
        scene: path.display().to_string(),
        items: trisect::input::parse_script(":scene 0<enter><dump>").unwrap(),
        size: (100, 30),
        format: trisect::headless::ScriptFormat::Json,
        color: ColorMode::TrueColor,
    };
    let out = trisect::headless::run(&script, &LoadOptions::default()).unwrap();
    let state: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(state["scene"]["triangles"], 1, "{out}");
}

/// Every way of opening a scene gives the same `World`: after `:scene N` the BVH has the
/// vertices renumbered for locality exactly as the first open did (a switch once rebuilt it
/// without, and aiming got slower) (#13).
#[test]
fn a_scene_switch_keeps_the_bvh_localized() {
    use base64::Engine as _;
    use serde_json::json;
    let g =
        trisect::generate::generate(&trisect::generate::GenKind::Icosphere { subdivisions: 3, radius: 1.0 })
            .unwrap();
    let m = &g.meshes[0];
    let mut bin: Vec<u8> = m.positions.iter().flat_map(|p| p.iter().flat_map(|c| c.to_le_bytes())).collect();
    let pos_len = bin.len();
    bin.extend(m.indices.iter().flat_map(|i| i.to_le_bytes()));
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    let doc = json!({"asset": {"version": "2.0"}, "scene": 1,
        "scenes": [{"nodes": [0]}, {"nodes": [1]}],
        "nodes": [{"mesh": 0}, {"mesh": 0, "scale": [2.0, 2.0, 2.0]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": m.positions.len(), "type": "VEC3"},
            {"bufferView": 1, "componentType": 5125, "count": m.indices.len(), "type": "SCALAR"}],
        "bufferViews": [{"buffer": 0, "byteLength": pos_len}, {"buffer": 0, "byteOffset": pos_len, "byteLength": bin.len() - pos_len}],
        "buffers": [{"byteLength": bin.len(), "uri": uri}]});
    let path = std::env::temp_dir().join(format!("trisect-switch-{}.gltf", std::process::id()));
    std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();
    let name = path.display().to_string();
    let (world, _) = scene::open(&name, &LoadOptions::default(), &scene::Progress::new()).unwrap();
    let mut app = App::new(world, AppOptions::sized((100, 30)));
    run(&mut app, "scene 0");
    assert_eq!(app.scene().document.scene, Some(0));
    let opts = LoadOptions { scene: Some(0), ..Default::default() };
    let raw = scene::load(&name, &opts).unwrap();
    let fresh = World::new(raw.clone());
    assert_ne!(fresh.scene().triangles, raw.triangles, "the renumbering moves something here");
    assert_eq!(app.scene().triangles, fresh.scene().triangles, "the same renumbering as a fresh open");
    assert_eq!(app.scene().vertices, fresh.scene().vertices);
    for i in 0..raw.len() {
        assert_eq!(app.scene().triangle(i), raw.triangle(i));
    }
    let _ = std::fs::remove_file(&path);
}

/// The states a script dumps, in order (`script --format json`).
fn script_states(scene: &str, keys: &str, opts: &LoadOptions) -> Vec<serde_json::Value> {
    use trisect::headless::{ScriptFormat, ScriptRun};
    let run = ScriptRun {
        scene: scene.to_string(),
        items: trisect::input::parse_script(keys).expect("a valid script"),
        size: (100, 30),
        format: ScriptFormat::Json,
        color: ColorMode::TrueColor,
    };
    let text = trisect::headless::run(&run, opts).expect("the script runs");
    serde_json::Deserializer::from_str(&text).into_iter().map(|v| v.expect("JSON")).collect()
}

/// After `S`, `:scene N` (the current scene too) the frame shows the new scene's verdict, the
/// same as opening that scene directly — not the previous query (once: `MISS no hit`, `"system":
/// null` where a fresh open says HIT).
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn a_scene_switch_shows_the_new_scenes_verdict_at_once() {
    let Some(dir) = samples_dir() else { return };
    let path = dir.join(SCENES).display().to_string();
    let fresh = |scene: usize| {
        let opts = LoadOptions { scene: Some(scene), ..Default::default() };
        script_states(&path, "<dump>", &opts).pop().unwrap()
    };
    let (fresh0, fresh1) = (fresh(0), fresh(1));
    assert_eq!(fresh1["hit"], true, "the default scene's starting ray hits: {fresh1}");
    for (keys, scene, want) in [
        ("S<dump>", 0, &fresh0),
        ("SS<dump>", 1, &fresh1),
        (":scene 1<Enter><dump>", 1, &fresh1),
        (":scene 0<Enter>:scene 0<Enter><dump>", 0, &fresh0),
    ] {
        let got = script_states(&path, keys, &LoadOptions::default()).pop().unwrap();
        assert_eq!(got["scene"]["index"], scene, "{keys}: {got}");
        for key in ["hit", "closest", "focus", "system", "solution", "conditions", "ray"] {
            assert_eq!(got[key], want[key], "{keys}: {key} differs from a fresh open of scene {scene}");
        }
        assert!(!got["system"].is_null(), "{keys}: a system is shown");
    }
}
