//! The set-up: the equation, the three scalar equations, A column by column and b.

use super::{Ctx, VARS, VARS_TEX, aug_block};
use crate::render::Emphasis;
use crate::walkthrough::text::{self, Term, combination};
use crate::walkthrough::{Block, Mark, Num, Page};

pub(super) fn equation_page(cx: &Ctx) -> Page {
    let [a, r, d] = [cx.input(0), cx.input(3), cx.input(4)];
    let ba = cx.col(0).map(std::ops::Neg::neg);
    let ca = cx.col(1).map(std::ops::Neg::neg);
    Page {
        title: "Where the ray meets the triangle's plane".into(),
        blocks: vec![
            Block::Text("A point on the ray is r + t·d; a point of the triangle's plane is a + β(b − a) + γ(c − a). They meet where".into()),
            Block::Eq {
                plain: "r + t·d = a + β(b − a) + γ(c − a)".into(),
                latex: "\\mathbf r + t\\,\\mathbf d = \\mathbf a + \\beta(\\mathbf b - \\mathbf a) + \\gamma(\\mathbf c - \\mathbf a)".into(),
            },
            Block::Text("With the numbers of this ray and triangle:".into()),
            Block::Eq {
                plain: format!(
                    "{} + t·{} = {} + β·{} + γ·{}",
                    cx.vec(r),
                    cx.vec(d),
                    cx.vec(a),
                    cx.vec(ba),
                    cx.vec(ca)
                ),
                latex: format!(
                    "{} + t\\,{} = {} + \\beta\\,{} + \\gamma\\,{}",
                    cx.tex_col(r),
                    cx.tex_col(d),
                    cx.tex_col(a),
                    cx.tex_col(ba),
                    cx.tex_col(ca)
                ),
            },
            Block::Text("Collect the unknowns on the left:".into()),
            Block::Eq {
                plain: "β(a − b) + γ(a − c) + t·d = a − r".into(),
                latex: "\\beta(\\mathbf a - \\mathbf b) + \\gamma(\\mathbf a - \\mathbf c) + t\\,\\mathbf d = \\mathbf a - \\mathbf r".into(),
            },
        ],
        emphasis: None,
    }
}

fn row_terms(cx: &Ctx, i: usize) -> [Term<'static>; 3] {
    [0, 1, 2].map(|j| Term { coef: cx.a(i, j), plain: VARS[j], latex: VARS_TEX[j] })
}

pub(super) fn scalar_page(cx: &Ctx) -> Page {
    let axes = ["x", "y", "z"];
    let [a, r, d] = [cx.input(0), cx.input(3), cx.input(4)];
    let ba = cx.col(0).map(std::ops::Neg::neg);
    let ca = cx.col(1).map(std::ops::Neg::neg);
    let mut blocks = vec![Block::Text(
        "One equation per coordinate, r_i + t·d_i = a_i + β(b − a)_i + γ(c − a)_i, then the unknowns moved to the left:"
            .into(),
    )];
    for i in 0..3 {
        let (lhs, lhs_tex) = combination(&row_terms(cx, i), cx.f, false);
        let factor = |n: Num| text::num_factor(n, cx.f);
        let tfactor = |n: Num| text::tex_factor(n, cx.f);
        blocks.push(Block::Eq {
            plain: format!(
                "{}:  {} + {}·t = {} + {}·β + {}·γ   ⇒   {lhs} = {}",
                axes[i],
                cx.n(r[i]),
                factor(d[i]),
                cx.n(a[i]),
                factor(ba[i]),
                factor(ca[i]),
                cx.n(cx.b(i))
            ),
            latex: format!(
                "{} + {}\\,t = {} + {}\\,\\beta + {}\\,\\gamma \\;\\Longrightarrow\\; {lhs_tex} = {}",
                cx.t(r[i]),
                tfactor(d[i]),
                cx.t(a[i]),
                tfactor(ba[i]),
                tfactor(ca[i]),
                cx.t(cx.b(i))
            ),
        });
    }
    blocks.push(Block::Text(
        "In matrix form A·x = b with x = [β, γ, t]: the coefficients of each unknown form a column of A, and R1, R2, R3 name the x, y and z equations."
            .into(),
    ));
    Page { title: "Three scalar equations".into(), blocks, emphasis: None }
}

pub(super) fn column_pages(cx: &Ctx, pages: &mut Vec<Page>) {
    let col_names = ["a − b", "a − c", "d"];
    let col_what = [
        "the edge from b to a, negated: as β grows the point moves along b − a, from a towards b (A holds a − b because the equation was rearranged as a − r = β(a − b) + γ(a − c) + t·d)",
        "the edge from c to a, negated: as γ grows the point moves along c − a, from a towards c",
        "the ray's direction, kept as given (never normalised), so t is in units of d",
    ];
    let emph = [Emphasis::EdgeAB, Emphasis::EdgeAC, Emphasis::Ray];
    for k in 0..3 {
        let cells = (0..3).map(|i| (0..3).map(|j| cx.a(i, j)).collect()).collect();
        let marks = (0..3)
            .map(|_| {
                (0..3)
                    .map(|j| match j.cmp(&k) {
                        std::cmp::Ordering::Less => Mark::None,
                        std::cmp::Ordering::Equal => Mark::Changed,
                        std::cmp::Ordering::Greater => Mark::Pending,
                    })
                    .collect()
            })
            .collect();
        pages.push(Page {
            title: format!("Column {} of A: {}", k + 1, col_names[k]),
            blocks: vec![
                Block::Text(format!("{} = {}: {}.", col_names[k], cx.vec(cx.col(k)), col_what[k])),
                Block::Matrix {
                    cols: col_names.iter().map(|s| s.to_string()).collect(),
                    rows: vec![],
                    cells,
                    marks,
                    augmented: false,
                },
            ],
            emphasis: Some(emph[k]),
        });
    }
}

pub(super) fn rhs_page(cx: &Ctx) -> Page {
    let b = [0, 1, 2].map(|i| cx.b(i));
    let (m, q) = cx.initial();
    Page {
        title: "The right-hand side b = a − r".into(),
        blocks: vec![
            Block::Text(format!(
                "b = a − r = {} − {} = {}: from the ray's origin to the vertex a.",
                cx.vec(cx.input(0)),
                cx.vec(cx.input(3)),
                cx.vec(b)
            )),
            Block::Text("The augmented matrix [A | b], rows labelled by the equation they came from:".into()),
            aug_block(&m, q, [0, 1, 2], |i, j| if j == 3 && i < 3 { Mark::Changed } else { Mark::None }),
        ],
        emphasis: None,
    }
}
