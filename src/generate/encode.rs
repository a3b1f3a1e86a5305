//! Serialising a [`GenScene`] as glTF 2.0 (JSON through `gltf::json`, one binary buffer)
//! and writing it atomically in one of the three [`Container`]s.

use std::collections::BTreeMap;
use std::io;
use std::path::Path;

use base64::Engine as _;
use gltf::json::{
    self, Index,
    accessor::{ComponentType, GenericComponentType, Type},
    buffer::Target,
    mesh::{Mode, Semantic},
    scene::UnitQuaternion,
    validation::{Checked::Valid, USize64},
};

use super::{Container, GenError, GenMesh, GenScene, GenTransform, WriteSummary};

/// `asset.generator` of every file written.
const GENERATOR: &str = "trisect gen";

/// Meshes with fewer vertices than this get `UNSIGNED_SHORT` indices (the largest index,
/// 65534, then stays below the primitive-restart value 65535 that glTF forbids).
const U16_INDEX_VERTEX_LIMIT: usize = 1 << 16;

/// Allowed deviation of a TRS rotation's quaternion norm from 1.
const QUATERNION_NORM_TOLERANCE: f64 = 1e-5;

/// See [`super::write()`].
pub(super) fn write(
    scene: &GenScene,
    path: &Path,
    container: Container,
    replace: bool,
) -> Result<WriteSummary, GenError> {
    validate(scene)?;
    let file_name = path.file_name().ok_or_else(|| unsupported(path, "the path has no file name"))?;
    let (mut root, bin) = build(scene)?;

    let bytes = match container {
        Container::Glb => {
            let json = serde_json::to_vec(&root).map_err(GenError::Json)?;
            write_glb(path, json, &bin, replace)?
        }
        Container::GltfEmbedded => {
            if let Some(buffer) = root.buffers.first_mut() {
                let encoded = base64::engine::general_purpose::STANDARD.encode(&bin);
                buffer.uri = Some(format!("data:application/octet-stream;base64,{encoded}"));
            }
            write_atomic(path, &[&gltf_text(&root)?], replace)?
        }
        Container::GltfSeparate => {
            let stem = path
                .file_stem()
                .and_then(|s| s.to_str())
                .ok_or_else(|| unsupported(path, "the file stem must be valid UTF-8 to name the .bin"))?;
            let bin_name = format!("{stem}.bin");
            if file_name == bin_name.as_str() {
                return Err(unsupported(path, "the .gltf file and its .bin would be the same file"));
            }
            let has_buffer = match root.buffers.first_mut() {
                Some(buffer) => {
                    buffer.uri = Some(percent_encode(&bin_name));
                    true
                }
                None => false,
            };
            // Serialise first so that a failure leaves both files untouched.
            let text = gltf_text(&root)?;
            let bin_path = path.with_file_name(&bin_name);
            if !replace && let Some(taken) = [path, &bin_path].into_iter().find(|p| p.exists()) {
                return Err(GenError::Exists { path: taken.to_path_buf() });
            }
            let mut total = 0;
            if has_buffer {
                total += write_atomic(&bin_path, &[&bin], replace)?;
            }
            total + write_atomic(path, &[&text], replace)?
        }
    };

    Ok(WriteSummary {
        triangles: scene.meshes.iter().map(|m| m.indices.len() / 3).sum(),
        vertices: scene.meshes.iter().map(|m| m.positions.len()).sum(),
        bytes,
    })
}

fn unsupported(path: &Path, reason: &'static str) -> GenError {
    GenError::UnsupportedPath { path: path.to_path_buf(), reason }
}

fn invalid(msg: String) -> GenError {
    GenError::InvalidScene(msg)
}

