//! The real binary (SPEC §2): `cast` as text and JSON with the assignment's numbers, batch
//! casting from files and stdin, `inspect --format json`, `gen`, exit codes and one-line
//! errors. Every run also checks that nothing panicked.

use crate::support as common;

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

use common::scratch;
use serde_json::Value;

/// A finished run of the binary.
struct Run {
    code: i32,
    stdout: String,
    stderr: String,
}

fn trisect(args: &[&str], stdin: Option<&str>) -> Run {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_trisect"));
    cmd.args(args).stdin(if stdin.is_some() { Stdio::piped() } else { Stdio::null() });
    cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).env("RUST_BACKTRACE", "1");
    let mut child = cmd.spawn().expect("the binary runs");
    if let Some(input) = stdin {
        // The binary may exit before reading (a usage error): a broken pipe is fine.
        let _ = child.stdin.take().unwrap().write_all(input.as_bytes());
    }
    let Output { status, stdout, stderr } = child.wait_with_output().unwrap();
    let run = Run {
        code: status.code().expect("exited, not killed by a signal"),
        stdout: String::from_utf8(stdout).expect("stdout is UTF-8"),
        stderr: String::from_utf8(stderr).expect("stderr is UTF-8"),
    };
    for bad in ["panicked", "stack backtrace", "RUST_BACKTRACE"] {
        assert!(!run.stderr.contains(bad), "trisect {args:?} panicked:\n{}", run.stderr);
    }
    run
}

/// Runs and expects success.
fn ok(args: &[&str]) -> Run {
    let r = trisect(args, None);
    assert_eq!(r.code, 0, "trisect {args:?}: {}", r.stderr);
    r
}

/// Runs and expects exit code `code` with a single line on stderr starting `trisect: `.
fn fails(args: &[&str], stdin: Option<&str>, code: i32) -> String {
    let r = trisect(args, stdin);
    assert_eq!(r.code, code, "trisect {args:?}: stdout {:?} stderr {:?}", r.stdout, r.stderr);
    let line = r.stderr.strip_suffix('\n').unwrap_or(&r.stderr);
    assert!(!line.contains('\n'), "trisect {args:?}: the error is not one line:\n{}", r.stderr);
    assert!(line.starts_with("trisect: "), "trisect {args:?}: {line}");
    assert!(r.stdout.is_empty(), "trisect {args:?}: printed before failing: {}", r.stdout);
    line.to_string()
}

fn json(r: &Run) -> Value {
    serde_json::from_str(&r.stdout).unwrap_or_else(|e| panic!("not JSON ({e}):\n{}", r.stdout))
}

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/invalid").join(name)
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn nums(v: &Value) -> Vec<f64> {
    v.as_array().unwrap_or_else(|| panic!("not an array: {v}")).iter().map(num).collect()
}

/// The numbers in a text line, in order (`-4`, `0.125`, `1e-20`, …).
fn numbers_in(line: &str) -> Vec<f64> {
    line.split(|c: char| !(c.is_ascii_digit() || matches!(c, '-' | '.' | 'e')))
        .filter_map(|w| w.parse::<f64>().ok())
        .collect()
}

#[test]
fn cast_reports_the_assignment_system_as_text() {
    let r = ok(&["cast", "@assignment", "--origin", "0,-3,2", "--dir", "4,4,1"]);
    let lines: Vec<&str> = r.stdout.lines().collect();
    // The three rows of [A | b] are the lines drawn with ┌ │ └.
    let rows: Vec<Vec<f64>> = lines
        .iter()
        .filter(|l| ["┌", "│", "└"].iter().any(|b| l.trim_start().starts_with(b)))
        .map(|l| numbers_in(l))
        .collect();
    assert_eq!(
        rows,
        vec![vec![-4.0, -2.0, 4.0, -2.0], vec![0.0, -4.0, 4.0, 1.0], vec![0.0, 0.0, 1.0, -1.0]],
        "{}",
        r.stdout
    );
    let solution = lines.iter().find(|l| l.starts_with("solution")).expect("a solution line");
    assert!(
        solution.contains("β = 0.125") && solution.contains("γ = -1.25") && solution.contains("t = -1 "),
        "{solution}"
    );
    let result = lines.iter().find(|l| l.starts_with("result")).unwrap();
    assert!(result.contains("MISS") && result.contains("γ < 0"), "{result}");
    assert!(r.stdout.contains("a = (-2, -2, 1)") && r.stdout.contains("c = (0, 2, 1)"));
    assert!(r.stdout.contains("det A      16"), "{}", r.stdout);
    assert!(r.stderr.is_empty(), "{}", r.stderr);
}

#[test]
fn cast_json_has_the_spec_keys_and_numbers() {
    let r = ok(&["cast", "@assignment", "--origin", "0,-3,2", "--dir", "4,4,1", "--format", "json"]);
    let j = json(&r);
    assert_eq!(nums(&j["ray"]["origin"]), [0.0, -3.0, 2.0]);
    assert_eq!(nums(&j["ray"]["direction"]), [4.0, 4.0, 1.0]);
    assert_eq!(j["hit"], false);
    let t = &j["triangle"];
    for (key, want) in [("index", 0), ("node", 0), ("mesh", 0), ("primitive", 0), ("local", 0)] {
        assert_eq!(t[key], want, "triangle.{key}");
    }
    let v: Vec<Vec<f64>> = t["vertices"].as_array().unwrap().iter().map(nums).collect();
    assert_eq!(v, [[-2.0, -2.0, 1.0], [2.0, -2.0, 1.0], [0.0, 2.0, 1.0]]);
    let s = &j["system"];
    let a: Vec<Vec<f64>> = s["A"].as_array().unwrap().iter().map(nums).collect();
    assert_eq!(a, [[-4.0, -2.0, 4.0], [0.0, -4.0, 4.0], [0.0, 0.0, 1.0]], "A is row-major");
    assert_eq!(nums(&s["b"]), [-2.0, 1.0, -1.0]);
    assert_eq!((num(&s["det"]), num(&s["beta"]), num(&s["gamma"]), num(&s["t"])), (16.0, 0.125, -1.25, -1.0));
    assert_eq!(s["singular"], false);
    let c = &j["conditions"];
    assert_eq!(
        (&c["beta"], &c["gamma"], &c["sum"], &c["t"]),
        (&Value::Bool(true), &Value::Bool(false), &Value::Bool(true), &Value::Bool(false))
    );
    assert_eq!(nums(&j["point"]), [-4.0, -7.0, 1.0]);
    let steps = j["steps"].as_array().unwrap();
    let ops: Vec<&str> = steps.iter().map(|s| s["op"].as_str().unwrap()).collect();
    assert_eq!(ops, ["pivot", "pivot", "pivot", "back_substitute", "back_substitute", "back_substitute"]);
    let back: Vec<(&str, f64)> =
        steps[3..].iter().map(|s| (s["variable"].as_str().unwrap(), num(&s["value"]))).collect();
    assert_eq!(back, [("t", -1.0), ("gamma", -1.25), ("beta", 0.125)]);
}

