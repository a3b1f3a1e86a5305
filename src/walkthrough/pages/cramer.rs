//! Cramer's rule: det A, the three determinants with a column replaced by b, and their
//! quotients.

use super::{Ctx, Exact, VARS, VARS_TEX, exact_for};
use crate::geom::system::det3;
use crate::geom::{Ray, Status, System, Triangle};
use crate::render::Emphasis;
use crate::walkthrough::exact;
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

fn cramer_of(sys: &System, ex: Option<&Exact>) -> Cramer {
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
        Block::Eq { plain: format!("det A {}", cx.is(c.det)), latex: format!("\\det A {}", cx.is_t(c.det)) },
    ];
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
                Block::Eq {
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
                },
            ],
            emphasis: Some([Emphasis::EdgeAB, Emphasis::EdgeAC, Emphasis::Ray][j]),
        });
    }
}
