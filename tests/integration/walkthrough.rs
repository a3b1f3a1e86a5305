//! The walkthrough as data: the page sequence for known systems (no swaps, swaps, singular,
//! grazing), exact fractions, the miss explanations, Cramer's rule and the convention
//! translator, the marks on each matrix, the exports (snapshots; the LaTeX compiles when a TeX
//! engine is installed and balances in any case) and `:export` from the TUI.

use crate::support as common;

use std::process::Command;

use common::Rng;
use glam::DVec3;
use trisect::app::action::Action;
use trisect::app::{App, AppOptions, update};
use trisect::generate::GenKind;
use trisect::geom::system::{self, StepOp};
use trisect::geom::{Ray, Solution, Triangle};
use trisect::render::{ColorMode, Emphasis};
use trisect::report::CastReport;
use trisect::scene::bvh::Rules;
use trisect::scene::{self, Scene, World};
use trisect::walkthrough::export::{latex, markdown};
use trisect::walkthrough::{self, Block, Built, Mark, NumFmt, Page, Walkthrough};

fn v(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}

fn assignment_tri() -> Triangle {
    Triangle::new(v(-2.0, -2.0, 1.0), v(2.0, -2.0, 1.0), v(0.0, 2.0, 1.0))
}

fn ray(o: DVec3, d: DVec3) -> Ray {
    Ray::new(o, d).expect("a valid ray")
}

fn assignment_ray() -> Ray {
    ray(v(0.0, -3.0, 2.0), v(4.0, 4.0, 1.0))
}

fn standard() -> Rules {
    Rules::default()
}

fn assignment_rules() -> Rules {
    Rules { assignment: true }
}

fn walk(tri: &Triangle, r: &Ray, rules: Rules, fmt: NumFmt, cramer: bool) -> (Built, Solution) {
    let s = system::solve(tri, r);
    (walkthrough::build(tri, r, &s, rules, fmt, cramer), s)
}

fn exact_pages(tri: &Triangle, r: &Ray) -> Vec<Page> {
    walk(tri, r, standard(), NumFmt::default(), false).0.pages
}

/// Titles and block kinds: the page sequence as data.
fn outline(pages: &[Page]) -> Vec<(String, Vec<&'static str>)> {
    pages.iter().map(|p| (p.title.clone(), p.blocks.iter().map(Block::kind).collect())).collect()
}

fn page<'a>(pages: &'a [Page], title: &str) -> &'a Page {
    pages.iter().find(|p| p.title == title).unwrap_or_else(|| {
        panic!("no page {title:?} in {:#?}", pages.iter().map(|p| &p.title).collect::<Vec<_>>())
    })
}

fn eqs(p: &Page) -> Vec<String> {
    p.blocks
        .iter()
        .filter_map(|b| match b {
            Block::Eq { plain, .. } => Some(plain.clone()),
            _ => None,
        })
        .collect()
}

fn last_matrix(p: &Page) -> &Block {
    p.matrices().last().unwrap_or_else(|| panic!("page {:?} has no matrix", p.title))
}

fn row_labels(b: &Block) -> Vec<String> {
    match b {
        Block::Matrix { rows, .. } => rows.clone(),
        _ => unreachable!("a matrix"),
    }
}

fn verdict(p: &Page) -> (bool, String) {
    p.blocks
        .iter()
        .find_map(|b| match b {
            Block::Verdict { hit, text } => Some((*hit, text.clone())),
            _ => None,
        })
        .unwrap_or_else(|| panic!("page {:?} has no verdict", p.title))
}

fn check<'a>(p: &'a Page, label: &str) -> (&'a walkthrough::Num, bool, &'a str) {
    p.blocks
        .iter()
        .find_map(|b| match b {
            Block::Check { label: l, value, holds, meaning } if l == label => {
                Some((value, *holds, meaning.as_str()))
            }
            _ => None,
        })
        .unwrap_or_else(|| panic!("no check {label:?} on {:?}", p.title))
}

fn st(x: &str) -> String {
    x.to_string()
}

