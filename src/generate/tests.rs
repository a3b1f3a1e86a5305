//! Tests of the generators, the glTF encoding and the atomic writes.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use base64::Engine as _;

use super::*;

/// A fresh directory under the system temp dir, removed again on drop.
struct TestDir(PathBuf);

impl TestDir {
    fn new(label: &str) -> Self {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("trisect-gen-{label}-{}-{n}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).expect("create test dir");
        TestDir(dir)
    }

    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// Names of all entries, sorted.
    fn entries(&self) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(&self.0)
            .expect("read test dir")
            .map(|e| e.expect("dir entry").file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }
}

impl Drop for TestDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

fn only_mesh(kind: &GenKind) -> GenMesh {
    let scene = generate(kind).expect("generate");
    assert_eq!(scene.meshes.len(), 1);
    scene.meshes.into_iter().next().expect("one mesh")
}

fn triangles(mesh: &GenMesh) -> impl Iterator<Item = [[f64; 3]; 3]> + '_ {
    mesh.indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]].map(|i| mesh.positions[i as usize].map(f64::from)))
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Unnormalised normal `(b - a) x (c - a)`: counter-clockwise winding points it at the viewer.
fn normal([a, b, c]: [[f64; 3]; 3]) -> [f64; 3] {
    cross(sub(b, a), sub(c, a))
}

fn centroid([a, b, c]: [[f64; 3]; 3]) -> [f64; 3] {
    [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0, (a[2] + b[2] + c[2]) / 3.0]
}

/// Uses of each undirected edge, and whether any directed edge occurs twice.
fn edge_uses(mesh: &GenMesh) -> (BTreeMap<(u32, u32), u32>, bool) {
    let mut undirected = BTreeMap::new();
    let mut directed = BTreeMap::new();
    for t in mesh.indices.chunks_exact(3) {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            *undirected.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            *directed.entry((a, b)).or_insert(0u32) += 1;
        }
    }
    let repeated_directed = directed.values().any(|&n| n > 1);
    (undirected, repeated_directed)
}

fn assert_closed_and_outward(mesh: &GenMesh) {
    let (edges, repeated_directed) = edge_uses(mesh);
    assert!(edges.values().all(|&n| n == 2), "some edge is not shared by exactly two triangles");
    assert!(!repeated_directed, "inconsistent winding: a directed edge occurs twice");
    let faces = mesh.indices.len() / 3;
    let euler = mesh.positions.len() as i64 - edges.len() as i64 + faces as i64;
    assert_eq!(euler, 2, "not a closed genus-0 surface");
    for (t, tri) in triangles(mesh).enumerate() {
        let n = normal(tri);
        assert!(dot(n, centroid(tri)) > 0.0, "triangle {t} faces inwards");
    }
}

fn small_kinds() -> Vec<GenKind> {
    vec![
        GenKind::Assignment,
        GenKind::SharedEdge,
        GenKind::Cube,
        GenKind::Icosphere { subdivisions: 2, radius: 1.5 },
        GenKind::Terrain { cells: 6, extent: 4.0, seed: 7 },
        GenKind::Soup { count: 25, size: 0.1, seed: 3 },
        GenKind::Nested,
    ]
}

fn total_triangles(scene: &GenScene) -> usize {
    scene.meshes.iter().map(|m| m.indices.len() / 3).sum()
}

#[test]
fn triangle_and_vertex_counts_per_kind() {
    let cases: [(GenKind, usize, usize); 7] = [
        (GenKind::Assignment, 1, 3),
        (GenKind::SharedEdge, 2, 4),
        (GenKind::Cube, 12, 8),
        (GenKind::Icosphere { subdivisions: 3, radius: 1.0 }, 1280, 642),
        (GenKind::Terrain { cells: 7, extent: 2.0, seed: 1 }, 98, 64),
        (GenKind::Soup { count: 100, size: 0.05, seed: 1 }, 100, 300),
        (GenKind::Nested, 80 + 12, 42 + 8),
    ];
    for (kind, triangles, vertices) in cases {
        let scene = generate(&kind).expect("generate");
        assert_eq!(total_triangles(&scene), triangles, "{kind:?}");
        let v: usize = scene.meshes.iter().map(|m| m.positions.len()).sum();
        assert_eq!(v, vertices, "{kind:?}");
        for mesh in &scene.meshes {
            assert_eq!(mesh.indices.len() % 3, 0);
            assert!(mesh.indices.iter().all(|&i| (i as usize) < mesh.positions.len()));
        }
    }
    for s in 0..=5 {
        let mesh = only_mesh(&GenKind::Icosphere { subdivisions: s, radius: 1.0 });
        assert_eq!(mesh.indices.len() / 3, 20 << (2 * s));
        assert_eq!(mesh.positions.len(), (10 << (2 * s)) + 2);
    }
}