/// Checks every invariant documented on [`GenScene`], [`GenNode`](super::GenNode),
/// [`GenMesh`] and [`GenTransform`], so that the file written is valid glTF.
fn validate(scene: &GenScene) -> Result<(), GenError> {
    if u32::try_from(scene.meshes.len()).is_err() || u32::try_from(scene.nodes.len()).is_err() {
        return Err(invalid("too many meshes or nodes for glTF indices".to_owned()));
    }
    for (m, mesh) in scene.meshes.iter().enumerate() {
        let n = mesh.positions.len();
        if n == 0 || mesh.indices.is_empty() {
            return Err(invalid(format!("mesh {m} ({:?}) has no vertices or no triangles", mesh.name)));
        }
        if u32::try_from(n).is_err() {
            return Err(invalid(format!("mesh {m} has more than u32::MAX vertices")));
        }
        if mesh.indices.len() % 3 != 0 {
            return Err(invalid(format!(
                "mesh {m}: index count {} is not a multiple of 3",
                mesh.indices.len()
            )));
        }
        if let Some(i) = mesh.indices.iter().find(|&&i| i as usize >= n) {
            return Err(invalid(format!("mesh {m}: index {i} out of range for {n} vertices")));
        }
        if mesh.positions.iter().flatten().any(|c| !c.is_finite()) {
            return Err(invalid(format!("mesh {m}: non-finite vertex coordinate")));
        }
    }

    let mut parents = vec![0usize; scene.nodes.len()];
    for (n, node) in scene.nodes.iter().enumerate() {
        if let Some(m) = node.mesh.filter(|&m| m >= scene.meshes.len()) {
            return Err(invalid(format!("node {n}: mesh {m} does not exist")));
        }
        for &c in &node.children {
            let slot =
                parents.get_mut(c).ok_or_else(|| invalid(format!("node {n}: child {c} does not exist")))?;
            *slot += 1;
            if *slot > 1 {
                return Err(invalid(format!("node {c} has more than one parent")));
            }
        }
        validate_transform(&node.transform).map_err(|why| invalid(format!("node {n}: {why}")))?;
    }
    if scene.roots.is_empty() {
        return Err(invalid("the scene has no root node".to_owned()));
    }
    let mut is_root = vec![false; scene.nodes.len()];
    for &r in &scene.roots {
        match (parents.get(r), is_root.get(r)) {
            (None, _) => return Err(invalid(format!("root {r} does not exist"))),
            (Some(&p), _) if p > 0 => return Err(invalid(format!("root {r} is also a child"))),
            (_, Some(true)) => return Err(invalid(format!("root {r} is listed twice"))),
            _ => is_root[r] = true,
        }
    }
    // With at most one parent per node, a node unreachable from every parentless node
    // lies on a cycle.
    let mut reached = vec![false; scene.nodes.len()];
    let mut stack: Vec<usize> = (0..scene.nodes.len()).filter(|&n| parents[n] == 0).collect();
    while let Some(n) = stack.pop() {
        reached[n] = true;
        stack.extend_from_slice(&scene.nodes[n].children);
    }
    if let Some(n) = reached.iter().position(|&r| !r) {
        return Err(invalid(format!("node {n} is part of a cycle")));
    }
    Ok(())
}

fn validate_transform(transform: &GenTransform) -> Result<(), &'static str> {
    match transform {
        GenTransform::Identity => Ok(()),
        GenTransform::Trs { translation, rotation, scale } => {
            if translation.iter().chain(rotation).chain(scale).any(|v| !v.is_finite()) {
                return Err("non-finite TRS component");
            }
            let norm = rotation.iter().map(|v| v * v).sum::<f64>().sqrt();
            if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
                return Err("rotation is not a unit quaternion");
            }
            Ok(())
        }
        GenTransform::Matrix(m) => {
            if m.iter().any(|v| !v.is_finite()) {
                return Err("non-finite matrix element");
            }
            if [m[3], m[7], m[11], m[15]] != [0.0, 0.0, 0.0, 1.0] {
                return Err("matrix's last row is not 0 0 0 1");
            }
            Ok(())
        }
    }
}

/// Bytes the buffer will take: per mesh the positions, then the indices padded to 4.
fn buffer_len(scene: &GenScene) -> Result<usize, GenError> {
    let total = scene.meshes.iter().try_fold(0u64, |acc, mesh| {
        let positions = 12u64.checked_mul(mesh.positions.len() as u64)?;
        let indices = (index_size(mesh) as u64).checked_mul(mesh.indices.len() as u64)?;
        acc.checked_add(positions)?.checked_add(indices.next_multiple_of(4))
    });
    total.and_then(|t| usize::try_from(t).ok()).ok_or(GenError::TooLarge {
        what: "buffer bytes",
        requested: u64::MAX,
        limit: usize::MAX as u64,
    })
}

