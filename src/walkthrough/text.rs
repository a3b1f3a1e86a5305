//! Number formatting for the walkthrough and its exports: exact fractions when available and
//! wanted, else decimals with a chosen number of places; never `-0`.

use glam::DVec3;

use super::Num;
use crate::fmt::unsign_zero;

/// Decimal places shown by default.
pub const DECIMALS: usize = 4;

/// The most decimal places that can be asked for (an f64 has about 17 significant digits).
pub const MAX_DECIMALS: usize = 17;

/// The places the precision key cycles through.
pub const PRECISIONS: [usize; 7] = [2, 4, 6, 8, 10, 12, 15];

/// How numbers are shown: exact fractions (where known) or decimals with `decimals` places.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NumFmt {
    /// Show the fraction when the value is known exactly.
    pub exact: bool,
    /// Decimal places for values shown as decimals (trailing zeros are trimmed).
    pub decimals: usize,
}

impl Default for NumFmt {
    fn default() -> NumFmt {
        NumFmt { exact: true, decimals: DECIMALS }
    }
}

impl NumFmt {
    /// Decimals only, with `decimals` places.
    pub fn decimals(decimals: usize) -> NumFmt {
        NumFmt { exact: false, decimals }
    }

    /// The same precision, fractions switched on or off.
    pub fn with_exact(self, exact: bool) -> NumFmt {
        NumFmt { exact, ..self }
    }
}

/// The place count after `current` in [`PRECISIONS`], wrapping around.
pub fn next_precision(current: usize) -> usize {
    PRECISIONS.iter().copied().find(|p| *p > current).unwrap_or(PRECISIONS[0])
}

/// A value as shown: its fraction when `f.exact` and known, else a trimmed decimal.
pub fn num(n: Num, f: NumFmt) -> String {
    match (f.exact, n.q) {
        (true, Some(q)) => q.to_string(),
        _ => decimal(n.f, f.decimals),
    }
}

/// [`num`], in parentheses when it starts with a minus sign or is a fraction (so that
/// `4·(−1)` and `(1/2)·β` read unambiguously).
pub fn num_factor(n: Num, f: NumFmt) -> String {
    let s = num(n, f);
    if s.starts_with('-') || s.contains('/') { format!("({s})") } else { s }
}

/// `=` when `n` as shown is its value exactly (a fraction, or a decimal that reads back as
/// the same number), `≈` when the decimal is rounded (`:precision 2` shows 1/8 as ≈ 0.12).
pub fn equals(n: Num, f: NumFmt) -> &'static str {
    match (f.exact, n.q) {
        (true, Some(_)) => "=",
        _ if decimal(n.f, f.decimals).parse::<f64>().is_ok_and(|shown| shown == unsign_zero(n.f)) => "=",
        _ => "≈",
    }
}

/// [`num`] as the numerator of a division: a fraction in parentheses (`(1/2) / (−4)`, not
/// `1/2 / (−4)`), anything else as it is.
pub fn fraction_factor(n: Num, f: NumFmt) -> String {
    let s = num(n, f);
    if s.contains('/') { format!("({s})") } else { s }
}

/// A decimal with at most `places` places, trailing zeros trimmed (`0.125`, `-1.25`, `4`),
/// exponent form for magnitudes too small for the places asked or of 1e9 and more.
pub fn decimal(x: f64, places: usize) -> String {
    let x = unsign_zero(x);
    if !x.is_finite() {
        return crate::fmt::short(x);
    }
    let places = places.min(MAX_DECIMALS);
    let a = x.abs();
    let smallest = 10f64.powi(-(places.max(1) as i32));
    if a != 0.0 && (a < smallest || a >= 1e9) {
        return sci_digits(x, places.saturating_sub(2).max(2));
    }
    let s = format!("{:.*}", places, x);
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if s == "-0" { "0".into() } else { s }
}

/// Exponent form with three significant digits, e.g. `1.23e-9`.
pub fn sci(x: f64) -> String {
    sci_digits(x, 2)
}

fn sci_digits(x: f64, digits: usize) -> String {
    let x = unsign_zero(x);
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return crate::fmt::short(x);
    }
    format!("{x:.digits$e}")
}

/// `(x, y, z)` with [`num`] components.
pub fn vec3(v: [Num; 3], f: NumFmt) -> String {
    format!("({}, {}, {})", num(v[0], f), num(v[1], f), num(v[2], f))
}

/// `(x, y, z)` of an f64 vector with [`decimal`] components.
pub fn dvec3(v: DVec3, places: usize) -> String {
    format!("({}, {}, {})", decimal(v.x, places), decimal(v.y, places), decimal(v.z, places))
}

/// A LaTeX number: `-\tfrac{5}{4}` for fractions, decimals as they are, `1.2\times 10^{-9}`
/// for exponent forms.
pub fn tex_num(n: Num, f: NumFmt) -> String {
    match (f.exact, n.q) {
        (true, Some(q)) if q.den != 1 => {
            if q.num < 0 {
                format!("-\\tfrac{{{}}}{{{}}}", -q.num, q.den)
            } else {
                format!("\\tfrac{{{}}}{{{}}}", q.num, q.den)
            }
        }
        (true, Some(q)) => q.num.to_string(),
        _ => {
            let s = decimal(n.f, f.decimals);
            match s.split_once('e') {
                Some((m, e)) => format!("{m}\\times 10^{{{}}}", e.trim_start_matches('+')),
                None => s,
            }
        }
    }
}

/// [`tex_num`] in `\left(…\right)` when negative.
pub fn tex_factor(n: Num, f: NumFmt) -> String {
    let s = tex_num(n, f);
    if s.starts_with('-') { format!("\\left({s}\\right)") } else { s }
}

