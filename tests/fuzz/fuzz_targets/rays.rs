//! The rays-file parser, then the rays themselves: every parsed ray is finite with a
//! non-zero direction, and its closest hit on a closed cube is the brute-force one; the
//! f64 system never shows a NaN.
#![no_main]

use std::sync::LazyLock;

use libfuzzer_sys::fuzz_target;
use trisect::batch::parse_rays;
use trisect::geom::Rules;
use trisect::geom::{Status, system};
use trisect::scene::source::Origin;
use trisect::scene::{self, LoadOptions, World};

static CUBE: LazyLock<World> = LazyLock::new(|| {
    let origin = Origin { name: "cube.glb".into(), dir: None };
    let bytes = include_bytes!("../../../scenes/cube.glb").to_vec();
    World::new(scene::load_bytes(origin, bytes, &LoadOptions::default()).unwrap())
});

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(rays) = parse_rays(text, "fuzz.txt") else { return };
    let world = &*CUBE;
    let scene = world.scene();
    for ray in rays.iter().take(8) {
        assert!(ray.origin.is_finite() && ray.dir.is_finite() && ray.dir.abs().max_element() > 0.0);
        for rules in [Rules::default(), Rules { assignment: true }] {
            let fast = world.closest_hit(ray, rules, None).map(|h| h.triangle);
            let slow = world.brute_force(ray, rules, None).map(|h| h.triangle);
            assert_eq!(fast, slow, "{ray:?} {rules:?}");
        }
        for i in 0..scene.len() {
            let s = system::solve(&scene.triangle(i), ray);
            assert!(!s.det.is_nan() && !s.det_relative.is_nan(), "{ray:?}: {s:?}");
            if let Some(x) = s.x {
                assert!(x.iter().all(|v| !v.is_nan()), "{ray:?}: {s:?}");
            } else {
                assert!(matches!(s.status, Status::Singular(_)), "{ray:?}: {s:?}");
            }
        }
    }
});
