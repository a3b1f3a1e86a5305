//! What the viewer sends a terminal (issue 14): the budgets of a slow link, in bytes, through
//! the viewer's own backend (`src/wire.rs`) — the bytes are deterministic, so these are tests;
//! `cargo bench` prints the same figures. At 200×60 in true colour an orbit key costs at most
//! 24 KB on FlightHelmet and on the assignment scene, an aiming key at most 4 KB, a frame with
//! nothing changed nothing, and the assignment's animation at 120×40 (10 frames a second, 3
//! ticks each) at most 15 KB a second.

use trisect::app::action::Action;
use trisect::app::{App, AppOptions, update};
use trisect::render::ColorMode;
use trisect::scene::{self, LoadOptions, Progress};

use crate::support as common;

/// The viewer on `scene` at `size` in true colour.
fn viewer(scene: &str, size: (u16, u16)) -> App {
    let (world, _) = scene::open(scene, &LoadOptions::default(), &Progress::new()).expect("opens");
    App::new(world, AppOptions { color: ColorMode::TrueColor, ..AppOptions::sized(size) })
}

fn costs(app: &mut App, actions: &[Action]) -> Vec<u64> {
    trisect::wire::frame_costs(app, actions).expect("draws")
}

fn orbits() -> Vec<Action> {
    let mut v = vec![Action::Orbit(-15.0, 0.0); 4];
    v.extend([Action::Orbit(15.0, 0.0), Action::Orbit(0.0, 10.0), Action::Orbit(0.0, -10.0)]);
    v
}

fn aims() -> Vec<Action> {
    vec![Action::Yaw(1.0), Action::Yaw(1.0), Action::Pitch(1.0), Action::Yaw(-1.0), Action::Pitch(-1.0)]
}

fn check(scene: &str, what: &str) {
    let mut app = viewer(scene, (200, 60));
    if app.aim.animating {
        update(&mut app, Action::ToggleAnimation);
    }
    let orbit = costs(&mut app, &orbits());
    let aim = costs(&mut app, &aims());
    // After a first frame, one with nothing changed.
    let idle = costs(&mut app, &[Action::Tick(0)])[0];
    eprintln!("{what} at 200x60: orbit keys {orbit:?} bytes, aiming keys {aim:?}");
    assert!(orbit.iter().all(|&b| b > 1000 && b <= 24_000), "{what}: orbit keys cost {orbit:?} bytes");
    assert!(aim.iter().all(|&b| b > 0 && b <= 4_000), "{what}: aiming keys cost {aim:?} bytes");
    assert_eq!(idle, 0, "{what}: a frame with nothing changed");
}

#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn an_orbit_key_costs_at_most_24_kb_at_200x60() {
    check("@assignment", "the assignment");
    let Some(dir) = common::samples_dir() else { return };
    check(&dir.join("FlightHelmet/glTF/FlightHelmet.gltf").display().to_string(), "FlightHelmet");
}

#[test]
fn the_animation_costs_at_most_15_kb_a_second_at_120x40() {
    let mut app = viewer("@assignment", (120, 40));
    assert!(app.aim.animating, "the assignment starts animating");
    // Four seconds at 10 frames a second, each frame the 3 ticks that came since the last
    // (the live viewer's pace, `term::ANIMATION_FPS`).
    let fps = trisect::term::ANIMATION_FPS as usize;
    let per_frame = (trisect::app::TICKS_PER_SECOND as usize / fps) as u32;
    let frames = costs(&mut app, &vec![Action::Tick(per_frame); 4 * fps]);
    let per_second = frames.iter().sum::<u64>() / 4;
    eprintln!("the animation at 120x40: {per_second} bytes a second ({frames:?})");
    assert!(per_second <= 15_000, "the animation costs {per_second} bytes a second");
}
