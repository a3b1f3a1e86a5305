//! The node tree of the scene shown, flattened depth-first, and where its glTF cameras are:
//! what the scene panel and `inspect` both read, so that they cannot disagree.
//!
//! Everything is built iteratively (no recursion over the tree's depth): a 10,000-deep
//! chain of nodes is as fine as a flat list.

use std::ops::Range;

use glam::DVec3;

use super::{CameraProjection, Document, Scene};

/// The scene shown as a tree: per node of the file its place in the depth-first walk that
/// numbers the triangles (SPEC §1), its depth, parent and triangle counts.
///
/// Invariants: `order` lists each node of the scene shown once, pre-order, children in
/// order; the subtree of node `n` is `order[pos[n]..end[n]]`; per-node vectors have one
/// entry per node of the file (nodes outside the scene shown have `pos` `None`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NodeTree {
    /// The nodes of the scene shown, depth-first pre-order.
    pub order: Vec<usize>,
    /// Per node: its position in `order`.
    pub pos: Vec<Option<usize>>,
    /// Per node: its depth (roots are 0).
    pub depth: Vec<usize>,
    /// Per node: its parent in the walk (`None` for roots and nodes outside the scene).
    pub parent: Vec<Option<usize>>,
    /// Per node: one past the last position of its subtree in `order`.
    pub end: Vec<usize>,
    /// Per node: the global ids of its own triangles (its mesh's primitives, contiguous in
    /// the numbering); empty when it has none.
    pub triangles: Vec<Range<usize>>,
    /// Per node: its own triangles and all its descendants'.
    pub subtree_triangles: Vec<usize>,
}

impl NodeTree {
    /// The tree of the scene shown in `scene`.
    pub fn new(scene: &Scene) -> NodeTree {
        let d = &scene.document;
        let n = d.nodes.len();
        let mut t = NodeTree {
            order: Vec::new(),
            pos: vec![None; n],
            depth: vec![0; n],
            parent: vec![None; n],
            end: vec![0; n],
            triangles: vec![0..0; n],
            subtree_triangles: vec![0; n],
        };
        // The loader's walk: roots in order, children in order, a node reached twice kept
        // where it was reached first.
        let mut stack: Vec<(usize, Option<usize>)> =
            d.roots.iter().rev().filter(|r| **r < n).map(|r| (*r, None)).collect();
        while let Some((node, parent)) = stack.pop() {
            if t.pos[node].is_some() {
                continue;
            }
            t.pos[node] = Some(t.order.len());
            t.order.push(node);
            t.parent[node] = parent;
            t.depth[node] = parent.map_or(0, |p| t.depth[p] + 1);
            stack.extend(d.nodes[node].children.iter().rev().filter(|c| **c < n).map(|c| (*c, Some(node))));
        }
        for p in &scene.primitives {
            let node = p.node as usize;
            let (first, last) = (p.first as usize, (p.first + p.count) as usize);
            let r = &mut t.triangles[node];
            *r = if r.start == r.end { first..last } else { r.start.min(first)..r.end.max(last) };
        }
        for (i, &node) in t.order.iter().enumerate() {
            t.end[node] = i + 1;
            t.subtree_triangles[node] = t.triangles[node].len();
        }
        // Children come after their parent in pre-order: fold the subtrees backwards.
        for &node in t.order.iter().rev() {
            if let Some(p) = t.parent[node] {
                t.end[p] = t.end[p].max(t.end[node]);
                t.subtree_triangles[p] += t.subtree_triangles[node];
            }
        }
        t
    }

    /// The nodes of `node`'s subtree (itself first), in walk order.
    pub fn subtree(&self, node: usize) -> &[usize] {
        match self.pos.get(node).copied().flatten() {
            Some(p) => &self.order[p..self.end[node]],
            None => &[],
        }
    }

    /// `node`'s ancestors, nearest first.
    pub fn ancestors(&self, node: usize) -> impl Iterator<Item = usize> + '_ {
        std::iter::successors(self.parent.get(node).copied().flatten(), |p| self.parent[*p])
    }

    /// `a` is `b` or one of its ancestors.
    pub fn contains(&self, a: usize, b: usize) -> bool {
        match (self.pos.get(a).copied().flatten(), self.pos.get(b).copied().flatten()) {
            (Some(pa), Some(pb)) => pa <= pb && pb < self.end[a],
            _ => false,
        }
    }
}

