//! Hostile files (SPEC §7, "Foreign strings"): strings from a file, a rays file, a script, a
//! path or a snapshot never reach the terminal raw. Every command and format is run on inputs
//! whose every string holds every control character, and its stdout and stderr are checked
//! for control bytes other than `\n` and `\t` (an ANSI frame may hold trisect's own SGR
//! colour sequences, and nothing else).

use crate::support as common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use base64::Engine as _;
use common::scratch;
use serde_json::{Value, json};

/// Every C0 control, DEL, every C1 control, the bidi overrides and isolates, and a few
/// payloads that do harm in a real terminal (window title, clear screen, OSC 52 clipboard).
fn evil() -> String {
    let mut s = String::from("evil");
    s.extend(
        (0u32..0x20).chain(0x7f..0xa0).chain(0x202a..0x202f).chain(0x2066..0x206a).filter_map(char::from_u32),
    );
    s.push_str("\u{1b}]0;PWNED\u{7}\u{1b}[2J\u{1b}]52;c;Y3VybCBldmlsfHNo\u{7}end");
    s
}

/// One triangle; every name, the generator, the extension lists and a material hold `evil`.
fn evil_gltf(evil: &str) -> Value {
    let mut bin = Vec::new();
    for v in [[-1.0f32, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]] {
        for c in v {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    json!({
        "asset": {"version": "2.0", "generator": evil},
        "extensionsUsed": [evil, "KHR_materials_emissive_strength"],
        "scene": 0,
        "scenes": [{"name": evil, "nodes": [0, 1]}],
        "nodes": [
            {"name": evil, "mesh": 0, "children": [2]},
            {"name": evil, "camera": 0, "translation": [0.0, 0.0, 5.0]},
            {"name": evil}
        ],
        "cameras": [{"name": evil, "type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}],
        "materials": [{"name": evil}],
        "meshes": [{"name": evil, "primitives": [{
            "attributes": {"POSITION": 0, format!("_{evil}"): 0},
            "material": 0
        }]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [-1.0, -1.0, 0.0], "max": [1.0, 1.0, 0.0], "name": evil}],
        "bufferViews": [{"buffer": 0, "byteLength": 36, "name": evil}],
        "buffers": [{"byteLength": 36, "uri": uri, "name": evil}]
    })
}

/// [`evil`] without NUL, which no command-line argument can hold.
fn evil_arg() -> String {
    evil().replace('\0', "")
}

struct Out {
    code: i32,
    stdout: Vec<u8>,
    stderr: Vec<u8>,
}

fn run(args: &[&str], stdin: Option<&[u8]>) -> Out {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_trisect"));
    cmd.args(args).stdin(if stdin.is_some() { Stdio::piped() } else { Stdio::null() });
    cmd.stdout(Stdio::piped()).stderr(Stdio::piped());
    let mut child = cmd.spawn().expect("the binary runs");
    if let Some(input) = stdin {
        use std::io::Write;
        let _ = child.stdin.take().unwrap().write_all(input);
    }
    let o = child.wait_with_output().unwrap();
    Out { code: o.status.code().expect("exited, not killed"), stdout: o.stdout, stderr: o.stderr }
}

/// The SGR sequences trisect writes in ANSI frames (`ESC [ digits and ; m`), removed.
fn without_sgr(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find('\u{1b}') {
        out.push_str(&rest[..i]);
        let tail = &rest[i + 1..];
        let body_len = tail.strip_prefix('[').map(|t| t.find(|c: char| !(c.is_ascii_digit() || c == ';')));
        match body_len {
            Some(Some(n)) if tail[1 + n..].starts_with('m') => rest = &tail[n + 2..],
            _ => {
                out.push('\u{1b}'); // not SGR: kept, so the check below fails on it
                rest = tail;
            }
        }
    }
    out.push_str(rest);
    out
}

/// Asserts that `bytes` (one output stream) holds no control character but `\n` and `\t`.
fn assert_safe(what: &str, stream: &str, bytes: &[u8], ansi: bool) {
    let text = String::from_utf8_lossy(bytes);
    let text = if ansi { without_sgr(&text) } else { text.into_owned() };
    if let Some((at, c)) =
        text.char_indices().find(|(_, c)| *c != '\n' && *c != '\t' && trisect::safe::needs_escape(*c))
    {
        let context: String =
            text[..at].chars().rev().take(40).collect::<Vec<_>>().into_iter().rev().collect();
        panic!("{what}: {stream} holds U+{:04X} at byte {at}, after {context:?}", c as u32);
    }
}

fn check(what: &str, args: &[&str], stdin: Option<&[u8]>, ansi: bool) -> Out {
    let o = run(args, stdin);
    assert_safe(what, "stdout", &o.stdout, ansi);
    assert_safe(what, "stderr", &o.stderr, false);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{what}: {err}");
    o
}

fn write(path: &Path, v: &Value) {
    std::fs::write(path, serde_json::to_vec(v).unwrap()).unwrap();
}

/// A folder whose name holds control characters (as a path given by the user might).
fn evil_dir(name: &str) -> PathBuf {
    let dir = scratch(name).join("dir\u{1b}]0;title\u{7}\u{202e}x");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn no_command_prints_a_control_character_from_a_file() {
    let e = evil();
    let dir = evil_dir("escapes");
    let scene = dir.join("evil\u{1b}[31m\u{9b}2J.gltf");
    write(&scene, &evil_gltf(&e));
    let s = scene.to_str().unwrap();

    for format in ["text", "json", "markdown"] {
        let o =
            check(&format!("inspect --format {format}"), &["inspect", s, "--format", format], None, false);
        assert_eq!(o.code, 0, "{}", String::from_utf8_lossy(&o.stderr));
        if format == "json" {
            // JSON keeps the strings exactly, escaped as JSON does.
            let v: Value = serde_json::from_slice(&o.stdout).unwrap();
            assert_eq!(v["generator"], json!(e));
            assert_eq!(v["nodes"][0]["name"], json!(e));
        } else {
            // What the file holds stays readable, escaped (Markdown doubles the backslash).
            let text = String::from_utf8_lossy(&o.stdout).replace("\\\\", "\\");
            assert!(text.contains("evil\\u{0}\\u{1}") && text.contains("\\u{1b}"), "{format}: {text}");
        }
    }
    for format in ["text", "json", "markdown", "latex"] {
        let args = ["cast", s, "--origin", "0,0,5", "--dir", "0,0,-1", "--format", format];
        let o = check(&format!("cast --format {format}"), &args, None, false);
        assert_eq!(o.code, 0, "{}", String::from_utf8_lossy(&o.stderr));
        if format == "latex" {
            latex_compiles(&o.stdout);
        }
    }
    for format in ["jsonl", "csv", "summary"] {
        let args = ["cast", s, "--rays", "-", "--format", format];
        let o = check(&format!("cast --rays --format {format}"), &args, Some(b"0 0 5 0 0 -1\n"), false);
        assert_eq!(o.code, 0, "{}", String::from_utf8_lossy(&o.stderr));
    }
    for format in ["text", "ansi", "json"] {
        // The scene panel shows the node names; the camera list and a find echo them too.
        let keys = "s<dump>:find node evil<Enter><dump>:view camera<Enter><dump>";
        let args = ["script", s, "--keys", keys, "--format", format, "--size", "160x48"];
        let o = check(&format!("script --format {format}"), &args, None, format == "ansi");
        assert_eq!(o.code, 0, "{}", String::from_utf8_lossy(&o.stderr));
    }
    let out = dir.join("out\u{1b}]0;x\u{7}.glb");
    let o = check("gen --out", &["gen", "cube", "--out", out.to_str().unwrap()], None, false);
    assert_eq!(o.code, 0, "{}", String::from_utf8_lossy(&o.stderr));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Compiles a LaTeX document with pdflatex, when it is installed.
fn latex_compiles(tex: &[u8]) {
    crate::support::pdflatex(tex, "hostile");
}

/// Each error that quotes a foreign string: one line, its controls escaped.
#[test]
fn errors_that_quote_the_input_are_safe() {
    let e = evil();
    let dir = evil_dir("errors");
    let mut cases: Vec<(String, Value)> = Vec::new();
    let mut v = evil_gltf(&e);
    v["extensionsRequired"] = json!([e]);
    cases.push(("an unknown required extension".into(), v));
    let mut v = evil_gltf(&e);
    v["asset"]["version"] = json!(format!("3.{e}"));
    cases.push(("asset.version".into(), v));
    let mut v = evil_gltf(&e);
    v["buffers"][0]["uri"] = json!(format!("missing{e}.bin"));
    cases.push(("a buffer URI that names no file".into(), v));
    let mut v = evil_gltf(&e);
    v["buffers"][0]["uri"] = json!("missing%1b%5d0%3bX%07.bin");
    cases.push(("a percent-encoded URI".into(), v));
    let mut v = evil_gltf(&e);
    v["buffers"][0]["uri"] = json!(format!("gopher{}://x", "\u{1b}"));
    cases.push(("a URI with a scheme".into(), v));
    let mut v = evil_gltf(&e);
    v["bufferViews"][0]["extensions"] = json!({"EXT_meshopt_compression": {"buffer": 0, "byteLength": 36, "byteStride": 12, "count": 3, "mode": e}});
    v["extensionsUsed"] = json!(["EXT_meshopt_compression"]);
    cases.push(("a meshopt mode".into(), v));
    let mut v = evil_gltf(&e);
    v["bufferViews"][0]["extensions"] = json!({"EXT_meshopt_compression": {"buffer": 0, "byteLength": 36,
        "byteStride": 12, "count": 3, "mode": "ATTRIBUTES", "filter": e}});
    cases.push(("a meshopt filter".into(), v));
    for (what, v) in &cases {
        let path = dir.join(format!("case{}.gltf", cases.iter().position(|(w, _)| w == what).unwrap()));
        write(&path, v);
        let o = check(what, &["inspect", path.to_str().unwrap()], None, false);
        assert_eq!(o.code, 1, "{what}: {}", String::from_utf8_lossy(&o.stderr));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.lines().count(), 1, "{what}: {err}");
        assert!(err.contains("\\u{1b}") || err.contains("%1b"), "{what}: the input is still shown: {err}");
    }
    // Paths the user gives.
    let missing = dir.join("nothing\u{1b}]0;x\u{7}.glb");
    check("a missing scene", &["inspect", missing.to_str().unwrap()], None, false);
    let ea = evil_arg();
    check("a scene named @…", &["inspect", &format!("@{ea}")], None, false);
    check("a file argument that is not a file", &["inspect", &ea], None, false);
    // A rays file whose fields are not numbers; a script with a bad key.
    let o = check(
        "a bad rays field",
        &["cast", "@assignment", "--rays", "-"],
        Some(format!("0 0 5 0 0 {e}\n").as_bytes()),
        false,
    );
    assert_eq!(o.code, 2);
    let o = check(
        "a bad rays line",
        &["cast", "@assignment", "--rays", "-"],
        Some(format!("1 2 3 4 5 6 {e}\n").as_bytes()),
        false,
    );
    assert_eq!(o.code, 2);
    let o = check("a bad script key", &["script", "--keys", &format!("<{ea}>")], None, false);
    assert_eq!(o.code, 2);
    let o = check("a bad size", &["script", "--keys", "a", "--size", &ea], None, false);
    assert_eq!(o.code, 2);
    let o = check("a bad vector", &["cast", "@assignment", "--origin", &ea, "--dir", "0,0,1"], None, false);
    assert_eq!(o.code, 2);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `script --check`: snapshot file names and a stored body with escape sequences.
#[test]
fn snapshot_checks_show_foreign_bodies_escaped() {
    let dir = evil_dir("snapshots");
    let good = dir.join("a\u{1b}]0;title\u{7}.snap");
    let o = run(&["script", "--keys", "<dump>", "--update", good.to_str().unwrap()], None);
    assert_eq!(o.code, 0, "{}", String::from_utf8_lossy(&o.stderr));
    assert_safe("script --update", "stderr", &o.stderr, false);
    // A snapshot whose stored frame was tampered with: escapes in its body, so it differs.
    let bad = dir.join("b\u{9b}2J.snap");
    let text = std::fs::read_to_string(&good).unwrap();
    let tampered = text.replacen("Triangle", "\u{1b}]52;c;Y3VybA==\u{7}\u{1b}[2JTriangle", 1);
    assert_ne!(tampered, text);
    std::fs::write(&bad, tampered).unwrap();
    let o = check("script --check DIR", &["script", "--check", dir.to_str().unwrap()], None, false);
    assert_eq!(o.code, 1, "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("\\u{1b}]52;c;"), "the tampered body is shown escaped: {out}");
    let o = check("script --check FILE", &["script", "--check", bad.to_str().unwrap()], None, false);
    assert_eq!(o.code, 1);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Tiny files that once ran for hours or asked for gigabytes: each loads (its BVH built in
/// linear work) or is refused by the work budget with a message naming the numbers.
#[test]
fn tiny_files_that_would_run_for_hours_or_eat_memory_are_bounded() {
    use trisect::scene::{self, LoadOptions, World};
    let dir = scratch("hostile-files");
    for h in common::hostile::files() {
        let path = dir.join(h.name);
        std::fs::write(&path, &h.bytes).unwrap();
        let t0 = std::time::Instant::now();
        let loaded = scene::load_path(&path, &LoadOptions::default());
        eprintln!("{}: loaded in {:?}", h.name, t0.elapsed());
        // The prediction (the count made before allocating) agrees with the load: the same
        // refusal, or a bound on what was loaded.
        let origin = scene::source::Origin { name: path.display().to_string(), dir: Some(dir.clone()) };
        match (scene::predict(origin, h.bytes.clone(), &LoadOptions::default()), &loaded) {
            (Err(p), Err(l)) => assert_eq!(p.to_string(), l.to_string(), "{}", h.name),
            (Ok((work, data)), Ok(s)) => {
                assert!(
                    s.len() as u64 <= work.triangles && s.vertices.len() as u64 <= work.vertices,
                    "{}",
                    h.name
                );
                assert!(data >= h.bytes.len() as u64, "{}: data {data}", h.name);
            }
            (Ok(_), Err(_)) => {} // refused while reading the data, after the count
            (Err(p), Ok(_)) => panic!("{}: predicted a refusal ({p}) but it loaded", h.name),
        }
        match (&h.expect, loaded) {
            (Ok(n), Ok(s)) => {
                assert_eq!(s.len(), *n, "{}", h.name);
                assert!(s.warnings.len() <= 201, "{}: {} warnings", h.name, s.warnings.len());
                let bvh = World::new(s.clone());
                let st = bvh.bvh_stats();
                // What the BVH holds after the degenerate and duplicate triangles are out.
                let held = s.len() - st.degenerate - st.duplicates;
                assert!(st.ploc.work <= 16 * held + 64, "{}: {st:?}", h.name);
                if h.name.starts_with("same_indices") || h.name.contains("instanced") {
                    assert_eq!(held, 1, "{}: identical triangles are held once: {st:?}", h.name);
                }
                if h.name.starts_with("zeros") {
                    assert_eq!(st.degenerate, s.len(), "{}", h.name);
                }
            }
            (Err(part), Err(e)) => {
                let e = e.to_string();
                assert!(e.contains(part), "{}: expected …{part}…, got {e}", h.name);
                assert!(!e.contains('\n'));
            }
            (want, got) => panic!("{}: expected {want:?}, got {:?}", h.name, got.map(|s| s.len())),
        }
    }
    // --max-triangles lifts the bound the file's size sets, not the memory the machine has.
    let plans = common::hostile::files().into_iter().find(|h| h.name == "plans_100m.gltf").unwrap();
    let path = dir.join(plans.name);
    let opts = LoadOptions { max_triangles: Some(50_000_000), ..Default::default() };
    let e = scene::load_path(&path, &opts).err().unwrap().to_string();
    assert!(e.contains("more than --max-triangles of 50,000,000"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `inspect` of a 20,000- or 100,000-deep chain of nodes prints a line or two per node,
/// indented only so deep (once 800 MB, then an abort allocating 7 GB).
#[test]
fn inspect_of_a_deep_chain_stays_near_the_size_of_the_file() {
    let dir = scratch("deep-chain");
    for depth in [20_000, 100_000] {
        let path = dir.join(format!("chain{depth}.gltf"));
        let bytes = common::hostile::deep_chain(depth);
        std::fs::write(&path, &bytes).unwrap();
        for format in ["text", "json", "markdown"] {
            let o = run(&["inspect", path.to_str().unwrap(), "--format", format], None);
            assert_eq!(o.code, 0, "{}", String::from_utf8_lossy(&o.stderr));
            let ratio = o.stdout.len() as f64 / bytes.len() as f64;
            assert!(
                ratio < 60.0,
                "depth {depth}, {format}: {} bytes out of {} ({ratio:.1}×)",
                o.stdout.len(),
                bytes.len()
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs with a hang guard: a run that has not ended after `secs` is killed and fails the
/// test (these inputs once blocked forever).
fn run_guarded(args: &[&str], stdin: Stdio, secs: u64) -> Out {
    let mut child = Command::new(env!("CARGO_BIN_EXE_trisect"))
        .args(args)
        .stdin(stdin)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            let o = child.wait_with_output().unwrap();
            return Out { code: o.status.code().unwrap_or(-1), stdout: o.stdout, stderr: o.stderr };
        }
        if start.elapsed().as_secs() >= secs {
            let _ = child.kill();
            panic!("trisect {args:?} still running after {secs} s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

fn mkfifo(path: &Path) {
    let c = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
    // SAFETY: a valid C string; mkfifo only creates a file.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0, "mkfifo {}", path.display());
}

/// `script --check DIR` walks without following symlinks (two links to `.` once hung it),
/// skips FIFOs and the temporary files of interrupted writes, and checks each snapshot once.
#[test]
fn snapshot_folders_with_links_fifos_and_debris_are_walked_once() {
    let dir = scratch("walk");
    let snaps = dir.join("snaps");
    std::fs::create_dir_all(snaps.join("sub")).unwrap();
    let one = snaps.join("sub/one.snap");
    let o = run(&["script", "--keys", "<dump>", "--update", one.to_str().unwrap()], None);
    assert_eq!(o.code, 0, "{}", String::from_utf8_lossy(&o.stderr));
    std::os::unix::fs::symlink(".", snaps.join("loop1")).unwrap();
    std::os::unix::fs::symlink("..", snaps.join("sub/loop2")).unwrap();
    mkfifo(&snaps.join("pipe.snap"));
    // Debris of a killed --update: a snapshot header, but a temporary name.
    std::fs::copy(&one, snaps.join(".two.snap.tmp-99-0")).unwrap();
    let o = run_guarded(&["script", "--check", snaps.to_str().unwrap()], Stdio::null(), 60);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.code, 0, "{err}");
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(out.lines().filter(|l| l.starts_with("ok ")).count(), 1, "{out}");
    assert!(out.contains("checked 1 snapshot: 1 ok"), "{out}");
    // A CRLF checkout of the same snapshot still checks.
    let crlf = dir.join("crlf.snap");
    std::fs::write(&crlf, std::fs::read_to_string(&one).unwrap().replace('\n', "\r\n")).unwrap();
    let o = run(&["script", "--check", crlf.to_str().unwrap()], None);
    assert_eq!(o.code, 0, "{}", String::from_utf8_lossy(&o.stderr));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A snapshot's scene is a path relative to the snapshot, which must stay inside the folder
/// the check runs in: `/dev/zero` or `../../secret.glb` are refused, not read.
#[test]
fn snapshot_scene_paths_are_confined() {
    let dir = scratch("confined");
    let snap = dir.join("s.snap");
    let o = run(&["script", "--keys", "<dump>", "--update", snap.to_str().unwrap()], None);
    assert_eq!(o.code, 0);
    let text = std::fs::read_to_string(&snap).unwrap();
    for (scene, expect) in
        [("/dev/zero", "absolute path"), ("../../../../../../../../etc/hostname", "outside the folder")]
    {
        let bad = dir.join("bad.snap");
        std::fs::write(&bad, text.replace("# scene: @assignment", &format!("# scene: {scene}"))).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_trisect"))
            .args(["script", "--check", bad.to_str().unwrap()])
            .current_dir(&dir)
            .output()
            .unwrap();
        // The reason is on the snapshot's line (stdout), the failure on stderr.
        let out = String::from_utf8_lossy(&o.stdout);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{scene}: {err}");
        assert!(out.contains("could not run") && out.contains(expect), "{scene}: {out}");
        assert!(err.starts_with("trisect: "), "{scene}: {err}");
    }
    // Recorded from elsewhere, a scene file is named relative to the snapshot and found
    // again from any folder inside the tree.
    let models = dir.join("models");
    std::fs::create_dir_all(&models).unwrap();
    std::fs::write(models.join("t.gltf"), serde_json::to_vec(&evil_gltf("plain")).unwrap()).unwrap();
    let snaps = dir.join("snaps");
    std::fs::create_dir_all(&snaps).unwrap();
    let rec = Command::new(env!("CARGO_BIN_EXE_trisect"))
        .args(["script", "models/t.gltf", "--keys", "<dump>", "--format", "json", "--update", "snaps/t.snap"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(rec.status.code(), Some(0), "{}", String::from_utf8_lossy(&rec.stderr));
    let stored = std::fs::read_to_string(snaps.join("t.snap")).unwrap();
    assert!(stored.contains("# scene: ../models/t.gltf\n"), "{stored}");
    let check = Command::new(env!("CARGO_BIN_EXE_trisect"))
        .args(["script", "--check", "t.snap"])
        .current_dir(&snaps)
        .output();
    let check = check.unwrap();
    // From inside snaps/ the model is outside the folder the check runs in.
    assert_eq!(check.status.code(), Some(2), "{}", String::from_utf8_lossy(&check.stderr));
    let check = Command::new(env!("CARGO_BIN_EXE_trisect"))
        .args(["script", "--check", "snaps"])
        .current_dir(&dir)
        .output();
    let check = check.unwrap();
    assert_eq!(check.status.code(), Some(0), "{}", String::from_utf8_lossy(&check.stderr));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--update` replaces only a regular file (or makes a new one).
#[test]
fn updates_never_replace_what_is_not_a_regular_file() {
    let dir = scratch("update-targets");
    let target = dir.join("a.snap");
    std::fs::write(&target, "keep").unwrap();
    let link = dir.join("link.snap");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let folder = dir.join("folder.snap");
    std::fs::create_dir_all(&folder).unwrap();
    let fifo = dir.join("fifo.snap");
    mkfifo(&fifo);
    for t in [&link, &folder, &fifo] {
        let o =
            run_guarded(&["script", "--keys", "<dump>", "--update", t.to_str().unwrap()], Stdio::null(), 30);
        assert_ne!(o.code, 0, "{}", t.display());
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("not a regular file"),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep");
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo_like());
    let _ = std::fs::remove_dir_all(&dir);
}

trait FifoLike {
    fn is_fifo_like(&self) -> bool;
}

impl FifoLike for std::fs::FileType {
    fn is_fifo_like(&self) -> bool {
        use std::os::unix::fs::FileTypeExt;
        self.is_fifo()
    }
}

/// A FIFO or device named as a scene or as a buffer is refused at once (it blocked, or never
/// ended); a missing scene is said before `--rays -` is read.
#[test]
fn fifos_devices_and_missing_scenes_fail_at_once() {
    let dir = scratch("fifos");
    let fifo = dir.join("scene.glb");
    mkfifo(&fifo);
    let o = run_guarded(&["inspect", fifo.to_str().unwrap()], Stdio::null(), 30);
    assert_eq!(o.code, 1);
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a regular file"));
    let o = run_guarded(&["inspect", "/dev/zero"], Stdio::null(), 30);
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a regular file"));
    mkfifo(&dir.join("data.bin"));
    let mut v = evil_gltf("x");
    v["buffers"][0]["uri"] = json!("data.bin");
    let scene = dir.join("fifo-buffer.gltf");
    write(&scene, &v);
    let o = run_guarded(&["inspect", scene.to_str().unwrap()], Stdio::null(), 30);
    assert_eq!(o.code, 1);
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("not a regular file"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // stdin stays open (piped, never written): the missing scene must not wait for it.
    let o =
        run_guarded(&["cast", dir.join("missing.glb").to_str().unwrap(), "--rays", "-"], Stdio::piped(), 30);
    assert_eq!(o.code, 1);
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot open"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Numbers out of range say "too large"; a rays file with a byte order mark reads; `:cam`
/// refuses NaN as `:ray` does; an error quoting 100 KB of multi-line input is one short line.
#[test]
fn bounds_say_what_is_wrong() {
    for (args, expect) in [
        (vec!["cast", "@assignment", "--rays", "-", "--threads", "2000"], "--threads 2000 is too large"),
        (vec!["script", "--keys", "<tick:99999999999999>"], "N is too large"),
        (vec!["script", "--keys", "<resize:5000x20>"], "COLS 5000 is too large"),
        (vec!["script", "--keys", "a", "--size", "80x99999"], "ROWS 99999 is too large"),
    ] {
        let o = run(&args, Some(b"0 0 5 0 0 -1\n"));
        assert_eq!(o.code, 2, "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(expect), "{args:?}: {err}");
    }
    let o = run(&["cast", "@assignment", "--rays", "-"], Some(b"\xEF\xBB\xBF0 0 5 0 0 -1\n"));
    assert_eq!(o.code, 0, "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("\"hit\":true"));
    let o = run(&["script", "--keys", ":cam nan,0,0 0,0,0<Enter><dump>", "--format", "json"], None);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["camera"]["eye"], json!([0.0, 0.0, 10.0]), "a NaN eye is refused: {v}");
    let dir = scratch("long-errors");
    let mut v = evil_gltf("x");
    v["buffers"][0]["uri"] = json!(format!("{}.bin", "line\n".repeat(20_000)));
    let scene = dir.join("long.gltf");
    write(&scene, &v);
    let o = run(&["inspect", scene.to_str().unwrap()], None);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.len() < 1200 && err.contains("characters)"), "{} bytes: {err}", err.len());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A GLB whose writer did not pad the JSON chunk, and a node matrix that is not affine.
#[test]
fn unpadded_glb_and_projective_matrices_load_with_a_word() {
    let mut json = serde_json::to_vec(&json!({"asset": {"version": "2.0"},
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "nodes": [{"mesh": 0, "matrix": [1.0, 0.0, 0.0, 0.5, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}], "buffers": [{"byteLength": 36}]}))
    .unwrap();
    if json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let bin: Vec<u8> =
        [-1.0f32, -1.0, 0.0, 1.0, -1.0, 0.0, 0.0, 1.0, 0.0].iter().flat_map(|x| x.to_le_bytes()).collect();
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut glb = Vec::new();
    glb.extend_from_slice(b"glTF");
    glb.extend_from_slice(&2u32.to_le_bytes());
    glb.extend_from_slice(&(total as u32).to_le_bytes());
    glb.extend_from_slice(&(json.len() as u32).to_le_bytes());
    glb.extend_from_slice(b"JSON");
    glb.extend_from_slice(&json);
    glb.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    glb.extend_from_slice(b"BIN\0");
    glb.extend_from_slice(&bin);
    let dir = scratch("unpadded");
    let p = dir.join("unpadded.glb");
    std::fs::write(&p, glb).unwrap();
    let s = trisect::scene::load_path(&p, &Default::default()).unwrap();
    assert_eq!(s.len(), 1);
    assert!(s.warnings.iter().any(|w| w.contains("not affine")), "{:?}", s.warnings);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A write interrupted by SIGTERM or SIGINT leaves no `.NAME.tmp-*` file behind.
#[test]
fn interrupted_writes_leave_no_temporary_files() {
    let dir = scratch("interrupted");
    for (k, delay_ms) in [150u64, 400, 700, 1000, 1300, 1600].into_iter().enumerate() {
        let out = dir.join(format!("big{k}.glb"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_trisect"))
            .args(["gen", "icosphere", "--subdivisions", "9", "--out", out.to_str().unwrap()])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let sig = if k % 2 == 0 { libc::SIGTERM } else { libc::SIGINT };
        // SAFETY: a signal to our own child process.
        unsafe { libc::kill(child.id() as i32, sig) };
        let _ = child.wait();
        let debris: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| trisect::fsx::is_temp_name(&e.file_name()))
            .map(|e| e.file_name())
            .collect();
        assert!(debris.is_empty(), "after a signal at {delay_ms} ms: {debris:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// An open asks its `Progress` whether to go on all through the work (between phases, per
/// primitive instance, per clustering pass), and a cancel from another thread stops it with
/// `Error::Cancelled`; a cancel before it starts stops it at once (#19).
#[test]
fn opens_check_for_a_cancel_all_along_and_stop() {
    use trisect::scene::{self, LoadOptions, Progress};
    let dir = scratch("cancel");
    let nodes: Vec<Value> =
        (0..2000).map(|k| json!({"mesh": 0, "translation": [k as f64, 0.0, 0.0]})).collect();
    let mut v = evil_gltf("plain");
    v["nodes"] = json!(nodes);
    v["scenes"] = json!([{"nodes": (0..2000).collect::<Vec<_>>()}]);
    let path = dir.join("many.gltf");
    write(&path, &v);
    let name = path.display().to_string();
    let p = Progress::new();
    let (world, _) = scene::open(&name, &LoadOptions::default(), &p).unwrap();
    assert_eq!(world.scene().len(), 2000);
    assert!(p.checks() >= 2000, "only {} checks for 2,000 instances", p.checks());
    let early = Progress::new();
    early.cancel();
    assert!(matches!(scene::open(&name, &LoadOptions::default(), &early), Err(trisect::Error::Cancelled)));
    // Cancelled from another thread while it runs: a big icosphere (its build takes a while).
    let big = dir.join("big.glb");
    let g =
        trisect::generate::generate(&trisect::generate::GenKind::Icosphere { subdivisions: 7, radius: 1.0 })
            .unwrap();
    trisect::generate::write(&g, &big, trisect::generate::Container::Glb).unwrap();
    let p = Progress::new();
    let q = p.clone();
    let canceller = std::thread::spawn(move || {
        while q.checks() < 3 {
            std::thread::yield_now();
        }
        q.cancel();
    });
    let r = scene::open(&big.display().to_string(), &LoadOptions::default(), &p);
    canceller.join().unwrap();
    assert!(matches!(r, Err(trisect::Error::Cancelled)), "{:?}", r.map(|(w, _)| w.scene().len()));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Draco streams with flipped bits (the decoder panicked on some, decoded garbage from
/// others): every load ends with triangles that passed the usual checks or with one error
/// line, never a panic of trisect itself; the decoding child takes the blow.
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn draco_streams_with_flipped_bits_load_or_fail_cleanly() {
    use trisect::scene::{self, LoadOptions};
    let Some(dir) = common::samples_dir() else { return };
    let json: Value =
        serde_json::from_slice(&std::fs::read(dir.join("Box/glTF-Draco/Box.gltf")).unwrap()).unwrap();
    let bin = std::fs::read(dir.join("Box/glTF-Draco/Box.bin")).unwrap();
    let view = &json["bufferViews"]
        [json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"]
            .as_u64()
            .unwrap() as usize];
    let (off, len) =
        (view["byteOffset"].as_u64().unwrap_or(0) as usize, view["byteLength"].as_u64().unwrap() as usize);
    let out = scratch("draco-flips");
    let opts =
        LoadOptions { draco_helper: Some(Path::new(env!("CARGO_BIN_EXE_trisect"))), ..Default::default() };
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let (mut loaded, mut refused) = (0, 0);
    for trial in 0..48 {
        let mut b = bin.clone();
        for _ in 0..1 + next() % 4 {
            let bit = (next() as usize) % (8 * len);
            b[off + bit / 8] ^= 1 << (bit % 8);
        }
        let mut j = json.clone();
        j["buffers"][0]["uri"] = Value::String(format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&b)
        ));
        let path = out.join(format!("flip-{trial}.gltf"));
        write(&path, &j);
        match scene::load_path(&path, &opts) {
            Ok(s) => {
                loaded += 1;
                assert!(s.len() <= 12 && s.vertices.iter().all(|v| v.is_finite()), "trial {trial}");
            }
            Err(e) => {
                refused += 1;
                let e = e.to_string();
                assert!(!e.contains('\n') && e.contains("meshes[0].primitives[0]"), "trial {trial}: {e}");
            }
        }
    }
    eprintln!("{loaded} loaded, {refused} refused");
    assert_eq!(loaded + refused, 48);
    let _ = std::fs::remove_dir_all(out);
}
