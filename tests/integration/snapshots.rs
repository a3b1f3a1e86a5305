//! Whole-screen snapshots through the real loop (scripts → the same driver → `TestBackend`),
//! reviewed with `cargo insta review` and committed under `tests/integration/snapshots/`. CI runs with
//! `INSTA_UPDATE=no`, so any difference fails. Plain text loses colour, so one ANSI
//! snapshot keeps the styles, and `tests/app.rs` asserts the colour-critical cells directly.

use crate::support as common;

use trisect::headless::{self, ScriptFormat, ScriptRun};
use trisect::input::parse_script;
use trisect::render::ColorMode;

fn shot(scene: &str, keys: &str, size: (u16, u16), format: ScriptFormat) -> String {
    let run = ScriptRun {
        scene: scene.to_string(),
        items: parse_script(keys).expect("script"),
        size,
        format,
        color: ColorMode::TrueColor,
    };
    headless::run(&run, &Default::default()).expect("script runs")
}

fn text(scene: &str, keys: &str, size: (u16, u16)) -> String {
    shot(scene, keys, size, ScriptFormat::Text)
}

fn scene_file(name: &str) -> String {
    format!("{}/scenes/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn assignment_start_at_three_sizes() {
    insta::assert_snapshot!("assignment_80x24", text("@assignment", "", (80, 24)));
    insta::assert_snapshot!("assignment_100x30", text("@assignment", "", (100, 30)));
    insta::assert_snapshot!("assignment_160x48", text("@assignment", "", (160, 48)));
}

#[test]
fn assignment_after_aiming_to_a_hit() {
    insta::assert_snapshot!(
        "assignment_hit_100x30",
        text("@assignment", ":ray 0,0,5 0,0,-1<Enter>", (100, 30))
    );
}

#[test]
fn assignment_animation_ticks_and_stops() {
    // The animation starts on: 15 ticks turn d by 45° about y.
    insta::assert_snapshot!("assignment_tick15", text("@assignment", "<tick:15>", (100, 30)));
    // `a` stops it: ticks change nothing.
    assert_eq!(text("@assignment", "a<tick:15>", (100, 30)), text("@assignment", "a", (100, 30)));
}

#[test]
fn assignment_after_a_resize() {
    insta::assert_snapshot!("assignment_resized_to_80x24", text("@assignment", "<resize:80x24>", (160, 48)));
}

#[test]
fn help_open() {
    insta::assert_snapshot!("help_100x40", text("@assignment", "?", (100, 40)));
}

#[test]
fn each_render_mode() {
    insta::assert_snapshot!("mode_braille", text("@assignment", "m:ray 0,0,5 0,0,-1<Enter>", (100, 30)));
    insta::assert_snapshot!("mode_ascii", text("@assignment", "mm:ray 0,0,5 0,0,-1<Enter>", (100, 30)));
}

#[test]
fn ansi_keeps_the_colours() {
    insta::assert_snapshot!(
        "assignment_hit_ansi_80x24",
        shot("@assignment", ":ray 0,0.5,5 0,0,-1<Enter>", (80, 24), ScriptFormat::Ansi)
    );
}

#[test]
fn walkthrough_pages() {
    insta::assert_snapshot!("walkthrough_start", text("@assignment", "w", (120, 40)));
    insta::assert_snapshot!("walkthrough_end", text("@assignment", "w<End>", (120, 40)));
    // Back substitution at the smallest size, scrolled to the bottom of the page.
    insta::assert_snapshot!(
        "walkthrough_back_substitution_80x24",
        text("@assignment", &format!("w{}}}", "<Space>".repeat(11)), (80, 24))
    );
    // A ray parallel to the triangle: the elimination stops and says why.
    insta::assert_snapshot!(
        "walkthrough_singular",
        text("@assignment", "w:dir 1,0.5,0<Enter><End>", (120, 40))
    );
    // Decimals with 6 places, and Cramer's rule.
    insta::assert_snapshot!(
        "walkthrough_cramer_decimals",
        text("@assignment", "we#:ray 0,0,5 0.3,0.1,-1<Enter>C<End><Backspace>", (120, 40))
    );
}

#[test]
fn other_scenes() {
    insta::assert_snapshot!("icosphere_160x48", text(&scene_file("icosphere.glb"), "", (160, 48)));
    insta::assert_snapshot!("nested_100x30", text(&scene_file("nested.gltf"), "", (100, 30)));
    insta::assert_snapshot!("cube_80x24", text(&scene_file("cube.glb"), "", (80, 24)));
}

/// A sample model's path, when the corpus is there.
fn sample_file(path: &str) -> Option<String> {
    common::samples_dir().map(|d| d.join(path).to_string_lossy().into_owned())
}

#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn scene_panel() {
    let Some(neg) = sample_file("NegativeScaleTest/glTF-Binary/NegativeScaleTest.glb") else { return };
    insta::assert_snapshot!("scene_panel_negative_scale_100x30", text(&neg, "s", (100, 30)));
    // Aim through NotShiny1, select it in the panel and hide it: the ray reaches the
    // background, and the panel, the row and the status line say why.
    insta::assert_snapshot!(
        "scene_panel_hidden_160x48",
        text(&neg, ":ray 1,-1,5 0,0,-1<Enter>nv", (160, 48))
    );
    let Some(skeletons) = sample_file("RecursiveSkeletons/glTF-Binary/RecursiveSkeletons.glb") else {
        return;
    };
    insta::assert_snapshot!("scene_panel_recursive_skeletons_80x24", text(&skeletons, "s", (80, 24)));
}

