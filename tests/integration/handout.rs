//! `trisect handout`: exercises with an answer key, as LaTeX that compiles without a warning
//! (with pdflatex, when installed) and as Markdown with SVG figures; the key agrees with the
//! solver for every exercise; the canonical cases, given rays, a separate key, bad input.

use std::process::{Command, Stdio};

use crate::support::{pdflatex, scratch};
use trisect::geom::system;
use trisect::scene::{World, load};
use trisect::walkthrough::handout::canonical;

struct Run {
    code: i32,
    stderr: String,
}

fn trisect(args: &[&str]) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_trisect")).args(args).stdin(Stdio::null()).output().unwrap();
    let run = Run { code: out.status.code().unwrap(), stderr: String::from_utf8(out.stderr).unwrap() };
    assert!(!run.stderr.contains("panicked"), "{args:?}: {}", run.stderr);
    run
}

/// The key's verdict line of each exercise, in order.
fn verdicts(doc: &str) -> Vec<String> {
    doc.lines()
        .filter(|l| l.starts_with("A hit") || l.starts_with("A miss") || l.starts_with("No single"))
        .map(str::to_string)
        .collect()
}

#[test]
fn the_canonical_handout_compiles_and_its_key_is_the_solver() {
    let dir = scratch("handout-tex");
    let out = dir.join("notes.tex");
    let r = trisect(&[
        "handout",
        "-o",
        out.to_str().unwrap(),
        "--title",
        "Week 3: rays & triangles",
        "--author",
        "A. Teacher \\input{x}",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.contains("wrote") && r.stderr.contains("8 exercises"), "{}", r.stderr);
    let tex = std::fs::read_to_string(&out).unwrap();
    assert!(tex.is_ascii(), "the LaTeX is plain ASCII");
    assert!(tex.contains("\\title{Week 3: rays \\& triangles}"), "the title is escaped");
    assert!(tex.contains("\\textbackslash{}input"), "so is the author: no TeX runs from a name");
    assert_eq!(tex.matches("\\subsection*{Exercise").count(), 16, "8 exercises and 8 answers");
    assert_eq!(tex.matches("\\begin{picture}").count(), 7, "a figure for each case but the degenerate");
    assert!(tex.find("\\section*{Exercises}").unwrap() < tex.find("\\newpage").unwrap());
    if let Some(log) = pdflatex(tex.as_bytes(), "handout") {
        for bad in ["Warning", "Overfull", "Underfull", "Missing character"] {
            assert!(!log.contains(bad), "pdflatex said {bad}:\n{log}");
        }
    }
    // The key says what the solver says, case by case.
    let scene = load("@assignment", &Default::default()).unwrap();
    let cases = canonical(&scene.triangle(0), 0, "@assignment");
    let md_out = dir.join("notes.md");
    assert_eq!(trisect(&["handout", "-o", md_out.to_str().unwrap()]).code, 0);
    let md = std::fs::read_to_string(&md_out).unwrap();
    crate::walkthrough::assert_unicode_declared(&md, "handout-md");
    let said = verdicts(&md);
    assert_eq!(said.len(), cases.len(), "{md}");
    for (c, line) in cases.iter().zip(&said) {
        let s = system::solve(&c.tri, &c.ray);
        let expect = match (s.x, s.conditions.and_then(|k| k.first_failure(false))) {
            (None, _) => "No single solution".to_string(),
            (Some(_), None) => "A hit".to_string(),
            (Some(_), Some(f)) => format!("A miss: {}", trisect::safe::md_escape(f.inequality())),
        };
        assert!(line.starts_with(&expect), "{:?}: {line} (want {expect})", c.kind);
    }
    assert!(md.contains("β = 1/4, γ = 1/2, t = 1."), "exact answers: {md}");
    // Each figure the Markdown names is beside it, and is an SVG.
    for k in [1, 2, 3, 4, 5, 6, 8] {
        let name = format!("notes-{k}.svg");
        assert!(md.contains(&format!("]({name})")), "{name} is referenced");
        let svg = std::fs::read_to_string(dir.join(&name)).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    }
    assert!(!dir.join("notes-7.svg").exists(), "the degenerate triangle has no plane to draw");
    // Files are not overwritten without --force.
    let again = trisect(&["handout", "-o", out.to_str().unwrap()]);
    assert_eq!(again.code, 1, "{}", again.stderr);
    assert_eq!(trisect(&["handout", "-o", out.to_str().unwrap(), "--force"]).code, 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn given_rays_make_the_exercises_and_the_key_can_be_its_own_file() {
    let dir = scratch("handout-rays");
    let rays = dir.join("rays.txt");
    std::fs::write(&rays, "0 0 5 0 0 -1\n0 -3 2 4 4 1\n").unwrap();
    let (doc, key) = (dir.join("ex.tex"), dir.join("key.tex"));
    let r = trisect(&[
        "handout",
        "--rays",
        rays.to_str().unwrap(),
        "-o",
        doc.to_str().unwrap(),
        "--answers",
        key.to_str().unwrap(),
        "--assignment-rules",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let doc = std::fs::read_to_string(&doc).unwrap();
    let key = std::fs::read_to_string(&key).unwrap();
    assert!(!doc.contains("Answer key") && key.contains("Answer key"));
    assert!(doc.contains("t is not checked"), "assignment rules are stated");
    assert_eq!(doc.matches("\\subsection*{Exercise").count(), 2);
    assert!(doc.contains("r = (0, 0, 5), d = (0, 0, \\ensuremath{-}1)"), "{doc}");
    // The assignment's own ray: β = 1/8, γ = −5/4, a miss past edge ab.
    assert!(key.contains("\\ensuremath{\\beta} = 1/8, \\ensuremath{\\gamma} = \\ensuremath{-}5/4"), "{key}");
    for tex in [&doc, &key] {
        pdflatex(tex.as_bytes(), "handout-rays");
    }
    // A ray that hits nothing in a scene of many triangles has no triangle to ask about.
    let cube = dir.join("cube.glb");
    assert_eq!(trisect(&["gen", "cube", "--out", cube.to_str().unwrap()]).code, 0);
    std::fs::write(&rays, "9 9 9 0 0 1\n").unwrap();
    let e = trisect(&[
        "handout",
        cube.to_str().unwrap(),
        "--rays",
        rays.to_str().unwrap(),
        "-o",
        dir.join("c.md").to_str().unwrap(),
    ]);
    assert_eq!(e.code, 2, "{}", e.stderr);
    assert!(e.stderr.contains("rays.txt:1") && e.stderr.contains("give --triangle N"), "{}", e.stderr);
    let e = trisect(&["handout", "-o", dir.join("x.pdf").to_str().unwrap()]);
    assert_eq!(e.code, 2);
    assert!(e.stderr.contains("must end in .tex or .md"), "{}", e.stderr);
    let e = trisect(&[
        "handout",
        cube.to_str().unwrap(),
        "--triangle",
        "12",
        "-o",
        dir.join("c.md").to_str().unwrap(),
    ]);
    assert!(e.code == 2 && e.stderr.contains("the scene has 12 triangles"), "{}", e.stderr);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The canonical cases of a mesh's triangle (not the assignment's) are what they say too.
#[test]
fn canonical_cases_work_on_any_triangle() {
    let scene =
        load(&format!("{}/scenes/icosphere.glb", env!("CARGO_MANIFEST_DIR")), &Default::default()).unwrap();
    let world = World::new(scene);
    for i in [0, 7, 100] {
        let tri = world.scene().triangle(i);
        let cases = canonical(&tri, i, "icosphere.glb");
        let hit = system::solve(&cases[0].tri, &cases[0].ray);
        assert!(hit.hit(false), "triangle {i}");
        let x = hit.x.unwrap();
        assert!(
            (x[0] - 0.25).abs() < 1e-9 && (x[1] - 0.5).abs() < 1e-9 && (x[2] - 1.0).abs() < 1e-9,
            "{x:?}"
        );
        assert!(cases[4].ray.dir.dot(cases[0].ray.dir) < 0.0);
        // The exercise's triangle is the file's, rounded to about three digits of its size.
        let size = (tri.b - tri.a).length().max((tri.c - tri.a).length());
        let t = cases[0].tri;
        for (p, q) in [(t.a, tri.a), (t.b, tri.b), (t.c, tri.c)] {
            assert!((p - q).abs().max_element() <= 5e-3 * size, "{p} vs {q}");
        }
        assert!(cases[0].source.contains("rounded to"), "{}", cases[0].source);
        // Numbers a student can write down: short decimals (the grazing ray needs more).
        for c in &cases[..7] {
            for v in [c.tri.a, c.tri.b, c.tri.c, c.ray.origin, c.ray.dir] {
                for x in v.to_array() {
                    assert!(format!("{x}").trim_start_matches('-').len() <= 9, "{x} in {:?}", c.kind);
                }
            }
        }
        // The degenerate one has c on the line ab.
        let d = cases[6].tri;
        assert!((d.b - d.a).cross(d.c - d.a).length() <= 1e-12 * size * size, "{d:?}");
    }
}
