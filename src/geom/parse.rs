//! Numbers typed by people: vectors as `X,Y,Z`, read the same by the command line and the
//! viewer's `:` commands.

use glam::DVec3;

/// One number as typed: a decimal (`-0.25`, `1e-3`) or a fraction of two (`1/3`, `-1/2`,
/// `2.5/4`), which is the f64 nearest their quotient.
pub fn parse_number(s: &str) -> Option<f64> {
    let s = s.trim();
    match s.split_once('/') {
        Some((n, d)) => {
            let (n, d) = (n.trim().parse::<f64>().ok()?, d.trim().parse::<f64>().ok()?);
            let q = n / d;
            (d != 0.0 && q.is_finite()).then_some(q)
        }
        None => s.parse::<f64>().ok().filter(|x| x.is_finite()),
    }
}

/// Parses `X,Y,Z` (spaces allowed, optional parentheses or brackets; each a decimal or a
/// fraction, see [`parse_number`]). `what` names the value in the error (`--origin: expected
/// three numbers X,Y,Z, got '1,2'`).
pub fn parse_vec3(s: &str, what: &str) -> Result<DVec3, String> {
    let body = s.trim().trim_start_matches(['(', '[']).trim_end_matches([')', ']']);
    let parts: Vec<&str> = body.split(',').map(str::trim).collect();
    let bad = || format!("{what}: expected three numbers X,Y,Z, got '{s}'");
    if parts.len() != 3 {
        return Err(bad());
    }
    let mut v = [0.0; 3];
    for (slot, p) in v.iter_mut().zip(&parts) {
        *slot = parse_number(p).ok_or_else(bad)?;
    }
    Ok(DVec3::from_array(v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vectors_parse_leniently_and_fail_clearly() {
        assert_eq!(parse_vec3("0,-3,2", "--origin").unwrap(), DVec3::new(0.0, -3.0, 2.0));
        assert_eq!(parse_vec3(" (4, 4, 1) ", "--dir").unwrap(), DVec3::new(4.0, 4.0, 1.0));
        let e = parse_vec3("1,2", "--dir").unwrap_err();
        assert_eq!(e, "--dir: expected three numbers X,Y,Z, got '1,2'");
        assert!(parse_vec3("1,2,x", "--dir").is_err());
        // Fractions, as a student writes them: the nearest f64 of the quotient.
        assert_eq!(parse_vec3("1/2, -3/4, 2.5/5", "--dir").unwrap(), DVec3::new(0.5, -0.75, 0.5));
        assert_eq!(parse_vec3("1/3,0,0", "--dir").unwrap().x, 1.0 / 3.0);
        for bad in ["1/0,0,0", "1/x,0,0", "/2,0,0", "inf,0,0", "nan,0,0"] {
            assert!(parse_vec3(bad, "--dir").is_err(), "{bad}");
        }
    }
}