#[test]
fn cast_straight_down_hits() {
    let r = ok(&["cast", "@assignment", "--origin", "0,0,5", "--dir", "0,0,-1", "--format", "json"]);
    let j = json(&r);
    assert_eq!(j["hit"], true);
    let s = &j["system"];
    assert_eq!((num(&s["beta"]), num(&s["gamma"]), num(&s["t"])), (0.25, 0.5, 4.0));
    assert_eq!(nums(&j["point"]), [0.0, 0.0, 1.0]);
    assert_eq!(j["conditions"]["t"], true);
    let text = ok(&["cast", "@assignment", "--origin", "0,0,5", "--dir", "0,0,-1"]).stdout;
    assert!(text.lines().any(|l| l.starts_with("result") && l.contains("HIT")), "{text}");
    assert!(text.contains("β = 0.25") && text.contains("γ = 0.5") && text.contains("t = 4 "), "{text}");
}

#[test]
fn cast_json_records_swaps_and_eliminations() {
    let dir = scratch("cli-cube");
    let cube = dir.join("cube.glb");
    ok(&["gen", "cube", "--out", cube.to_str().unwrap()]);
    let j = json(&ok(&[
        "cast",
        cube.to_str().unwrap(),
        "--origin",
        "3,0.1,0.2",
        "--dir",
        "-1,0,0",
        "--format",
        "json",
    ]));
    assert_eq!(j["hit"], true);
    assert_eq!(num(&j["system"]["t"]), 2.5);
    let steps = j["steps"].as_array().unwrap();
    let swap = steps.iter().find(|s| s["op"] == "swap").expect("a side face needs a row swap");
    assert_eq!(swap["rows"], serde_json::json!([0, 1]));
    assert_eq!(swap["labels"], serde_json::json!([2, 1, 3]));
    let elim = steps.iter().find(|s| s["op"] == "eliminate").expect("an elimination");
    assert!(elim["multiplier"].is_number() && elim["target"].is_number() && elim["matrix"].is_array());
    // A miss with no focus triangle: "triangle" and "system" are null (SPEC §2).
    let j = json(&ok(&[
        "cast",
        cube.to_str().unwrap(),
        "--origin",
        "3,3,3",
        "--dir",
        "1,0,0",
        "--format",
        "json",
    ]));
    assert_eq!(j["hit"], false);
    assert!(j["triangle"].is_null() && j["system"].is_null() && j["closest"].is_null(), "{j}");
    assert_eq!(j["steps"], serde_json::json!([]));
    // With --triangle the miss is explained on that triangle.
    let j = json(&ok(&[
        "cast",
        cube.to_str().unwrap(),
        "--origin",
        "3,3,3",
        "--dir",
        "1,0,0",
        "--triangle",
        "5",
        "--format",
        "json",
    ]));
    assert_eq!((j["hit"].as_bool(), j["triangle"]["index"].as_u64()), (Some(false), Some(5)));
    assert!(j["system"]["A"].is_array());
}

#[test]
fn assignment_rules_accept_a_triangle_behind_the_ray() {
    let args = ["cast", "@assignment", "--origin", "0,0,5", "--dir", "0,0,1", "--format", "json"];
    let j = json(&ok(&args));
    assert_eq!(j["hit"], false);
    assert!(j["closest"].is_null());
    let mut with = args.to_vec();
    with.push("--assignment-rules");
    let j = json(&ok(&with));
    assert_eq!(j["hit"], true);
    assert_eq!(num(&j["closest"]["t"]), -4.0);
    assert_eq!(j["conditions"]["t"], false);
}

#[test]
fn exit_codes_and_one_line_errors() {
    // 2: bad usage.
    let e = fails(&["cast", "@assignment", "--origin", "0,0,5", "--dir", "0,0,0"], None, 2);
    assert!(e.contains("zero"), "{e}");
    let e = fails(&["cast", "@assignment", "--origin", "0,0,5", "--dir", "1,2"], None, 2);
    assert_eq!(e, "trisect: invalid value '1,2' for '--dir <X,Y,Z>': expected three numbers X,Y,Z");
    let e =
        fails(&["cast", "@assignment", "--origin", "0,0,5", "--dir", "0,0,-1", "--format", "yaml"], None, 2);
    // clap refuses it and lists the formats.
    assert!(e.contains("'yaml' for '--format") && e.contains("possible values: text, json"), "{e}");
    let e = fails(&["cast", "@assignment", "--rays", "-", "--format", "text"], Some("0 0 5 0 0 -1\n"), 2);
    assert!(e.contains("--format text"), "{e}");
    let e = fails(&["inspect", "@assignment", "--format", "yaml"], None, 2);
    assert!(e.contains("yaml"), "{e}");
    fails(&["cast", "@assignment", "--origin", "0,0,5"], None, 2);
    fails(&["cast", "@assignment", "--bogus"], None, 2);
    fails(&["cast", "@assignment", "--origin", "0,0,5", "--dir", "0,0,-1", "--triangle", "7"], None, 2);
    fails(&["cast", "@assignment", "--rays", "-", "--threads", "0"], Some("0 0 5 0 0 -1\n"), 2);

    // 1: the scene cannot be loaded; the message names the file and the element.
    let bad = fixture("index_out_of_range.gltf");
    let bad = bad.to_str().unwrap();
    for cmd in [
        vec!["cast", bad, "--origin", "0,0,5", "--dir", "0,0,-1"],
        vec!["inspect", bad],
        vec!["cast", bad, "--rays", "-"],
    ] {
        let e = fails(&cmd, Some("0 0 5 0 0 -1\n"), 1);
        assert_eq!(
            e,
            format!(
                "trisect: {bad}: meshes[0].primitives[0].indices: index 9000 (at position 2) out of range for 3 vertices"
            )
        );
    }
    let e = fails(&["inspect", "no/such/scene.glb"], None, 1);
    assert!(e.starts_with("trisect: no/such/scene.glb: "), "{e}");
    let e = fails(&["inspect", "@nothing"], None, 1);
    assert!(e.contains("@nothing") && e.contains("@assignment"), "{e}");
    // Refused URIs are load errors too; allowed with the flag.
    let parent = fixture("uri_parent.gltf");
    let e = fails(&["inspect", parent.to_str().unwrap()], None, 1);
    assert!(e.contains("outside the asset's folder"), "{e}");
    let j = json(&ok(&["inspect", parent.to_str().unwrap(), "--allow-outside-uris", "--format", "json"]));
    assert_eq!(j["triangles"], 1);
}

#[test]
fn malformed_rays_files_name_the_line_and_print_nothing() {
    let dir = scratch("cli-rays-bad");
    let file = dir.join("rays.txt");
    std::fs::write(&file, "# header\n0 0 5 0 0 -1\n\n0 0 5 0 0\n").unwrap();
    let e = fails(&["cast", "@assignment", "--rays", file.to_str().unwrap()], None, 2);
    assert_eq!(e, format!("trisect: {}:4: expected 6 numbers (ox oy oz dx dy dz), found 5", file.display()));
    let e = fails(&["cast", "@assignment", "--rays", "-"], Some("0 0 5 0 0 -1\n1 2 x 0 0 1\n"), 2);
    assert!(e.starts_with("trisect: stdin:2: 'x' is not a number"), "{e}");
    let e = fails(&["cast", "@assignment", "--rays", "-"], Some("0 0 5 0 0 0\n"), 2);
    assert!(e.starts_with("trisect: stdin:1: ") && e.contains("zero"), "{e}");
    let e = fails(&["cast", "@assignment", "--rays", dir.join("missing.txt").to_str().unwrap()], None, 2);
    assert!(e.contains("missing.txt"), "{e}");
}

