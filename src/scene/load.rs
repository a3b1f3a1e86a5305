//! glTF → world triangles.
//!
//! The file is parsed without the gltf crate's validation (it rejects KHR_mesh_quantization
//! files and would index out of range on hostile input); every index and size is checked here
//! instead, and errors name the element (`meshes[2].primitives[0].indices: …`).
//!
//! Phases: parse → node hierarchy (world matrices, cycles) → plan the primitive instances of
//! the scene shown → load only the buffers they need → resolve views (decoding meshopt) →
//! read positions and indices straight into the world arrays.

use std::collections::HashMap;
use std::path::Path;

use glam::{DMat4, DQuat, DVec3};
use gltf::json::mesh::{Mode, Semantic};
use gltf::json::validation::Checked;
use gltf::json::{self, Root};
use rayon::prelude::*;

use super::Progress;
use super::accessor::{self, Views};
use super::budget::{self, Work};
use super::source::{self, Asset, BufferData, Origin, UriPolicy};
use super::{
    Bounds, CameraInfo, CameraProjection, Document, MeshInfo, NodeInfo, PrimitiveInfo, PrimitiveInstance,
    Scene, SceneEntry,
};
use crate::error::{Error, Result};
use crate::safe::kept;

/// How to load.
#[derive(Debug, Clone, Copy, Default)]
pub struct LoadOptions {
    /// Allow buffer URIs outside the asset's folder (absolute paths, `..`, symlinks out).
    pub allow_outside_uris: bool,
    /// Show this scene instead of the file's default.
    pub scene: Option<usize>,
    /// Describe rather than cast (`inspect`): a primitive trisect cannot decode (Draco with
    /// no fallback) is skipped with a warning instead of refusing the file.
    pub describe: bool,
    /// `--max-triangles`: the most world triangles, and (given at all) the bounds derived
    /// from the file's size lifted ([`budget`]).
    pub max_triangles: Option<u64>,
}

/// Loads a scene by name: a built-in (`@assignment`) or a path.
pub fn load(name: &str, opts: &LoadOptions) -> Result<Scene> {
    load_with(name, opts, &Progress::new())
}

/// [`load`], reporting to `progress` and stopping with `Error::Cancelled` once it is
/// cancelled.
pub fn load_with(name: &str, opts: &LoadOptions, progress: &Progress) -> Result<Scene> {
    if let Some(builtin) = super::builtin::lookup(name) {
        let origin = Origin { name: name.to_string(), dir: None };
        return load_bytes_with(origin, builtin.to_vec(), opts, progress);
    }
    if name.starts_with('@') {
        return Err(Error::load(
            name,
            format!("no built-in scene of that name (built-ins: {})", super::builtin::NAMES.join(", ")),
        ));
    }
    load_path_with(Path::new(name), opts, progress)
}

/// Loads a `.gltf` or `.glb` file.
pub fn load_path(path: &Path, opts: &LoadOptions) -> Result<Scene> {
    load_path_with(path, opts, &Progress::new())
}

fn load_path_with(path: &Path, opts: &LoadOptions, progress: &Progress) -> Result<Scene> {
    let shown = path.display().to_string();
    let meta = std::fs::metadata(path).map_err(|e| Error::load(&shown, format!("cannot open: {e}")))?;
    if meta.is_dir() {
        return Err(Error::load(&shown, "is a folder, not a .gltf or .glb file"));
    }
    if !meta.is_file() {
        // A FIFO would block the load, a device (/dev/zero) never end it.
        return Err(Error::load(&shown, "is not a regular file (a device, FIFO or socket): refused"));
    }
    progress.phase("reading the file");
    let bytes = crate::fsx::read_whole(path).map_err(|e| Error::load(&shown, format!("cannot read: {e}")))?;
    let dir = path
        .parent()
        .map(|p| if p.as_os_str().is_empty() { Path::new(".") } else { p })
        .map(Path::to_path_buf);
    load_bytes_with(Origin { name: shown, dir }, bytes, opts, progress)
}

/// Loads from bytes already in memory.
pub fn load_bytes(origin: Origin, bytes: Vec<u8>, opts: &LoadOptions) -> Result<Scene> {
    load_bytes_with(origin, bytes, opts, &Progress::new())
}

fn load_bytes_with(origin: Origin, bytes: Vec<u8>, opts: &LoadOptions, progress: &Progress) -> Result<Scene> {
    let name = origin.name.clone();
    progress.check().map_err(|_| Error::Cancelled)?;
    let asset = Asset::from_bytes(origin, bytes).map_err(|m| Error::load(&name, m))?;
    build(&asset, opts, progress)
        .map_err(|m| if m == CANCELLED { Error::Cancelled } else { Error::load(&name, m) })
}

/// What a cancelled check turns into inside the loader, whose errors are messages (mapped to
/// `Error::Cancelled` at its edge). It cannot be a message about a file: it starts with NUL.
const CANCELLED: &str = "\u{0}cancelled";

/// [`Progress::check`] as the loader's error.
fn go_on(progress: &Progress) -> std::result::Result<(), String> {
    progress.check().map_err(|_| CANCELLED.to_string())
}

/// Extensions that do not change geometry: safe to ignore even when required.
fn ignorable_extension(name: &str) -> bool {
    name.starts_with("KHR_materials_")
        || name.starts_with("KHR_texture_")
        || name.starts_with("EXT_texture_")
        || name.starts_with("MSFT_texture_")
        || matches!(
            name,
            "KHR_lights_punctual" | "KHR_xmp_json_ld" | "KHR_animation_pointer" | "EXT_lights_image_based"
        )
}

/// Extensions trisect reads.
fn supported_extension(name: &str) -> bool {
    matches!(name, "KHR_mesh_quantization" | "EXT_meshopt_compression" | "KHR_meshopt_compression")
}

const DRACO: &str = "KHR_draco_mesh_compression";
const INSTANCING: &str = "EXT_mesh_gpu_instancing";

/// The most elements that accessors without a bufferView may expand to over all their
/// instances (beyond what they hold once each).
const DATALESS_SCENE_MAX: u64 = 1 << 20;