#[test]
fn assignment_and_shared_edge_are_exact() {
    let scene = generate(&GenKind::Assignment).expect("generate");
    assert_eq!(scene.meshes[0].name, "assignment_triangle");
    assert_eq!(scene.meshes[0].positions, vec![[-2.0, -2.0, 1.0], [2.0, -2.0, 1.0], [0.0, 2.0, 1.0]]);
    assert_eq!(scene.meshes[0].indices, vec![0, 1, 2]);
    assert_eq!(scene.nodes.len(), 1);
    assert_eq!(scene.nodes[0].name, "triangle");
    assert_eq!(scene.nodes[0].mesh, Some(0));
    assert_eq!(scene.roots, vec![0]);

    let scene = generate(&GenKind::SharedEdge).expect("generate");
    let mesh = &scene.meshes[0];
    assert_eq!(mesh.positions, vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]]);
    assert_eq!(mesh.indices, vec![0, 1, 2, 2, 1, 3]);
    assert_eq!(scene.nodes.len(), 1);
    // Both triangles face +z, i.e. they are consistently wound across the shared edge.
    assert!(triangles(mesh).all(|t| normal(t)[2] > 0.0));
}

#[test]
fn cube_is_closed_with_outward_winding() {
    let mesh = only_mesh(&GenKind::Cube);
    assert_eq!(mesh.positions.len(), 8);
    assert_eq!(mesh.indices.len(), 36);
    assert!(mesh.positions.iter().flatten().all(|&c| c == 0.5 || c == -0.5));
    let mut distinct = mesh.positions.clone();
    distinct.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
    distinct.dedup();
    assert_eq!(distinct.len(), 8);
    for tri in triangles(&mesh) {
        let n = normal(tri);
        // Each triangle is half a face: area 0.5, normal along one axis, pointing out.
        assert!((dot(n, n).sqrt() - 1.0).abs() < 1e-12, "cross product length is twice the area");
        assert_eq!(n.iter().filter(|c| c.abs() > 1e-12).count(), 1, "normal is axis-aligned");
    }
    assert_closed_and_outward(&mesh);
}

#[test]
fn icosphere_is_watertight_outward_and_on_the_sphere() {
    for s in 0..=4 {
        for radius in [1.0, 2.5] {
            let mesh = only_mesh(&GenKind::Icosphere { subdivisions: s, radius });
            assert_closed_and_outward(&mesh);
            for p in &mesh.positions {
                let p = p.map(f64::from);
                assert!((dot(p, p).sqrt() - radius).abs() < 1e-6, "vertex {p:?} off the sphere");
            }
            let mut distinct = mesh.positions.clone();
            distinct.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
            distinct.dedup();
            assert_eq!(distinct.len(), mesh.positions.len(), "duplicate vertex positions");
        }
    }
}