/// A column vector in LaTeX.
pub fn tex_col(v: [Num; 3], f: NumFmt) -> String {
    format!(
        "\\begin{{pmatrix}} {} \\\\ {} \\\\ {} \\end{{pmatrix}}",
        tex_num(v[0], f),
        tex_num(v[1], f),
        tex_num(v[2], f)
    )
}

/// One term of a linear combination: a coefficient and the unknown it multiplies (plain and
/// LaTeX names).
pub struct Term<'a> {
    /// The coefficient.
    pub coef: Num,
    /// The unknown, e.g. `β`.
    pub plain: &'a str,
    /// The unknown in LaTeX, e.g. `\beta`.
    pub latex: &'a str,
}

/// `c1·x1 + c2·x2 − …` in plain text and in LaTeX, signs folded in (`−4·β − 2·γ + 4·t`).
/// `skip_zero` leaves out terms whose coefficient is shown as 0.
pub fn combination(terms: &[Term<'_>], f: NumFmt, skip_zero: bool) -> (String, String) {
    let mut plain = String::new();
    let mut latex = String::new();
    for t in terms {
        let s = num(t.coef, f);
        if skip_zero && s == "0" {
            continue;
        }
        let neg = s.starts_with('-');
        let mag = -t.coef;
        let (shown, shown_tex) = if neg { (num(mag, f), tex_num(mag, f)) } else { (s, tex_num(t.coef, f)) };
        let shown = if shown.contains('/') { format!("({shown})") } else { shown };
        if plain.is_empty() {
            if neg {
                plain.push('-');
                latex.push('-');
            }
        } else {
            plain.push_str(if neg { " − " } else { " + " });
            latex.push_str(if neg { " - " } else { " + " });
        }
        plain.push_str(&format!("{shown}·{}", t.plain));
        // A coefficient beside an unknown is a product by juxtaposition (`-4\,\beta`); beside
        // a number (a value put in) it needs the dot, or `2\,\tfrac{1}{2}` reads as 2½.
        let unknown = t.latex.starts_with(|c: char| c.is_ascii_alphabetic())
            || (t.latex.starts_with('\\')
                && !t.latex.starts_with("\\tfrac")
                && !t.latex.starts_with("\\left"));
        let times = if unknown { "\\," } else { " \\cdot " };
        latex.push_str(&format!("{shown_tex}{times}{}", t.latex));
    }
    if plain.is_empty() {
        plain.push('0');
        latex.push('0');
    }
    (plain, latex)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::walkthrough::exact::Q;

    #[test]
    fn decimals_are_trimmed_and_never_negative_zero() {
        assert_eq!(decimal(0.125, 4), "0.125");
        assert_eq!(decimal(-1.25, 4), "-1.25");
        assert_eq!(decimal(4.0, 4), "4");
        assert_eq!(decimal(-0.00001, 4), "-1.00e-5");
        assert_eq!(decimal(-0.0, 4), "0");
        assert_eq!(decimal(1.0 / 3.0, 4), "0.3333");
    }

    #[test]
    fn the_precision_is_the_number_of_places() {
        assert_eq!(decimal(1.0 / 3.0, 2), "0.33");
        assert_eq!(decimal(1.0 / 3.0, 8), "0.33333333");
        assert_eq!(decimal(2.0 / 3.0, 0), "1");
        assert_eq!(decimal(0.00001234, 8), "0.00001234");
        assert_eq!(decimal(0.00001234, 4), "1.23e-5");
        assert_eq!(decimal(1.0 / 3.0, 99), decimal(1.0 / 3.0, MAX_DECIMALS));
        assert_eq!(next_precision(4), 6);
        assert_eq!(next_precision(15), 2);
        assert_eq!(next_precision(3), 4);
    }

    #[test]
    fn fractions_when_asked_and_known() {
        let q = Num { f: -1.25, q: Q::new(-5, 4) };
        assert_eq!(num(q, NumFmt::default()), "-5/4");
        assert_eq!(num(q, NumFmt::decimals(4)), "-1.25");
        assert_eq!(num_factor(q, NumFmt::default()), "(-5/4)");
        assert_eq!(tex_num(q, NumFmt::default()), "-\\tfrac{5}{4}");
        assert_eq!(tex_factor(q, NumFmt::default()), "\\left(-\\tfrac{5}{4}\\right)");
        assert_eq!(tex_num(Num { f: 1e-9, q: None }, NumFmt::default()), "1.00\\times 10^{-9}");
    }

    #[test]
    fn combinations_fold_the_signs() {
        let n = |f: f64| Num { f, q: Q::from_f64(f) };
        let terms = [
            Term { coef: n(-4.0), plain: "β", latex: "\\beta" },
            Term { coef: n(-2.0), plain: "γ", latex: "\\gamma" },
            Term { coef: n(0.0), plain: "t", latex: "t" },
            Term { coef: n(0.5), plain: "t", latex: "t" },
        ];
        let (p, l) = combination(&terms, NumFmt::default(), false);
        assert_eq!(p, "-4·β − 2·γ + 0·t + (1/2)·t");
        assert_eq!(l, "-4\\,\\beta - 2\\,\\gamma + 0\\,t + \\tfrac{1}{2}\\,t");
        let (p, _) = combination(&terms, NumFmt::decimals(4), true);
        assert_eq!(p, "-4·β − 2·γ + 0.5·t");
        assert_eq!(combination(&terms[2..3], NumFmt::default(), true).0, "0");
    }
}