/// Refuse to build more world triangles than u32 ids can name.
const MAX_TRIANGLES: u64 = u32::MAX as u64 - 1;

fn parse_root(asset: &Asset) -> std::result::Result<Root, String> {
    let text = asset.json_bytes();
    let text = text.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(text); // a UTF-8 BOM is tolerated
    if std::str::from_utf8(text).is_err() {
        return Err("the glTF JSON is not valid UTF-8".into());
    }
    Root::from_slice(text).map_err(|e| format!("invalid glTF JSON: {e}"))
}

/// How one primitive of a mesh is read: the same for every node that instantiates the mesh.
#[derive(Debug, Clone, Copy)]
struct PrimPlan {
    primitive: usize,
    mode: Mode,
    /// The POSITION accessor.
    pos: usize,
    /// It has JOINTS_0 (skinned when its node has a skin).
    joints: bool,
    /// Morph targets.
    targets: usize,
}

/// One node's use of a mesh.
struct Instance {
    node: usize,
    mesh: usize,
    skin: Option<usize>,
    /// The node's (else the mesh's) morph weights.
    weights: Option<Vec<f64>>,
}

/// One primitive of one instance, as the readers take it.
struct Plan<'a> {
    node: usize,
    mesh: usize,
    primitive: usize,
    world: DMat4,
    mode: Mode,
    /// The skin, when the node has one and the primitive has joints.
    skin: Option<usize>,
    /// Morph weights, when any of the primitive's targets has a non-zero one.
    weights: Option<&'a [f64]>,
}

impl Instance {
    fn plan<'a>(&'a self, p: &PrimPlan, nodes: &[NodeInfo]) -> Plan<'a> {
        Plan {
            node: self.node,
            mesh: self.mesh,
            primitive: p.primitive,
            world: nodes[self.node].world,
            mode: p.mode,
            skin: self.skin.filter(|_| p.joints),
            weights: self.active_weights(p).map(|_| self.weights.as_deref().unwrap_or_default()),
        }
    }

    /// How many of `p`'s targets have a non-zero weight here (`None` when none).
    fn active_weights(&self, p: &PrimPlan) -> Option<usize> {
        let w = self.weights.as_deref()?;
        let active = w.iter().take(p.targets).filter(|v| **v != 0.0).count();
        (active > 0).then_some(active)
    }
}

/// Warnings, each said once, and at most [`WARNINGS_MAX`] of them (then how many more).
#[derive(Default)]
struct Warnings {
    list: Vec<String>,
    seen: std::collections::HashSet<String>,
    more: usize,
}

/// The most distinct warnings kept; the rest are counted.
const WARNINGS_MAX: usize = 200;

impl Warnings {
    fn once(&mut self, w: String) {
        if self.seen.contains(&w) {
            return;
        }
        if self.list.len() >= WARNINGS_MAX {
            self.more += 1;
            return;
        }
        self.seen.insert(w.clone());
        self.list.push(w);
    }

    fn into_list(mut self) -> Vec<String> {
        if self.more > 0 {
            self.list.push(format!("… and {} more warnings", self.more));
        }
        self.list
    }
}

