//! Benchmarks on the 1,310,720-triangle icosphere (generated, deterministic, cached under
//! `target/bench-data`): load, BVH build, single-ray query, batch cast, frame render, an
//! aiming keypress and a camera move at 200×60, and the baselines they are compared with
//! (reading the file's bytes once; the assignment's method of solving every triangle's
//! system). Run with `cargo bench`; divan prints medians.

use std::path::PathBuf;
use std::sync::OnceLock;

use glam::DVec3;
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use trisect::app::action::Action;
use trisect::app::{App, AppOptions, update};
use trisect::generate::{self, Container, GenKind};
use trisect::geom::Rules;
use trisect::geom::{Ray, system};
use trisect::render::{self, CellMode, View};
use trisect::scene::bvh::BuildQuality;
use trisect::scene::{self, Scene, World};

fn main() {
    divan::main();
}

fn data_dir() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/bench-data");
    std::fs::create_dir_all(&dir).expect("bench data folder");
    dir
}

/// The big icosphere as a .glb, generated once.
fn ico_path() -> &'static PathBuf {
    static P: OnceLock<PathBuf> = OnceLock::new();
    P.get_or_init(|| {
        let p = data_dir().join("ico_1m3.glb");
        if !p.exists() {
            let g =
                generate::generate(&GenKind::Icosphere { subdivisions: 8, radius: 1.0 }).expect("generate");
            generate::write(&g, &p, Container::Glb).expect("write");
        }
        p
    })
}

fn ico() -> &'static World {
    static S: OnceLock<World> = OnceLock::new();
    S.get_or_init(|| World::new(ico_scene()))
}

fn ico_scene() -> Scene {
    scene::load_path(ico_path(), &Default::default()).expect("load")
}

/// Incoherent rays as the peers make them: origins on a sphere around the bounds, aimed at
/// uniform points inside the bounds (SplitMix64, seeded).
fn rays(n: usize) -> Vec<Ray> {
    let mut s: u64 = 1234;
    let mut next = || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..n)
        .map(|_| {
            let dir = loop {
                let v = DVec3::new(next(), next(), next());
                if v.length() > 1e-3 && v.length() <= 1.0 {
                    break v.normalize();
                }
            };
            let origin = dir * 3.0;
            let target = DVec3::new(next(), next(), next());
            Ray::new(origin, target - origin).expect("ray")
        })
        .collect()
}

#[divan::bench(sample_count = 10)]
fn read_bytes_once() -> usize {
    std::fs::read(ico_path()).expect("read").len()
}

#[divan::bench(sample_count = 10)]
fn load_glb() -> usize {
    scene::load_path(ico_path(), &Default::default()).expect("load").len()
}

#[divan::bench(sample_count = 5)]
fn bvh_build(bencher: divan::Bencher) {
    let s = ico().scene();
    bencher.with_inputs(|| s.clone()).bench_local_values(|s| World::new(s).bvh_bytes());
}

const QUALITIES: [BuildQuality; 4] =
    [BuildQuality::Fastest, BuildQuality::VeryFast, BuildQuality::Fast, BuildQuality::Medium];

/// Each preset's build time…
#[divan::bench(sample_count = 3, args = QUALITIES)]
fn bvh_build_preset(bencher: divan::Bencher, q: BuildQuality) {
    let s = ico().scene();
    bencher.with_inputs(|| s.clone()).bench_local_values(|s| World::with_quality(s, q).bvh_bytes());
}

/// …and what it buys in casting (100k incoherent rays).
#[divan::bench(sample_count = 3, args = QUALITIES)]
fn cast_100k_with_preset(bencher: divan::Bencher, q: BuildQuality) {
    let w = World::with_quality(ico().scene().clone(), q);
    let rs = rays(100_000);
    bencher.bench_local(|| w.cast_many(&rs, Rules::default()).iter().flatten().count());
}

#[divan::bench]
fn closest_hit_single(bencher: divan::Bencher) {
    let w = ico();
    let rs = rays(4096);
    let mut i = 0;
    bencher.bench_local(|| {
        i = (i + 1) % rs.len();
        w.closest_hit(&rs[i], Rules::default(), None)
    });
}

#[divan::bench(sample_count = 5)]
fn cast_100k_incoherent(bencher: divan::Bencher) {
    let w = ico();
    let rs = rays(100_000);
    bencher.bench_local(|| w.cast_many(&rs, Rules::default()).iter().flatten().count());
}

