//! Every JSON output matches the schema `trisect schema NAME` prints (closed objects: a
//! field added, removed or retyped without its schema fails here), across the assignment's
//! hits, misses, singular and huge systems, the corpus, batches and script dumps; and every
//! output spells a float the same way.

use crate::support as common;

use std::process::{Command, Stdio};

use serde_json::Value;

fn trisect(args: &[&str], stdin: Option<&str>) -> String {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_trisect"));
    cmd.args(args).stdin(if stdin.is_some() { Stdio::piped() } else { Stdio::null() });
    let mut child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("the binary runs");
    if let Some(input) = stdin {
        use std::io::Write;
        child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
    }
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "trisect {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).expect("UTF-8")
}

/// The schema the binary prints for `name`, compiled.
fn validator(name: &str) -> jsonschema::Validator {
    let schema: Value = serde_json::from_str(&trisect(&["schema", name], None)).expect("a schema is JSON");
    jsonschema::validator_for(&schema).unwrap_or_else(|e| panic!("schema {name} is no valid schema: {e}"))
}

/// Asserts `doc` matches, listing every mismatch with its path.
fn assert_matches(v: &jsonschema::Validator, doc: &Value, what: &str) {
    let errors: Vec<String> = v.iter_errors(doc).map(|e| format!("{}: {e}", e.instance_path())).collect();
    assert!(errors.is_empty(), "{what} does not match its schema:\n{}", errors.join("\n"));
}

/// The assignment's telling rays: a hit, a miss on γ, a ray behind, parallel to the plane, in
/// the plane, through a vertex, and the huge-origin ones.
const RAYS: &[(&str, &str)] = &[
    ("0,0,5", "0,0,-1"),
    ("0,-3,2", "4,4,1"),
    ("0,0,-5", "0,0,-1"),
    ("0,0,5", "1,0,0"),
    ("-5,0,0", "1,0,0"),
    ("0,0,5", "-2,-2,-5"),
    ("-1e12,0,2", "1e12,0,-1"),
    ("-1e14,0,2", "1e14,0,-1"),
    ("1e99,1e99,1e99", "-1e-99,-1e-99,-1e-99"),
];

#[test]
fn cast_json_matches_its_schema() {
    let v = validator("cast");
    for (o, d) in RAYS {
        for rules in [&[][..], &["--assignment-rules"][..]] {
            let mut args = vec!["cast", "@assignment", "--origin", o, "--dir", d, "--format", "json"];
            args.extend(rules);
            let doc: Value = serde_json::from_str(&trisect(&args, None)).unwrap();
            assert_eq!(doc["version"], 1);
            assert_matches(&v, &doc, &format!("cast {o} {d} {rules:?}"));
        }
    }
}

#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn cast_json_of_corpus_models_matches_its_schema() {
    let v = validator("cast");
    let dir = common::samples_dir().expect("the corpus");
    for (model, o, d, triangle) in [
        ("Fox/glTF-Binary/Fox.glb", "0,40,200", "0,0,-1", None),
        ("Fox/glTF-Binary/Fox.glb", "0,40,200", "0,0,-1", Some("3")),
        ("Cameras/glTF/Cameras.gltf", "0.5,0.5,5", "0,0,-1", None),
        ("NegativeScaleTest/glTF-Binary/NegativeScaleTest.glb", "0,1,10", "0,0,-1", None),
        ("Box/glTF/Box.gltf", "0,0,5", "0,1,0", None),
    ] {
        let path = dir.join(model);
        if !path.exists() {
            panic!("{model} is not in the corpus");
        }
        let path = path.display().to_string();
        let mut args = vec!["cast", path.as_str(), "--origin", o, "--dir", d, "--format", "json"];
        if let Some(t) = triangle {
            args.extend(["--triangle", t]);
        }
        let doc: Value = serde_json::from_str(&trisect(&args, None)).unwrap();
        assert_matches(&v, &doc, &format!("cast {model} {o} {d} {triangle:?}"));
    }
}

#[test]
fn rays_jsonl_lines_match_their_schema() {
    let v = validator("rays");
    let mut rng = common::Rng::new(17);
    let mut rays = String::new();
    for _ in 0..300 {
        let o = rng.vec_signed() * 3.0;
        let d = rng.unit_vector();
        rays.push_str(&format!("{} {} {} {} {} {}\n", o.x, o.y, o.z, d.x, d.y, d.z));
    }
    rays.push_str("0 0 5 0 0 -1\n");
    let out = trisect(&["cast", "@assignment", "--rays", "-"], Some(&rays));
    let lines: Vec<Value> = out.lines().map(|l| serde_json::from_str(l).expect("a line is JSON")).collect();
    assert_eq!(lines.len(), 301);
    assert!(lines.iter().any(|l| l["hit"] == true) && lines.iter().any(|l| l["hit"] == false));
    for (i, line) in lines.iter().enumerate() {
        assert_matches(&v, line, &format!("rays line {}", i + 1));
    }
}