/// 2 for `UNSIGNED_SHORT` indices, 4 for `UNSIGNED_INT`.
fn index_size(mesh: &GenMesh) -> usize {
    if mesh.positions.len() < U16_INDEX_VERTEX_LIMIT { 2 } else { 4 }
}

/// Per-axis `(min, max)` of the positions, as the POSITION accessor must declare them.
fn bounds(positions: &[[f32; 3]]) -> ([f32; 3], [f32; 3]) {
    let mut min = [f32::INFINITY; 3];
    let mut max = [f32::NEG_INFINITY; 3];
    for p in positions {
        for k in 0..3 {
            min[k] = min[k].min(p[k]);
            max[k] = max[k].max(p[k]);
        }
    }
    (min, max)
}

/// A `u32` glTF index for `i` (sizes were validated to fit).
fn index<T>(i: usize) -> Index<T> {
    Index::new(u32::try_from(i).unwrap_or(u32::MAX))
}

/// The glTF document (buffer URI still unset) and its binary buffer.
fn build(scene: &GenScene) -> Result<(json::Root, Vec<u8>), GenError> {
    let mut bin = Vec::with_capacity(buffer_len(scene)?);
    let mut root = json::Root {
        asset: json::Asset { generator: Some(GENERATOR.to_owned()), ..Default::default() },
        ..Default::default()
    };

    for mesh in &scene.meshes {
        let offset = bin.len();
        for c in mesh.positions.iter().flatten() {
            bin.extend_from_slice(&c.to_le_bytes());
        }
        let positions_view = root.push(view(offset, bin.len() - offset, Target::ArrayBuffer));
        let (min, max) = bounds(&mesh.positions);
        let positions = root.push(json::Accessor {
            buffer_view: Some(positions_view),
            byte_offset: None,
            count: USize64::from(mesh.positions.len()),
            component_type: Valid(GenericComponentType(ComponentType::F32)),
            extensions: None,
            extras: Default::default(),
            type_: Valid(Type::Vec3),
            min: Some(serde_json::json!(min)),
            max: Some(serde_json::json!(max)),
            name: None,
            normalized: false,
            sparse: None,
        });

        let offset = bin.len();
        let component_type = if index_size(mesh) == 2 {
            // Every index is < 65536 here, so the narrowing is exact.
            for &i in &mesh.indices {
                bin.extend_from_slice(&(i as u16).to_le_bytes());
            }
            ComponentType::U16
        } else {
            for &i in &mesh.indices {
                bin.extend_from_slice(&i.to_le_bytes());
            }
            ComponentType::U32
        };
        let indices_view = root.push(view(offset, bin.len() - offset, Target::ElementArrayBuffer));
        bin.resize(bin.len().next_multiple_of(4), 0);
        let indices = root.push(json::Accessor {
            buffer_view: Some(indices_view),
            byte_offset: None,
            count: USize64::from(mesh.indices.len()),
            component_type: Valid(GenericComponentType(component_type)),
            extensions: None,
            extras: Default::default(),
            type_: Valid(Type::Scalar),
            min: None,
            max: None,
            name: None,
            normalized: false,
            sparse: None,
        });

        root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: Some(mesh.name.clone()),
            primitives: vec![json::mesh::Primitive {
                attributes: BTreeMap::from([(Valid(Semantic::Positions), positions)]),
                extensions: None,
                extras: Default::default(),
                indices: Some(indices),
                material: None,
                mode: Valid(Mode::Triangles),
                targets: None,
            }],
            weights: None,
        });
    }
    if !bin.is_empty() {
        root.push(json::Buffer {
            byte_length: USize64::from(bin.len()),
            name: None,
            uri: None,
            extensions: None,
            extras: Default::default(),
        });
    }

    for node in &scene.nodes {
        let mut out = json::Node {
            camera: None,
            children: (!node.children.is_empty()).then(|| node.children.iter().map(|&c| index(c)).collect()),
            extensions: None,
            extras: Default::default(),
            matrix: None,
            mesh: node.mesh.map(index),
            name: Some(node.name.clone()),
            rotation: None,
            scale: None,
            translation: None,
            skin: None,
            weights: None,
        };
        match &node.transform {
            GenTransform::Identity => {}
            GenTransform::Trs { translation, rotation, scale } => {
                out.translation = Some(translation.map(|v| v as f32));
                out.rotation = Some(UnitQuaternion(rotation.map(|v| v as f32)));
                out.scale = Some(scale.map(|v| v as f32));
            }
            GenTransform::Matrix(m) => out.matrix = Some(m.map(|v| v as f32)),
        }
        root.push(out);
    }
    let scene_index = root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: None,
        nodes: scene.roots.iter().map(|&r| index(r)).collect(),
    });
    root.scene = Some(scene_index);
    Ok((root, bin))
}

