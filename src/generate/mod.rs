//! Deterministic test scenes: triangle meshes generated from a few parameters and written
//! as glTF 2.0 files (`.glb`, `.gltf` with an embedded buffer, or `.gltf` + `.bin`).
//!
//! Everything here is reproducible bit for bit: the same [`GenKind`] always yields the same
//! [`GenScene`], and the same scene always serialises to the same bytes. Randomness comes
//! from a private SplitMix64 seeded by the kind's `seed`; geometry is computed in `f64` and
//! rounded to `f32` only when stored; nothing in the output depends on hash-map iteration
//! order, clocks or threads.
//!
//! Files are written atomically: into a temporary file next to the target, then renamed
//! over it, so a reader never sees a half-written scene.

mod encode;
mod shapes;

#[cfg(test)]
mod tests;

use std::fmt;
use std::path::{Path, PathBuf};

/// Hard limit on the number of triangles any [`GenKind`] may produce (checked before
/// anything is allocated).
pub const MAX_TRIANGLES: u64 = 50_000_000;

/// Hard limit on [`GenKind::Icosphere`]'s `subdivisions` (10 gives 20,971,520 triangles).
pub const MAX_SUBDIVISIONS: u32 = 10;

/// One triangle mesh in object space.
///
/// Invariants checked by [`write()`]: at least one vertex and one triangle,
/// `indices.len()` is a multiple of 3, every index is `< positions.len()`, and every
/// coordinate is finite.
#[derive(Debug, Clone, PartialEq)]
pub struct GenMesh {
    /// Mesh name, written as the glTF mesh's `name`.
    pub name: String,
    /// Vertex positions (object-space units, `f32` as stored in the file).
    pub positions: Vec<[f32; 3]>,
    /// Triangle list: three indices into `positions` per triangle, counter-clockwise
    /// seen from the side the triangle faces.
    pub indices: Vec<u32>,
}

/// A node's local transform (parent space from node space) as it will appear in the file.
///
/// Values are given in `f64` and rounded to `f32` when written, as glTF stores them.
#[derive(Debug, Clone, PartialEq)]
pub enum GenTransform {
    /// No transform property is written (the identity).
    Identity,
    /// `translation`, `rotation` and `scale` properties, applied as `T * R * S`.
    Trs {
        /// Translation in parent-space units.
        translation: [f64; 3],
        /// Rotation as a unit quaternion `[x, y, z, w]` (`w` is the scalar part).
        rotation: [f64; 4],
        /// Per-axis scale factors; a negative factor mirrors.
        scale: [f64; 3],
    },
    /// A `matrix` property: 4x4, column-major as in glTF; the last row must be `0 0 0 1`.
    Matrix([f64; 16]),
}

/// One node of the scene graph.
#[derive(Debug, Clone, PartialEq)]
pub struct GenNode {
    /// Node name, written as the glTF node's `name`.
    pub name: String,
    /// Index into [`GenScene::meshes`] of the mesh this node instances, if any.
    pub mesh: Option<usize>,
    /// Local transform of this node relative to its parent.
    pub transform: GenTransform,
    /// Indices into [`GenScene::nodes`] of this node's children (each node has at most
    /// one parent and the graph has no cycles).
    pub children: Vec<usize>,
}

/// A whole scene: meshes, a node forest over them, and the roots of the one glTF scene.
#[derive(Debug, Clone, PartialEq)]
pub struct GenScene {
    /// All meshes; each becomes one glTF mesh with one triangle primitive.
    pub meshes: Vec<GenMesh>,
    /// All nodes, referenced by index from `roots` and [`GenNode::children`].
    pub nodes: Vec<GenNode>,
    /// Indices into `nodes` of the root nodes of scene 0 (non-empty, no duplicates).
    pub roots: Vec<usize>,
}

