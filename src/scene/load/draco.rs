//! KHR_draco_mesh_compression, decoded in a child process.
//!
//! The decoder (draco-oxide) sizes its allocations by counts read from the stream, so a few
//! bytes can ask for gigabytes (an allocation failure aborts a process and cannot be caught)
//! and a corrupted stream can panic. trisect therefore never decodes in its own process:
//! `trisect __decode-draco` runs the decoder under an address-space and CPU-time limit,
//! reading the stream on stdin and writing the decoded arrays on stdout; a stream that asks
//! for too much kills only the child, and the parent reports one error line.
//!
//! The decoded arrays then become buffers, views and accessors of the glTF root, so that the
//! rest of the load reads them as it reads any buffer: the same counts, index checks,
//! finiteness checks, skins and morph targets.

use std::io::{Read, Write};
use std::path::Path;
use std::process::{Command, Stdio};

use gltf::json::accessor::{ComponentType, GenericComponentType};
use gltf::json::validation::{Checked, USize64};
use gltf::json::{self, Index, Root};

use super::DRACO;
use super::info::attribute_by_name;
use crate::scene::source::BufferData;

/// The hidden subcommand that decodes.
pub const CHILD_COMMAND: &str = "__decode-draco";

/// What the child may use besides the limit the file's size sets: its own code and stack.
const CHILD_BASE_MEMORY: u64 = 512 << 20;

/// CPU seconds the child may use.
const CHILD_CPU_SECONDS: u64 = 20;

const MAGIC: &[u8; 4] = b"TDR1";

/// One decoded primitive: per requested attribute its components and values (f32, point by
/// point), and the faces.
#[derive(Debug, Clone, PartialEq)]
pub struct Decoded {
    /// Points.
    pub points: usize,
    /// `(components, values)` per requested attribute id, in request order.
    pub attributes: Vec<(usize, Vec<f32>)>,
    /// Triangles as point indices.
    pub faces: Vec<[u32; 3]>,
}

/// The child: decodes stdin with the attribute ids in `args`, under the memory limit given
/// by `--limit BYTES`. Returns the process exit code (0, or 3 with one line on stderr).
pub fn child_main(args: &[String]) -> i32 {
    let mut limit = CHILD_BASE_MEMORY;
    let mut ids = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if a == "--limit" {
            limit = it.next().and_then(|v| v.parse().ok()).unwrap_or(limit);
        } else if let Ok(id) = a.parse::<usize>() {
            ids.push(id);
        }
    }
    limit_resources(limit);
    let mut bytes = Vec::new();
    if std::io::stdin().lock().take(limit).read_to_end(&mut bytes).is_err() {
        eprintln!("cannot read the stream");
        return 3;
    }
    std::panic::set_hook(Box::new(|_| {}));
    let result = std::panic::catch_unwind(|| decode_here(&bytes, &ids));
    match result {
        Ok(Ok(out)) => {
            let mut stdout = std::io::stdout().lock();
            if stdout.write_all(&out).and_then(|_| stdout.flush()).is_err() {
                return 3;
            }
            0
        }
        Ok(Err(e)) => {
            eprintln!("{e}");
            3
        }
        Err(_) => {
            eprintln!("the decoder failed on this stream (it panicked)");
            3
        }
    }
}

/// Caps the child's address space and CPU time (Linux and other Unixes).
fn limit_resources(bytes: u64) {
    #[cfg(unix)]
    unsafe {
        // SAFETY: setrlimit with a valid pointer to an initialised struct.
        let mem = libc::rlimit { rlim_cur: bytes as libc::rlim_t, rlim_max: bytes as libc::rlim_t };
        libc::setrlimit(libc::RLIMIT_AS, &mem);
        let cpu = libc::rlimit {
            rlim_cur: CHILD_CPU_SECONDS as libc::rlim_t,
            rlim_max: CHILD_CPU_SECONDS as libc::rlim_t,
        };
        libc::setrlimit(libc::RLIMIT_CPU, &cpu);
    }
}

