//! The sample corpus (`../shared/gltf-samples`): every model listed in its INDEX.md loads with
//! the triangle count and world bounds given there, or fails with the documented message; and
//! the loader agrees triangle for triangle with a plain second reading of each file
//! (`common::oracle`).
//!
//! Where the product spec decides differently from INDEX.md (INDEX computed bounds without
//! morphing or skinning; SPEC §1 shows the static pose with morph targets at their default
//! weights and skins at the joints' rest transforms), the test asserts what the spec says,
//! computed independently, and says so.

use crate::support as common;

use std::path::{Path, PathBuf};

use common::oracle::{self, Gltf};
use common::samples_dir;
use glam::DVec3;
use trisect::scene::{self, LoadOptions, Scene};

/// One row of an INDEX.md table.
#[derive(Debug, Clone)]
struct Row {
    file: String,
    variant: String,
    tris: usize,
    mesh_nodes: usize,
    idx: String,
    approximate: bool,
    min: DVec3,
    max: DVec3,
}

impl Row {
    fn draco(&self) -> bool {
        self.variant.contains("Draco")
    }

    fn meshopt(&self) -> bool {
        self.variant.contains("meshopt")
    }

    fn model(&self) -> &str {
        self.file.split('/').next().unwrap()
    }
}

fn parse_vec(s: &str) -> DVec3 {
    let body = s.trim().trim_start_matches('[').trim_end_matches(']');
    let v: Vec<f64> = body.split(',').map(|x| x.trim().parse().unwrap_or_else(|_| panic!("'{s}'"))).collect();
    assert_eq!(v.len(), 3, "'{s}'");
    DVec3::new(v[0], v[1], v[2])
}

/// Every model row of INDEX.md's tables: `| \`file\` | variant | tris | mesh nodes | idx |
/// AABB | other |`.
fn index_rows(dir: &Path) -> Vec<Row> {
    let text = std::fs::read_to_string(dir.join("INDEX.md")).unwrap();
    let mut rows = Vec::new();
    for line in text.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        // ["", file, variant, tris, mesh nodes, idx, aabb, other, ""]
        assert!(cells.len() >= 8, "INDEX row with too few cells: {line}");
        let aabb = cells[6];
        let approximate = aabb.starts_with('~');
        let (lo, hi) = aabb.trim_start_matches('~').split_once("..").unwrap_or_else(|| panic!("{line}"));
        rows.push(Row {
            file: cells[1].trim_matches('`').to_string(),
            variant: cells[2].to_string(),
            tris: cells[3].parse().unwrap_or_else(|_| panic!("tris in {line}")),
            mesh_nodes: cells[4].parse().unwrap_or_else(|_| panic!("mesh nodes in {line}")),
            idx: cells[5].to_string(),
            approximate,
            min: parse_vec(lo),
            max: parse_vec(hi),
        });
    }
    rows
}

/// The trisect binary decodes Draco in a child process; the tests name it.
pub fn options() -> LoadOptions {
    LoadOptions { draco_helper: Some(Path::new(env!("CARGO_BIN_EXE_trisect"))), ..Default::default() }
}

fn load(dir: &Path, file: &str) -> Result<Scene, trisect::Error> {
    scene::load_path(&dir.join(file), &options())
}

fn corpus() -> Option<(PathBuf, Vec<Row>)> {
    let dir = samples_dir()?;
    let rows = index_rows(&dir);
    Some((dir, rows))
}

/// Models whose INDEX bounds are not the static pose SPEC §1 defines.
fn spec_differs_from_index(row: &Row) -> Option<&'static str> {
    match row.model() {
        "SimpleMorph" => Some("morph targets at default weights [0.5, 0.5]"),
        "RecursiveSkeletons" => Some("skinned at the joints' rest transforms"),
        "SimpleInstancing" => Some("EXT_mesh_gpu_instancing expanded: 125 boxes"),
        _ => None,
    }
}

/// INDEX.md counts EXT_mesh_gpu_instancing as not expanded; trisect expands it. The count
/// when it is honoured, as INDEX.md's note on the model gives it.
fn expanded_triangles(row: &Row) -> usize {
    match row.model() {
        "SimpleInstancing" => 1500,
        _ => row.tris,
    }
}

use common::close;