#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn scenes_and_cameras() {
    let Some(scenes) = sample_file("MultipleScenes/glTF/MultipleScenes.gltf") else { return };
    insta::assert_snapshot!("multiple_scenes_scene_0_100x30", text(&scenes, ":scene 0<Enter>s", (100, 30)));
    let Some(cameras) = sample_file("Cameras/glTF/Cameras.gltf") else { return };
    insta::assert_snapshot!("cameras_perspective_100x30", text(&cameras, ":view camera 0<Enter>", (100, 30)));
    insta::assert_snapshot!(
        "cameras_orthographic_100x30",
        text(&cameras, ":view camera 1<Enter>", (100, 30))
    );
}

#[test]
fn json_state_at_each_dump() {
    insta::assert_snapshot!(
        "assignment_json",
        shot("@assignment", "<dump>:ray 0,0,5 0,0,-1<Enter><dump>", (100, 30), ScriptFormat::Json)
    );
}

#[test]
fn output_is_byte_identical_across_runs() {
    let keys = "<tick:7>:ray 0.3,0.2,5 0,0,-1<Enter>hj+<dump>m<dump>";
    let a = text(&scene_file("icosphere.glb"), keys, (100, 30));
    let b = text(&scene_file("icosphere.glb"), keys, (100, 30));
    assert_eq!(a, b);
}

/// The capture in the README is what the program prints.
#[test]
fn the_readme_capture_is_current() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let section = readme.split("## What you see").nth(1).expect("README has the section");
    let block = section.split("```text\n").nth(1).and_then(|b| b.split("```").next()).expect("a text block");
    let actual = text("@assignment", ":ray 0,0.5,5 0,0,-1<Enter>", (100, 30));
    assert_eq!(
        block, actual,
        "update the README capture with: trisect script --keys ':ray 0,0.5,5 0,0,-1<Enter>' --size 100x30"
    );
}

/// The sweep capture in the README's teaching section is what the program prints.
#[test]
fn the_readme_sweep_capture_is_current() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let section = readme.split("## Teaching with trisect").nth(1).expect("README has the section");
    let block = section.split("```text\n").nth(1).and_then(|b| b.split("```").next()).expect("a text block");
    assert_eq!(
        block,
        text("@assignment", "dDDD", (100, 30)),
        "update the README capture with: trisect script --keys 'dDDD' --size 100x30"
    );
}

/// The practice screen in the README's lesson plan is what the program shows.
#[test]
fn the_readme_practice_capture_is_current() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let section = readme.split("## Teaching with trisect").nth(1).expect("README has the section");
    let block =
        section.split("```text\n").nth(2).and_then(|b| b.split("```").next()).expect("a second text block");
    let keys = ":tri 0,0,0 2,1,0 1,3,1<Enter>:ray 1,1,5 1/10,1/5,-1<Enter>wP<End>1<End>-1/2<Enter>";
    assert_eq!(
        block,
        text("@assignment", keys, (100, 34)),
        "update the README capture with: trisect script --size 100x34 --keys '{keys}<dump>'"
    );
}
