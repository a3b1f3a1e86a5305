//! Exact rational arithmetic for the walkthrough: when every input is a small exact number
//! (integers and short decimals, as in the assignment scene), the elimination is replayed in
//! fractions so the learner sees β = 1/8, γ = −5/4, t = −1.

use std::cmp::Ordering;
use std::fmt;

use crate::geom::system::{Step, StepOp};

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

    /// The value of a "small exact" f64 as the decimal it prints as: an integer below 2^53, or
    /// a decimal with at most 6 digits after the point below 1e12 in magnitude (0.1 is taken
    /// as the 1/10 the user typed, not as its binary approximation). Anything else is `None`.
    pub fn from_f64(x: f64) -> Option<Q> {
        // An integer is exact in f64 below 2^53 (a far origin such as −1e14 is one).
        if x.is_finite() && x.fract() == 0.0 && x.abs() < 9_007_199_254_740_992.0 {
            return Some(Q { num: x as i128, den: 1 });
        }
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

    /// An input as a person may have typed it: [`Q::from_f64`]'s short decimal, else the
    /// simplest fraction with a denominator up to 1000 whose nearest f64 is `x` — a typed
    /// `1/3` is read as the f64 nearest 1/3, and this gives the 1/3 back. A value computed
    /// or stored in f32 is practically never such a nearest f64 (f32's 0.1 is
    /// 0.100000001490116…, nearest no small fraction), so it stays decimal.
    pub fn from_typed(x: f64) -> Option<Q> {
        if let Some(q) = Q::from_f64(x) {
            return Some(q);
        }
        if !x.is_finite() || x.abs() >= 1e6 {
            return None;
        }
        // The convergents of x's continued fraction, smallest denominators first.
        let (mut p0, mut q0, mut p1, mut q1) = (0i128, 1i128, 1i128, 0i128);
        let mut r = x;
        for _ in 0..40 {
            let a = r.floor();
            let (p2, q2) = (a as i128 * p1 + p0, a as i128 * q1 + q0);
            if q2 > 1000 {
                return None;
            }
            if p2 as f64 / q2 as f64 == x {
                return Q::new(p2, q2);
            }
            let frac = r - a;
            if frac <= 0.0 {
                return None;
            }
            r = 1.0 / frac;
            (p0, q0, p1, q1) = (p1, q1, p2, q2);
        }
        None
    }

    /// A number as a person types it, exactly: an integer, a decimal (`-0.125`, at most 18
    /// digits) or a fraction of two of them (`1/3`, `-2.5/4`). `None` for anything else
    /// (exponents, division by zero, too many digits).
    pub fn parse(s: &str) -> Option<Q> {
        let s = s.trim();
        if let Some((n, d)) = s.split_once('/') {
            return Q::parse_decimal(n)?.checked_div(Q::parse_decimal(d)?);
        }
        Q::parse_decimal(s)
    }

    fn parse_decimal(s: &str) -> Option<Q> {
        let s = s.trim();
        let (neg, body) = match s.strip_prefix('-') {
            Some(rest) => (true, rest),
            None => (false, s.strip_prefix('+').unwrap_or(s)),
        };
        let (int, frac) = body.split_once('.').unwrap_or((body, ""));
        let digits = format!("{int}{frac}");
        if digits.is_empty() || digits.len() > 18 || !digits.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        let n: i128 = digits.parse().ok()?;
        Q::new(if neg { -n } else { n }, 10i128.pow(frac.len() as u32))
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
        self.checked_add(-o)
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

impl std::ops::Neg for Q {
    type Output = Q;

    fn neg(self) -> Q {
        Q { num: -self.num, den: self.den }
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

/// One operation of the exact elimination: the same vocabulary as [`StepOp`], without the
/// floating-point payload, so the two runs can be compared operation by operation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QOp {
    /// The pivot of column `col` is at position `row`.
    Pivot { col: usize, row: usize },
    /// Positions `i` and `j` exchange places.
    Swap { col: usize, i: usize, j: usize },
    /// `R_target ← R_target − m·R_pivot_row` clears entry `(target, col)`.
    Eliminate { col: usize, target: usize },
    /// `x_var` from row `var`.
    BackSubstitute { var: usize },
    /// The pivot of column `col` is exactly zero: A is singular.
    Stop { col: usize },
}

impl QOp {
    /// The operation of a recorded f64 step.
    pub fn of(op: &StepOp) -> QOp {
        match *op {
            StepOp::Pivot { col, row, .. } => QOp::Pivot { col, row },
            StepOp::Swap { col, i, j } => QOp::Swap { col, i, j },
            StepOp::Eliminate { col, target, .. } => QOp::Eliminate { col, target },
            StepOp::BackSubstitute { var, .. } => QOp::BackSubstitute { var },
            StepOp::Stop { col, .. } => QOp::Stop { col },
        }
    }
}

/// The elimination replayed exactly, step by step.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactSolve {
    /// The operations, in order.
    pub ops: Vec<QOp>,
    /// `[A | b]` after each operation.
    pub matrices: Vec<[[Q; 4]; 3]>,
    /// The multiplier of each elimination (`None` for other operations).
    pub multipliers: Vec<Option<Q>>,
    /// The numerator `b′_var − Σ U_var,j·x_j` of each back substitution, by unknown.
    pub numerators: [Q; 3],
    /// x = [β, γ, t]; `None` when A is singular.
    pub x: Option<[Q; 3]>,
    /// det A (0 when singular).
    pub det: Q,
}

/// Replays partial-pivoting elimination on `[A | b]` in fractions. `None` when an input is
/// not a small exact number or numbers grow too large.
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

/// [`solve`] on fractions: the same operations as the f64 elimination in
/// [`crate::geom::system`] (largest |entry| as pivot, ties to the upper row; entries that are
/// already zero need no elimination), with "zero" meaning exactly zero.
pub fn solve_q(a: &[[Q; 3]; 3], b: &[Q; 3]) -> Option<ExactSolve> {
    let mut m = [[Q::ZERO; 4]; 3];
    for i in 0..3 {
        m[i][..3].copy_from_slice(&a[i]);
        m[i][3] = b[i];
    }
    let mut out = ExactSolve {
        ops: Vec::new(),
        matrices: Vec::new(),
        multipliers: Vec::new(),
        numerators: [Q::ZERO; 3],
        x: None,
        det: Q::ONE,
    };
    let push = |out: &mut ExactSolve, op: QOp, m: &[[Q; 4]; 3], mult: Option<Q>| {
        out.ops.push(op);
        out.matrices.push(*m);
        out.multipliers.push(mult);
    };
    for col in 0..3 {
        let mut p = col;
        for r in col + 1..3 {
            if m[r][col].abs() > m[p][col].abs() {
                p = r;
            }
        }
        push(&mut out, QOp::Pivot { col, row: p }, &m, None);
        if m[p][col].is_zero() {
            push(&mut out, QOp::Stop { col }, &m, None);
            out.det = Q::ZERO;
            return Some(out);
        }
        if p != col {
            m.swap(p, col);
            out.det = -out.det;
            push(&mut out, QOp::Swap { col, i: col, j: p }, &m, None);
        }
        out.det = out.det.checked_mul(m[col][col])?;
        for r in col + 1..3 {
            if m[r][col].is_zero() {
                continue;
            }
            let f = m[r][col].checked_div(m[col][col])?;
            m[r][col] = Q::ZERO;
            for k in col + 1..4 {
                m[r][k] = m[r][k].checked_sub(f.checked_mul(m[col][k])?)?;
            }
            push(&mut out, QOp::Eliminate { col, target: r }, &m, Some(f));
        }
    }
    let mut x = [Q::ZERO; 3];
    for var in (0..3).rev() {
        let mut n = m[var][3];
        for j in var + 1..3 {
            n = n.checked_sub(m[var][j].checked_mul(x[j])?)?;
        }
        out.numerators[var] = n;
        x[var] = n.checked_div(m[var][var])?;
        push(&mut out, QOp::BackSubstitute { var }, &m, None);
    }
    out.x = Some(x);
    Some(out)
}

/// Why the exact replay cannot stand beside the f64 steps: `None` when both take the very
/// same operations, else a sentence saying where and how they part.
pub fn divergence(steps: &[Step], ex: &ExactSolve) -> Option<String> {
    let label = |k: usize, pos: usize| {
        let labels = steps.get(k.saturating_sub(1)).map(|s| s.labels).unwrap_or([0, 1, 2]);
        format!("R{}", labels[pos] + 1)
    };
    for (k, (st, q)) in steps.iter().zip(&ex.ops).enumerate() {
        let f = QOp::of(&st.op);
        if f == *q {
            continue;
        }
        return Some(match (st.op, *q) {
            (StepOp::Pivot { col, row, .. }, QOp::Pivot { row: qrow, .. }) => format!(
                "in column {} the decimals pick {} as the pivot but the exact values pick {} (their sizes differ only by rounding)",
                col + 1,
                label(k, row),
                label(k, qrow)
            ),
            (StepOp::Stop { col, value, .. }, _) => format!(
                "the decimals find the pivot of column {} negligible ({}), but in exact arithmetic it is not zero",
                col + 1,
                super::text::sci(value)
            ),
            (_, QOp::Stop { col }) => format!(
                "in exact arithmetic the pivot of column {} is exactly zero, but the decimals keep a rounding residue",
                col + 1
            ),
            (StepOp::Eliminate { col, target, .. }, _) => format!(
                "the decimals leave a rounding residue in column {} of {} that is exactly zero in fractions",
                col + 1,
                label(k, target)
            ),
            (_, QOp::Eliminate { col, target }) => format!(
                "column {} of {} is zero in the decimals but not in exact arithmetic",
                col + 1,
                label(k, target)
            ),
            _ => format!("the exact elimination takes a different operation at step {}", k + 1),
        });
    }
    (steps.len() != ex.ops.len())
        .then(|| format!("the exact elimination takes {} steps, the decimals {}", ex.ops.len(), steps.len()))
}

/// det of a 3×3 matrix of fractions by cofactor expansion along the first row.
pub fn det3_q(m: &[[Q; 3]; 3]) -> Option<Q> {
    let minor = |r0: usize, r1: usize, c0: usize, c1: usize| {
        m[r0][c0].checked_mul(m[r1][c1])?.checked_sub(m[r0][c1].checked_mul(m[r1][c0])?)
    };
    let t0 = m[0][0].checked_mul(minor(1, 2, 1, 2)?)?;
    let t1 = m[0][1].checked_mul(minor(1, 2, 0, 2)?)?;
    let t2 = m[0][2].checked_mul(minor(1, 2, 0, 1)?)?;
    t0.checked_sub(t1)?.checked_add(t2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typed_fractions_come_back_from_their_nearest_f64() {
        assert_eq!(Q::from_typed(1.0 / 3.0), Q::new(1, 3));
        assert_eq!(Q::from_typed(-2.0 / 7.0), Q::new(-2, 7));
        assert_eq!(Q::from_typed(240.0 / 53.0), Q::new(240, 53));
        assert_eq!(Q::from_typed(0.1), Q::new(1, 10));
        assert_eq!(Q::from_typed(3.0), Q::new(3, 1));
        // Not a typed number: f32's 0.1, an irrational, a large denominator.
        assert_eq!(Q::from_typed(0.1f32 as f64), None);
        assert_eq!(Q::from_typed(2f64.sqrt()), None);
        assert_eq!(Q::from_typed(1.0 / 1009.0), None);
        assert_eq!(Q::from_typed(f64::NAN), None);
    }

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
        assert_eq!(s.x.unwrap().map(|q| q.to_string()), ["1/8".to_string(), "-5/4".into(), "-1".into()]);
        assert_eq!(s.numerators.map(|q| q.to_string()), ["-1/2".to_string(), "5".into(), "-1".into()]);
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
                acc = acc
                    .checked_add(Q::from_f64(a[i][j]).unwrap().checked_mul(s.x.unwrap()[j]).unwrap())
                    .unwrap();
            }
            assert_eq!(acc, Q::from_f64([1.0, 2.0, 3.0][i]).unwrap());
        }
        let singular = solve(&[[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]], &[1.0, 2.0, 3.0]).unwrap();
        assert_eq!(singular.ops.last(), Some(&QOp::Stop { col: 1 }));
        assert_eq!((singular.x, singular.det), (None, Q::ZERO));
    }

    #[test]
    fn the_replay_takes_the_f64_steps_or_says_where_it_parts() {
        use crate::geom::system::{System, solve_system};
        let sys = System { a: [[1.0, 2.0, 0.0], [0.0, 1.0, 3.0], [4.0, 0.0, 1.0]], b: [1.0, 2.0, 3.0] };
        let f = solve_system(sys, true);
        let q = solve(&sys.a, &sys.b).unwrap();
        assert_eq!(q.ops, f.steps.iter().map(|s| QOp::of(&s.op)).collect::<Vec<_>>());
        assert_eq!(divergence(&f.steps, &q), None);
        // 0.1 + 0.2 − 0.3 is exactly 0 in fractions but 5.55e-17 in f64: the decimals need an
        // elimination that the fractions do not.
        let sys = System { a: [[1.0, 0.0, 0.0], [0.1 + 0.2 - 0.3, 1.0, 0.0], [0.0, 0.0, 1.0]], b: [1.0; 3] };
        let f = solve_system(sys, true);
        let exact_a = [[Q::ONE, Q::ZERO, Q::ZERO], [Q::ZERO, Q::ONE, Q::ZERO], [Q::ZERO, Q::ZERO, Q::ONE]];
        let q = solve_q(&exact_a, &[Q::ONE; 3]).unwrap();
        let why = divergence(&f.steps, &q).unwrap();
        assert!(why.contains("rounding residue in column 1 of R2"), "{why}");
    }

    #[test]
    fn determinants_of_fractions() {
        let m = [[-4.0, -2.0, 4.0], [0.0, -4.0, 4.0], [0.0, 0.0, 1.0]]
            .map(|r| r.map(|v| Q::from_f64(v).unwrap()));
        assert_eq!(det3_q(&m), Q::new(16, 1));
    }
}
