//! glTF scenes flattened to world-space triangles that remember where they came from.
//!
//! Numbering (SPEC §1): the scene shown (`scene`, else scene 0, else every root node) is
//! walked depth-first, nodes in the order listed, children in order; each node with a mesh
//! contributes its primitives in order, and each triangle primitive its triangles in order;
//! a node with `EXT_mesh_gpu_instancing` contributes its primitives once per instance, in
//! instance order.
//! Triangle `i` keeps its origin — node, mesh, primitive and index within the primitive.

pub mod accessor;
pub mod appearance;
pub mod budget;
pub mod builtin;
pub mod bvh;
mod load;
pub mod mask;
pub mod memory;
pub mod progress;

pub mod source;
pub mod tree;
mod world;

pub use bvh::Hit;
pub use load::draco;
pub use load::{
    AnimationEntry, Catalog, ImageEntry, LoadOptions, MaterialEntry, SamplerEntry, TextureEntry,
    extension_support, load, load_bytes, load_path, load_with, predict,
};
pub use mask::TriangleMask;
pub use progress::{Cancelled, Progress};
pub use tree::{CameraPose, NodeTree, camera_pose};
pub use world::{Timings, World, open};

use glam::{DMat4, DVec3};

use crate::geom::Triangle;

/// One instance of one mesh primitive: a contiguous run of world triangles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PrimitiveInstance {
    /// The node that instantiates the mesh.
    pub node: u32,
    /// The mesh.
    pub mesh: u32,
    /// The primitive within the mesh.
    pub primitive: u32,
    /// The GPU instance (`EXT_mesh_gpu_instancing`), when the node draws its mesh several times.
    pub instance: Option<u32>,
    /// The global index of its first triangle.
    pub first: u32,
    /// How many triangles it has.
    pub count: u32,
    /// The node's world transform has a negative determinant: the winding is flipped, so a
    /// counter-clockwise front face appears clockwise in world space.
    pub mirrored: bool,
}

/// Where a world triangle came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TriangleOrigin {
    /// Node index in the file.
    pub node: usize,
    /// Mesh index in the file.
    pub mesh: usize,
    /// Primitive index within the mesh.
    pub primitive: usize,
    /// The node's GPU instance (`EXT_mesh_gpu_instancing`), when it has them.
    pub instance: Option<usize>,
    /// Index of the triangle within the primitive (after strip/fan expansion).
    pub local: usize,
}

impl TriangleOrigin {
    /// `node/mesh/primitive/local`, or `node/instance/mesh/primitive/local` for a GPU
    /// instance: what `:tri` takes.
    pub fn path(&self) -> String {
        let TriangleOrigin { node, mesh, primitive, instance, local } = self;
        match instance {
            Some(k) => format!("{node}/{k}/{mesh}/{primitive}/{local}"),
            None => format!("{node}/{mesh}/{primitive}/{local}"),
        }
    }
}

/// Axis-aligned bounds in world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest coordinates.
    pub min: DVec3,
    /// Largest coordinates.
    pub max: DVec3,
}

impl Bounds {
    /// The centre.
    pub fn center(&self) -> DVec3 {
        (self.min + self.max) * 0.5
    }

    /// The diagonal's length.
    pub fn diagonal(&self) -> f64 {
        (self.max - self.min).length()
    }

    /// Grows to include `p`.
    pub fn include(&mut self, p: DVec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    /// The bounds of one point.
    pub fn point(p: DVec3) -> Bounds {
        Bounds { min: p, max: p }
    }

    /// The union of two bounds.
    pub fn union(&self, o: &Bounds) -> Bounds {
        Bounds { min: self.min.min(o.min), max: self.max.max(o.max) }
    }
}

/// A node of the file, as the scene panel and `inspect` show it.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeInfo {
    /// The node's name, if it has one.
    pub name: Option<String>,
    /// Its mesh.
    pub mesh: Option<usize>,
    /// Its camera.
    pub camera: Option<usize>,
    /// Its skin.
    pub skin: Option<usize>,
    /// Its children (as listed, minus links that were refused with a warning).
    pub children: Vec<usize>,
    /// Local transform (column-major, as glTF).
    pub local: DMat4,
    /// World transform: the parent chain's product.
    pub world: DMat4,
    /// The node is reached by the scene shown.
    pub in_scene: bool,
    /// World triangles this node itself contributes (not its children).
    pub triangles: usize,
    /// Its mesh's GPU instances (`EXT_mesh_gpu_instancing`), when it draws them.
    pub gpu_instances: Option<u64>,
}

/// A primitive of a mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct PrimitiveInfo {
    /// `TRIANGLES`, `TRIANGLE_STRIP`, `POINTS`, …
    pub mode: &'static str,
    /// Vertices (the POSITION accessor's count).
    pub vertices: usize,
    /// Indices, when indexed.
    pub indices: Option<usize>,
    /// The index component type, e.g. `u16`.
    pub index_type: Option<String>,
    /// Attributes as `(semantic, "VEC3 f32")`, in name order.
    pub attributes: Vec<(String, String)>,
    /// Morph targets.
    pub targets: usize,
    /// Triangles per instance (0 if skipped).
    pub triangles: usize,
    /// Why it contributes no triangles, if it does not.
    pub skipped: Option<String>,
    /// Triangles its accessors declare when its data is not decoded (Draco): what it would
    /// contribute per instance.
    pub declared: Option<usize>,
}

/// A mesh of the file.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshInfo {
    /// The mesh's name.
    pub name: Option<String>,
    /// Its primitives.
    pub primitives: Vec<PrimitiveInfo>,
    /// Default morph weights.
    pub weights: Vec<f64>,
}