/// Seeded rays around a scene, as a rays file (mixed separators, comments, blank lines).
fn rays_text(n: usize, seed: u64) -> String {
    let mut rng = common::Rng::new(seed);
    let mut s = String::from("# origin direction\n");
    for i in 0..n {
        let o = rng.vec_signed() * 3.0;
        let target = rng.vec_signed() * 0.8;
        let d = (target - o) * (0.5 + rng.f64());
        if i % 7 == 0 {
            s.push_str("\n# a comment line\n");
        }
        let sep = if i % 2 == 0 { " " } else { ", " };
        let v = [o.x, o.y, o.z, d.x, d.y, d.z].map(|x| x.to_string());
        s.push_str(&v.join(sep));
        s.push('\n');
    }
    s
}

fn rays_of(text: &str) -> Vec<[String; 2]> {
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            let v: Vec<&str> = l.split([' ', ',']).filter(|w| !w.is_empty()).collect();
            [v[..3].join(","), v[3..].join(",")]
        })
        .collect()
}

#[test]
fn batch_output_is_in_input_order_and_equals_single_casts() {
    let dir = scratch("cli-batch");
    let scene = dir.join("ico.glb");
    ok(&["gen", "icosphere", "--subdivisions", "2", "--radius", "0.7", "--out", scene.to_str().unwrap()]);
    let scene = scene.to_str().unwrap();
    let text = rays_text(60, 11);
    let file = dir.join("rays.txt");
    std::fs::write(&file, &text).unwrap();
    let from_file = ok(&["cast", scene, "--rays", file.to_str().unwrap()]).stdout;
    let from_stdin = trisect(&["cast", scene, "--rays", "-", "--format", "jsonl"], Some(&text));
    assert_eq!(from_stdin.code, 0, "{}", from_stdin.stderr);
    assert_eq!(from_file, from_stdin.stdout, "file and stdin give the same output");
    let rays = rays_of(&text);
    let lines: Vec<Value> = from_file.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), rays.len());
    let mut hits = 0;
    for (k, (line, [o, d])) in lines.iter().zip(&rays).enumerate() {
        let single = json(&ok(&["cast", scene, "--origin", o, "--dir", d, "--format", "json"]));
        let closest = &single["closest"];
        assert_eq!(line["hit"], !closest.is_null(), "ray {k}: {line} vs {closest}");
        if closest.is_null() {
            assert!(line["triangle"].is_null() && line["t"].is_null() && line["point"].is_null());
            continue;
        }
        hits += 1;
        for key in ["triangle", "t", "beta", "gamma"] {
            assert_eq!(num(&line[key]), num(&closest[key]), "ray {k}: {key}");
        }
        assert_eq!(nums(&line["point"]), nums(&single["point"]), "ray {k}");
    }
    assert!(hits > 15 && hits < rays.len(), "{hits} hits of {}", rays.len());

    // CSV: a header and the same rows; summary: the totals.
    let csv = ok(&["cast", scene, "--rays", file.to_str().unwrap(), "--format", "csv"]).stdout;
    let mut rows = csv.lines();
    assert_eq!(rows.next(), Some("ray,hit,triangle,t,beta,gamma,px,py,pz"));
    for (k, (row, line)) in rows.zip(&lines).enumerate() {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells[0], k.to_string());
        assert_eq!(cells[1] == "1", line["hit"] == true, "row {k}: {row}");
        if line["hit"] == true {
            assert_eq!(cells[3].parse::<f64>().unwrap(), num(&line["t"]), "row {k}");
        }
    }
    let summary = ok(&["cast", scene, "--rays", file.to_str().unwrap(), "--format", "summary"]).stdout;
    let field = |name: &str| -> f64 {
        let l = summary.lines().find(|l| l.split_whitespace().next() == Some(name)).unwrap();
        l.split_whitespace().nth(1).unwrap().parse().unwrap()
    };
    assert_eq!(field("rays"), rays.len() as f64);
    assert_eq!(field("hits"), hits as f64);
    let sum_t: f64 = lines.iter().filter(|l| l["hit"] == true).map(|l| num(&l["t"])).sum();
    assert!((field("sum_t") - sum_t).abs() <= 1e-12 * sum_t.abs(), "{} vs {sum_t}", field("sum_t"));
    assert_eq!(field("triangles"), 320.0);
}

#[test]
fn thread_count_does_not_change_the_output() {
    let dir = scratch("cli-threads");
    let scene = dir.join("soup.glb");
    ok(&["gen", "soup", "--count", "5000", "--triangle-size", "0.05", "--out", scene.to_str().unwrap()]);
    let scene = scene.to_str().unwrap();
    // Enough rays for several parallel chunks.
    let text = rays_text(20_000, 5);
    let file = dir.join("rays.txt");
    std::fs::write(&file, &text).unwrap();
    for format in ["jsonl", "csv"] {
        let one =
            ok(&["cast", scene, "--rays", file.to_str().unwrap(), "--format", format, "--threads", "1"])
                .stdout;
        let three =
            ok(&["cast", scene, "--rays", file.to_str().unwrap(), "--format", format, "--threads", "3"])
                .stdout;
        let all = ok(&["cast", scene, "--rays", file.to_str().unwrap(), "--format", format]).stdout;
        assert!(one == all && three == all, "{format}: output depends on the thread count");
        assert!(all.lines().count() >= 20_000);
        assert!(all.contains("true") || all.contains(",1,"), "{format}: no hits at all");
    }
}

#[test]
fn inspect_json_has_the_spec_keys() {
    let j = json(&ok(&["inspect", "@assignment", "--format", "json"]));
    for key in ["triangles", "bounds", "scene", "scenes", "nodes", "meshes", "cameras", "warnings"] {
        assert!(j.get(key).is_some(), "inspect --format json lacks {key}: {j}");
    }
    assert_eq!(j["triangles"], 1);
    assert_eq!(nums(&j["bounds"]["min"]), [-2.0, -2.0, 1.0]);
    assert_eq!(nums(&j["bounds"]["max"]), [2.0, 2.0, 1.0]);
    assert_eq!(j["scene"], 0);
    assert!(j["warnings"].as_array().unwrap().is_empty());
    assert!(j["nodes"].as_array().unwrap().len() == 1 && j["meshes"].as_array().unwrap().len() == 1);

    // Warnings are strings, one per thing skipped.
    let j = json(&ok(&["inspect", fixture("shared_child.gltf").to_str().unwrap(), "--format", "json"]));
    let w = j["warnings"].as_array().unwrap();
    assert_eq!(w.len(), 1);
    assert!(w[0].as_str().unwrap().contains("child of both"));
    // Text and Markdown forms work too.
    let text = ok(&["inspect", "@assignment"]).stdout;
    assert!(text.contains("triangles   1"), "{text}");
    assert!(ok(&["inspect", "@assignment", "--format", "markdown"]).stdout.starts_with("# @assignment"));
}

