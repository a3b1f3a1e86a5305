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
    let out = Command::new(env!("CARGO_BIN_EXE_trisect"))
        .args(args)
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
    assert!(std::fs::read_to_string(&target).unwrap().starts_with("# "), "the walkthrough was written");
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
    assert_eq!(miss.replace('%', "#").replace('O', "X"), hit, "only the triangle and the mark on it change");
    assert!(!miss.contains('▀') && text[0].contains("│ Triangle"), "the viewport is classes, the panel text");
    let strip = |f: &str| regex_lite::Regex::new("\x1b\\[[0-9;]*m").unwrap().replace_all(f, "").into_owned();
    let ansi = frames("ansi");
    assert_eq!(viewport(&strip(&ansi[0])), viewport(&strip(&ansi[1])), "the glyphs alone cannot tell");
    assert_ne!(ansi[0], ansi[1], "the colours do");
}
