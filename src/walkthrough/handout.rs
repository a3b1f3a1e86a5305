//! Handouts: exercises on ray–triangle systems with an answer key, as LaTeX (figures as
//! base-LaTeX `picture`s, so a bare installation compiles them) or Markdown (figures as SVG
//! files beside it). The exercises are either the canonical cases of one triangle — a hit,
//! β < 0, γ < 0, β + γ > 1, t < 0, a parallel ray, a degenerate triangle, a grazing ray —
//! or the rays a teacher gives.

use glam::DVec3;

use super::exact::Q;
use super::export::{tex_text, with_pandoc_header};
use super::figure::{Figure, figure};
use super::text::{self, NumFmt};
use super::{Num, exact_solution};
use crate::geom::system::{self, Failure, Solution, Status};
use crate::geom::{Ray, Triangle};
use crate::safe::md_escape;
use crate::scene::bvh::Rules;

/// One exercise: a triangle and a ray, and what kind of case it is (for the key).
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// The canonical case it shows ("a hit", "β < 0", …), `None` for a given ray.
    pub kind: Option<&'static str>,
    /// The triangle.
    pub tri: Triangle,
    /// The ray.
    pub ray: Ray,
    /// Where the triangle came from (the scene's triangle N, or a variant of it).
    pub source: String,
}

/// `v` on the grid of `decimals` decimal places (each coordinate the f64 nearest a decimal
/// with that many places, which prints as that decimal).
fn grid(v: DVec3, decimals: i32) -> DVec3 {
    let k = 10f64.powi(decimals);
    DVec3::new((v.x * k).round() / k, (v.y * k).round() / k, (v.z * k).round() / k)
}

/// The canonical cases of `tri` (the scene's triangle `index`): rays built from the
/// triangle's own points and normal, so every case is what its name says for any triangle.
/// The numbers are short, for working by hand: the triangle is rounded to about three
/// significant digits of its size (said in the source line when that changes it), and the
/// rays to two places more, so the quarter points they aim at stay exact.
pub fn canonical(tri: &Triangle, index: usize, scene: &str) -> Vec<Case> {
    let size0 = (tri.b - tri.a).length().max((tri.c - tri.a).length()).max((tri.c - tri.b).length());
    let places =
        if size0 > 0.0 && size0.is_finite() { (2 - size0.log10().floor() as i32).clamp(0, 10) } else { 6 };
    let rounded = Triangle::new(grid(tri.a, places), grid(tri.b, places), grid(tri.c, places));
    let flat = |t: &Triangle| t.normal().length() == 0.0;
    let (tri, note) = if rounded == *tri || flat(&rounded) && !flat(tri) {
        (*tri, String::new())
    } else {
        (rounded, format!(", its vertices rounded to {places} decimal places"))
    };
    let ray_grid =
        |r: Ray, extra: i32| Ray { origin: grid(r.origin, places + extra), dir: grid(r.dir, places + extra) };
    let (e, f) = (tri.b - tri.a, tri.c - tri.a);
    let n = tri.normal();
    let m = n.abs().max_element();
    let n = if m > 0.0 { n / m } else { DVec3::Z };
    let size = e.length().max(f.length()).max((tri.c - tri.b).length());
    let above = grid(tri.point(0.25, 0.25) + n * size, places);
    let towards =
        |beta: f64, gamma: f64| ray_grid(Ray { origin: above, dir: tri.point(beta, gamma) - above }, 2);
    let source = format!("triangle {index} of {scene}{note}");
    let case = |kind, tri: Triangle, ray, source: &str| Case {
        kind: Some(kind),
        tri,
        ray,
        source: source.to_string(),
    };
    let hit = tri.point(0.25, 0.5);
    let degenerate = Triangle::new(tri.a, tri.b, grid(tri.a + e * 2.0, places));
    // The grazing ray leaves the plane by 1e-7 of the triangle's size: finer places.
    let lift = n * (size * 1e-7);
    let grazing = ray_grid(Ray { origin: hit - e + lift, dir: e - lift }, 10);
    vec![
        case("a hit", tri, towards(0.25, 0.5), &source),
        case("β < 0", tri, towards(-0.25, 0.5), &source),
        case("γ < 0", tri, towards(0.5, -0.25), &source),
        case("β + γ > 1", tri, towards(0.75, 0.5), &source),
        case(
            "t < 0 (the triangle is behind the ray)",
            tri,
            ray_grid(Ray { origin: above, dir: above - hit }, 2),
            &source,
        ),
        case("a ray parallel to the plane", tri, Ray { origin: above, dir: grid(e, places) }, &source),
        case(
            "a degenerate triangle",
            degenerate,
            towards(0.25, 0.5),
            &format!("{source}, with c moved onto the line ab (c = a + 2(b − a))"),
        ),
        case("a grazing ray", tri, grazing, &source),
    ]
}

