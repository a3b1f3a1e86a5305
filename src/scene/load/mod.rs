//! glTF → world triangles.
//!
//! The file is parsed without the gltf crate's validation (it rejects KHR_mesh_quantization
//! files and would index out of range on hostile input); every index and size is checked here
//! instead, and errors name the element (`meshes[2].primitives[0].indices: …`).
//!
//! Phases, one file each:
//! - parse (here) and check the version and required extensions;
//! - [`nodes`]: the hierarchy (world matrices, cycles refused) and the walk of the scene shown;
//! - [`info`]: what the file declares (meshes, primitives, cameras), for `inspect` and the
//!   viewer, and the warnings, each once;
//! - [`plan`]: the primitive instances of the walk and what they imply, counted from the JSON
//!   and checked against the [budget](super::budget) before anything large is allocated;
//! - buffers (here): only those the plan needs; then views resolved (decoding meshopt);
//! - [`read`]: positions and indices straight into the world arrays, posed by [`pose`]
//!   (morph targets at default weights, skins at rest).

mod catalog;
pub mod draco;
mod images;
mod info;
mod instancing;
mod look;
mod nodes;
mod plan;
mod pose;
mod read;

use std::path::Path;

use gltf::json::Root;

use super::Progress;
use super::accessor::Views;
use super::budget::{self, Work};
use super::source::{self, Asset, BufferData, Origin, UriPolicy};
use super::{Document, MeshInfo, NodeInfo, Scene, SceneEntry};
use crate::error::{Error, Result};
use crate::safe::kept;
pub use catalog::{AnimationEntry, Catalog, ImageEntry, MaterialEntry, SamplerEntry, TextureEntry};
use info::{Warnings, kept_name};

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
    /// Read the look too (materials, vertex normals and colours, base-colour textures): for
    /// the viewer and `script`, not needed by `cast` or `check`.
    pub appearance: bool,
    /// The program that decodes Draco streams in a child process (`PROGRAM __decode-draco`):
    /// `None` is this executable when it is trisect (another program using the library, a
    /// test or a fuzzer, must name the trisect binary: it is never run with that argument).
    pub draco_helper: Option<&'static Path>,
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
    if name == "-" {
        // A scene on stdin (`… | trisect inspect -`): a .glb, or a .gltf whose buffers are
        // embedded; it has no folder, so relative URIs are refused.
        progress.phase("reading stdin");
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut std::io::stdin().lock(), &mut bytes)
            .map_err(|e| Error::load("stdin", format!("cannot read: {e}")))?;
        return load_bytes_with(Origin { name: "stdin".into(), dir: None }, bytes, opts, progress);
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

/// What trisect does with an extension, for `inspect`: `read`, `ignored (…)` or
/// `not supported`.
pub fn extension_support(name: &str) -> &'static str {
    match name {
        DRACO => "decoded (in a child process with a memory limit), or its fallback read",
        "KHR_texture_transform" => "read (viewport)",
        n if supported_extension(n) => "read",
        n if ignorable_extension(n) => "ignored (does not change geometry)",
        _ => "not supported",
    }
}

/// Extensions trisect reads.
fn supported_extension(name: &str) -> bool {
    matches!(
        name,
        "KHR_mesh_quantization" | "EXT_meshopt_compression" | "KHR_meshopt_compression" | INSTANCING
    )
}

const DRACO: &str = "KHR_draco_mesh_compression";
const INSTANCING: &str = "EXT_mesh_gpu_instancing";

fn parse_root(asset: &Asset) -> std::result::Result<Root, String> {
    let text = asset.json_bytes();
    let text = text.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(text); // a UTF-8 BOM is tolerated
    if std::str::from_utf8(text).is_err() {
        return Err("the glTF JSON is not valid UTF-8".into());
    }
    Root::from_slice(text).map_err(|e| format!("invalid glTF JSON: {e}"))
}

/// Everything up to the data: the JSON parsed and checked, the plan counted and within the
/// budget, the buffers it needs read.
struct Prepared<'a> {
    root: Root,
    warnings: Warnings,
    walk: nodes::Walk,
    meshes: Vec<MeshInfo>,
    plans: plan::Plans,
    nodes: Vec<NodeInfo>,
    work: Work,
    data: u64,
    buffers: Vec<Option<BufferData<'a>>>,
    needed_views: Vec<bool>,
    /// With [`LoadOptions::appearance`]: the materials and the images they use.
    look: Option<(Vec<crate::scene::appearance::Material>, Vec<bool>)>,
}