#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn index_lists_the_corpus() {
    let Some((dir, rows)) = corpus() else { return };
    assert!(rows.len() >= 60, "only {} rows parsed from INDEX.md", rows.len());
    for r in &rows {
        assert!(dir.join(&r.file).is_file(), "INDEX lists {} but it is not there", r.file);
    }
    assert!(rows.iter().any(|r| r.approximate) && rows.iter().any(|r| !r.approximate));
    assert_eq!(rows.iter().filter(|r| r.draco()).count(), 4);
}

/// Counts, bounds, mesh-node counts and index types as INDEX.md gives them. Draco rows'
/// bounds in INDEX.md come from the accessors' min/max corners (marked `~`, and padded by a
/// quantisation step): their decoded bounds are checked against the same model's
/// uncompressed row instead, to the quantisation's precision.
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn every_model_loads_as_the_index_says() {
    let Some((dir, rows)) = corpus() else { return };
    let mut failures = Vec::new();
    let mut checked = 0;
    for row in &rows {
        let result = load(&dir, &row.file);
        let s = match result {
            Ok(s) => s,
            Err(e) => {
                failures.push(format!("{}: {e}", row.file));
                continue;
            }
        };
        checked += 1;
        if s.len() != expanded_triangles(row) {
            failures.push(format!(
                "{}: {} triangles, INDEX says {}",
                row.file,
                s.len(),
                expanded_triangles(row)
            ));
        }
        let mesh_nodes = s.document.nodes.iter().filter(|n| n.in_scene && n.mesh.is_some()).count();
        if mesh_nodes != row.mesh_nodes {
            failures.push(format!(
                "{}: {mesh_nodes} mesh nodes in the scene, INDEX says {}",
                row.file, row.mesh_nodes
            ));
        }
        let mut types: Vec<String> = s
            .document
            .meshes
            .iter()
            .flat_map(|m| &m.primitives)
            .filter(|p| p.triangles > 0)
            .map(|p| p.index_type.clone().unwrap_or_else(|| "none".into()))
            .collect();
        types.sort();
        types.dedup();
        let mut expected: Vec<String> = row.idx.split('/').map(str::to_string).collect();
        expected.sort();
        if types != expected {
            failures.push(format!("{}: index types {types:?}, INDEX says {}", row.file, row.idx));
        }
        if spec_differs_from_index(row).is_some() {
            continue; // asserted against independent numbers below
        }
        let b = s.bounds.expect("triangles have bounds");
        if row.draco() {
            let plain = rows.iter().find(|r| r.model() == row.model() && !r.draco() && r.tris == row.tris);
            let plain = plain.unwrap_or_else(|| panic!("{}: no uncompressed row", row.file));
            let tol = 2e-3 * (plain.max - plain.min).max_element();
            if !close(b.min, plain.min, tol) || !close(b.max, plain.max, tol) {
                failures.push(format!(
                    "{}: decoded bounds {:?} .. {:?}, the uncompressed {} has {:?} .. {:?} (tolerance {tol})",
                    row.file, b.min, b.max, plain.file, plain.min, plain.max
                ));
            }
            continue;
        }
        let extent = (row.max - row.min).max_element();
        let tol = if row.approximate {
            1e-3 * extent
        } else if s.pose.contains("skins") {
            // INDEX measured the unskinned mesh; SPEC §1 skins at the joints' rest
            // transforms. For these models the rest pose is the bind pose up to the precision
            // of the inverse bind matrices (CesiumMan's top moves from 1.506550 to 1.506555,
            // across INDEX's rounding boundary); the oracle test checks the skinning itself.
            0.5e-4 * 1.0001 + 1e-5 * extent
        } else {
            0.5e-4 * 1.0001 // INDEX rounds to 4 decimals
        };
        if !close(b.min, row.min, tol) || !close(b.max, row.max, tol) {
            failures.push(format!(
                "{}: bounds {:?} .. {:?}, INDEX says {:?} .. {:?} (tolerance {tol}, difference {:?} / {:?})",
                row.file,
                b.min,
                b.max,
                row.min,
                row.max,
                (b.min - row.min).abs(),
                (b.max - row.max).abs()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} models differ from INDEX.md:\n{}",
        failures.len(),
        rows.len(),
        failures.join("\n")
    );
    assert!(checked >= 55, "only {checked} models were checked");
}

/// Files the oracle can read: everything but Draco and meshopt-only data. (meshopt-fallback
/// is included: the oracle reads its uncompressed fallback while the loader decodes meshopt.)
fn oracle_readable(dir: &Path, row: &Row) -> bool {
    if row.draco() {
        return false;
    }
    if row.meshopt() {
        return row.file.starts_with("meshopt-fallback/");
    }
    let g = Gltf::open(&dir.join(&row.file));
    g.json["extensionsUsed"]
        .as_array()
        .is_none_or(|e| !e.iter().any(|x| x.as_str() == Some("EXT_meshopt_compression")))
}

/// Compares the loader's triangles with the oracle's, instance by instance.
fn compare_with_oracle(s: &Scene, g: &Gltf, instances: &[oracle::Instance]) -> Result<(), String> {
    compare_with_oracle_as(s, g, instances, false)
}

/// The same triangle, or with `rotated`, the same triangle up to a cyclic rotation of its
/// vertices (which keeps the winding).
fn same_triangle(got: [DVec3; 3], want: &[DVec3; 3], tol: f64, rotated: bool) -> bool {
    let rotations = if rotated { 3 } else { 1 };
    (0..rotations).any(|r| (0..3).all(|k| close(got[(k + r) % 3], want[k], tol)))
}

/// [`compare_with_oracle`]; `rotated` accepts triangles whose vertices are cyclically
/// rotated, as meshopt's index codec does (its decoded indices are the file's real data, and
/// gltfpack's uncompressed fallback keeps the original rotation).
fn compare_with_oracle_as(
    s: &Scene,
    g: &Gltf,
    instances: &[oracle::Instance],
    rotated: bool,
) -> Result<(), String> {
    let name = g.path.display();
    let got: Vec<(u32, Option<u32>, u32, u32, u32)> =
        s.primitives.iter().map(|p| (p.node, p.instance, p.mesh, p.primitive, p.count)).collect();
    let want: Vec<(u32, Option<u32>, u32, u32, u32)> = instances
        .iter()
        .map(|i| {
            let k = i.instance.map(|k| k as u32);
            (i.node as u32, k, i.mesh as u32, i.primitive as u32, i.triangles.len() as u32)
        })
        .collect();
    if got != want {
        return Err(format!(
            "{name}: instances (node, instance, mesh, primitive, count) {got:?}, oracle {want:?}"
        ));
    }
    let (lo, hi) = oracle::bounds(instances);
    let tol = 1e-6 * (hi - lo).max_element().max(1e-30);
    let mut i = 0;
    for inst in instances {
        for (local, want) in inst.triangles.iter().enumerate() {
            let t = s.triangle(i);
            let got = [t.a, t.b, t.c];
            if !same_triangle(got, want, tol, rotated) {
                return Err(format!(
                    "{name}: triangle {i} (node {} primitive {} local {local}): loader {got:?}, oracle {want:?}, tolerance {tol}",
                    inst.node, inst.primitive
                ));
            }
            i += 1;
        }
    }
    Ok(())
}

/// Every model the oracle can read: the same primitive instances in the same order, and the
/// same world vertices (to 1e-6 of the extent), including strips, fans, sparse accessors,
/// quantised attributes, morph targets and skins.
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn loader_agrees_with_the_oracle_triangle_for_triangle() {
    let Some((dir, rows)) = corpus() else { return };
    let mut failures = Vec::new();
    let mut compared = 0;
    for row in rows.iter().filter(|r| oracle_readable(&dir, r)) {
        let s = load(&dir, &row.file).unwrap_or_else(|e| panic!("{e}"));
        let g = Gltf::open(&dir.join(&row.file));
        let instances = g.instances(g.default_scene());
        let rotated = row.meshopt();
        if let Err(e) = compare_with_oracle_as(&s, &g, &instances, rotated) {
            failures.push(e);
        }
        compared += 1;
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(compared >= 50, "only {compared} files compared");
}

/// SimpleMorph: the static pose applies the default weights [0.5, 0.5]: base + 0.5·t1 +
/// 0.5·t2, computed here from the accessor data (INDEX gives the base mesh's bounds).
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn simple_morph_shows_the_default_weights() {
    let Some((dir, rows)) = corpus() else { return };
    for row in rows.iter().filter(|r| r.model() == "SimpleMorph") {
        let g = Gltf::open(&dir.join(&row.file));
        assert_eq!(g.json["meshes"][0]["weights"], serde_json::json!([0.5, 0.5]));
        let prim = &g.json["meshes"][0]["primitives"][0];
        let read = |a: &serde_json::Value| -> Vec<DVec3> {
            g.accessor(a.as_u64().unwrap() as usize).iter().map(|v| DVec3::new(v[0], v[1], v[2])).collect()
        };
        let base = read(&prim["attributes"]["POSITION"]);
        let t1 = read(&prim["targets"][0]["POSITION"]);
        let t2 = read(&prim["targets"][1]["POSITION"]);
        let morphed: Vec<DVec3> = (0..base.len()).map(|i| base[i] + t1[i] * 0.5 + t2[i] * 0.5).collect();
        let lo = morphed.iter().fold(DVec3::INFINITY, |a, b| a.min(*b));
        let hi = morphed.iter().fold(DVec3::NEG_INFINITY, |a, b| a.max(*b));

        let s = load(&dir, &row.file).unwrap();
        assert_eq!(s.len(), row.tris);
        let b = s.bounds.unwrap();
        assert!(
            close(b.min, lo, 1e-12) && close(b.max, hi, 1e-12),
            "{}: {b:?} vs {lo:?} .. {hi:?}",
            row.file
        );
        // The morph moves the mesh: INDEX's base bounds are not what is shown.
        assert!(!close(b.max, row.max, 1e-3), "{}: the morph targets were not applied", row.file);
        let t = s.triangle(0);
        for (k, v) in [t.a, t.b, t.c].iter().enumerate() {
            assert!(close(*v, morphed[k], 1e-12), "{}: vertex {k} {v:?} vs {:?}", row.file, morphed[k]);
        }
        assert!(s.pose.contains("morph targets at default weights"), "pose: {}", s.pose);
    }
}

/// RecursiveSkeletons: 84 skinned mesh nodes. Skinning at the rest transforms must equal a
/// straightforward blend of joint-world × inverse-bind matrices, and the skinned mesh nodes'
/// own transforms are ignored.
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn recursive_skeletons_are_skinned_at_rest() {
    let Some((dir, rows)) = corpus() else { return };
    let row =
        rows.iter().find(|r| r.model() == "RecursiveSkeletons").expect("INDEX lists RecursiveSkeletons");
    let s = load(&dir, &row.file).unwrap();
    let g = Gltf::open(&dir.join(&row.file));
    assert_eq!(s.len(), row.tris);
    assert_eq!(s.primitives.len(), 84);
    assert!(s.document.nodes.iter().filter(|n| n.in_scene && n.skin.is_some()).count() == 84);
    let instances = g.instances(g.default_scene());
    compare_with_oracle(&s, &g, &instances).unwrap();
    let (lo, hi) = oracle::bounds(&instances);
    let b = s.bounds.unwrap();
    let tol = 1e-6 * (hi - lo).max_element();
    assert!(close(b.min, lo, tol) && close(b.max, hi, tol), "{b:?} vs {lo:?} .. {hi:?}");
    // Each instance is skinned by its own skeleton: the instances are not all in one place,
    // unlike the unskinned mesh INDEX measured.
    let centres: Vec<DVec3> = s
        .primitives
        .iter()
        .map(|p| {
            (p.first..p.first + p.count).map(|i| s.triangle(i as usize).centroid()).sum::<DVec3>()
                / p.count as f64
        })
        .collect();
    let distinct = centres.iter().filter(|c| (**c - centres[0]).length() > 1e-6).count();
    assert!(distinct > 40, "only {distinct} instances moved: skinning was not applied per skeleton");
    assert!(!close(b.max, row.max, 1.0), "bounds equal the unskinned mesh: {b:?}");
    assert!(s.pose.contains("skins at their joints' rest transforms"), "pose: {}", s.pose);
}

#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn multiple_scenes_default_and_chosen() {
    let Some(dir) = samples_dir() else { return };
    for file in
        ["MultipleScenes/glTF/MultipleScenes.gltf", "MultipleScenes/glTF-Embedded/MultipleScenes.gltf"]
    {
        let path = dir.join(file);
        let s = scene::load_path(&path, &LoadOptions::default()).unwrap();
        assert_eq!(s.document.scene, Some(1), "{file}");
        assert_eq!(s.document.scenes.len(), 2);
        assert_eq!(s.len(), 2, "{file}: scene 1 is the square");
        let s0 = scene::load_path(&path, &LoadOptions { scene: Some(0), ..Default::default() }).unwrap();
        assert_eq!(s0.document.scene, Some(0));
        assert_eq!(s0.len(), 1, "{file}: scene 0 is the triangle");
        let g = Gltf::open(&path);
        compare_with_oracle(&s0, &g, &g.instances(0)).unwrap();
        compare_with_oracle(&s, &g, &g.instances(1)).unwrap();
        let e = scene::load_path(&path, &LoadOptions { scene: Some(2), ..Default::default() }).unwrap_err();
        assert!(e.to_string().contains("scene 2 does not exist (the file has scenes 0–1)"), "{e}");
    }
}

#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn simple_meshes_instances_one_mesh_twice() {
    let Some(dir) = samples_dir() else { return };
    for file in ["SimpleMeshes/glTF/SimpleMeshes.gltf", "SimpleMeshes/glTF-Embedded/SimpleMeshes.gltf"] {
        let s = load(&dir, file).unwrap();
        assert_eq!(s.len(), 2);
        let p: Vec<_> =
            s.primitives.iter().map(|p| (p.node, p.mesh, p.primitive, p.first, p.count)).collect();
        assert_eq!(p, vec![(0, 0, 0, 0, 1), (1, 0, 0, 1, 1)], "{file}");
        let (t0, t1) = (s.triangle(0), s.triangle(1));
        for (a, b) in [(t0.a, t1.a), (t0.b, t1.b), (t0.c, t1.c)] {
            assert_eq!(b - a, DVec3::X, "{file}: the second instance is translated +1 x");
        }
        assert_eq!(s.origin(1).node, 1);
        assert_eq!(s.origin(1).local, 0);
    }
}

#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn negative_scale_instances_are_mirrored() {
    let Some(dir) = samples_dir() else { return };
    for file in [
        "NegativeScaleTest/glTF/NegativeScaleTest.gltf",
        "NegativeScaleTest/glTF-Binary/NegativeScaleTest.glb",
    ] {
        let s = load(&dir, file).unwrap();
        let mirrored = s.primitives.iter().filter(|p| p.mirrored).count();
        assert!(
            mirrored > 0 && mirrored < s.primitives.len(),
            "{file}: {mirrored} of {} mirrored",
            s.primitives.len()
        );
        let g = Gltf::open(&dir.join(file));
        for p in &s.primitives {
            let world = s.document.nodes[p.node as usize].world;
            let det = world.determinant();
            assert_eq!(p.mirrored, det < 0.0, "{file}: node {} has world det {det}", p.node);
            // Mirrored means the winding flips: the world normal of the first triangle points
            // against the local normal carried to world space (L⁻ᵀ·n).
            let prim = &g.json["meshes"][p.mesh as usize]["primitives"][p.primitive as usize];
            let pos = g.accessor(prim["attributes"]["POSITION"].as_u64().unwrap() as usize);
            let ix = g.accessor(prim["indices"].as_u64().unwrap() as usize);
            let v = |k: usize| {
                let q = &pos[ix[k][0] as usize];
                DVec3::new(q[0], q[1], q[2])
            };
            let local_n = (v(1) - v(0)).cross(v(2) - v(0));
            let t = s.triangle(p.first as usize);
            let carried = glam::DMat3::from_mat4(world).inverse().transpose() * local_n;
            let sign = t.normal().dot(carried);
            assert!(sign != 0.0 && (sign < 0.0) == p.mirrored, "{file}: node {}: {sign}", p.node);
        }
    }
}