#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn inspect_follows_the_corpus() {
    let Some(dir) = common::samples_dir() else { return };
    let path = dir.join("MultipleScenes/glTF/MultipleScenes.gltf");
    let path = path.to_str().unwrap();
    let j = json(&ok(&["inspect", path, "--format", "json"]));
    assert_eq!((j["scene"].as_u64(), j["triangles"].as_u64()), (Some(1), Some(2)));
    assert_eq!(j["scenes"].as_array().unwrap().len(), 2);
    let j = json(&ok(&["inspect", path, "--scene", "0", "--format", "json"]));
    assert_eq!((j["scene"].as_u64(), j["triangles"].as_u64()), (Some(0), Some(1)));
    let modes = dir.join("MeshPrimitiveModes/glTF/MeshPrimitiveModes.gltf");
    let j = json(&ok(&["inspect", modes.to_str().unwrap(), "--format", "json"]));
    assert_eq!(j["triangles"], 16);
    assert_eq!(j["warnings"].as_array().unwrap().len(), 4);
    let cams = dir.join("Cameras/glTF/Cameras.gltf");
    let j = json(&ok(&["inspect", cams.to_str().unwrap(), "--format", "json"]));
    assert_eq!(j["cameras"].as_array().unwrap().len(), 2);
    // Where the cameras are, and the node tree the scene panel shows.
    assert_eq!(j["cameras"][1]["node"], 2);
    assert_eq!(nums(&j["cameras"][1]["eye"]), [0.5, 0.5, 3.0]);
    assert_eq!(nums(&j["cameras"][0]["forward"]), [0.0, 0.0, -1.0]);
    assert_eq!(j["order"], serde_json::json!([0, 1, 2]));
    assert_eq!((j["nodes"][0]["depth"].as_u64(), j["nodes"][0]["primitives"].as_u64()), (Some(0), Some(1)));
    assert_eq!(j["nodes"][0]["first_triangle"], 0);
}

#[test]
fn gen_writes_files_that_inspect_reads_back() {
    let dir = scratch("cli-gen");
    // The world triangles each kind documents (nested: two icospheres of 80 and three cubes).
    let cases: [(&[&str], &str, u64); 5] = [
        (&["gen", "cube"], "cube.glb", 12),
        (&["gen", "cube"], "cube.gltf", 12),
        (&["gen", "icosphere", "--subdivisions", "3"], "ico.glb", 1280),
        (&["gen", "terrain", "--cells", "10"], "terrain.gltf", 200),
        (&["gen", "nested", "--separate-bin"], "nested.gltf", 2 * 80 + 3 * 12),
    ];
    for (args, file, want) in cases {
        let out = dir.join(file);
        let _ = std::fs::remove_file(&out);
        let mut a = args.to_vec();
        a.extend(["--out", out.to_str().unwrap()]);
        let r = ok(&a);
        assert!(r.stdout.is_empty(), "gen writes the file, not stdout");
        assert!(r.stderr.starts_with(&format!("wrote {}", out.display())), "{}", r.stderr);
        let j = json(&ok(&["inspect", out.to_str().unwrap(), "--format", "json"]));
        assert_eq!(j["triangles"].as_u64(), Some(want), "{file}");
        assert!(j["warnings"].as_array().unwrap().is_empty(), "{file}: {}", j["warnings"]);
    }
    assert!(dir.join("nested.bin").is_file(), "--separate-bin writes nested.bin");
    let e = fails(&["gen", "cube", "--out", dir.join("cube.txt").to_str().unwrap()], None, 2);
    assert!(e.contains(".glb or .gltf"), "{e}");
}

/// `gen` never replaces a file unless `--force` says so (nor the .bin of a separate-bin
/// .gltf), and leaves no temporary files either way.
#[test]
fn gen_refuses_to_replace_files_without_force() {
    let dir = scratch("cli-gen-force");
    for (file, extra) in [("cube.glb", None), ("nested.gltf", Some("--separate-bin"))] {
        let out = dir.join(file);
        let out_s = out.to_str().unwrap();
        std::fs::write(&out, b"precious").unwrap();
        let mut args = vec!["gen", "cube", "--out", out_s];
        args.extend(extra);
        let e = fails(&args, None, 2);
        assert!(e.contains("exists: not replaced (pass --force to replace it)"), "{e}");
        assert_eq!(std::fs::read(&out).unwrap(), b"precious");
        args.push("--force");
        ok(&args);
        assert_ne!(std::fs::read(&out).unwrap(), b"precious");
    }
    // Only the .bin of a separate-bin .gltf exists: refused before anything is written.
    let (gltf, bin) = (dir.join("lone.gltf"), dir.join("lone.bin"));
    std::fs::write(&bin, b"precious").unwrap();
    fails(&["gen", "cube", "--separate-bin", "--out", gltf.to_str().unwrap()], None, 2);
    assert!(!gltf.exists());
    assert_eq!(std::fs::read(&bin).unwrap(), b"precious");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["cube.glb", "lone.bin", "nested.bin", "nested.gltf"], "no temporary files are left");
}

/// Every writer that replaces a file (gen --force, script --update, :export!) writes a new
/// file and renames it into place, never truncating the old one: a second hard link to the
/// old file keeps the old bytes.
#[test]
fn replacing_a_file_never_rewrites_it_in_place() {
    let dir = scratch("cli-replace");
    let keys_export = format!(":export! {}<Enter>", dir.join("notes.md").display());
    let update = dir.join("start.snap");
    let update_s = update.to_str().unwrap().to_string();
    let cube = dir.join("cube.glb");
    let cube_s = cube.to_str().unwrap().to_string();
    let runs: [(&PathBuf, Vec<&str>); 3] = [
        (&cube, vec!["gen", "cube", "--force", "--out", &cube_s]),
        (&update, vec!["script", "@assignment", "--keys", "<dump>", "--update", &update_s]),
        (&dir.join("notes.md"), vec!["script", "@assignment", "--keys", &keys_export]),
    ];
    for (target, args) in &runs {
        std::fs::write(target, b"old").unwrap();
        let other = target.with_extension("link");
        let _ = std::fs::remove_file(&other);
        std::fs::hard_link(target, &other).unwrap();
        ok(args);
        assert_ne!(std::fs::read(target).unwrap(), b"old", "{args:?} did not write");
        assert_eq!(std::fs::read(&other).unwrap(), b"old", "{args:?} rewrote the old file in place");
    }
}

#[test]
fn help_and_version_exit_zero() {
    let r = ok(&["--help"]);
    assert!(r.stdout.contains("cast") && r.stdout.contains("inspect"));
    assert!(ok(&["--version"]).stdout.starts_with("trisect "));
    assert!(ok(&["cast", "--help"]).stdout.contains("--rays"));
}

/// The options every command shares may come before the command too, as the README shows.
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn shared_options_go_before_or_after_the_command() {
    let uri = fixture("uri_parent.gltf");
    let uri = uri.to_str().unwrap();
    assert!(fails(&["inspect", uri], None, 1).contains("outside"));
    for args in [["--allow-outside-uris", "inspect", uri], ["inspect", "--allow-outside-uris", uri]] {
        assert!(ok(&args).stdout.contains("triangles"), "{args:?}");
    }
    let Some(dir) = common::samples_dir() else { return };
    let multi = dir.join("MultipleScenes/glTF/MultipleScenes.gltf");
    let multi = multi.to_str().unwrap();
    let a = json(&ok(&["--scene", "0", "inspect", multi, "--format", "json"]));
    let b = json(&ok(&["inspect", multi, "--scene", "0", "--format", "json"]));
    assert_eq!((a["scene"].as_u64(), b["scene"].as_u64()), (Some(0), Some(0)));
    assert_ne!(json(&ok(&["inspect", multi, "--format", "json"]))["scene"].as_u64(), Some(0));
}

/// A rays "file" that never ends a line (here 9 MiB of zero bytes) is refused once a line
/// passes 1 MiB, instead of being read on without bound.
#[test]
fn a_rays_file_without_line_ends_is_refused() {
    let dir = scratch("cli-no-newlines");
    let path = dir.join("zeros.rays");
    std::fs::write(&path, vec![0u8; 9 << 20]).unwrap();
    let e = fails(&["cast", "@assignment", "--rays", path.to_str().unwrap()], None, 2);
    assert!(e.ends_with(":1: a line longer than 1 MiB: not a rays file"), "{e}");
    let _ = std::fs::remove_dir_all(dir);
}