/// Decodes in this process (the child's work): the wire form of [`Decoded`].
fn decode_here(bytes: &[u8], ids: &[usize]) -> Result<Vec<u8>, String> {
    use draco_oxide_core::attribute::ComponentDataType as C;
    let mesh = draco_oxide_decoder::decode_mesh(bytes)
        .map_err(|e| format!("the Draco stream does not decode: {e}"))?;
    let points = mesh.attributes.iter().map(|a| a.len()).max().unwrap_or(0);
    let mut out = Vec::new();
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(points as u32).to_le_bytes());
    out.extend_from_slice(&(mesh.faces.len() as u32).to_le_bytes());
    for &id in ids {
        let a = mesh
            .attributes
            .iter()
            .find(|a| a.get_id().as_usize() == id)
            .ok_or_else(|| format!("the Draco stream has no attribute {id}"))?;
        let comps = a.get_num_components();
        let t = a.get_component_type();
        let size = match t {
            C::I8 | C::U8 => 1,
            C::I16 | C::U16 => 2,
            C::I32 | C::U32 | C::F32 => 4,
            _ => return Err(format!("Draco attribute {id} has components of an unsupported type")),
        };
        let data = a.get_data_as_bytes();
        let map = a.point_map_as_slice();
        if a.len() != points || !(1..=16).contains(&comps) {
            return Err(format!("Draco attribute {id} has {} values for {points} points", a.len()));
        }
        out.extend_from_slice(&(comps as u32).to_le_bytes());
        for p in 0..points {
            let v = map.map_or(p, |m| usize::from(m[p]));
            for c in 0..comps {
                let at = (v * comps + c) * size;
                let b = data.get(at..at + size).ok_or("Draco attribute data is shorter than its values")?;
                let x = match t {
                    C::I8 => b[0] as i8 as f32,
                    C::U8 => b[0] as f32,
                    C::I16 => i16::from_le_bytes([b[0], b[1]]) as f32,
                    C::U16 => u16::from_le_bytes([b[0], b[1]]) as f32,
                    C::I32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
                    C::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
                    _ => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
                };
                out.extend_from_slice(&x.to_le_bytes());
            }
        }
    }
    for f in &mesh.faces {
        for p in f {
            out.extend_from_slice(&(usize::from(*p) as u32).to_le_bytes());
        }
    }
    Ok(out)
}

/// This executable, when it is trisect (its file name starts with `trisect`): the only
/// program that knows [`CHILD_COMMAND`].
pub(super) fn this_trisect() -> Result<std::path::PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot find trisect to decode Draco: {e}"))?;
    let name = exe.file_name().and_then(|n| n.to_str()).unwrap_or("");
    if name.starts_with("trisect") {
        Ok(exe)
    } else {
        Err(format!(
            "{DRACO}: decoding needs the trisect binary (this program is '{}'; see LoadOptions::draco_helper)",
            crate::safe::safe(name)
        ))
    }
}

/// Decodes `stream` in a child process (`helper`, run as `helper __decode-draco`), allowed
/// `budget` bytes of memory beyond its own; `expected` is (points, faces, components per
/// attribute) as the accessors declare them, which the output must match exactly.
pub(super) fn decode_in_child(
    helper: &Path,
    stream: &[u8],
    ids: &[usize],
    budget: u64,
    expected: (usize, usize, &[usize]),
) -> Result<Decoded, String> {
    let limit = CHILD_BASE_MEMORY.saturating_add(budget);
    let mut child = Command::new(helper)
        .arg(CHILD_COMMAND)
        .arg("--limit")
        .arg(limit.to_string())
        .args(ids.iter().map(|i| i.to_string()))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start the Draco decoder ({}): {e}", helper.display()))?;
    let mut stdin = child.stdin.take().expect("piped");
    let (points, faces, comps) = expected;
    let want = 12 + comps.iter().map(|c| 4 + 4 * c * points).sum::<usize>() + 12 * faces;
    let mut out = Vec::new();
    let mut stdout = child.stdout.take().expect("piped");
    let mut err = String::new();
    // The stream goes in from a thread (dropping stdin when written, so the child sees its
    // end) while this one reads what comes out.
    let (read, status) = std::thread::scope(|scope| {
        scope.spawn(move || {
            let _ = stdin.write_all(stream);
        });
        let read = (&mut stdout).take(want as u64 + 1).read_to_end(&mut out);
        if let Some(mut e) = child.stderr.take() {
            let _ = (&mut e).take(400).read_to_string(&mut err);
        }
        (read, child.wait())
    });
    let status = status.map_err(|e| format!("the Draco decoder: {e}"))?;
    read.map_err(|e| format!("the Draco decoder: {e}"))?;
    if !status.success() {
        let why = crate::safe::kept(err.lines().next().unwrap_or("").trim().to_string());
        return Err(match status.code() {
            Some(3) if !why.is_empty() => why,
            // Killed: by its memory limit (an allocation failure aborts) or its CPU limit.
            _ => {
                let said = if why.is_empty() { String::new() } else { format!("; it said: {why}") };
                format!(
                    "the stream asks for more than the {} MiB and {CHILD_CPU_SECONDS} s of CPU its decoding may use (the decoder was stopped: {status}{said})",
                    limit >> 20
                )
            }
        });
    }
    parse(&out, ids.len(), expected)
}