/// Total area of a scene's triangles.
fn area(s: &Scene) -> f64 {
    (0..s.len()).map(|i| s.triangle(i).normal().length() / 2.0).sum()
}

#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn meshopt_samples_decode() {
    let Some(dir) = samples_dir() else { return };
    for file in ["BoxMeshopt/BoxMeshopt.glb", "BoxMeshopt/BoxMeshopt.gltf"] {
        let s = load(&dir, file).unwrap();
        assert_eq!(s.len(), 12, "{file}");
        let b = s.bounds.unwrap();
        assert!(
            close(b.min, DVec3::splat(-0.5), 1e-3) && close(b.max, DVec3::splat(0.5), 1e-3),
            "{file}: {b:?}"
        );
        assert!((area(&s) - 6.0).abs() < 1e-2, "{file}: a unit box has area 6, got {}", area(&s));
        assert!(s.warnings.is_empty(), "{file}: {:?}", s.warnings);
    }
    // The same geometry with and without fallback data decodes to the same triangles.
    let a = load(&dir, "meshopt-fallback/meshopt-fallback.gltf").unwrap();
    let b = load(&dir, "meshopt-no-fallback/meshopt-no-fallback.gltf").unwrap();
    assert_eq!(a.len(), 60);
    assert_eq!(a.triangles, b.triangles);
    assert_eq!(a.vertices, b.vertices);
}

