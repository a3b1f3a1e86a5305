//! The four conditions of the inside test (β ≥ 0, γ ≥ 0, β + γ ≤ 1, t ≥ 0), each with the
//! rounding tolerance it was judged with, and the failure that decides a miss.

use super::PLACEABLE_BOUND;

/// One of the four conditions of the inside test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Condition {
    /// The value tested (β, γ, β+γ or t).
    pub value: f64,
    /// Whether the condition holds, counting values within `tolerance` of the bound as on it.
    pub holds: bool,
    /// The rounding tolerance used: the forward error bound of the computed value.
    pub tolerance: f64,
    /// The edge: 0 (β, γ, t) or 1 (β + γ).
    bound: f64,
    /// `value ≥ bound` is wanted (else `value ≤ bound`).
    lower: bool,
}

impl Condition {
    pub(super) fn at_least(value: f64, bound: f64, tolerance: f64) -> Condition {
        Condition { value, holds: value >= bound - tolerance, tolerance, bound, lower: true }
    }

    pub(super) fn at_most(value: f64, bound: f64, tolerance: f64) -> Condition {
        Condition { value, holds: value <= bound + tolerance, tolerance, bound, lower: false }
    }

    /// How far the value is on the right side of the edge (negative: the wrong side).
    fn margin(&self) -> f64 {
        if self.lower { self.value - self.bound } else { self.bound - self.value }
    }

    /// Whether the condition is settled despite rounding: `Some(true)` when the value is on
    /// the right side of the edge by more than its error bound, `Some(false)` when on the
    /// wrong side by more, `None` when it is within its error bound of the edge.
    pub fn settled(&self) -> Option<bool> {
        let margin = self.margin();
        (margin.abs() > self.tolerance).then_some(margin > 0.0)
    }

    /// What can be said of the condition, to show beside its value: it holds (`Some(true)`,
    /// within its tolerance included), it fails beyond its error bound (`Some(false)`), or —
    /// when an unplaceable point has failed it as a whole — nothing beyond the value
    /// (`None`). A condition that fails on its own always fails beyond its error bound, so
    /// only an unplaceable point ever gives `None` or a holding value that `holds` refuses.
    pub fn known(&self) -> Option<bool> {
        if self.holds { Some(true) } else { self.settled() }
    }

    /// The condition holds only thanks to the rounding tolerance (the value is on the wrong
    /// side of the edge by less than the error bound).
    pub fn holds_by_tolerance(&self) -> bool {
        self.holds && self.margin() < 0.0
    }
}

/// β ≥ 0, γ ≥ 0, β + γ ≤ 1 and t ≥ 0, each with its value.
///
/// The comparisons are inclusive (edges and vertices count as hits) and allow for the
/// computed values' rounding error, bounded componentwise to first order by
/// `32u·(|A⁻¹|(|A||x̂| + |b|))`. That tolerance is what keeps a ray through an edge shared by
/// two triangles from slipping between them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conditions {
    /// β ≥ 0: the point is on c's side of edge ca… precisely, not outside edge ca.
    pub beta: Condition,
    /// γ ≥ 0: not outside edge ab.
    pub gamma: Condition,
    /// β + γ ≤ 1: not outside edge bc.
    pub sum: Condition,
    /// t ≥ 0: the point is not behind the ray's origin.
    pub t: Condition,
}

impl Conditions {
    /// The three barycentric conditions (the assignment's test).
    pub fn inside(&self) -> bool {
        self.beta.holds && self.gamma.holds && self.sum.holds
    }

    /// Hit: inside, and t ≥ 0 unless `assignment_rules` (which ignore t, as the assignment
    /// did).
    pub fn hit(&self, assignment_rules: bool) -> bool {
        self.inside() && (assignment_rules || self.t.holds)
    }

    /// The rounding error bound of β or γ exceeds [`PLACEABLE_BOUND`]: the system cannot
    /// place the point, and the three barycentric conditions fail.
    pub fn unplaceable(&self) -> bool {
        // Tolerances are never NaN (a non-finite bound is stored as infinity).
        self.placement_error() > PLACEABLE_BOUND
    }