#[test]
fn terrain_grid_layout_winding_and_seeding() {
    let (cells, extent) = (5u32, 4.0);
    let mesh = only_mesh(&GenKind::Terrain { cells, extent, seed: 42 });
    let side = cells as usize + 1;
    assert_eq!(mesh.positions.len(), side * side);
    assert_eq!(mesh.positions[0][..2], [-2.0, -2.0]);
    assert_eq!(mesh.positions[side - 1][..2], [2.0, -2.0]);
    assert_eq!(mesh.positions[side * side - 1][..2], [2.0, 2.0]);
    // Vertex (i, j) = index j * side + i, with x = -extent/2 + i * extent / cells.
    let coord = |k: u32| (extent * (f64::from(k) / f64::from(cells)) - extent / 2.0) as f32;
    assert_eq!(mesh.positions[2 * side + 3][..2], [coord(3), coord(2)]);
    assert!((mesh.positions[2 * side + 3][0] - 0.4).abs() < 1e-6);
    // The first cell: a = 0, b = 1, c = side, d = side + 1.
    let (b, c, d) = (1, side as u32, side as u32 + 1);
    assert_eq!(mesh.indices[..6], [0, b, d, 0, d, c]);
    assert!(triangles(&mesh).all(|t| normal(t)[2] > 0.0), "terrain faces +z");
    let heights: Vec<f32> = mesh.positions.iter().map(|p| p[2]).collect();
    assert!(heights.iter().all(|z| z.abs() <= 0.2 * extent as f32), "heights stay within 20% of extent");
    assert!(heights.iter().any(|&z| z != heights[0]), "terrain is not flat");

    assert_eq!(mesh, only_mesh(&GenKind::Terrain { cells, extent, seed: 42 }));
    assert_ne!(mesh, only_mesh(&GenKind::Terrain { cells, extent, seed: 43 }));
}

#[test]
fn soup_stays_in_the_unit_cube_with_small_independent_triangles() {
    let size = 0.1;
    let mesh = only_mesh(&GenKind::Soup { count: 500, size, seed: 9 });
    assert_eq!(mesh.indices, (0..1500).collect::<Vec<u32>>(), "no shared vertices");
    assert!(mesh.positions.iter().flatten().all(|&c| (0.0..=1.0).contains(&c)));
    for [a, b, c] in triangles(&mesh) {
        for k in 0..3 {
            let spread = a[k].max(b[k]).max(c[k]) - a[k].min(b[k]).min(c[k]);
            assert!(spread <= size + 1e-6, "triangle wider than size");
        }
    }
    // Centres cover the cube: some triangle in each octant.
    let mut octants = [false; 8];
    for tri in triangles(&mesh) {
        let m = centroid(tri);
        octants[usize::from(m[0] > 0.5) | usize::from(m[1] > 0.5) << 1 | usize::from(m[2] > 0.5) << 2] = true;
    }
    assert!(octants.iter().all(|&o| o));
    assert_eq!(mesh, only_mesh(&GenKind::Soup { count: 500, size, seed: 9 }));
    assert_ne!(mesh, only_mesh(&GenKind::Soup { count: 500, size, seed: 10 }));
}

fn determinant(t: &GenTransform) -> f64 {
    let m = match t {
        GenTransform::Identity => return 1.0,
        GenTransform::Trs { scale, .. } => return scale[0] * scale[1] * scale[2],
        GenTransform::Matrix(m) => m,
    };
    // Upper-left 3x3 of a column-major matrix.
    let col = |c: usize| [m[4 * c], m[4 * c + 1], m[4 * c + 2]];
    dot(col(0), cross(col(1), col(2)))
}

#[test]
fn nested_hierarchy_has_the_promised_features() {
    let scene = generate(&GenKind::Nested).expect("generate");
    assert_eq!(scene.meshes.len(), 2);
    assert_eq!(scene.meshes[0].indices.len() / 3, 80, "icosphere with subdivisions 1");
    assert_eq!(scene.meshes[1], super::shapes::cube());

    // Depth of the hierarchy.
    fn depth(scene: &GenScene, n: usize) -> usize {
        1 + scene.nodes[n].children.iter().map(|&c| depth(scene, c)).max().unwrap_or(0)
    }
    let max_depth = scene.roots.iter().map(|&r| depth(&scene, r)).max().unwrap_or(0);
    assert!(max_depth >= 3, "depth {max_depth}");

    let instances: Vec<usize> = scene.nodes.iter().filter_map(|n| n.mesh).collect();
    assert!(instances.len() >= 4);
    assert!((0..2).all(|m| instances.iter().filter(|&&i| i == m).count() >= 2), "each mesh instanced twice");
    assert!(scene.nodes.iter().any(|n| matches!(n.transform, GenTransform::Trs { .. })));
    assert!(scene.nodes.iter().any(|n| matches!(n.transform, GenTransform::Matrix(_))));
    assert!(scene.nodes.iter().any(|n| determinant(&n.transform) < 0.0), "a mirror");
    assert!(scene.nodes.iter().any(|n| matches!(
        n.transform,
        GenTransform::Trs { scale, .. } if scale[0] == -1.0
    )));
    let group_only =
        |(i, n): (usize, &GenNode)| n.mesh.is_none() && !n.children.is_empty() && !scene.roots.contains(&i);
    assert!(scene.nodes.iter().enumerate().any(group_only), "an inner node that only groups children");
    assert!(scene.nodes.iter().all(|n| !n.name.is_empty()));
    let cube_stretched = scene.nodes.iter().any(|n| {
        n.mesh == Some(1)
            && matches!(n.transform, GenTransform::Trs { scale, .. } if scale[0] != scale[1] || scale[1] != scale[2])
    });
    assert!(cube_stretched, "the cube is scaled non-uniformly");
    // Every node reachable exactly once from the roots.
    let mut seen = vec![0; scene.nodes.len()];
    let mut stack = scene.roots.clone();
    while let Some(n) = stack.pop() {
        seen[n] += 1;
        stack.extend(&scene.nodes[n].children);
    }
    assert!(seen.iter().all(|&s| s == 1));
}