/// EXT_mesh_gpu_instancing: every instance is drawn, numbered node, then instance, then
/// primitive (SPEC §1 extended), each triangle naming its instance; the loader's vertices
/// equal the oracle's T·R·S on top of the node (checked with every oracle-readable model).
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn gpu_instancing_is_expanded_instance_by_instance() {
    let Some(dir) = samples_dir() else { return };
    for file in
        ["SimpleInstancing/glTF/SimpleInstancing.gltf", "SimpleInstancing/glTF-Binary/SimpleInstancing.glb"]
    {
        let s = load(&dir, file).unwrap();
        assert_eq!(s.len(), 125 * 12, "{file}");
        assert!(s.warnings.is_empty(), "{file}: {:?}", s.warnings);
        assert_eq!(s.document.nodes[0].gpu_instances, Some(125));
        for i in [0, 11, 12, 700, 1499] {
            let o = s.origin(i);
            assert_eq!((o.node, o.instance, o.local), (0, Some(i / 12), i % 12), "{file}: triangle {i}");
            assert_eq!(s.find(&o), Some(i));
        }
        let line = trisect::report::origin_line(&s, 777);
        assert!(line.contains("node 0 · instance 64 · mesh 0"), "{line}");
        assert_eq!(trisect::report::triangle_json(&s, 777)["instance"], 64);
        // Without an instance, an origin names instance 0.
        let o = trisect::scene::TriangleOrigin { instance: None, ..s.origin(5) };
        assert_eq!(s.find(&o), Some(5));
        // The boxes are where the oracle puts them: bounds well beyond the one box's [0, 1]³.
        let g = Gltf::open(&dir.join(file));
        let (lo, hi) = oracle::bounds(&g.instances(g.default_scene()));
        let b = s.bounds.unwrap();
        assert!(close(b.min, lo, 1e-9) && close(b.max, hi, 1e-9), "{file}: {b:?} vs {lo} .. {hi}");
        assert!(b.max.x > 10.0, "{file}: {b:?}");
        // The ceiling counts every instance.
        let opts = LoadOptions { max_triangles: Some(1000), ..Default::default() };
        let e = scene::load(&dir.join(file).display().to_string(), &opts).unwrap_err().to_string();
        assert!(e.contains("1,500") || e.contains("1500"), "{e}");
    }
}

