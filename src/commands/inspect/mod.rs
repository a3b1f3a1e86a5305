//! `trisect inspect`: the structure of a glTF file as trisect sees it (text, JSON, Markdown).

mod catalog;

use crate::error::Result;
use crate::scene::LoadOptions;
use clap::ValueEnum;
use glam::DMat4;
use serde_json::{Value, json};

use crate::fmt::{json_num, json_vec, short, vec_short};
use crate::safe::{md, safe, safe_line};
use crate::scene::{CameraProjection, NodeTree, Scene, camera_pose};

/// `trisect inspect`.
#[derive(Debug, clap::Args)]
pub struct InspectArgs {
    /// The scene: a .gltf/.glb path or @assignment.
    pub scene: String,
    /// Output format.
    #[arg(long, value_enum, default_value_t = InspectFormat::Text)]
    pub format: InspectFormat,
}

/// Formats of `inspect`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum InspectFormat {
    /// Human-readable text.
    Text,
    /// One JSON object.
    Json,
    /// Markdown tables.
    Markdown,
}

/// Runs `inspect`.
pub fn run(args: InspectArgs, ctx: &super::Context) -> Result<()> {
    // Describing a file needs no triangle of it: what cannot be decoded is a warning.
    let opts = LoadOptions { describe: true, ..ctx.load };
    let scene = crate::scene::load(&args.scene, &opts)?;
    let text = match args.format {
        InspectFormat::Text => to_text(&scene),
        InspectFormat::Json => {
            let mut s = crate::safe::json_pretty(&to_json(&scene));
            s.push('\n');
            s
        }
        InspectFormat::Markdown => to_markdown(&scene),
    };
    super::print(&text)
}

