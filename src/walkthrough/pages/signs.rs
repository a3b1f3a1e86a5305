//! The barycentric sign map: the plane in the triangle's own coordinates (β along b − a, γ
//! along c − a), where the triangle is the corner β ≥ 0, γ ≥ 0, β + γ ≤ 1 and its three
//! lines cut the plane into seven regions by the signs of (α, β, γ); the plane point dropped
//! into its region.

use super::Ctx;
use crate::walkthrough::{Block, Page};

/// Columns and rows of the map (a character is about twice as tall as wide).
const W: usize = 45;
const H: usize = 19;

/// The seven regions: a point inside each (β, γ), its signs of (α, β, γ), and what it is.
const REGIONS: [((f64, f64), &str, &str); 7] = [
    ((0.22, 0.3), "+++", "inside the triangle: a hit (if t allows)"),
    ((0.5, -0.3), "++-", "outside edge ab only (γ < 0)"),
    ((-0.4, 0.5), "+-+", "outside edge ca only (β < 0)"),
    ((0.78, 0.72), "-++", "outside edge bc only (β + γ > 1)"),
    ((-0.45, -0.3), "+--", "past vertex a: outside edges ca and ab"),
    ((1.35, -0.3), "-+-", "past vertex b: outside edges ab and bc"),
    ((-0.3, 1.5), "--+", "past vertex c: outside edges ca and bc"),
];

/// The signs of (α, β, γ) at (β, γ), as a region key.
fn signs(beta: f64, gamma: f64) -> String {
    [1.0 - beta - gamma, beta, gamma].iter().map(|v| if *v < 0.0 { '-' } else { '+' }).collect()
}

/// The map as lines of ASCII: the three lines, the vertices, each region's signs, and `P` at
/// (β, γ) — or an arrow at the border pointing to it when it is off the map.
pub fn figure(beta: f64, gamma: f64) -> Vec<String> {
    // The window: [-0.7, 1.7] both ways, grown to take the point in, at most to [-4, 5].
    let lo = (-0.7f64).min(beta - 0.2).min(gamma - 0.2).max(-4.0);
    let hi = 1.7f64.max(beta + 0.2).max(gamma + 0.2).min(5.0);
    let (dx, dy) = ((hi - lo) / W as f64, (hi - lo) / H as f64);
    let at = |col: usize, row: usize| (lo + (col as f64 + 0.5) * dx, hi - (row as f64 + 0.5) * dy);
    let mut grid = vec![vec![' '; W]; H];
    // Each line once per row (or column): the cell its exact position falls in.
    let col_of = |b: f64| ((b - lo) / dx).floor();
    let row_of = |g: f64| ((hi - g) / dy).floor();
    let inside = |c: f64, n: usize| c >= 0.0 && (c as usize) < n;
    for (row, line) in grid.iter_mut().enumerate() {
        let (_, g) = at(0, row);
        for (b, ch) in [(0.0, '|'), (1.0 - g, '\\')] {
            let c = col_of(b);
            if inside(c, W) {
                line[c as usize] = if line[c as usize] == ' ' { ch } else { '+' };
            }
        }
    }
    let r = row_of(0.0);
    if inside(r, H) {
        for cell in grid[r as usize].iter_mut() {
            *cell = if *cell == ' ' { '-' } else { '+' };
        }
    }
    let cell_of = |b: f64, g: f64| -> Option<(usize, usize)> {
        let (col, row) = (col_of(b), row_of(g));
        (inside(col, W) && inside(row, H)).then_some((col as usize, row as usize))
    };
    let mut put = |b: f64, g: f64, text: &str| {
        if let Some((col, row)) = cell_of(b, g) {
            let start = col.saturating_sub(text.len() / 2).min(W - text.len());
            for (k, ch) in text.chars().enumerate() {
                grid[row][start + k] = ch;
            }
        }
    };
    for ((b, g), key, _) in REGIONS {
        put(b, g, &format!("({})", key));
    }
    for (b, g, name) in [(0.0, 0.0, "a"), (1.0, 0.0, "b"), (0.0, 1.0, "c")] {
        if let Some((col, row)) = cell_of(b, g) {
            grid[row][col] = name.chars().next().expect("a name");
        }
    }
    match cell_of(beta, gamma) {
        Some((col, row)) => grid[row][col] = 'P',
        None if beta.is_finite() && gamma.is_finite() => {
            // Off the map: an arrow on the border, towards it.
            let (cb, cg) = (0.5 * (lo + hi), 0.5 * (lo + hi));
            let (vb, vg) = (beta - cb, gamma - cg);
            let k = ((hi - lo) * 0.49 / vb.abs().max(1e-300)).min((hi - lo) * 0.49 / vg.abs().max(1e-300));
            if let Some((col, row)) = cell_of(cb + vb * k, cg + vg * k) {
                let arrow = if vb.abs() * dy >= vg.abs() * dx {
                    if vb > 0.0 { '>' } else { '<' }
                } else if vg > 0.0 {
                    '^'
                } else {
                    'v'
                };
                grid[row][col] = arrow;
            }
        }
        None => {}
    }
    grid.into_iter().map(|l| l.into_iter().collect::<String>().trim_end().to_string()).collect()
}