#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn primitive_modes_skip_points_and_lines_once_each_and_expand_strips_and_fans() {
    let Some(dir) = samples_dir() else { return };
    for file in [
        "MeshPrimitiveModes/glTF/MeshPrimitiveModes.gltf",
        "MeshPrimitiveModes/glTF-Embedded/MeshPrimitiveModes.gltf",
    ] {
        let s = load(&dir, file).unwrap();
        assert_eq!(s.len(), 16, "{file}");
        let g = Gltf::open(&dir.join(file));
        let mut skipped = Vec::new();
        for (m, mesh) in g.json["meshes"].as_array().unwrap().iter().enumerate() {
            for (p, prim) in mesh["primitives"].as_array().unwrap().iter().enumerate() {
                if prim["mode"].as_u64().unwrap_or(4) < 4 {
                    skipped.push(format!("meshes[{m}].primitives[{p}]"));
                }
            }
        }
        assert_eq!(skipped.len(), 4);
        assert_eq!(s.warnings.len(), skipped.len(), "{file}: {:?}", s.warnings);
        for here in &skipped {
            let n = s.warnings.iter().filter(|w| w.starts_with(&format!("{here}: mode "))).count();
            assert_eq!(n, 1, "{file}: {here}: {:?}", s.warnings);
        }
        let modes: Vec<&str> = s.document.meshes.iter().flat_map(|m| &m.primitives).map(|p| p.mode).collect();
        for mode in ["TRIANGLE_STRIP", "TRIANGLE_FAN", "TRIANGLES"] {
            assert!(modes.contains(&mode), "{modes:?}");
        }
        compare_with_oracle(&s, &g, &g.instances(g.default_scene())).unwrap();
    }
}

