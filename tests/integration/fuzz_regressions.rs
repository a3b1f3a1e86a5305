//! Inputs the fuzz targets (`fuzz/`) once failed on, minimized, in `tests/fixtures/fuzz/<target>/`:
//! each is run through the same checks as its target.

use crate::support as common;

use std::path::PathBuf;

use trisect::batch::parse_rays;
use trisect::geom::{Status, system};
use trisect::input::{format_script, parse_script};
use trisect::scene::bvh::{Rules, brute_force};
use trisect::scene::source::Origin;
use trisect::scene::{self, LoadOptions, World};

/// The files of one target's folder (none yet is fine).
fn inputs(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/fuzz").join(target);
    let Ok(entries) = std::fs::read_dir(&dir) else { return Vec::new() };
    let mut out: Vec<(String, Vec<u8>)> = entries
        .map(|e| e.unwrap().path())
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()))
        .collect();
    out.sort();
    out
}

/// The `glb` and `gltf` targets: a load either fails with one line naming the file, or gives
/// finite vertices.
#[test]
fn loader_inputs() {
    for target in ["glb", "gltf"] {
        for (name, bytes) in inputs(target) {
            let origin = Origin { name: name.clone(), dir: None };
            match scene::load_bytes(origin, bytes, &LoadOptions::default()) {
                Ok(s) => assert!(s.vertices.iter().all(|v| v.is_finite()), "{target}/{name}"),
                Err(e) => {
                    let msg = e.to_string();
                    assert!(
                        msg.starts_with(&format!("{name}: ")) && !msg.contains('\n'),
                        "{target}/{name}: {msg}"
                    );
                }
            }
        }
    }
}

/// The `script` target: what parses prints back to the same items.
#[test]
fn script_inputs() {
    for (name, bytes) in inputs("script") {
        let text = String::from_utf8(bytes).unwrap();
        if let Ok(items) = parse_script(&text) {
            let printed = format_script(&items);
            assert_eq!(parse_script(&printed), Ok(items), "script/{name}: printed as {printed:?}");
        }
    }
}

/// The `rays` target: on the cube, the BVH's closest hit is the brute-force one and no
/// system shows a NaN.
#[test]
fn rays_inputs() {
    let s = common::generated("cube.glb", trisect::generate::GenKind::Cube);
    let bvh = World::new(s.clone());
    for (name, bytes) in inputs("rays") {
        let Ok(rays) = parse_rays(&String::from_utf8(bytes).unwrap(), &name) else { continue };
        for ray in &rays {
            for rules in [Rules::default(), Rules { assignment: true }] {
                let fast = bvh.closest_hit(ray, rules, None).map(|h| h.triangle);
                let slow = brute_force(&s, ray, rules, None).map(|h| h.triangle);
                assert_eq!(fast, slow, "rays/{name}: {ray:?} {rules:?}");
            }
            for i in 0..s.len() {
                let sol = system::solve(&s.triangle(i), ray);
                let nan = sol.det.is_nan() || sol.x.is_some_and(|x| x.iter().any(|v| v.is_nan()));
                assert!(
                    !nan && (sol.x.is_some() || matches!(sol.status, Status::Singular(_))),
                    "rays/{name}: {sol:?}"
                );
            }
        }
    }
}