/// The child's output, checked against what the accessors declare.
fn parse(
    b: &[u8],
    n_attrs: usize,
    (points, faces, comps): (usize, usize, &[usize]),
) -> Result<Decoded, String> {
    let u32_at = |at: usize| b.get(at..at + 4).map(|x| u32::from_le_bytes([x[0], x[1], x[2], x[3]]) as usize);
    if b.get(..4) != Some(&MAGIC[..]) {
        return Err("the Draco decoder gave no result".into());
    }
    let (p, f) = (u32_at(4).unwrap_or(0), u32_at(8).unwrap_or(0));
    if p != points || f != faces {
        return Err(format!(
            "the Draco stream decodes to {p} points and {f} triangles, but the accessors declare {points} and {faces}"
        ));
    }
    let mut at = 12;
    let mut attributes = Vec::with_capacity(n_attrs);
    for &want in comps.iter().take(n_attrs) {
        let c = u32_at(at).ok_or("the Draco decoder's output is short")?;
        if c != want {
            return Err(format!("a Draco attribute decodes to {c} components where its accessor has {want}"));
        }
        at += 4;
        let n = c * points;
        let bytes = b.get(at..at + 4 * n).ok_or("the Draco decoder's output is short")?;
        attributes
            .push((c, bytes.chunks_exact(4).map(|x| f32::from_le_bytes([x[0], x[1], x[2], x[3]])).collect()));
        at += 4 * n;
    }
    let bytes = b.get(at..at + 12 * faces).ok_or("the Draco decoder's output is short")?;
    if b.len() != at + 12 * faces {
        return Err("the Draco decoder's output is longer than declared".into());
    }
    let idx: Vec<u32> = bytes.chunks_exact(4).map(|x| u32::from_le_bytes([x[0], x[1], x[2], x[3]])).collect();
    let faces = idx.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
    Ok(Decoded { points, attributes, faces })
}

/// The extension of a primitive: its bufferView and `(attribute name, Draco id)` pairs.
pub(super) fn extension(prim: &json::mesh::Primitive) -> Option<(usize, Vec<(String, usize)>)> {
    let ext = prim.extensions.as_ref()?.others.get(DRACO)?;
    let view = ext.get("bufferView")?.as_u64()? as usize;
    let attrs = ext
        .get("attributes")?
        .as_object()?
        .iter()
        .filter_map(|(k, v)| Some((k.clone(), v.as_u64()? as usize)))
        .collect();
    Some((view, attrs))
}