/// One core, 100k incoherent rays one after another: the portable node test (`false`)
/// against the AVX2 one (`true`; the same as `false` on a CPU without AVX2).
#[divan::bench(sample_count = 5, args = [false, true])]
fn cast_100k_one_core_wide(bencher: divan::Bencher, wide: bool) {
    let mut w = World::new(ico().scene().clone());
    w.set_wide(wide);
    let rs = rays(100_000);
    bencher.bench_local(|| rs.iter().filter(|r| w.closest_hit(r, Rules::default(), None).is_some()).count());
}

/// The assignment's method: solve every triangle's 3×3 system for one ray (on a copy of the
/// first 81,920 triangles, as the peers' numpy baseline does).
#[divan::bench(sample_count = 5)]
fn every_triangle_system_82k(bencher: divan::Bencher) {
    let s = ico().scene();
    let r = rays(1)[0];
    bencher
        .bench_local(|| (0..81_920).filter(|&i| system::solve_quiet(&s.triangle(i), &r).hit(false)).count());
}

fn view_200x60(s: &Scene) -> View {
    let b = s.bounds.expect("bounds");
    let cam = trisect::app::frame_camera(b.center(), b.diagonal(), DVec3::new(0.35, 0.3, 1.0), 45.0);
    View::for_cells(cam, 200, 60, CellMode::HalfBlock)
}

#[divan::bench(sample_count = 20)]
fn render_frame_200x60() -> usize {
    let w = ico();
    render::render_scene(w, &view_200x60(w.scene()), None, None).tri.len()
}

/// The same icosphere with its vertices in a seeded random order (indices remapped): the
/// order of a file whose exporter scattered them, which the BVH's vertex renumbering is for.
fn shuffled_ico_path() -> &'static PathBuf {
    static P: OnceLock<PathBuf> = OnceLock::new();
    P.get_or_init(|| {
        let p = data_dir().join("ico_1m3_shuffled.glb");
        if !p.exists() {
            let mut g =
                generate::generate(&GenKind::Icosphere { subdivisions: 8, radius: 1.0 }).expect("generate");
            let mesh = &mut g.meshes[0];
            let n = mesh.positions.len();
            let mut order: Vec<u32> = (0..n as u32).collect();
            let mut rng = trisect::rng::SplitMix64::new(17);
            for i in (1..n).rev() {
                order.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
            }
            // order[new] = old; where[old] = new.
            let mut place = vec![0u32; n];
            for (new, &old) in order.iter().enumerate() {
                place[old as usize] = new as u32;
            }
            mesh.positions = order.iter().map(|&old| mesh.positions[old as usize]).collect();
            for i in &mut mesh.indices {
                *i = place[*i as usize];
            }
            generate::write(&g, &p, Container::Glb).expect("write");
        }
        p
    })
}

fn app_200x60() -> App {
    app_on(ico_path())
}

fn app_on(path: &std::path::Path) -> App {
    let (w, _) =
        scene::open(&path.display().to_string(), &Default::default(), &scene::Progress::new()).expect("open");
    App::new(w, AppOptions::sized((200, 60)))
}

/// Open to first frame: load, BVH build (with the vertex renumbering), the first render and
/// the first draw at 200×60 — what `trisect FILE` does before the user sees anything.
#[divan::bench(sample_count = 5)]
fn open_to_first_frame_200x60() -> usize {
    let app = app_200x60();
    let mut term = Terminal::new(TestBackend::new(200, 60)).expect("terminal");
    term.draw(|f| trisect::ui::draw(f, &app)).expect("draw");
    app.cache.cells.cells.len()
}

/// An aiming keypress: closest hit + system + overlay + encode + draw, at 200×60; fresh,
/// and after the scene was reopened by `:scene 0` (which once rebuilt the BVH without the
/// vertex renumbering of the first open: the same keypress then cost more).
#[divan::bench(sample_count = 50, args = ["fresh", "after :scene 0"])]
fn aim_keypress_200x60(bencher: divan::Bencher, when: &str) {
    let mut app = app_200x60();
    if when != "fresh" {
        let effect = update(&mut app, Action::Run("scene 0".into())).expect(":scene 0 asks to open");
        assert!(trisect::driver::perform(&mut app, effect));
        assert!(app.input.message.as_ref().is_none_or(|m| !m.error), "{:?}", app.input.message);
    }
    let mut term = Terminal::new(TestBackend::new(200, 60)).expect("terminal");
    let mut k = 0;
    bencher.bench_local(|| {
        k += 1;
        update(&mut app, Action::Yaw(if k % 2 == 0 { 1.0 } else { -1.0 }));
        term.draw(|f| trisect::ui::draw(f, &app)).expect("draw");
    });
}

