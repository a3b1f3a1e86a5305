//! Helpers shared by the integration tests: a seeded generator, generated scenes and the
//! sample corpus in `../shared/gltf-samples`.
#![allow(dead_code)]

pub mod hostile;
pub mod oracle;

use std::path::PathBuf;

use glam::DVec3;
use trisect::generate::{self, Container, GenKind};
use trisect::scene::{self, LoadOptions, Scene};

/// SplitMix64: a tiny seeded generator, the same sequence on every machine.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(1))
    }

    pub fn u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn f64(&mut self) -> f64 {
        (self.u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [−1, 1) per component.
    pub fn vec_signed(&mut self) -> DVec3 {
        DVec3::new(self.f64() * 2.0 - 1.0, self.f64() * 2.0 - 1.0, self.f64() * 2.0 - 1.0)
    }

    /// A uniformly distributed unit vector.
    pub fn unit_vector(&mut self) -> DVec3 {
        loop {
            let v = self.vec_signed();
            let l = v.length();
            if l > 1e-3 && l <= 1.0 {
                return v / l;
            }
        }
    }
}

/// A scratch folder unique to this test process and name.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("trisect-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// Generates a scene, writes it with the container its name implies, and loads it back
/// through the real loader.
pub fn generated(file: &str, kind: GenKind) -> Scene {
    let dir = scratch("gen");
    let path =
        dir.join(format!("{}-{file}", std::thread::current().name().unwrap_or("t").replace("::", "_")));
    let container = Container::from_path(&path).expect("container");
    let g = generate::generate(&kind).expect("generate");
    generate::write(&g, &path, container).expect("write");
    let s = scene::load_path(&path, &LoadOptions::default()).expect("load generated scene");
    let _ = std::fs::remove_file(&path);
    s
}

/// The sample corpus folder, if present.
pub fn samples_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/gltf-samples");
    if dir.join("INDEX.md").is_file() {
        Some(dir)
    } else {
        eprintln!("skipping: the sample corpus ../shared/gltf-samples is not here");
        None
    }
}

/// A sample model by its path inside the corpus; `None` (with a message) without the corpus.
pub fn sample(path: &str) -> Option<Scene> {
    let dir = samples_dir()?;
    Some(scene::load_path(&dir.join(path), &LoadOptions::default()).unwrap_or_else(|e| panic!("{path}: {e}")))
}