/// The JSON form (SPEC §2: at least `triangles`, `bounds`, `scene`, `scenes`, `nodes`,
/// `meshes`, `cameras`, `warnings`), with everything the scene panel shows: per node its
/// place in the tree, counts and world transform; per camera where it is.
pub fn to_json(scene: &Scene) -> Value {
    let d = &scene.document;
    let tree = NodeTree::new(scene);
    let bounds =
        scene.bounds.map(|b| json!({"min": json_vec(b.min), "max": json_vec(b.max)})).unwrap_or(Value::Null);
    let nodes: Vec<Value> = d
        .nodes
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let in_walk = tree.pos[i].is_some();
            let own = &tree.triangles[i];
            let det = n.world.determinant();
            json!({
                "index": i,
                "name": n.name,
                "mesh": n.mesh,
                "mesh_name": n.mesh.and_then(|m| d.meshes.get(m)).and_then(|m| m.name.clone()),
                "primitives": n.mesh.and_then(|m| d.meshes.get(m)).map(|m| m.primitives.len()),
                "camera": n.camera,
                "skin": n.skin,
                "children": n.children,
                "in_scene": n.in_scene,
                "depth": in_walk.then_some(tree.depth[i]),
                "parent": tree.parent[i],
                "triangles": n.triangles,
                "gpu_instances": n.gpu_instances,
                "first_triangle": (!own.is_empty()).then_some(own.start),
                "subtree_triangles": tree.subtree_triangles[i],
                "matrix": matrix_json(&n.local),
                "world": matrix_json(&n.world),
                "world_translation": json_vec(n.world.w_axis.truncate()),
                "world_det": json_num(det),
                "mirrored": det < 0.0,
            })
        })
        .collect();
    let meshes: Vec<Value> = d
        .meshes
        .iter()
        .enumerate()
        .map(|(i, m)| {
            json!({
                "index": i,
                "name": m.name,
                "weights": m.weights.iter().map(|w| json_num(*w)).collect::<Vec<_>>(),
                "primitives": m.primitives.iter().map(|p| json!({
                    "mode": p.mode,
                    "vertices": p.vertices,
                    "indices": p.indices,
                    "index_type": p.index_type,
                    "attributes": p.attributes.iter().map(|(k, v)| (k.clone(), Value::String(v.clone()))).collect::<serde_json::Map<_, _>>(),
                    "targets": p.targets,
                    "triangles": p.triangles,
                    "skipped": p.skipped,
                    "declared_triangles": p.declared,
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    let cameras: Vec<Value> = d
        .cameras
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let mut v = match c.projection {
                CameraProjection::Perspective { yfov, aspect, znear, zfar } => json!({
                    "type": "perspective", "yfov": json_num(yfov), "aspect_ratio": aspect.map(json_num),
                    "znear": json_num(znear), "zfar": zfar.map(json_num),
                }),
                CameraProjection::Orthographic { xmag, ymag, znear, zfar } => json!({
                    "type": "orthographic", "xmag": json_num(xmag), "ymag": json_num(ymag),
                    "znear": json_num(znear), "zfar": json_num(zfar),
                }),
            };
            v["index"] = json!(i);
            v["name"] = json!(c.name);
            v["nodes"] = json!(c.nodes);
            let pose = camera_pose(d, i).ok();
            v["node"] = json!(pose.map(|p| p.node));
            v["eye"] = pose.map_or(Value::Null, |p| json_vec(p.eye));
            v["forward"] = pose.map_or(Value::Null, |p| json_vec(p.forward));
            v["up"] = pose.map_or(Value::Null, |p| json_vec(p.up));
            v
        })
        .collect();
    let mut out = json!({
        "version": crate::fmt::JSON_VERSION,
        "file": scene.name,
        "generator": d.generator,
        "triangles": scene.len(),
        "vertices": scene.vertices.len(),
        "bounds": bounds,
        "scene": d.scene,
        "roots": d.roots,
        "order": tree.order,
        "scenes": d.scenes.iter().enumerate().map(|(i, s)| json!({"index": i, "name": s.name, "nodes": s.roots})).collect::<Vec<_>>(),
        "nodes": nodes,
        "meshes": meshes,
        "cameras": cameras,
        "skins": d.skins,
        "animations": d.animations,
        "pose": scene.pose,
        "extensions_used": d.extensions_used,
        "extensions_required": d.extensions_required,
        "warnings": scene.warnings,
    });
    if let Value::Object(o) = &mut out {
        for (k, v) in catalog::json(d) {
            o.insert(k.to_string(), v);
        }
    }
    out
}

/// Tree levels indented in the text form; deeper nodes show their depth as a number.
const MAX_INDENT: usize = 24;

fn safe_list(items: &[String]) -> String {
    items.iter().map(|s| safe(s).to_string()).collect::<Vec<_>>().join(", ")
}

fn md_list(items: &[String]) -> String {
    items.iter().map(|s| md(s)).collect::<Vec<_>>().join(", ")
}

fn matrix_json(m: &DMat4) -> Value {
    Value::Array(m.to_cols_array().iter().map(|v| json_num(*v)).collect())
}

/// The affine part of a matrix as one line: `T (x, y, z)` and, when not the identity, the
/// 3×3 rows.
fn transform_line(m: &DMat4) -> String {
    let t = m.w_axis.truncate();
    let lin = [m.x_axis.truncate(), m.y_axis.truncate(), m.z_axis.truncate()];
    let identity = lin[0] == glam::DVec3::X && lin[1] == glam::DVec3::Y && lin[2] == glam::DVec3::Z;
    let mut s = format!("T {}", vec_short(t));
    if !identity {
        let rows: Vec<String> = (0..3)
            .map(|r| format!("{} {} {}", short(lin[0][r]), short(lin[1][r]), short(lin[2][r])))
            .collect();
        s.push_str(&format!("  M [{}]  det {}", rows.join("; "), short(m.determinant())));
    }
    s
}

fn name(n: &Option<String>) -> String {
    n.as_ref().map(|n| format!(" \"{}\"", safe(n))).unwrap_or_default()
}

/// The text form: summary, node tree with world transforms, meshes, cameras, warnings.
pub fn to_text(scene: &Scene) -> String {
    let d = &scene.document;
    let mut out = String::new();
    let mut line = |s: String| {
        out.push_str(&s);
        out.push('\n');
    };
    line(format!("file        {}", safe(&scene.name)));
    if let Some(g) = &d.generator {
        line(format!("generator   {}", safe(g)));
    }
    match d.scene {
        Some(s) => line(format!("scene       {s}{} (of {})", name(&d.scenes[s].name), d.scenes.len())),
        None => line("scene       none defined: every root node is shown".into()),
    }
    line(format!("triangles   {}  ({} world vertices)", scene.len(), scene.vertices.len()));
    // Primitives not decoded (Draco) still declare their triangles: per node that uses them.
    let declared: usize = d
        .nodes
        .iter()
        .filter(|n| n.in_scene)
        .filter_map(|n| n.mesh.and_then(|m| d.meshes.get(m)))
        .flat_map(|m| m.primitives.iter().filter_map(|p| p.declared))
        .sum();
    if declared > 0 {
        line(format!(
            "            and {declared} more that primitives not decoded declare (their accessors' counts)"
        ));
    }
    match scene.bounds {
        Some(b) => line(format!("bounds      min {}  max {}", vec_short(b.min), vec_short(b.max))),
        None => line("bounds      none (no triangles)".into()),
    }
    line(format!("pose        {}", scene.pose));
    if !d.extensions_used.is_empty() {
        line(format!("extensions  used: {}", safe_list(&d.extensions_used)));
    }
    if !d.extensions_required.is_empty() {
        line(format!("            required: {}", safe_list(&d.extensions_required)));
    }
    if d.skins + d.animations > 0 {
        line(format!("            {} skins, {} animations (not played)", d.skins, d.animations));
    }
    line("nodes (the scene shown, depth-first; world transforms)".into());
    let mut stack: Vec<(usize, usize, bool)> = d.roots.iter().rev().map(|r| (*r, 0, true)).collect();
    let mut seen = vec![false; d.nodes.len()];
    while let Some((n, depth, _)) = stack.pop() {
        if seen[n] {
            continue;
        }
        seen[n] = true;
        let node = &d.nodes[n];
        let mut what = Vec::new();
        if let Some(m) = node.mesh {
            let copies = node
                .gpu_instances
                .map(|k| format!(" × {}", crate::fmt::count(k as usize, "GPU instance", "GPU instances")))
                .unwrap_or_default();
            what.push(format!(
                "mesh {m}{copies} → {}",
                crate::fmt::count(node.triangles, "triangle", "triangles")
            ));
        }
        if let Some(c) = node.camera {
            what.push(format!("camera {c}"));
        }
        if let Some(s) = node.skin {
            what.push(format!("skin {s}"));
        }
        // Indented up to a depth, then the depth as a number: a 100,000-deep chain of nodes
        // prints a line per node, not a triangle of spaces.
        let indent = "  ".repeat(depth.min(MAX_INDENT) + 1);
        let deep = if depth > MAX_INDENT { format!("[depth {depth}] ") } else { String::new() };
        line(format!("{indent}{deep}{n}{}  {}", name(&node.name), what.join(", ")));
        line(format!("{indent}   {}", transform_line(&node.world)));
        for c in node.children.iter().rev() {
            stack.push((*c, depth + 1, false));
        }
    }
    let outside = d.nodes.iter().filter(|n| !n.in_scene).count();
    if outside > 0 {
        line(format!("  ({outside} nodes are not in the scene shown)"));
    }
    line("meshes".into());
    for (i, m) in d.meshes.iter().enumerate() {
        line(format!(
            "  {i}{}: {}",
            name(&m.name),
            crate::fmt::count(m.primitives.len(), "primitive", "primitives")
        ));
        for (p, prim) in m.primitives.iter().enumerate() {
            let idx = match (prim.indices, &prim.index_type) {
                (Some(n), Some(t)) => format!("{n} indices {t}"),
                (Some(n), None) => format!("{n} indices"),
                _ => "not indexed".into(),
            };
            let attrs: Vec<String> =
                prim.attributes.iter().map(|(k, v)| format!("{} {v}", safe(k))).collect();
            let tail = match (&prim.skipped, prim.declared) {
                (Some(why), Some(n)) => {
                    format!("skipped: {why}; {} declared", crate::fmt::count(n, "triangle", "triangles"))
                }
                (Some(why), None) => format!("skipped: {why}"),
                (None, _) => {
                    format!("{} per instance", crate::fmt::count(prim.triangles, "triangle", "triangles"))
                }
            };
            let targets =
                if prim.targets > 0 { format!(", {} morph targets", prim.targets) } else { String::new() };
            line(format!(
                "    {p}: {}, {} vertices, {idx}{targets}; {}; {tail}",
                prim.mode,
                prim.vertices,
                attrs.join(", ")
            ));
        }
    }
    if !d.cameras.is_empty() {
        line("cameras".into());
        for (i, c) in d.cameras.iter().enumerate() {
            let p = match c.projection {
                CameraProjection::Perspective { yfov, aspect, znear, zfar } => {
                    let r = |x: f64| crate::fmt::rounded(x, 4);
                    let aspect = aspect.map(|a| format!(", aspect {}", r(a))).unwrap_or_default();
                    let far = zfar.map_or("infinite".to_string(), r);
                    format!(
                        "perspective, yfov {}°{aspect}, znear {}, zfar {far}",
                        r(yfov.to_degrees()),
                        r(znear)
                    )
                }
                CameraProjection::Orthographic { xmag, ymag, znear, zfar } => {
                    let r = |x: f64| crate::fmt::rounded(x, 4);
                    format!(
                        "orthographic, xmag {} ymag {}, znear {}, zfar {}",
                        r(xmag),
                        r(ymag),
                        r(znear),
                        r(zfar)
                    )
                }
            };
            line(format!("  {i}{}: {p}; on nodes {:?}", name(&c.name), c.nodes));
            if let Ok(pose) = camera_pose(d, i) {
                line(format!(
                    "     eye {}  forward {}  up {}",
                    vec_short(pose.eye),
                    vec_short(pose.forward),
                    vec_short(pose.up)
                ));
            }
        }
    }
    for l in catalog::text(d) {
        line(l);
    }
    if scene.warnings.is_empty() {
        line("warnings    none".into());
    } else {
        line("warnings".into());
        for w in &scene.warnings {
            line(format!("  - {}", safe_line(w)));
        }
    }
    out
}

/// The Markdown form: the same facts as tables, for notes and issue reports.
pub fn to_markdown(scene: &Scene) -> String {
    let d = &scene.document;
    let mut out = format!("# {}\n\n", md(&scene.name));
    out.push_str("| | |\n|---|---|\n");
    out.push_str(&format!(
        "| scene | {} |\n",
        d.scene.map(|s| s.to_string()).unwrap_or_else(|| "all roots".into())
    ));
    out.push_str(&format!("| triangles | {} |\n", scene.len()));
    out.push_str(&format!("| world vertices | {} |\n", scene.vertices.len()));
    if let Some(b) = scene.bounds {
        out.push_str(&format!("| bounds | {} .. {} |\n", vec_short(b.min), vec_short(b.max)));
    }
    out.push_str(&format!("| pose | {} |\n", scene.pose));
    if !d.extensions_used.is_empty() {
        out.push_str(&format!("| extensions used | {} |\n", md_list(&d.extensions_used)));
    }
    if !d.extensions_required.is_empty() {
        out.push_str(&format!("| extensions required | {} |\n", md_list(&d.extensions_required)));
    }
    out.push_str("\n## Nodes\n\n| node | name | mesh | triangles | in scene | world transform |\n|---|---|---|---|---|---|\n");
    for (i, n) in d.nodes.iter().enumerate() {
        out.push_str(&format!(
            "| {i} | {} | {} | {} | {} | {} |\n",
            md(n.name.as_deref().unwrap_or_default()),
            n.mesh.map(|m| m.to_string()).unwrap_or_default(),
            n.triangles,
            if n.in_scene { "yes" } else { "no" },
            transform_line(&n.world)
        ));
    }
    out.push_str("\n## Meshes\n\n| mesh | name | primitive | mode | vertices | indices | attributes | triangles |\n|---|---|---|---|---|---|---|---|\n");
    for (i, m) in d.meshes.iter().enumerate() {
        for (p, prim) in m.primitives.iter().enumerate() {
            let attrs: Vec<String> = prim.attributes.iter().map(|(k, v)| format!("{} {v}", md(k))).collect();
            out.push_str(&format!(
                "| {i} | {} | {p} | {} | {} | {} | {} | {} |\n",
                md(m.name.as_deref().unwrap_or_default()),
                prim.mode,
                prim.vertices,
                match (prim.indices, &prim.index_type) {
                    (Some(n), Some(t)) => format!("{n} {t}"),
                    (Some(n), None) => n.to_string(),
                    _ => "—".into(),
                },
                attrs.join(", "),
                prim.skipped.clone().unwrap_or_else(|| prim.triangles.to_string())
            ));
        }
    }
    if !scene.warnings.is_empty() {
        out.push_str("\n## Warnings\n\n");
        for w in &scene.warnings {
            out.push_str(&format!("- {}\n", crate::safe::md_escape(&safe_line(w))));
        }
    }
    out
}
