//! `trisect script` through the real binary: frames, snapshots recorded and checked (one
//! file, a folder, a glob), the diff and exit code on a difference, bad scripts.

use crate::support as common;

use std::process::{Command, Stdio};

use common::scratch;

struct Run {
    code: i32,
    stdout: String,
    stderr: String,
}

fn trisect(args: &[&str]) -> Run {
    trisect_in(std::path::Path::new("."), args)
}

/// [`trisect`] run in the folder `dir`.
fn trisect_in(dir: &std::path::Path, args: &[&str]) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_trisect"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .expect("the binary runs");
    let run = Run {
        code: out.status.code().expect("exited"),
        stdout: String::from_utf8(out.stdout).unwrap(),
        stderr: String::from_utf8(out.stderr).unwrap(),
    };
    assert!(!run.stderr.contains("panicked"), "{args:?}: {}", run.stderr);
    run
}

#[test]
fn frames_are_the_screen_and_byte_identical() {
    let a = trisect(&["script", "--keys", ":ray 0,0,5 0,0,-1<Enter><dump>", "--size", "80x24"]);
    assert_eq!(a.code, 0, "{}", a.stderr);
    assert_eq!(a.stdout.lines().count(), 24);
    assert!(a.stdout.contains("β 0.250"), "{}", a.stdout);
    let b = trisect(&["script", "--keys", ":ray 0,0,5 0,0,-1<Enter><dump>", "--size", "80x24"]);
    assert_eq!(a.stdout, b.stdout);
    let two = trisect(&["script", "--keys", "<dump>m<dump>", "--size", "80x24"]);
    assert!(two.stdout.starts_with("--- frame 1 ---\n") && two.stdout.contains("\n--- frame 2 ---\n"));
}

