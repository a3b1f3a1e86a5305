//! The work budget against the real allocation: a GLB built from the fuzzer's structured
//! input (views plain, strided or meshopt; accessors with and without views, sparse; meshes
//! of every mode with morph targets and skins; nodes instancing them) is first counted the
//! way the loader counts before allocating (`scene::load::predict`), then loaded under a
//! counting allocator. The prediction must bound the load:
//! - the load's peak heap is within a small factor of the predicted bytes, plus the parsed
//!   JSON (2 KiB per object) and a fixed slack;
//! - a loaded scene has no more triangles and vertices than predicted, and the prediction is
//!   not wildly above what was loaded (a budget that overestimates refuses good files);
//! - a file the prediction refuses is refused by the load with the same message.
#![no_main]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use serde_json::{Value, json};
use trisect::scene::source::Origin;
use trisect::scene::{self, LoadOptions};

struct Counting;

static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = CURRENT.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        CURRENT.fetch_sub(layout.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size >= layout.size() {
                let now =
                    CURRENT.fetch_add(new_size - layout.size(), Ordering::Relaxed) + new_size - layout.size();
                PEAK.fetch_max(now, Ordering::Relaxed);
            } else {
                CURRENT.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// Peak heap above what was live when `f` started.
fn peak_of<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let base = CURRENT.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let out = f();
    (out, PEAK.load(Ordering::Relaxed).saturating_sub(base))
}

#[derive(Arbitrary, Debug)]
struct Input {
    bin_len: u16,
    fill: u8,
    views: Vec<View>,
    accessors: Vec<Acc>,
    meshes: Vec<Mesh>,
    nodes: Vec<Node>,
    skins: Vec<Skin>,
    roots: Vec<u8>,
}

#[derive(Arbitrary, Debug)]
struct View {
    offset: u16,
    length: u16,
    stride: Option<u8>,
    meshopt: Option<Meshopt>,
}

#[derive(Arbitrary, Debug)]
struct Meshopt {
    count: u32,
    stride: u8,
    mode: u8,
    filter: u8,
}

/// An accessor: by default a small float VEC3 count (what POSITION needs); a few carry another
/// type, a huge count or sparse substitution.
#[derive(Arbitrary, Debug)]
struct Acc {
    view: Option<u8>,
    offset: u8,
    count: u8,
    huge: Option<u32>,
    component: Option<u8>,
    kind: Option<u8>,
    normalized: bool,
    sparse: Option<Sparse>,
}

#[derive(Arbitrary, Debug)]
struct Sparse {
    count: u16,
    indices_view: u8,
    indices_component: u8,
    values_view: u8,
}

#[derive(Arbitrary, Debug)]
struct Mesh {
    primitives: Vec<Prim>,
    weights: Vec<i8>,
}

#[derive(Arbitrary, Debug)]
struct Prim {
    position: u8,
    indices: Option<u8>,
    mode: u8,
    targets: Vec<u8>,
    joints: Option<(u8, u8)>,
}

#[derive(Arbitrary, Debug)]
struct Node {
    mesh: Option<u8>,
    skin: Option<u8>,
    children: Vec<u8>,
    scale: i8,
    weights: Vec<i8>,
}

#[derive(Arbitrary, Debug)]
struct Skin {
    joints: Vec<u8>,
    inverse_bind: Option<u8>,
}

const COMPONENTS: [u32; 6] = [5120, 5121, 5122, 5123, 5125, 5126];
const KINDS: [&str; 7] = ["SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"];

fn pick<T: Copy>(xs: &[T], i: u8) -> T {
    xs[i as usize % xs.len()]
}

/// The BIN chunk: small floats in its first half, small integers in its second, so that many
/// files are valid.
fn bin(len: usize, fill: u8) -> Vec<u8> {
    let mut out = Vec::with_capacity(len + 3);
    let mut i = 0u32;
    while out.len() < len {
        if out.len() < len / 2 {
            let v = ((i.wrapping_mul(fill as u32 | 1)) % 7) as f32 - 3.0;
            out.extend_from_slice(&v.to_le_bytes());
        } else {
            out.extend_from_slice(&((i.wrapping_mul(fill as u32 | 1) % 5) as u16).to_le_bytes());
        }
        i += 1;
    }
    out.truncate(len);
    while out.len() % 4 != 0 {
        out.push(0);
    }
    out
}

fn gltf(input: &Input) -> (Value, Vec<u8>) {
    let bin = bin(input.bin_len as usize % 4096 + 36, input.fill);
    // Each list the input leaves empty gets one plain element, so that most inputs are a
    // variation of a valid file (one view, one VEC3 accessor, one triangle mesh, one node).
    let mut views: Vec<Value> = input
        .views
        .iter()
        .take(8)
        .map(|v| {
            let mut view = json!({
                "buffer": 0,
                "byteOffset": v.offset as usize % (bin.len() + 8),
                "byteLength": v.length as usize % (bin.len() + 8),
            });
            if let Some(s) = v.stride {
                view["byteStride"] = json!(4 + (s as usize % 60) / 4 * 4);
            }
            if let Some(m) = &v.meshopt {
                view["extensions"] = json!({ "EXT_meshopt_compression": {
                    "buffer": 0,
                    "byteOffset": v.offset as usize % (bin.len() + 8),
                    "byteLength": v.length as usize % (bin.len() + 8),
                    "byteStride": 1 + m.stride as usize % 64,
                    "count": m.count % (1 << 22),
                    "mode": pick(&["ATTRIBUTES", "TRIANGLES", "INDICES", "BOGUS"], m.mode),
                    "filter": pick(&["NONE", "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL"], m.filter),
                }});
            }
            view
        })
        .collect();
    if views.is_empty() {
        views.push(json!({ "buffer": 0, "byteLength": bin.len() / 2 }));
    }
    let mut accessors: Vec<Value> = input
        .accessors
        .iter()
        .take(12)
        .map(|a| {
            let component = a.component.map(|c| pick(&COMPONENTS, c)).unwrap_or(5126);
            let mut acc = json!({
                "componentType": component,
                "type": a.kind.map(|k| pick(&KINDS, k)).unwrap_or("VEC3"),
                "count": a.huge.map(|h| h % (1 << 24)).unwrap_or(a.count as u32 + 1),
                "normalized": a.normalized && component != 5126,
            });
            if let Some(v) = a.view {
                acc["bufferView"] = json!(v as usize % views.len().max(1));
                acc["byteOffset"] = json!(a.offset as usize / 4 * 4);
            }
            if let Some(s) = &a.sparse {
                acc["sparse"] = json!({
                    "count": s.count % 4096 + 1,
                    "indices": { "bufferView": s.indices_view as usize % views.len().max(1),
                                 "componentType": pick(&[5121, 5123, 5125], s.indices_component) },
                    "values": { "bufferView": s.values_view as usize % views.len().max(1) },
                });
            }
            acc
        })
        .collect();
    if accessors.is_empty() {
        accessors.push(json!({ "bufferView": 0, "componentType": 5126, "type": "VEC3", "count": 3 }));
    }
    let n_acc = accessors.len();
    let mut meshes: Vec<Value> = input
        .meshes
        .iter()
        .take(6)
        .map(|m| {
            let prims: Vec<Value> = m
                .primitives
                .iter()
                .take(4)
                .map(|p| {
                    let mut attrs = json!({ "POSITION": p.position as usize % n_acc });
                    if let Some((j, w)) = p.joints {
                        attrs["JOINTS_0"] = json!(j as usize % n_acc);
                        attrs["WEIGHTS_0"] = json!(w as usize % n_acc);
                    }
                    let mut prim =
                        json!({ "attributes": attrs, "mode": if p.mode < 160 { 4 } else { p.mode % 7 } });
                    if let Some(i) = p.indices {
                        prim["indices"] = json!(i as usize % n_acc);
                    }
                    if !p.targets.is_empty() {
                        let t: Vec<Value> = p
                            .targets
                            .iter()
                            .take(8)
                            .map(|t| json!({ "POSITION": *t as usize % n_acc }))
                            .collect();
                        prim["targets"] = Value::Array(t);
                    }
                    prim
                })
                .collect();
            let mut mesh = json!({ "primitives": prims });
            if !m.weights.is_empty() {
                mesh["weights"] =
                    json!(m.weights.iter().take(8).map(|w| *w as f64 / 64.0).collect::<Vec<_>>());
            }
            mesh
        })
        .collect();
    if meshes.is_empty() {
        meshes.push(json!({ "primitives": [{ "attributes": { "POSITION": 0 } }] }));
    }
    let n_nodes = input.nodes.len().clamp(1, 24);
    let mut nodes: Vec<Value> = input
        .nodes
        .iter()
        .take(24)
        .enumerate()
        .map(|(i, n)| {
            let mut node = json!({});
            if let Some(m) = n.mesh
                && !meshes.is_empty()
            {
                node["mesh"] = json!(m as usize % meshes.len());
            }
            if let Some(s) = n.skin
                && !input.skins.is_empty()
            {
                node["skin"] = json!(s as usize % input.skins.len().min(4));
            }
            if !n.children.is_empty() {
                // Mostly forward links (a tree or a DAG); a link back (a cycle) now and then.
                let kids: Vec<usize> = n
                    .children
                    .iter()
                    .take(4)
                    .filter_map(|c| match c % 16 {
                        0 => Some(*c as usize % n_nodes),
                        _ if i + 1 < n_nodes => Some(i + 1 + *c as usize % (n_nodes - i - 1)),
                        _ => None,
                    })
                    .collect();
                node["children"] = json!(kids);
            }
            if n.scale != 0 {
                let s = n.scale as f64 / 16.0;
                node["scale"] = json!([s, s, s]);
            }
            if !n.weights.is_empty() {
                node["weights"] =
                    json!(n.weights.iter().take(8).map(|w| *w as f64 / 64.0).collect::<Vec<_>>());
            }
            node
        })
        .collect();
    if nodes.is_empty() {
        nodes.push(json!({ "mesh": 0 }));
    }
    let skins: Vec<Value> = input
        .skins
        .iter()
        .take(4)
        .map(|s| {
            let mut skin = json!({ "joints": s.joints.iter().take(8).map(|j| *j as usize % n_nodes.max(1)).collect::<Vec<_>>() });
            if let Some(i) = s.inverse_bind {
                skin["inverseBindMatrices"] = json!(i as usize % n_acc);
            }
            skin
        })
        .collect();
    let mut root = json!({
        "asset": { "version": "2.0" },
        "extensionsUsed": ["EXT_meshopt_compression", "KHR_mesh_quantization"],
        "buffers": [{ "byteLength": bin.len() }],
        "bufferViews": views,
        "accessors": accessors,
        "meshes": meshes,
        "nodes": nodes,
    });
    if !skins.is_empty() && n_nodes > 0 {
        root["skins"] = Value::Array(skins);
    }
    if !input.roots.is_empty() && n_nodes > 0 {
        let roots: Vec<usize> = input.roots.iter().take(8).map(|r| *r as usize % n_nodes).collect();
        root["scenes"] = json!([{ "nodes": roots }]);
        root["scene"] = json!(0);
    }
    (root, bin)
}

fn glb(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let mut j = json.to_vec();
    while j.len() % 4 != 0 {
        j.push(b' ');
    }
    let total = 12 + 8 + j.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&j);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(bin);
    out
}

