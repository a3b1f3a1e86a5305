//! A handout's figure: the triangle's plane seen face on, with the triangle, the failing
//! edge, the plane point P and the ray's shadow on the plane (from the foot of r to P), as a
//! LaTeX `picture` (no package needed: straight lines as `\qbezier`) or as SVG.

use glam::DVec3;

use crate::geom::Triangle;

/// A point of the figure, in the plane's own coordinates (x along b − a).
type P2 = (f64, f64);

/// What a figure shows, in the plane's coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// a, b, c.
    pub tri: [P2; 3],
    /// The plane point r + t·d (when there is one and it fits the figure).
    pub point: Option<P2>,
    /// The foot of r on the plane.
    pub foot: P2,
    /// The shadow of the ray's direction, from the foot (drawn when there is no point).
    pub heading: P2,
    /// The failing edge, by vertex indices (0 = a).
    pub edge: Option<(usize, usize)>,
    /// The point is behind the ray's origin (t < 0).
    pub behind: bool,
    /// The plane point is too far away to draw.
    pub point_off: bool,
}

/// The figure for `tri` and a ray from `origin` along `dir` meeting the plane at `point`
/// (`None` when it does not); `None` for a degenerate triangle (it has no plane).
pub fn figure(
    tri: &Triangle,
    origin: DVec3,
    dir: DVec3,
    point: Option<DVec3>,
    t: Option<f64>,
    edge: Option<(usize, usize)>,
) -> Option<Figure> {
    let (e, f) = (tri.b - tri.a, tri.c - tri.a);
    let n = tri.normal();
    if e.length() == 0.0 || n.length() == 0.0 || !n.is_finite() {
        return None;
    }
    let e1 = e.normalize();
    let e2 = n.normalize().cross(e1);
    let at = |p: DVec3| ((p - tri.a).dot(e1), (p - tri.a).dot(e2));
    let pts = [at(tri.a), at(tri.b), at(tri.c)];
    let size = e.length().max(f.length()).max((tri.c - tri.b).length());
    let centroid = ((pts[1].0 + pts[2].0) / 3.0, (pts[1].1 + pts[2].1) / 3.0);
    let near = |p: P2| (p.0 - centroid.0).hypot(p.1 - centroid.1) <= 3.0 * size;
    let mut foot = at(origin);
    if !near(foot) {
        // Pull a far foot in along its line to the centroid: the figure stays readable.
        let (dx, dy) = (foot.0 - centroid.0, foot.1 - centroid.1);
        let k = 3.0 * size / dx.hypot(dy);
        foot = (centroid.0 + dx * k, centroid.1 + dy * k);
    }
    let p = point.map(at).filter(|p| p.0.is_finite() && p.1.is_finite());
    let (hx, hy) = (dir.dot(e1), dir.dot(e2));
    let hl = hx.hypot(hy);
    let heading = if hl > 0.0 { (hx / hl * size * 0.6, hy / hl * size * 0.6) } else { (0.0, 0.0) };
    Some(Figure {
        tri: pts,
        point: p.filter(|p| near(*p)),
        foot,
        heading,
        edge,
        behind: t.is_some_and(|t| t < 0.0),
        point_off: p.is_some_and(|p| !near(p)),
    })
}

impl Figure {
    /// Everything drawn, for the bounding box.
    fn extent(&self) -> (P2, P2) {
        let mut all: Vec<P2> = self.tri.to_vec();
        all.push(self.foot);
        all.extend(self.point);
        if self.point.is_none() {
            all.push((self.foot.0 + self.heading.0, self.foot.1 + self.heading.1));
        }
        let lo = all.iter().fold((f64::INFINITY, f64::INFINITY), |m, p| (m.0.min(p.0), m.1.min(p.1)));
        let hi = all.iter().fold((f64::NEG_INFINITY, f64::NEG_INFINITY), |m, p| (m.0.max(p.0), m.1.max(p.1)));
        (lo, hi)
    }

