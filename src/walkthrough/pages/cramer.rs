//! Cramer's rule: det A, the three determinants with a column replaced by b, and their
//! quotients.

use super::{Ctx, Exact, VARS, VARS_TEX, exact_for};
use crate::geom::system::det3;
use crate::geom::{Ray, Status, System, Triangle};
use crate::render::Emphasis;
use crate::walkthrough::exact;
use crate::walkthrough::exact::Q;
use crate::walkthrough::text::{self};
use crate::walkthrough::{Block, Mark, Num, Page};

/// Cramer's rule for one system: det A, the three determinants with a column replaced by b,
/// and their quotients — exact when the inputs are.
#[derive(Debug, Clone, PartialEq)]
pub struct Cramer {
    /// det A.
    pub det: Num,
    /// det A_j, A with column j replaced by b.
    pub dets: [Num; 3],
    /// det A_j / det A (`None` when det A is zero).
    pub x: Option<[Num; 3]>,
    /// The matrices A_j.
    pub matrices: [[[Num; 3]; 3]; 3],
}

/// Cramer's rule on the system of `tri` and `ray`, with fractions when every input is a small
/// exact number.
pub fn cramer(tri: &Triangle, ray: &Ray) -> Cramer {
    let s = crate::geom::system::solve(tri, ray);
    let ex = exact_for(tri, ray, &s).ok();
    cramer_of(&s.system, ex.as_ref())
}

pub(super) fn cramer_of(sys: &System, ex: Option<&Exact>) -> Cramer {
    let det = det3(&sys.a);
    let det_q = ex.and_then(|e| exact::det3_q(&e.a));
    let mut dets = [Num::approx(0.0); 3];
    let mut matrices = [[[Num::approx(0.0); 3]; 3]; 3];
    for j in 0..3 {
        let m = sys.replaced_column(j);
        let mq = ex.map(|e| {
            let mut q = e.a;
            for i in 0..3 {
                q[i][j] = e.b[i];
            }
            q
        });
        dets[j] = Num::new(det3(&m), mq.as_ref().and_then(exact::det3_q));
        matrices[j] = [0, 1, 2].map(|r| [0, 1, 2].map(|c| Num::new(m[r][c], mq.map(|q| q[r][c]))));
    }
    let x = (det != 0.0 && det.is_finite()).then(|| {
        [0, 1, 2].map(|j| {
            let q = match (dets[j].q, det_q) {
                (Some(n), Some(d)) => n.checked_div(d),
                _ => None,
            };
            Num::new(dets[j].f / det, q)
        })
    });
    Cramer { det: Num::new(det, det_q), dets, x, matrices }
}

fn mul(a: Num, b: Num) -> Num {
    Num::new(a.f * b.f, a.q.zip(b.q).and_then(|(x, y)| x.checked_mul(y)))
}

fn sub(a: Num, b: Num) -> Num {
    Num::new(a.f - b.f, a.q.zip(b.q).and_then(|(x, y)| x.checked_sub(y)))
}

/// A number as a factor in LaTeX: in parentheses when negative or a fraction.
fn tex_factor(cx: &Ctx, n: Num) -> String {
    let s = cx.t(n);
    if s.starts_with('-') || s.contains("frac") { format!("\\left({s}\\right)") } else { s }
}

/// `a + b − c`-style joins: the terms of a first-row cofactor expansion, signs + − +.
fn alternate(parts: &[String], minus: &str, plus: &str) -> String {
    let mut out = String::new();
    for (j, p) in parts.iter().enumerate() {
        if j > 0 {
            out += if j == 1 { minus } else { plus };
        }
        out += p;
    }
    out
}