/// Draco streams are decoded in a child process under a memory and CPU limit: the real Box
/// decodes and is hit; a 25-byte stream that claims 10⁹ or 10⁸ faces (which makes the decoder
/// allocate by that count) is one error line naming the primitive for `cast`, and a warning
/// for `inspect`, which still reports the triangles the accessors declare.
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn draco_streams_are_decoded_in_a_jail() {
    use base64::Engine as _;
    let Some(dir) = common::samples_dir() else { return };
    let draco = dir.join("Box/glTF-Draco/Box.gltf");
    let j = json(&ok(&[
        "cast",
        draco.to_str().unwrap(),
        "--origin",
        "0,0,5",
        "--dir",
        "0,0,-1",
        "--format",
        "json",
    ]));
    assert_eq!(j["hit"], true, "{j}");
    let scratch_dir = scratch("draco-jail");
    for faces in [1_000_000_000u64, 100_000_000] {
        // DRACO 2.2, mesh, edgebreaker, no flags; standard traversal; then LEB128 counts.
        let mut stream = b"DRACO".to_vec();
        stream.extend([2, 2, 1, 1, 0, 0, 0]);
        let leb = |mut v: u64, out: &mut Vec<u8>| loop {
            let b = (v & 0x7f) as u8;
            v >>= 7;
            if v == 0 {
                out.push(b);
                break;
            }
            out.push(b | 0x80);
        };
        leb(3, &mut stream); // vertices
        leb(faces, &mut stream);
        stream.extend([0]);
        for _ in 0..4 {
            leb(0, &mut stream);
        }
        stream.extend([0, 1, 0]);
        let gltf = serde_json::json!({"asset": {"version": "2.0"},
            "extensionsUsed": ["KHR_draco_mesh_compression"], "extensionsRequired": ["KHR_draco_mesh_compression"],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1,
                "extensions": {"KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": 0}}}}]}],
            "nodes": [{"mesh": 0}],
            "accessors": [{"componentType": 5126, "count": 3, "type": "VEC3"}, {"componentType": 5123, "count": 3, "type": "SCALAR"}],
            "bufferViews": [{"buffer": 0, "byteLength": stream.len()}],
            "buffers": [{"byteLength": stream.len(), "uri": format!("data:application/octet-stream;base64,{}",
                base64::engine::general_purpose::STANDARD.encode(&stream))}]});
        let path = scratch_dir.join(format!("hostile-{faces}.gltf"));
        std::fs::write(&path, gltf.to_string()).unwrap();
        let p = path.to_str().unwrap();
        let t0 = std::time::Instant::now();
        let e = fails(&["cast", p, "--origin", "0,0,5", "--dir", "0,0,-1"], None, 1);
        eprintln!("{faces} faces: refused in {:?}", t0.elapsed());
        assert!(e.contains("meshes[0].primitives[0]: KHR_draco_mesh_compression: "), "{e}");
        assert!(!e.trim_end().contains('\n'), "one line: {e}");
        let text = ok(&["inspect", p]).stdout;
        assert!(text.contains("and 1 more that primitives not decoded declare"), "{text}");
        assert!(text.contains("KHR_draco_mesh_compression: not decoded; 1 triangle declared"), "{text}");
    }
    let _ = std::fs::remove_dir_all(scratch_dir);
}

