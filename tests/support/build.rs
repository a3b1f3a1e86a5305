//! Build script: whether the sample corpus `../shared/gltf-samples` sits beside the
//! repository. The tests that read it are `#[cfg_attr(not(corpus), ignore = …)]`, so that
//! without it `cargo test` lists them as ignored, with the reason, instead of passing them
//! silently. `TRISECT_REQUIRE_CORPUS=1` (set by CI) makes a missing corpus a build error.

fn main() {
    let index = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/gltf-samples/INDEX.md");
    println!("cargo::rerun-if-changed={}", index.display());
    println!("cargo::rerun-if-env-changed=TRISECT_REQUIRE_CORPUS");
    println!("cargo::rustc-check-cfg=cfg(corpus)");
    if index.is_file() {
        println!("cargo::rustc-cfg=corpus");
    } else if std::env::var_os("TRISECT_REQUIRE_CORPUS").is_some_and(|v| v == "1") {
        panic!("TRISECT_REQUIRE_CORPUS=1 but the sample corpus is not at {}", index.display());
    }
}