#[test]
fn json_dumps_have_the_cast_shape() {
    let r = trisect(&["script", "--keys", ":ray 0,0,5 0,0,-1<Enter><dump>", "--format", "json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).expect("one JSON object");
    assert_eq!(v["hit"], true);
    assert_eq!(v["system"]["beta"], 0.25);
    assert_eq!(v["triangle"]["index"], 0);
    assert!(v["camera"]["eye"].is_array());
}

#[test]
fn snapshots_record_check_and_diff() {
    let dir = scratch("script-cli");
    let snaps = dir.join("snaps");
    let _ = std::fs::remove_dir_all(&snaps);
    std::fs::create_dir_all(&snaps).unwrap();
    let a = snaps.join("start.snap");
    let b = snaps.join("hit.snap");
    let r = trisect(&["script", "@assignment", "--keys", "<dump>", "--update", a.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let r = trisect(&[
        "script",
        "--keys",
        ":ray 0,0,5 0,0,-1<Enter><dump>",
        "--format",
        "json",
        "--update",
        b.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let text = std::fs::read_to_string(&a).unwrap();
    assert!(text.starts_with("# trisect snapshot v2\n# scene: @assignment\n# size: 100x30\n"), "{text}");
    // One file, the folder, a glob: all pass with no other arguments.
    for target in [
        a.to_str().unwrap().to_string(),
        snaps.to_str().unwrap().to_string(),
        format!("{}/*.snap", snaps.display()),
    ] {
        let r = trisect(&["script", "--check", &target]);
        assert_eq!(r.code, 0, "--check {target}: {}{}", r.stdout, r.stderr);
    }
    let r = trisect(&["script", "--check", snaps.to_str().unwrap()]);
    assert!(r.stdout.contains("checked 2 snapshots: 2 ok, 0 differ"), "{}", r.stdout);
    assert!(r.stderr.is_empty(), "{}", r.stderr);
    // One snapshot gets its line and the summary too.
    let r = trisect(&["script", "--check", a.to_str().unwrap()]);
    assert_eq!(
        r.stdout,
        format!("ok      {}\nchecked 1 snapshot: 1 ok, 0 differ, 0 could not run\n", a.display())
    );
    // What the snapshot says may not be said again beside it.
    for extra in [
        &["--keys", "<dump>"][..],
        &["--size", "80x24"],
        &["--format", "json"],
        &["--color", "mono"],
        &["@assignment"],
    ] {
        // (A SCENE goes before --check, whose list would take it as a snapshot.)
        let mut args = vec!["script"];
        args.extend(extra);
        args.extend(["--check", a.to_str().unwrap()]);
        let r = trisect(&args);
        assert_eq!(r.code, 2, "{extra:?}");
        let flag = if extra[0].starts_with('-') { extra[0] } else { "a SCENE" };
        assert_eq!(r.stderr, format!("trisect: --check takes its script from the snapshot; drop {flag}\n"));
    }
    // Change one expected line: exit 1 and a unified diff naming the file.
    let changed = std::fs::read_to_string(&b).unwrap().replacen("\"beta\": 0.25", "\"beta\": 0.5", 1);
    std::fs::write(&b, changed).unwrap();
    let r = trisect(&["script", "--check", snaps.to_str().unwrap()]);
    assert_eq!(r.code, 1);
    assert!(r.stdout.contains("-  \"beta\": 0.5") || r.stdout.contains("-    \"beta\": 0.5"), "{}", r.stdout);
    assert!(
        r.stdout.contains("+    \"beta\": 0.25") || r.stdout.contains("+  \"beta\": 0.25"),
        "{}",
        r.stdout
    );
    assert!(r.stdout.contains("(expected)"), "{}", r.stdout);
    assert!(r.stdout.contains("1 ok, 1 differ"), "{}", r.stdout);
    // The diff comes before its DIFFERS line, on the same stream.
    let diff_at = r.stdout.find("(expected)").unwrap();
    assert!(r.stdout.find("DIFFERS").is_some_and(|d| d > diff_at), "{}", r.stdout);
    let leftovers: Vec<_> = std::fs::read_dir(&snaps)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    // A snapshot that cannot run (its scene is gone) is reported and the others still run.
    let moved = snaps.join("moved.snap");
    let text = std::fs::read_to_string(&a).unwrap().replace("# scene: @assignment", "# scene: gone.glb");
    std::fs::write(&moved, text).unwrap();
    let r = trisect(&["script", "--check", snaps.to_str().unwrap()]);
    assert_eq!(r.code, 2, "a snapshot that cannot run is exit 2");
    assert!(
        r.stdout.contains("could not run")
            && r.stdout.contains("moved.snap")
            && r.stdout.contains("gone.glb"),
        "{}",
        r.stdout
    );
    assert!(r.stdout.contains("checked 3 snapshots: 1 ok, 1 differ, 1 could not run"), "{}", r.stdout);
    assert!(r.stderr.starts_with("trisect: snapshots differ or could not run: "), "{}", r.stderr);
}

#[test]
fn bad_scripts_give_line_and_column_and_exit_2() {
    let r = trisect(&["script", "--keys", "ab<Nope>"]);
    assert_eq!(r.code, 2);
    assert_eq!(r.stderr.trim(), "trisect: --keys: 1:3: unknown key <Nope>");
    let dir = scratch("script-cli-bad");
    let f = dir.join("bad.keys");
    std::fs::write(&f, "# comment\n:ray 0,0,5 0,0,-1<Enter>\n<tick:x>\n").unwrap();
    let r = trisect(&["script", "--script", f.to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.trim().ends_with("bad.keys:3:1: <tick:x>: N must be a whole number"), "{}", r.stderr);
    assert!(r.stdout.is_empty());
    let r = trisect(&["script", "--keys", "<dump>", "--size", "0x10"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
}

/// `--update SNAPSHOTS` without a script accepts in bulk: every snapshot is re-recorded from
/// its own header; one that did not change keeps its file and modification time; what the
/// header says may not be given beside it; one that cannot run is exit 2.
#[test]
fn update_re_records_snapshots_in_bulk() {
    let dir = scratch("script-cli-bulk");
    let snaps = dir.join("snaps");
    std::fs::create_dir_all(snaps.join("sub")).unwrap();
    let a = snaps.join("a.snap");
    let b = snaps.join("sub/b.snap");
    let (a_s, b_s) = (a.to_str().unwrap(), b.to_str().unwrap());
    assert_eq!(trisect(&["script", "--keys", "<dump>", "--size", "60x20", "--update", a_s]).code, 0);
    assert_eq!(trisect(&["script", "--keys", "m<dump>", "--format", "json", "--update", b_s]).code, 0);
    let stamp = |p: &std::path::Path| std::fs::metadata(p).unwrap().modified().unwrap();
    let (a0, b0) = (stamp(&a), stamp(&b));
    std::thread::sleep(std::time::Duration::from_millis(20));
    // Nothing changed: both untouched, said on stdout.
    let r = trisect(&["script", "--update", snaps.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("updated 0 of 2 snapshots: 2 unchanged, 0 could not run"), "{}", r.stdout);
    assert_eq!((stamp(&a), stamp(&b)), (a0, b0), "unchanged snapshots keep their mtime");
    // The single-file form leaves an unchanged file alone too.
    let r = trisect(&["script", "--keys", "<dump>", "--size", "60x20", "--update", a_s]);
    assert!(r.stderr.starts_with("unchanged "), "{}", r.stderr);
    assert_eq!(stamp(&a), a0);
    // An intended change (here: the stored frame edited by hand) is accepted by re-recording.
    let good = std::fs::read_to_string(&a).unwrap();
    std::fs::write(&a, good.replace("MISS", "HIT!")).unwrap();
    assert_eq!(trisect(&["script", "--check", snaps.to_str().unwrap()]).code, 1);
    let r = trisect(&["script", "--update", snaps.to_str().unwrap()]);
    assert!(r.stdout.contains("updated   ") && r.stdout.contains("updated 1 of 2"), "{}", r.stdout);
    assert_eq!(std::fs::read_to_string(&a).unwrap(), good);
    assert_eq!(trisect(&["script", "--check", snaps.to_str().unwrap()]).code, 0);
    // The header says what to run.
    let r = trisect(&["script", "--update", snaps.to_str().unwrap(), "--size", "80x24"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("re-records snapshots from their own headers; drop --size"), "{}", r.stderr);
    // One that cannot run: the others are still updated, exit 2.
    let gone = snaps.join("gone.snap");
    std::fs::write(&gone, good.replace("# scene: @assignment", "# scene: gone.glb")).unwrap();
    let r = trisect(&["script", "--update", snaps.to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(r.stdout.contains("could not run") && r.stdout.contains("gone.snap"), "{}", r.stdout);
    assert!(r.stdout.contains("updated 0 of 3 snapshots: 2 unchanged, 1 could not run"), "{}", r.stdout);
    // A new snapshot needs a script.
    let r = trisect(&["script", "--update", dir.join("new.snap").to_str().unwrap()]);
    assert_eq!(r.code, 2, "{}", r.stderr);
}

/// A snapshot writes no files: its `:export` is refused on the status line when it is
/// recorded or checked (a snapshot from someone else's repository cannot overwrite a file),
/// while a script given on the command line exports; `:record` is the viewer's. `--record`
/// belongs to the viewer, not to a subcommand (#15).
#[test]
fn snapshots_write_no_files() {
    let dir = scratch("script-readonly");
    let target = dir.join("victim.md");
    std::fs::write(&target, "keep me\n").unwrap();
    let snap = dir.join("export.snap");
    let keys = format!(":export! {}<Enter>", target.display());
    let r = trisect(&["script", "@assignment", "--keys", &keys, "--update", snap.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let text = std::fs::read_to_string(&snap).unwrap();
    assert!(text.contains(":export: a snapshot check writes no files"), "{text}");
    let r = trisect(&["script", "--check", snap.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}{}", r.stdout, r.stderr);
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me\n");
    // The same keys as a plain script do export.
    let r = trisect(&["script", "@assignment", "--keys", &keys]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let written = std::fs::read_to_string(&target).unwrap();
    assert!(written.contains("\n# Ray–triangle intersection"), "the walkthrough was written: {written}");
    let r = trisect(&["script", "@assignment", "--keys", ":record start x.txt<Enter>"]);
    assert!(
        r.stdout.contains(":record works in the viewer: a script is a recording already"),
        "{}",
        r.stdout
    );
    let r = trisect(&["--record", "x.txt", "inspect", "@assignment"]);
    assert_eq!(r.code, 2);
    assert_eq!(
        r.stderr,
        "trisect: --record is an option of the viewer (trisect [SCENE] --record …), not of a subcommand\n"
    );
}

/// `--format text` sees what colour shows: the viewport's cells are classes (hit triangle,
/// other triangles, ray, marks …), so a ray behind r that the assignment's rules count as a
/// hit turns the triangle from `%` (focus, missed) to `#` (hit) in the text, while the
/// half-block glyphs of the two screens are the same (#15).
#[test]
fn text_frames_see_the_hit_change() {
    let keys = ":ray 0,0,5 0,0,1<Enter><dump>t<dump>";
    let viewport = |frame: &str| -> Vec<String> {
        frame.lines().take(22).map(|l| l.split('│').next().unwrap_or("").to_string()).collect()
    };
    let frames = |format: &str| -> Vec<String> {
        let r = trisect(&["script", "@assignment", "--keys", keys, "--size", "80x24", "--format", format]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        r.stdout.split("--- frame ").skip(1).map(|f| f.split_once('\n').unwrap().1.to_string()).collect()
    };
    let text = frames("text");
    let (miss, hit) = (viewport(&text[0]).join("\n"), viewport(&text[1]).join("\n"));
    assert!(miss.contains('%') && !miss.contains('#'), "{miss}");
    assert!(hit.contains('#') && !hit.contains('%'), "{hit}");
    assert_eq!(miss.replace('%', "#").replace('P', "X"), hit, "only the triangle and the mark on it change");
    assert!(!miss.contains('▀') && text[0].contains("│ Triangle"), "the viewport is classes, the panel text");
    let strip = |f: &str| regex_lite::Regex::new("\x1b\\[[0-9;]*m").unwrap().replace_all(f, "").into_owned();
    let ansi = frames("ansi");
    assert_eq!(viewport(&strip(&ansi[0])), viewport(&strip(&ansi[1])), "the glyphs alone cannot tell");
    assert_ne!(ansi[0], ansi[1], "the colours do");
}

/// A failed check starts with what changed in the state, then the diff of the changed rows
/// only: the scene moved under a recorded hit (#15).
#[test]
fn diffs_start_with_a_summary() {
    let dir = scratch("script-summary");
    let scene = dir.join("tri.gltf");
    let original =
        std::fs::read_to_string(format!("{}/scenes/assignment.gltf", env!("CARGO_MANIFEST_DIR"))).unwrap();
    std::fs::write(&scene, &original).unwrap();
    let (text, json) = (dir.join("hit.snap"), dir.join("hit.json.snap"));
    let keys = ":ray 0,0,5 0,0,-1<Enter><dump>";
    for (snap, format) in [(&text, "text"), (&json, "json")] {
        let r = trisect(&[
            "script",
            scene.to_str().unwrap(),
            "--keys",
            keys,
            "--format",
            format,
            "--update",
            snap.to_str().unwrap(),
        ]);
        assert_eq!(r.code, 0, "{}", r.stderr);
    }
    assert!(std::fs::read_to_string(&text).unwrap().contains("\n# state: {\"beta\":0.25,"));
    // The triangle moves up by 3: the same ray now misses it.
    let mut doc: serde_json::Value = serde_json::from_str(&original).unwrap();
    doc["nodes"][0]["translation"] = serde_json::json!([0.0, 3.0, 0.0]);
    std::fs::write(&scene, serde_json::to_vec(&doc).unwrap()).unwrap();
    for snap in [&text, &json] {
        let r = trisect_in(&dir, &["script", "--check", snap.to_str().unwrap()]);
        assert_eq!(r.code, 1, "{}", r.stdout);
        let first = r.stdout.lines().next().unwrap();
        assert!(
            first.starts_with("summary: verdict HIT → MISS")
                && first.contains("hit triangle 0 → none")
                && first.contains("β 0.25 → "),
            "{first}"
        );
        let removed = r.stdout.lines().filter(|l| l.starts_with('-') && !l.starts_with("---")).count();
        if snap == &text {
            // The diff removes exactly the rows that changed (context around them is kept).
            let stored = std::fs::read_to_string(snap).unwrap();
            let stored: Vec<&str> = stored.lines().skip_while(|l| l.starts_with('#')).collect();
            let now = trisect_in(&dir, &["script", "tri.gltf", "--keys", keys]).stdout;
            let differ = stored.iter().zip(now.lines()).filter(|(a, b)| **a != *b).count();
            assert!(differ > 0 && differ < stored.len(), "{differ}");
            assert_eq!(removed, differ, "{}", r.stdout);
        }
    }
    // A snapshot of v2 without a state line still checks, and says it has no state.
    let bare: String = std::fs::read_to_string(&text)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("# state: "))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&text, bare).unwrap();
    let r = trisect_in(&dir, &["script", "--check", text.to_str().unwrap()]);
    assert!(r.stdout.starts_with("summary: the snapshot stores no state"), "{}", r.stdout);
}

/// JSON snapshots compare numbers within the tolerance their header states (default
/// exact): one taken with the portable node test checks against the AVX2 path exactly;
/// a last-bit change fails an exact snapshot and passes one with 1e-12, and a change beyond
/// it is the only line of its diff; re-recording in bulk keeps the tolerance (#15).
#[test]
fn json_snapshots_take_a_tolerance() {
    let dir = scratch("script-tolerance");
    let snap = dir.join("ico.snap");
    let scene = format!("{}/scenes/icosphere.glb", env!("CARGO_MANIFEST_DIR"));
    let keys = ":ray 0,0,5 0.1,0.2,-1<Enter><dump><Left><Left><dump>:ray 3,1,2 -1,-0.3,-0.7<Enter><dump>";
    let record = |extra: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_trisect"))
            .args(["script", &scene, "--keys", keys, "--format", "json", "--update", snap.to_str().unwrap()])
            .args(extra)
            .env("TRISECT_NODE_TEST", "portable")
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    };
    let check = || trisect(&["script", "--check", snap.to_str().unwrap()]);
    record(&[]);
    assert_eq!(check().code, 0, "portable and AVX2 give the same snapshot: {}", check().stdout);
    // Move the first t of the file by one ulp, then by a millionth.
    let nudge = |by: f64| {
        let text = std::fs::read_to_string(&snap).unwrap();
        let at = regex_lite::Regex::new(r#""t": (-?[0-9][0-9.eE+-]*)"#).unwrap();
        // The first ray parameter of size (the tolerance is absolute below 1).
        let num = at
            .captures_iter(&text)
            .map(|c| c.get(1).unwrap())
            .find(|m| m.as_str().parse::<f64>().is_ok_and(|v| v.abs() > 1.0))
            .unwrap();
        let v: f64 = num.as_str().parse().unwrap();
        let moved = if by == 0.0 { f64::from_bits(v.to_bits() + 1) } else { v * (1.0 + by) };
        std::fs::write(&snap, format!("{}{moved:?}{}", &text[..num.start()], &text[num.end()..])).unwrap();
        (v, moved)
    };
    nudge(0.0);
    let r = check();
    assert_eq!(r.code, 1, "exact by default: {}", r.stdout);
    record(&["--tolerance", "1e-12"]);
    assert!(std::fs::read_to_string(&snap).unwrap().contains("\n# tolerance: 1e-12\n"));
    nudge(0.0);
    assert_eq!(check().code, 0, "one ulp is within 1e-12: {}", check().stdout);
    let (_, moved) = nudge(1e-6);
    let r = check();
    assert_eq!(r.code, 1, "{}", r.stdout);
    let changed: Vec<&str> = r
        .stdout
        .lines()
        .filter(|l| l.starts_with(['+', '-']) && !l.starts_with("+++") && !l.starts_with("---"))
        .collect();
    assert_eq!(changed.len(), 2, "only the moved number: {}", r.stdout);
    assert!(changed[0].contains(&format!("{moved:?}")), "{changed:?}");
    // Accepting in bulk keeps the header's tolerance.
    let r = trisect(&["script", "--update", dir.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(std::fs::read_to_string(&snap).unwrap().contains("\n# tolerance: 1e-12\n"));
    assert_eq!(check().code, 0);
    // Text matches exactly: a tolerance there is refused.
    let r = trisect(&[
        "script",
        "--keys",
        "<dump>",
        "--update",
        dir.join("t.snap").to_str().unwrap(),
        "--tolerance",
        "1e-9",
    ]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("--tolerance is for json and jsonl snapshots"), "{}", r.stderr);
}

/// The rotation sweep (`d`): the assignment ray's transitions listed with the verdict on each
/// side, the cursor following the animation and the arrows, `D` and `:sweep next|prev`
/// turning d to a transition exactly (#16).
#[test]
fn the_rotation_sweep_lists_and_jumps_to_transitions() {
    let frame = |keys: &str| {
        let r = trisect(&["script", "@assignment", "--keys", keys, "--size", "130x44"]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        r.stdout
    };
    let shown = frame("d");
    for line in [
        "2.61° β = 0 (ca)   MISS→MISS",
        "14.04° d ∥ plane    MISS→MISS",
        "46.22° β+γ = 1 (bc) MISS→HIT",
        "90.00° γ = 0 (ab)   HIT→MISS",
        "118.07° γ = 0 (ab)   MISS→HIT",
        "161.86° β = 0 (ca)   HIT→MISS",
    ] {
        assert!(shown.contains(line), "{line} in\n{shown}");
    }
    assert!(shown.contains("θ 0.00°  β 0.125  γ -1.25"), "{shown}");
    // The cursor is the animation's angle: 15 ticks of 3°; ← turns d by one more degree.
    assert!(frame("d<tick:15>").contains("θ 45.00°"));
    assert!(frame("da<Left>").contains("θ 1.00°"));
    // D: to 2.61°, then 14.04°, then 46.22° where the ray starts to hit.
    let jumped = frame("dDDD");
    assert!(jumped.contains("θ = 46.22°: β + γ = 1 (line bc) — MISS → HIT"), "{jumped}");
    let state = |keys: &str| -> serde_json::Value {
        let r = trisect(&["script", "@assignment", "--keys", &format!("{keys}<dump>"), "--format", "json"]);
        serde_json::from_str(&r.stdout).unwrap()
    };
    let s = state("dDDD");
    let d: Vec<f64> = s["ray"]["direction"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let sum = s["system"]["beta"].as_f64().unwrap() + s["system"]["gamma"].as_f64().unwrap();
    assert!((sum - 1.0).abs() < 1e-12, "on the line bc: β + γ = {sum}");
    assert!((d[1] - 4.0).abs() < 1e-12 && ((d[0] * d[0] + d[2] * d[2]) - 17.0).abs() < 1e-9, "{d:?}");
    assert_eq!(s["animating"], false, "a jump holds the ray still");
    let dir = |s: &serde_json::Value| -> Vec<f64> {
        s["ray"]["direction"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect()
    };
    let near = |a: Vec<f64>, b: Vec<f64>| a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-12);
    assert!(near(dir(&state(":sweep next<Enter>:sweep next<Enter>:sweep next<Enter>")), dir(&s)));
    assert!(near(dir(&state("dDDD:sweep prev<Enter>")), dir(&state("dDD"))));
    assert_eq!(d[1], 4.0, "turning about y keeps d's y exactly");
}