fn build(asset: &Asset, opts: &LoadOptions, progress: &Progress) -> std::result::Result<Scene, String> {
    progress.phase("reading the glTF JSON");
    let mut root = parse_root(asset)?;
    go_on(progress)?;
    let version = root.asset.version.trim();
    if !version.starts_with("2.") && version != "2" {
        return Err(format!("asset.version is '{version}': trisect reads glTF 2.0 files"));
    }
    let mut warnings = Warnings::default();

    for ext in &root.extensions_required {
        if ext == DRACO {
            continue; // reported per primitive below, naming the primitive
        }
        if ext == INSTANCING {
            return Err(format!("extensionsRequired lists {INSTANCING}, which trisect does not expand yet"));
        }
        if !supported_extension(ext) && !ignorable_extension(ext) {
            return Err(format!("extensionsRequired lists {ext}, which trisect does not support"));
        }
    }

    let locals = local_matrices(&root)?;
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
    let (children, parent) = hierarchy(&root, &mut warnings)?;
    let worlds = world_matrices(&root, &locals, &children, &parent)?;

    // The scene to show.
    let scene_index = match opts.scene {
        Some(s) if s >= root.scenes.len() => {
            return Err(format!("scene {s} does not exist (the file has {} scenes)", root.scenes.len()));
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
    let roots: Vec<usize> = match scene_index {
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
        None => (0..root.nodes.len()).filter(|n| parent[*n].is_none()).collect(),
    };

    // Walk the scene depth-first, pre-order, children in order.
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
        stack.extend(children[n].iter().rev());
    }

    let mut meshes_info = mesh_infos(&root);
    // The instances: one per node of the walk that has a mesh.
    let mut instances = Vec::new();
    let mut instanced = vec![0u64; root.meshes.len()];
    let mut ignores_instancing = false;
    for &n in &order {
        let node = &root.nodes[n];
        let Some(mesh_index) = node.mesh.map(|m| m.value()) else { continue };
        let mesh = root
            .meshes
            .get(mesh_index)
            .ok_or_else(|| format!("nodes[{n}].mesh: mesh {mesh_index} does not exist"))?;
        if node.extensions.as_ref().is_some_and(|e| e.others.contains_key(INSTANCING)) {
            ignores_instancing = true;
        }
        let skin = match node.skin.map(|s| s.value()) {
            Some(s) if s >= root.skins.len() => {
                return Err(format!("nodes[{n}].skin: skin {s} does not exist"));
            }
            other => other,
        };
        instanced[mesh_index] += 1;
        instances.push(Instance { node: n, mesh: mesh_index, skin, weights: morph_weights(node, mesh) });
    }
    // The nodes as the scene keeps them, their matrices moved in (not copied), and the
    // file's own node records freed: a file of a million small nodes holds each once.
    let mut nodes: Vec<NodeInfo> = std::mem::take(&mut root.nodes)
        .into_iter()
        .zip(locals.into_iter().zip(worlds))
        .zip(children)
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
        })
        .collect();
    // How each instanced mesh's primitives are read: decided once per mesh.
    let mut prim_plans: Vec<Vec<PrimPlan>> = vec![Vec::new(); root.meshes.len()];
    for (mesh_index, mesh) in root.meshes.iter().enumerate() {
        if instanced[mesh_index] == 0 {
            continue;
        }
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let here = format!("meshes[{mesh_index}].primitives[{p}]");
            let info = &mut meshes_info[mesh_index].primitives[p];
            let mode = match prim.mode {
                Checked::Valid(m) => m,
                Checked::Invalid => return Err(format!("{here}.mode is not a valid primitive mode")),
            };
            if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
                let why = format!("mode {} skipped (trisect casts against triangles only)", info.mode);
                warnings.once(format!("{here}: {why}"));
                info.skipped = Some(why);
                continue;
            }
            let Some(pos) = position_accessor(prim) else {
                let why = "no POSITION attribute: skipped".to_string();
                warnings.once(format!("{here}: {why}"));
                info.skipped = Some(why);
                continue;
            };
            if prim.extensions.as_ref().is_some_and(|e| e.others.contains_key(DRACO)) {
                let has_fallback = root.accessors.get(pos).is_some_and(|a| a.buffer_view.is_some());
                if !has_fallback || root.extensions_required.iter().any(|e| e == DRACO) {
                    let why = format!(
                        "{DRACO} is not supported (decompress the file first, e.g. `gltf-transform copy in.gltf out.glb`)"
                    );
                    if !opts.describe {
                        return Err(format!("{here}: {why}"));
                    }
                    warnings.once(format!("{here}: {why}: skipped"));
                    info.skipped = Some(format!("{DRACO}: not decoded"));
                    continue;
                }
                warnings.once(format!("{here}: {DRACO} ignored; reading the uncompressed fallback"));
            }
            if let Some(w) = position_type_warning(&root, pos) {
                warnings.once(format!("{here}.attributes.POSITION: {w}"));
            }
            prim_plans[mesh_index].push(PrimPlan {
                primitive: p,
                mode,
                pos,
                joints: has_attribute(prim, |s| matches!(s, Semantic::Joints(0))),
                targets: prim.targets.as_ref().map(|t| t.len()).unwrap_or(0),
            });
        }
    }
    if ignores_instancing {
        warnings.once(format!("{INSTANCING} is not expanded: each instanced mesh appears once, at its node"));
    }

    // Count before allocating: what the plans imply, from the JSON alone.
    let (work, biggest) = estimate_work(&root, &instances, &prim_plans, &instanced);
    if work.triangles > MAX_TRIANGLES {
        return Err(format!(
            "the scene expands to {} world triangles, more than trisect can index ({MAX_TRIANGLES})",
            work.triangles
        ));
    }
    if work.vertices > u32::MAX as u64 {
        return Err(format!(
            "the scene expands to {} world vertices, more than trisect can index ({})",
            work.vertices,
            u32::MAX
        ));
    }
    let limits = budget::Limits::new(opts.max_triangles);
    // The ceiling needs no data: checked before any buffer is read, and before anything
    // loops over primitive instances (which it bounds).
    budget::check_ceiling(&work, limits, &biggest)?;
    check_dataless(&root, &instances, &prim_plans)?;
    let work = Work { morph: morph_work(&root, &instances, &prim_plans), ..work };
    let uses_skin = instances.iter().any(|i| i.skin.is_some() && prim_plans[i.mesh].iter().any(|p| p.joints));
    let uses_morph =
        instances.iter().any(|i| prim_plans[i.mesh].iter().any(|p| i.active_weights(p).is_some()));

    // Load what the plans need, and only that.
    go_on(progress)?;
    progress.phase("reading the buffers");
    let needed_accessors = needed_accessors(&root, &instances, &prim_plans);
    let (needed_views, needed_buffers) = needed_views_and_buffers(&root, &needed_accessors)?;
    let policy = UriPolicy { allow_outside: opts.allow_outside_uris };
    let mut buffers: Vec<Option<BufferData>> = Vec::with_capacity(root.buffers.len());
    for (i, b) in root.buffers.iter().enumerate() {
        if needed_buffers[i] {
            buffers.push(Some(source::load_buffer(asset, i, b.uri.as_deref(), b.byte_length.0, policy)?));
        } else {
            buffers.push(None);
        }
    }
    // The file's data: the file and the buffers it reads (a GLB's BIN chunk is in the file).
    let data = asset.bytes.len() as u64
        + buffers
            .iter()
            .flatten()
            .map(|b| match b {
                BufferData::Owned(v) => v.len() as u64,
                _ => 0,
            })
            .sum::<u64>();
    let work = Work { decoded: decoded_views(&root, &needed_views), ..work };
    budget::check(&work, data, limits, &biggest, budget::available_memory())?;
    go_on(progress)?;
    let views = Views::resolve(&root, &buffers, &needed_views)?;
    go_on(progress)?;

    // The exact counts: every count used here has been checked against its data. Every
    // instance gets its own world vertices, so they are counted per instance too.
    let mut counts: HashMap<(usize, usize), (usize, usize)> = HashMap::new();
    for (mesh, plans) in prim_plans.iter().enumerate() {
        if instanced[mesh] == 0 {
            continue;
        }
        for p in plans {
            counts.insert((mesh, p.primitive), triangle_count(&root, &views, mesh, p)?);
        }
    }
    let (mut planned, mut planned_vertices, mut planned_instances) = (0u64, 0u64, 0usize);
    for inst in &instances {
        for p in &prim_plans[inst.mesh] {
            let (v, n) = counts[&(inst.mesh, p.primitive)];
            planned += n as u64;
            planned_vertices += v as u64;
            planned_instances += 1;
        }
    }
    debug_assert!(
        planned <= work.triangles && planned_vertices <= work.vertices,
        "the estimate bounds the load"
    );

    let mut vertices: Vec<DVec3> = Vec::new();
    vertices
        .try_reserve_exact(planned_vertices as usize)
        .map_err(|_| format!("cannot allocate {planned_vertices} world vertices"))?;
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    triangles
        .try_reserve_exact(planned as usize)
        .map_err(|_| format!("cannot allocate {planned} world triangles"))?;
    let mut primitives = Vec::with_capacity(planned_instances);
    let mut node_tris = vec![0usize; nodes.len()];
    let mut scratch = Vec::new();
    let mut warned_leftover = std::collections::HashSet::new();
    progress.phase("reading the geometry");
    for inst in &instances {
        go_on(progress)?;
        progress.fraction(triangles.len() as f64 / planned.max(1) as f64);
        for pp in &prim_plans[inst.mesh] {
            let plan = inst.plan(pp, &nodes);
            let here = format!("meshes[{}].primitives[{}]", plan.mesh, plan.primitive);
            let prim = &root.meshes[plan.mesh].primitives[plan.primitive];
            let base = vertices.len();
            let vcount = read_world_positions(&root, &views, &plan, pp.pos, &nodes, &mut vertices)
                .map_err(|e| format!("{here}: {e}"))?;
            if base + vcount > u32::MAX as usize {
                return Err("the scene has more than 4 billion world vertices".into());
            }
            let first = triangles.len();
            scratch.clear();
            let mut direct = None;
            let index_type = match prim.indices.map(|i| i.value()) {
                Some(ix) if plan.mode == Mode::Triangles => {
                    let (l, leftover) = accessor::read_triangles(
                        &root,
                        &views,
                        ix,
                        &format!("{here}.indices"),
                        vcount,
                        base as u32,
                        &mut triangles,
                    )?;
                    direct = Some(leftover);
                    Some(l.type_name())
                }
                Some(ix) => {
                    let l = accessor::read_indices(
                        &root,
                        &views,
                        ix,
                        &format!("{here}.indices"),
                        vcount,
                        &mut scratch,
                    )?;
                    Some(l.type_name())
                }
                None => None,
            };
            let leftover = match direct {
                Some(leftover) => leftover,
                None => expand(
                    plan.mode,
                    if index_type.is_some() { Some(&scratch) } else { None },
                    vcount,
                    base as u32,
                    &mut triangles,
                ),
            };
            if leftover > 0 && warned_leftover.insert((plan.mesh, plan.primitive)) {
                warnings.once(format!(
                    "{here}: the last {leftover} indices do not form a triangle and are ignored"
                ));
            }
            let count = triangles.len() - first;
            node_tris[plan.node] += count;
            if count > 0 {
                let det = plan.world.determinant();
                primitives.push(PrimitiveInstance {
                    node: plan.node as u32,
                    mesh: plan.mesh as u32,
                    primitive: plan.primitive as u32,
                    first: first as u32,
                    count: count as u32,
                    mirrored: det < 0.0 && plan.skin.is_none(),
                });
            }
            let info = &mut meshes_info[plan.mesh].primitives[plan.primitive];
            info.triangles = count;
            info.index_type = index_type;
        }
    }

    let bounds = bounds_of(&vertices, &triangles);
    if triangles.is_empty() {
        warnings.once(if order.is_empty() {
            "the scene is empty: it has no nodes".to_string()
        } else {
            "the scene has no triangles".to_string()
        });
    }

    for (n, t) in nodes.iter_mut().zip(&node_tris) {
        n.triangles = *t;
    }
    let cameras = camera_infos(&root, &nodes, &order)?;
    let pose = match (uses_skin, uses_morph, root.animations.is_empty()) {
        (false, false, true) => "static".to_string(),
        (skin, morph, _) => {
            let mut parts = vec!["static pose: animations not played".to_string()];
            if skin {
                parts.push("skins at their joints' rest transforms".into());
            }
            if morph {
                parts.push("morph targets at default weights".into());
            }
            parts.join("; ")
        }
    };
    let document = Document {
        scenes: root
            .scenes
            .iter()
            .map(|s| SceneEntry {
                name: kept_name(&s.name),
                roots: s.nodes.iter().map(|n| n.value()).collect(),
            })
            .collect(),
        scene: scene_index,
        roots,
        nodes,
        meshes: meshes_info,
        cameras,
        extensions_used: root.extensions_used.iter().cloned().map(kept).collect(),
        extensions_required: root.extensions_required.iter().cloned().map(kept).collect(),
        generator: kept_name(&root.asset.generator),
        skins: root.skins.len(),
        animations: root.animations.len(),
    };
    Ok(Scene {
        name: asset.origin.name.clone(),
        vertices,
        triangles,
        primitives,
        document,
        warnings: warnings.into_list(),
        bounds,
        pose,
    })
}

