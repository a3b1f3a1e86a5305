//! Exact rational arithmetic for the walkthrough: when every input is a small exact number
//! (integers and short decimals, as in the assignment scene), the elimination is replayed in
//! fractions so the learner sees β = 1/8, γ = −5/4, t = −1.

use std::cmp::Ordering;
use std::fmt;

/// A fraction `num/den` in lowest terms with `den > 0`. Arithmetic is checked: anything that
/// would overflow i128 yields `None`, and the caller falls back to decimals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Q {
    /// Numerator.
    pub num: i128,
    /// Denominator, positive.
    pub den: i128,
}

fn gcd(mut a: i128, mut b: i128) -> i128 {
    a = a.abs();
    b = b.abs();
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a.max(1)
}

impl Q {
    /// Zero.
    pub const ZERO: Q = Q { num: 0, den: 1 };
    /// One.
    pub const ONE: Q = Q { num: 1, den: 1 };

    /// `num/den` reduced; `None` when `den == 0`.
    pub fn new(num: i128, den: i128) -> Option<Q> {
        if den == 0 {
            return None;
        }
        let g = gcd(num, den);
        let s = if den < 0 { -1 } else { 1 };
        Some(Q { num: s * num / g, den: s * den / g })
    }

    /// The value of a "small exact" f64 as the decimal it prints as: an integer or a decimal
    /// with at most 6 digits after the point, below 1e12 in magnitude (0.1 is taken as the
    /// 1/10 the user typed, not as its binary approximation). Anything else is `None`.
    pub fn from_f64(x: f64) -> Option<Q> {
        if !x.is_finite() || x.abs() >= 1e12 {
            return None;
        }
        let s = format!("{x}");
        let (int, frac) = s.split_once('.').unwrap_or((&s, ""));
        if frac.len() > 6 || s.contains('e') {
            return None;
        }
        let digits: i128 = format!("{int}{frac}").parse().ok()?;
        Q::new(digits, 10i128.pow(frac.len() as u32))
    }

    /// The nearest f64.
    pub fn to_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }

    /// Sum.
    pub fn checked_add(self, o: Q) -> Option<Q> {
        let num = self.num.checked_mul(o.den)?.checked_add(o.num.checked_mul(self.den)?)?;
        Q::new(num, self.den.checked_mul(o.den)?)
    }

    /// Difference.
    pub fn checked_sub(self, o: Q) -> Option<Q> {
        self.checked_add(Q { num: -o.num, den: o.den })
    }

    /// Product.
    pub fn checked_mul(self, o: Q) -> Option<Q> {
        let g1 = gcd(self.num, o.den);
        let g2 = gcd(o.num, self.den);
        Q::new((self.num / g1).checked_mul(o.num / g2)?, (self.den / g2).checked_mul(o.den / g1)?)
    }

    /// Quotient; `None` for division by zero.
    pub fn checked_div(self, o: Q) -> Option<Q> {
        if o.num == 0 {
            return None;
        }
        self.checked_mul(Q { num: o.den, den: o.num }).and_then(|q| Q::new(q.num, q.den))
    }

    /// |q|.
    pub fn abs(self) -> Q {
        Q { num: self.num.abs(), den: self.den }
    }

    /// Is zero.
    pub fn is_zero(self) -> bool {
        self.num == 0
    }
}

impl PartialOrd for Q {
    fn partial_cmp(&self, o: &Q) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

impl Ord for Q {
    fn cmp(&self, o: &Q) -> Ordering {
        // den > 0, so cross-multiplication preserves order; fall back to f64 on overflow.
        match (self.num.checked_mul(o.den), o.num.checked_mul(self.den)) {
            (Some(a), Some(b)) => a.cmp(&b),
            _ => self.to_f64().total_cmp(&o.to_f64()),
        }
    }
}

impl fmt::Display for Q {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 { write!(f, "{}", self.num) } else { write!(f, "{}/{}", self.num, self.den) }
    }
}

/// The elimination replayed exactly, with the same pivot choices as the f64 one.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactSolve {
    /// `[A | b]` after each recorded step (same order as the f64 steps).
    pub matrices: Vec<[[Q; 4]; 3]>,
    /// The multipliers of the eliminations, in order.
    pub multipliers: Vec<Q>,
    /// x = [β, γ, t].
    pub x: [Q; 3],
    /// det A.
    pub det: Q,
}