/// A handout's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Handout {
    /// Title.
    pub title: String,
    /// Author, if given.
    pub author: Option<String>,
    /// The exercises.
    pub cases: Vec<Case>,
    /// The rules (assignment: t is not checked).
    pub rules: Rules,
}

/// What the key says about one case.
struct Answer {
    /// β, γ, t as shown (fractions where exact), when there is a single solution.
    x: Option<[String; 3]>,
    /// Hit or miss and why.
    verdict: String,
    /// A note (grazing: the digits lost).
    note: Option<String>,
    /// The figure, when the triangle has a plane.
    figure: Option<Figure>,
}

/// A number as a person would write it: a short decimal as that decimal (0.25, 0.00192), a
/// fraction that is not one as the fraction (1/3), anything else as the shortest decimal
/// that reads back as it.
fn typed(x: f64) -> String {
    if Q::from_f64(x).is_some() {
        return crate::fmt::short(x);
    }
    match Q::from_typed(x) {
        Some(q) => q.to_string(),
        None => crate::fmt::short(x),
    }
}

fn answer(c: &Case, rules: Rules) -> Answer {
    let s: Solution = system::solve(&c.tri, &c.ray);
    let exact = exact_solution(&c.tri, &c.ray, &s);
    let f = NumFmt { exact: true, decimals: 6 };
    let x = s.x.map(|x| [0, 1, 2].map(|i| text::num(Num::new(x[i], exact.map(|q| q[i])), f)));
    let (verdict, failure) = match (&s.status, s.conditions) {
        (Status::Singular(w), _) => {
            (format!("No single solution: {}. The convention counts this as a miss.", w.explain()), None)
        }
        (_, Some(cond)) => match cond.first_failure(rules.assignment) {
            None => ("A hit: β ≥ 0, γ ≥ 0, β + γ ≤ 1 and t ≥ 0 all hold.".to_string(), None),
            Some(fail) => (format!("A miss: {}, so {}.", fail.inequality(), fail.meaning()), Some(fail)),
        },
        _ => ("No single solution.".into(), None),
    };
    let note = match s.status {
        Status::Grazing { digits_lost } => Some(format!(
            "The ray grazes the triangle's plane: det A is tiny relative to its columns, and about {digits_lost:.0} of f64's 16 significant digits are lost."
        )),
        _ => None,
    };
    let edge = match failure {
        Some(Failure::Beta) => Some((2, 0)),
        Some(Failure::Gamma) => Some((0, 1)),
        Some(Failure::Sum) => Some((1, 2)),
        _ => None,
    };
    let t = s.x.map(|x| x[2]);
    let point = t.map(|t| c.ray.at(t));
    Answer { x, verdict, note, figure: figure(&c.tri, c.ray.origin, c.ray.dir, point, t, edge) }
}

fn task(rules: Rules) -> &'static str {
    if rules.assignment {
        "Set up A = [a − b | a − c | d] and b = a − r, solve A x = b for x = [β, γ, t] by Gaussian elimination with partial pivoting, and decide whether the ray hits the triangle (β ≥ 0, γ ≥ 0, β + γ ≤ 1; t is not checked). If it misses, say which condition fails."
    } else {
        "Set up A = [a − b | a − c | d] and b = a − r, solve A x = b for x = [β, γ, t] by Gaussian elimination with partial pivoting, and decide whether the ray hits the triangle (β ≥ 0, γ ≥ 0, β + γ ≤ 1 and t ≥ 0). If it misses, say which condition fails."
    }
}

/// a, b, c, r and d of a case, each as `x, y, z` joined by `sep`.
fn inputs(c: &Case, sep: &str) -> [String; 5] {
    [c.tri.a, c.tri.b, c.tri.c, c.ray.origin, c.ray.dir].map(|p| [p.x, p.y, p.z].map(typed).join(sep))
}