    /// Maps the figure into a `side`-unit square with a margin, keeping its aspect.
    fn mapper(&self, side: f64) -> impl Fn(P2) -> P2 {
        let (lo, hi) = self.extent();
        let span = (hi.0 - lo.0).max(hi.1 - lo.1).max(1e-300);
        let margin = 0.1 * side;
        let k = (side - 2.0 * margin) / span;
        move |p: P2| (margin + (p.0 - lo.0) * k, margin + (p.1 - lo.1) * k)
    }

    /// The segments drawn: (from, to, kind) with kind 0 = edge, 1 = failing edge, 2 = dashed.
    fn segments(&self) -> Vec<(P2, P2, u8)> {
        let mut out = Vec::new();
        for (i, j) in [(0, 1), (1, 2), (2, 0)] {
            let failing = self.edge.is_some_and(|(p, q)| (p, q) == (i, j) || (q, p) == (i, j));
            out.push((self.tri[i], self.tri[j], u8::from(failing)));
        }
        match self.point {
            Some(p) => out.push((self.foot, p, 2)),
            None => out.push((self.foot, (self.foot.0 + self.heading.0, self.foot.1 + self.heading.1), 2)),
        }
        out
    }

    fn labels(&self) -> Vec<(P2, &'static str)> {
        let mut out = vec![(self.tri[0], "a"), (self.tri[1], "b"), (self.tri[2], "c"), (self.foot, "r")];
        if let Some(p) = self.point {
            out.push((p, "P"));
        }
        out
    }