/// Replays partial-pivoting elimination on `[A | b]` in fractions. `None` when an input is
/// not a small exact number, the system is singular, or numbers grow too large.
pub fn solve(a: &[[f64; 3]; 3], b: &[f64; 3]) -> Option<ExactSolve> {
    let mut qa = [[Q::ZERO; 3]; 3];
    let mut qb = [Q::ZERO; 3];
    for i in 0..3 {
        for j in 0..3 {
            qa[i][j] = Q::from_f64(a[i][j])?;
        }
        qb[i] = Q::from_f64(b[i])?;
    }
    solve_q(&qa, &qb)
}

/// [`solve`] on fractions.
pub fn solve_q(a: &[[Q; 3]; 3], b: &[Q; 3]) -> Option<ExactSolve> {
    let mut m = [[Q::ZERO; 4]; 3];
    for i in 0..3 {
        m[i][..3].copy_from_slice(&a[i]);
        m[i][3] = b[i];
    }
    let mut matrices = Vec::new();
    let mut multipliers = Vec::new();
    let mut det = Q::ONE;
    for col in 0..3 {
        let mut p = col;
        for r in col + 1..3 {
            if m[r][col].abs() > m[p][col].abs() {
                p = r;
            }
        }
        matrices.push(m); // the pivot step
        if m[p][col].is_zero() {
            return None;
        }
        if p != col {
            m.swap(p, col);
            det = Q { num: -det.num, den: det.den };
            matrices.push(m);
        }
        det = det.checked_mul(m[col][col])?;
        for r in col + 1..3 {
            if m[r][col].is_zero() {
                continue;
            }
            let f = m[r][col].checked_div(m[col][col])?;
            multipliers.push(f);
            m[r][col] = Q::ZERO;
            for k in col + 1..4 {
                m[r][k] = m[r][k].checked_sub(f.checked_mul(m[col][k])?)?;
            }
            matrices.push(m);
        }
    }
    let mut x = [Q::ZERO; 3];
    for var in (0..3).rev() {
        let mut n = m[var][3];
        for j in var + 1..3 {
            n = n.checked_sub(m[var][j].checked_mul(x[j])?)?;
        }
        x[var] = n.checked_div(m[var][var])?;
        matrices.push(m);
    }
    Some(ExactSolve { matrices, multipliers, x, det })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_exact_numbers_only() {
        assert_eq!(Q::from_f64(-4.0), Some(Q { num: -4, den: 1 }));
        assert_eq!(Q::from_f64(0.125), Some(Q { num: 1, den: 8 }));
        assert_eq!(Q::from_f64(2.5), Some(Q { num: 5, den: 2 }));
        assert_eq!(Q::from_f64(0.1), Some(Q { num: 1, den: 10 }), "short decimals are taken as typed");
        assert_eq!(Q::from_f64(-0.0), Some(Q::ZERO));
        assert_eq!(Q::from_f64(1.0 / 3.0), None);
        assert_eq!(Q::from_f64(f64::NAN), None);
    }

    #[test]
    fn the_assignment_in_fractions() {
        let a = [[-4.0, -2.0, 4.0], [0.0, -4.0, 4.0], [0.0, 0.0, 1.0]];
        let s = solve(&a, &[-2.0, 1.0, -1.0]).unwrap();
        assert_eq!(s.x.map(|q| q.to_string()), ["1/8".to_string(), "-5/4".into(), "-1".into()]);
        assert_eq!(s.det, Q::new(16, 1).unwrap());
    }

    #[test]
    fn swaps_and_eliminations_match_fractions() {
        let a = [[1.0, 2.0, 0.0], [0.0, 1.0, 3.0], [4.0, 0.0, 1.0]];
        let s = solve(&a, &[1.0, 2.0, 3.0]).unwrap();
        // Check A·x = b exactly.
        for i in 0..3 {
            let mut acc = Q::ZERO;
            for j in 0..3 {
                acc = acc.checked_add(Q::from_f64(a[i][j]).unwrap().checked_mul(s.x[j]).unwrap()).unwrap();
            }
            assert_eq!(acc, Q::from_f64([1.0, 2.0, 3.0][i]).unwrap());
        }
        assert!(solve(&[[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]], &[1.0, 2.0, 3.0]).is_none());
    }
}