fn prepare<'a>(
    asset: &'a Asset,
    opts: &LoadOptions,
    progress: &Progress,
) -> std::result::Result<Prepared<'a>, String> {
    progress.phase("reading the glTF JSON");
    let mut root = parse_root(asset)?;
    go_on(progress)?;
    let version = root.asset.version.trim();
    if !version.starts_with("2.") && version != "2" {
        return Err(format!("asset.version is '{version}': trisect reads glTF 2.0 files"));
    }
    for ext in &root.extensions_required {
        if ext == DRACO {
            continue; // reported per primitive, naming the primitive
        }
        if !supported_extension(ext) && !ignorable_extension(ext) {
            return Err(format!("extensionsRequired lists {ext}, which trisect does not support"));
        }
    }
    let mut warnings = Warnings::default();

    let graph = nodes::graph(&root, &mut warnings)?;
    let walk = nodes::walk(&root, opts, &graph, &mut warnings)?;
    let mut meshes = info::mesh_infos(&root);
    let mut plans = plan::plan(&root, &walk.order, &mut meshes, &mut warnings)?;
    let nodes = nodes::node_infos(&mut root, graph, &walk.in_scene);
    let (work, biggest) = plan::count(&root, &plans, opts)?;

    // Load what the plans need, and only that.
    go_on(progress)?;
    progress.phase("reading the buffers");
    let mut needed_accessors = plan::needed_accessors(&root, &plans.instances, &plans.prims);
    let look = opts.appearance.then(|| {
        let materials = look::materials(&root, &mut warnings);
        needed_accessors.extend(look::needed_accessors(&root, &plans, &materials));
        let (images, image_views) = look::needed_images(&root, &plans, &materials);
        (materials, images, image_views)
    });
    needed_accessors.sort_unstable();
    needed_accessors.dedup();
    let (mut needed_views, mut needed_buffers) = plan::needed_views_and_buffers(&root, &needed_accessors)?;
    for &v in look.iter().flat_map(|l| &l.2) {
        needed_views[v] = true;
        for b in super::accessor::view_buffers(&root.buffer_views[v]) {
            if let Some(n) = needed_buffers.get_mut(b) {
                *n = true;
            }
        }
    }
    if opts.describe {
        // `inspect` reads the images' headers, wherever they are.
        for v in root.images.iter().filter_map(|i| i.buffer_view.map(|v| v.value())) {
            if v < root.buffer_views.len() {
                needed_views[v] = true;
                for b in super::accessor::view_buffers(&root.buffer_views[v]) {
                    if let Some(n) = needed_buffers.get_mut(b) {
                        *n = true;
                    }
                }
            }
        }
    }
    let look = look.map(|(m, i, _)| (m, i));
    // Draco streams: their views' buffers are read too.
    let draco_prims: Vec<(usize, usize, usize)> = plans
        .prims
        .iter()
        .enumerate()
        .flat_map(|(m, ps)| ps.iter().filter(|p| p.draco).map(move |p| (m, p.primitive)))
        .filter_map(|(m, p)| draco::extension(&root.meshes[m].primitives[p]).map(|(v, _)| (m, p, v)))
        .collect();
    for &(m, p, v) in &draco_prims {
        let view = root.buffer_views.get(v).ok_or_else(|| {
            format!("meshes[{m}].primitives[{p}].extensions.{DRACO}: bufferView {v} does not exist")
        })?;
        for b in super::accessor::view_buffers(view) {
            if let Some(n) = needed_buffers.get_mut(b) {
                *n = true;
            }
        }
    }
    let policy = UriPolicy { allow_outside: opts.allow_outside_uris };
    let mut buffers: Vec<Option<BufferData>> = Vec::with_capacity(root.buffers.len());
    for (i, b) in root.buffers.iter().enumerate() {
        buffers.push(if needed_buffers[i] {
            Some(source::load_buffer(asset, i, b.uri.as_deref(), b.byte_length.0, policy)?)
        } else {
            None
        });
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
    let work = Work { decoded: plan::decoded_views(&root, &needed_views), ..work };
    let limits = budget::Limits::new(opts.max_triangles);
    budget::check(&work, data, limits, &biggest, budget::available_memory())?;
    go_on(progress)?;
    if !draco_prims.is_empty() {
        progress.phase("decoding Draco");
        let helper = match opts.draco_helper {
            Some(p) => p.to_path_buf(),
            None => draco::this_trisect()?,
        };
        let mut patched = vec![false; root.accessors.len()];
        let mut streams = Vec::new();
        // Copied out: the decoded data is added to `root` and `buffers`.
        for &(m, p, v) in &draco_prims {
            let stream = super::accessor::plain_view_bytes(&root, &buffers, v)
                .map_err(|e| format!("meshes[{m}].primitives[{p}].extensions.{DRACO}: {e}"))?;
            streams.push(stream.to_vec());
        }
        for (&(m, p, _), stream) in draco_prims.iter().zip(streams) {
            go_on(progress)?;
            let budget = budget::memory_budget(data);
            match draco::decode_primitive(
                &mut root,
                &mut buffers,
                &stream,
                (m, p),
                &helper,
                budget,
                &mut patched,
            ) {
                Ok(views) => {
                    meshes[m].primitives[p].declared = None;
                    needed_views.resize(root.buffer_views.len(), false);
                    for v in views {
                        needed_views[v] = true;
                    }
                }
                // `inspect` describes the file anyway, with what the accessors declare.
                Err(e) if opts.describe => {
                    warnings.once(format!("{e}: skipped"));
                    meshes[m].primitives[p].skipped = Some(format!("{DRACO}: not decoded"));
                    plans.prims[m].retain(|q| q.primitive != p);
                }
                Err(e) => return Err(e),
            }
        }
    }
    Ok(Prepared { root, warnings, walk, meshes, plans, nodes, work, data, buffers, needed_views, look })
}