fn statement(c: &Case) -> String {
    let [a, b, cc, r, d] = inputs(c, ", ");
    format!("The triangle a = ({a}), b = ({b}), c = ({cc}) and the ray r = ({r}), d = ({d}).")
}

fn command(c: &Case) -> String {
    let [a, b, cc, r, d] = inputs(c, ",");
    format!(
        "trisect gen triangle --vertices \"{a} {b} {cc}\" --out ex.glb; trisect cast ex.glb --origin {r} --dir {d} --format markdown"
    )
}

/// The handout as LaTeX: the exercises and (unless `separate_key`) the key after a page
/// break; with `separate_key`, the key is the second document.
pub fn latex(h: &Handout, separate_key: bool) -> (String, Option<String>) {
    let head = |title: &str| {
        format!(
            "\\documentclass{{article}}\n\\usepackage[T1]{{fontenc}}\n\\usepackage{{amsmath,amssymb}}\n\\usepackage[margin=2cm]{{geometry}}\n\\title{{{}}}\n\\author{{{}}}\n\\date{{}}\n\\begin{{document}}\n\\maketitle\n% Long coordinates break lines loosely rather than overflow.\n\\sloppy\\hbadness=10000\n",
            tex_text(title),
            h.author.as_deref().map(tex_text).unwrap_or_default()
        )
    };
    let mut doc = head(&h.title);
    doc.push_str(&format!("\\section*{{Exercises}}\n{}\n\n", tex_text(task(h.rules))));
    for (k, c) in h.cases.iter().enumerate() {
        doc.push_str(&format!("\\subsection*{{Exercise {}}}\n{}\n\n", k + 1, tex_text(&statement(c))));
    }
    let mut key = String::new();
    key.push_str("\\section*{Answer key}\n");
    for (k, c) in h.cases.iter().enumerate() {
        let a = answer(c, h.rules);
        let kind = c.kind.map(|k| format!(": {k}")).unwrap_or_default();
        key.push_str(&format!("\\subsection*{{Exercise {}{}}}\n", k + 1, tex_text(&kind)));
        key.push_str(&format!("{}\n\n", tex_text(&format!("From {}.", c.source))));
        if let Some([b, g, t]) = &a.x {
            key.push_str(&format!("{}\n\n", tex_text(&format!("β = {b}, γ = {g}, t = {t}."))));
        }
        key.push_str(&format!("{}\n\n", tex_text(&a.verdict)));
        if let Some(n) = &a.note {
            key.push_str(&format!("{}\n\n", tex_text(n)));
        }
        match &a.figure {
            Some(f) => {
                key.push_str(&f.latex());
                key.push_str(&format!("{}\n\n", tex_text(&figure_caption(f))));
            }
            None => key.push_str(&format!("{}\n\n", tex_text("(No figure: the triangle has no plane.)"))),
        }
        // Ragged right, so a long command breaks at its spaces instead of overflowing.
        key.push_str(&format!(
            "{{\\raggedright\\small\\noindent\\texttt{{{}}}\\par}}\n\n",
            tex_text(&command(c))
        ));
    }
    if separate_key {
        doc.push_str("\\end{document}\n");
        let mut k = head(&format!("{}: answer key", h.title));
        k.push_str(&key);
        k.push_str("\\end{document}\n");
        (doc, Some(k))
    } else {
        doc.push_str("\\newpage\n");
        doc.push_str(&key);
        doc.push_str("\\end{document}\n");
        (doc, None)
    }
}

fn figure_caption(f: &Figure) -> String {
    let mut s = "The triangle's plane seen face on: r is the foot of the ray's origin, the dashed line the ray's shadow".to_string();
    s.push_str(if f.point.is_some() { " to the plane point P" } else { " (it never meets the plane)" });
    if f.behind {
        s.push_str(", which is behind the origin (t < 0)");
    }
    if f.point_off {
        s.push_str("; P is far off the figure");
    }
    if f.edge.is_some() {
        s.push_str("; the thick edge is the one P is outside of");
    }
    s.push('.');
    s
}

