//! The node graph: local and world matrices, the hierarchy (children, parents, cycles),
//! the scene shown and its depth-first walk, and the nodes as the scene keeps them.

use glam::{DMat4, DQuat, DVec3};
use gltf::json::Root;

use super::LoadOptions;
use super::info::Warnings;
use crate::safe::kept;
use crate::scene::NodeInfo;

/// The hierarchy of the file's nodes.
pub(super) struct Graph {
    /// Local transforms.
    pub(super) locals: Vec<DMat4>,
    /// World transforms (the parent chain's product).
    pub(super) worlds: Vec<DMat4>,
    /// Children lists (links refused with a warning left out).
    pub(super) children: Vec<Vec<usize>>,
    /// The parent of each node.
    pub(super) parent: Vec<Option<usize>>,
}

/// The scene shown and the walk over it.
pub(super) struct Walk {
    /// The scene index (`None`: every root node).
    pub(super) scene: Option<usize>,
    /// Its roots.
    pub(super) roots: Vec<usize>,
    /// The nodes depth-first, pre-order, children in order: the triangle numbering's order.
    pub(super) order: Vec<usize>,
    /// Per node: reached by the walk.
    pub(super) in_scene: Vec<bool>,
}

/// The matrices and the hierarchy, with a warning for each matrix that is not affine.
pub(super) fn graph(root: &Root, warnings: &mut Warnings) -> Result<Graph, String> {
    let locals = local_matrices(root)?;
    for (i, n) in root.nodes.iter().enumerate() {
        if let Some(m) = n.matrix
            && [m[3], m[7], m[11], m[15]] != [0.0, 0.0, 0.0, 1.0]
        {
            warnings.once(format!(
                "nodes[{i}].matrix is not affine (its bottom row is {} {} {} {}, not 0 0 0 1): the row is ignored",
                m[3], m[7], m[11], m[15]
            ));
        }
    }
    let (children, parent) = hierarchy(root, warnings)?;
    let worlds = world_matrices(root, &locals, &children, &parent)?;
    Ok(Graph { locals, worlds, children, parent })
}

/// The scene shown (`--scene`, else the file's `scene`, else scene 0, else every root node)
/// and its depth-first walk.
pub(super) fn walk(
    root: &Root,
    opts: &LoadOptions,
    graph: &Graph,
    warnings: &mut Warnings,
) -> Result<Walk, String> {
    let scene = match opts.scene {
        Some(s) if s >= root.scenes.len() => {
            return Err(format!(
                "scene {s} does not exist (the file has {})",
                crate::fmt::range(root.scenes.len(), "scenes")
            ));
        }
        Some(s) => Some(s),
        None => match root.scene {
            Some(s) if s.value() >= root.scenes.len() => {
                return Err(format!(
                    "scene: scene {} does not exist (the file has {})",
                    s.value(),
                    root.scenes.len()
                ));
            }
            Some(s) => Some(s.value()),
            None if !root.scenes.is_empty() => Some(0),
            None => None,
        },
    };
    let roots: Vec<usize> = match scene {
        Some(s) => {
            let mut r = Vec::new();
            for (k, n) in root.scenes[s].nodes.iter().enumerate() {
                if n.value() >= root.nodes.len() {
                    return Err(format!("scenes[{s}].nodes[{k}]: node {} does not exist", n.value()));
                }
                r.push(n.value());
            }
            r
        }
        None => (0..root.nodes.len()).filter(|n| graph.parent[*n].is_none()).collect(),
    };
    let mut order = Vec::new();
    let mut in_scene = vec![false; root.nodes.len()];
    let mut stack: Vec<usize> = roots.iter().rev().copied().collect();
    while let Some(n) = stack.pop() {
        if in_scene[n] {
            warnings
                .once(format!("nodes[{n}] is reached twice from the scene's roots; the second is ignored"));
            continue;
        }
        in_scene[n] = true;
        order.push(n);
        stack.extend(graph.children[n].iter().rev());
    }
    Ok(Walk { scene, roots, order, in_scene })
}

