//! The viewer's screen at the sizes people have (issue 14): every number shown reads back as
//! the value in the JSON state within the precision it is shown with (no number is cut), the
//! status line says which triangle its verdict is about, and the hint line keeps help and quit.

use regex_lite::Regex;
use serde_json::{Value, json};
use trisect::headless::{ScriptFormat, ScriptRun};
use trisect::render::ColorMode;
use trisect::scene::LoadOptions;

use crate::support as common;

use base64::Engine as _;
use common::samples_dir;

/// Sizes from the smallest people use over SSH to a large monitor.
const SIZES: [(u16, u16); 9] =
    [(80, 24), (90, 60), (100, 30), (120, 40), (144, 40), (160, 48), (200, 60), (220, 50), (240, 70)];

/// What the user does between two frames: nothing, pin a triangle, aim, orbit, unpin.
const STEPS: [&str; 6] =
    ["", ":tri 0<Enter>", "<Left><Left><Left><Up>", "hhj", ":tri 5<Enter>", "<S-Right><S-Up>"];

/// A number as the screen writes it.
const NUM: &str = r"-?(?:\d+(?:\.\d+)?(?:e-?\d+)?|inf|NaN)";

/// The frames (text) and the states (JSON) of one script.
fn run(scene: &str, keys: &str, size: (u16, u16)) -> (Vec<String>, Vec<Value>) {
    let items = trisect::input::parse_script(keys).expect("a valid script");
    let mut script = ScriptRun {
        scene: scene.to_string(),
        items,
        size,
        format: ScriptFormat::Text,
        color: ColorMode::TrueColor,
    };
    let text = trisect::headless::run(&script, &LoadOptions::default()).expect("the script runs");
    script.format = ScriptFormat::Json;
    let json = trisect::headless::run(&script, &LoadOptions::default()).expect("the script runs");
    let frames: Vec<String> = if text.starts_with("--- frame 1 ---\n") {
        let sep = Regex::new(r"(?m)^--- frame \d+ ---\n").unwrap();
        sep.split(&text).skip(1).map(str::to_string).collect()
    } else {
        vec![text]
    };
    let states: Vec<Value> =
        serde_json::Deserializer::from_str(&json).into_iter().map(|v| v.expect("JSON")).collect();
    assert_eq!(frames.len(), states.len(), "one state per frame");
    (frames, states)
}

/// Half of the last digit's place: the precision `s` is shown with (`0.127` → 0.0005,
/// `7.1e-15` → 0.05e-15, `107` → 0.5).
fn half_unit(s: &str) -> f64 {
    let (mantissa, exp) = match s.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().unwrap()),
        None => (s, 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    0.5 * 10f64.powi(exp - decimals)
}

/// `shown` reads back as `truth` within the precision it is shown with.
fn check(shown: &str, truth: f64, what: &str, ctx: &str, failures: &mut Vec<String>) {
    let value: f64 = match shown {
        "inf" => f64::INFINITY,
        "-inf" => f64::NEG_INFINITY,
        s => s.parse().unwrap_or(f64::NAN),
    };
    let ok = if truth.is_finite() {
        (value - truth).abs() <= half_unit(shown) * (1.0 + 1e-9) + truth.abs() * 1e-14
    } else {
        value == truth
    };
    if !ok {
        failures.push(format!("{ctx}: {what} shows {shown}, the state says {truth}"));
    }
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

fn vec3(v: &Value) -> [f64; 3] {
    [num(&v[0]), num(&v[1]), num(&v[2])]
}

/// Checks the numbers of one frame against its state, collecting failures and the labels
/// seen.
struct Checker<'a> {
    ctx: &'a str,
    frame: &'a str,
    failures: &'a mut Vec<String>,
    seen: Vec<&'static str>,
}

impl Checker<'_> {
    fn check(&mut self, shown: &str, truth: f64, what: &str) {
        check(shown, truth, what, self.ctx, self.failures);
    }

    fn fail(&mut self, why: String) {
        self.failures.push(format!("{}: {why}\n{}", self.ctx, self.frame));
    }

    /// Each `prefix` in `text` must be followed by the whole `form` (a cut number does not
    /// match), whose captures read back as `truths`.
    fn labelled(&mut self, label: &'static str, prefix: &str, form: &str, text: &str, truths: &[f64]) {
        let starts = Regex::new(prefix).unwrap().find_iter(text).count();
        let re = Regex::new(&format!("{prefix}{form}")).unwrap();
        let found: Vec<Vec<String>> =
            re.captures_iter(text).map(|c| (1..c.len()).map(|i| c[i].to_string()).collect()).collect();
        if found.len() != starts {
            self.fail(format!("{label} is cut ({starts} labels, {} whole)", found.len()));
        }
        for caps in &found {
            for (shown, truth) in caps.iter().zip(truths) {
                self.check(shown, *truth, label);
            }
        }
        if !found.is_empty() {
            self.seen.push(label);
        }
    }
}