/// Writes `kind` into a fresh dir in `container` and returns the bytes of every file
/// written, by name.
fn write_files(
    kind: &GenKind,
    file: &str,
    container: Container,
) -> (WriteSummary, BTreeMap<String, Vec<u8>>) {
    let dir = TestDir::new("write");
    let scene = generate(kind).expect("generate");
    let summary = write(&scene, &dir.path(file), container).expect("write");
    let files = dir
        .entries()
        .into_iter()
        .map(|name| (name.clone(), fs::read(dir.path(&name)).expect("read")))
        .collect();
    (summary, files)
}

const CONTAINERS: [(Container, &str); 3] =
    [(Container::Glb, "s.glb"), (Container::GltfEmbedded, "s.gltf"), (Container::GltfSeparate, "s.gltf")];

#[test]
fn output_is_byte_identical_across_runs_for_every_kind_and_container() {
    for kind in small_kinds() {
        for (container, file) in CONTAINERS {
            let (summary_a, a) = write_files(&kind, file, container);
            let (summary_b, b) = write_files(&kind, file, container);
            assert_eq!(summary_a, summary_b);
            assert_eq!(a, b, "{kind:?} {container:?}");
            let expected: Vec<&str> = match container {
                Container::GltfSeparate => vec!["s.bin", "s.gltf"],
                _ => vec![file],
            };
            assert_eq!(a.keys().map(String::as_str).collect::<Vec<_>>(), expected, "no stray temp files");
            assert_eq!(summary_a.bytes, a.values().map(|f| f.len() as u64).sum::<u64>());
        }
    }
}

/// Reads a GLB's header and chunks, checking the framing rules.
fn split_glb(bytes: &[u8]) -> (&[u8], &[u8]) {
    let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes")) as usize;
    assert_eq!(&bytes[..4], b"glTF");
    assert_eq!(word(4), 2);
    assert_eq!(word(8), bytes.len());
    let json_len = word(12);
    assert_eq!(&bytes[16..20], b"JSON");
    assert_eq!(json_len % 4, 0);
    let json = &bytes[20..20 + json_len];
    let at = 20 + json_len;
    let bin_len = word(at);
    assert_eq!(&bytes[at + 4..at + 8], b"BIN\0");
    assert_eq!(bin_len % 4, 0);
    assert_eq!(at + 8 + bin_len, bytes.len());
    (json, &bytes[at + 8..])
}

fn f32s(bytes: &[u8]) -> Vec<f32> {
    bytes.chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes"))).collect()
}