/// What to generate. Sizes are validated by [`generate`]: see [`MAX_TRIANGLES`] and
/// [`MAX_SUBDIVISIONS`].
#[derive(Debug, Clone, PartialEq)]
pub enum GenKind {
    /// The assignment's triangle: mesh `assignment_triangle` with vertices
    /// a = (-2,-2,1), b = (2,-2,1), c = (0,2,1) as indices 0, 1, 2; one node `triangle`.
    Assignment,
    /// One triangle with the given vertices a, b, c (indices 0, 1, 2; mesh `typed_triangle`,
    /// node `triangle`), stored as f32 as glTF does: a short decimal like 0.1 becomes the f32
    /// nearest it (`:tri a b c` in the viewer keeps f64).
    Triangle {
        /// a, b, c.
        vertices: [[f64; 3]; 3],
    },
    /// Two triangles `[0,1,2]` and `[2,1,3]` over (0,0,0), (1,0,0), (0,1,0), (1,1,0),
    /// sharing the edge 1–2; one node.
    SharedEdge,
    /// Closed unit cube centred at the origin: 8 shared vertices at ±0.5, 12 triangles
    /// wound counter-clockwise seen from outside.
    Cube,
    /// Closed, watertight icosphere centred at the origin: `20 * 4^subdivisions`
    /// triangles, `10 * 4^subdivisions + 2` vertices, outward winding.
    Icosphere {
        /// Number of 1-to-4 subdivision steps of the icosahedron, at most [`MAX_SUBDIVISIONS`].
        subdivisions: u32,
        /// Sphere radius (scene units, finite and > 0); every vertex lies on it.
        radius: f64,
    },
    /// Height field: `cells x cells` grid on `[-extent/2, extent/2]^2` in x and y, with
    /// z a seeded smooth height; `2 * cells^2` triangles facing +z.
    Terrain {
        /// Grid cells per side (>= 1).
        cells: u32,
        /// Side length of the square in scene units (finite and > 0).
        extent: f64,
        /// PRNG seed; the same seed always gives the same heights.
        seed: u64,
    },
    /// `count` independent triangles (no shared vertices) inside the unit cube `[0,1]^3`.
    Soup {
        /// Number of triangles (>= 1).
        count: u32,
        /// Edge length scale: vertices are offset from the centre by up to `size/2` per
        /// axis (finite and >= 0).
        size: f64,
        /// PRNG seed; the same seed always gives the same triangles.
        seed: u64,
    },
    /// A four-level node hierarchy instancing an icosphere (subdivisions 1, radius 0.5)
    /// and the unit cube five times, mixing TRS and matrix nodes, with a grouping node
    /// without a mesh and a mirroring node (negative determinant).
    Nested,
}

/// File layout of a written scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Container {
    /// Binary glTF: one `.glb` file (header, JSON chunk, BIN chunk).
    Glb,
    /// One `.gltf` JSON file whose buffer is a base64 `data:` URI.
    GltfEmbedded,
    /// A `.gltf` JSON file plus a `.bin` buffer named after its stem (`foo.gltf` + `foo.bin`).
    GltfSeparate,
}

impl Container {
    /// Picks the container from the file extension (ASCII case-insensitive): `.glb` gives
    /// [`Container::Glb`], `.gltf` gives [`Container::GltfEmbedded`].
    ///
    /// # Errors
    /// [`GenError::UnsupportedPath`] for any other extension or none.
    pub fn from_path(path: &Path) -> Result<Container, GenError> {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        if ext.eq_ignore_ascii_case("glb") {
            Ok(Container::Glb)
        } else if ext.eq_ignore_ascii_case("gltf") {
            Ok(Container::GltfEmbedded)
        } else {
            Err(GenError::UnsupportedPath {
                path: path.to_path_buf(),
                reason: "the file name must end in .glb or .gltf",
            })
        }
    }
}

/// What [`write()`] put on disk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WriteSummary {
    /// Triangles stored, summed over meshes (a mesh instanced by several nodes counts once).
    pub triangles: usize,
    /// Vertices stored, summed over meshes.
    pub vertices: usize,
    /// Bytes written, summed over all files (`.gltf` and `.bin` for [`Container::GltfSeparate`]).
    pub bytes: u64,
}

/// Why generating or writing a scene failed.
#[derive(Debug)]
pub enum GenError {
    /// A size would exceed a hard limit; nothing was allocated for it.
    TooLarge {
        /// What was too large (e.g. "triangles").
        what: &'static str,
        /// The requested amount (saturated at `u64::MAX`).
        requested: u64,
        /// The largest amount allowed.
        limit: u64,
    },
    /// A parameter lies outside its domain (non-finite, non-positive, zero count, ...).
    InvalidParameter {
        /// The parameter's name.
        what: &'static str,
        /// The rule it breaks.
        reason: &'static str,
    },
    /// The scene handed to [`write()`] is malformed (bad index, cycle, empty mesh, ...).
    InvalidScene(String),
    /// The target path cannot be used (no file name, unsupported or clashing extension).
    UnsupportedPath {
        /// The offending path.
        path: PathBuf,
        /// Why it was refused.
        reason: &'static str,
    },
    /// Reading or writing a file failed.
    Io {
        /// The file being written (the target, not the temporary file).
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// Serialising the glTF JSON failed.
    Json(serde_json::Error),
    /// The target exists and [`write_new`] does not replace files.
    Exists {
        /// The file that is already there.
        path: PathBuf,
    },
}

impl fmt::Display for GenError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GenError::TooLarge { what, requested, limit } => {
                write!(f, "too many {what}: {requested} requested, at most {limit} allowed")
            }
            GenError::InvalidParameter { what, reason } => {
                write!(f, "invalid parameter `{what}`: {reason}")
            }
            GenError::InvalidScene(msg) => write!(f, "invalid scene: {msg}"),
            GenError::UnsupportedPath { path, reason } => {
                write!(f, "cannot write {}: {reason}", path.display())
            }
            GenError::Io { path, source } => write!(f, "writing {}: {source}", path.display()),
            GenError::Json(e) => write!(f, "serialising glTF JSON: {e}"),
            GenError::Exists { path } => {
                write!(f, "{} exists: not replaced (pass --force to replace it)", path.display())
            }
        }
    }
}