/// Every labelled number of one frame against its state. Returns the labels seen.
fn check_frame(frame: &str, state: &Value, ctx: &str, failures: &mut Vec<String>) -> Vec<&'static str> {
    let rows: Vec<&str> = frame.lines().collect();
    let (body, status) = rows.split_at(rows.len().saturating_sub(2));
    let body = body.join("\n");
    let status = status.first().copied().unwrap_or("");
    let mut c = Checker { ctx, frame, failures, seen: Vec::new() };
    // A vector's prefix ends at its opening parenthesis.
    let vec_re = format!(r"({NUM}), ({NUM}), ({NUM})\)");
    let one = format!("({NUM})");
    let ray = &state["ray"];
    c.labelled("r", r" r \(", &vec_re, status, &vec3(&ray["origin"]));
    c.labelled("d", r"  d \(", &vec_re, status, &vec3(&ray["direction"]));
    if let Some(t) = state["closest"]["t"].as_f64() {
        c.labelled("closest t", r"at t = ", &one, status, &[t]);
    }
    let sys = &state["system"];
    if let Some(tri) = state["triangle"]["vertices"].as_array() {
        for (i, name) in ["a", "b", "c"].into_iter().enumerate() {
            let prefix = format!(r"(?m)(?:^|[│ ]){name} \(");
            c.labelled(name, &prefix, &vec_re, &body, &vec3(&tri[i]));
        }
    }
    if sys.is_null() {
        return c.seen;
    }
    c.labelled("det", r"det A ", &one, &body, &[num(&sys["det"])]);
    let (b, g, t) = (num(&sys["beta"]), num(&sys["gamma"]), num(&sys["t"]));
    if !sys["beta"].is_null() {
        let one_line = Regex::new(&format!(r"β ({NUM}) +γ ({NUM}) +t ({NUM})")).unwrap();
        match one_line.captures(&body) {
            Some(caps) => {
                for (i, (v, what)) in [(b, "β"), (g, "γ"), (t, "t")].into_iter().enumerate() {
                    c.check(&caps[i + 1], v, what);
                }
                c.seen.push("β γ t");
            }
            None => c.fail("no β γ t line".into()),
        }
        let d = vec3(&ray["direction"]);
        let dist = t * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        c.labelled("α", r"α ", &format!(r"({NUM}) +t·\|d\| ({NUM})"), &body, &[num(&sys["alpha"]), dist]);
        let values = &state["conditions"]["values"];
        for (label, key) in [("β ≥ 0", "beta"), ("γ ≥ 0", "gamma"), ("β \\+ γ ≤ 1", "sum"), ("t ≥ 0", "t")]
        {
            let prefix = format!(r"[✓✗] {label} +");
            c.labelled("condition", &prefix, &one, &body, &[num(&values[key])]);
        }
        if !state["point"].is_null() {
            c.labelled("point", r"(?:at|point) \(", &vec_re, &body, &vec3(&state["point"]));
        }
    }
    if let Some(r) = sys["residual"].as_f64() {
        c.labelled("residual", r"residual ‖Ax−b‖ ", &one, &body, &[r]);
    }
    let a = &sys["A"];
    let row = Regex::new(&format!(r"[┌│└] +({NUM}) +({NUM}) +({NUM}) [┐│┘] [┌│└] *({NUM})[┐│┘]")).unwrap();
    let rows: Vec<Vec<String>> =
        row.captures_iter(&body).map(|m| (1..5).map(|i| m[i].to_string()).collect()).collect();
    if !rows.is_empty() {
        if rows.len() != 3 {
            c.fail(format!("{} matrix rows", rows.len()));
        }
        for (i, r) in rows.iter().enumerate().take(3) {
            for j in 0..3 {
                c.check(&r[j], num(&a[i][j]), "A");
            }
            c.check(&r[3], num(&sys["b"][i]), "b");
        }
        c.seen.push("matrix");
    }
    c.seen
}