#[test]
fn glb_parses_back_with_matching_accessors() {
    let kind = GenKind::Icosphere { subdivisions: 2, radius: 1.0 };
    let mesh = only_mesh(&kind);
    let (summary, files) = write_files(&kind, "ico.glb", Container::Glb);
    assert_eq!(summary, WriteSummary { triangles: 320, vertices: 162, bytes: files["ico.glb"].len() as u64 });
    let bytes = &files["ico.glb"];
    let (json, bin) = split_glb(bytes);
    assert!(json.ends_with(b"}") || json.ends_with(b" "));

    let gltf = gltf::Gltf::from_slice(bytes).expect("valid glTF");
    assert_eq!(gltf.as_json().asset.version, "2.0");
    assert_eq!(gltf.as_json().asset.generator.as_deref(), Some("trisect gen"));
    assert_eq!(gltf.accessors().count(), 2);
    assert_eq!(gltf.buffers().count(), 1);
    let blob = gltf.blob.as_deref().expect("BIN chunk");
    assert_eq!(blob, bin);
    assert!(gltf.views().all(|v| v.offset() % 4 == 0 && v.target().is_some()));

    let prim = gltf.meshes().next().expect("mesh").primitives().next().expect("primitive");
    assert_eq!(prim.mode(), gltf::mesh::Mode::Triangles);
    let pos = prim.get(&gltf::Semantic::Positions).expect("POSITION");
    assert_eq!(pos.count(), 162);
    assert_eq!(pos.data_type(), gltf::accessor::DataType::F32);
    assert_eq!(pos.dimensions(), gltf::accessor::Dimensions::Vec3);
    let view = pos.view().expect("view");
    let stored = f32s(&blob[view.offset()..view.offset() + view.length()]);
    assert_eq!(stored, mesh.positions.iter().flatten().copied().collect::<Vec<f32>>());
    for k in 0..3 {
        let min = mesh.positions.iter().map(|p| p[k]).fold(f32::INFINITY, f32::min);
        let max = mesh.positions.iter().map(|p| p[k]).fold(f32::NEG_INFINITY, f32::max);
        assert_eq!(pos.min().expect("min")[k].as_f64().expect("number") as f32, min);
        assert_eq!(pos.max().expect("max")[k].as_f64().expect("number") as f32, max);
        assert!(min < -0.9 && max > 0.9);
    }
    let idx = prim.indices().expect("indices");
    assert_eq!(idx.count(), 960);
    assert_eq!(idx.data_type(), gltf::accessor::DataType::U16);
    let view = idx.view().expect("view");
    let stored: Vec<u32> = blob[view.offset()..view.offset() + view.length()]
        .chunks_exact(2)
        .map(|c| u32::from(u16::from_le_bytes([c[0], c[1]])))
        .collect();
    assert_eq!(stored, mesh.indices);
    let node = gltf.nodes().next().expect("node");
    assert_eq!(node.name(), Some("icosphere"));
    assert_eq!(gltf.default_scene().expect("scene 0").nodes().count(), 1);
}

fn index_type_for(vertices: usize) -> gltf::accessor::DataType {
    let scene = GenScene {
        meshes: vec![GenMesh {
            name: "wide".into(),
            positions: (0..vertices).map(|i| [i as f32, 0.0, 0.0]).collect(),
            indices: vec![0, 1, vertices as u32 - 1],
        }],
        nodes: vec![GenNode {
            name: "n".into(),
            mesh: Some(0),
            transform: GenTransform::Identity,
            children: vec![],
        }],
        roots: vec![0],
    };
    let dir = TestDir::new("index-type");
    let path = dir.path("w.glb");
    write(&scene, &path, Container::Glb).expect("write");
    let gltf = gltf::Gltf::from_slice(&fs::read(&path).expect("read")).expect("parse");
    let prim = gltf.meshes().next().expect("mesh").primitives().next().expect("primitive");
    let idx = prim.indices().expect("indices");
    let view = idx.view().expect("view");
    let blob = gltf.blob.as_deref().expect("blob");
    let last = match idx.data_type() {
        gltf::accessor::DataType::U16 => {
            u32::from(u16::from_le_bytes([blob[view.offset() + 4], blob[view.offset() + 5]]))
        }
        _ => u32::from_le_bytes(blob[view.offset() + 8..view.offset() + 12].try_into().expect("4 bytes")),
    };
    assert_eq!(last, vertices as u32 - 1);
    assert_eq!(view.length() % 4, if idx.data_type() == gltf::accessor::DataType::U16 { 2 } else { 0 });
    idx.data_type()
}

#[test]
fn index_width_switches_at_65536_vertices() {
    assert_eq!(index_type_for(65_535), gltf::accessor::DataType::U16);
    assert_eq!(index_type_for(65_536), gltf::accessor::DataType::U32);
}