/// Bytes of the world arrays and records a scene holds.
fn held(s: &scene::Scene) -> u64 {
    (s.triangles.len() * 12 + s.vertices.len() * 24 + s.primitives.len() * 96) as u64
}

fuzz_target!(|input: Input| {
    let (root, bin) = gltf(&input);
    let text = serde_json::to_vec(&root).expect("serializable");
    let objects = text.iter().filter(|&&b| b == b'{').count() as u64;
    let bytes = glb(&text, &bin);
    let origin = || Origin { name: "fuzz.glb".into(), dir: None };
    let opts = LoadOptions::default();
    let predicted = scene::predict(origin(), bytes.clone(), &opts);
    let (loaded, peak) = peak_of(|| scene::load_bytes(origin(), bytes.clone(), &opts));
    let peak = peak as u64;
    // What parsing the JSON and holding the file's data cost, whatever the geometry.
    let overhead = 2048 * objects + 4 * bytes.len() as u64 + (1 << 20);
    if std::env::var_os("BUDGET_STATS").is_some() {
        static MAX_PEAK: AtomicUsize = AtomicUsize::new(0);
        static MAX_PEAK_PREDICTED: AtomicUsize = AtomicUsize::new(0);
        if let Ok((work, _)) = &predicted {
            let above = peak.saturating_sub(2048 * objects + 4 * bytes.len() as u64) as usize;
            if above > MAX_PEAK.load(Ordering::Relaxed) {
                MAX_PEAK.store(above, Ordering::Relaxed);
                MAX_PEAK_PREDICTED.store(work.load_bytes() as usize, Ordering::Relaxed);
            }
        }
        static SEEN: [AtomicUsize; 4] = [const { AtomicUsize::new(0) }; 4];
        let k = match (&predicted, &loaded) {
            (Ok(_), Ok(s)) if !s.triangles.is_empty() => 0,
            (Ok(_), Ok(_)) => 1,
            (Ok(_), Err(_)) => 2,
            _ => 3,
        };
        let n = SEEN[k].fetch_add(1, Ordering::Relaxed);
        if n.is_power_of_two() {
            let c: Vec<usize> = SEEN.iter().map(|a| a.load(Ordering::Relaxed)).collect();
            eprintln!(
                "budget: loaded with triangles {}, empty {}, refused reading {}, refused counting {}; \
                 largest peak above the JSON's cost {} B (predicted {} B)",
                c[0],
                c[1],
                c[2],
                c[3],
                MAX_PEAK.load(Ordering::Relaxed),
                MAX_PEAK_PREDICTED.load(Ordering::Relaxed)
            );
            if let Err(e) = &loaded {
                eprintln!("  e.g. {e}");
            }
        }
    }
    match (predicted, loaded) {
        (Ok((work, _data)), Ok(s)) => {
            assert!(s.triangles.len() as u64 <= work.triangles, "{} > {:?}", s.triangles.len(), work);
            assert!(s.vertices.len() as u64 <= work.vertices, "{} > {:?}", s.vertices.len(), work);
            assert!(peak <= 2 * work.load_bytes() + overhead, "peak {peak} for {work:?}, {objects} objects");
            // Tight: the load made most of what was counted.
            assert!(
                work.load_bytes() <= 4 * held(&s) + work.decoded + (1 << 16),
                "predicted {} for {} held: {work:?}",
                work.load_bytes(),
                held(&s)
            );
        }
        (Ok((work, _)), Err(_)) => {
            // Refused while reading the data: it never allocates beyond the prediction.
            assert!(peak <= 2 * work.load_bytes() + overhead, "peak {peak} for {work:?}, {objects} objects");
        }
        (Err(p), Err(l)) => {
            assert_eq!(p.to_string(), l.to_string());
            assert!(peak <= overhead, "refused before the geometry, yet peak {peak}");
        }
        (Err(p), Ok(_)) => panic!("predicted a refusal ({p}) but the load succeeded"),
    }
});