/// A camera move: re-render + draw at 200×60 (the render casts a ray per pixel, so it feels
/// the BVH's vertex locality): on the icosphere as generated and with its vertices shuffled,
/// fresh and after `:scene 0` reopened it (which once rebuilt the BVH without the vertex
/// renumbering of the first open).
#[divan::bench(
    sample_count = 20,
    args = ["fresh", "after :scene 0", "shuffled, fresh", "shuffled, after :scene 0"]
)]
fn camera_move_200x60(bencher: divan::Bencher, when: &str) {
    let mut app = if when.starts_with("shuffled") { app_on(shuffled_ico_path()) } else { app_200x60() };
    if when.ends_with(":scene 0") {
        let effect = update(&mut app, Action::Run("scene 0".into())).expect(":scene 0 asks to open");
        assert!(trisect::driver::perform(&mut app, effect));
        assert!(app.input.message.as_ref().is_none_or(|m| !m.error), "{:?}", app.input.message);
    }
    let mut term = Terminal::new(TestBackend::new(200, 60)).expect("terminal");
    let mut k = 0;
    bencher.bench_local(|| {
        k += 1;
        update(&mut app, Action::Orbit(if k % 2 == 0 { 5.0 } else { -5.0 }, 0.0));
        term.draw(|f| trisect::ui::draw(f, &app)).expect("draw");
    });
}

/// One core, the viewport's f32-only first hit (no f64 verification) for the same 100k rays
/// one after another: what the closest hit's exact verdicts cost on top of the walk.
#[divan::bench(sample_count = 5)]
fn display_hit_100k_one_core(bencher: divan::Bencher) {
    let w = ico();
    let rs = rays(100_000);
    bencher.bench_local(|| rs.iter().filter(|r| w.first_hit_f32(r.origin, r.dir, None).is_some()).count());
}

/// Hostile inputs (#19) against an ordinary one of the same size: a million triangles, all
/// identical, concentric (nested boxes, which defeat PLOC's mutual-neighbour rule), or a
/// soup of distinct ones. With the degenerate and duplicate triangles out and the
/// clustering's guard, each builds in about the time of the soup.
fn hostile_scene(kind: &str) -> Scene {
    let n = 1 << 20;
    let mut vertices = Vec::with_capacity(3 * n);
    let mut s: u64 = 99;
    let mut next = || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let z = (s ^ (s >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        ((z ^ (z >> 27)) >> 11) as f64 / (1u64 << 53) as f64
    };
    for i in 0..n {
        let (c, r) = match kind {
            "identical" => (DVec3::ZERO, 1.0),
            "concentric" => (DVec3::ZERO, 1.0 + i as f64 * 1e-6),
            _ => (DVec3::new(next(), next(), next()) * 10.0, 0.01),
        };
        vertices.extend([
            c + DVec3::new(-r, -r, 0.0),
            c + DVec3::new(r, -r, 0.0),
            c + DVec3::new(0.0, r, 0.0),
        ]);
    }
    let triangles = (0..n as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    let mut bounds = scene::Bounds::point(vertices[0]);
    for v in &vertices {
        bounds.include(*v);
    }
    Scene {
        name: kind.into(),
        vertices,
        triangles,
        primitives: vec![scene::PrimitiveInstance {
            node: 0,
            mesh: 0,
            primitive: 0,
            instance: None,
            first: 0,
            count: n as u32,
            mirrored: false,
        }],
        document: Default::default(),
        warnings: Vec::new(),
        bounds: Some(bounds),
        pose: "static".into(),
        appearance: Default::default(),
    }
}

#[divan::bench(sample_count = 5, args = ["soup", "identical", "concentric"])]
fn bvh_build_1m(bencher: divan::Bencher, kind: &str) {
    let s = hostile_scene(kind);
    bencher.with_inputs(|| s.clone()).bench_local_values(|s| World::new(s).bvh_bytes());
}