impl std::error::Error for GenError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            GenError::Io { source, .. } => Some(source),
            GenError::Json(e) => Some(e),
            _ => None,
        }
    }
}

/// Builds the scene described by `kind` (deterministic: equal kinds give equal scenes).
///
/// # Errors
/// [`GenError::TooLarge`] beyond [`MAX_TRIANGLES`] or [`MAX_SUBDIVISIONS`], and
/// [`GenError::InvalidParameter`] for a parameter outside its documented domain; both are
/// reported before anything is allocated.
pub fn generate(kind: &GenKind) -> Result<GenScene, GenError> {
    Ok(match *kind {
        GenKind::Assignment => shapes::single_node(shapes::assignment(), "triangle"),
        GenKind::Triangle { vertices } => shapes::single_node(shapes::triangle(vertices)?, "triangle"),
        GenKind::SharedEdge => shapes::single_node(shapes::shared_edge(), "shared_edge"),
        GenKind::Cube => shapes::single_node(shapes::cube(), "cube"),
        GenKind::Icosphere { subdivisions, radius } => {
            shapes::single_node(shapes::icosphere(subdivisions, radius)?, "icosphere")
        }
        GenKind::Terrain { cells, extent, seed } => {
            shapes::single_node(shapes::terrain(cells, extent, seed)?, "terrain")
        }
        GenKind::Soup { count, size, seed } => shapes::single_node(shapes::soup(count, size, seed)?, "soup"),
        GenKind::Nested => shapes::nested()?,
    })
}

/// Writes `scene` to `path` in the given container, atomically (temporary file in the
/// same directory, then rename; for [`Container::GltfSeparate`] the `.bin` is renamed into
/// place before the `.gltf`). The same scene and file name always give the same bytes.
///
/// # Errors
/// [`GenError::InvalidScene`] if the scene breaks an invariant (checked before any file
/// is touched), [`GenError::UnsupportedPath`] for a path without a usable file name,
/// [`GenError::TooLarge`] for a GLB over 4 GiB, and [`GenError::Io`] if writing fails
/// (the target is then left as it was, except that for [`Container::GltfSeparate`] the
/// `.bin` may already have been replaced).
pub fn write(scene: &GenScene, path: &Path, container: Container) -> Result<WriteSummary, GenError> {
    encode::write(scene, path, container, true)
}

/// Like [`write()`], but never replaces a file: [`GenError::Exists`] when the target (or, for
/// [`Container::GltfSeparate`], its `.bin`) exists. The final link into place fails if the
/// name was taken meanwhile, so an existing file is never touched.
pub fn write_new(scene: &GenScene, path: &Path, container: Container) -> Result<WriteSummary, GenError> {
    encode::write(scene, path, container, false)
}

/// The scenes kept in the project's `scenes/` folder: file name relative to `scenes/`,
/// what it contains, and its container. Regenerating them must reproduce the files
/// byte for byte (`nested.gltf` also has `nested.bin` beside it).
pub fn project_scenes() -> Vec<(&'static str, GenKind, Container)> {
    vec![
        ("assignment.gltf", GenKind::Assignment, Container::GltfEmbedded),
        ("shared_edge.gltf", GenKind::SharedEdge, Container::GltfEmbedded),
        ("cube.glb", GenKind::Cube, Container::Glb),
        ("icosphere.glb", GenKind::Icosphere { subdivisions: 2, radius: 1.0 }, Container::Glb),
        ("nested.gltf", GenKind::Nested, Container::GltfSeparate),
    ]
}