pub(super) fn sign_map_page(cx: &Ctx) -> Option<Page> {
    let x = cx.s.x?;
    let (beta, gamma) = (x[0], x[1]);
    let key = signs(beta, gamma);
    let (_, _, region) = REGIONS.iter().find(|(_, k, _)| *k == key)?;
    let on_map = figure(beta, gamma).iter().any(|l| l.contains('P'));
    Some(Page {
        title: "Where the point is: the sign map".into(),
        blocks: vec![
            Block::Text(
                "In the triangle's own coordinates — β along b − a, γ along c − a, so a is (0, 0), b is (1, 0) and c is (0, 1) — the triangle is the corner β ≥ 0, γ ≥ 0, β + γ ≤ 1. The three lines β = 0 (through c and a), γ = 0 (through a and b) and β + γ = 1 (through b and c) cut the plane into seven regions, each named by the signs of (α, β, γ), α = 1 − β − γ; a hit needs (+, +, +)."
                    .into(),
            ),
            Block::Figure(figure(beta, gamma)),
            Block::Text(format!(
                "P is the plane point, (β, γ) = ({}, {}){}: signs ({}) — {region}.",
                cx.n(crate::walkthrough::Num::new(beta, cx.ex.and_then(|e| e.solve.x).map(|q| q[0]))),
                cx.n(crate::walkthrough::Num::new(gamma, cx.ex.and_then(|e| e.solve.x).map(|q| q[1]))),
                if on_map { "" } else { ", off the map where the arrow points" },
                key.chars().map(String::from).collect::<Vec<_>>().join(", ")
            )),
        ],
        emphasis: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each region's label lies in its region, the vertices sit where the lines meet, and
    /// the point is drawn in the region its signs name.
    #[test]
    fn the_map_is_in_the_right_places() {
        for ((b, g), key, _) in REGIONS {
            assert_eq!(signs(b, g), key, "the label of {key} is in its region");
        }
        let f = figure(0.25, 0.5);
        assert_eq!(f.len(), H);
        let find = |f: &[String], ch: char| {
            f.iter().enumerate().find_map(|(r, l)| l.chars().position(|c| c == ch).map(|c| (c, r)))
        };
        let (a, b, c, p) =
            (find(&f, 'a').unwrap(), find(&f, 'b').unwrap(), find(&f, 'c').unwrap(), find(&f, 'P').unwrap());
        assert!(a.1 == b.1 && a.0 < b.0, "b right of a: {a:?} {b:?}");
        assert!(a.0 == c.0 && c.1 < a.1, "c above a: {a:?} {c:?}");
        assert!(p.0 > a.0 && p.0 < b.0 && p.1 < a.1 && p.1 > c.1, "P inside: {p:?}\n{}", f.join("\n"));
        // Off the map: an arrow on the border.
        let far = figure(40.0, 0.3);
        assert!(find(&far, 'P').is_none() && find(&far, '>').is_some(), "{}", far.join("\n"));
        assert!(far.iter().all(|l| l.is_ascii()));
    }
}