/// A name from the file as kept: a very long one is cut once, here (see [`kept`]).
fn kept_name(n: &Option<String>) -> Option<String> {
    n.clone().map(kept)
}

/// A POSITION accessor of a type glTF does not allow: integers without KHR_mesh_quantization
/// declared, or 32-bit integers at all. Such files are read as the numbers say, with a
/// warning, since other viewers may refuse or misread them.
fn position_type_warning(root: &Root, pos: usize) -> Option<String> {
    use json::accessor::ComponentType as C;
    let acc = root.accessors.get(pos)?;
    let Checked::Valid(t) = &acc.component_type else { return None };
    let quantized = root.extensions_used.iter().any(|e| e == "KHR_mesh_quantization");
    match t.0 {
        C::F32 => None,
        C::U32 => Some("32-bit integer positions are not allowed by glTF (read as given)".into()),
        _ if !quantized => {
            Some("integer positions without KHR_mesh_quantization in extensionsUsed (read as given)".into())
        }
        _ => None,
    }
}

fn position_accessor(prim: &json::mesh::Primitive) -> Option<usize> {
    prim.attributes.iter().find_map(|(k, v)| match k {
        Checked::Valid(Semantic::Positions) => Some(v.value()),
        _ => None,
    })
}

fn attribute(prim: &json::mesh::Primitive, f: impl Fn(&Semantic) -> bool) -> Option<usize> {
    prim.attributes.iter().find_map(|(k, v)| match k {
        Checked::Valid(s) if f(s) => Some(v.value()),
        _ => None,
    })
}

fn has_attribute(prim: &json::mesh::Primitive, f: impl Fn(&Semantic) -> bool) -> bool {
    attribute(prim, f).is_some()
}