    /// A LaTeX `picture`, 60 mm square (base LaTeX only).
    pub fn latex(&self) -> String {
        let side = 60.0;
        let m = self.mapper(side);
        let mut s = format!(
            "\\begin{{center}}\\setlength{{\\unitlength}}{{1mm}}\\begin{{picture}}({side:.0},{side:.0})\n"
        );
        let q = |a: P2, b: P2| {
            let mid = ((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0);
            format!("\\qbezier({:.2},{:.2})({:.2},{:.2})({:.2},{:.2})\n", a.0, a.1, mid.0, mid.1, b.0, b.1)
        };
        for (a, b, kind) in self.segments() {
            let (a, b) = (m(a), m(b));
            // A segment of no length (the ray straight down onto P) is no line, and \qbezier
            // would overflow on it.
            if (b.0 - a.0).hypot(b.1 - a.1) < 0.05 {
                continue;
            }
            match kind {
                0 => s.push_str(&format!("\\thinlines{}", q(a, b))),
                1 => s.push_str(&format!("\\linethickness{{0.8mm}}{}\\thinlines\n", q(a, b).trim_end())),
                _ => {
                    // Dashes of 1.5 mm every 2.5 mm.
                    let len = (b.0 - a.0).hypot(b.1 - a.1);
                    let n = (len / 2.5).floor() as usize;
                    for k in 0..=n {
                        let t0 = (k as f64 * 2.5) / len.max(1e-9);
                        let t1 = ((k as f64 * 2.5 + 1.5) / len.max(1e-9)).min(1.0);
                        if t0 >= 1.0 {
                            break;
                        }
                        let p0 = (a.0 + (b.0 - a.0) * t0, a.1 + (b.1 - a.1) * t0);
                        let p1 = (a.0 + (b.0 - a.0) * t1, a.1 + (b.1 - a.1) * t1);
                        if (p1.0 - p0.0).hypot(p1.1 - p0.1) >= 0.05 {
                            s.push_str(&q(p0, p1));
                        }
                    }
                }
            }
        }
        for (p, name) in self.labels() {
            let (x, y) = m(p);
            s.push_str(&format!(
                "\\put({x:.2},{y:.2}){{\\circle*{{1.2}}}}\\put({:.2},{:.2}){{${name}$}}\n",
                x + 1.0,
                y + 1.0
            ));
        }
        s.push_str("\\end{picture}\\end{center}\n");
        s
    }

    /// An SVG picture, 240 px square (y up, as the LaTeX one).
    pub fn svg(&self) -> String {
        let side = 240.0;
        let m = self.mapper(side);
        let f = |p: P2| {
            let (x, y) = m(p);
            (x, side - y)
        };
        let mut s = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{side:.0}\" height=\"{side:.0}\" viewBox=\"0 0 {side:.0} {side:.0}\" font-family=\"serif\" font-size=\"14\">\n"
        );
        let [a, b, c] = self.tri.map(f);
        s.push_str(&format!(
            "<polygon points=\"{:.2},{:.2} {:.2},{:.2} {:.2},{:.2}\" fill=\"#dbe7ff\" stroke=\"none\"/>\n",
            a.0, a.1, b.0, b.1, c.0, c.1
        ));
        for (p, q, kind) in self.segments() {
            let (p, q) = (f(p), f(q));
            let style = match kind {
                0 => "stroke=\"#1f3f8f\" stroke-width=\"1.5\"",
                1 => "stroke=\"#c62828\" stroke-width=\"4\"",
                _ => "stroke=\"#2e7d32\" stroke-width=\"1.5\" stroke-dasharray=\"6 4\"",
            };
            s.push_str(&format!(
                "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" {style}/>\n",
                p.0, p.1, q.0, q.1
            ));
        }
        for (p, name) in self.labels() {
            let (x, y) = f(p);
            s.push_str(&format!(
                "<circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"3\"/><text x=\"{:.2}\" y=\"{:.2}\" font-style=\"italic\">{name}</text>\n",
                x + 5.0,
                y - 5.0
            ));
        }
        s.push_str("</svg>\n");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assignment() -> Triangle {
        Triangle::new(DVec3::new(-2.0, -2.0, 1.0), DVec3::new(2.0, -2.0, 1.0), DVec3::new(0.0, 2.0, 1.0))
    }

    #[test]
    fn the_plane_is_seen_face_on_with_a_at_the_origin() {
        let p = DVec3::new(0.0, -3.0, 1.0);
        let f = figure(
            &assignment(),
            DVec3::new(0.0, 0.0, 5.0),
            p - DVec3::new(0.0, 0.0, 5.0),
            Some(p),
            Some(1.0),
            Some((0, 1)),
        )
        .unwrap();
        assert_eq!(f.tri[0], (0.0, 0.0));
        assert!((f.tri[1].0 - 4.0).abs() < 1e-12 && f.tri[1].1.abs() < 1e-12);
        assert!((f.tri[2].0 - 2.0).abs() < 1e-12 && (f.tri[2].1 - 4.0).abs() < 1e-12);
        // P is below edge ab (γ < 0), and the foot of r is above the centroid's x.
        let pt = f.point.unwrap();
        assert!((pt.0 - 2.0).abs() < 1e-12 && (pt.1 + 1.0).abs() < 1e-12, "{pt:?}");
        assert!((f.foot.0 - 2.0).abs() < 1e-12 && (f.foot.1 - 2.0).abs() < 1e-12, "{:?}", f.foot);
        let tex = f.latex();
        assert!(tex.is_ascii() && tex.contains("\\linethickness{0.8mm}") && tex.contains("$P$"), "{tex}");
        let svg = f.svg();
        assert_eq!(
            svg.matches("<line").count() - 1,
            3,
            "three edges and one dashed shadow (dashes are one line in SVG)"
        );
        assert!(svg.contains("#c62828"), "the failing edge is red");
        // A degenerate triangle has no plane to draw.
        let flat = Triangle::new(DVec3::ZERO, DVec3::X, DVec3::X * 2.0);
        assert!(figure(&flat, DVec3::Z, -DVec3::Z, None, None, None).is_none());
    }
}
