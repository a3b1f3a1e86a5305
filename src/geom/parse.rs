//! Numbers typed by people: vectors as `X,Y,Z`, read the same by the command line and the
//! viewer's `:` commands.

use glam::DVec3;

/// Parses `X,Y,Z` (spaces allowed, optional parentheses or brackets). `what` names the value
/// in the error (`--origin: expected three numbers X,Y,Z, got '1,2'`).
pub fn parse_vec3(s: &str, what: &str) -> Result<DVec3, String> {
    let body = s.trim().trim_start_matches(['(', '[']).trim_end_matches([')', ']']);
    let parts: Vec<&str> = body.split(',').map(str::trim).collect();
    let bad = || format!("{what}: expected three numbers X,Y,Z, got '{s}'");
    if parts.len() != 3 {
        return Err(bad());
    }
    let mut v = [0.0; 3];
    for (slot, p) in v.iter_mut().zip(&parts) {
        *slot = p.parse::<f64>().map_err(|_| bad())?;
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
    }
}
