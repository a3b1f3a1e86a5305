//! The four conditions and the verdict, and the same hit in other libraries' conventions.

use super::Ctx;
use crate::geom::mt;
use crate::geom::system::Failure;
use crate::geom::{Ray, Solution, Triangle};
use crate::render::Emphasis;
use crate::walkthrough::exact::Q;
use crate::walkthrough::text;
use crate::walkthrough::{Block, Num, Page};

pub(super) fn conditions_page(cx: &Ctx) -> Option<Page> {
    let (Some(x), Some(c)) = (cx.s.x, cx.s.conditions) else { return None };
    let rules = cx.rules;
    let xq = cx.ex.and_then(|e| e.solve.x);
    let sum_q = xq.and_then(|x| x[0].checked_add(x[1]));
    let alpha_q = sum_q.and_then(|s| Q::ONE.checked_sub(s));
    let v = |j: usize| Num::new(x[j], xq.map(|q| q[j]));
    let sum = Num::new(x[0] + x[1], sum_q);
    let alpha = Num::new(1.0 - x[0] - x[1], alpha_q);
    let tol_note = |cond: &crate::geom::system::Condition| {
        if cond.holds_by_tolerance() {
            format!(
                " (on the wrong side by less than its rounding tolerance {}: counted as on the edge)",
                text::sci(cond.tolerance)
            )
        } else {
            String::new()
        }
    };
    // An unplaceable point fails as a whole, but each condition is said as it is: settled
    // beyond its error bound either way, or not known.
    let unplaceable = |cond: &crate::geom::system::Condition| {
        let known = match cond.settled() {
            Some(true) => "holds beyond its error bound",
            Some(false) => "fails beyond its error bound",
            None => "not known: within its error bound of the edge",
        };
        format!(
            "{known}; but the point is unplaceable: β and γ are known only to within {} (more than {} of the triangle): {}",
            text::sci(c.placement_error()),
            crate::geom::system::PLACEABLE_BOUND,
            Failure::Unplaceable.meaning()
        )
    };
    let mut blocks = vec![
        Block::Eq {
            plain: format!(
                "β {};  γ {};  t {};  α = 1 − β − γ {}",
                cx.is(v(0)),
                cx.is(v(1)),
                cx.is(v(2)),
                cx.is(alpha)
            ),
            latex: format!(
                "\\beta {},\\quad \\gamma {},\\quad t {},\\quad \\alpha = 1 - \\beta - \\gamma {}",
                cx.is_t(v(0)),
                cx.is_t(v(1)),
                cx.is_t(v(2)),
                cx.is_t(alpha)
            ),
        },
        Block::Check {
            label: "β ≥ 0".into(),
            value: v(0),
            holds: c.beta.known() == Some(true),
            meaning: if c.beta.holds {
                format!("not outside edge ca{}", tol_note(&c.beta))
            } else if c.unplaceable() {
                unplaceable(&c.beta)
            } else {
                format!("{}: {}", Failure::Beta.inequality(), Failure::Beta.meaning())
            },
        },
        Block::Check {
            label: "γ ≥ 0".into(),
            value: v(1),
            holds: c.gamma.known() == Some(true),
            meaning: if c.gamma.holds {
                format!("not outside edge ab{}", tol_note(&c.gamma))
            } else if c.unplaceable() {
                unplaceable(&c.gamma)
            } else {
                format!("{}: {}", Failure::Gamma.inequality(), Failure::Gamma.meaning())
            },
        },
        Block::Check {
            label: "β + γ ≤ 1".into(),
            value: sum,
            holds: c.sum.known() == Some(true),
            meaning: if c.sum.holds {
                format!("not outside edge bc{}", tol_note(&c.sum))
            } else if c.unplaceable() {
                unplaceable(&c.sum)
            } else {
                format!("{}: {}", Failure::Sum.inequality(), Failure::Sum.meaning())
            },
        },
        Block::Check {
            label: "t ≥ 0".into(),
            value: v(2),
            holds: c.t.holds,
            meaning: match (c.t.holds, rules.assignment) {
                (true, _) => format!("the point is not behind the ray's origin{}", tol_note(&c.t)),
                (false, false) => "t < 0: the triangle is behind the ray's origin".into(),
                (false, true) => "t < 0: behind the origin — ignored under assignment rules".into(),
            },
        },
    ];
    let hit = c.hit(rules.assignment);
    let text = match c.first_failure(rules.assignment) {
        None if rules.assignment && !c.t.holds => {
            "HIT under assignment rules — but t < 0: a real ray would miss, the triangle is behind its origin"
                .to_string()
        }
        None => format!(
            "HIT at {} (r + t·d; a + β(b−a) + γ(c−a) = {})",
            text::dvec3(cx.ray.at(x[2]), cx.f.decimals),
            text::dvec3(cx.tri.point(x[0], x[1]), cx.f.decimals)
        ),
        Some(f) => format!("MISS — {}: {}", f.inequality(), f.meaning()),
    };
    if let Some(f) = c.first_failure(rules.assignment)
        && f != Failure::T
        && !c.t.holds
        && !rules.assignment
    {
        blocks.push(Block::Text("(t < 0 as well: the plane is behind the origin.)".into()));
    }
    if !rules.assignment && c.inside() && !c.t.holds {
        blocks.push(Block::Text("Under the assignment's rules (β ≥ 0, γ ≥ 0, β + γ ≤ 1 only) this would count as a hit: t ≥ 0 is what makes it a ray.".into()));
    }
    if rules.assignment && c.inside() && !c.t.holds {
        blocks.push(Block::Text("Assignment rules are on: t < 0 is accepted here, although the triangle is behind the ray's origin; the standard rules require t ≥ 0.".into()));
    }
    let failure = c.first_failure(rules.assignment);
    blocks.push(Block::Verdict { hit, text });
    if let Some(why) = failure.and_then(Failure::why) {
        blocks.push(Block::Text(format!("Why: {why}")));
    }
    // The picture shows where: the edge the point is outside of, or the line behind r.
    let emphasis = match failure {
        Some(Failure::Beta) => Some(Emphasis::EdgeCA),
        Some(Failure::Gamma) => Some(Emphasis::EdgeAB),
        Some(Failure::Sum) => Some(Emphasis::EdgeBC),
        Some(Failure::T) => Some(Emphasis::Behind),
        _ => None,
    };
    Some(Page { title: "The four conditions and the verdict".into(), blocks, emphasis })
}

