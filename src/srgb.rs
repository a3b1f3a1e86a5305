//! The sRGB transfer curve in basic arithmetic (a fifth root by Newton's method rather than
//! the platform's `powf`), so that colours are the same on every machine.

use std::sync::OnceLock;

/// An sRGB-encoded channel as linear light 0..=1.
pub fn srgb_to_linear(c: u8) -> f64 {
    linear_table()[c as usize]
}

/// Linear light (clamped to 0..=1) as the nearest sRGB-encoded channel: a search in the same
/// table, so the round trip of every channel is exact and the result the same on any machine.
pub fn linear_to_srgb(v: f64) -> u8 {
    let t = linear_table();
    if v.is_nan() || v <= 0.0 {
        return 0;
    }
    // The first code whose value is at least v, then the nearer of it and the one below.
    let k = t.partition_point(|x| *x < v);
    if k >= 256 {
        return 255;
    }
    if k > 0 && v - t[k - 1] < t[k] - v { (k - 1) as u8 } else { k as u8 }
}

/// The sRGB transfer curve decoded for each 8-bit value: `((v + 0.055) / 1.055)^2.4`,
/// computed as `x² · ⁵√(x²)`.
pub fn linear_table() -> &'static [f64; 256] {
    static TABLE: OnceLock<[f64; 256]> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut t = [0.0; 256];
        for (i, v) in t.iter_mut().enumerate() {
            let c = i as f64 / 255.0;
            *v = if c <= 0.04045 {
                c / 12.92
            } else {
                let x = (c + 0.055) / 1.055;
                let x2 = x * x;
                x2 * fifth_root(x2)
            };
        }
        t
    })
}

/// The fifth root of `a` in [0, 1] by Newton's method from 1 (monotone convergence).
fn fifth_root(a: f64) -> f64 {
    if a <= 0.0 {
        return 0.0;
    }
    let mut y = 1.0f64;
    for _ in 0..200 {
        let y2 = y * y;
        let next = (4.0 * y + a / (y2 * y2)) / 5.0;
        if next >= y {
            break;
        }
        y = next;
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trips_and_clamps() {
        for c in 0..=255u8 {
            assert_eq!(linear_to_srgb(srgb_to_linear(c)), c);
        }
        assert_eq!(linear_to_srgb(-1.0), 0);
        assert_eq!(linear_to_srgb(f64::NAN), 0);
        assert_eq!(linear_to_srgb(2.0), 255);
        // Linear 0.5 is sRGB 188 (0.7354 encoded).
        assert_eq!(linear_to_srgb(0.5), 188);
    }
}