#[test]
fn the_assignment_pages_in_order() {
    let pages = exact_pages(&assignment_tri(), &assignment_ray());
    let want: Vec<(String, Vec<&str>)> = vec![
        (st("Where the ray meets the triangle's plane"), vec!["text", "eq", "text", "eq", "text", "eq"]),
        (st("Three scalar equations"), vec!["text", "eq", "eq", "eq", "text"]),
        (st("Column 1 of A: a − b"), vec!["text", "matrix"]),
        (st("Column 2 of A: a − c"), vec!["text", "matrix"]),
        (st("Column 3 of A: d"), vec!["text", "matrix"]),
        (st("The right-hand side b = a − r"), vec!["text", "text", "matrix"]),
        (st("Column 1: choose the pivot"), vec!["text", "text", "matrix", "holds"]),
        (st("Column 2: choose the pivot"), vec!["text", "text", "matrix", "holds"]),
        (st("Column 3: choose the pivot"), vec!["text", "text", "matrix", "eq", "holds"]),
        (st("Back substitution: t"), vec!["text", "eq", "text", "eq", "matrix"]),
        (st("Back substitution: γ"), vec!["text", "eq", "text", "eq", "text", "eq", "matrix"]),
        (st("Back substitution: β"), vec!["text", "eq", "text", "eq", "text", "eq", "matrix"]),
        (st("Where the point is: the sign map"), vec!["text", "figure", "text"]),
        (
            st("The four conditions and the verdict"),
            vec!["eq", "check", "check", "check", "check", "text", "verdict", "text"],
        ),
    ];
    assert_eq!(outline(&pages), want);
    // The viewport highlights the edge or the ray as each column of A appears.
    let emph: Vec<Option<Emphasis>> = pages.iter().map(|p| p.emphasis).collect();
    assert_eq!(emph[2..5], [Some(Emphasis::EdgeAB), Some(Emphasis::EdgeAC), Some(Emphasis::Ray)]);
    // Columns appear one at a time: the new one marked, the later ones pending.
    let Block::Matrix { marks, .. } = last_matrix(&pages[3]) else { unreachable!() };
    assert_eq!(marks[0], [Mark::None, Mark::Changed, Mark::Pending]);
    // The substituted equation and the three scalar equations.
    assert_eq!(eqs(&pages[0])[1], "(0, -3, 2) + t·(4, 4, 1) = (-2, -2, 1) + β·(4, 0, 0) + γ·(2, 4, 0)");
    assert_eq!(
        eqs(&pages[1]),
        [
            "x:  0 + 4·t = -2 + 4·β + 2·γ   ⇒   -4·β − 2·γ + 4·t = -2",
            "y:  -3 + 4·t = -2 + 0·β + 4·γ   ⇒   0·β − 4·γ + 4·t = 1",
            "z:  2 + 1·t = 1 + 0·β + 0·γ   ⇒   0·β + 0·γ + 1·t = -1",
        ]
    );
    // What holds after each column, and det A from the pivots.
    let holds: Vec<String> = pages
        .iter()
        .flat_map(|p| p.blocks.iter())
        .filter_map(|b| match b {
            Block::Holds(h) => Some(h.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(
        holds,
        [
            "column 1 is already 0 below the pivot: nothing to eliminate",
            "column 2 is already 0 below the pivot: nothing to eliminate — A is upper triangular",
            "A is upper triangular with three nonzero pivots: back substitution can start",
        ]
    );
    assert_eq!(eqs(&pages[8]), ["det A = (-4)·(-4)·1 = 16   (0 row swaps)"]);
    assert!(pages[6].text().contains("|-4| = 4 in R1, |0| = 0 in R2, |0| = 0 in R3"), "{}", pages[6].text());
}

#[test]
fn back_substitution_shows_the_row_with_the_known_values_in_fractions() {
    let pages = exact_pages(&assignment_tri(), &assignment_ray());
    assert_eq!(eqs(page(&pages, "Back substitution: t")), ["1·t = -1", "t = -1 / 1 = -1"]);
    assert_eq!(
        eqs(page(&pages, "Back substitution: γ")),
        ["-4·γ + 4·t = 1", "-4·γ + 4·(-1) = 1", "γ = (1 − 4·(-1)) / (-4) = 5 / (-4) = -5/4"]
    );
    assert_eq!(
        eqs(page(&pages, "Back substitution: β")),
        [
            "-4·β − 2·γ + 4·t = -2",
            "-4·β − 2·(-5/4) + 4·(-1) = -2",
            "β = (-2 − (-2)·(-5/4) − 4·(-1)) / (-4) = (-1/2) / (-4) = 1/8"
        ]
    );
    // The same pages in decimals.
    let (built, _) = walk(&assignment_tri(), &assignment_ray(), standard(), NumFmt::decimals(4), false);
    assert_eq!(
        eqs(page(&built.pages, "Back substitution: β"))[2],
        "β = (-2 − (-2)·(-1.25) − 4·(-1)) / (-4) = -0.5 / (-4) = 0.125"
    );
}

#[test]
fn exact_fractions_for_the_assignment() {
    let (built, _) = walk(&assignment_tri(), &assignment_ray(), standard(), NumFmt::default(), false);
    assert_eq!(built.exact_unavailable, None);
    let c = page(&built.pages, "The four conditions and the verdict");
    assert_eq!(eqs(c), ["β = 1/8;  γ = -5/4;  t = -1;  α = 1 − β − γ = 17/8"]);
    let fmt = NumFmt::default();
    let shown = |label: &str| walkthrough::text::num(*check(c, label).0, fmt);
    assert_eq!(
        [shown("β ≥ 0"), shown("γ ≥ 0"), shown("t ≥ 0"), shown("β + γ ≤ 1")],
        ["1/8", "-5/4", "-1", "-9/8"]
    );
    // Decimals on request, with the precision asked for.
    let (dec, _) = walk(&assignment_tri(), &assignment_ray(), standard(), NumFmt::decimals(4), false);
    assert_eq!(
        eqs(page(&dec.pages, "The four conditions and the verdict"))[0],
        "β = 0.125;  γ = -1.25;  t = -1;  α = 1 − β − γ = 2.125"
    );
}

/// a − b = (1, 0, 4), a − c = (2, 1, 0), d = (0, 3, 1), a − r = (1, 2, 3): the largest entry of
/// column 1 is in R3, and after the first elimination column 2's is in R1.
fn swap_system() -> (Triangle, Ray) {
    let tri = Triangle::new(DVec3::ZERO, v(-1.0, 0.0, -4.0), v(-2.0, -1.0, 0.0));
    (tri, ray(v(-1.0, -2.0, -3.0), v(0.0, 3.0, 1.0)))
}

#[test]
fn row_swaps_keep_the_labels_travelling_with_the_rows() {
    let (tri, r) = swap_system();
    let (built, s) = walk(&tri, &r, standard(), NumFmt::default(), false);
    assert_eq!(s.system.a, [[1.0, 2.0, 0.0], [0.0, 1.0, 3.0], [4.0, 0.0, 1.0]]);
    assert_eq!(built.exact_unavailable, None);
    let steps: Vec<(String, Vec<String>)> = built.pages[6..]
        .iter()
        .filter(|p| p.matrices().count() > 0)
        .map(|p| (p.title.clone(), row_labels(last_matrix(p))))
        .collect();
    let l = |a: &str, b: &str, c: &str| vec![st(a), st(b), st(c)];
    assert_eq!(
        steps,
        [
            (st("Column 1: choose the pivot"), l("R1", "R2", "R3")),
            (st("Swap rows 1 and 3"), l("R3", "R2", "R1")),
            (st("Eliminate: clear column 1 of R1"), l("R3", "R2", "R1")),
            (st("Column 2: choose the pivot"), l("R3", "R2", "R1")),
            (st("Swap rows 2 and 3"), l("R3", "R1", "R2")),
            (st("Eliminate: clear column 2 of R2"), l("R3", "R1", "R2")),
            (st("Column 3: choose the pivot"), l("R3", "R1", "R2")),
            (st("Back substitution: t"), l("R3", "R1", "R2")),
            (st("Back substitution: γ"), l("R3", "R1", "R2")),
            (st("Back substitution: β"), l("R3", "R1", "R2")),
        ]
    );
    let e1 = page(&built.pages, "Eliminate: clear column 1 of R1");
    assert_eq!(eqs(e1), ["R1 ← R1 − (1/4)·R3", "m = 1 / 4 = 1/4"]);
    assert!(
        e1.blocks.iter().any(|b| matches!(b, Block::Holds(h) if h == "column 1 is cleared below the pivot"))
    );
    let e2 = page(&built.pages, "Eliminate: clear column 2 of R2");
    assert_eq!(eqs(e2), ["R2 ← R2 − (1/2)·R1", "m = 1 / 2 = 1/2"]);
    assert!(e2.blocks.iter().any(
        |b| matches!(b, Block::Holds(h) if h == "column 2 is cleared below the pivot — A is upper triangular")
    ));
    let p2 = page(&built.pages, "Column 2: choose the pivot");
    assert!(
        p2.text().contains("The pivot is 2 in R1: it is in row 3, so it is swapped up to row 2."),
        "{}",
        p2.text()
    );
    // Two swaps: det A is the product of the pivots, sign unchanged.
    let det = eqs(page(&built.pages, "Column 3: choose the pivot")).pop().unwrap();
    assert_eq!(det, "det A = 4·2·(25/8) = 25   (2 row swaps)");
    assert_eq!(s.det, 25.0);
    // The back substitution of β is in R3's row, now on top.
    assert!(page(&built.pages, "Back substitution: β").text().contains("Row 1, R3, has β"));
}

/// The marks of a step's matrix are exactly the entries the step changed.
fn assert_marks_are_the_changes(pages: &[Page], s: &Solution, what: &str) {
    let first =
        pages.iter().position(|p| p.title == "Column 1: choose the pivot").expect("elimination pages");
    for (k, st) in s.steps.iter().enumerate() {
        let p = &pages[first + k];
        let Block::Matrix { marks, cells, .. } = last_matrix(p) else { unreachable!() };
        for i in 0..3 {
            for j in 0..4 {
                assert_eq!(
                    cells[i][j].f.to_bits(),
                    st.matrix[i][j].to_bits(),
                    "{what}: step {k} cell {i},{j}"
                );
            }
        }
        let prev = if k == 0 {
            let mut m = [[0.0; 4]; 3];
            for i in 0..3 {
                m[i][..3].copy_from_slice(&s.system.a[i]);
                m[i][3] = s.system.b[i];
            }
            m
        } else {
            s.steps[k - 1].matrix
        };
        match st.op {
            StepOp::Swap { .. } | StepOp::Eliminate { .. } => {
                for i in 0..3 {
                    for j in 0..4 {
                        let changed = prev[i][j] != st.matrix[i][j];
                        assert_eq!(
                            marks[i][j] == Mark::Changed,
                            changed,
                            "{what}: {:?} entry ({i},{j}) {} → {}",
                            p.title,
                            prev[i][j],
                            st.matrix[i][j]
                        );
                    }
                }
            }
            StepOp::Pivot { row, col, .. } => {
                assert!(
                    marks.iter().flatten().all(|m| *m != Mark::Changed),
                    "{what}: a pivot changes nothing"
                );
                assert_eq!(marks[row][col], Mark::Pivot, "{what}");
            }
            _ => assert!(marks.iter().flatten().all(|m| *m != Mark::Changed), "{what}: {:?}", p.title),
        }
    }
}

#[test]
fn the_changed_entries_are_exactly_those_the_step_changed() {
    let (tri, r) = swap_system();
    for fmt in [NumFmt::default(), NumFmt::decimals(4)] {
        let (built, s) = walk(&tri, &r, standard(), fmt, false);
        assert_marks_are_the_changes(&built.pages, &s, "swap system");
    }
    let mut rng = Rng::new(20);
    for n in 0..300 {
        let tri = Triangle::new(rng.vec_signed() * 3.0, rng.vec_signed() * 3.0, rng.vec_signed() * 3.0);
        let r = ray(rng.vec_signed() * 5.0, rng.unit_vector() * (0.5 + rng.f64() * 4.0));
        let (built, s) = walk(&tri, &r, standard(), NumFmt::decimals(6), false);
        assert_marks_are_the_changes(&built.pages, &s, &format!("random system {n}: {tri:?} {r:?}"));
    }
}

#[test]
fn a_ray_parallel_to_the_triangle_stops_with_the_explanation() {
    let (built, s) = walk(
        &assignment_tri(),
        &ray(v(0.0, 0.0, 5.0), v(1.0, 0.5, 0.0)),
        standard(),
        NumFmt::default(),
        false,
    );
    let titles: Vec<(String, Vec<&str>)> = outline(&built.pages)[6..].to_vec();
    assert_eq!(
        titles,
        [
            (st("Column 1: choose the pivot"), vec!["text", "text", "matrix", "holds"]),
            (st("Column 2: choose the pivot"), vec!["text", "text", "matrix", "holds"]),
            (st("Column 3: choose the pivot"), vec!["text", "text", "matrix"]),
            (
                st("Stop: A is singular"),
                vec!["text", "text", "eq", "text", "text", "matrix", "text", "verdict"]
            ),
        ]
    );
    let last = built.pages.last().unwrap();
    assert_eq!(built.pages.iter().filter(|p| p.title.starts_with("The four conditions")).count(), 0);
    let t = last.text();
    for want in [
        "The best pivot of column 3 is exactly 0",
        "the ray is parallel to the triangle's plane",
        "det A = 0",
        "The condition number of A is infinite",
        "Singular matrix",
    ] {
        assert!(t.contains(want), "missing {want:?} in\n{t}");
    }
    assert!(!verdict(last).0);
    assert_eq!(last.emphasis, Some(Emphasis::Ray));
    assert!(matches!(s.steps.last().unwrap().op, StepOp::Stop { col: 2, .. }));
    // Column 1 and 2 went fine; the stop page marks column 3's candidates.
    let Block::Matrix { marks, .. } = last_matrix(last) else { unreachable!() };
    assert_eq!(marks[2][2], Mark::Pivot);
}

#[test]
fn a_degenerate_triangle_stops_at_its_second_column() {
    let flat = Triangle::new(DVec3::ZERO, v(1.0, 0.0, 0.0), v(2.0, 0.0, 0.0));
    let (built, _) =
        walk(&flat, &ray(v(0.5, 0.0, 1.0), v(0.0, 0.0, -1.0)), standard(), NumFmt::default(), false);
    let last = built.pages.last().unwrap();
    assert_eq!(last.title, "Stop: A is singular");
    let t = last.text();
    assert!(t.contains("The best pivot of column 2 is exactly 0"), "{t}");
    assert!(t.contains("the triangle is degenerate"), "{t}");
    // No "column cleared" claim on the page before a stop.
    assert!(!built.pages.iter().any(|p| p.text().contains("column 2 is already 0 below the pivot")));
}

#[test]
fn a_nearly_parallel_ray_stops_with_a_condition_estimate() {
    // Off the plane by 1e-17 per unit of d: the pivot is tiny, not zero.
    let (built, s) = walk(
        &assignment_tri(),
        &ray(v(0.0, 0.0, 5.0), v(1.0, 0.5, 1e-17)),
        standard(),
        NumFmt::default(),
        false,
    );
    assert!(matches!(s.status, trisect::geom::Status::Singular(_)), "{:?}", s.status);
    assert!(built.exact_unavailable.is_some(), "1e-17 is not a short decimal");
    let t = built.pages.last().unwrap().text();
    assert!(t.contains("zero, or tiny next to the column (|pivot| ≤"), "{t}");
    assert!(t.contains("is about") && t.contains("all of the ~16 significant digits would be lost"), "{t}");
    assert!(!t.contains("NaN"), "{t}");
}

#[test]
fn a_grazing_ray_says_how_many_digits_are_lost() {
    let r = ray(v(0.0, -5.0, 1.0 + 1e-9), v(0.0, 1.0, -1e-9));
    let (built, s) = walk(&assignment_tri(), &r, standard(), NumFmt::decimals(4), false);
    let trisect::geom::Status::Grazing { digits_lost } = s.status else { panic!("{:?}", s.status) };
    let g = built.pages.iter().find(|p| p.title.starts_with("A grazing ray")).expect("a grazing page");
    assert_eq!(g.title, format!("A grazing ray: about {digits_lost:.0} digits lost"));
    assert!(digits_lost > 6.0);
    assert!(g.text().contains(&format!("log10 κ ≈ {digits_lost:.1} digits lost")), "{}", g.text());
    assert_eq!(g.emphasis, Some(Emphasis::Ray));
    // The grazing page comes after the elimination and before the verdict.
    let titles: Vec<&str> = built.pages.iter().map(|p| p.title.as_str()).collect();
    let gi = titles.iter().position(|t| t.starts_with("A grazing ray")).unwrap();
    assert_eq!(titles[gi - 1], "Back substitution: β");
    assert_eq!(titles[gi + 1], "Where the point is: the sign map");
    assert_eq!(titles[gi + 2], "The four conditions and the verdict");
}

#[test]
fn fractions_fall_back_to_decimals_when_the_exact_replay_pivots_differently() {
    // a − b is (0.2, 0.2, 0) exactly — a tie, so the exact elimination keeps R1 — but
    // 0.3 − 0.1 = 0.19999999999999998 in f64, so the decimals pick R2.
    let tri = Triangle::new(v(0.3, 0.2, 0.0), v(0.1, 0.0, 0.0), v(-0.7, 0.2, -1.0));
    let r = ray(v(0.0, 0.0, 5.0), v(0.0, 1.0, 1.0));
    let (built, s) = walk(&tri, &r, standard(), NumFmt::default(), false);
    assert!(matches!(s.steps[0].op, StepOp::Pivot { row: 1, .. }), "{:?}", s.steps[0].op);
    let why = built.exact_unavailable.expect("no fractions");
    assert_eq!(
        why,
        "the exact replay parts from the decimals: in column 1 the decimals pick R2 as the pivot but the exact values pick R1 (their sizes differ only by rounding)"
    );
    assert!(built.pages.iter().all(|p| !p.text().contains("/5")), "decimals only");
}

fn conditions(tri: &Triangle, r: &Ray, rules: Rules) -> Page {
    walk(tri, r, rules, NumFmt::default(), false).0.pages.pop().unwrap()
}

#[test]
fn each_failed_condition_is_explained() {
    let tri = assignment_tri();
    let down = |x: f64, y: f64| ray(v(x, y, 5.0), v(0.0, 0.0, -1.0));
    // β = −1/4, γ = 1/2: outside edge ca.
    let p = conditions(&tri, &down(-2.0, 0.0), standard());
    assert_eq!(verdict(&p), (false, st("MISS — β < 0: the ray passes outside edge ca")));
    assert!(!check(&p, "β ≥ 0").1);
    assert_eq!(check(&p, "β ≥ 0").2, "β < 0: the ray passes outside edge ca");
    // β = 1/2, γ = −1/4: outside edge ab.
    let p = conditions(&tri, &down(-0.5, -3.0), standard());
    assert_eq!(verdict(&p), (false, st("MISS — γ < 0: the ray passes outside edge ab")));
    assert_eq!(check(&p, "γ ≥ 0").2, "γ < 0: the ray passes outside edge ab");
    // β = 3/4, γ = 1/2: outside edge bc.
    let p = conditions(&tri, &down(2.0, 0.0), standard());
    assert_eq!(verdict(&p), (false, st("MISS — β + γ > 1: the ray passes outside edge bc")));
    assert_eq!(walkthrough::text::num(*check(&p, "β + γ ≤ 1").0, NumFmt::default()), "5/4");
    // Inside, but behind the origin: t = −6.
    let behind = ray(v(0.0, 0.0, -5.0), v(0.0, 0.0, -1.0));
    let p = conditions(&tri, &behind, standard());
    assert_eq!(verdict(&p), (false, st("MISS — t < 0: the triangle is behind the ray's origin")));
    assert!(
        p.text().contains(
            "Under the assignment's rules (β ≥ 0, γ ≥ 0, β + γ ≤ 1 only) this would count as a hit"
        )
    );
    // Under assignment rules the same ray is accepted, with a note.
    let p = conditions(&tri, &behind, assignment_rules());
    let (hit, text) = verdict(&p);
    assert!(hit);
    assert_eq!(
        text,
        "HIT under assignment rules — but t < 0: a real ray would miss, the triangle is behind its origin"
    );
    assert_eq!(check(&p, "t ≥ 0").2, "t < 0: behind the origin — ignored under assignment rules");
    assert!(p.text().contains("Assignment rules are on: t < 0 is accepted here"));
    // A hit names the point, computed both ways.
    let p = conditions(&tri, &down(0.0, 0.0), standard());
    assert_eq!(verdict(&p), (true, st("HIT at (0, 0, 1) (r + t·d; a + β(b−a) + γ(c−a) = (0, 0, 1))")));
}

#[test]
fn cramer_determinants_are_det_a_times_x() {
    let (tri, r) = swap_system();
    let mut cases = vec![(assignment_tri(), assignment_ray()), (tri, r)];
    let mut rng = Rng::new(7);
    for _ in 0..100 {
        cases.push((
            Triangle::new(rng.vec_signed() * 2.0, rng.vec_signed() * 2.0, rng.vec_signed() * 2.0),
            ray(rng.vec_signed() * 4.0, rng.unit_vector() * 3.0),
        ));
    }
    for (tri, r) in &cases {
        let c = walkthrough::cramer(tri, r);
        let s = system::solve(tri, r);
        let Some(x) = s.x else { continue };
        for j in 0..3 {
            let want = c.det.f * x[j];
            let tol = 1e-9 * (c.det.f.abs() * x[j].abs()).max(c.dets[j].f.abs()).max(1e-300) * s.condition;
            assert!(
                (c.dets[j].f - want).abs() <= tol,
                "det A_{j} = {} but det A · x_{j} = {want} (tolerance {tol}) for {tri:?} {r:?}",
                c.dets[j].f
            );
            if let (Some(dq), Some(d), Some(xq)) = (c.dets[j].q, c.det.q, c.x.and_then(|x| x[j].q)) {
                assert_eq!(Some(dq), d.checked_mul(xq), "exactly, for {tri:?}");
            }
        }
    }
    // The assignment exactly: det A = 16, det A_j = 2, −20, −16.
    let c = walkthrough::cramer(&assignment_tri(), &assignment_ray());
    let q = |n: walkthrough::Num| n.q.map(|q| q.to_string()).unwrap();
    assert_eq!(q(c.det), "16");
    assert_eq!(c.dets.map(q), ["2", "-20", "-16"]);
    let (built, _) = walk(&assignment_tri(), &assignment_ray(), standard(), NumFmt::default(), true);
    let last_eq = |title: &str| eqs(page(&built.pages, title)).last().cloned().unwrap();
    assert_eq!(last_eq("Cramer's rule: β"), "β = det(A_β) / det(A) = 2 / 16 = 1/8");
    assert_eq!(last_eq("Cramer's rule: γ"), "γ = det(A_γ) / det(A) = -20 / 16 = -5/4");
    assert_eq!(last_eq("Cramer's rule: t"), "t = det(A_t) / det(A) = -16 / 16 = -1");
    // The expansion of det A, step by step, and what its sign says.
    let det_page = page(&built.pages, "Cramer's rule: det A");
    assert_eq!(
        eqs(det_page)[1..],
        [
            "  = (-4)·((-4)·1 − 4·0) − (-2)·(0·1 − 4·0) + 4·(0·0 − (-4)·0)",
            "  = (-4)·(-4) − (-2)·0 + 4·0",
            "  = 16 − 0 + 0 = 16",
        ][..],
        "{}",
        det_page.text()
    );
    // Möller–Trumbore divides minus the same determinants.
    assert_eq!(
        eqs(page(&built.pages, "Cramer's rule and Möller–Trumbore")),
        [
            "det_MT = e1·P = -16   and   −det A = -16",
            "u·det_MT = s·P = -2   and   −det(A_β) = -2",
            "v·det_MT = d·Q = 20   and   −det(A_γ) = 20",
            "t·det_MT = e2·Q = 16   and   −det(A_t) = 16",
        ]
    );
    let titles: Vec<&str> = built.pages.iter().map(|p| p.title.as_str()).collect();
    assert_eq!(
        titles[6..],
        [
            "Cramer's rule: det A",
            "Cramer's rule: β",
            "Cramer's rule: γ",
            "Cramer's rule: t",
            "Cramer's rule and Möller–Trumbore",
            "Where the point is: the sign map",
            "The four conditions and the verdict",
            "The same solution in other conventions"
        ]
    );
    // Singular: Cramer's rule says it would divide by zero.
    let (built, _) = walk(
        &assignment_tri(),
        &ray(v(0.0, 0.0, 5.0), v(1.0, 0.5, 0.0)),
        standard(),
        NumFmt::default(),
        true,
    );
    let last = built.pages.last().unwrap();
    assert_eq!(last.title, "Cramer's rule: det A");
    assert!(last.text().contains("Cramer's rule would divide by zero"), "{}", last.text());
}

#[test]
fn the_translator_maps_moller_trumbore_and_embree_onto_beta_gamma_t() {
    let mut cases = vec![(assignment_tri(), assignment_ray()), swap_system()];
    let mut rng = Rng::new(11);
    for _ in 0..200 {
        cases.push((
            Triangle::new(rng.vec_signed(), rng.vec_signed(), rng.vec_signed()),
            ray(rng.vec_signed() * 3.0, rng.unit_vector() * 2.0),
        ));
    }
    for (tri, r) in &cases {
        let s = system::solve(tri, r);
        let Some(x) = s.x else { continue };
        let c = walkthrough::conventions(tri, r, &s).expect("MT works where elimination does");
        let (t, u, vv) = c.mt;
        let tol = 1e-10 * s.condition.max(1.0);
        for (got, want, name) in [(u, x[0], "u = β"), (vv, x[1], "v = γ"), (t, x[2], "t")] {
            assert!(
                (got - want).abs() <= tol * (1.0 + want.abs()),
                "{name}: {got} vs {want} ± {tol} for {tri:?} {r:?}"
            );
        }
        assert_eq!(c.embree_uv, (x[0], x[1]));
        let scale = (tri.b - tri.a).length() * (tri.c - tri.a).length() * r.dir.length();
        assert!((c.mt_det + s.det).abs() <= 1e-13 * scale, "{} vs −{}", c.mt_det, s.det);
    }
    let (built, _) = walk(&assignment_tri(), &assignment_ray(), standard(), NumFmt::default(), true);
    let t = page(&built.pages, "The same solution in other conventions").text();
    assert!(t.contains("u = (r − a)·P / det = 0.125, v = d·Q / det = -1.25, t = e2·Q / det = -1"), "{t}");
    assert!(t.contains("(u, v) = (β, γ) = (0.125, -1.25)"), "{t}");
}

#[test]
fn every_triangle_of_an_icosphere_walks_through() {
    let scene = common::generated("ico.glb", GenKind::Icosphere { subdivisions: 1, radius: 2.0 });
    let mut rng = Rng::new(3);
    for i in 0..scene.len() {
        let tri = scene.triangle(i);
        let from = tri.centroid() + tri.normal().normalize() * 3.0 + rng.vec_signed() * 0.5;
        let r = ray(from, (tri.centroid() - from) * 0.7);
        for (fmt, cramer) in
            [(NumFmt::default(), false), (NumFmt::decimals(8), false), (NumFmt::default(), true)]
        {
            let (built, s) = walk(&tri, &r, standard(), fmt, cramer);
            for p in &built.pages {
                let t = p.text();
                assert!(!t.contains("NaN") && !t.contains("inf"), "triangle {i}: {t}");
            }
            if !cramer {
                // The set-up, one page a step, the sign map, the verdict.
                assert_eq!(built.pages.len(), 6 + s.steps.len() + 2, "triangle {i}");
                assert_marks_are_the_changes(&built.pages, &s, &format!("icosphere triangle {i}"));
            }
            let conditions = page(&built.pages, "The four conditions and the verdict");
            assert!(verdict(conditions).0, "triangle {i} is hit through its centroid");
        }
    }
}

fn report(scene: &Scene, origin: DVec3, dir: DVec3, triangle: Option<usize>, rules: Rules) -> CastReport {
    let bvh = World::new(scene.clone());
    CastReport::new(&bvh, ray(origin, dir), triangle, rules)
}

fn assignment_scene() -> Scene {
    scene::load("@assignment", &Default::default()).unwrap()
}

/// \begin/\end nest properly and braces balance (escaped ones aside); display maths and
/// dollar signs pair up.
fn assert_balanced(tex: &str, what: &str) {
    let mut envs: Vec<&str> = Vec::new();
    let mut rest = tex;
    while let Some(i) = rest.find("\\begin{").into_iter().chain(rest.find("\\end{")).min() {
        let is_begin = rest[i..].starts_with("\\begin{");
        let start = i + if is_begin { 7 } else { 5 };
        let end = start + rest[start..].find('}').expect("closed name");
        let name = &rest[start..end];
        if is_begin {
            envs.push(name);
        } else {
            assert_eq!(envs.pop(), Some(name), "{what}: \\end{{{name}}} without its \\begin");
        }
        rest = &rest[end..];
    }
    assert!(envs.is_empty(), "{what}: unclosed {envs:?}");
    let mut depth = 0i64;
    let mut dollars = 0;
    let mut chars = tex.chars();
    while let Some(c) = chars.next() {
        match c {
            '\\' => {
                chars.next();
            }
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                assert!(depth >= 0, "{what}: a closing brace too many");
            }
            '$' => dollars += 1,
            _ => {}
        }
    }
    assert_eq!(depth, 0, "{what}: unbalanced braces");
    assert_eq!(dollars % 2, 0, "{what}: odd number of $");
    assert_eq!(tex.matches("\\[").count(), tex.matches("\\]").count(), "{what}: \\[ and \\] pair up");
    assert!(!tex.contains("$$"), "{what}: $$ in LaTeX text is display maths by accident");
}

fn pdflatex() -> Option<std::path::PathBuf> {
    let ok = Command::new("pdflatex").arg("--version").output().is_ok_and(|o| o.status.success());
    if !ok {
        eprintln!("pdflatex is not installed: checking that the LaTeX balances instead of compiling it");
    }
    ok.then(|| std::path::PathBuf::from("pdflatex"))
}

fn assert_compiles(tex: &str, name: &str) {
    assert_balanced(tex, name);
    let Some(engine) = pdflatex() else { return };
    let dir = common::scratch(&format!("latex-{name}"));
    std::fs::write(dir.join("doc.tex"), tex).unwrap();
    let out = Command::new(engine)
        .args(["-halt-on-error", "-interaction=nonstopmode", "-no-shell-escape", "doc.tex"])
        .current_dir(&dir)
        .output()
        .expect("pdflatex runs");
    let log = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{name} does not compile:\n{}",
        log.lines().filter(|l| l.starts_with('!') || l.starts_with("l.")).collect::<Vec<_>>().join("\n")
    );
    assert!(dir.join("doc.pdf").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The Markdown's YAML header declares every non-ASCII character it uses for pandoc's
/// default PDF engine, and the declarations compile with pdflatex as pandoc's default
/// template loads it (T1, utf8, amsmath, amssymb), each character typeset once.
pub(crate) fn assert_unicode_declared(md: &str, what: &str) {
    let header = md.strip_prefix("---\nheader-includes: |\n").and_then(|r| r.split_once("\n---\n\n"));
    let Some((decls, body)) = header else { panic!("{what}: no YAML header:\n{}", &md[..md.len().min(300)]) };
    let mut used: Vec<char> = body.chars().filter(|c| !c.is_ascii()).collect();
    used.sort_unstable();
    used.dedup();
    for c in &used {
        let code = format!("\\DeclareUnicodeCharacter{{{:04X}}}{{", *c as u32);
        assert!(decls.contains(&code), "{what}: {c} (U+{:04X}) is not declared", *c as u32);
    }
    assert!(decls.is_ascii(), "{what}: the declarations are ASCII");
    let doc = format!(
        "\\documentclass{{article}}\n\\usepackage[T1]{{fontenc}}\n\\usepackage[utf8]{{inputenc}}\n\\usepackage{{amsmath,amssymb}}\n{decls}\n\\begin{{document}}\n{}\n\\end{{document}}\n",
        used.iter().map(char::to_string).collect::<Vec<_>>().join(" ")
    );
    if let Some(log) = common::pdflatex(doc.as_bytes(), &format!("unicode-{what}")) {
        assert!(!log.contains("Missing character"), "{what}: {log}");
    }
}

/// With pandoc installed, `pandoc doc.md -o doc.pdf` (its default engine, pdflatex) makes a
/// PDF without a warning; skipped with a message otherwise.
pub(crate) fn assert_pandoc_pdf(md: &str, what: &str) {
    if !Command::new("pandoc").arg("--version").output().is_ok_and(|o| o.status.success()) {
        eprintln!("pandoc is not installed: {what}'s Markdown is not turned into a PDF");
        return;
    }
    let dir = common::scratch(&format!("pandoc-{what}"));
    std::fs::write(dir.join("doc.md"), md).unwrap();
    let out = Command::new("pandoc").args(["doc.md", "-o", "doc.pdf"]).current_dir(&dir).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && dir.join("doc.pdf").is_file(), "{what}: pandoc failed: {err}");
    assert!(!err.contains("WARNING"), "{what}: {err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every `$$` stands on a line of its own, pairs up, and encloses no blank line (GitHub and
/// Pandoc end display maths at a blank line).
fn assert_markdown_math(md: &str, what: &str) {
    let mut open = false;
    for (n, line) in md.lines().enumerate() {
        if line.contains("$$") {
            assert_eq!(line, "$$", "{what}: line {} has $$ with other text", n + 1);
            open = !open;
        } else if open {
            assert!(!line.trim().is_empty(), "{what}: blank line inside display maths at line {}", n + 1);
        }
    }
    assert!(!open, "{what}: unclosed $$");
    let maths: String = md.split("$$").skip(1).step_by(2).collect::<Vec<_>>().join("\n");
    assert_balanced(&maths, what);
}

/// With pandoc installed, every `$$` block is read as display maths, by Pandoc's Markdown and
/// by its CommonMark (GitHub) reader.
fn assert_pandoc_reads_the_maths(md: &str, what: &str) {
    if !Command::new("pandoc").arg("--version").output().is_ok_and(|o| o.status.success()) {
        eprintln!("pandoc is not installed: the Markdown maths is checked structurally only");
        return;
    }
    let blocks = md.lines().filter(|l| *l == "$$").count() / 2;
    for reader in ["markdown", "gfm+tex_math_dollars"] {
        let mut child = Command::new("pandoc")
            .args(["-f", reader, "-t", "html", "--mathml"])
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .spawn()
            .expect("pandoc runs");
        use std::io::Write;
        child.stdin.take().unwrap().write_all(md.as_bytes()).unwrap();
        let out = child.wait_with_output().unwrap();
        assert!(out.status.success(), "{what}: pandoc -f {reader} failed");
        let html = String::from_utf8_lossy(&out.stdout);
        assert_eq!(html.matches("<math display=\"block\"").count(), blocks, "{what}: pandoc -f {reader}");
    }
}

#[test]
fn markdown_and_latex_exports() {
    let a = assignment_scene();
    let miss = report(&a, v(0.0, -3.0, 2.0), v(4.0, 4.0, 1.0), None, standard());
    let hit = report(&a, v(0.0, 0.0, 5.0), v(0.0, 0.0, -1.0), None, standard());
    let parallel = report(&a, v(0.0, 0.0, 5.0), v(1.0, 0.5, 0.0), None, standard());
    let behind = report(&a, v(0.0, 0.0, -5.0), v(0.0, 0.0, -1.0), None, assignment_rules());
    let exact = NumFmt::default();
    insta::assert_snapshot!("export_assignment_md", markdown(&a, &miss, exact));
    insta::assert_snapshot!("export_assignment_tex", latex(&a, &miss, exact));
    insta::assert_snapshot!("export_assignment_hit_decimals_md", markdown(&a, &hit, NumFmt::decimals(3)));
    insta::assert_snapshot!("export_parallel_md", markdown(&a, &parallel, exact));
    insta::assert_snapshot!("export_behind_assignment_rules_tex", latex(&a, &behind, exact));
    let mut ico = common::generated("ico-export.glb", GenKind::Icosphere { subdivisions: 1, radius: 1.0 });
    ico.name = "icosphere.glb".into();
    let swaps = report(&ico, v(0.3, 0.4, 3.0), v(-0.1, -0.1, -1.0), None, standard());
    assert!(swaps.solution.as_ref().unwrap().steps.iter().any(|s| matches!(s.op, StepOp::Swap { .. })));
    insta::assert_snapshot!("export_icosphere_md", markdown(&ico, &swaps, exact));
    let grazing = report(&a, v(0.0, -5.0, 1.0 + 1e-9), v(0.0, 1.0, -1e-9), Some(0), standard());
    let flat_scene = common::generated("flat.gltf", GenKind::SharedEdge);
    let in_plane = report(&flat_scene, v(-1.0, 0.2, 0.0), v(1.0, 0.0, 0.0), Some(0), standard());
    let nothing = report(&a, v(9.0, 9.0, 9.0), v(0.0, 0.0, 1.0), None, standard());
    // A typed triangle with a cancelling input: the "exact and f64" page, set verbatim.
    let typed =
        scene::builtin::typed_triangle([v(0.0, 0.0, 0.0), v(2.0, 1.0, 0.0), v(1.0, 3.0, 1.0)]).unwrap();
    let cancelling = report(&typed, v(1.0, 1.0, 5.0), v(2.000001, 1.0, 0.1), None, standard());
    assert!(markdown(&typed, &cancelling, exact).contains("Exact and f64 side by side"));
    let mut documents = vec![
        ("cancelling", &typed, &cancelling),
        ("miss", &a, &miss),
        ("hit", &a, &hit),
        ("parallel", &a, &parallel),
        ("behind", &a, &behind),
        ("swaps", &ico, &swaps),
        ("grazing", &a, &grazing),
        ("in-plane", &flat_scene, &in_plane),
    ];
    if a.len() == 1 {
        // The assignment scene has one triangle, so even a ray into the void has a focus.
        assert!(nothing.focus.is_some());
        documents.push(("void", &a, &nothing));
    }
    for (name, scene, r) in documents {
        for fmt in [exact, NumFmt::decimals(6)] {
            let md = markdown(scene, r, fmt);
            assert_unicode_declared(&md, name);
            assert_pandoc_pdf(&md, name);
            assert_markdown_math(&md, name);
            assert_pandoc_reads_the_maths(&md, name);
            let tex = latex(scene, r, fmt);
            assert!(tex.is_ascii(), "{name}: the LaTeX is plain ASCII");
            assert_compiles(&tex, &format!("{name}-{}", fmt.exact));
        }
    }
}

#[test]
fn the_cli_writes_the_walkthrough() {
    let out = Command::new(env!("CARGO_BIN_EXE_trisect"))
        .args(["cast", "@assignment", "--origin", "0,-3,2", "--dir", "4,4,1", "--format", "latex"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let a = assignment_scene();
    let r = report(&a, v(0.0, -3.0, 2.0), v(4.0, 4.0, 1.0), None, standard());
    assert_eq!(String::from_utf8(out.stdout).unwrap(), latex(&a, &r, NumFmt::default()));
    let out = Command::new(env!("CARGO_BIN_EXE_trisect"))
        .args(["cast", "@assignment", "--origin", "0,0,5", "--dir", "0,0,-1", "--format", "markdown"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let md = String::from_utf8(out.stdout).unwrap();
    assert!(md.starts_with("---\nheader-includes: |\n"), "the pandoc header first: {md}");
    assert!(md.contains("\n---\n\n# Ray–triangle intersection, step by step\n"), "{md}");
    assert!(md.contains("**HIT**"), "{md}");
}

fn app() -> App {
    let s = assignment_scene();
    let bvh = World::new(s.clone());
    App::new(bvh, AppOptions::sized((100, 30)))
}

/// Runs a command as the driver would: its effect (a scene switch, an export) carried out.
fn run(app: &mut App, cmd: &str) {
    if let Some(effect) = update(app, Action::Run(cmd.to_string())) {
        trisect::driver::perform(app, effect);
    }
}

fn message(app: &App) -> (bool, String) {
    let m = app.input.message.clone().expect("a message");
    (m.error, m.text)
}

fn leftovers(dir: &std::path::Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp"))
        .collect()
}

#[test]
fn export_from_the_tui_is_atomic_and_refuses_to_overwrite() {
    let dir = common::scratch("export");
    let file = dir.join("notes.md");
    let _ = std::fs::remove_file(&file);
    let mut app = app();
    update(&mut app, Action::ToggleWalkthrough);
    run(&mut app, &format!("export {}", file.display()));
    let (err, text) = message(&app);
    assert!(!err, "{text}");
    assert!(text.starts_with(&format!("wrote {}", file.display())), "{text}");
    let first = std::fs::read_to_string(&file).unwrap();
    let r = report(app.scene(), v(0.0, -3.0, 2.0), v(4.0, 4.0, 1.0), None, standard());
    assert_eq!(first, markdown(app.scene(), &r, NumFmt::default()), "the export is the walkthrough shown");
    assert!(first.contains("-5/4"));
    // Again without `!`: refused, the file untouched.
    update(&mut app, Action::ToggleFractions);
    run(&mut app, &format!("export {}", file.display()));
    let (err, text) = message(&app);
    assert!(err, "{text}");
    assert_eq!(text, format!(":export {}: the file exists (add ! to overwrite)", file.display()));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), first);
    // With `!` it is replaced, now in decimals as the walkthrough shows them.
    run(&mut app, &format!("export! {}", file.display()));
    assert!(!message(&app).0, "{:?}", app.input.message);
    let second = std::fs::read_to_string(&file).unwrap();
    assert!(second.contains("-1.25") && !second.contains("-5/4"), "{second}");
    // LaTeX too; other names are refused.
    run(&mut app, &format!("export {}", dir.join("notes.tex").display()));
    assert!(!message(&app).0, "{:?}", app.input.message);
    assert!(std::fs::read_to_string(dir.join("notes.tex")).unwrap().starts_with("\\documentclass{article}"));
    run(&mut app, &format!("export {}", dir.join("notes.txt").display()));
    assert!(message(&app).1.ends_with("the name must end in .md or .tex"));
    assert!(!dir.join("notes.txt").exists());
    // A folder that does not exist: an error, and nothing left behind.
    run(&mut app, &format!("export {}", dir.join("missing/notes.md").display()));
    assert!(message(&app).0);
    assert_eq!(leftovers(&dir), Vec::<String>::new(), "no temporary file is left behind");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn precision_is_set_by_key_and_command() {
    let mut app = app();
    run(&mut app, "precision 6");
    assert_eq!(message(&app), (true, st(":precision: open the walkthrough first (w)")));
    update(&mut app, Action::ToggleWalkthrough);
    run(&mut app, "origin 0,0,5");
    update(&mut app, Action::AimAtCentroid);
    let w = |app: &App| -> Walkthrough { app.walk.clone().unwrap() };
    assert!(!w(&app).exact_available, "an aimed direction is not a short decimal");
    update(&mut app, Action::WalkJump(true));
    let beta = |app: &App| eqs(w(app).page().unwrap())[0].clone();
    assert!(beta(&app).starts_with("β ≈ 0.3333;"), "{}", beta(&app));
    let key = trisect::input::Key::char('#');
    assert_eq!(trisect::app::keymap::lookup(&key, true), Some(Action::CyclePrecision));
    update(&mut app, Action::CyclePrecision);
    assert_eq!(w(&app).precision, 6);
    assert!(beta(&app).starts_with("β ≈ 0.333333;"), "{}", beta(&app));
    run(&mut app, "precision 12");
    assert_eq!(message(&app), (false, st("decimals with 12 places")));
    assert!(beta(&app).starts_with("β ≈ 0.333333333333;"), "{}", beta(&app));
    run(&mut app, "precision 40");
    assert!(message(&app).0);
    assert_eq!(w(&app).precision, 12);
    // The mode line says what is shown and why fractions are not.
    let lines =
        trisect::ui::walk::lines(&w(&app), &trisect::ui::theme::Theme::for_mode(ColorMode::Mono), 200);
    let text: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    assert_eq!(text[1], "Gaussian elimination · 12 decimals: the inputs are not all small exact numbers");
}

/// Every page of many systems (the assignment's, swaps, misses of each kind, degenerate
/// triangles, random ones) in fractions and in decimals at 2 places: no sentence that is
/// false for its input.
#[test]
fn the_walkthrough_says_nothing_false() {
    let mut cases = vec![
        (assignment_tri(), assignment_ray()),
        (assignment_tri(), ray(v(0.0, 0.0, 5.0), v(0.0, 0.0, -1.0))),
        (assignment_tri(), ray(v(0.0, 0.0, 5.0), v(1.0, 0.0, 0.0))),
        swap_system(),
        // Degenerate: collinear, two coincident, three coincident vertices.
        (
            Triangle::new(DVec3::ZERO, v(1.0, 0.0, 0.0), v(2.0, 0.0, 0.0)),
            ray(v(0.5, 0.0, 1.0), v(0.0, 0.0, -1.0)),
        ),
        (Triangle::new(DVec3::ZERO, DVec3::ZERO, v(2.0, 0.0, 0.0)), ray(v(0.5, 0.0, 1.0), v(0.0, 0.0, -1.0))),
        (
            Triangle::new(v(1.0, 1.0, 1.0), v(1.0, 1.0, 1.0), v(1.0, 1.0, 1.0)),
            ray(v(0.5, 0.0, 1.0), v(0.0, 0.0, -1.0)),
        ),
    ];
    let mut rng = Rng::new(16);
    for _ in 0..60 {
        let q = |rng: &mut Rng| {
            v(
                (rng.f64() * 8.0).round() / 2.0,
                (rng.f64() * 8.0).round() / 2.0,
                (rng.f64() * 8.0).round() / 4.0,
            )
        };
        cases.push((
            Triangle::new(q(&mut rng), q(&mut rng), q(&mut rng)),
            ray(q(&mut rng) + v(0.0, 0.0, 3.0), q(&mut rng) - v(1.0, 1.0, 1.0)),
        ));
    }
    let unbracketed_numerator = regex_lite::Regex::new(r"(^|[ =(])-?\d+/\d+ / ").unwrap();
    let double_negative = regex_lite::Regex::new(r"R\d ← R\d − \(-").unwrap();
    for (tri, r) in &cases {
        for fmt in [NumFmt::default(), NumFmt::decimals(2)] {
            for cramer in [false, true] {
                let (built, s) = walk(tri, r, standard(), fmt, cramer);
                for p in &built.pages {
                    let text = p.text();
                    let what = format!("{tri:?} {r:?} {fmt:?} cramer {cramer}: page {:?}", p.title);
                    assert!(!double_negative.is_match(&text), "{what}: subtracting a negative:\n{text}");
                    assert!(
                        !unbracketed_numerator.is_match(&text),
                        "{what}: a fraction over a fraction without brackets:\n{text}"
                    );
                    assert!(
                        !text.contains("how the point moves as β grows") || text.contains("along b − a"),
                        "{what}"
                    );
                    if text.contains("multiplier at most 1") {
                        assert!(
                            !text.contains("The pivot is 0 "),
                            "{what}: a zero pivot keeps nothing small:\n{text}"
                        );
                    }
                    if tri.a == tri.b && tri.b == tri.c {
                        assert!(
                            !text.contains("are collinear"),
                            "{what}: one point is not 'collinear':\n{text}"
                        );
                    }
                    if p.title.starts_with("The same hit") {
                        assert!(s.hit(false), "{what}: titled a hit on a miss");
                    }
                }
            }
        }
    }
    // Rounded decimals are ≈, exact ones =: 1/8 at two places is ≈ 0.12; at four it is = 0.125.
    let (two, _) = walk(&assignment_tri(), &assignment_ray(), standard(), NumFmt::decimals(2), false);
    let (four, _) = walk(&assignment_tri(), &assignment_ray(), standard(), NumFmt::decimals(4), false);
    let (exact, _) = walk(&assignment_tri(), &assignment_ray(), standard(), NumFmt::default(), false);
    let all = |b: &Built| b.pages.iter().map(|p| p.text()).collect::<Vec<_>>().join("\n");
    assert!(all(&two).contains("β ≈ 0.12;") && !all(&two).contains("= 0.12"), "{}", all(&two));
    assert!(all(&four).contains("= 0.125") && !all(&four).contains("≈ 0.125"));
    assert!(
        all(&exact).contains("β = (-1/2) / (-4) = 1/8") || all(&exact).contains("= 1/8"),
        "{}",
        all(&exact)
    );
    // R2 ← R2 − (−1/8)·R3 is written R2 ← R2 + (1/8)·R3: some system of the cases has a
    // negative multiplier, and it reads as an addition.
    let any_plus = cases.iter().any(|(tri, r)| {
        let (b, _) = walk(tri, r, standard(), NumFmt::default(), false);
        b.pages.iter().any(|p| eqs(p).iter().any(|e| e.contains(" ← ") && e.contains(" + ")))
    });
    assert!(any_plus, "a negative multiplier is an addition");
    // The translator on a miss: titled for a solution, this system's numbers in fractions.
    let (with_cramer, _) = walk(&assignment_tri(), &assignment_ray(), standard(), NumFmt::default(), true);
    let t = page(&with_cramer.pages, "The same solution in other conventions").text();
    assert!(t.contains("This system: β = 1/8, γ = -5/4, t = -1"), "{t}");
}

/// The exports write a number times a number with \cdot (`2 \cdot \tfrac{1}{2}`, not
/// `2\,\tfrac{1}{2}`, which typesets as 2½).
#[test]
fn exports_put_an_operator_between_numbers() {
    let scene = assignment_scene();
    let juxtaposed = regex_lite::Regex::new(r"\\,(\d|-|\\tfrac|\\left)").unwrap();
    for (o, d) in [
        (v(0.0, 0.0, 5.0), v(0.0, 0.0, -1.0)),
        (v(0.0, -3.0, 2.0), v(4.0, 4.0, 1.0)),
        (v(1e6, 0.0, 2.0), v(-1e6, 0.0, -1.0)),
    ] {
        let rep = report(&scene, o, d, None, standard());
        let tex = latex(&scene, &rep, Default::default());
        let md = markdown(&scene, &rep, Default::default());
        for (what, text) in [("latex", &tex), ("markdown", &md)] {
            if let Some(m) = juxtaposed.find(text) {
                let at = m.start();
                panic!(
                    "{what} {o} {d}: a number beside a number: …{}…",
                    &text[at.saturating_sub(40)..(at + 40).min(text.len())]
                );
            }
        }
    }
}

/// r = (−L, 0, 2), d = (L, 0, −1) is exactly the centre hit of the assignment triangle
/// (β = 1/4, γ = 1/2, t = 1, det A = −16, a − r exact up to 2^53) for every L. At large L
/// trisect may give a cautious verdict, but nothing it says may be false: no ✗ beside a value
/// that satisfies its condition, no "singular" without "to working precision" (det A is not
/// 0), no numpy error (numpy would return numbers), no claim that a − r lost digits.
#[test]
fn huge_origins_get_true_explanations() {
    let scene = assignment_scene();
    let mut panels_with_conditions = 0;
    let mut lengths = Vec::new();
    for k in 3..=16 {
        for m in [1.0, 2.5, 6.0] {
            lengths.push(m * 10f64.powi(k));
        }
    }
    for l in lengths {
        let (o, d) = (v(-l, 0.0, 2.0), v(l, 0.0, -1.0));
        let rep = report(&scene, o, d, Some(0), standard());
        let text = rep.to_text(&scene);
        let mut pages_text = String::new();
        let mut checks = Vec::new();
        for fmt in [NumFmt::default(), NumFmt::decimals(4)] {
            let (built, _) = walk(&assignment_tri(), &ray(o, d), standard(), fmt, true);
            for p in &built.pages {
                pages_text.push_str(&p.text());
                pages_text.push('\n');
                for b in &p.blocks {
                    if let Block::Check { label, holds, meaning, .. } = b {
                        checks.push((label.clone(), *holds, meaning.clone()));
                    }
                }
            }
        }
        let what = format!("L = {l:e}");
        // The viewer's panel, at a size where it shows each condition on its own line.
        let mut app = App::new(World::new(scene.clone()), AppOptions::sized((140, 40)));
        update(&mut app, Action::SetRay { origin: o, dir: d });
        let panel = trisect::ui::panel::lines(
            &app,
            &trisect::ui::theme::Theme::for_mode(ColorMode::TrueColor),
            50,
            trisect::app::layout::PanelStyle::Side,
        )
        .into_lines()
        .iter()
        .map(|l| l.spans.iter().map(|s| s.content.as_ref()).collect::<String>())
        .collect::<Vec<_>>()
        .join("\n");
        panels_with_conditions += usize::from(panel.contains("β ≥ 0"));
        for line in text.lines().chain(panel.lines()) {
            for cond in ["β ≥ 0", "γ ≥ 0", "β + γ ≤ 1"] {
                if line.contains(cond) {
                    assert!(!line.contains('✗'), "{what}: {line}");
                }
            }
        }
        for (label, holds, meaning) in &checks {
            if label != "t ≥ 0" && !holds {
                assert!(meaning.starts_with("not known"), "{what}: {label} fails: {meaning}");
            }
        }
        for all in [&text, &pages_text, &panel] {
            assert!(!all.contains("lost the digits"), "{what}: a − r is exact here");
            assert!(!all.contains("would raise"), "{what}: det A = −16, numpy returns numbers");
            for line in all.lines().filter(|l| l.contains("singular")) {
                assert!(
                    line.contains("working precision"),
                    "{what}: 'singular' without 'to working precision': {line}"
                );
            }
            assert!(!all.contains("(its vertices are collinear)"), "{what}");
        }
    }
    assert!(
        panels_with_conditions >= 20,
        "the panel showed its conditions for {panels_with_conditions} lengths"
    );
}

/// A miss's verdict page says why its sign means a miss, in the vertices' shares, and
/// highlights where: the edge the point is outside of, or the line behind r (#16).
#[test]
fn a_miss_explains_its_sign_and_shows_its_edge() {
    let tri = assignment_tri();
    let cases = [
        // (r, d, the first failure's words, the emphasis)
        (DVec3::new(-1.5, 0.0, 5.0), "β is the share of b", "far side of that line from b", Emphasis::EdgeCA),
        (DVec3::new(0.0, -3.0, 5.0), "γ is the share of c", "far side of that line from c", Emphasis::EdgeAB),
        (
            DVec3::new(1.5, 1.5, 5.0),
            "α = 1 − β − γ is the share of a",
            "far side of that line from a",
            Emphasis::EdgeBC,
        ),
    ];
    for (origin, share, side, edge) in cases {
        let r = Ray::new(origin, DVec3::new(0.0, 0.0, -1.0)).unwrap();
        let (built, _) = walk(&tri, &r, Rules::default(), NumFmt::default(), false);
        let p = page(&built.pages, "The four conditions and the verdict");
        let why = p.blocks.iter().find_map(|b| match b {
            Block::Text(t) if t.starts_with("Why: ") => Some(t.clone()),
            _ => None,
        });
        let why = why.unwrap_or_else(|| panic!("{origin}: no Why"));
        assert!(why.contains(share) && why.contains(side), "{origin}: {why}");
        assert_eq!(p.emphasis, Some(edge), "{origin}");
        // The sign map before it puts the point in the region of that one failure.
        let map = page(&built.pages, "Where the point is: the sign map").text();
        let signs = match edge {
            Emphasis::EdgeCA => "signs (+, -, +) — outside edge ca only (β < 0)",
            Emphasis::EdgeAB => "signs (+, +, -) — outside edge ab only (γ < 0)",
            _ => "signs (-, +, +) — outside edge bc only (β + γ > 1)",
        };
        assert!(map.contains(signs), "{origin}: {map}");
        assert_eq!(map.matches('P').count(), 2, "P on the map, and in the sentence: {map}");
    }
    // t < 0: the line behind r, and the words for it.
    let r = Ray::new(DVec3::new(0.0, 0.0, 3.0), DVec3::new(0.0, 0.0, 1.0)).unwrap();
    let (built, _) = walk(&tri, &r, Rules::default(), NumFmt::default(), false);
    let p = page(&built.pages, "The four conditions and the verdict");
    assert_eq!(p.emphasis, Some(Emphasis::Behind));
    assert!(p.blocks.iter().any(|b| matches!(b, Block::Text(t) if t.contains("meets the plane behind r"))));
    // A hit has no Why and no highlighted edge.
    let r = Ray::new(DVec3::new(0.0, 0.0, 5.0), DVec3::new(0.0, 0.0, -1.0)).unwrap();
    let (built, _) = walk(&tri, &r, Rules::default(), NumFmt::default(), false);
    let p = page(&built.pages, "The four conditions and the verdict");
    assert_eq!(p.emphasis, None);
    assert!(!p.blocks.iter().any(|b| matches!(b, Block::Text(t) if t.starts_with("Why: "))));
}

/// The singular stop page reads its last row as an equation: `0·t = −2` has no solution
/// (parallel), `0 = 0` infinitely many (in the plane, and why that is a miss); a triangle
/// without area is said as such (#16).
#[test]
fn singular_pages_read_the_last_row() {
    let stop_text = |tri: &Triangle, r: &Ray| -> String {
        let (built, _) = walk(tri, r, standard(), NumFmt::default(), false);
        let p = built.pages.iter().find(|p| p.title.starts_with("Stop: A is singular")).expect("a stop page");
        p.blocks
            .iter()
            .filter_map(|b| match b {
                Block::Text(t) => Some(t.clone()),
                _ => None,
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    let tri = assignment_tri();
    let parallel = stop_text(&tri, &ray(v(0.0, 0.0, 3.0), v(1.0, 0.0, 0.0)));
    assert!(
        parallel.contains("says 0·β + 0·γ + 0·t = -2. No t makes 0 equal to -2: the system has no solution"),
        "{parallel}"
    );
    assert!(!parallel.contains("infinitely many"), "{parallel}");
    let in_plane = stop_text(&tri, &ray(v(0.0, 0.0, 1.0), v(1.0, 1.0, 0.0)));
    assert!(in_plane.contains("says 0·β + 0·γ + 0·t = 0, which holds for every t"), "{in_plane}");
    assert!(
        in_plane.contains("infinitely many solutions") && in_plane.contains("calls it a miss"),
        "{in_plane}"
    );
    let flat = Triangle::new(v(0.0, 0.0, 1.0), v(1.0, 0.0, 1.0), v(2.0, 0.0, 1.0));
    let degenerate = stop_text(&flat, &ray(v(0.5, 1.0, 3.0), v(0.0, 0.0, -1.0)));
    assert!(degenerate.contains("the triangle has no area"), "{degenerate}");
}

/// Cramer's determinants are expanded by cofactors on their pages, and the arithmetic shown
/// is right: for exact random systems each product m1j·Mj and the sum p1 − p2 + p3 = det
/// check out in exact rationals; det A's sign is read as the side the ray comes from (#16).
#[test]
fn cramer_expansions_add_up() {
    let frac = regex_lite::Regex::new(r"\(?(-?\d+)(?:/(\d+))?\)?").unwrap();
    let nums = |s: &str| -> Vec<(i128, i128)> {
        frac.captures_iter(s)
            .map(|c| (c[1].parse().unwrap(), c.get(2).map_or(1, |d| d.as_str().parse().unwrap())))
            .collect()
    };
    let eq = |a: (i128, i128), b: (i128, i128)| a.0 * b.1 == b.0 * a.1;
    let mul = |a: (i128, i128), b: (i128, i128)| (a.0 * b.0, a.1 * b.1);
    let add = |a: (i128, i128), b: (i128, i128)| (a.0 * b.1 + b.0 * a.1, a.1 * b.1);
    let neg = |a: (i128, i128)| (-a.0, a.1);
    let mut rng = Rng::new(23);
    let mut checked = 0;
    for _ in 0..40 {
        let q = |rng: &mut Rng| {
            v((rng.f64() * 8.0).round() / 2.0, (rng.f64() * 8.0).round() / 2.0, (rng.f64() * 6.0).round())
        };
        let tri = Triangle::new(q(&mut rng), q(&mut rng), q(&mut rng));
        let r = ray(q(&mut rng) + v(0.0, 0.0, 4.0), q(&mut rng) - v(1.0, 1.0, 3.0));
        let (built, s) = walk(&tri, &r, standard(), NumFmt::default(), true);
        if s.x.is_none() {
            continue;
        }
        for p in built.pages.iter().filter(|p| p.title.starts_with("Cramer's rule: ")) {
            let e = eqs(p);
            let Some(at) = e.iter().position(|l| l.contains(" = m11·(")) else { continue };
            let (worked, summed) = (nums(&e[at + 2]), nums(&e[at + 3]));
            if worked.len() != 6 || summed.len() != 4 {
                continue; // decimals (a number too large for the exact path)
            }
            let products = [mul(worked[0], worked[1]), mul(worked[2], worked[3]), mul(worked[4], worked[5])];
            for j in 0..3 {
                assert!(eq(products[j], summed[j]), "{}: term {j} of\n{}\n{}", p.title, e[at + 2], e[at + 3]);
            }
            let total = add(add(summed[0], neg(summed[1])), summed[2]);
            assert!(eq(total, summed[3]), "{}: the sum of {}", p.title, e[at + 3]);
            checked += 1;
        }
        let det_page = page(&built.pages, "Cramer's rule: det A").text();
        let side = if s.det < 0.0 { "det A < 0: d runs against n" } else { "det A > 0: d runs along n" };
        assert!(det_page.contains(side), "{det_page}");
    }
    assert!(checked >= 40, "only {checked} expansions checked");
}

/// "Exact and f64 side by side": shown where rounding matters (a grazing ray, or a solution
/// off by more than 2 ulps), each error in ulps consistent with the distance between the
/// f64 and the exact value rounded to f64.
#[test]
fn exact_and_f64_side_by_side_measures_each_error_in_ulps() {
    let tri = Triangle::new(v(0.0, 0.0, 0.0), v(2.0, 1.0, 0.0), v(1.0, 3.0, 1.0));
    let side = |d: DVec3| {
        let (b, _) = walk(&tri, &ray(v(1.0, 1.0, 5.0), d), standard(), NumFmt::default(), false);
        b.pages.into_iter().find(|p| p.title == "Exact and f64 side by side")
    };
    assert!(side(v(0.1, 0.2, -1.0)).is_none(), "an ordinary system has no such page");
    // A cancelling input: 2.000001 − 2 leaves the decimal's binary rounding.
    let p = side(v(2.000001, 1.0, 0.1)).expect("the page");
    let Some(Block::Figure(table)) = p.blocks.iter().find(|b| matches!(b, Block::Figure(_))) else {
        panic!("a table: {p:?}")
    };
    let mut checked = 0;
    for line in &table[1..] {
        let cols: Vec<&str> = line.split_whitespace().collect();
        let n = cols.len();
        let (exact, f, u) = (cols[n - 3], cols[n - 2].parse::<f64>().unwrap(), cols[n - 1]);
        let q = match exact.split_once('/') {
            Some((a, b)) => a.parse::<f64>().unwrap() / b.parse::<f64>().unwrap(),
            None => exact.parse::<f64>().unwrap(),
        };
        let ulp = |x: f64| (f64::from_bits(x.abs().to_bits() + 1) - x.abs()).max(f64::MIN_POSITIVE);
        let approx = (f - q) / ulp(if f == 0.0 { q } else { f });
        let shown = if u == "0" { 0.0 } else { u.parse::<f64>().unwrap() };
        // Shown to two decimals, or to three significant digits from 100 ulps on.
        assert!((shown - approx).abs() <= 0.5 + 5e-3 * approx.abs(), "{line}: {shown} vs {approx}");
        checked += 1;
    }
    assert!(checked >= 8, "{table:?}");
    assert!(p.text().contains("about 2 of f64's ~16 significant digits are lost"), "{}", p.text());
    assert!(p.text().contains("The error starts at R2 column 3"), "{}", p.text());
    // A grazing ray gets the page even when f64 lost nothing, and says so.
    let g = side(v(2.0, 1.0, 0.000001)).expect("the page for a grazing ray");
    assert!(
        g.text().contains("no digit of f64's ~16 is lost") && g.text().contains("condition number allowed"),
        "{}",
        g.text()
    );
    // A large-scale system (an origin 1e12 away, integers exact in f64): the cautious verdict
    // stands, and the page shows that f64 got β, γ and t exactly here.
    let far = ray(v(-1e12, 0.0, 2.0), v(1e12, 0.0, -1.0));
    let (b, _) = walk(&assignment_tri(), &far, standard(), NumFmt::default(), false);
    let p = b.pages.iter().find(|p| p.title == "Exact and f64 side by side").expect("the page at 1e12");
    let Some(Block::Figure(table)) = p.blocks.iter().find(|b| matches!(b, Block::Figure(_))) else {
        panic!()
    };
    assert!(
        table.iter().any(|l| l.split_whitespace().collect::<Vec<_>>() == ["beta", "1/4", "0.25", "0"]),
        "{table:?}"
    );
    assert!(p.text().contains("no digit of f64's ~16 is lost"), "{}", p.text());
    // In decimals there is no exact column to show.
    let (b, _) =
        walk(&tri, &ray(v(1.0, 1.0, 5.0), v(2.000001, 1.0, 0.1)), standard(), NumFmt::decimals(4), false);
    assert!(b.pages.iter().all(|p| p.title != "Exact and f64 side by side"));
}

/// In LaTeX the row labels stand outside the brackets, in an array of their own: with
/// pdflatex installed, each label column is measured to be exactly as tall and deep as its
/// matrix (so every label sits on its row), fractions included.
#[test]
fn latex_row_labels_outside_the_brackets_line_up_with_their_rows() {
    let tri = Triangle::new(v(0.0, 0.0, 0.0), v(2.0, 1.0, 0.0), v(1.0, 3.0, 1.0));
    let scene = scene::builtin::typed_triangle([tri.a, tri.b, tri.c]).unwrap();
    let r = report(&scene, v(1.0, 1.0, 5.0), v(0.125, 0.25, -1.0), None, standard());
    let tex = latex(&scene, &r, NumFmt::default());
    let mut pairs = Vec::new();
    let mut rest = tex.as_str();
    while let Some(i) = rest.find("\\begin{array}{r}\n\\vphantom") {
        let after = &rest[i..];
        let end = after.find("\\end{array}").unwrap() + "\\end{array}".len();
        let (labels, tail) = after.split_at(end);
        let open = tail.find("\\left[").unwrap() + "\\left[".len();
        let close = tail.find("\\right]").unwrap();
        pairs.push((labels.to_string(), tail[open..close].to_string()));
        rest = &tail[close..];
    }
    assert!(pairs.len() >= 8, "every augmented matrix has its labels outside: {}", pairs.len());
    assert!(tex.contains("\\tfrac"), "fractions in the rows");
    assert!(!tex.contains("\\begin{array}{r|"), "no label column inside a bracket");
    let mut doc = String::from(
        "\\documentclass{article}\n\\usepackage[T1]{fontenc}\n\\usepackage{amsmath,amssymb}\n\\renewcommand{\\arraystretch}{1.3}\n\\begin{document}\n",
    );
    for (labels, inner) in &pairs {
        doc += &format!(
            "\\setbox0=\\hbox{{${labels}$}}\\setbox1=\\hbox{{${inner}$}}\\typeout{{MEASURE \\the\\ht0/\\the\\dp0=\\the\\ht1/\\the\\dp1}}\n"
        );
    }
    doc += "Measured.\n\\end{document}\n";
    let Some(log) = common::pdflatex(doc.as_bytes(), "row-labels") else { return };
    let measures: Vec<&str> = log.lines().filter_map(|l| l.strip_prefix("MEASURE ")).collect();
    assert_eq!(measures.len(), pairs.len(), "{log}");
    for m in measures {
        let (l, r) = m.split_once('=').unwrap();
        assert_eq!(l, r, "labels and matrix differ in height/depth: {m}");
    }
}
