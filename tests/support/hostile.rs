//! Generators of small hostile files (#19): each a few hundred bytes to a few megabytes that
//! once made the loader, the BVH build or `inspect` run for hours or ask for gigabytes. They
//! are written at test time, not kept in the repository.

use base64::Engine as _;
use serde_json::{Value, json};

/// A hostile file and what trisect must do with it.
pub struct Hostile {
    /// File name (`.gltf` or `.glb`).
    pub name: &'static str,
    pub bytes: Vec<u8>,
    /// `Ok(triangles)`, or `Err(part of the one-line message)`.
    pub expect: Result<usize, &'static str>,
}

fn data_uri(bytes: &[u8]) -> String {
    format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}

fn f32s(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// A GLB container of `json` and `bin`.
pub fn glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut j = serde_json::to_vec(json).unwrap();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut b = bin.to_vec();
    while !b.len().is_multiple_of(4) {
        b.push(0);
    }
    let total = 12 + 8 + j.len() + 8 + b.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&j);
    out.extend_from_slice(&(b.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&b);
    out
}

fn one_triangle() -> Vec<u8> {
    f32s(&[-1.0, -1.0, 0.0, 1.0, -1.0, 0.0, 0.0, 1.0, 0.0])
}

/// The files, by behaviour.
pub fn files() -> Vec<Hostile> {
    let mut out = Vec::new();

    // 218 bytes: a million zero positions (no bufferView: all zeros by the glTF spec), every
    // triangle degenerate. It once never finished (PLOC on identical boxes is quadratic).
    let zeros = |count: u64| {
        json!({"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
               "nodes": [{"mesh": 0}], "accessors": [{"componentType": 5126, "count": count, "type": "VEC3"}]})
    };
    out.push(Hostile {
        name: "zeros_1m.gltf",
        bytes: serde_json::to_vec(&zeros((1 << 20) - 1)).unwrap(),
        expect: Err("its load would need 28 MiB, more than the 16 MiB such a file may use"),
    });
    out.push(Hostile {
        name: "zeros_500k.gltf",
        bytes: serde_json::to_vec(&zeros(1 << 19)).unwrap(),
        expect: Ok((1 << 19) / 3),
    });

    // The same three indices a million times: a million identical triangles.
    let n = 1 << 20;
    let idx: Vec<u8> = (0..3 * n).flat_map(|i| ((i % 3) as u16).to_le_bytes()).collect();
    let mut bin = one_triangle();
    bin.extend_from_slice(&idx);
    out.push(Hostile {
        name: "same_indices_1m.glb",
        bytes: glb(
            &json!({"asset": {"version": "2.0"},
                "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}], "nodes": [{"mesh": 0}],
                "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
                              {"bufferView": 1, "componentType": 5123, "count": 3 * n, "type": "SCALAR"}],
                "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6 * n}],
                "buffers": [{"byteLength": bin.len()}]}),
            &bin,
        ),
        expect: Ok(n),
    });

    // One triangle instanced by 100,000 nodes.
    let nodes: Vec<Value> = (0..100_000).map(|_| json!({"mesh": 0})).collect();
    out.push(Hostile {
        name: "instanced_100k.gltf",
        bytes: serde_json::to_vec(&json!({"asset": {"version": "2.0"},
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "nodes": nodes,
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
            "bufferViews": [{"buffer": 0, "byteLength": 36}],
            "buffers": [{"byteLength": 36, "uri": data_uri(&one_triangle())}]}))
        .unwrap(),
        expect: Ok(100_000),
    });

    // One triangle drawn by EXT_mesh_gpu_instancing 50,000 times, then a billion times, from
    // a translation accessor without a bufferView (all zeros): the instances are counted as
    // nodes are, before anything is allocated.
    let gpu = |count: u64| {
        serde_json::to_vec(&json!({"asset": {"version": "2.0"}, "extensionsUsed": ["EXT_mesh_gpu_instancing"],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
            "nodes": [{"mesh": 0, "extensions": {"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": 1}}}}],
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
                          {"componentType": 5126, "count": count, "type": "VEC3"}],
            "bufferViews": [{"buffer": 0, "byteLength": 36}],
            "buffers": [{"byteLength": 36, "uri": data_uri(&one_triangle())}]}))
        .unwrap()
    };
    out.push(Hostile { name: "gpu_instanced_50k.gltf", bytes: gpu(50_000), expect: Ok(50_000) });
    out.push(Hostile {
        name: "gpu_instanced_1g.gltf",
        bytes: gpu(1 << 30),
        expect: Err("the scene expands to 1,073,741,824 world triangles"),
    });

    // 100,000 POINTS primitives: a warning each once made the load quadratic.
    let prims: Vec<Value> = (0..100_000).map(|_| json!({"attributes": {"POSITION": 0}, "mode": 0})).collect();
    out.push(Hostile {
        name: "points_100k.gltf",
        bytes: serde_json::to_vec(&json!({"asset": {"version": "2.0"}, "meshes": [{"primitives": prims}],
            "nodes": [{"mesh": 0}],
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
            "bufferViews": [{"buffer": 0, "byteLength": 36}],
            "buffers": [{"byteLength": 36, "uri": data_uri(&one_triangle())}]}))
        .unwrap(),
        expect: Ok(0),
    });

    // 10,000 nodes × a mesh of 10,000 one-triangle primitives: 100 million triangles from
    // 600 KB, whose plan list alone once asked for 6.7 GB.
    let prims: Vec<Value> = (0..10_000).map(|_| json!({"attributes": {"POSITION": 0}})).collect();
    let nodes: Vec<Value> = (0..10_000).map(|_| json!({"mesh": 0})).collect();
    out.push(Hostile {
        name: "plans_100m.gltf",
        bytes: serde_json::to_vec(&json!({"asset": {"version": "2.0"}, "meshes": [{"primitives": prims}],
            "nodes": nodes,
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
            "bufferViews": [{"buffer": 0, "byteLength": 36}],
            "buffers": [{"byteLength": 36, "uri": data_uri(&one_triangle())}]}))
        .unwrap(),
        expect: Err("the scene expands to 100,000,000 world triangles"),
    });

    // A sparse accessor without a bufferView: 1024 zeros per sparse element (400 KB of
    // sparse data once made 2.7 GB of vertices).
    let k = 30_000u64;
    let mut bin: Vec<u8> = (0..k as u32).flat_map(|i| (i * 1024).to_le_bytes()).collect();
    bin.extend(f32s(&vec![1.0; 3 * k as usize]));
    out.push(Hostile {
        name: "sparse_zeros.glb",
        bytes: glb(
            &json!({"asset": {"version": "2.0"},
                "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "nodes": [{"mesh": 0}],
                "accessors": [{"componentType": 5126, "count": k * 1024, "type": "VEC3",
                    "sparse": {"count": k, "indices": {"bufferView": 0, "componentType": 5125},
                               "values": {"bufferView": 1}}}],
                "bufferViews": [{"buffer": 0, "byteLength": 4 * k}, {"buffer": 0, "byteOffset": 4 * k, "byteLength": 12 * k}],
                "buffers": [{"byteLength": bin.len()}]}),
            &bin,
        ),
        expect: Err("its load would need 820 MiB, more than the 45 MiB"),
    });

    // 50 meshopt views decoding the same compressed bytes, each as far as the decoder's
    // ratio check allows.
    let count = 60_000usize;
    let verts: Vec<[f32; 4]> = (0..count).map(|i| [i as f32, 0.0, 0.0, 0.0]).collect();
    let encoded = meshopt::encode_vertex_buffer(&verts).unwrap();
    let views: Vec<Value> = (0..50)
        .map(|_| {
            json!({"buffer": 1, "byteLength": 16 * count, "byteStride": 16, "extensions": {"EXT_meshopt_compression":
                {"buffer": 0, "byteLength": encoded.len(), "byteStride": 16, "count": count, "mode": "ATTRIBUTES"}}})
        })
        .collect();
    let accessors: Vec<Value> = (0..50)
        .map(|v| json!({"bufferView": v, "componentType": 5126, "count": count, "type": "VEC3"}))
        .collect();
    let prims: Vec<Value> = (0..50).map(|a| json!({"attributes": {"POSITION": a}})).collect();
    out.push(Hostile {
        name: "meshopt_50_views.glb",
        bytes: glb(
            &json!({"asset": {"version": "2.0"}, "extensionsUsed": ["EXT_meshopt_compression"],
                "meshes": [{"primitives": prims}], "nodes": [{"mesh": 0}], "accessors": accessors,
                "bufferViews": views, "buffers": [{"byteLength": encoded.len()}, {"byteLength": 16 * count}]}),
            &encoded,
        ),
        expect: Err("bytes decoded from compressed views, from"),
    });

    // 2,000 morph targets (zeros without a bufferView) with weights, on 100,000 vertices,
    // instanced 10 times: 2 billion vertex updates from 1.2 MB.
    let v = 100_000u64;
    let positions = f32s(&(0..3 * v).map(|i| i as f32).collect::<Vec<_>>());
    let mut accessors = vec![json!({"bufferView": 0, "componentType": 5126, "count": v, "type": "VEC3"})];
    accessors.extend((0..2000).map(|_| json!({"componentType": 5126, "count": v, "type": "VEC3"})));
    let targets: Vec<Value> = (1..=2000).map(|a| json!({"POSITION": a})).collect();
    let nodes: Vec<Value> = (0..10).map(|_| json!({"mesh": 0})).collect();
    out.push(Hostile {
        name: "morph_2000.glb",
        bytes: glb(
            &json!({"asset": {"version": "2.0"},
                "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "targets": targets}], "weights": vec![0.5; 2000]}],
                "nodes": nodes, "accessors": accessors,
                "bufferViews": [{"buffer": 0, "byteLength": positions.len()}],
                "buffers": [{"byteLength": positions.len()}]}),
            &positions,
        ),
        expect: Err("morph targets ask for 2,000,000,000 vertex updates"),
    });

    out
}

/// A chain of `depth` nodes, each the child of the one before, the last with a mesh.
pub fn deep_chain(depth: usize) -> Vec<u8> {
    let mut nodes: Vec<Value> = (0..depth).map(|i| json!({"children": [i + 1]})).collect();
    nodes.push(json!({"mesh": 0}));
    serde_json::to_vec(&json!({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "nodes": nodes,
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [{"byteLength": 36, "uri": data_uri(&one_triangle())}]}))
    .unwrap()
}