/// SPEC §1 numbering on multi-node files: nodes depth-first in listed order, primitives in
/// order, `local` restarting at 0 for each primitive instance.
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn triangle_origins_follow_the_depth_first_walk() {
    let Some(dir) = samples_dir() else { return };
    for file in [
        "OrientationTest/glTF/OrientationTest.gltf",
        "CesiumMilkTruck/glTF-Binary/CesiumMilkTruck.glb",
        "BoxAnimated/glTF-Binary/BoxAnimated.glb",
    ] {
        let s = load(&dir, file).unwrap();
        let g = Gltf::open(&dir.join(file));
        let mut expected = Vec::new();
        for inst in g.instances(g.default_scene()) {
            for local in 0..inst.triangles.len() {
                expected.push(trisect::scene::TriangleOrigin {
                    node: inst.node,
                    mesh: inst.mesh,
                    primitive: inst.primitive,
                    instance: inst.instance,
                    local,
                });
            }
        }
        assert_eq!(expected.len(), s.len(), "{file}");
        let nodes: std::collections::BTreeSet<usize> = expected.iter().map(|o| o.node).collect();
        assert!(nodes.len() >= 2, "{file}: not a multi-node file");
        for (i, want) in expected.iter().enumerate() {
            assert_eq!(s.origin(i), *want, "{file}: triangle {i}");
            assert_eq!(s.find(want), Some(i), "{file}: find({want:?})");
        }
    }
    // CesiumMilkTruck's two wheel nodes share one mesh: each instance restarts at local 0.
    let s = load(&dir, "CesiumMilkTruck/glTF-Binary/CesiumMilkTruck.glb").unwrap();
    let mut by_mesh = std::collections::BTreeMap::<u32, Vec<u32>>::new();
    for p in &s.primitives {
        by_mesh.entry(p.mesh).or_default().push(p.node);
    }
    let shared = by_mesh.values().find(|nodes| nodes.len() == 2).expect("a mesh on two nodes");
    for &node in shared {
        let first = s.primitives.iter().find(|p| p.node == node).unwrap().first as usize;
        assert_eq!(s.origin(first).local, 0);
        assert_eq!(s.origin(first).node, node as usize);
    }
}

