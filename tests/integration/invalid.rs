//! Bad input (SPEC §7): every file under the corpus' `invalid/` folder and every fixture in
//! `tests/fixtures/invalid/` either fails with a one-line message naming the file, or loads
//! (with a warning when it yields no triangles) — never a panic, never a hang. Each fixture
//! is asserted by its message. (Peak memory is checked by `tests/alloc.rs`.)

use crate::support as common;

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use common::{samples_dir, scratch};
use glam::DVec3;
use trisect::geom::system::{self, Singularity};
use trisect::geom::{Ray, Status};
use trisect::scene::bvh::Rules;
use trisect::scene::{self, LoadOptions, Scene, World};

/// Generous: every file here is a few hundred bytes and loads in microseconds.
const LOAD_BOUND: Duration = Duration::from_secs(5);

fn fixtures_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/invalid")
}

/// How a load ended when it did not return.
#[derive(Debug)]
enum Abnormal {
    Panicked,
    TimedOut,
}

/// Loads `path` on its own thread (default 2 MiB stack), waiting at most [`LOAD_BOUND`].
fn load_bounded(path: &Path, opts: LoadOptions) -> Result<Result<Scene, trisect::Error>, Abnormal> {
    let (tx, rx) = mpsc::channel();
    let p = path.to_path_buf();
    std::thread::Builder::new()
        .name(format!("load {}", path.display()))
        .spawn(move || {
            let _ = tx.send(scene::load_path(&p, &opts));
        })
        .expect("spawn");
    match rx.recv_timeout(LOAD_BOUND) {
        Ok(r) => Ok(r),
        Err(mpsc::RecvTimeoutError::Disconnected) => Err(Abnormal::Panicked),
        Err(mpsc::RecvTimeoutError::Timeout) => Err(Abnormal::TimedOut),
    }
}