/// The cofactor expansion of det M along its first row, as blocks: the formula, the entries
/// put in, the three 2×2 minors worked out, the three products and the sum.
fn expansion(cx: &Ctx, name: &str, name_tex: &str, m: &[[Num; 3]; 3], det: Num) -> Vec<Block> {
    let f = |n: Num| text::num_factor(n, cx.f);
    let tf = |n: Num| tex_factor(cx, n);
    // Row 1's minors: the two columns left when column j is struck out.
    let cols = [(1, 2), (0, 2), (0, 1)];
    let minors: Vec<Num> =
        cols.iter().map(|&(c0, c1)| sub(mul(m[1][c0], m[2][c1]), mul(m[1][c1], m[2][c0]))).collect();
    let products: Vec<Num> = (0..3).map(|j| mul(m[0][j], minors[j])).collect();
    let entries: Vec<String> = (0..3)
        .map(|j| {
            let (c0, c1) = cols[j];
            format!("{}·({}·{} − {}·{})", f(m[0][j]), f(m[1][c0]), f(m[2][c1]), f(m[1][c1]), f(m[2][c0]))
        })
        .collect();
    let entries_tex: Vec<String> = (0..3)
        .map(|j| {
            let (c0, c1) = cols[j];
            format!(
                "{} \\cdot \\left({} \\cdot {} - {} \\cdot {}\\right)",
                tf(m[0][j]),
                tf(m[1][c0]),
                tf(m[2][c1]),
                tf(m[1][c1]),
                tf(m[2][c0])
            )
        })
        .collect();
    let worked: Vec<String> = (0..3).map(|j| format!("{}·{}", f(m[0][j]), f(minors[j]))).collect();
    let worked_tex: Vec<String> =
        (0..3).map(|j| format!("{} \\cdot {}", tf(m[0][j]), tf(minors[j]))).collect();
    // The first term needs no parentheses; the others follow a sign.
    let summed: Vec<String> =
        products.iter().enumerate().map(|(j, p)| if j == 0 { cx.n(*p) } else { f(*p) }).collect();
    let summed_tex: Vec<String> =
        products.iter().enumerate().map(|(j, p)| if j == 0 { cx.t(*p) } else { tf(*p) }).collect();
    vec![
        Block::Text(format!(
            "{name} by cofactors along the first row: each entry of row 1 times the 2×2 determinant left when its row and column are struck out, the signs alternating + − +."
        )),
        Block::Eq {
            plain: format!(
                "{name} = m11·(m22·m33 − m23·m32) − m12·(m21·m33 − m23·m31) + m13·(m21·m32 − m22·m31)"
            ),
            latex: format!(
                "{name_tex} = m_{{11}}(m_{{22}}m_{{33}} - m_{{23}}m_{{32}}) - m_{{12}}(m_{{21}}m_{{33}} - m_{{23}}m_{{31}}) + m_{{13}}(m_{{21}}m_{{32}} - m_{{22}}m_{{31}})"
            ),
        },
        Block::Eq {
            plain: format!("  = {}", alternate(&entries, " − ", " + ")),
            latex: format!("= {}", alternate(&entries_tex, " - ", " + ")),
        },
        Block::Eq {
            plain: format!("  = {}", alternate(&worked, " − ", " + ")),
            latex: format!("= {}", alternate(&worked_tex, " - ", " + ")),
        },
        Block::Eq {
            plain: format!("  = {} {}", alternate(&summed, " − ", " + "), cx.is(det)),
            latex: format!("= {} {}", alternate(&summed_tex, " - ", " + "), cx.is_t(det)),
        },
    ]
}

/// What det A is: a signed volume, and the side the ray comes from.
fn volume(det: Num) -> String {
    let side = if det.f < 0.0 {
        "det A < 0: d runs against n, so the ray comes from the side n points to, where a, b, c turn counter-clockwise (glTF's front face)"
    } else if det.f > 0.0 {
        "det A > 0: d runs along n, so the ray comes from the side where a, b, c turn clockwise (glTF's back face)"
    } else {
        "det A = 0: d lies in the plane of the two edges, and the box is flat"
    };
    format!(
        "det A is a signed volume: |det A| is the volume of the box (parallelepiped) spanned by a − b, a − c and d, and det[a−b | a−c | d] = ((a − b) × (a − c))·d = n·d, with n = (b − a) × (c − a) the normal of a, b, c by the right-hand rule. It is 0 exactly when d lies in the triangle's plane (the box is flat: the ray is parallel). {side}."
    )
}

/// Möller–Trumbore computes the same three determinants: its numerators are −det(A_β),
/// −det(A_γ), −det(A_t) and its determinant −det A, so its quotients are Cramer's.
fn mt_page(cx: &Ctx, c: &Cramer) -> Option<Page> {
    let (tri, ray) = (cx.tri, cx.ray);
    let (e1, e2, s) = (tri.b - tri.a, tri.c - tri.a, ray.origin - tri.a);
    let (p, q) = (ray.dir.cross(e2), s.cross(e1));
    let (det, nu, nv, nt) = (e1.dot(p), s.dot(p), ray.dir.dot(q), e2.dot(q));
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let neg = |n: Num| Num::new(-n.f, n.q.map(|q: Q| -q));
    let d = |v: f64| text::decimal(v, cx.f.decimals);
    let line = |what: &str, what_tex: &str, mt: f64, name: &str, name_tex: &str, n: Num| Block::Eq {
        plain: format!("{what} = {}   and   −{name} {}", d(mt), cx.is(neg(n))),
        latex: format!("{what_tex} = {} \\quad\\text{{and}}\\quad -{name_tex} {}", d(mt), cx.is_t(neg(n))),
    };
    Some(Page {
        title: "Cramer's rule and Möller–Trumbore".into(),
        blocks: vec![
            Block::Text(
                "Möller–Trumbore, the ray–triangle test most renderers use, is Cramer's rule in disguise. With e1 = b − a = −(a − b), e2 = c − a = −(a − c), s = r − a = −(a − r), P = d × e2 and Q = s × e1, each of its dot products is a scalar triple product — a 3×3 determinant of the columns used here, negated and reordered: det_MT = e1·(d × e2) = −det[e1 | e2 | d] = −det[−(a − b) | −(a − c) | d] = −det A, and in the same way each numerator is minus one of Cramer's determinants."
                    .into(),
            ),
            line("det_MT = e1·P", "\\det_{\\mathrm{MT}} = e_1 \\cdot P", det, "det A", "\\det A", c.det),
            line("u·det_MT = s·P", "u \\det_{\\mathrm{MT}} = s \\cdot P", nu, "det(A_β)", "\\det A_\\beta", c.dets[0]),
            line("v·det_MT = d·Q", "v \\det_{\\mathrm{MT}} = d \\cdot Q", nv, "det(A_γ)", "\\det A_\\gamma", c.dets[1]),
            line("t·det_MT = e2·Q", "t \\det_{\\mathrm{MT}} = e_2 \\cdot Q", nt, "det(A_t)", "\\det A_t", c.dets[2]),
            Block::Text(
                "(Möller–Trumbore's side in its own f64 arithmetic, in decimals.) Every one of the four is negated, so u = s·P / det_MT = det(A_β) / det A = β, v = γ and t = t: the two methods divide the same numbers. Möller–Trumbore saves work by sharing P between det_MT and u, and Q between v and t, and can stop as soon as u or v is out of [0, 1]."
                    .into(),
            ),
        ],
        emphasis: None,
    })
}