/// A view of `len` bytes at `offset` in buffer 0 (offsets are always 4-aligned).
fn view(offset: usize, len: usize, target: Target) -> json::buffer::View {
    json::buffer::View {
        buffer: Index::new(0),
        byte_length: USize64::from(len),
        byte_offset: Some(USize64::from(offset)),
        byte_stride: None,
        name: None,
        target: Some(Valid(target)),
        extensions: None,
        extras: Default::default(),
    }
}

/// Pretty-printed JSON with a final newline, for `.gltf` files.
fn gltf_text(root: &json::Root) -> Result<Vec<u8>, GenError> {
    let mut text = serde_json::to_vec_pretty(root).map_err(GenError::Json)?;
    text.push(b'\n');
    Ok(text)
}

/// Writes a GLB: 12-byte header, JSON chunk padded with spaces, BIN chunk (if the buffer
/// is not empty) padded with zeros; every chunk length a multiple of 4.
fn write_glb(path: &Path, mut json: Vec<u8>, bin: &[u8], replace: bool) -> Result<u64, GenError> {
    json.resize(json.len().next_multiple_of(4), b' ');
    let bin_padded = bin.len().next_multiple_of(4);
    let mut total = 12 + 8 + json.len() as u64;
    if !bin.is_empty() {
        total += 8 + bin_padded as u64;
    }
    let too_large = || GenError::TooLarge { what: "GLB bytes", requested: total, limit: u64::from(u32::MAX) };
    let total_u32 = u32::try_from(total).map_err(|_| too_large())?;
    // Both chunk lengths are below the total, so they fit too.
    let json_len = json.len() as u32;
    let bin_len = bin_padded as u32;

    let mut header = Vec::with_capacity(20);
    header.extend_from_slice(b"glTF");
    header.extend_from_slice(&2u32.to_le_bytes());
    header.extend_from_slice(&total_u32.to_le_bytes());
    header.extend_from_slice(&json_len.to_le_bytes());
    header.extend_from_slice(b"JSON");
    let mut bin_header = Vec::with_capacity(8);
    if !bin.is_empty() {
        bin_header.extend_from_slice(&bin_len.to_le_bytes());
        bin_header.extend_from_slice(b"BIN\0");
    }
    let zeros = [0u8; 3];
    let bin_tail = &zeros[..bin_padded - bin.len()];
    write_atomic(path, &[&header, &json, &bin_header, bin, bin_tail], replace)
}

/// What a relative URI keeps as it is: RFC 3986's unreserved characters.
const URI_ESCAPED: &percent_encoding::AsciiSet =
    &percent_encoding::NON_ALPHANUMERIC.remove(b'-').remove(b'.').remove(b'_').remove(b'~');

/// Percent-encodes everything but RFC 3986 unreserved characters, for a relative URI.
fn percent_encode(name: &str) -> String {
    percent_encoding::utf8_percent_encode(name, URI_ESCAPED).to_string()
}

/// Writes `parts` to `path` through [`crate::fsx::write_parts`] (a temporary file renamed, or
/// linked when `path` must not exist yet). Returns the number of bytes written.
fn write_atomic(path: &Path, parts: &[&[u8]], replace: bool) -> Result<u64, GenError> {
    if path.file_name().is_none() {
        return Err(unsupported(path, "the path has no file name"));
    }
    crate::fsx::write_parts(path, parts, replace).map_err(|e: io::Error| match e.kind() {
        io::ErrorKind::AlreadyExists => GenError::Exists { path: path.to_path_buf() },
        _ => GenError::Io { path: path.to_path_buf(), source: e },
    })
}
