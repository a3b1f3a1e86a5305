//! The one float formatter: deterministic on every machine, `-0` shown as `0`.

use glam::DVec3;

/// A count and its noun, singular for one: `1 triangle`, `2 triangles`, `1 mesh`, `3 meshes`.
pub fn count(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// A size in bytes for people: `812 B`, `217 KiB`, `3.1 MiB`, `1.2 GiB`.
pub fn bytes(n: u64) -> String {
    const UNITS: [&str; 4] = ["KiB", "MiB", "GiB", "TiB"];
    if n < 1024 {
        return format!("{n} B");
    }
    let mut v = n as f64 / 1024.0;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    if v < 10.0 { format!("{v:.1} {}", UNITS[u]) } else { format!("{v:.0} {}", UNITS[u]) }
}

/// A number rounded for reading: at most `places` decimals, trailing zeros dropped
/// (`0.8`, `0.16`, `1`).
pub fn rounded(x: f64, places: usize) -> String {
    let s = format!("{:.*}", places, unsign_zero(x));
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if s == "-0" { "0".into() } else { s }
}

/// Where indices run in a collection of `len` (`scenes 0–2`, or `no scenes`).
pub fn range(len: usize, many: &str) -> String {
    match len {
        0 => format!("no {many}"),
        1 => format!("only {many} 0"),
        n => format!("{many} 0–{}", n - 1),
    }
}

/// Normalises −0.0 to 0.0 (so that snapshots and JSON never show `-0`).
pub fn unsign_zero(x: f64) -> f64 {
    if x == 0.0 { 0.0 } else { x }
}

/// Shortest text that reads back as the same f64 (`0.125`, `-1.25`, `1e-20`, `3e21`).
/// Plain notation for 1e−5 ≤ |x| < 1e16, exponent notation outside it.
pub fn short(x: f64) -> String {
    let x = unsign_zero(x);
    if !x.is_finite() {
        return if x.is_nan() {
            "NaN".into()
        } else if x > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        };
    }
    let a = x.abs();
    if a == 0.0 || (1e-5..1e16).contains(&a) { format!("{x}") } else { format!("{x:e}") }
}

/// Fixed decimals, never `-0.000`: values that round to zero print as `0.000`.
/// Huge or tiny non-zero magnitudes switch to exponent notation so columns stay narrow.
pub fn fixed(x: f64, decimals: usize) -> String {
    if !x.is_finite() {
        return short(x);
    }
    if x.abs() >= 1e9 {
        return format!("{:.*e}", decimals.min(3), x);
    }
    let s = format!("{:.*}", decimals, x);
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') { s[1..].to_string() } else { s }
}

/// Exponent notation with `decimals` digits after the point (`7.11e-15`, `1.07e2`); zero as
/// `0`, never `-0`.
pub fn sci(x: f64, decimals: usize) -> String {
    let x = unsign_zero(x);
    if !x.is_finite() {
        return short(x);
    }
    if x == 0.0 {
        return "0".into();
    }
    // A non-zero mantissa is 1 ≤ m < 10, so no `-0` can appear.
    format!("{:.*e}", decimals, x)
}

/// `significant` significant digits, in fixed notation where that is short (exponents −4 to
/// `significant` − 1, as C's `%g`) and in exponent notation outside it: `107`, `0.127`,
/// `7.11e-15`.
pub fn sig(x: f64, significant: usize) -> String {
    let n = significant.max(1);
    let x = unsign_zero(x);
    if !x.is_finite() || x == 0.0 {
        return if x == 0.0 { "0".into() } else { short(x) };
    }
    // The exponent after rounding to n digits (99.96 to 3 digits is 1.00e2).
    let e = sci(x, n - 1);
    let exp: i32 = e.rsplit('e').next().and_then(|s| s.parse().ok()).unwrap_or(0);
    if exp < -4 || exp >= n as i32 { e } else { fixed(x, (n as i32 - 1 - exp) as usize) }
}

/// `(x, y, z)` with [`short`] components.
pub fn vec_short(v: DVec3) -> String {
    format!("({}, {}, {})", short(v.x), short(v.y), short(v.z))
}

/// `(x, y, z)` with [`fixed`] components.
pub fn vec_fixed(v: DVec3, decimals: usize) -> String {
    format!("({}, {}, {})", fixed(v.x, decimals), fixed(v.y, decimals), fixed(v.z, decimals))
}

/// The version of the shape of every JSON output (`cast --format json`, `cast --rays`'s
/// `jsonl`, `inspect --format json`, `script --format json|jsonl`), written in each document
/// as `"version"`. It goes up when a field is removed, renamed or changes meaning; new fields
/// do not change it. `trisect schema NAME` prints each shape as a JSON Schema.
pub const JSON_VERSION: u64 = 1;

/// A JSON number with full round-trip precision; −0 as 0; non-finite as null.
pub fn json_num(x: f64) -> serde_json::Value {
    serde_json::Number::from_f64(unsign_zero(x))
        .map(serde_json::Value::Number)
        .unwrap_or(serde_json::Value::Null)
}

/// A JSON array of three numbers.
pub fn json_vec(v: DVec3) -> serde_json::Value {
    serde_json::Value::Array(vec![json_num(v.x), json_num(v.y), json_num(v.z)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_ranges_read_right() {
        assert_eq!(count(1, "triangle", "triangles"), "1 triangle");
        assert_eq!(count(0, "triangle", "triangles"), "0 triangles");
        assert_eq!(count(3, "mesh", "meshes"), "3 meshes");
        assert_eq!(range(0, "scenes"), "no scenes");
        assert_eq!(range(1, "scenes"), "only scenes 0");
        assert_eq!(range(3, "scenes"), "scenes 0–2");
    }

    #[test]
    fn negative_zero_never_shows() {
        assert_eq!(short(-0.0), "0");
        assert_eq!(fixed(-0.0, 3), "0.000");
        assert_eq!(fixed(-0.0001, 3), "0.000");
        assert_eq!(fixed(-0.0006, 3), "-0.001");
        assert_eq!(json_num(-0.0).to_string(), "0.0");
    }

    #[test]
    fn short_round_trips() {
        for x in [0.125, -1.25, 1e-20, 3e21, 0.1 + 0.2, 123456.789, -7.0] {
            assert_eq!(short(x).parse::<f64>().unwrap(), x, "{}", short(x));
        }
        assert_eq!(short(1e-20), "1e-20");
        assert_eq!(short(-1.25), "-1.25");
        assert_eq!(fixed(2.0f64.powi(40), 3), "1.100e12");
        assert_eq!(sci(7.105427357601002e-15, 1), "7.1e-15");
        assert_eq!(sci(-107.28, 2), "-1.07e2");
        assert_eq!(sci(-0.0, 2), "0");
        assert_eq!(sig(107.28, 3), "107");
        assert_eq!(sig(99.96, 3), "100");
        assert_eq!(sig(0.12692, 3), "0.127");
        assert_eq!(sig(-52.248, 3), "-52.2");
        assert_eq!(sig(7.105427357601002e-15, 2), "7.1e-15");
        assert_eq!(sig(1234.5, 2), "1.2e3");
    }
}