fn semantic_name(s: &Checked<Semantic>) -> String {
    match s {
        Checked::Valid(Semantic::Positions) => "POSITION".into(),
        Checked::Valid(Semantic::Normals) => "NORMAL".into(),
        Checked::Valid(Semantic::Tangents) => "TANGENT".into(),
        Checked::Valid(Semantic::Colors(i)) => format!("COLOR_{i}"),
        Checked::Valid(Semantic::TexCoords(i)) => format!("TEXCOORD_{i}"),
        Checked::Valid(Semantic::Joints(i)) => format!("JOINTS_{i}"),
        Checked::Valid(Semantic::Weights(i)) => format!("WEIGHTS_{i}"),
        Checked::Valid(Semantic::Extras(s)) => kept(format!("_{s}")),
        Checked::Invalid => "(unknown)".into(),
    }
}

fn mode_name(m: &Checked<Mode>) -> &'static str {
    match m {
        Checked::Valid(Mode::Points) => "POINTS",
        Checked::Valid(Mode::Lines) => "LINES",
        Checked::Valid(Mode::LineLoop) => "LINE_LOOP",
        Checked::Valid(Mode::LineStrip) => "LINE_STRIP",
        Checked::Valid(Mode::Triangles) => "TRIANGLES",
        Checked::Valid(Mode::TriangleStrip) => "TRIANGLE_STRIP",
        Checked::Valid(Mode::TriangleFan) => "TRIANGLE_FAN",
        Checked::Invalid => "INVALID",
    }
}

fn type_label(root: &Root, index: usize) -> String {
    let Some(acc) = root.accessors.get(index) else { return format!("accessors[{index}] (missing)") };
    let ty = match acc.type_ {
        Checked::Valid(t) => format!("{t:?}").to_uppercase(),
        Checked::Invalid => "INVALID".into(),
    };
    let comp = match accessor::layout(root, index) {
        Ok(l) => l.type_name(),
        Err(_) => "invalid".into(),
    };
    format!("{ty} {comp}")
}

fn mesh_infos(root: &Root) -> Vec<MeshInfo> {
    root.meshes
        .iter()
        .map(|m| MeshInfo {
            name: kept_name(&m.name),
            weights: m.weights.as_ref().map(|w| w.iter().map(|v| *v as f64).collect()).unwrap_or_default(),
            primitives: m
                .primitives
                .iter()
                .map(|p| {
                    let pos = position_accessor(p);
                    let mut attributes: Vec<(String, String)> = p
                        .attributes
                        .iter()
                        .map(|(k, v)| (semantic_name(k), type_label(root, v.value())))
                        .collect();
                    attributes.sort();
                    let vertices =
                        pos.and_then(|i| root.accessors.get(i)).map(|a| a.count.0 as usize).unwrap_or(0);
                    let indices =
                        p.indices.and_then(|i| root.accessors.get(i.value())).map(|a| a.count.0 as usize);
                    // What the mode makes of the counts; replaced by the real count for the
                    // primitives of the scene shown (a mesh outside it keeps this).
                    let n = indices.unwrap_or(vertices);
                    let triangles = match p.mode {
                        Checked::Valid(Mode::Triangles) => n / 3,
                        Checked::Valid(Mode::TriangleStrip | Mode::TriangleFan) => n.saturating_sub(2),
                        _ => 0,
                    };
                    PrimitiveInfo {
                        mode: mode_name(&p.mode),
                        vertices,
                        indices,
                        index_type: p
                            .indices
                            .and_then(|i| accessor::layout(root, i.value()).ok())
                            .map(|l| l.type_name()),
                        attributes,
                        targets: p.targets.as_ref().map(|t| t.len()).unwrap_or(0),
                        triangles,
                        skipped: None,
                    }
                })
                .collect(),
        })
        .collect()
}

fn morph_weights(node: &json::Node, mesh: &json::Mesh) -> Option<Vec<f64>> {
    node.weights.as_ref().or(mesh.weights.as_ref()).map(|w| w.iter().map(|v| *v as f64).collect())
}