/// Decodes primitive `(mesh, p)` and points its accessors at the decoded data: a new
/// buffer (pushed to `root.buffers` and `buffers`) with one view per attribute and one for
/// the indices, each attribute accessor made plain f32 (the indices keep their type).
/// Returns the new views.
#[allow(clippy::too_many_arguments)]
pub(super) fn decode_primitive(
    root: &mut Root,
    buffers: &mut Vec<Option<BufferData<'_>>>,
    stream: &[u8],
    (mesh, p): (usize, usize),
    helper: &Path,
    budget: u64,
    patched: &mut [bool],
) -> Result<Vec<usize>, String> {
    let here = format!("meshes[{mesh}].primitives[{p}]");
    let prim = &root.meshes[mesh].primitives[p];
    let (_, attrs) = extension(prim).ok_or_else(|| format!("{here}.extensions.{DRACO} is malformed"))?;
    let indices =
        prim.indices.map(|i| i.value()).ok_or_else(|| format!("{here}: a Draco primitive needs indices"))?;
    // The attributes the primitive lists that the stream carries.
    let mut wanted = Vec::new();
    for (name, id) in &attrs {
        if let Some(a) = attribute_by_name(prim, name) {
            wanted.push((a, *id, name.clone()));
        }
    }
    let pos = super::info::position_accessor(prim).ok_or_else(|| format!("{here}: no POSITION"))?;
    if !wanted.iter().any(|(a, _, _)| *a == pos) {
        return Err(format!("{here}.extensions.{DRACO}.attributes has no POSITION"));
    }
    let acc =
        |a: usize| root.accessors.get(a).ok_or_else(|| format!("{here}: accessors[{a}] does not exist"));
    let points = acc(pos)?.count.0 as usize;
    let faces = acc(indices)?.count.0 as usize / 3;
    let mut comps = Vec::new();
    for (a, _, name) in &wanted {
        let l =
            crate::scene::accessor::layout(root, *a).map_err(|e| format!("{here}.attributes.{name}: {e}"))?;
        if l.count != points || l.columns != 1 {
            return Err(format!("{here}.attributes.{name}: accessors[{a}] must have {points} elements"));
        }
        comps.push(l.dims);
    }
    let ids: Vec<usize> = wanted.iter().map(|w| w.1).collect();
    let decoded = decode_in_child(helper, stream, &ids, budget, (points, faces, &comps))
        .map_err(|e| format!("{here}: {DRACO}: {e}"))?;
    // One buffer: the attributes, then the indices.
    let mut data = Vec::new();
    let mut spans = Vec::new();
    for (_, values) in &decoded.attributes {
        let start = data.len();
        data.extend(values.iter().flat_map(|v| v.to_le_bytes()));
        spans.push((start, data.len() - start));
    }
    // The indices keep their declared component type (what `inspect` shows).
    let index_type = match root.accessors[indices].component_type {
        Checked::Valid(GenericComponentType(t @ (ComponentType::U8 | ComponentType::U16))) => t,
        _ => ComponentType::U32,
    };
    let limit = match index_type {
        ComponentType::U8 => u8::MAX as u32,
        ComponentType::U16 => u16::MAX as u32,
        _ => u32::MAX,
    };
    let istart = data.len();
    for &i in decoded.faces.iter().flatten() {
        if i > limit {
            return Err(format!("{here}: {DRACO}: index {i} does not fit the indices' component type"));
        }
        match index_type {
            ComponentType::U8 => data.push(i as u8),
            ComponentType::U16 => data.extend((i as u16).to_le_bytes()),
            _ => data.extend(i.to_le_bytes()),
        }
    }
    spans.push((istart, data.len() - istart));
    let buffer = root.buffers.len();
    root.buffers.push(json::Buffer {
        byte_length: USize64(data.len() as u64),
        name: None,
        uri: None,
        extensions: None,
        extras: Default::default(),
    });
    buffers.push(Some(BufferData::Owned(data)));
    let mut views = Vec::new();
    let targets: Vec<(usize, ComponentType)> =
        wanted.iter().map(|w| (w.0, ComponentType::F32)).chain([(indices, index_type)]).collect();
    for ((a, component), (start, len)) in targets.into_iter().zip(spans) {
        if patched.get(a).copied().unwrap_or(false) {
            return Err(format!("{here}: accessors[{a}] is also used by another Draco primitive"));
        }
        let v = root.buffer_views.len();
        root.buffer_views.push(json::buffer::View {
            buffer: Index::new(buffer as u32),
            byte_length: USize64(len as u64),
            byte_offset: Some(USize64(start as u64)),
            byte_stride: None,
            name: None,
            target: None,
            extensions: None,
            extras: Default::default(),
        });
        let acc = &mut root.accessors[a];
        acc.buffer_view = Some(Index::new(v as u32));
        acc.byte_offset = None;
        acc.component_type = Checked::Valid(GenericComponentType(component));
        acc.normalized = false;
        acc.sparse = None;
        if let Some(m) = patched.get_mut(a) {
            *m = true;
        }
        views.push(v);
    }
    Ok(views)
}