/// The handout as Markdown, its figures as SVG files named `{stem}-{k}.svg` (returned with
/// their contents); the key after a rule, or as the second document with `separate_key`.
pub fn markdown(
    h: &Handout,
    stem: &str,
    separate_key: bool,
) -> (String, Option<String>, Vec<(String, String)>) {
    let mut doc = format!("# {}\n\n", md_escape(&h.title));
    if let Some(a) = &h.author {
        doc.push_str(&format!("*{}*\n\n", md_escape(a)));
    }
    doc.push_str(&format!("## Exercises\n\n{}\n\n", md_escape(task(h.rules))));
    for (k, c) in h.cases.iter().enumerate() {
        doc.push_str(&format!("### Exercise {}\n\n{}\n\n", k + 1, md_escape(&statement(c))));
    }
    let mut key = String::from("## Answer key\n\n");
    let mut svgs = Vec::new();
    for (k, c) in h.cases.iter().enumerate() {
        let a = answer(c, h.rules);
        let kind = c.kind.map(|k| format!(": {k}")).unwrap_or_default();
        key.push_str(&format!("### Exercise {}{}\n\n", k + 1, md_escape(&kind)));
        key.push_str(&format!("From {}.\n\n", md_escape(&c.source)));
        if let Some([b, g, t]) = &a.x {
            key.push_str(&format!("β = {b}, γ = {g}, t = {t}.\n\n"));
        }
        key.push_str(&format!("{}\n\n", md_escape(&a.verdict)));
        if let Some(n) = &a.note {
            key.push_str(&format!("{}\n\n", md_escape(n)));
        }
        if let Some(f) = &a.figure {
            let name = format!("{stem}-{}.svg", k + 1);
            key.push_str(&format!("![Exercise {}]({name})\n\n{}\n\n", k + 1, md_escape(&figure_caption(f))));
            svgs.push((name, f.svg()));
        }
        key.push_str(&format!("```sh\n{}\n```\n\n", command(c)));
    }
    let trim = |mut s: String| {
        while s.ends_with("\n\n") {
            s.pop();
        }
        s
    };
    let done = |s: String| with_pandoc_header(&trim(s));
    if separate_key {
        let k = format!("# {}: answer key\n\n{key}", md_escape(&h.title));
        (done(doc), Some(done(k)), svgs)
    } else {
        doc.push_str("---\n\n");
        doc.push_str(&key);
        (done(doc), None, svgs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assignment() -> Triangle {
        Triangle::new(DVec3::new(-2.0, -2.0, 1.0), DVec3::new(2.0, -2.0, 1.0), DVec3::new(0.0, 2.0, 1.0))
    }

    #[test]
    fn every_canonical_case_is_what_its_name_says() {
        for tri in [
            assignment(),
            Triangle::new(DVec3::new(0.3, -1.2, 0.7), DVec3::new(2.1, 0.4, -0.5), DVec3::new(-0.8, 1.9, 1.3)),
        ] {
            let cases = canonical(&tri, 0, "@assignment");
            assert_eq!(cases.len(), 8);
            let rules = Rules::default();
            let solve = |c: &Case| system::solve(&c.tri, &c.ray);
            let fail = |c: &Case| solve(c).conditions.and_then(|k| k.first_failure(false));
            assert!(solve(&cases[0]).hit(false), "a hit");
            assert_eq!(fail(&cases[1]), Some(Failure::Beta));
            assert_eq!(fail(&cases[2]), Some(Failure::Gamma));
            assert_eq!(fail(&cases[3]), Some(Failure::Sum));
            assert_eq!(fail(&cases[4]), Some(Failure::T));
            assert!(matches!(solve(&cases[5]).status, Status::Singular(system::Singularity::ParallelRay)));
            assert!(matches!(
                solve(&cases[6]).status,
                Status::Singular(system::Singularity::DegenerateTriangle)
            ));
            let g = solve(&cases[7]);
            assert!(matches!(g.status, Status::Grazing { .. }) && g.hit(false), "{:?}", g.status);
            for c in &cases {
                assert!(
                    answer(c, rules).verdict.starts_with('A') || answer(c, rules).verdict.starts_with("No")
                );
            }
        }
    }

    #[test]
    fn the_assignment_cases_have_exact_answers_and_a_figure_each_but_the_degenerate() {
        let cases = canonical(&assignment(), 0, "@assignment");
        let a = answer(&cases[0], Rules::default());
        assert_eq!(a.x, Some(["1/4".to_string(), "1/2".to_string(), "1".to_string()]));
        for (k, c) in cases.iter().enumerate() {
            assert_eq!(answer(c, Rules::default()).figure.is_some(), k != 6, "case {k}");
        }
    }
}