/// What loading a file would take, counted as the load counts it before allocating: the
/// work its JSON implies and the bytes of data behind it (the file and the buffers it
/// reads). An error is the one the load would give before reading any geometry.
pub fn predict(origin: Origin, bytes: Vec<u8>, opts: &LoadOptions) -> Result<(Work, u64)> {
    let name = origin.name.clone();
    let asset = Asset::from_bytes(origin, bytes).map_err(|m| Error::load(&name, m))?;
    let p = prepare(&asset, opts, &Progress::new()).map_err(|m| Error::load(&name, m))?;
    Ok((p.work, p.data))
}

fn build(asset: &Asset, opts: &LoadOptions, progress: &Progress) -> std::result::Result<Scene, String> {
    let Prepared {
        root,
        mut warnings,
        walk,
        mut meshes,
        plans,
        mut nodes,
        work,
        buffers,
        needed_views,
        look,
        data,
        ..
    } = prepare(asset, opts, progress)?;
    let views = Views::resolve(&root, &buffers, &needed_views)?;
    go_on(progress)?;

    let (triangles, vertices, instances) = plan::exact(&root, &views, &plans)?;
    debug_assert!(triangles <= work.triangles && vertices <= work.vertices, "the estimate bounds the load");
    let (mut look, images) = match look {
        Some((materials, images)) => (Some(look::Look::new(materials, vertices as usize)), images),
        None => (None, Vec::new()),
    };
    let geometry = read::geometry(
        &root,
        &views,
        &plans,
        &nodes,
        (triangles, vertices, instances),
        (&mut meshes, look.as_mut()),
        &mut warnings,
        progress,
    )?;
    let appearance = match look {
        Some(mut l) => {
            progress.phase("decoding textures");
            let policy = UriPolicy { allow_outside: opts.allow_outside_uris };
            let budget = budget::memory_budget(data);
            l.appearance.images =
                look::decode_images(asset, &root, &views, &images, policy, budget, &mut warnings);
            l.appearance
        }
        None => Default::default(),
    };

    let bounds = read::bounds_of(&geometry.vertices, &geometry.triangles);
    if geometry.triangles.is_empty() {
        warnings.once(if walk.order.is_empty() {
            "the scene is empty: it has no nodes".to_string()
        } else {
            "the scene has no triangles".to_string()
        });
    }
    for (n, t) in nodes.iter_mut().zip(&geometry.node_triangles) {
        n.triangles = *t;
    }
    for inst in &plans.instances {
        nodes[inst.node].gpu_instances = inst.gpu.map(|g| g.count);
    }
    let cameras = info::camera_infos(&root, &nodes, &walk.order)?;
    let pose = pose_text(plans.uses_skin(), plans.uses_morph(), !root.animations.is_empty());
    let document = Document {
        scenes: root
            .scenes
            .iter()
            .map(|s| SceneEntry {
                name: kept_name(&s.name),
                roots: s.nodes.iter().map(|n| n.value()).collect(),
            })
            .collect(),
        scene: walk.scene,
        roots: walk.roots,
        nodes,
        meshes,
        cameras,
        extensions_used: root.extensions_used.iter().cloned().map(kept).collect(),
        extensions_required: root.extensions_required.iter().cloned().map(kept).collect(),
        generator: kept_name(&root.asset.generator),
        skins: root.skins.len(),
        animations: root.animations.len(),
        catalog: catalog::catalog(
            &root,
            asset,
            Some(&views),
            UriPolicy { allow_outside: opts.allow_outside_uris },
            opts.describe,
        ),
    };
    Ok(Scene {
        name: asset.origin.name.clone(),
        vertices: geometry.vertices,
        triangles: geometry.triangles,
        primitives: geometry.primitives,
        document,
        warnings: warnings.into_list(),
        bounds,
        pose,
        appearance,
    })
}

/// The scene's pose in words: what of the file's motion is not shown.
fn pose_text(skin: bool, morph: bool, animated: bool) -> String {
    if !(skin || morph || animated) {
        return "static".to_string();
    }
    let mut parts = vec!["static pose: animations not played".to_string()];
    if skin {
        parts.push("skins at their joints' rest transforms".into());
    }
    if morph {
        parts.push("morph targets at default weights".into());
    }
    parts.join("; ")
}
