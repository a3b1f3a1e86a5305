//! The scene panel: the node tree of the scene shown — per node its index, name, mesh,
//! primitive and triangle counts — with the hit triangle's node highlighted, hidden nodes
//! marked, and the selected node's world transform below. Only the rows in view are built,
//! so a tree of any size draws as fast as a small one.

use glam::{DMat4, DVec3};
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};

use super::theme::Theme;
use super::{Digits, LADDER, fitted};
use crate::app::App;
use crate::app::nav::{self, HEADER_LINES};
use crate::scene::CameraProjection;

/// Deepest indentation drawn (deeper nodes line up there; the details give the depth).
const MAX_INDENT: usize = 10;
/// Width of the right-hand columns: mesh, primitives, triangles.
const RIGHT: usize = 15;

/// Marks the node of the hit triangle.
pub const HIT_MARK: char = '●';
/// Marks a hidden node.
pub const HIDDEN_MARK: char = '◌';
/// Marks the selected node.
pub const SELECTED_MARK: char = '›';

fn quoted(name: Option<&str>) -> String {
    match name {
        Some(n) if !n.is_empty() => format!(" \"{}\"", crate::safe::safe(n)),
        _ => String::new(),
    }
}

/// Pads or cuts `s` to exactly `w` characters.
fn fit(s: &str, w: usize) -> String {
    let n = s.chars().count();
    if n > w { s.chars().take(w).collect() } else { format!("{s}{}", " ".repeat(w - n)) }
}

/// The panel's lines for an inside area of `width × height`.
pub fn lines(app: &App, th: &Theme, width: u16, height: usize) -> Vec<Line<'static>> {
    let width = width as usize;
    let nav = &app.nav;
    let d = &app.world.scene().document;
    let mut out: Vec<Line<'static>> = Vec::new();
    let heading = match d.scene {
        Some(s) => format!(
            "Scene {s}{} ({} of {})",
            quoted(d.scenes.get(s).and_then(|e| e.name.as_deref())),
            s + 1,
            d.scenes.len()
        ),
        None => "All root nodes (the file has no scenes)".to_string(),
    };
    out.push(Line::from(Span::styled(heading, th.heading)));
    let mut counts = format!(
        "{} · {}",
        crate::fmt::count(nav.tree.order.len(), "node", "nodes"),
        crate::fmt::count(app.world.scene().len(), "triangle", "triangles")
    );
    if !d.cameras.is_empty() {
        counts.push_str(&format!(" · {}", crate::fmt::count(d.cameras.len(), "camera", "cameras")));
    }
    out.push(Line::from(Span::styled(counts, th.dim)));
    let hidden = nav.hidden_count();
    let state = if let Some(h) = nav.through_hidden {
        let n = app.world.scene().origin(h.triangle).node;
        Span::styled(format!("ray through hidden node {n}{}", quoted(d.nodes[n].name.as_deref())), th.bad)
    } else if hidden > 0 {
        Span::styled(format!("{hidden} hidden: not hit by the ray, not drawn"), th.key)
    } else if let Some(g) = app.view.gltf() {
        Span::styled(format!("looking through camera {} on node {}", g.camera, g.node), th.dim)
    } else {
        Span::raw("")
    };
    out.push(Line::from(state));
    let hint = if nav.keys {
        "↑↓←→  F frame  v hide  i isolate  u all"
    } else {
        "n: select nodes · s: close"
    };
    out.push(Line::from(Span::styled(hint.to_string(), th.dim)));
    let left_w = width.saturating_sub(RIGHT).max(1);
    let head = format!("{}{:>4}{:>3}{:>8}", fit("  node", left_w), "mesh", "p", "tris");
    out.push(Line::from(Span::styled(head, th.dim)));
    debug_assert_eq!(out.len(), HEADER_LINES);

    let (rows, details) = nav::list_rows(height);
    for &n in nav.rows.iter().skip(nav.scroll).take(rows) {
        out.push(row(app, th, n, left_w));
    }
    if details {
        while out.len() < height - nav::DETAIL_LINES {
            out.push(Line::default());
        }
        out.extend(details_lines(app, th, width));
    }
    out
}

/// One node's row: selection, hit/hidden mark, indentation, fold marker, index, name, and
/// the mesh, primitive and triangle columns.
fn row(app: &App, th: &Theme, n: usize, left_w: usize) -> Line<'static> {
    let nav = &app.nav;
    let d = &app.world.scene().document;
    let node = &d.nodes[n];
    let selected = nav.selected == Some(n);
    let hit = nav.hit_node == Some(n);
    let hidden = nav.hidden[n];
    let sel = if selected { SELECTED_MARK } else { ' ' };
    let mark = if hit {
        HIT_MARK
    } else if hidden {
        HIDDEN_MARK
    } else {
        ' '
    };
    let fold = match (nav.has_children(n), nav.expanded[n]) {
        (false, _) => ' ',
        (true, true) => '▾',
        (true, false) => '▸',
    };
    let indent = " ".repeat(nav.tree.depth[n].min(MAX_INDENT));
    let name = app.world.scene().node_label(n);
    let left = format!("{sel}{mark}{indent}{fold} {n} {name}");
    let mesh = match (node.mesh, node.camera) {
        (Some(m), _) => m.to_string(),
        (None, Some(c)) => format!("cam{c}"),
        (None, None) => String::new(),
    };
    let prims =
        node.mesh.and_then(|m| d.meshes.get(m)).map(|m| m.primitives.len().to_string()).unwrap_or_default();
    let tris = if node.mesh.is_some() {
        nav.tree.triangles[n].len().to_string()
    } else if nav.tree.subtree_triangles[n] > 0 {
        format!("({})", nav.tree.subtree_triangles[n])
    } else {
        String::new()
    };
    let text = format!("{}{mesh:>4}{prims:>3}{tris:>8}", fit(&left, left_w));
    let mut style = if hit {
        th.bad
    } else if hidden {
        th.dim
    } else {
        th.text
    };
    if selected && nav.keys {
        style = style.add_modifier(Modifier::REVERSED);
    }
    Line::from(Span::styled(text, style))
}