/// A reader that stops early (`trisect … | head -1`) is not a failure: every command that
/// writes to stdout ends quietly with 0 when the pipe closes (once `trisect: stdout: Broken
/// pipe`, exit 1; `script --check`'s diff panicked in `print!`).
#[test]
fn a_closed_pipe_ends_quietly() {
    use std::io::{BufRead, BufReader};
    let dir = scratch("pipe");
    let rays = dir.join("rays.txt");
    let mut text = String::new();
    for i in 0..200_000 {
        let x = (i % 997) as f64 / 997.0 - 0.5;
        text.push_str(&format!("{x} 0.1 5 0 0 -1\n"));
    }
    std::fs::write(&rays, text).unwrap();
    let rays = rays.display().to_string();
    for args in [
        vec!["cast", "@assignment", "--rays", rays.as_str()],
        vec!["cast", "@assignment", "--rays", rays.as_str(), "--format", "csv"],
        vec!["script", "@assignment", "--keys", &"<Left><dump>".repeat(400), "--size", "200x60"],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_trisect"))
            .args(&args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut first = String::new();
        BufReader::new(child.stdout.take().unwrap()).read_line(&mut first).unwrap();
        assert!(!first.is_empty(), "{args:?}: a first line");
        // The reader is dropped: the pipe is closed with most of the output unwritten.
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
        assert!(stderr.is_empty(), "{args:?} wrote to stderr: {stderr}");
    }
}

/// A mistyped subcommand gets a suggestion instead of "cannot open" (`trisect insepct`); a
/// word far from every subcommand, or a real file of that name, does not.
#[test]
fn a_mistyped_subcommand_is_suggested() {
    for (typo, want) in [("insepct", "inspect"), ("scirpt", "script"), ("cats", "cast")] {
        let e = fails(&[typo], None, 2);
        assert_eq!(e, format!("trisect: {typo}: no such file; did you mean `trisect {want}`?"));
    }
    let e = fails(&["zzzzzzzz"], None, 2);
    assert!(!e.contains("did you mean"), "{e}");
}

/// Every `--help` ends with examples (the README is not installed with the binary), and every
/// example parses as the command line it shows.
#[test]
fn help_has_examples_that_parse() {
    use clap::Parser;
    use trisect::cli::{self, Cli};
    for (sub, examples) in [
        (None, cli::EXAMPLES),
        (Some("cast"), cli::CAST_EXAMPLES),
        (Some("inspect"), cli::INSPECT_EXAMPLES),
        (Some("gen"), cli::GEN_EXAMPLES),
        (Some("script"), cli::SCRIPT_EXAMPLES),
        (Some("completions"), cli::COMPLETIONS_EXAMPLES),
        (Some("man"), cli::MAN_EXAMPLES),
        (Some("schema"), cli::SCHEMA_EXAMPLES),
    ] {
        let mut args: Vec<&str> = sub.into_iter().collect();
        args.push("--help");
        let help = trisect(&args, None);
        assert_eq!(help.code, 0);
        assert!(help.stdout.contains(examples), "{sub:?} --help shows its examples:\n{}", help.stdout);
        let lines: Vec<&str> = examples.lines().filter(|l| l.trim_start().starts_with("trisect")).collect();
        assert!(lines.len() >= 2, "{sub:?}: {} examples", lines.len());
        for line in lines {
            // The command, before the two spaces that start its explanation and before a
            // redirection or pipe; single quotes group as in a shell.
            let command = line.trim_start().split("  ").next().unwrap();
            let command = command.split(['>', '|']).next().unwrap();
            let mut words = Vec::new();
            for (i, part) in command.split('\'').enumerate() {
                if i % 2 == 1 {
                    words.push(part.to_string());
                } else {
                    words.extend(part.split_whitespace().map(str::to_string));
                }
            }
            if let Err(e) = Cli::try_parse_from(&words) {
                panic!("{line}: {e}");
            }
        }
    }
}

/// A flag that would do nothing is refused, not ignored: `cast --threads` without `--rays`,
/// and the scene-reading options on `gen`.
#[test]
fn flags_that_do_nothing_are_refused() {
    let e =
        fails(&["cast", "@assignment", "--origin", "0,0,5", "--dir", "0,0,-1", "--threads", "2"], None, 2);
    assert!(e.contains("--rays"), "{e}");
    let dir = scratch("gen-flags");
    let out = dir.join("x.glb").display().to_string();
    for flag in [vec!["--scene", "1"], vec!["--allow-outside-uris"], vec!["--max-triangles", "5"]] {
        let mut args = vec!["gen", "cube", "--out", out.as_str()];
        args.extend(flag.iter().copied());
        let e = fails(&args, None, 2);
        assert!(e.contains(&format!("gen: {} does nothing here", flag[0])), "{e}");
        assert!(!std::path::Path::new(&out).exists(), "nothing written");
    }
}

/// `-` is stdin where a file is read: a scene for `inspect`, `cast` and `script` (a .glb, or
/// a .gltf with embedded buffers), a script for `script --script -`; stdin cannot be two
/// things at once.
#[test]
fn a_dash_reads_stdin() {
    let gltf =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/assignment.gltf")).unwrap();
    let run = trisect(&["inspect", "-", "--format", "json"], Some(&gltf));
    assert_eq!(run.code, 0, "{}", run.stderr);
    let v: Value = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(v["triangles"], 1, "{v}");
    let run =
        trisect(&["cast", "-", "--origin", "0,0,5", "--dir", "0,0,-1", "--format", "json"], Some(&gltf));
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(run.stdout.contains("\"hit\": true"), "{}", run.stdout);
    let run = trisect(
        &["script", "@assignment", "--script", "-", "--format", "json"],
        Some(":ray 0,0,5 0,0,-1<Enter><dump>\n"),
    );
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(run.stdout.contains("\"hit\": true"), "{}", run.stdout);
    let e = fails(&["cast", "-", "--rays", "-"], Some(&gltf), 2);
    assert!(e.contains("cannot both be stdin"), "{e}");
    let e = fails(&["script", "-", "--script", "-"], Some(&gltf), 2);
    assert!(e.contains("cannot both be stdin"), "{e}");
}

/// `trisect completions SHELL` writes a script for each shell clap_complete knows. The bash
/// one is loaded into a real bash and asked to complete: the subcommands, `cast --format`'s
/// values and `gen`'s kinds come back, as `--help` lists them.
#[test]
fn completions_complete_in_bash() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let r = ok(&["completions", shell]);
        for word in ["cast", "inspect", "script", "completions", "allow-outside-uris", "jsonl"] {
            assert!(r.stdout.contains(word), "{shell}: {word} missing from the completions");
        }
    }
    let e = fails(&["completions", "tcsh"], None, 2);
    assert!(e.contains("possible values: bash"), "{e}");
    let script = ok(&["completions", "bash"]).stdout;
    let dir = scratch("completions");
    let file = dir.join("trisect.bash");
    std::fs::write(&file, script).unwrap();
    let complete = |words: &[&str]| -> Vec<String> {
        let line = words.join(" ");
        let program = format!(
            "source {}; COMP_WORDS=({line}); COMP_CWORD={}; COMP_LINE='{line}'; COMP_POINT=${{#COMP_LINE}}; \
             _trisect trisect \"${{COMP_WORDS[COMP_CWORD]}}\" \"${{COMP_WORDS[COMP_CWORD-1]}}\"; \
             printf '%s\\n' \"${{COMPREPLY[@]}}\"",
            file.display(),
            words.len() - 1
        );
        let out = Command::new("bash").arg("-c").arg(&program).output().expect("bash runs");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let mut got: Vec<String> = String::from_utf8(out.stdout)
            .unwrap()
            .lines()
            .filter(|l| !l.is_empty())
            .map(str::to_string)
            .collect();
        got.sort();
        got
    };
    let subs = complete(&["trisect", "''"]);
    for sub in ["cast", "completions", "gen", "inspect", "man", "script"] {
        assert!(subs.iter().any(|w| w == sub), "trisect <Tab> offers {sub}: {subs:?}");
    }
    assert_eq!(
        complete(&["trisect", "cast", "x.glb", "--format", "''"]),
        ["csv", "json", "jsonl", "latex", "markdown", "summary", "text"]
    );
    assert_eq!(complete(&["trisect", "gen", "ico"]), ["icosphere"]);
    assert_eq!(complete(&["trisect", "script", "--col"]), ["--color"]);
}

/// `trisect man` prints trisect(1) as roff; `--out-dir` writes it and one page per
/// subcommand, each naming its options; the folder must exist.
#[test]
fn man_pages_describe_every_subcommand() {
    let page = ok(&["man"]).stdout;
    assert!(page.starts_with(".ie") || page.contains(".TH trisect 1"), "{}", &page[..200.min(page.len())]);
    for sub in ["cast", "check", "handout", "inspect", "gen", "script", "completions", "man"] {
        assert!(page.contains(&format!("trisect\\-{sub}")), "trisect(1) lists {sub}");
    }
    let dir = scratch("man");
    let r = ok(&["man", "--out-dir", dir.to_str().unwrap()]);
    assert!(r.stderr.starts_with("wrote 10 man pages"), "{}", r.stderr);
    for (sub, option) in [
        ("cast", "\\-\\-origin"),
        ("inspect", "\\-\\-format"),
        ("gen", "\\-\\-subdivisions"),
        ("handout", "\\-\\-answers"),
        ("script", "\\-\\-check"),
        ("check", "\\-\\-tolerance"),
    ] {
        let text = std::fs::read_to_string(dir.join(format!("trisect-{sub}.1"))).unwrap();
        assert!(text.contains(&format!(".TH trisect-{sub} 1")), "{sub}: {}", &text[..200]);
        assert!(text.contains(option), "trisect-{sub}(1) describes {option}");
        assert!(text.contains("Examples:"), "trisect-{sub}(1) has the examples");
    }
    assert!(ok(&["-q", "man", "--out-dir", dir.to_str().unwrap()]).stderr.is_empty());
    let e = fails(&["man", "--out-dir", dir.join("absent").to_str().unwrap()], None, 2);
    assert!(e.contains("no such folder"), "{e}");
}

/// `--quiet` keeps stderr to errors: `gen`'s and `script --update`'s "wrote" lines and
/// `--check`'s "ok" lines go; a difference is still reported, and errors are still said.
#[test]
fn quiet_keeps_stderr_to_errors() {
    let dir = scratch("quiet");
    let out = dir.join("c.glb").display().to_string();
    assert!(ok(&["gen", "cube", "--out", &out]).stderr.starts_with("wrote "));
    assert_eq!(ok(&["gen", "cube", "--out", &out, "--force", "--quiet"]).stderr, "");
    let snap = dir.join("a.snap").display().to_string();
    let keys = ":ray 0,0,5 0,0,-1<Enter><dump>";
    assert!(
        ok(&["script", "--keys", keys, "--size", "60x20", "--update", &snap]).stderr.starts_with("wrote ")
    );
    assert_eq!(ok(&["script", "-q", "--keys", keys, "--size", "60x20", "--update", &snap]).stderr, "");
    assert!(ok(&["script", "--check", &snap]).stdout.starts_with("ok "));
    let quiet = ok(&["script", "--check", &snap, "--quiet"]);
    assert_eq!((quiet.stdout.as_str(), quiet.stderr.as_str()), ("", ""));
    let text = std::fs::read_to_string(&snap).unwrap();
    std::fs::write(&snap, text.replace("HIT", "MISS")).unwrap();
    let r = trisect(&["-q", "script", "--check", &snap], None);
    assert_eq!(r.code, 1);
    assert!(
        r.stdout.contains("DIFFERS") && r.stdout.contains("checked 1 snapshot: 0 ok, 1 differ"),
        "{}",
        r.stdout
    );
    let e = fails(&["-q", "inspect", &dir.join("absent.glb").display().to_string()], None, 1);
    assert!(e.contains("absent.glb"), "{e}");
}

