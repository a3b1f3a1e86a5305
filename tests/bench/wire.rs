//! The bytes the viewer sends a terminal (SPEC §6 "over SSH", issue 14's budgets): at 200×60
//! in true colour, per orbit key and per aiming key on the assignment scene and FlightHelmet,
//! and the assignment's animation per second at 120×40 (10 frames of 3 ticks a second, as the
//! live viewer draws it). Bytes do not depend on the machine: medians of the keys, printed as
//! a table. `cargo bench --bench wire`.

use trisect::app::action::Action;
use trisect::app::{App, AppOptions, TICKS_PER_SECOND, update};
use trisect::render::ColorMode;
use trisect::scene::{self, LoadOptions, Progress};

fn viewer(scene: &str, size: (u16, u16)) -> App {
    let (world, _) = scene::open(scene, &LoadOptions::default(), &Progress::new()).expect("opens");
    let mut app = App::new(world, AppOptions { color: ColorMode::TrueColor, ..AppOptions::sized(size) });
    if app.aim.animating {
        update(&mut app, Action::ToggleAnimation);
    }
    app
}

fn median(mut v: Vec<u64>) -> u64 {
    v.sort_unstable();
    v[v.len() / 2]
}

fn main() {
    let helmet =
        concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/gltf-samples/FlightHelmet/glTF/FlightHelmet.gltf");
    let mut scenes = vec![("assignment", "@assignment".to_string())];
    if std::path::Path::new(helmet).is_file() {
        scenes.push(("FlightHelmet", helmet.to_string()));
    } else {
        eprintln!("FlightHelmet skipped: ../shared/gltf-samples not found");
    }
    println!(
        "{:<14} {:>22} {:>22} {:>10}",
        "200x60 24-bit", "orbit key (median/max)", "aim key (median/max)", "idle"
    );
    for (name, path) in &scenes {
        let mut app = viewer(path, (200, 60));
        let orbit: Vec<Action> = [(-15.0, 0.0), (15.0, 0.0), (0.0, 10.0), (0.0, -10.0)]
            .iter()
            .cycle()
            .take(12)
            .map(|&(a, b)| Action::Orbit(a, b))
            .collect();
        let aim: Vec<Action> =
            (0..12).map(|k| if k % 2 == 0 { Action::Yaw(1.0) } else { Action::Pitch(1.0) }).collect();
        let o = trisect::wire::frame_costs(&mut app, &orbit).expect("draws");
        let a = trisect::wire::frame_costs(&mut app, &aim).expect("draws");
        let idle = trisect::wire::frame_costs(&mut app, &[Action::Tick(0)]).expect("draws")[0];
        let (omax, amax) = (*o.iter().max().unwrap(), *a.iter().max().unwrap());
        println!(
            "{name:<14} {:>22} {:>22} {idle:>10}",
            format!("{} / {} B", median(o), omax),
            format!("{} / {} B", median(a), amax)
        );
    }
    let mut app = viewer("@assignment", (120, 40));
    update(&mut app, Action::ToggleAnimation);
    let fps = trisect::term::ANIMATION_FPS;
    let ticks = vec![Action::Tick(TICKS_PER_SECOND / fps); 10 * fps as usize];
    let frames = trisect::wire::frame_costs(&mut app, &ticks).expect("draws");
    println!("animation at 120x40: {} B/s ({fps} frames a second)", frames.iter().sum::<u64>() / 10);
}