/// A single triangle a trillion units away and a few hundred thousand across: fixed decimals
/// do not fit, exponent forms must.
fn far_scene() -> String {
    let positions: Vec<u8> =
        [0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0].iter().flat_map(|x| x.to_le_bytes()).collect();
    let doc = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "translation": [1.5e12, -2.5e7, 1e3], "scale": [2e5, 3e5, 1.0]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [{"byteLength": 36, "uri": format!("data:application/octet-stream;base64,{}",
            base64::Engine::encode(&base64::engine::general_purpose::STANDARD, &positions))}],
    });
    let path = common::scratch("screen").join("far.gltf");
    std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();
    path.display().to_string()
}

/// Property: over corpus models (tiny, large, far and huge coordinates) and sizes from 80×24 to
/// 240×70, after each of a few user steps, every number in the panel and the status line reads
/// back as the JSON state's value within the precision shown — never a cut number
/// (`7.105427357601002e-1` for 7.1e-15 once).
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn every_number_on_screen_is_the_states_value_at_every_size() {
    let mut scenes = vec!["@assignment".to_string(), far_scene()];
    match samples_dir() {
        Some(dir) => {
            for m in [
                "Fox/glTF/Fox.gltf",
                "Suzanne/glTF/Suzanne.gltf",
                "Avocado/glTF/Avocado.gltf",
                "RecursiveSkeletons/glTF-Binary/RecursiveSkeletons.glb",
                "NegativeScaleTest/glTF-Binary/NegativeScaleTest.glb",
                "CesiumMilkTruck/glTF-Binary/CesiumMilkTruck.glb",
                "MultipleScenes/glTF/MultipleScenes.gltf",
                "FlightHelmet/glTF/FlightHelmet.gltf",
            ] {
                scenes.push(dir.join(m).display().to_string());
            }
        }
        None => eprintln!("corpus models skipped: ../shared/gltf-samples not found"),
    }
    let mut failures = Vec::new();
    let mut seen_small = std::collections::BTreeSet::new();
    for scene in &scenes {
        // One script per scene: every size, a step between frames.
        let mut keys = String::new();
        for (i, (w, h)) in SIZES.iter().enumerate() {
            keys.push_str(&format!("<resize:{w}x{h}><dump>{}<dump>", STEPS[i % STEPS.len()]));
        }
        let (frames, states) = run(scene, &keys, SIZES[0]);
        for (k, (frame, state)) in frames.iter().zip(&states).enumerate() {
            let (w, h) = SIZES[k / 2];
            let ctx = format!("{scene} at {w}x{h}, frame {}", k + 1);
            assert_eq!(state["size"], json!([w, h]), "{ctx}");
            let seen = check_frame(frame, state, &ctx, &mut failures);
            if (w, h) == (80, 24) {
                seen_small.extend(seen);
            }
        }
    }
    assert!(failures.is_empty(), "{} numbers differ:\n{}", failures.len(), failures.join("\n"));
    // At 80×24 the essentials are there (a dropped line is allowed, a missing panel is not).
    for label in ["r", "d", "a", "det", "β γ t", "residual", "matrix"] {
        assert!(seen_small.contains(label), "{label} never shown at 80x24: {seen_small:?}");
    }
}

/// The status line (the first of the two bottom rows) and the hint line of a frame.
fn bottom(frame: &str) -> (String, String) {
    let rows: Vec<&str> = frame.lines().collect();
    let n = rows.len();
    (rows[n - 2].to_string(), rows[n - 1].to_string())
}

/// `w` always shows the walkthrough: with the scene panel open at any width, with the system
/// panel off, on a screen too small for a panel (once only the key hints changed below 144
/// columns with the scene panel open, or with `p`).
#[test]
fn the_walkthrough_appears_wherever_it_is_opened() {
    for (w, h) in [(80, 24), (100, 30), (120, 40), (143, 40), (160, 48), (200, 60), (90, 60), (40, 12)] {
        for before in ["", "s", "p", "sp"] {
            let keys = format!("a{before}w<Space><dump>");
            let (frames, states) = run("@assignment", &keys, (w, h));
            assert!(!states[0]["walkthrough"].is_null(), "{keys} at {w}x{h}: the walkthrough is open");
            assert!(frames[0].contains("Step 2/"), "{keys} at {w}x{h}: not on screen\n{}", frames[0]);
            let (_, hints) = bottom(&frames[0]);
            assert!(hints.contains("next"), "{keys} at {w}x{h}: {hints}");
        }
    }
}