/// Every `.gltf` and `.glb` below `dir`, sorted.
fn model_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if matches!(p.extension().and_then(|x| x.to_str()), Some("gltf" | "glb")) {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The scene invariants a successful load promises (`Scene`'s doc), and a warning whenever
/// nothing could be loaded.
fn check_loaded(path: &Path, s: &Scene) -> Result<(), String> {
    let name = path.display();
    for (i, t) in s.triangles.iter().enumerate() {
        for &v in t {
            let Some(p) = s.vertices.get(v as usize) else {
                return Err(format!("{name}: triangle {i} uses vertex {v} of {}", s.vertices.len()));
            };
            if !p.is_finite() {
                return Err(format!("{name}: triangle {i} uses the non-finite vertex {p:?}"));
            }
        }
    }
    let mut next = 0;
    for p in &s.primitives {
        if p.first != next || p.count == 0 {
            return Err(format!("{name}: primitive runs have a gap or an empty run: {:?}", s.primitives));
        }
        next += p.count;
    }
    if next as usize != s.len() {
        return Err(format!("{name}: primitive runs cover {next} of {} triangles", s.len()));
    }
    if s.bounds.is_some() == s.is_empty() {
        return Err(format!("{name}: bounds {:?} with {} triangles", s.bounds, s.len()));
    }
    if s.is_empty() && s.warnings.is_empty() {
        return Err(format!("{name}: loaded no triangles and said nothing"));
    }
    if let Some(w) = s.warnings.iter().find(|w| w.contains('\n') || w.is_empty()) {
        return Err(format!("{name}: a warning is not one line: {w:?}"));
    }
    Ok(())
}

/// An error must be one line that starts with the file's name, and exit with code 1.
fn check_error(path: &Path, e: &trisect::Error) -> Result<(), String> {
    let msg = e.to_string();
    let name = path.display().to_string();
    if msg.contains('\n') || msg.contains('\r') {
        return Err(format!("{name}: the message is not one line: {msg:?}"));
    }
    if !msg.starts_with(&format!("{name}: ")) || msg.len() <= name.len() + 2 {
        return Err(format!("{name}: the message does not name the file first: {msg}"));
    }
    if e.exit_code() != 1 {
        return Err(format!("{name}: exit code {} for a scene that cannot be loaded", e.exit_code()));
    }
    Ok(())
}

/// Loads every file, returning the failures and how many loaded / failed cleanly.
fn survey(files: &[PathBuf]) -> (Vec<String>, usize, usize) {
    let mut failures = Vec::new();
    let (mut ok, mut err) = (0, 0);
    for f in files {
        let start = Instant::now();
        match load_bounded(f, LoadOptions::default()) {
            Ok(Ok(s)) => {
                ok += 1;
                if let Err(why) = check_loaded(f, &s) {
                    failures.push(why);
                }
            }
            Ok(Err(e)) => {
                err += 1;
                if let Err(why) = check_error(f, &e) {
                    failures.push(why);
                }
            }
            Err(a) => failures.push(format!("{}: {a:?} after {:?}", f.display(), start.elapsed())),
        }
    }
    (failures, ok, err)
}

#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn every_invalid_sample_fails_cleanly_or_loads() {
    let Some(dir) = samples_dir() else { return };
    let files = model_files(&dir.join("invalid"));
    assert!(files.len() >= 45, "only {} files under invalid/", files.len());
    let (failures, ok, err) = survey(&files);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(err >= 15 && ok >= 10, "{err} errors and {ok} loads: the survey is not testing much");
}

#[test]
fn every_fixture_fails_cleanly_or_loads() {
    let files = model_files(&fixtures_dir());
    assert!(files.len() >= 30);
    let (failures, _, _) = survey(&files);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// What loading a fixture gives.
enum Expect {
    /// `Err` whose message (after `file: `) contains this.
    Err(&'static str),
    /// `Ok` with this many triangles and a warning containing the text (`""`: no warnings).
    Ok(usize, &'static str),
}

/// One fixture per behaviour, each with (a substring of) its exact message.
const FIXTURES: &[(&str, Expect)] = &[
    (
        "index_out_of_range.gltf",
        Expect::Err(
            "meshes[0].primitives[0].indices: index 9000 (at position 2) out of range for 3 vertices",
        ),
    ),
    (
        "count_times_stride_past_end.gltf",
        Expect::Err(
            "meshes[0].primitives[0].attributes.POSITION: accessors[0]: 4 elements of 12 bytes (stride 12) from byte 0 need more than the view's 44 bytes",
        ),
    ),
    (
        "view_past_buffer_end.gltf",
        Expect::Err("bufferViews[0]: view bytes 8..48 exceed the buffer's 44 bytes"),
    ),
    (
        "accessor_offset_overflow.gltf",
        Expect::Err(
            "meshes[0].primitives[0].attributes.POSITION: accessors[0]: 3 elements of 12 bytes (stride 12) from byte 18446744073709551600 need more than the view's 36 bytes",
        ),
    ),
    (
        "view_offset_overflow.gltf",
        Expect::Err(
            "bufferViews[0]: view bytes 18446744073709551600..18446744073709551615 exceed the buffer's 44 bytes",
        ),
    ),
    ("node_cycle.gltf", Expect::Err("nodes[1] is part of a cycle in the node hierarchy")),
    (
        "node_cycle_below_root.gltf",
        Expect::Ok(1, "nodes[1] is a child of both nodes[0] and nodes[2]; the link from nodes[2] is ignored"),
    ),
    (
        "shared_child.gltf",
        Expect::Ok(1, "nodes[2] is a child of both nodes[0] and nodes[1]; the link from nodes[1] is ignored"),
    ),
    // glTF's f32 fields: a number past f32's range is refused where it is written (serde_json
    // parses correctly rounded, float_roundtrip).
    ("matrix_overflows_f32.gltf", Expect::Err("invalid glTF JSON: number out of range at line 29 column 9")),
    (
        "translation_overflows_f32.gltf",
        Expect::Err("invalid glTF JSON: number out of range at line 18 column 10"),
    ),
    (
        "nan_vertex.gltf",
        Expect::Err("meshes[0].primitives[0]: attributes.POSITION (accessors[0]): vertex 1 is not finite"),
    ),
    (
        "inf_vertex.gltf",
        Expect::Err("meshes[0].primitives[0]: attributes.POSITION (accessors[0]): vertex 1 is not finite"),
    ),
    (
        "vertex_beyond_range.gltf",
        Expect::Err(
            "meshes[0].primitives[0]: attributes.POSITION (accessors[0]): vertex 1 lies beyond ±1e100, too far out to solve in f64",
        ),
    ),
    ("zero_area_triangles.gltf", Expect::Ok(3, "")),
    (
        "glb_json_chunk_too_long.glb",
        Expect::Err("GLB chunk 0 declares 4000 bytes at byte 20 but only 532 remain"),
    ),
    (
        "glb_bin_chunk_too_long.glb",
        Expect::Err("GLB chunk 1 declares 4000 bytes at byte 508 but only 44 remain"),
    ),
    (
        "glb_bin_chunk_length_wraps.glb",
        Expect::Err("GLB chunk 1 declares 4294967292 bytes at byte 508 but only 44 remain"),
    ),
    (
        "glb_total_length_too_long.glb",
        Expect::Err("GLB is truncated: the header declares 100000 bytes but the file has 552"),
    ),
    (
        "glb_total_length_too_short.glb",
        Expect::Err("GLB header declares a length of 8 bytes, less than the header"),
    ),
    (
        "glb_bin_shorter_than_buffer.glb",
        Expect::Err("buffers[0]: byteLength is 4000 but the data has only 44 bytes"),
    ),
    ("not_utf8.gltf", Expect::Err("the glTF JSON is not valid UTF-8")),
    ("empty.gltf", Expect::Err("the file is empty: expected glTF JSON or a GLB container")),
    (
        "unknown_required_extension.gltf",
        Expect::Err("extensionsRequired lists EXT_trisect_unknown, which trisect does not support"),
    ),
    (
        "uri_absolute.gltf",
        Expect::Err(
            "buffers[0]: uri '/nonexistent-trisect-fixture/triangle.bin' points outside the asset's folder: refused",
        ),
    ),
    (
        "uri_parent.gltf",
        Expect::Err("buffers[0]: uri '../triangle.bin' points outside the asset's folder: refused"),
    ),
    (
        "uri_parent_encoded.gltf",
        Expect::Err("buffers[0]: uri '..%2Ftriangle.bin' points outside the asset's folder: refused"),
    ),
    ("uri_file_scheme.gltf", Expect::Err("buffers[0]: uri 'file:///etc/passwd' is a file: URI: refused")),
    (
        "uri_http.gltf",
        Expect::Err(
            "buffers[0]: uri 'http://example.com/triangle.bin' is a web address: trisect never fetches from the network",
        ),
    ),
    (
        "buffer_shorter_than_byte_length.gltf",
        Expect::Err("buffers[0]: byteLength is 48 but the data has only 44 bytes"),
    ),
    (
        "huge_byte_length.gltf",
        Expect::Err("buffers[0]: byteLength is 1000000000000000 but the data has only 44 bytes"),
    ),
    (
        "sparse_count_overflow.gltf",
        Expect::Err(
            "meshes[0].primitives[0].attributes.POSITION: accessors[0]: sparse.indices need 4611686018427387904 × 4 bytes from byte 0, the view has 8",
        ),
    ),
    (
        "sparse_positions_huge_count.gltf",
        Expect::Err(
            "meshes[0].primitives[0].attributes.POSITION: accessors[0]: count 1000000000 without a bufferView is implausible: refused",
        ),
    ),
    (
        "sparse_joints_huge_count.gltf",
        Expect::Err("meshes[0].primitives[0]: JOINTS_0 (accessors[2]) must be VEC4 with 3 elements"),
    ),
    // glTF allows more inverse bind matrices than joints; only the first ones are read.
    ("sparse_inverse_bind_huge_count.gltf", Expect::Ok(1, "")),
    // glTF 2.0 §3.6.2.1: an accessor without bufferView is all zeros.
    ("indices_without_buffer_view.gltf", Expect::Ok(1, "")),
    ("sparse_positions_without_buffer_view.gltf", Expect::Ok(1, "")),
    (
        "instanced_dataless_vertices.gltf",
        Expect::Err(
            "the scene expands to 4294967296 world vertices, more than trisect can index (4294967295)",
        ),
    ),
    (
        "instanced_dataless_vertices_64.gltf",
        Expect::Err(
            "accessors without a bufferView expand to 67108864 world elements across instances, more than 1048576: refused",
        ),
    ),
];

#[test]
fn each_fixture_gives_its_message() {
    let dir = fixtures_dir();
    let on_disk: Vec<String> =
        model_files(&dir).iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    let listed: Vec<&str> = FIXTURES.iter().map(|(f, _)| *f).collect();
    for f in &on_disk {
        assert!(listed.contains(&f.as_str()), "fixture {f} has no expected message in FIXTURES");
    }
    let mut failures = Vec::new();
    for (file, expect) in FIXTURES {
        let path = dir.join(file);
        assert!(path.is_file(), "FIXTURES lists {file}, which is not in {}", dir.display());
        let got = load_bounded(&path, LoadOptions::default());
        let ok = match (&got, expect) {
            (Ok(Err(e)), Expect::Err(want)) => {
                let msg = e.to_string();
                let rest = msg.strip_prefix(&format!("{}: ", path.display())).unwrap_or("");
                rest.contains(want) && check_error(&path, e).is_ok()
            }
            (Ok(Ok(s)), Expect::Ok(n, warning)) => {
                s.len() == *n
                    && if warning.is_empty() {
                        s.warnings.is_empty()
                    } else {
                        s.warnings.iter().any(|w| w.contains(warning))
                    }
                    && check_loaded(&path, s).is_ok()
            }
            _ => false,
        };
        if !ok {
            let want = match expect {
                Expect::Err(m) => format!("Err containing {m:?}"),
                Expect::Ok(n, w) => format!("Ok with {n} triangles and warning {w:?}"),
            };
            let got = match got {
                Ok(Ok(s)) => format!("Ok with {} triangles, warnings {:?}", s.len(), s.warnings),
                Ok(Err(e)) => format!("Err {e}"),
                Err(a) => format!("{a:?}"),
            };
            failures.push(format!("{file}: expected {want}\n    got {got}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn outside_uris_load_when_allowed() {
    let allow = LoadOptions { allow_outside_uris: true, ..Default::default() };
    for file in ["uri_parent.gltf", "uri_parent_encoded.gltf"] {
        let s = load_bounded(&fixtures_dir().join(file), allow).unwrap().unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.len(), 1, "{file}");
        assert_eq!(s.triangle(0).b, DVec3::X);
    }
    // Schemes stay refused even when outside paths are allowed.
    for file in ["uri_file_scheme.gltf", "uri_http.gltf"] {
        let e = load_bounded(&fixtures_dir().join(file), allow).unwrap().unwrap_err();
        assert!(e.to_string().contains("refused") || e.to_string().contains("never fetches"), "{e}");
    }
}

/// A 10,000-deep chain of nodes, each translated +1 x, with the mesh at the bottom.
#[test]
fn a_ten_thousand_deep_node_chain_loads() {
    const DEPTH: usize = 10_000;
    let dir = scratch("deep-chain");
    let base = std::fs::read_to_string(fixtures_dir().join("index_out_of_range.gltf")).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&base).unwrap();
    // Re-use the fixture's buffer with valid indices.
    doc["accessors"][1]["count"] = 3.into();
    let buffer = std::fs::read(fixtures_dir().join("tiny.bin")).unwrap();
    std::fs::write(dir.join("tiny.bin"), &buffer).unwrap();
    doc["buffers"][0]["uri"] = "tiny.bin".into();
    let nodes: Vec<serde_json::Value> = (0..DEPTH)
        .map(|i| {
            let mut n = serde_json::json!({"translation": [1.0, 0.0, 0.0]});
            if i + 1 < DEPTH {
                n["children"] = serde_json::json!([i + 1]);
            } else {
                n["mesh"] = 0.into();
            }
            n
        })
        .collect();
    doc["nodes"] = nodes.into();
    let path = dir.join("deep.gltf");
    std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();

    let s = load_bounded(&path, LoadOptions::default()).expect("no panic, no hang").expect("loads");
    assert_eq!(s.len(), 1);
    assert_eq!(s.origin(0).node, DEPTH - 1);
    assert_eq!(s.triangle(0).a, DVec3::new(DEPTH as f64, 0.0, 0.0));
    assert_eq!(s.document.nodes.iter().filter(|n| n.in_scene).count(), DEPTH);
    // The text and JSON descriptions walk the same tree without recursion.
    let text = std::thread::spawn(move || {
        (trisect::commands::inspect::to_text(&s), trisect::commands::inspect::to_json(&s))
    })
    .join()
    .expect("inspect does not overflow the stack");
    assert!(text.0.contains("triangles   1"));
    assert_eq!(text.1["triangles"], 1);
}

/// Zero-area triangles load; every ray's system against them is singular (a state, never a
/// NaN), and no ray hits them.
#[test]
fn zero_area_triangles_load_and_are_singular() {
    let s =
        scene::load_path(&fixtures_dir().join("zero_area_triangles.gltf"), &LoadOptions::default()).unwrap();
    assert_eq!(s.len(), 3);
    let bvh = World::new(s.clone());
    let mut rng = common::Rng::new(42);
    for _ in 0..200 {
        let origin = rng.vec_signed() * 3.0;
        let ray = Ray::new(origin, rng.unit_vector()).unwrap();
        for i in 0..s.len() {
            let sol = system::solve(&s.triangle(i), &ray);
            assert_eq!(
                sol.status,
                Status::Singular(Singularity::DegenerateTriangle),
                "triangle {i}, {ray:?}"
            );
            assert!(sol.x.is_none() && !sol.hit(false) && !sol.hit(true));
            assert!(!sol.det.is_nan() && !sol.det_relative.is_nan());
        }
        assert_eq!(bvh.closest_hit(&ray, Rules::default(), None), None);
    }
}

/// Valid but unusual accessors: no bufferView means zeros, sparse substitution on top.
#[test]
fn accessors_without_buffer_views_read_as_zeros() {
    let load = |f: &str| scene::load_path(&fixtures_dir().join(f), &LoadOptions::default()).unwrap();
    let s = load("indices_without_buffer_view.gltf");
    assert_eq!(s.triangles, vec![[0, 0, 0]], "indices 0, 0, 0");
    let s = load("sparse_positions_without_buffer_view.gltf");
    let t = s.triangle(0);
    assert_eq!((t.a, t.b, t.c), (DVec3::ZERO, DVec3::X, DVec3::Y));
}

/// A node listed under two parents keeps the first: the triangle is not moved by the second
/// parent's translation, and appears once.
#[test]
fn a_shared_child_keeps_its_first_parent() {
    let s = scene::load_path(&fixtures_dir().join("shared_child.gltf"), &LoadOptions::default()).unwrap();
    assert_eq!(s.len(), 1);
    assert_eq!(s.triangle(0).b, DVec3::X);
    assert_eq!(s.document.nodes[1].children, Vec::<usize>::new());
    assert_eq!(s.document.nodes[0].children, vec![2]);
}

/// A buffer URI inside the folder that is a symlink leading out of it — to a file, or
/// through a linked folder — is refused with a message naming where it leads; allowed with
/// `allow_outside_uris`; a symlink that stays inside the folder is fine.
#[cfg(unix)]
#[test]
fn symlinks_leaving_the_folder_are_refused() {
    use std::os::unix::fs::symlink;
    let root = scratch("symlinks");
    let (inside, outside) = (root.join("asset"), root.join("elsewhere"));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(inside.join("real")).unwrap();
    std::fs::create_dir_all(&outside).unwrap();
    let bin = std::fs::read(fixtures_dir().join("tiny.bin")).unwrap();
    std::fs::write(outside.join("tiny.bin"), &bin).unwrap();
    std::fs::write(inside.join("real/tiny.bin"), &bin).unwrap();
    symlink(outside.join("tiny.bin"), inside.join("file-link.bin")).unwrap();
    symlink(&outside, inside.join("dir-link")).unwrap();
    symlink(inside.join("real/tiny.bin"), inside.join("inner-link.bin")).unwrap();
    let base = std::fs::read_to_string(fixtures_dir().join("shared_child.gltf")).unwrap();
    let base: serde_json::Value = serde_json::from_str(&base).unwrap();
    for (name, uri, refused) in [
        ("file.gltf", "file-link.bin", true),
        ("dir.gltf", "dir-link/tiny.bin", true),
        ("inner.gltf", "inner-link.bin", false),
    ] {
        let mut doc = base.clone();
        doc["buffers"][0]["uri"] = uri.into();
        let path = inside.join(name);
        std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();
        let got = load_bounded(&path, LoadOptions::default()).expect("no panic, no hang");
        if refused {
            let e = got.err().unwrap_or_else(|| panic!("{uri} was followed out of the folder"));
            let want = format!(
                "buffers[0]: uri '{uri}' resolves to '{}'",
                outside.canonicalize().unwrap().join("tiny.bin").display()
            );
            assert!(e.to_string().contains(&want), "{e}");
            assert!(e.to_string().contains("outside the asset's folder: refused"), "{e}");
            check_error(&path, &e).unwrap();
            let allow = LoadOptions { allow_outside_uris: true, ..Default::default() };
            assert_eq!(load_bounded(&path, allow).unwrap().unwrap().len(), 1, "{uri} with the flag");
        } else {
            assert_eq!(got.unwrap_or_else(|e| panic!("{e}")).len(), 1, "{uri}");
        }
    }
    let _ = std::fs::remove_dir_all(&root);
}

/// Positions of a type glTF forbids load as the numbers say, each with a warning: 32-bit
/// integers, and 16-bit integers without KHR_mesh_quantization declared. Declared, no warning.
#[test]
fn forbidden_position_types_load_with_a_warning() {
    use base64::Engine;
    let gltf = |component: u32, bytes: Vec<u8>, used: &str| {
        let uri = base64::engine::general_purpose::STANDARD.encode(&bytes);
        format!(
            r#"{{"asset":{{"version":"2.0"}},{used}"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
            "accessors":[{{"bufferView":0,"componentType":{component},"count":3,"type":"VEC3"}}],
            "bufferViews":[{{"buffer":0,"byteLength":{n}}}],
            "buffers":[{{"byteLength":{n},"uri":"data:application/octet-stream;base64,{uri}"}}]}}"#,
            n = bytes.len()
        )
    };
    let tri = [0u32, 0, 0, 1, 0, 0, 0, 1, 0];
    let u32s: Vec<u8> = tri.iter().flat_map(|v| v.to_le_bytes()).collect();
    let i16s: Vec<u8> = tri.iter().flat_map(|v| (*v as i16).to_le_bytes()).collect();
    let quant = r#""extensionsUsed":["KHR_mesh_quantization"],"#;
    for (text, warning) in [
        (gltf(5125, u32s.clone(), ""), Some("32-bit integer positions are not allowed")),
        (gltf(5125, u32s, quant), Some("32-bit integer positions are not allowed")),
        (gltf(5122, i16s.clone(), ""), Some("without KHR_mesh_quantization")),
        (gltf(5122, i16s, quant), None),
    ] {
        let origin = trisect::scene::source::Origin { name: "pos.gltf".into(), dir: None };
        let s =
            trisect::scene::load_bytes(origin, text.into_bytes(), &LoadOptions::default()).expect("loads");
        assert_eq!(s.len(), 1);
        assert_eq!(s.vertices[1], glam::DVec3::X, "read as the numbers say");
        match warning {
            Some(w) => assert!(
                s.warnings.iter().any(|x| x.contains(w) && x.contains("POSITION")),
                "{:?}",
                s.warnings
            ),
            None => assert!(s.warnings.is_empty(), "{:?}", s.warnings),
        }
    }
}