    /// The larger rounding error bound of β and γ: how precisely the point is placed on the
    /// triangle (in units of the triangle).
    pub fn placement_error(&self) -> f64 {
        self.beta.tolerance.max(self.gamma.tolerance)
    }

    /// The first condition that fails, in the order β, γ, β+γ, t (t skipped under assignment
    /// rules); an unplaceable point before all.
    pub fn first_failure(&self, assignment_rules: bool) -> Option<Failure> {
        if self.unplaceable() {
            Some(Failure::Unplaceable)
        } else if !self.beta.holds {
            Some(Failure::Beta)
        } else if !self.gamma.holds {
            Some(Failure::Gamma)
        } else if !self.sum.holds {
            Some(Failure::Sum)
        } else if !assignment_rules && !self.t.holds {
            Some(Failure::T)
        } else {
            None
        }
    }
}

/// Which condition failed, with its geometric meaning.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Failure {
    /// β < 0.
    Beta,
    /// γ < 0.
    Gamma,
    /// β + γ > 1.
    Sum,
    /// t < 0.
    T,
    /// The rounding error bound of β or γ exceeds [`PLACEABLE_BOUND`].
    Unplaceable,
}

impl Failure {
    /// The failed inequality, e.g. `γ < 0`.
    pub fn inequality(self) -> &'static str {
        match self {
            Failure::Beta => "β < 0",
            Failure::Gamma => "γ < 0",
            Failure::Sum => "β + γ > 1",
            Failure::T => "t < 0",
            Failure::Unplaceable => "error bound of β, γ > 0.001",
        }
    }

    /// What it means geometrically.
    pub fn meaning(self) -> &'static str {
        match self {
            Failure::Beta => "the ray passes outside edge ca",
            Failure::Gamma => "the ray passes outside edge ab",
            Failure::Sum => "the ray passes outside edge bc",
            Failure::T => "the triangle is behind the ray's origin",
            Failure::Unplaceable => {
                "at this scale f64 cannot place the point on the triangle as closely as a hit needs, so the verdict is a cautious miss"
            }
        }
    }

    /// Why the sign means a miss, in terms of the point's shares of the vertices (the
    /// picture: the failing edge is highlighted, the plane point marked, a line behind r
    /// dashed). `None` for an unplaceable point, whose reason is not a sign.
    pub fn why(self) -> Option<&'static str> {
        Some(match self {
            Failure::Beta => {
                "β is the share of b in the point (r + t·d = αa + βb + γc, α + β + γ = 1). β = 0 on the line through c and a, edge ca extended; β < 0 puts the point on the far side of that line from b, so outside the triangle."
            }
            Failure::Gamma => {
                "γ is the share of c in the point (r + t·d = αa + βb + γc, α + β + γ = 1). γ = 0 on the line through a and b, edge ab extended; γ < 0 puts the point on the far side of that line from c, so outside the triangle."
            }
            Failure::Sum => {
                "α = 1 − β − γ is the share of a in the point (r + t·d = αa + βb + γc). β + γ = 1, that is α = 0, on the line through b and c, edge bc extended; β + γ > 1 makes α < 0 and puts the point on the far side of that line from a, so outside the triangle."
            }
            Failure::T => {
                "t is how far along d the ray's line meets the triangle's plane. t < 0 means it meets the plane behind r (the dashed line in the viewport): the ray only goes forward from r, so it never reaches the triangle, even where on screen it seems to pass across it."
            }
            Failure::Unplaceable => return None,
        })
    }

    /// A stable key for JSON.
    pub fn key(self) -> &'static str {
        match self {
            Failure::Beta => "beta",
            Failure::Gamma => "gamma",
            Failure::Sum => "sum",
            Failure::T => "t",
            Failure::Unplaceable => "unplaceable",
        }
    }
}