/// Local matrices of all nodes, in f64, refusing non-finite values.
fn local_matrices(root: &Root) -> std::result::Result<Vec<DMat4>, String> {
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
fn hierarchy(
    root: &Root,
    warnings: &mut Warnings,
) -> std::result::Result<(Vec<Vec<usize>>, Vec<Option<usize>>), String> {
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
) -> std::result::Result<Vec<DMat4>, String> {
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

fn needed_accessors(root: &Root, instances: &[Instance], prim_plans: &[Vec<PrimPlan>]) -> Vec<usize> {
    let mut out = Vec::new();
    for (mesh, plans) in prim_plans.iter().enumerate() {
        for p in plans {
            let prim = &root.meshes[mesh].primitives[p.primitive];
            out.push(p.pos);
            out.extend(prim.indices.map(|i| i.value()));
            if p.joints {
                for set in 0..4 {
                    out.extend(attribute(prim, |x| *x == Semantic::Joints(set)));
                    out.extend(attribute(prim, |x| *x == Semantic::Weights(set)));
                }
            }
        }
    }
    // Per instance: morph targets with a weight, and skins' inverse bind matrices.
    let mut targets_of = vec![false; root.meshes.len()];
    let mut skins = vec![false; root.skins.len()];
    for inst in instances {
        let plans = &prim_plans[inst.mesh];
        if !targets_of[inst.mesh] && plans.iter().any(|p| inst.active_weights(p).is_some()) {
            targets_of[inst.mesh] = true;
            for p in plans {
                let prim = &root.meshes[inst.mesh].primitives[p.primitive];
                for t in prim.targets.iter().flatten() {
                    out.extend(t.positions.map(|p| p.value()));
                }
            }
        }
        if let Some(s) = inst.skin
            && plans.iter().any(|p| p.joints)
        {
            skins[s] = true;
        }
    }
    for (s, used) in skins.iter().enumerate() {
        if *used {
            out.extend(root.skins[s].inverse_bind_matrices.map(|a| a.value()));
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// Accessors without a bufferView (zeros, backed by no bytes) used by the scene: each no
/// larger than [`budget::dataless_cap`], and all of them, over every instance, no more than
/// they hold once each or [`DATALESS_SCENE_MAX`]: instancing must not multiply them.
fn check_dataless(
    root: &Root,
    instances: &[Instance],
    prim_plans: &[Vec<PrimPlan>],
) -> std::result::Result<(), String> {
    let (mut dataless, mut distinct) = (0u64, HashMap::new());
    for inst in instances {
        for p in &prim_plans[inst.mesh] {
            let prim = &root.meshes[inst.mesh].primitives[p.primitive];
            let roles = [(Some(p.pos), "attributes.POSITION"), (prim.indices.map(|i| i.value()), "indices")];
            for (a, role) in roles {
                let Some(acc) = a.and_then(|a| root.accessors.get(a)) else { continue };
                if acc.buffer_view.is_some() {
                    continue;
                }
                let a = a.expect("present");
                if !budget::sparse_consistent(root, acc) {
                    continue; // its sparse views are too short: the load says so, exactly
                }
                if acc.count.0 > budget::dataless_cap(root, acc) {
                    return Err(format!(
                        "meshes[{}].primitives[{}].{role}: accessors[{a}]: count {} without a bufferView is implausible: refused",
                        inst.mesh, p.primitive, acc.count.0
                    ));
                }
                dataless = dataless.saturating_add(acc.count.0);
                distinct.insert(a, acc.count.0);
            }
        }
    }
    let cap = distinct.values().sum::<u64>().max(DATALESS_SCENE_MAX);
    if dataless > cap {
        return Err(format!(
            "accessors without a bufferView expand to {dataless} world elements across instances, more than {cap}: refused"
        ));
    }
    Ok(())
}

/// Morph-target vertex updates over every instance: per instance with weights, its mesh's
/// primitives that have targets (a loop over primitive instances, which the ceiling bounds).
fn morph_work(root: &Root, instances: &[Instance], prim_plans: &[Vec<PrimPlan>]) -> u64 {
    let morphed: Vec<Vec<&PrimPlan>> =
        prim_plans.iter().map(|plans| plans.iter().filter(|p| p.targets > 0).collect()).collect();
    let mut work = 0u64;
    for inst in instances.iter().filter(|i| i.weights.as_ref().is_some_and(|w| !w.is_empty())) {
        for p in &morphed[inst.mesh] {
            if let Some(active) = inst.active_weights(p) {
                work = work.saturating_add(budget::elements(root, p.pos).saturating_mul(active as u64));
            }
        }
    }
    work
}

/// The bytes the needed compressed views decode to.
fn decoded_views(root: &Root, needed_views: &[bool]) -> u64 {
    root.buffer_views
        .iter()
        .zip(needed_views)
        .filter(|(_, n)| **n)
        .map(|(v, _)| budget::decoded_bytes(v))
        .fold(0u64, u64::saturating_add)
}

/// The work the plans imply, from the JSON ([`budget`]), and what contributes most to it
/// (named for the message).
fn estimate_work(
    root: &Root,
    instances: &[Instance],
    prim_plans: &[Vec<PrimPlan>],
    instanced: &[u64],
) -> (Work, String) {
    let mut work = Work::default();
    // Per mesh: (triangles, vertices, primitives) of one instance.
    let mut per_mesh = vec![(0u64, 0u64, 0u64); root.meshes.len()];
    for (mesh, plans) in prim_plans.iter().enumerate() {
        if instanced[mesh] == 0 {
            continue;
        }
        for p in plans {
            let prim = &root.meshes[mesh].primitives[p.primitive];
            let v = budget::elements(root, p.pos);
            let n = prim.indices.map(|i| budget::elements(root, i.value())).unwrap_or(v);
            let t = if p.mode == Mode::Triangles { n / 3 } else { n.saturating_sub(2) };
            let m = &mut per_mesh[mesh];
            *m = (m.0.saturating_add(t), m.1.saturating_add(v), m.2 + 1);
            if p.joints {
                work.skinned_max = work.skinned_max.max(v);
            }
            if p.mode != Mode::Triangles && prim.indices.is_some() {
                work.indices_max = work.indices_max.max(n);
            }
        }
    }
    for inst in instances {
        let (t, v, p) = per_mesh[inst.mesh];
        work.triangles = work.triangles.saturating_add(t);
        work.vertices = work.vertices.saturating_add(v);
        work.instances = work.instances.saturating_add(p);
    }
    let biggest = (0..root.meshes.len())
        .filter(|&m| instanced[m] > 0)
        .max_by_key(|&m| {
            (per_mesh[m].0.saturating_mul(instanced[m]), per_mesh[m].2.saturating_mul(instanced[m]))
        })
        .map(|m| {
            let (t, _, p) = per_mesh[m];
            format!(
                "the most from meshes[{m}]: {} primitives and {} triangles, on {} nodes",
                budget::group(p),
                budget::group(t),
                budget::group(instanced[m])
            )
        })
        .unwrap_or_else(|| "no mesh".into());
    (work, biggest)
}

fn needed_views_and_buffers(
    root: &Root,
    accessors: &[usize],
) -> std::result::Result<(Vec<bool>, Vec<bool>), String> {
    let mut views = vec![false; root.buffer_views.len()];
    let mut mark = |v: usize, path: &str| -> std::result::Result<(), String> {
        match views.get_mut(v) {
            Some(m) => {
                *m = true;
                Ok(())
            }
            None => Err(format!("{path}: bufferView {v} does not exist")),
        }
    };
    for &a in accessors {
        let acc = root.accessors.get(a).ok_or_else(|| format!("accessors[{a}] does not exist"))?;
        if let Some(v) = acc.buffer_view {
            mark(v.value(), &format!("accessors[{a}].bufferView"))?;
        }
        if let Some(s) = &acc.sparse {
            mark(s.indices.buffer_view.value(), &format!("accessors[{a}].sparse.indices"))?;
            mark(s.values.buffer_view.value(), &format!("accessors[{a}].sparse.values"))?;
        }
    }
    let mut buffers = vec![false; root.buffers.len()];
    for (i, v) in root.buffer_views.iter().enumerate() {
        if !views[i] {
            continue;
        }
        for b in accessor::view_buffers(v) {
            *buffers.get_mut(b).ok_or_else(|| format!("bufferViews[{i}]: buffer {b} does not exist"))? = true;
        }
    }
    Ok((views, buffers))
}

/// (vertices, triangles) of one primitive, from checked counts. POSITION is checked even
/// when indexed: its count sizes the vertex array.
fn triangle_count(
    root: &Root,
    views: &Views,
    mesh: usize,
    plan: &PrimPlan,
) -> std::result::Result<(usize, usize), String> {
    let prim = &root.meshes[mesh].primitives[plan.primitive];
    let here = format!("meshes[{mesh}].primitives[{}]", plan.primitive);
    let vertices =
        checked_count(root, views, plan.pos).map_err(|e| format!("{here}.attributes.POSITION: {e}"))?;
    let n = match prim.indices {
        Some(i) => checked_count(root, views, i.value()).map_err(|e| format!("{here}.indices: {e}"))?,
        None => vertices,
    };
    let triangles = match plan.mode {
        Mode::Triangles => n / 3,
        _ => n.saturating_sub(2),
    };
    Ok((vertices, triangles))
}

/// An accessor's count after checking that its data really holds that many elements.
fn checked_count(root: &Root, views: &Views, index: usize) -> std::result::Result<usize, String> {
    let l = accessor::check_extent(root, views, index)?;
    let acc = &root.accessors[index];
    if acc.buffer_view.is_none() {
        // An all-zero accessor's count is backed by no data, so cap it by the sparse data it
        // carries (if any).
        let sparse = acc.sparse.as_ref().map(|s| s.count.0).unwrap_or(0);
        if l.count as u64 > sparse.saturating_mul(1024).max(1 << 20) {
            return Err(format!(
                "accessors[{index}]: count {} without a bufferView is implausible: refused",
                l.count
            ));
        }
    }
    Ok(l.count)
}

/// Reads a primitive's positions in world space into `out` (morph targets and skins applied),
/// returning the vertex count.
fn read_world_positions(
    root: &Root,
    views: &Views,
    plan: &Plan,
    pos: usize,
    nodes: &[NodeInfo],
    out: &mut Vec<DVec3>,
) -> std::result::Result<usize, String> {
    let l = accessor::layout(root, pos)?;
    if l.dims != 3 {
        return Err(format!("attributes.POSITION (accessors[{pos}]) has {} components, not 3", l.dims));
    }
    let base = out.len();
    out.try_reserve(l.count).map_err(|_| format!("cannot allocate {} vertices", l.count))?;
    accessor::read_vec3(root, views, pos, "POSITION", out)?;
    let local = &mut out[base..];
    if let Some(w) = plan.weights {
        apply_morph(root, views, plan, w, local)?;
    }
    if let Some(skin) = plan.skin {
        apply_skin(root, views, plan, skin, nodes, local)?;
    } else {
        let m = plan.world;
        if m != DMat4::IDENTITY {
            let apply = |p: &mut DVec3| *p = m.transform_point3(*p);
            if local.len() > 1 << 16 {
                local.par_iter_mut().for_each(apply);
            } else {
                local.iter_mut().for_each(apply);
            }
        }
    }
    let limit = crate::geom::RAY_LIMIT;
    let bad = |p: &DVec3| !p.is_finite() || p.abs().max_element() > limit;
    let first_bad = if local.len() > 1 << 16 {
        local.par_iter().with_min_len(1 << 14).position_first(bad)
    } else {
        local.iter().position(bad)
    };
    if let Some(k) = first_bad {
        let why = if local[k].is_finite() {
            "lies beyond ±1e100, too far out to solve in f64"
        } else {
            "is not finite"
        };
        return Err(format!("attributes.POSITION (accessors[{pos}]): vertex {k} {why}"));
    }
    Ok(l.count)
}

fn apply_morph(
    root: &Root,
    views: &Views,
    plan: &Plan,
    weights: &[f64],
    local: &mut [DVec3],
) -> std::result::Result<(), String> {
    let prim = &root.meshes[plan.mesh].primitives[plan.primitive];
    for (t, target) in prim.targets.iter().flatten().enumerate() {
        let w = weights.get(t).copied().unwrap_or(0.0);
        let Some(acc) = target.positions.map(|p| p.value()) else { continue };
        if w == 0.0 {
            continue;
        }
        let l = accessor::layout(root, acc)?;
        if l.count != local.len() || l.dims != 3 {
            return Err(format!(
                "targets[{t}].POSITION (accessors[{acc}]) does not match POSITION's {} vertices",
                local.len()
            ));
        }
        accessor::read_f64(root, views, acc, "morph target POSITION", |i, c| {
            local[i] += DVec3::new(c[0], c[1], c[2]) * w;
        })?;
    }
    Ok(())
}

fn apply_skin(
    root: &Root,
    views: &Views,
    plan: &Plan,
    skin: usize,
    nodes: &[NodeInfo],
    local: &mut [DVec3],
) -> std::result::Result<(), String> {
    let s = &root.skins[skin];
    let path = format!("skins[{skin}]");
    let mut joint_mats = Vec::with_capacity(s.joints.len());
    let mut ibms = vec![DMat4::IDENTITY; s.joints.len()];
    if let Some(acc) = s.inverse_bind_matrices.map(|a| a.value()) {
        let l = accessor::layout(root, acc)?;
        if l.dims != 16 || l.count < s.joints.len() {
            return Err(format!(
                "{path}.inverseBindMatrices (accessors[{acc}]) must hold {} MAT4",
                s.joints.len()
            ));
        }
        // glTF allows more matrices than joints; only the first joints.len() are used (and a
        // bufferView-less accessor's count is backed by no data, so it must not drive a loop).
        accessor::read_f64_prefix(root, views, acc, "inverseBindMatrices", s.joints.len(), |i, c| {
            let mut a = [0.0; 16];
            a.copy_from_slice(c);
            ibms[i] = DMat4::from_cols_array(&a);
        })?;
    }
    for (k, j) in s.joints.iter().enumerate() {
        let j = j.value();
        let w = &nodes.get(j).ok_or_else(|| format!("{path}.joints[{k}]: node {j} does not exist"))?.world;
        joint_mats.push(*w * ibms[k]);
    }
    let prim = &root.meshes[plan.mesh].primitives[plan.primitive];
    let n = local.len();
    let mut accum = vec![DMat4::ZERO; n];
    let mut total = vec![0.0f64; n];
    for set in 0..4u32 {
        let (Some(ja), Some(wa)) = (
            attribute(prim, |x| *x == Semantic::Joints(set)),
            attribute(prim, |x| *x == Semantic::Weights(set)),
        ) else {
            continue;
        };
        // Check the shapes before reading: the counts must not drive the loops below.
        for (acc, name) in [(ja, "JOINTS"), (wa, "WEIGHTS")] {
            let l = accessor::layout(root, acc)?;
            if l.count != n || l.dims != 4 {
                return Err(format!("{name}_{set} (accessors[{acc}]) must be VEC4 with {n} elements"));
            }
        }
        let mut joints = Vec::with_capacity(n);
        accessor::read_f64(root, views, ja, "JOINTS", |_, c| joints.push([c[0], c[1], c[2], c[3]]))?;
        let mut bad = None;
        accessor::read_f64(root, views, wa, "WEIGHTS", |i, c| {
            for k in 0..4 {
                let w = c[k];
                if w == 0.0 {
                    continue;
                }
                let j = joints[i][k] as usize;
                match joint_mats.get(j) {
                    Some(m) => {
                        accum[i] += *m * w;
                        total[i] += w;
                    }
                    None => bad = Some((i, j)),
                }
            }
        })?;
        if let Some((i, j)) = bad {
            return Err(format!(
                "JOINTS_{set}: vertex {i} uses joint {j}, but {path} has {} joints",
                joint_mats.len()
            ));
        }
    }
    let fallback = plan.world;
    for i in 0..n {
        let m = if total[i] > 0.0 { accum[i] * (1.0 / total[i]) } else { fallback };
        local[i] = m.transform_point3(local[i]);
    }
    Ok(())
}

/// Expands a primitive's indices (or `0..vcount` when not indexed) into triangles, offset by
/// `base`. Returns the number of trailing indices that form no triangle.
fn expand(mode: Mode, indices: Option<&[u32]>, vcount: usize, base: u32, out: &mut Vec<[u32; 3]>) -> usize {
    let n = indices.map(|i| i.len()).unwrap_or(vcount);
    let at = |k: usize| -> u32 { base + indices.map(|i| i[k]).unwrap_or(k as u32) };
    match mode {
        Mode::Triangles => {
            match indices {
                Some(ix) => out.extend(ix.chunks_exact(3).map(|t| [base + t[0], base + t[1], base + t[2]])),
                None => out.extend((0..n / 3).map(|t| {
                    let k = base + 3 * t as u32;
                    [k, k + 1, k + 2]
                })),
            }
            n % 3
        }
        Mode::TriangleStrip => {
            // glTF: p_i = {v_i, v_{i+(1+i%2)}, v_{i+(2−i%2)}}.
            for i in 0..n.saturating_sub(2) {
                let odd = i % 2;
                out.push([at(i), at(i + 1 + odd), at(i + 2 - odd)]);
            }
            0
        }
        Mode::TriangleFan => {
            // glTF: p_i = {v_{i+1}, v_{i+2}, v_0}.
            for i in 0..n.saturating_sub(2) {
                out.push([at(i + 1), at(i + 2), at(0)]);
            }
            0
        }
        _ => 0,
    }
}

fn bounds_of(vertices: &[DVec3], triangles: &[[u32; 3]]) -> Option<Bounds> {
    let fold = |b: Option<Bounds>, t: &[u32; 3]| {
        let mut b = b.unwrap_or(Bounds::point(vertices[t[0] as usize]));
        for &v in t {
            b.include(vertices[v as usize]);
        }
        Some(b)
    };
    if triangles.len() > 1 << 16 {
        triangles.par_chunks(1 << 14).map(|c| c.iter().fold(None, fold)).reduce(
            || None,
            |a, b| match (a, b) {
                (Some(a), Some(b)) => Some(a.union(&b)),
                (a, None) => a,
                (None, b) => b,
            },
        )
    } else {
        triangles.iter().fold(None, fold)
    }
}

fn camera_infos(
    root: &Root,
    nodes: &[NodeInfo],
    order: &[usize],
) -> std::result::Result<Vec<CameraInfo>, String> {
    // Which nodes of the walk carry each camera: one pass over the walk.
    let mut on_nodes = vec![Vec::new(); root.cameras.len()];
    for &n in order {
        if let Some(c) = nodes[n].camera
            && let Some(list) = on_nodes.get_mut(c)
        {
            list.push(n);
        }
    }
    let mut out = Vec::with_capacity(root.cameras.len());
    for (i, c) in root.cameras.iter().enumerate() {
        let projection = match (&c.perspective, &c.orthographic) {
            (Some(p), _) => CameraProjection::Perspective {
                yfov: p.yfov as f64,
                aspect: p.aspect_ratio.map(|a| a as f64),
                znear: p.znear as f64,
                zfar: p.zfar.map(|z| z as f64),
            },
            (None, Some(o)) => CameraProjection::Orthographic {
                xmag: o.xmag as f64,
                ymag: o.ymag as f64,
                znear: o.znear as f64,
                zfar: o.zfar as f64,
            },
            (None, None) => {
                return Err(format!("cameras[{i}] has neither perspective nor orthographic parameters"));
            }
        };
        let nodes = std::mem::take(&mut on_nodes[i]);
        out.push(CameraInfo { name: kept_name(&c.name), projection, nodes });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_follow_the_gltf_spec() {
        let mut out = Vec::new();
        expand(Mode::TriangleStrip, None, 5, 10, &mut out);
        assert_eq!(out, vec![[10, 11, 12], [11, 13, 12], [12, 13, 14]]);
        out.clear();
        expand(Mode::TriangleFan, Some(&[7, 8, 9, 6]), 10, 0, &mut out);
        assert_eq!(out, vec![[8, 9, 7], [9, 6, 7]]);
        out.clear();
        assert_eq!(expand(Mode::Triangles, Some(&[0, 1, 2, 3]), 4, 1, &mut out), 1);
        assert_eq!(out, vec![[1, 2, 3]]);
    }
}