/// `--size` is the terminal size (script's COLSxROWS) and nothing else: `gen soup` takes
/// `--triangle-size`, and `gen --size` says so.
#[test]
fn size_means_the_terminal_size() {
    let dir = scratch("size");
    let out = dir.join("s.glb").display().to_string();
    let e = fails(&["gen", "soup", "--count", "10", "--size", "0.5", "--out", &out], None, 2);
    assert!(e.contains("--triangle-size"), "{e}");
    assert!(!std::path::Path::new(&out).exists());
    ok(&["gen", "soup", "--count", "10", "--triangle-size", "0.5", "--out", &out]);
    let e = fails(&["script", "--keys", "<dump>", "--size", "0.5"], None, 2);
    assert!(e.contains("COLSxROWS"), "{e}");
}

/// `script` reads a config only when `--config` names one: its moved keys, cell mode and
/// colour depth apply (`--color` still wins); `$TRISECT_CONFIG` and the default place are
/// ignored, a bad `--config` is exit 2 naming the place, and a snapshot takes none.
#[test]
fn script_reads_a_config_only_when_told() {
    let dir = scratch("script-config");
    let good = dir.join("good.toml");
    std::fs::write(&good, "cells = \"ascii\"\ncolor = \"mono\"\n[keys]\n\"ö\" = \"h\"\n").unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[keys]\nq = \"h\"\n").unwrap();
    let config = good.display().to_string();
    let state = |args: &[&str]| -> Value {
        let r = ok(args);
        serde_json::from_str(&r.stdout).unwrap()
    };
    // ö orbits as h did; h does nothing now.
    let moved = state(&["script", "--config", &config, "--keys", "ö<dump>", "--format", "json"]);
    let plain = state(&["script", "--keys", "h<dump>", "--format", "json"]);
    assert_eq!(moved["camera"], plain["camera"]);
    let idle = state(&["script", "--keys", "<dump>", "--format", "json"]);
    let h = state(&["script", "--config", &config, "--keys", "h<dump>", "--format", "json"]);
    assert_eq!(h["camera"], idle["camera"], "h is free under the config");
    assert_ne!(plain["camera"], idle["camera"], "h orbits by default");
    // The cell mode: ASCII pixels, not half blocks.
    let glyphs = ["--size", "60x20", "--format", "ansi"];
    let text = ok(&[&["script", "--config", &config, "--keys", "<dump>"][..], &glyphs].concat()).stdout;
    let default = ok(&[&["script", "--keys", "<dump>"][..], &glyphs].concat()).stdout;
    assert!(default.contains('▀') && !text.contains('▀'), "{text}");
    // The colour depth: mono from the config, truecolor when --color says so.
    let ansi = ok(&["script", "--config", &config, "--keys", "<dump>", "--format", "ansi"]).stdout;
    assert!(!ansi.contains("38;2;"), "mono has no true colour");
    let ansi =
        ok(&["script", "--config", &config, "--keys", "<dump>", "--format", "ansi", "--color", "truecolor"])
            .stdout;
    assert!(ansi.contains("38;2;"), "--color wins over the config");
    // Custom colours: a yellow triangle instead of the blue one.
    let yellow = dir.join("yellow.toml");
    std::fs::write(&yellow, "[colors]\ntriangle = \"#ffff00\"\n").unwrap();
    let triples = |ansi: &str| -> Vec<(u8, u8, u8)> {
        ansi.split("8;2;")
            .skip(1)
            .filter_map(|t| {
                let n: Vec<u8> = t.split(['m', ';']).take(3).filter_map(|x| x.parse().ok()).collect();
                (n.len() == 3).then(|| (n[0], n[1], n[2]))
            })
            .collect()
    };
    let is_yellow = |&(r, g, b): &(u8, u8, u8)| r == g && r > 100 && b == 0;
    let is_blue = |&(r, g, b): &(u8, u8, u8)| b > 100 && u16::from(r) + u16::from(g) < u16::from(b);
    // A ray past the cube: no hit, no focus, every triangle in the triangle colour.
    let cube = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/cube.glb");
    let keys = ":ray 5,5,5 1,0,0<Enter><dump>";
    let stock = triples(&ok(&["script", cube, "--keys", keys, "--format", "ansi"]).stdout);
    let custom = triples(
        &ok(&["script", cube, "--config", yellow.to_str().unwrap(), "--keys", keys, "--format", "ansi"])
            .stdout,
    );
    assert!(stock.iter().any(is_blue) && !stock.iter().any(is_yellow));
    assert!(custom.iter().any(is_yellow) && !custom.iter().any(is_blue));
    // The environment is not a script's business.
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_trisect"));
    let out = cmd
        .args(["script", "--keys", "h<dump>", "--format", "json"])
        .env("TRISECT_CONFIG", &bad)
        .env("XDG_CONFIG_HOME", &dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["camera"], plain["camera"]);
    let e = fails(&["script", "--config", bad.to_str().unwrap(), "--keys", "<dump>"], None, 2);
    assert!(e.contains("bad.toml:2:1: keys.\"q\": q already does \"quit\" here"), "{e}");
    let snap = dir.join("s.snap").display().to_string();
    let e = fails(&["script", "--config", &config, "--keys", "<dump>", "--update", &snap], None, 2);
    assert!(e.contains("--update takes no --config"), "{e}");
}