#[test]
fn embedded_gltf_parses_and_its_data_uri_holds_the_buffer() {
    let (_, files) = write_files(&GenKind::Nested, "n.gltf", Container::GltfEmbedded);
    let (_, glb) = write_files(&GenKind::Nested, "n.glb", Container::Glb);
    let bytes = &files["n.gltf"];
    assert!(bytes.ends_with(b"}\n"));
    let gltf = gltf::Gltf::from_slice(bytes).expect("valid glTF");
    let buffer = gltf.buffers().next().expect("buffer");
    let gltf::buffer::Source::Uri(uri) = buffer.source() else { panic!("buffer without URI") };
    let payload = uri.strip_prefix("data:application/octet-stream;base64,").expect("data URI");
    let data = base64::engine::general_purpose::STANDARD.decode(payload).expect("base64");
    assert_eq!(data.len(), buffer.length());
    let (_, bin) = split_glb(&glb["n.glb"]);
    assert_eq!(data, bin, "same buffer as the GLB");
}

#[test]
fn separate_gltf_names_the_bin_after_its_stem_and_percent_encodes_it() {
    let dir = TestDir::new("separate");
    let scene = generate(&GenKind::Cube).expect("generate");
    let path = dir.path("my scène.gltf");
    let summary = write(&scene, &path, Container::GltfSeparate).expect("write");
    assert_eq!(dir.entries(), vec!["my scène.bin", "my scène.gltf"]);
    let json = fs::read(&path).expect("read gltf");
    let bin = fs::read(dir.path("my scène.bin")).expect("read bin");
    assert_eq!(summary.bytes, (json.len() + bin.len()) as u64);
    let gltf = gltf::Gltf::from_slice(&json).expect("valid glTF");
    let buffer = gltf.buffers().next().expect("buffer");
    assert!(matches!(buffer.source(), gltf::buffer::Source::Uri("my%20sc%C3%A8ne.bin")));
    assert_eq!(buffer.length(), bin.len());
    assert_eq!(bin.len(), 8 * 12 + 36 * 2, "positions then u16 indices, already 4-aligned");
    assert_eq!(f32s(&bin[..12]), vec![-0.5, -0.5, -0.5]);

    // A .gltf named like its own .bin is refused rather than overwritten by it.
    let clash = write(&scene, &dir.path("x.bin"), Container::GltfSeparate);
    assert!(matches!(clash, Err(GenError::UnsupportedPath { .. })), "{clash:?}");
}

#[test]
fn nested_transforms_are_written_as_given() {
    let (_, files) = write_files(&GenKind::Nested, "n.glb", Container::Glb);
    let gltf = gltf::Gltf::from_slice(&files["n.glb"]).expect("valid glTF");
    let scene = generate(&GenKind::Nested).expect("generate");
    assert_eq!(gltf.nodes().count(), scene.nodes.len());
    for (node, expected) in gltf.nodes().zip(&scene.nodes) {
        assert_eq!(node.name(), Some(expected.name.as_str()));
        assert_eq!(node.mesh().map(|m| m.index()), expected.mesh);
        assert_eq!(node.children().map(|c| c.index()).collect::<Vec<_>>(), expected.children);
        let json = &gltf.as_json().nodes[node.index()];
        match &expected.transform {
            GenTransform::Identity => assert!(json.matrix.is_none() && json.translation.is_none()),
            GenTransform::Trs { translation, rotation, scale } => {
                assert!(json.matrix.is_none());
                assert_eq!(json.translation, Some(translation.map(|v| v as f32)));
                assert_eq!(json.rotation.map(|q| q.0), Some(rotation.map(|v| v as f32)));
                assert_eq!(json.scale, Some(scale.map(|v| v as f32)));
            }
            GenTransform::Matrix(m) => {
                assert!(json.translation.is_none());
                assert_eq!(json.matrix, Some(m.map(|v| v as f32)));
            }
        }
    }
    let names: Vec<_> = gltf.meshes().map(|m| m.name().map(str::to_owned)).collect();
    assert_eq!(names, vec![Some("icosphere_s1".to_owned()), Some("cube".to_owned())]);
}