/// When the focus is not the closest hit, the status line names both and says which is which,
/// as the JSON does with `occluded_by` (once `MISS  tri 210` meant "the pinned focus missed and
/// 210 is the closest hit", and a hidden focus read as a plain HIT).
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn the_status_line_says_which_triangle_is_which() {
    let Some(dir) = samples_dir() else { return };
    let helmet = dir.join("FlightHelmet/glTF/FlightHelmet.gltf").display().to_string();
    let fox = dir.join("Fox/glTF/Fox.gltf").display().to_string();
    let mut kinds = std::collections::BTreeSet::new();
    for (scene, keys) in [
        (&helmet, ":tri 90000<Enter>c<dump>"),
        (&helmet, "<dump>:tri 10<Enter><dump>c<dump><Left><Left><dump>"),
        (&fox, ":tri 3<Enter><dump>c<dump>:tri 416<Enter><dump><Up><Up><Up><Up><Up><Up><dump>"),
    ] {
        for size in [(80, 24), (160, 48)] {
            let (frames, states) = run(scene, keys, size);
            for (frame, state) in frames.iter().zip(&states) {
                let (status, _) = bottom(frame);
                let focus = state["triangle"]["index"].as_u64();
                let closest = state["closest"]["triangle"].as_u64();
                let (kind, want) = match (focus, closest, state["occluded_by"].as_u64()) {
                    (Some(f), Some(k), Some(_)) => {
                        ("hidden", format!("HIT  focus {f} · hidden behind tri {k} at t = "))
                    }
                    (Some(f), Some(k), None) if f != k => {
                        ("closest", format!("MISS  focus {f} · closest hit tri {k}"))
                    }
                    (Some(f), None, _) => ("no hit", format!("MISS  tri {f}")),
                    (_, Some(k), _) => ("hit", format!("HIT  tri {k}")),
                    (None, None, _) => ("nothing", "MISS  no hit".to_string()),
                };
                kinds.insert(kind);
                assert!(status.contains(&want), "{keys} at {size:?}: want '{want}' in\n{status}");
                if state["occluded_by"].as_u64().is_some() {
                    assert!(
                        frame.contains("is in front"),
                        "{keys}: the panel says the closest hit is in front\n{frame}"
                    );
                }
            }
        }
    }
    for kind in ["hidden", "closest", "hit"] {
        assert!(kinds.contains(kind), "the case '{kind}' was not met: {kinds:?}");
    }
}

/// However narrow the terminal, the hint line keeps `? help  q quit` (the other hints go
/// first), and no hint is cut.
#[test]
fn the_hint_line_keeps_help_and_quit() {
    for w in [40u16, 60, 80, 100, 120, 200] {
        let (frames, _) = run("@assignment", "a<dump>", (w, 24));
        let (_, hints) = bottom(&frames[0]);
        assert!(hints.trim_end().ends_with("? help  q quit"), "{w} columns: {hints}");
        // Every hint before them is whole: a key then its word, two spaces apart.
        let words: Vec<&str> = hints.trim().split("  ").collect();
        let all: Vec<String> = trisect::app::keymap::status_hints(false, false)
            .iter()
            .map(|(k, l)| format!("{k} {l}"))
            .collect();
        for word in &words {
            assert!(all.iter().any(|h| h == word), "{w} columns: '{word}' is not a whole hint in {hints}");
        }
    }
}

/// Below 40×12 a notice says what is needed instead of a broken layout (and `q` still quits);
/// from 40×12 on the layout is drawn, and a panel taller than the screen shows the verdict as
/// a word and ends with "more ↓" rather than stopping mid-way.
#[test]
fn small_terminals_get_a_notice_or_a_fitted_panel() {
    for (w, h) in [(39, 12), (40, 11), (20, 5), (30, 4)] {
        let (frames, _) = run("@assignment", "<dump>", (w, h));
        let text: String = frames[0].split_whitespace().collect::<Vec<_>>().join(" ");
        assert!(text.contains("terminal too small: need 40×12"), "{w}x{h}: {text}");
        assert!(!text.contains("Triangle"), "{w}x{h}: no layout under the notice");
    }
    let (frames, _) = run("@assignment", "<dump>", (40, 12));
    assert!(frames[0].contains("Triangle 0"), "40x12 is laid out:\n{}", frames[0]);
    for (w, h) in [(40, 12), (60, 16), (80, 20)] {
        let (frames, states) = run("@assignment", "a:ray 0,0.5,5 0,0,-1<Enter><dump>", (w, h));
        assert_eq!(states[0]["hit"], true);
        let panel: Vec<&str> =
            frames[0].lines().filter_map(|l| l.split_once('│').map(|(_, p)| p.trim())).collect();
        let shows_verdict = panel.iter().any(|l| *l == "HIT" || l.starts_with("█ █ █"));
        let last = panel.iter().rev().find(|l| !l.is_empty()).copied().unwrap_or("");
        assert!(
            shows_verdict || last == "more ↓",
            "{w}x{h}: neither the verdict nor 'more ↓'\n{}",
            frames[0]
        );
    }
}