/// `trisect check`: a student's answers for the assignment's turning ray, computed here by
/// Cramer's rule the way their numpy code would, pass; one wrong β, a wrong verdict and a
/// number where the system is singular are each one line, the first explained by a command;
/// exit 1 on a wrong answer, 2 on a file that cannot be read as answers (#16).
#[test]
fn check_grades_answers() {
    use glam::DVec3;
    let dir = common::scratch("check");
    let (a, b, c, r) = (
        DVec3::new(-2.0, -2.0, 1.0),
        DVec3::new(2.0, -2.0, 1.0),
        DVec3::new(0.0, 2.0, 1.0),
        DVec3::new(0.0, -3.0, 2.0),
    );
    let det = |x: DVec3, y: DVec3, z: DVec3| x.dot(y.cross(z));
    let mut rows = vec!["ox,oy,oz,dx,dy,dz,beta,gamma,t,hit".to_string()];
    let mut jsonl = Vec::new();
    let mut rays = Vec::new();
    let mut answers_only = vec!["beta,gamma,t,hit".to_string()];
    for k in 0..24 {
        let th = (k as f64 * 15.0).to_radians();
        let d = DVec3::new(4.0 * th.cos() + th.sin(), 4.0, th.cos() - 4.0 * th.sin());
        let (e, f, rhs) = (a - b, a - c, a - r);
        let dd = det(e, f, d);
        let (beta, gamma, t) = (det(rhs, f, d) / dd, det(e, rhs, d) / dd, det(e, f, rhs) / dd);
        let hit = beta >= 0.0 && gamma >= 0.0 && beta + gamma <= 1.0;
        rows.push(format!("{},{},{},{},{},{},{beta},{gamma},{t},{hit}", r.x, r.y, r.z, d.x, d.y, d.z));
        jsonl.push(serde_json::json!({"origin": [r.x, r.y, r.z], "direction": [d.x, d.y, d.z], "beta": beta, "gamma": gamma, "t": t, "hit": hit}).to_string());
        rays.push(format!("{} {} {} {} {} {}", r.x, r.y, r.z, d.x, d.y, d.z));
        answers_only.push(format!("{beta},{gamma},{t},{hit}"));
    }
    let write = |name: &str, lines: &[String]| {
        let p = dir.join(name);
        std::fs::write(&p, lines.join("\n") + "\n").unwrap();
        p.display().to_string()
    };
    let csv = write("answers.csv", &rows);
    let out = ok(&["check", &csv, "--assignment-rules"]).stdout;
    assert_eq!(out, "checked 24 answers: 24 right, 0 wrong (tolerance 1e-9, assignment rules)\n");
    ok(&["check", &write("answers.jsonl", &jsonl), "--assignment-rules"]);
    ok(&[
        "check",
        &write("only.csv", &answers_only),
        "--rays",
        &write("rays.txt", &rays),
        "--assignment-rules",
    ]);
    let piped = trisect(&["check", "-", "--assignment-rules"], Some(&(rows.join("\n") + "\n")));
    assert_eq!(piped.code, 0, "{}", piped.stderr);
    // Behind r (t = −4) but inside: a hit by the assignment's rules, a miss by the standard
    // ones, which the answer's "true" then gets wrong.
    let behind = [rows[0].clone(), "0,0,5,0,0,1,0.25,0.5,-4,true".to_string()];
    let behind = write("behind.csv", &behind);
    ok(&["check", &behind, "--assignment-rules"]);
    let standard = trisect(&["check", &behind], None);
    assert_eq!(standard.code, 1, "{}", standard.stdout);
    assert!(standard.stdout.contains("the verdict is MISS — t < 0"), "{}", standard.stdout);

    // Break three answers: β off by 0.01, a verdict flipped, a number where d ∥ plane.
    let mut broken = rows.clone();
    let cells = |row: &str| row.split(',').map(str::to_string).collect::<Vec<_>>();
    let mut r7 = cells(&broken[7]);
    r7[6] = (r7[6].parse::<f64>().unwrap() + 0.01).to_string();
    broken[7] = r7.join(",");
    let mut r10 = cells(&broken[10]);
    r10[9] = if r10[9] == "true" { "false".into() } else { "true".into() };
    broken[10] = r10.join(",");
    let r = trisect(&["check", &write("broken.csv", &broken), "--assignment-rules"], None);
    assert_eq!(r.code, 1, "{}", r.stdout);
    let wrong: Vec<&str> = r.stdout.lines().filter(|l| l.starts_with("wrong")).collect();
    assert_eq!(wrong.len(), 2, "{}", r.stdout);
    assert!(
        wrong[0].starts_with("wrong   line 8: r (0, -3, 2)")
            && wrong[0].contains("the answer says")
            && wrong[0].contains("off by 1.000e-2"),
        "{}",
        wrong[0]
    );
    assert!(wrong[1].starts_with("wrong   line 11:") && wrong[1].contains("the verdict is "), "{}", wrong[1]);
    assert!(r.stdout.contains("checked 24 answers: 22 right, 2 wrong"), "{}", r.stdout);
    assert!(
        r.stdout.contains("explained step by step: trisect cast @assignment --origin 0,-3,2 --dir "),
        "{}",
        r.stdout
    );
    assert_eq!(r.stderr, "trisect: 2 of 24 answers wrong\n");
    // A ray parallel to the plane: no single β; "nan" is right, a number is wrong.
    let parallel =
        ["ox,oy,oz,dx,dy,dz,beta,gamma,t,hit".to_string(), "0,0,5,1,0,0,nan,nan,nan,false".to_string()];
    ok(&["check", &write("parallel.csv", &parallel)]);
    let said = ["ox,oy,oz,dx,dy,dz,beta,hit".to_string(), "0,0,5,1,0,0,0.5,false".to_string()];
    let r = trisect(&["check", &write("said.csv", &said)], None);
    assert!(
        r.code == 1 && r.stdout.contains("β has no single value (the system is singular"),
        "{}",
        r.stdout
    );
    // Files that are not answers: one line, where and why, exit 2.
    let e = fails(&["check", &write("bad.csv", &["beta,gamma".to_string(), "0.1,zz".to_string()])], None, 2);
    assert!(e.ends_with("bad.csv:2: gamma: 'zz' is not a number"), "{e}");
    let e = fails(&["check", &write("norays.csv", &answers_only)], None, 2);
    assert!(e.contains("does not give every ray") && e.contains("give --rays FILE"), "{e}");
    let e = fails(&["check", &csv, "--rays", &write("rays.txt", &rays)], None, 2);
    assert!(e.contains("gives its own rays; drop --rays"), "{e}");
    let e = fails(
        &["check", &write("few.csv", &answers_only[..5]), "--rays", &write("rays.txt", &rays)],
        None,
        2,
    );
    assert!(e.contains("4 answers for 24 rays"), "{e}");
}

/// `gen triangle` writes the typed triangle as a file would hold it (f32), and the
/// walkthrough of a ray at it says why it cannot show exact fractions; bad vertices are one
/// error line each.
#[test]
fn gen_triangle_writes_the_vertices_as_f32_and_the_walkthrough_says_so() {
    let dir = scratch("cli-gen-triangle");
    let out = dir.join("t.gltf");
    let path = out.to_str().unwrap();
    ok(&["gen", "triangle", "--vertices", "0.1,0,0 1,0,0 0,1,1/2", "--out", path]);
    let md = ok(&["cast", path, "--origin", "0.25,0.25,3", "--dir", "0,0,-1", "--format", "markdown"]).stdout;
    assert!(md.contains("a = (0.10000000149011612, 0, 0), b = (1, 0, 0), c = (0, 1, 0.5)"), "{md}");
    assert!(md.contains("vertex a has 0.1, stored as an f32"), "{md}");
    assert!(md.contains("Verdict: HIT"), "{md}");
    // An f32-exact triangle keeps its fractions.
    let exact = dir.join("e.glb");
    ok(&["gen", "triangle", "--vertices", "0,0,0;2,1,0;1,3,1", "--out", exact.to_str().unwrap()]);
    let md = ok(&[
        "cast",
        exact.to_str().unwrap(),
        "--origin",
        "1,1,5",
        "--dir",
        "1/8,1/4,-1",
        "--format",
        "markdown",
    ])
    .stdout;
    assert!(md.contains("Numbers: exact fractions"), "{md}");
    let other = dir.join("x.gltf");
    let other = other.to_str().unwrap();
    assert!(fails(&["gen", "triangle", "--out", other], None, 2).contains("give the vertices"));
    assert!(
        fails(&["gen", "triangle", "--vertices", "1,2 3", "--out", other], None, 2)
            .contains("expected three vectors")
    );
    let e = fails(&["gen", "triangle", "--vertices", "0,0,0 1,0,0 1e300,0,0", "--out", other], None, 2);
    assert!(e.contains("fit an f32"), "{e}");
    assert!(!std::path::Path::new(other).exists());
}