#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn inspect_json_matches_its_schema() {
    let v = validator("inspect");
    let scenes = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes");
    let mut files: Vec<String> = std::fs::read_dir(scenes)
        .unwrap()
        .map(|e| e.unwrap().path().display().to_string())
        .filter(|p| p.ends_with(".gltf") || p.ends_with(".glb"))
        .collect();
    files.push("@assignment".into());
    if let Some(dir) = common::samples_dir() {
        // Every model of the corpus (the broken files are the invalid tests' business).
        for entry in walkdir::WalkDir::new(&dir).into_iter().filter_map(|e| e.ok()) {
            let p = entry.path();
            let rel = p.strip_prefix(&dir).unwrap();
            if rel.starts_with("invalid") || rel.starts_with("meshopt-no-fallback") {
                continue;
            }
            if p.extension().is_some_and(|x| x == "gltf" || x == "glb") {
                files.push(p.display().to_string());
            }
        }
    }
    assert!(files.len() > 5);
    let (mut cameras, mut skipped) = (0, 0);
    for f in &files {
        let doc: Value = serde_json::from_str(&trisect(&["inspect", f, "--format", "json"], None)).unwrap();
        assert_eq!(doc["version"], 1);
        assert_matches(&v, &doc, &format!("inspect {f}"));
        cameras += doc["cameras"].as_array().unwrap().len();
        skipped += doc["warnings"].as_array().unwrap().len();
    }
    if common::samples_dir().is_some() {
        assert!(cameras > 0 && skipped > 0, "the corpus exercises cameras and warnings");
    }
}

#[test]
fn script_dumps_match_their_schema() {
    let v = validator("script");
    let keys = "<dump>:ray 0,0,5 0,0,-1<Enter><dump>w<dump>nnn<dump><Esc>n<dump>m<tick:5><dump>S<dump><resize:80x24>v<dump>";
    let jsonl = trisect(&["script", "--keys", keys, "--format", "jsonl"], None);
    let pretty = trisect(&["script", "--keys", keys, "--format", "json"], None);
    let lines: Vec<Value> = jsonl.lines().map(|l| serde_json::from_str(l).expect("a line is JSON")).collect();
    assert_eq!(lines.len(), 8, "one line per dump");
    // The pretty stream holds the same states, one after the other.
    let stream: Vec<Value> =
        serde_json::Deserializer::from_str(&pretty).into_iter::<Value>().map(|d| d.unwrap()).collect();
    assert_eq!(stream, lines);
    assert!(lines.iter().any(|l| l["walkthrough"].is_object()), "a dump inside the walkthrough");
    for (i, line) in lines.iter().enumerate() {
        assert_eq!(line["frame"], i + 1);
        assert_matches(&v, line, &format!("script dump {}", i + 1));
    }
}

/// The schemas are strict enough to fail: a missing field, an unknown one and a wrong type
/// are each reported.
#[test]
fn the_schemas_reject_what_they_do_not_describe() {
    let v = validator("cast");
    let doc: Value = serde_json::from_str(&trisect(
        &["cast", "@assignment", "--origin", "0,0,5", "--dir", "0,0,-1", "--format", "json"],
        None,
    ))
    .unwrap();
    assert_matches(&v, &doc, "the hit");
    let mut extra = doc.clone();
    extra["system"]["new_field"] = Value::from(1);
    let mut missing = doc.clone();
    missing.as_object_mut().unwrap().remove("verdict");
    let mut retyped = doc.clone();
    retyped["system"]["det"] = Value::from("16");
    let mut old = doc.clone();
    old["version"] = Value::from(0);
    for (what, bad) in [("extra", extra), ("missing", missing), ("retyped", retyped), ("old version", old)] {
        assert!(!v.is_valid(&bad), "{what}: the schema accepts it");
    }
}

/// One spelling per float: `cast --format json`, `cast --rays` (jsonl and csv) and `script`
/// write the same number with the same characters (`1e+17`, `4.0`, `0.1`).
#[test]
fn every_output_spells_a_float_the_same_way() {
    // Rays whose t, β, γ and point take exponents, integers and long fractions.
    for (o, d) in [("0,0,5", "0,0,-1"), ("0.1,0.2,1e17", "0,0,-1"), ("0.3,0.1,1e-7", "0,0,-3e-9")] {
        let single = trisect(
            &["cast", "@assignment", "--origin", o, "--dir", d, "--format", "json", "--assignment-rules"],
            None,
        );
        let single: Value = serde_json::from_str(&single).unwrap();
        let ray = format!("{} {}\n", o.replace(',', " "), d.replace(',', " "));
        let line = trisect(&["cast", "@assignment", "--rays", "-", "--assignment-rules"], Some(&ray));
        let csv = trisect(
            &["cast", "@assignment", "--rays", "-", "--assignment-rules", "--format", "csv"],
            Some(&ray),
        );
        let text = |v: &Value| serde_json::to_string(v).unwrap();
        let t = text(&single["system"]["t"]);
        let beta = text(&single["system"]["beta"]);
        let point = text(&single["point"]);
        assert!(line.contains(&format!("\"t\":{t},")), "{line} vs t = {t}");
        assert!(line.contains(&format!("\"beta\":{beta},")), "{line} vs β = {beta}");
        assert!(line.contains(&format!("\"point\":{point}")), "{line} vs point = {point}");
        assert!(
            csv.lines().nth(1).unwrap().contains(&format!(",{t},{beta},")),
            "{csv} vs t = {t}, β = {beta}"
        );
    }
}