/// A camera of the file.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraInfo {
    /// Its name.
    pub name: Option<String>,
    /// Projection parameters.
    pub projection: CameraProjection,
    /// Nodes (in the scene shown) that carry this camera.
    pub nodes: Vec<usize>,
}

/// glTF camera parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CameraProjection {
    /// Perspective.
    Perspective { yfov: f64, aspect: Option<f64>, znear: f64, zfar: Option<f64> },
    /// Orthographic.
    Orthographic { xmag: f64, ymag: f64, znear: f64, zfar: f64 },
}

/// A scene of the file.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneEntry {
    /// Its name.
    pub name: Option<String>,
    /// Its root nodes.
    pub roots: Vec<usize>,
}

/// The structure of the file, for `inspect` and the scene panel.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Document {
    /// All scenes.
    pub scenes: Vec<SceneEntry>,
    /// The scene shown; `None` when the file has no scenes and every root node is shown.
    pub scene: Option<usize>,
    /// The roots walked.
    pub roots: Vec<usize>,
    /// All nodes.
    pub nodes: Vec<NodeInfo>,
    /// All meshes.
    pub meshes: Vec<MeshInfo>,
    /// All cameras.
    pub cameras: Vec<CameraInfo>,
    /// `extensionsUsed`.
    pub extensions_used: Vec<String>,
    /// `extensionsRequired`.
    pub extensions_required: Vec<String>,
    /// `asset.generator`.
    pub generator: Option<String>,
    /// Skins in the file.
    pub skins: usize,
    /// Animations in the file (not played: the static pose is shown).
    pub animations: usize,
    /// Materials, textures, images, samplers and animations, as `inspect` lists them.
    pub catalog: Catalog,
}

/// World-space triangles with their origins, and the document they came from.
///
/// Invariants: every index in `triangles` is < `vertices.len()`; every vertex referenced is
/// finite; `primitives` are sorted by `first` and cover `0..triangles.len()` without gaps.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The name shown (the path as given, or `@assignment`).
    pub name: String,
    /// World-space vertices, f64.
    pub vertices: Vec<DVec3>,
    /// Triangles as vertex indices `(a, b, c)` in index order.
    pub triangles: Vec<[u32; 3]>,
    /// Runs of triangles by primitive instance.
    pub primitives: Vec<PrimitiveInstance>,
    /// The file's structure.
    pub document: Document,
    /// One line per thing skipped or approximated.
    pub warnings: Vec<String>,
    /// Bounds of the vertices that triangles reference; `None` when there are none.
    pub bounds: Option<Bounds>,
    /// The pose in use, e.g. "static pose (no animation)".
    pub pose: String,
    /// How it looks (empty unless loaded with [`LoadOptions::appearance`]).
    pub appearance: appearance::Appearance,
}

impl Scene {
    /// Number of world triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// True when there are no triangles.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// World triangle `i`. Panics if `i >= len()`.
    pub fn triangle(&self, i: usize) -> Triangle {
        let [a, b, c] = self.triangles[i];
        Triangle::new(self.vertices[a as usize], self.vertices[b as usize], self.vertices[c as usize])
    }

    /// The primitive instance triangle `i` belongs to. Panics if `i >= len()`.
    pub fn instance_of(&self, i: usize) -> &PrimitiveInstance {
        &self.primitives[self.instance_index(i)]
    }

    /// The index in `primitives` of the instance triangle `i` belongs to (what
    /// [`appearance::Appearance`] is indexed by). Panics if `i >= len()`.
    pub fn instance_index(&self, i: usize) -> usize {
        self.primitives.partition_point(|p| (p.first as usize) <= i) - 1
    }

    /// Where triangle `i` came from. Panics if `i >= len()`.
    pub fn origin(&self, i: usize) -> TriangleOrigin {
        let p = self.instance_of(i);
        TriangleOrigin {
            node: p.node as usize,
            mesh: p.mesh as usize,
            primitive: p.primitive as usize,
            instance: p.instance.map(|k| k as usize),
            local: i - p.first as usize,
        }
    }

    /// The global index of a triangle given by its origin, if it exists; an origin without an
    /// instance names a GPU-instanced node's instance 0.
    pub fn find(&self, origin: &TriangleOrigin) -> Option<usize> {
        self.primitives
            .iter()
            .find(|p| {
                p.node as usize == origin.node
                    && p.mesh as usize == origin.mesh
                    && p.primitive as usize == origin.primitive
                    && match origin.instance {
                        // Without an instance, a node's first (or only) one.
                        None => p.instance.is_none_or(|k| k == 0),
                        k => p.instance.map(|k| k as usize) == k,
                    }
            })
            .filter(|p| origin.local < p.count as usize)
            .map(|p| p.first as usize + origin.local)
    }

    /// The node's name made safe to show ([`safe`](crate::safe::safe)), or `nodes[i]`.
    pub fn node_label(&self, node: usize) -> String {
        match self.document.nodes.get(node).and_then(|n| n.name.as_deref()) {
            Some(name) if !name.is_empty() => crate::safe::safe(name).to_string(),
            _ => format!("nodes[{node}]"),
        }
    }

    /// The mesh's name made safe to show, or `meshes[i]`.
    pub fn mesh_label(&self, mesh: usize) -> String {
        match self.document.meshes.get(mesh).and_then(|m| m.name.as_deref()) {
            Some(name) if !name.is_empty() => crate::safe::safe(name).to_string(),
            _ => format!("meshes[{mesh}]"),
        }
    }
}
