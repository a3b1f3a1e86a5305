//! Helpers shared by the tests: the one seeded generator, approximate comparisons that
//! print everything ([`assert_close!`]), generated scenes, the sample corpus in
//! `../shared/gltf-samples`, the hostile files of #19 and the plain glTF oracle.

pub mod hostile;
pub mod oracle;

use std::path::PathBuf;

use glam::DVec3;
use trisect::generate::{self, Container, GenKind};
use trisect::scene::{self, LoadOptions, Scene};

/// The seeded generator of the tests: the library's SplitMix64 (the same sequence on every
/// machine), with the shapes tests draw.
pub struct Rng(trisect::rng::SplitMix64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(trisect::rng::SplitMix64::new(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(1)))
    }

    pub fn u64(&mut self) -> u64 {
        self.0.next_u64()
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

/// Compiles a LaTeX document with pdflatex, when it is installed (CI installs it and sets
/// `TRISECT_REQUIRE_PDFLATEX`, so there it cannot be skipped): asserts it compiles and
/// returns pdflatex's log; `None` when skipped.
pub fn pdflatex(tex: &[u8], name: &str) -> Option<String> {
    use std::process::{Command, Stdio};
    let found =
        Command::new("pdflatex").arg("--version").stdout(Stdio::null()).status().is_ok_and(|s| s.success());
    if !found {
        assert!(
            std::env::var_os("TRISECT_REQUIRE_PDFLATEX").is_none(),
            "pdflatex is required but not installed"
        );
        eprintln!("skipping the LaTeX compile of {name}: pdflatex is not installed");
        return None;
    }
    let dir = scratch(&format!("latex-{name}"));
    std::fs::write(dir.join("doc.tex"), tex).unwrap();
    let o = Command::new("pdflatex")
        .args(["-interaction=nonstopmode", "-halt-on-error", "-no-shell-escape", "doc.tex"])
        .current_dir(&dir)
        .stdin(Stdio::null())
        .output()
        .expect("pdflatex runs");
    let log = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{name}: pdflatex failed:\n{log}");
    assert!(dir.join("doc.pdf").is_file());
    let _ = std::fs::remove_dir_all(&dir);
    Some(log)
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

/// The sample corpus folder: `Some` when the tests were built with it (cfg `corpus`, set by
/// the build script). A test that needs it is marked
/// `#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]`, so
/// without it the test is listed as ignored, never passed silently.
pub fn samples_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/gltf-samples");
    if cfg!(corpus) {
        assert!(dir.join("INDEX.md").is_file(), "the corpus was here when the tests were built and is gone");
        Some(dir)
    } else {
        None
    }
}

/// A sample model by its path inside the corpus; `None` (with a message) without the corpus.
pub fn sample(path: &str) -> Option<Scene> {
    let dir = samples_dir()?;
    Some(scene::load_path(&dir.join(path), &LoadOptions::default()).unwrap_or_else(|e| panic!("{path}: {e}")))
}

/// What [`assert_close!`] compares: a number, or a vector by its largest component.
pub trait Approx: std::fmt::Debug + Copy {
    /// The distance to `other`.
    fn diff(&self, other: &Self) -> f64;
    /// The size a relative tolerance is taken of.
    fn size(&self) -> f64;
}

impl Approx for f64 {
    fn diff(&self, other: &f64) -> f64 {
        (self - other).abs()
    }
    fn size(&self) -> f64 {
        self.abs()
    }
}

impl Approx for DVec3 {
    fn diff(&self, other: &DVec3) -> f64 {
        (*self - *other).abs().max_element()
    }
    fn size(&self) -> f64 {
        self.abs().max_element()
    }
}

/// `|a − b| ≤ tol` (for vectors, in every component).
pub fn close<T: Approx>(a: T, b: T, tol: f64) -> bool {
    a.diff(&b) <= tol
}

/// `|a − b| ≤ rel · (1 + |b|)`: relative, with a floor near zero.
pub fn close_rel<T: Approx>(a: T, b: T, rel: f64) -> bool {
    a.diff(&b) <= rel * (1.0 + b.size())
}

/// Asserts that two numbers or vectors are close, and says everything when they are not:
/// both values, the tolerance, the difference, and the context given.
///
/// `assert_close!(a, b, 1e-9)` is absolute (`|a − b| ≤ 1e-9`); `assert_close!(a, b, rel =
/// 1e-12)` relative (`|a − b| ≤ 1e-12 · (1 + |b|)`); a format string and its arguments may
/// follow, naming the scene and the ray.
#[allow(unused_macros)]
macro_rules! assert_close {
    ($a:expr, $b:expr, rel = $rel:expr $(, $($ctx:tt)+)?) => {{
        let (a, b, rel) = (&$a, &$b, $rel);
        if !$crate::support::close_rel(*a, *b, rel) {
            let context: String = String::new() $(+ &format!($($ctx)+))?;
            panic!(
                "not close: left {a:?}, right {b:?}, tolerance {rel:e} × (1 + |right|) = {:e}, difference {:e}{}{context}",
                rel * (1.0 + $crate::support::Approx::size(b)),
                $crate::support::Approx::diff(a, b),
                if context.is_empty() { "" } else { ": " },
            );
        }
    }};
    ($a:expr, $b:expr, $tol:expr $(, $($ctx:tt)+)?) => {{
        let (a, b, tol) = (&$a, &$b, $tol);
        if !$crate::support::close(*a, *b, tol) {
            let context: String = String::new() $(+ &format!($($ctx)+))?;
            panic!(
                "not close: left {a:?}, right {b:?}, tolerance {tol:e}, difference {:e}{}{context}",
                $crate::support::Approx::diff(a, b),
                if context.is_empty() { "" } else { ": " },
            );
        }
    }};
}
