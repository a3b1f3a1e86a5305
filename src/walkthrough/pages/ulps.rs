//! Exact and f64 side by side: every number the elimination computes, as the exact replay
//! has it and as f64 computed it, with the f64's error in ulps (units in its last place) —
//! the "digits lost" of a grazing ray made concrete.

use super::Ctx;
use crate::geom::Status;
use crate::geom::system::StepOp;
use crate::walkthrough::exact::Q;
use crate::walkthrough::{Block, Page};

/// The page is shown when the ray grazes, or when β, γ or t is off by more than this.
const SHOWN_FROM_ULPS: f64 = 2.0;

/// The spacing of f64s at `x` (one ulp): 2^(e − 52) for a normal `x` of exponent e.
fn ulp(x: f64) -> f64 {
    let e = ((x.to_bits() >> 52) & 0x7ff) as i32;
    if e == 0 { f64::from_bits(1) } else { 2f64.powi(e - 1075) }
}

/// The error of `f` from the exact `q`, in ulps of `f` (of `q` when `f` is 0), signed;
/// `None` when `q`'s numerator or denominator has more than 53 bits (no exact f64 product).
pub(super) fn ulps(f: f64, q: Q) -> Option<f64> {
    const EXACT: i128 = 1 << 53;
    if q.num.abs() >= EXACT || q.den >= EXACT || !f.is_finite() {
        return None;
    }
    let (n, d) = (q.num as f64, q.den as f64);
    // f·d − n exactly enough: f·d as a sum hi + lo (FMA), then hi − n, which is exact when
    // the two are close (Sterbenz) — the only case where the error is small.
    let hi = f * d;
    let lo = f.mul_add(d, -hi);
    let diff = (hi - n) + lo;
    let unit = if f == 0.0 { ulp(n / d) } else { ulp(f) };
    Some(diff / (d * unit))
}

fn show_ulps(u: Option<f64>) -> String {
    match u {
        None => "n/a".into(),
        Some(0.0) => "0".into(),
        Some(u) if u.abs() < 100.0 => format!("{u:+.2}"),
        Some(u) => format!("{u:+.2e}"),
    }
}

/// The page, when the exact replay is shown and the ray grazes or the solution is off by
/// more than [`SHOWN_FROM_ULPS`].
pub(super) fn page(cx: &Ctx) -> Option<Page> {
    let ex = cx.ex?;
    let (x, xq) = (cx.s.x?, ex.solve.x?);
    let worst = (0..3).filter_map(|i| ulps(x[i], xq[i])).fold(0.0, |m: f64, u| m.max(u.abs()));
    let grazing = matches!(cx.s.status, Status::Grazing { .. });
    if !grazing && worst <= SHOWN_FROM_ULPS {
        return None;
    }
    let mut rows: Vec<[String; 4]> = vec![["".into(), "exact".into(), "f64".into(), "error (ulps)".into()]];
    // The worst entry of the steps (not of the solution): where the error starts.
    let mut first_bad: Option<(String, f64)> = None;
    let mut row = |what: String, f: f64, q: Q| {
        let u = ulps(f, q);
        if let Some(u) = u
            && u.abs() > SHOWN_FROM_ULPS
            && first_bad.is_none()
        {
            first_bad = Some((what.clone(), u));
        }
        rows.push([what, q.to_string(), format!("{f}"), show_ulps(u)])
    };
    for (k, st) in cx.s.steps.iter().enumerate() {
        let qm = ex.solve.matrices[k];
        match st.op {
            StepOp::Eliminate { col, target, multiplier, .. } => {
                let lab = st.labels[target] + 1;
                if let Some(m) = ex.solve.multipliers[k] {
                    row(format!("m for R{lab}"), multiplier, m);
                }
                for j in col + 1..4 {
                    let name = if j == 3 { "b".to_string() } else { format!("column {}", j + 1) };
                    row(format!("R{lab} {name}"), st.matrix[target][j], qm[target][j]);
                }
            }
            // ASCII names: the table is a figure, set verbatim in LaTeX.
            StepOp::BackSubstitute { var, value, .. } => {
                row(["beta", "gamma", "t"][var].to_string(), value, xq[var])
            }
            _ => {}
        }
    }
    let widths: Vec<usize> =
        (0..4).map(|c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0)).collect();
    let table = rows
        .iter()
        .map(|r| {
            format!(
                "{:<w0$}  {:>w1$}  {:>w2$}  {:>w3$}",
                r[0],
                r[1],
                r[2],
                r[3],
                w0 = widths[0],
                w1 = widths[1],
                w2 = widths[2],
                w3 = widths[3]
            )
            .trim_end()
            .to_string()
        })
        .collect();
    let digits = if worst > 1.0 { worst.log10() } else { 0.0 };
    let mut blocks = vec![
        Block::Text(
            "Every number the elimination computes, exactly (from the inputs as typed) and as f64 computed it, with the f64's error in ulps: units in the last place of the f64, which is about 2.2e-16 of its size. One rounding costs at most half an ulp; errors that grow past a few ulps are digits lost.".into(),
        ),
        Block::Figure(table),
        Block::Text(format!(
            "The largest error of β, γ and t is {} ulps: {}{}.",
            show_ulps(Some(worst)).trim_start_matches('+'),
            if digits < 0.5 {
                "no digit of f64's ~16 is lost".to_string()
            } else {
                format!("about {digits:.0} of f64's ~16 significant digits are lost")
            },
            match cx.s.status {
                Status::Grazing { digits_lost } => format!(
                    ", where the condition number allowed for a loss of up to about {digits_lost:.0} (κ is a bound over every small change of the inputs; the actual error is often far smaller)"
                ),
                _ => String::new(),
            }
        )),
    ];
    if let Some((what, u)) = first_bad {
        blocks.push(Block::Text(format!(
            "The error starts at {what} ({} ulps), where nearly equal numbers are subtracted: the few digits left are mostly the inputs' own rounding (a decimal like 0.1 or 2.000001 is not exact in binary), and every later step that uses that entry carries the error on.",
            show_ulps(Some(u))
        )));
    }
    Some(Page { title: "Exact and f64 side by side".into(), blocks, emphasis: None })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ulps_measure_the_distance_to_the_exact_value() {
        let third = Q::new(1, 3).unwrap();
        let f = 1.0 / 3.0;
        let u = ulps(f, third).unwrap();
        assert!(u.abs() <= 0.5, "a correctly rounded third is within half an ulp: {u}");
        // The next f64 up is one ulp further.
        let next = f64::from_bits(f.to_bits() + 1);
        let v = ulps(next, third).unwrap();
        assert!((v - u - 1.0).abs() < 1e-9, "{u} {v}");
        assert_eq!(ulps(0.5, Q::new(1, 2).unwrap()), Some(0.0));
        assert_eq!(ulps(0.0, Q::ZERO), Some(0.0));
        // 0.1 is not 1/10: off by a fraction of an ulp, not zero.
        let tenth = ulps(0.1, Q::new(1, 10).unwrap()).unwrap();
        assert!(tenth != 0.0 && tenth.abs() < 0.5, "{tenth}");
        assert_eq!(ulps(1.0, Q::new(1 << 60, 3).unwrap()), None);
    }
}