#[test]
fn absurd_or_invalid_parameters_are_errors() {
    let too_large = [
        GenKind::Icosphere { subdivisions: MAX_SUBDIVISIONS + 1, radius: 1.0 },
        GenKind::Icosphere { subdivisions: u32::MAX, radius: 1.0 },
        GenKind::Terrain { cells: 5_001, extent: 1.0, seed: 0 },
        GenKind::Terrain { cells: u32::MAX, extent: 1.0, seed: 0 },
        GenKind::Soup { count: 50_000_001, size: 0.1, seed: 0 },
        GenKind::Soup { count: u32::MAX, size: 0.1, seed: 0 },
    ];
    for kind in too_large {
        assert!(matches!(generate(&kind), Err(GenError::TooLarge { .. })), "{kind:?}");
    }
    let invalid = [
        GenKind::Icosphere { subdivisions: 1, radius: 0.0 },
        GenKind::Icosphere { subdivisions: 1, radius: -1.0 },
        GenKind::Icosphere { subdivisions: 1, radius: f64::NAN },
        GenKind::Terrain { cells: 0, extent: 1.0, seed: 0 },
        GenKind::Terrain { cells: 4, extent: f64::INFINITY, seed: 0 },
        GenKind::Soup { count: 0, size: 0.1, seed: 0 },
        GenKind::Soup { count: 3, size: f64::NAN, seed: 0 },
        GenKind::Soup { count: 3, size: -0.1, seed: 0 },
    ];
    for kind in invalid {
        assert!(matches!(generate(&kind), Err(GenError::InvalidParameter { .. })), "{kind:?}");
    }
    let err = generate(&GenKind::Terrain { cells: 5_001, extent: 1.0, seed: 0 }).expect_err("too large");
    assert_eq!(err.to_string(), "too many triangles: 50020002 requested, at most 50000000 allowed");
}

#[test]
fn container_from_path() {
    assert_eq!(Container::from_path(Path::new("a/b.glb")).ok(), Some(Container::Glb));
    assert_eq!(Container::from_path(Path::new("B.GLB")).ok(), Some(Container::Glb));
    assert_eq!(Container::from_path(Path::new("x.gltf")).ok(), Some(Container::GltfEmbedded));
    for bad in ["x.bin", "x", ".glb", "x.glb.tmp", ""] {
        assert!(
            matches!(Container::from_path(Path::new(bad)), Err(GenError::UnsupportedPath { .. })),
            "{bad}"
        );
    }
}

fn broken_scenes() -> Vec<(&'static str, GenScene)> {
    let good = generate(&GenKind::Nested).expect("generate");
    let mut out = Vec::new();
    let mut s = good.clone();
    s.meshes[1].indices[5] = 8;
    out.push(("index out of range", s));
    let mut s = good.clone();
    s.meshes[1].indices.pop();
    out.push(("index count not a multiple of 3", s));
    let mut s = good.clone();
    s.meshes[0].positions.clear();
    s.meshes[0].indices.clear();
    out.push(("empty mesh", s));
    let mut s = good.clone();
    s.meshes[0].positions[3][1] = f32::NAN;
    out.push(("NaN vertex", s));
    let mut s = good.clone();
    s.nodes[2].mesh = Some(2);
    out.push(("missing mesh", s));
    let mut s = good.clone();
    s.nodes[6].children.push(4);
    out.push(("two parents", s));
    let mut s = good.clone();
    s.nodes[6].children.push(0);
    out.push(("cycle through the root", s));
    let mut s = good.clone();
    s.nodes.push(GenNode {
        name: "a".into(),
        mesh: None,
        transform: GenTransform::Identity,
        children: vec![8],
    });
    s.nodes.push(GenNode {
        name: "b".into(),
        mesh: None,
        transform: GenTransform::Identity,
        children: vec![7],
    });
    out.push(("detached cycle", s));
    let mut s = good.clone();
    s.roots.clear();
    out.push(("no roots", s));
    let mut s = good.clone();
    s.roots.push(0);
    out.push(("duplicate root", s));
    let mut s = good.clone();
    s.roots.push(3);
    out.push(("root that is a child", s));
    let mut s = good.clone();
    s.nodes[1].transform =
        GenTransform::Trs { translation: [0.0; 3], rotation: [0.0, 0.0, 0.0, 2.0], scale: [1.0; 3] };
    out.push(("non-unit quaternion", s));
    let mut s = good;
    let mut m = [0.0; 16];
    m[0] = 1.0;
    m[5] = 1.0;
    m[10] = 1.0;
    m[3] = 1.0;
    m[15] = 1.0;
    s.nodes[4].transform = GenTransform::Matrix(m);
    out.push(("projective matrix", s));
    out
}