/// The selected node in detail: place in the tree, mesh or camera, world transform.
fn details_lines(app: &App, th: &Theme, width: usize) -> Vec<Line<'static>> {
    let nav = &app.nav;
    let d = &app.world.scene().document;
    let mut out = Vec::with_capacity(nav::DETAIL_LINES);
    let Some(n) = nav.selected else {
        out.push(Line::from(Span::styled("── no node selected".to_string(), th.heading)));
        out.resize(nav::DETAIL_LINES, Line::default());
        return out;
    };
    let node = &d.nodes[n];
    out.push(Line::from(Span::styled(format!("── node {n}{}", quoted(node.name.as_deref())), th.heading)));
    let place = match nav.tree.parent[n] {
        Some(p) => format!("depth {} · parent {p}{}", nav.tree.depth[n], quoted(d.nodes[p].name.as_deref())),
        None => "depth 0 · a root of the scene".to_string(),
    };
    out.push(Line::from(Span::styled(place, th.dim)));
    let what = match (node.mesh, node.camera) {
        (Some(m), _) => {
            let prims = d.meshes.get(m).map_or(0, |m| m.primitives.len());
            let mesh_name = quoted(d.meshes.get(m).and_then(|m| m.name.as_deref()));
            let tris = crate::fmt::count(nav.tree.triangles[n].len(), "tri", "tris");
            format!("mesh {m}{mesh_name} · {} · {tris}", crate::fmt::count(prims, "prim", "prims"))
        }
        (None, Some(c)) => match d.cameras.get(c).map(|c| c.projection) {
            Some(CameraProjection::Perspective { yfov, .. }) => {
                format!("camera {c}: perspective {}°", Digits::Fixed(3).num(yfov.to_degrees()))
            }
            Some(CameraProjection::Orthographic { ymag, .. }) => {
                format!("camera {c}: orthographic ymag {}", Digits::Fixed(3).num(ymag))
            }
            None => format!("camera {c}"),
        },
        (None, None) => {
            format!("no mesh · {} below", crate::fmt::count(nav.tree.subtree_triangles[n], "tri", "tris"))
        }
    };
    out.push(Line::from(Span::styled(what, th.text)));
    out.extend(transform_lines(&node.world, th, width));
    let last = if nav.hidden[n] {
        Span::styled("hidden: the ray passes through it".to_string(), th.key)
    } else if !nav.tree.triangles[n].is_empty() {
        let r = &nav.tree.triangles[n];
        Span::styled(format!("triangles {}..{} (:tri N)", r.start, r.end - 1), th.dim)
    } else {
        Span::raw("")
    };
    out.push(Line::from(last));
    out
}

/// The world transform in four lines: the translation, then the 3×3 (or "identity") with
/// its determinant and whether it mirrors. Numbers get fewer digits to fit `width`; a part
/// that cannot fit is left blank (the detail block keeps its height).
fn transform_lines(m: &DMat4, th: &Theme, width: usize) -> Vec<Line<'static>> {
    let t = m.w_axis.truncate();
    let cols = [m.x_axis.truncate(), m.y_axis.truncate(), m.z_axis.truncate()];
    let mut out = fitted(width, &LADDER, |d| {
        vec![Line::from(vec![Span::styled("T ".to_string(), th.key), Span::styled(d.vec(t), th.text)])]
    });
    out.resize(1, Line::default());
    if cols == [DVec3::X, DVec3::Y, DVec3::Z] {
        out.push(Line::from(vec![
            Span::styled("M ".to_string(), th.key),
            Span::styled("identity".to_string(), th.dim),
        ]));
        out.push(Line::default());
        out.push(Line::default());
        return out;
    }
    let det = m.determinant();
    let matrix = |d: Digits, with_det: bool| {
        let cells: Vec<[String; 3]> =
            (0..3).map(|r| [d.num(cols[0][r]), d.num(cols[1][r]), d.num(cols[2][r])]).collect();
        let w: Vec<usize> =
            (0..3).map(|c| cells.iter().map(|r| r[c].chars().count()).max().unwrap_or(1)).collect();
        let brackets = [("┌", "┐"), ("│", "│"), ("└", "┘")];
        let mut lines = Vec::new();
        for (r, (l, rb)) in brackets.iter().enumerate() {
            let row = (0..3).map(|c| format!("{:>w$}", cells[r][c], w = w[c])).collect::<Vec<_>>().join(" ");
            let mut spans = vec![
                Span::styled(if r == 0 { "M ".to_string() } else { "  ".to_string() }, th.key),
                Span::styled(format!("{l} {row} {rb}"), th.text),
            ];
            if r == 0 && with_det {
                spans.push(Span::styled(format!(" det {}", d.num(det)), th.dim));
            }
            if r == 1 && det < 0.0 {
                spans.push(Span::styled(" mirrored".to_string(), th.key));
            }
            lines.push(Line::from(spans));
        }
        lines
    };
    let mut rows = fitted(width, &LADDER, |d| matrix(d, true));
    if rows.is_empty() {
        rows = fitted(width, &LADDER, |d| matrix(d, false));
    }
    rows.resize(3, Line::default());
    out.extend(rows);
    out
}