/// The nodes as the scene keeps them, their matrices moved in (not copied), and the file's
/// own node records freed: a file of a million small nodes holds each once.
pub(super) fn node_infos(root: &mut Root, graph: Graph, in_scene: &[bool]) -> Vec<NodeInfo> {
    std::mem::take(&mut root.nodes)
        .into_iter()
        .zip(graph.locals.into_iter().zip(graph.worlds))
        .zip(graph.children)
        .enumerate()
        .map(|(i, ((n, (local, world)), children))| NodeInfo {
            name: n.name.map(kept),
            mesh: n.mesh.map(|m| m.value()),
            camera: n.camera.map(|c| c.value()),
            skin: n.skin.map(|s| s.value()),
            children,
            local,
            world,
            in_scene: in_scene[i],
            triangles: 0,
            gpu_instances: None,
        })
        .collect()
}

/// Local matrices of all nodes, in f64, refusing non-finite values.
fn local_matrices(root: &Root) -> Result<Vec<DMat4>, String> {
    root.nodes
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let m = if let Some(m) = n.matrix {
                let cols: [f64; 16] = m.map(|v| v as f64);
                if cols.iter().any(|v| !v.is_finite()) {
                    return Err(format!("nodes[{i}].matrix has a non-finite entry"));
                }
                DMat4::from_cols_array(&cols)
            } else {
                let t = n
                    .translation
                    .map(|t| DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64))
                    .unwrap_or(DVec3::ZERO);
                let s =
                    n.scale.map(|s| DVec3::new(s[0] as f64, s[1] as f64, s[2] as f64)).unwrap_or(DVec3::ONE);
                let q = n
                    .rotation
                    .map(|r| DQuat::from_xyzw(r.0[0] as f64, r.0[1] as f64, r.0[2] as f64, r.0[3] as f64))
                    .unwrap_or(DQuat::IDENTITY);
                if !t.is_finite() || !s.is_finite() || !q.is_finite() {
                    return Err(format!("nodes[{i}] has a non-finite translation, rotation or scale"));
                }
                let len = q.length();
                if len == 0.0 {
                    return Err(format!("nodes[{i}].rotation is the zero quaternion"));
                }
                DMat4::from_scale_rotation_translation(s, q / len, t)
            };
            Ok(m)
        })
        .collect()
}

/// Children lists (checked) and the parent of each node. A node listed as the child of two
/// parents keeps the first; the second link is dropped with a warning.
#[allow(clippy::type_complexity)]
fn hierarchy(root: &Root, warnings: &mut Warnings) -> Result<(Vec<Vec<usize>>, Vec<Option<usize>>), String> {
    let n = root.nodes.len();
    let mut parent: Vec<Option<usize>> = vec![None; n];
    let mut children = vec![Vec::new(); n];
    for (p, node) in root.nodes.iter().enumerate() {
        for (k, c) in node.children.iter().flatten().enumerate() {
            let c = c.value();
            if c >= n {
                return Err(format!("nodes[{p}].children[{k}]: node {c} does not exist"));
            }
            if c == p {
                return Err(format!("nodes[{p}].children[{k}]: node {p} is its own child (a cycle)"));
            }
            match parent[c] {
                Some(q) => warnings.once(format!(
                    "nodes[{c}] is a child of both nodes[{q}] and nodes[{p}]; the link from nodes[{p}] is ignored"
                )),
                None => {
                    parent[c] = Some(p);
                    children[p].push(c);
                }
            }
        }
    }
    Ok((children, parent))
}

/// World matrices (parent × child) of every node, iteratively (a 10,000-deep chain is fine).
/// Nodes that no parentless node reaches sit on a cycle: an error.
fn world_matrices(
    root: &Root,
    locals: &[DMat4],
    children: &[Vec<usize>],
    parent: &[Option<usize>],
) -> Result<Vec<DMat4>, String> {
    let n = root.nodes.len();
    let mut world = vec![DMat4::IDENTITY; n];
    let mut done = vec![false; n];
    let mut stack: Vec<usize> = (0..n).filter(|i| parent[*i].is_none()).collect();
    for &r in &stack {
        world[r] = locals[r];
    }
    while let Some(p) = stack.pop() {
        done[p] = true;
        for &c in &children[p] {
            world[c] = world[p] * locals[c];
            if !world[c].is_finite() {
                return Err(format!("nodes[{c}]: its world transform overflows (non-finite)"));
            }
            stack.push(c);
        }
    }
    if let Some(bad) = (0..n).find(|i| !done[*i]) {
        return Err(format!("nodes[{bad}] is part of a cycle in the node hierarchy"));
    }
    Ok(world)
}