/// Draco primitives decode (in a child process) to INDEX.md's triangle counts, and the
/// decoded geometry is where the uncompressed variant's is, triangle for triangle up to the
/// quantisation: the same number of triangles whose centroids' bounds agree.
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn draco_primitives_decode_to_the_uncompressed_geometry() {
    let Some((dir, rows)) = corpus() else { return };
    let mut seen = 0;
    for row in rows.iter().filter(|r| r.draco()) {
        let s = load(&dir, &row.file).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.len(), row.tris, "{}", row.file);
        // A program other than trisect (this test) is never run as the decoder.
        let e = scene::load_path(&dir.join(&row.file), &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("decoding needs the trisect binary (this program is 'integration-"), "{e}");
        assert!(
            s.document
                .meshes
                .iter()
                .flat_map(|m| &m.primitives)
                .all(|p| p.declared.is_none() && p.skipped.is_none())
        );
        let plain =
            rows.iter().find(|r| r.model() == row.model() && !r.draco() && r.tris == row.tris).unwrap();
        let u = load(&dir, &plain.file).unwrap();
        // Mean of the centroids, and the spread of the areas: the same shape.
        let mean = |s: &Scene| (0..s.len()).map(|i| s.triangle(i).centroid()).sum::<DVec3>() / s.len() as f64;
        let extent = (plain.max - plain.min).max_element();
        assert!(close(mean(&s), mean(&u), 2e-3 * extent), "{}: {} vs {}", row.file, mean(&s), mean(&u));
        let (a, b) = (area(&s), area(&u));
        assert!((a - b).abs() <= 1e-2 * b, "{}: area {a} vs {b}", row.file);
        let text = {
            let bin = env!("CARGO_BIN_EXE_trisect");
            let out = std::process::Command::new(bin)
                .args(["inspect", &dir.join(&row.file).display().to_string()])
                .output()
                .unwrap();
            String::from_utf8(out.stdout).unwrap()
        };
        assert!(
            text.contains(&format!("triangles   {}", row.tris)) && !text.contains("not decoded"),
            "{text}"
        );
        seen += 1;
    }
    assert_eq!(seen, 4);
}
