//! Number formatting for the walkthrough and its exports: exact fractions when available,
//! else decimals with a fixed number of significant places; never `-0`.

use glam::DVec3;

use super::Num;
use crate::fmt::unsign_zero;

/// Decimal places shown when a value is not an exact fraction.
pub const DECIMALS: usize = 4;

/// A value as shown: its fraction when `exact` and known, else a trimmed decimal.
pub fn num(n: Num, exact: bool) -> String {
    match (exact, n.q) {
        (true, Some(q)) => q.to_string(),
        _ => decimal(n.f),
    }
}

/// A decimal with at most [`DECIMALS`] places, trailing zeros trimmed (`0.125`, `-1.25`,
/// `4`), exponent form for very large or very small magnitudes.
pub fn decimal(x: f64) -> String {
    let x = unsign_zero(x);
    if !x.is_finite() {
        return crate::fmt::short(x);
    }
    let a = x.abs();
    if a != 0.0 && !(1e-4..1e9).contains(&a) {
        return sci(x);
    }
    let s = format!("{:.*}", DECIMALS, x);
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if s == "-0" { "0".into() } else { s }
}

/// Exponent form with three significant digits, e.g. `1.23e-9`.
pub fn sci(x: f64) -> String {
    let x = unsign_zero(x);
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return crate::fmt::short(x);
    }
    format!("{x:.2e}")
}

/// `(x, y, z)` with [`decimal`] components.
pub fn vec3(v: DVec3) -> String {
    format!("({}, {}, {})", decimal(v.x), decimal(v.y), decimal(v.z))
}

/// A LaTeX number: `\frac{-5}{4}` for fractions, decimals as they are.
pub fn tex_num(n: Num, exact: bool) -> String {
    match (exact, n.q) {
        (true, Some(q)) if q.den != 1 => {
            if q.num < 0 {
                format!("-\\tfrac{{{}}}{{{}}}", -q.num, q.den)
            } else {
                format!("\\tfrac{{{}}}{{{}}}", q.num, q.den)
            }
        }
        (true, Some(q)) => q.num.to_string(),
        _ => {
            let s = decimal(n.f);
            match s.split_once('e') {
                Some((m, e)) => format!("{m}\\times 10^{{{}}}", e.trim_start_matches('+')),
                None => s,
            }
        }
    }
}

/// A column vector in LaTeX.
pub fn tex_col(v: DVec3) -> String {
    let n = |x: f64| tex_num(Num { f: x, q: None }, false);
    format!("\\begin{{pmatrix}} {} \\\\ {} \\\\ {} \\end{{pmatrix}}", n(v.x), n(v.y), n(v.z))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals_are_trimmed_and_never_negative_zero() {
        assert_eq!(decimal(0.125), "0.125");
        assert_eq!(decimal(-1.25), "-1.25");
        assert_eq!(decimal(4.0), "4");
        assert_eq!(decimal(-0.00001), "-1.00e-5");
        assert_eq!(decimal(-0.0), "0");
        assert_eq!(decimal(1.0 / 3.0), "0.3333");
    }
}