pub(super) fn cramer_pages(cx: &Ctx, pages: &mut Vec<Page>) {
    let c = cramer_of(cx.sys(), cx.ex);
    let a_block = Block::Matrix {
        cols: ["a − b", "a − c", "d"].iter().map(|s| s.to_string()).collect(),
        rows: vec![],
        cells: (0..3).map(|i| (0..3).map(|j| cx.a(i, j)).collect()).collect(),
        marks: vec![vec![Mark::None; 3]; 3],
        augmented: false,
    };
    let mut blocks = vec![
        Block::Text(
            "Cramer's rule: x_j = det(A_j) / det(A), where A_j is A with column j replaced by b. It needs det A ≠ 0."
                .into(),
        ),
        a_block,
    ];
    let a_nums: [[Num; 3]; 3] = [0, 1, 2].map(|i| [0, 1, 2].map(|j| cx.a(i, j)));
    blocks.extend(expansion(cx, "det A", "\\det A", &a_nums, c.det));
    blocks.push(Block::Text(volume(c.det)));
    let Some(x) = c.x.filter(|_| !matches!(cx.s.status, Status::Singular(_))) else {
        let why = match cx.s.status {
            Status::Singular(w) => w.explain().to_string(),
            _ => "A is singular".to_string(),
        };
        blocks.push(Block::Text(format!(
            "det A is zero (to working precision): Cramer's rule would divide by zero — {why}."
        )));
        blocks.push(Block::Verdict { hit: false, text: format!("MISS — singular system: {why}") });
        pages.push(Page { title: "Cramer's rule: det A".into(), blocks, emphasis: None });
        return;
    };
    pages.push(Page { title: "Cramer's rule: det A".into(), blocks, emphasis: None });
    for j in 0..3 {
        let cols: Vec<String> = (0..3)
            .map(|k| if k == j { "b".to_string() } else { ["a − b", "a − c", "d"][k].to_string() })
            .collect();
        pages.push(Page {
            title: format!("Cramer's rule: {}", VARS[j]),
            blocks: vec![
                Block::Text(format!("A_{} is A with column {} replaced by b:", VARS[j], j + 1)),
                Block::Matrix {
                    cols,
                    rows: vec![],
                    cells: c.matrices[j].iter().map(|r| r.to_vec()).collect(),
                    marks: (0..3)
                        .map(|_| (0..3).map(|k| if k == j { Mark::Changed } else { Mark::None }).collect())
                        .collect(),
                    augmented: false,
                },
            ]
            .into_iter()
            .chain(expansion(
                cx,
                &format!("det A_{}", VARS[j]),
                &format!("\\det A_{}", VARS_TEX[j]),
                &c.matrices[j],
                c.dets[j],
            ))
            .chain([Block::Eq {
                plain: format!(
                    "{} = det(A_{}) / det(A) = {} / {} {} {}",
                    VARS[j],
                    VARS[j],
                    text::fraction_factor(c.dets[j], cx.f),
                    text::num_factor(c.det, cx.f),
                    text::equals(x[j], cx.f),
                    cx.n(x[j])
                ),
                latex: format!(
                    "{} = \\frac{{\\det A_{}}}{{\\det A}} = \\frac{{{}}}{{{}}} = {}",
                    VARS_TEX[j],
                    VARS_TEX[j],
                    cx.t(c.dets[j]),
                    cx.t(c.det),
                    cx.t(x[j])
                ),
            }])
            .collect(),
            emphasis: Some([Emphasis::EdgeAB, Emphasis::EdgeAC, Emphasis::Ray][j]),
        });
    }
    if let Some(page) = mt_page(cx, &c) {
        pages.push(page);
    }
}