/// The same hit in other libraries' conventions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conventions {
    /// Möller–Trumbore's determinant e1·(d × e2) with e1 = b − a, e2 = c − a (it is −det A).
    pub mt_det: f64,
    /// Möller–Trumbore's (t, u, v); u = β, v = γ.
    pub mt: (f64, f64, f64),
    /// Embree's and Open3D's (u, v) for vertices (v0, v1, v2) = (a, b, c): (β, γ).
    pub embree_uv: (f64, f64),
}

/// Möller–Trumbore on `tri` and `ray`, and the Embree/Open3D (u, v) of the solution.
/// `None` when the system is singular or Möller–Trumbore's determinant is zero.
pub fn conventions(tri: &Triangle, ray: &Ray, s: &Solution) -> Option<Conventions> {
    let x = s.x?;
    let m = mt::intersect(tri, ray)?;
    Some(Conventions { mt_det: m.det, mt: (m.t, m.u, m.v), embree_uv: (x[0], x[1]) })
}

pub(super) fn translator_page(cx: &Ctx) -> Option<Page> {
    let x = cx.s.x?;
    let c = conventions(cx.tri, cx.ray, cx.s)?;
    let n = |v: f64| text::decimal(v, cx.f.decimals);
    // This system's numbers as every other page shows them (fractions when exact and asked
    // for); Möller–Trumbore's are its own f64 arithmetic, so always decimals.
    let exact = |k: usize| text::num(Num::new(x[k], cx.ex.and_then(|e| e.solve.x).map(|q| q[k])), cx.f);
    let (t, u, v) = c.mt;
    // Under the standard rules: the other libraries all want t ≥ 0.
    let hit = cx.s.hit(false);
    Some(Page {
        title: if hit {
            "The same hit in other conventions"
        } else {
            "The same solution in other conventions"
        }
        .into(),
        blocks: vec![
            Block::Text(format!(
                "This system: β = {}, γ = {}, t = {} (t in units of d){}.",
                exact(0),
                exact(1),
                exact(2),
                if hit { "" } else { "; not a hit under t ≥ 0, so none of the libraries below reports it" }
            )),
            Block::Text(format!(
                "Möller–Trumbore (its own f64 arithmetic, in decimals): e1 = b − a, e2 = c − a, P = d × e2, Q = (r − a) × e1, det = e1·P = {}; u = (r − a)·P / det = {}, v = d·Q / det = {}, t = e2·Q / det = {}.",
                n(c.mt_det),
                n(u),
                n(v),
                n(t)
            )),
            Block::Eq {
                plain: "(t, u, v)_MT = (t, β, γ):   u = β,  v = γ".into(),
                latex: "(t, u, v)_{\\mathrm{MT}} = (t, \\beta, \\gamma)".into(),
            },
            Block::Text(format!(
                "Its det = e1·(d × e2) = −det[e1 | e2 | d] = −det A = {}, since det A = det[a−b | a−c | d] = det[e1 | e2 | d].",
                n(-cx.s.det)
            )),
            Block::Text(format!(
                "Embree and Open3D report (u, v) = (β, γ) = ({}, {}) for vertices (v0, v1, v2) = (a, b, c); the hit is (1 − u − v)·v0 + u·v1 + v·v2, and Embree's t is in units of the direction as given, like ours.",
                n(c.embree_uv.0),
                n(c.embree_uv.1)
            )),
            Block::Text(format!(
                "Barycentric weights of (a, b, c): (α, β, γ) = ({}, {}, {}), α = 1 − β − γ.",
                n(1.0 - x[0] - x[1]),
                n(x[0]),
                n(x[1])
            )),
        ],
        emphasis: None,
    })
}