/// The load's warnings reach the viewer (once MeshPrimitiveModes, instancing and an empty
/// scene opened silently): a count in the status line and the list, as `inspect` gives
/// it, under `:warnings` (at the top of help).
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn load_warnings_reach_the_viewer() {
    let empty = common::scratch("screen").join("empty.gltf");
    std::fs::write(&empty, r#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[]}],"scene":0}"#).unwrap();
    // GPU instancing that names no transform: one instance, with a warning.
    let bare = common::scratch("screen").join("bare-instancing.gltf");
    let tri: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0.].iter().flat_map(|v| v.to_le_bytes()).collect();
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&tri)
    );
    let json = serde_json::json!({"asset": {"version": "2.0"},
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "nodes": [{"mesh": 0, "extensions": {"EXT_mesh_gpu_instancing": {"attributes": {}}}}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}], "buffers": [{"byteLength": 36, "uri": uri}]});
    std::fs::write(&bare, json.to_string()).unwrap();
    let mut scenes = vec![empty.display().to_string(), bare.display().to_string()];
    if let Some(dir) = samples_dir() {
        scenes.push(dir.join("MeshPrimitiveModes/glTF/MeshPrimitiveModes.gltf").display().to_string());
    }
    for scene in &scenes {
        let loaded = trisect::scene::load(scene, &LoadOptions::default()).unwrap();
        assert!(!loaded.warnings.is_empty(), "{scene} loads with warnings");
        let (frames, _) = run(scene, "<dump>:warnings<Enter><dump>", (120, 40));
        let (status, _) = bottom(&frames[0]);
        let n = loaded.warnings.len();
        let count = if n == 1 { "1 warning".to_string() } else { format!("{n} warnings") };
        assert!(status.contains(&count), "{scene}: '{count}' not in {status}");
        for w in &loaded.warnings {
            let start: String = w.chars().take(40).collect();
            assert!(frames[1].contains(&start), "{scene}: '{start}' not listed\n{}", frames[1]);
        }
    }
    let (frames, _) = run("@assignment", "<dump>", (120, 40));
    assert!(!frames[0].contains("warning"), "the assignment has none");
}

/// Tab completes the command line through the real keys: a command name, then its argument
/// (`:sce<Tab>1<Enter>` switches scene; `:col<Tab><Tab> 16`'s name is completed).
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn tab_completes_the_command_line() {
    let (frames, _) = run("@assignment", ":th<Tab>l<Tab><dump>", (100, 30));
    assert_eq!(bottom(&frames[0]).1.trim_end(), ":theme light", "{}", bottom(&frames[0]).1);
    let Some(dir) = samples_dir() else { return };
    let scenes = dir.join("MultipleScenes/glTF/MultipleScenes.gltf").display().to_string();
    let (_, states) = run(&scenes, ":sce<Tab>1<Enter><dump>", (100, 30));
    assert_eq!(states[0]["scene"]["index"], 1);
}

/// Numbers mean indices everywhere and counts agree with their nouns: a scene switch says
/// which index it opened among which (`scenes 0–1`, not "1 of 2"), and one triangle is "1
/// triangle".
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn messages_number_from_zero_and_count_right() {
    let Some(dir) = samples_dir() else { return };
    let scenes = dir.join("MultipleScenes/glTF/MultipleScenes.gltf").display().to_string();
    let (frames, states) = run(&scenes, "S<dump>", (120, 40));
    let (status, message) = bottom(&frames[0]);
    let n = states[0]["scene"]["index"].as_u64().unwrap();
    let tris = states[0]["scene"]["triangles"].as_u64().unwrap();
    let noun = if tris == 1 { "triangle" } else { "triangles" };
    assert!(message.contains(&format!("scene {n}")) && message.contains("(scenes 0–1)"), "{message}");
    assert!(message.ends_with(&format!(": {tris} {noun}")), "{message}");
    assert!(status.contains(&format!("  {tris} {noun}")), "{status}");
    let (frames, _) = run("@assignment", "<dump>", (120, 40));
    assert!(bottom(&frames[0]).0.contains("  1 triangle  "), "{}", bottom(&frames[0]).0);
}