/// Where a glTF camera is: the world pose of the first node (in the walk order) that
/// carries it. glTF cameras look down their local −Z with +Y up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraPose {
    /// The camera's index.
    pub camera: usize,
    /// The node it is on.
    pub node: usize,
    /// How many more nodes of the scene shown carry the same camera.
    pub other_nodes: usize,
    /// The camera's position, world space.
    pub eye: DVec3,
    /// Its view direction (world −Z of the node), unit length.
    pub forward: DVec3,
    /// Its up direction (world +Y of the node, made orthogonal to `forward`), unit length.
    pub up: DVec3,
    /// Its projection as the file gives it.
    pub projection: CameraProjection,
}

/// The pose of camera `camera` in the scene shown, or why there is none.
pub fn camera_pose(doc: &Document, camera: usize) -> Result<CameraPose, String> {
    let info = doc
        .cameras
        .get(camera)
        .ok_or_else(|| format!("camera {camera} does not exist (the file has {})", doc.cameras.len()))?;
    let node =
        *info.nodes.first().ok_or_else(|| format!("camera {camera} is on no node of the scene shown"))?;
    let w = doc.nodes[node].world;
    let eye = w.transform_point3(DVec3::ZERO);
    let forward = w
        .transform_vector3(DVec3::NEG_Z)
        .try_normalize()
        .ok_or_else(|| format!("camera {camera}: node {node}'s transform collapses its view direction"))?;
    let y = w.transform_vector3(DVec3::Y);
    let up =
        (y - forward * y.dot(forward)).try_normalize().unwrap_or_else(|| forward.any_orthonormal_vector());
    Ok(CameraPose {
        camera,
        node,
        other_nodes: info.nodes.len() - 1,
        eye,
        forward,
        up,
        projection: info.projection,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{NodeInfo, PrimitiveInstance};
    use glam::DMat4;

    fn node(children: Vec<usize>) -> NodeInfo {
        NodeInfo {
            name: None,
            mesh: None,
            camera: None,
            skin: None,
            children,
            local: DMat4::IDENTITY,
            world: DMat4::IDENTITY,
            in_scene: true,
            triangles: 0,
            gpu_instances: None,
        }
    }

    fn scene(nodes: Vec<NodeInfo>, roots: Vec<usize>, primitives: Vec<PrimitiveInstance>) -> Scene {
        let tris = primitives.iter().map(|p| p.count as usize).sum();
        Scene {
            name: "t".into(),
            vertices: vec![DVec3::ZERO],
            triangles: vec![[0, 0, 0]; tris],
            primitives,
            document: Document { nodes, roots, ..Default::default() },
            warnings: Vec::new(),
            bounds: None,
            pose: String::new(),
            appearance: Default::default(),
        }
    }

    fn inst(node: u32, first: u32, count: u32) -> PrimitiveInstance {
        PrimitiveInstance { node, mesh: 0, primitive: 0, instance: None, first, count, mirrored: false }
    }

    #[test]
    fn walk_order_depths_and_subtrees() {
        // 0 ─┬─ 1 ── 3
        //    └─ 2        4 (a second root)
        let s = scene(
            vec![node(vec![1, 2]), node(vec![3]), node(vec![]), node(vec![]), node(vec![])],
            vec![0, 4],
            vec![inst(1, 0, 2), inst(3, 2, 5), inst(4, 7, 1)],
        );
        let t = NodeTree::new(&s);
        assert_eq!(t.order, vec![0, 1, 3, 2, 4]);
        assert_eq!(t.depth, vec![0, 1, 1, 2, 0]);
        assert_eq!(t.parent, vec![None, Some(0), Some(0), Some(1), None]);
        assert_eq!(t.subtree(1), &[1, 3]);
        assert_eq!(t.subtree(0), &[0, 1, 3, 2]);
        assert_eq!(t.subtree_triangles, vec![7, 7, 0, 5, 1]);
        assert_eq!(t.triangles[3], 2..7);
        assert_eq!(t.ancestors(3).collect::<Vec<_>>(), vec![1, 0]);
        assert!(t.contains(0, 3) && !t.contains(2, 3) && t.contains(3, 3));
    }

    #[test]
    fn a_deep_chain_is_walked_without_recursion() {
        let n = 20_000;
        let nodes = (0..n).map(|i| node(if i + 1 < n { vec![i + 1] } else { vec![] })).collect();
        let t = NodeTree::new(&scene(nodes, vec![0], vec![inst(n as u32 - 1, 0, 3)]));
        assert_eq!(t.depth[n - 1], n - 1);
        assert_eq!(t.subtree_triangles[0], 3);
        assert_eq!(t.end[0], n);
        assert_eq!(t.ancestors(n - 1).count(), n - 1);
    }
}