#[test]
fn invalid_scenes_are_refused_without_touching_the_disk() {
    let dir = TestDir::new("invalid");
    for (what, scene) in broken_scenes() {
        for (container, file) in CONTAINERS {
            let result = write(&scene, &dir.path(file), container);
            assert!(matches!(result, Err(GenError::InvalidScene(_))), "{what}: {result:?}");
        }
    }
    assert!(dir.entries().is_empty());
}

#[test]
fn writes_replace_existing_files_atomically_and_clean_up_on_failure() {
    let dir = TestDir::new("atomic");
    let path = dir.path("scene.glb");
    fs::write(&path, b"old contents").expect("seed file");
    let scene = generate(&GenKind::Cube).expect("generate");
    write(&scene, &path, Container::Glb).expect("write");
    assert!(fs::read(&path).expect("read").starts_with(b"glTF"));
    assert_eq!(dir.entries(), vec!["scene.glb"]);

    // Renaming over a directory fails: the error names the target and no temp file stays.
    fs::create_dir(dir.path("taken.glb")).expect("mkdir");
    let err = write(&scene, &dir.path("taken.glb"), Container::Glb).expect_err("target is a directory");
    assert!(matches!(&err, GenError::Io { path, .. } if path.ends_with("taken.glb")), "{err:?}");
    assert_eq!(dir.entries(), vec!["scene.glb", "taken.glb"]);

    let missing = dir.path("no/such/dir/x.glb");
    assert!(matches!(write(&scene, &missing, Container::Glb), Err(GenError::Io { .. })));
    assert!(matches!(write(&scene, Path::new("/"), Container::Glb), Err(GenError::UnsupportedPath { .. })));
}

#[test]
fn concurrent_writes_to_one_path_never_expose_a_partial_file() {
    let dir = TestDir::new("concurrent");
    let path = dir.path("busy.glb");
    let scene = generate(&GenKind::Icosphere { subdivisions: 4, radius: 1.0 }).expect("generate");
    write(&scene, &path, Container::Glb).expect("write");
    let expected = fs::read(&path).expect("read");
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                for _ in 0..5 {
                    write(&scene, &path, Container::Glb).expect("write");
                }
            });
        }
        s.spawn(|| {
            for _ in 0..20 {
                assert_eq!(fs::read(&path).expect("read"), expected);
            }
        });
    });
    assert_eq!(dir.entries(), vec!["busy.glb"]);
}

#[test]
fn project_scene_list_is_the_five_checked_in_files() {
    let list = project_scenes();
    let names: Vec<&str> = list.iter().map(|(name, _, _)| *name).collect();
    assert_eq!(names, ["assignment.gltf", "shared_edge.gltf", "cube.glb", "icosphere.glb", "nested.gltf"]);
    let ico = &list[3].1;
    assert_eq!(total_triangles(&generate(ico).expect("generate")), 320);
    for (name, _, container) in &list {
        if *container != Container::GltfSeparate {
            assert_eq!(Container::from_path(Path::new(name)).ok(), Some(*container), "{name}");
        }
    }
}

#[test]
fn checked_in_project_scenes_are_up_to_date() {
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    for (name, kind, container) in project_scenes() {
        let dir = TestDir::new("project");
        let scene = generate(&kind).expect("generate");
        write(&scene, &dir.path(name), container).expect("write");
        for file in dir.entries() {
            let fresh = fs::read(dir.path(&file)).expect("read fresh");
            let checked_in = fs::read(scenes.join(&file))
                .unwrap_or_else(|e| panic!("scenes/{file} is missing ({e}); regenerate the project scenes"));
            assert!(fresh == checked_in, "scenes/{file} differs from what the generator writes now");
        }
    }
}
