//! A deliberately plain second reading of a glTF file, written from the glTF 2.0 spec and
//! sharing no code with `trisect::scene`: the oracle the corpus tests compare the loader with.
//!
//! It trusts its input (it is only run on the sample models), recurses over the node tree,
//! decodes every accessor into `Vec<f64>` and skins by blending `joint world × inverse bind`
//! matrices — the straightforward way, where the loader is the careful and fast one. It does
//! not decode Draco or meshopt.

use std::path::{Path, PathBuf};

use base64::Engine as _;
use glam::{DMat4, DQuat, DVec3};
use serde_json::Value;

/// A parsed file: its JSON and its buffers' bytes.
pub struct Gltf {
    pub path: PathBuf,
    pub json: Value,
    pub buffers: Vec<Vec<u8>>,
}

/// One primitive instance as the oracle sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct Instance {
    pub node: usize,
    pub mesh: usize,
    pub primitive: usize,
    /// The GPU instance (EXT_mesh_gpu_instancing), if the node has them.
    pub instance: Option<usize>,
    /// World triangles (a, b, c).
    pub triangles: Vec<[DVec3; 3]>,
}

fn u32_at(b: &[u8], at: usize) -> usize {
    u32::from_le_bytes(b[at..at + 4].try_into().unwrap()) as usize
}

fn idx(v: &Value) -> usize {
    v.as_u64().expect("an index") as usize
}

impl Gltf {
    pub fn open(path: &Path) -> Gltf {
        let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let (json, bin) = if bytes.starts_with(b"glTF") {
            let json_len = u32_at(&bytes, 12);
            let json: Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
            let bin_at = 20 + json_len.div_ceil(4) * 4;
            let bin = (bin_at + 8 <= bytes.len()).then(|| {
                let len = u32_at(&bytes, bin_at);
                bytes[bin_at + 8..bin_at + 8 + len].to_vec()
            });
            (json, bin)
        } else {
            (serde_json::from_slice(&bytes).unwrap(), None)
        };
        let dir = path.parent().unwrap();
        let mut buffers = Vec::new();
        for b in json["buffers"].as_array().into_iter().flatten() {
            let data = match b["uri"].as_str() {
                None => bin.clone().unwrap_or_default(),
                Some(uri) if uri.starts_with("data:") => {
                    let payload = &uri[uri.find(',').unwrap() + 1..];
                    base64::engine::general_purpose::STANDARD.decode(payload).unwrap()
                }
                Some(uri) => {
                    let name = percent_encoding::percent_decode_str(uri).decode_utf8().unwrap();
                    std::fs::read(dir.join(name.as_ref())).unwrap_or_default()
                }
            };
            buffers.push(data);
        }
        Gltf { path: path.to_path_buf(), json, buffers }
    }

    fn list(&self, key: &str) -> &[Value] {
        self.json[key].as_array().map(|v| v.as_slice()).unwrap_or(&[])
    }

    /// Every element of an accessor, each as its components in f64 (sparse applied).
    pub fn accessor(&self, index: usize) -> Vec<Vec<f64>> {
        let acc = &self.list("accessors")[index];
        let count = idx(&acc["count"]);
        let n = match acc["type"].as_str().unwrap() {
            "SCALAR" => 1,
            "VEC2" => 2,
            "VEC3" => 3,
            "VEC4" | "MAT2" => 4,
            "MAT3" => 9,
            "MAT4" => 16,
            other => panic!("type {other}"),
        };
        let ct = idx(&acc["componentType"]);
        let normalized = acc["normalized"].as_bool().unwrap_or(false);
        let size = match ct {
            5120 | 5121 => 1,
            5122 | 5123 => 2,
            _ => 4,
        };
        assert!(
            size == 4 || !acc["type"].as_str().unwrap().starts_with("MAT"),
            "the oracle does not pad small matrices"
        );
        let read = |b: &[u8]| -> f64 {
            let v = match ct {
                5120 => b[0] as i8 as f64,
                5121 => b[0] as f64,
                5122 => i16::from_le_bytes([b[0], b[1]]) as f64,
                5123 => u16::from_le_bytes([b[0], b[1]]) as f64,
                5125 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                5126 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                other => panic!("componentType {other}"),
            };
            match (normalized, ct) {
                (true, 5120) => (v / 127.0).max(-1.0),
                (true, 5121) => v / 255.0,
                (true, 5122) => (v / 32767.0).max(-1.0),
                (true, 5123) => v / 65535.0,
                _ => v,
            }
        };
        let mut out = vec![vec![0.0; n]; count];
        if let Some(view) = acc["bufferView"].as_u64() {
            let view = &self.list("bufferViews")[view as usize];
            let buf = &self.buffers[idx(&view["buffer"])];
            let start = view["byteOffset"].as_u64().unwrap_or(0) as usize
                + acc["byteOffset"].as_u64().unwrap_or(0) as usize;
            let stride = view["byteStride"].as_u64().map(|s| s as usize).unwrap_or(n * size);
            for (i, e) in out.iter_mut().enumerate() {
                for (k, c) in e.iter_mut().enumerate() {
                    *c = read(&buf[start + i * stride + k * size..]);
                }
            }
        }
        if let Some(sparse) = acc.get("sparse") {
            let m = idx(&sparse["count"]);
            let iv = &self.list("bufferViews")[idx(&sparse["indices"]["bufferView"])];
            let ib = &self.buffers[idx(&iv["buffer"])];
            let istart = iv["byteOffset"].as_u64().unwrap_or(0) as usize
                + sparse["indices"]["byteOffset"].as_u64().unwrap_or(0) as usize;
            let ict = idx(&sparse["indices"]["componentType"]);
            let vv = &self.list("bufferViews")[idx(&sparse["values"]["bufferView"])];
            let vb = &self.buffers[idx(&vv["buffer"])];
            let vstart = vv["byteOffset"].as_u64().unwrap_or(0) as usize
                + sparse["values"]["byteOffset"].as_u64().unwrap_or(0) as usize;
            for k in 0..m {
                let target = match ict {
                    5121 => ib[istart + k] as usize,
                    5123 => u16::from_le_bytes([ib[istart + 2 * k], ib[istart + 2 * k + 1]]) as usize,
                    _ => u32_at(ib, istart + 4 * k),
                };
                for c in 0..n {
                    out[target][c] = read(&vb[vstart + (k * n + c) * size..]);
                }
            }
        }
        out
    }

    /// A node's local matrix: `matrix`, or T·R·S.
    pub fn local(&self, node: usize) -> DMat4 {
        let n = &self.list("nodes")[node];
        let f = |v: &Value| v.as_f64().unwrap();
        if let Some(m) = n["matrix"].as_array() {
            let cols: Vec<f64> = m.iter().map(f).collect();
            return DMat4::from_cols_slice(&cols);
        }
        let v3 = |key: &str, default: DVec3| {
            n[key].as_array().map(|a| DVec3::new(f(&a[0]), f(&a[1]), f(&a[2]))).unwrap_or(default)
        };
        let r = n["rotation"]
            .as_array()
            .map(|a| DQuat::from_xyzw(f(&a[0]), f(&a[1]), f(&a[2]), f(&a[3])).normalize())
            .unwrap_or(DQuat::IDENTITY);
        DMat4::from_translation(v3("translation", DVec3::ZERO))
            * DMat4::from_quat(r)
            * DMat4::from_scale(v3("scale", DVec3::ONE))
    }

    /// The scene shown: `scene`, else scene 0.
    pub fn default_scene(&self) -> usize {
        self.json["scene"].as_u64().unwrap_or(0) as usize
    }

    /// World matrices of every node reachable from the scene, by recursion from its roots.
    pub fn worlds(&self, scene: usize) -> Vec<Option<DMat4>> {
        fn walk(g: &Gltf, node: usize, parent: DMat4, out: &mut Vec<Option<DMat4>>) {
            let w = parent * g.local(node);
            out[node] = Some(w);
            for c in g.list("nodes")[node]["children"].as_array().into_iter().flatten() {
                walk(g, idx(c), w, out);
            }
        }
        let mut out = vec![None; self.list("nodes").len()];
        for r in self.json["scenes"][scene]["nodes"].as_array().unwrap() {
            walk(self, idx(r), DMat4::IDENTITY, &mut out);
        }
        out
    }

    /// Nodes of the scene in SPEC §1 order: depth-first, pre-order, children in order.
    pub fn walk_order(&self, scene: usize) -> Vec<usize> {
        fn walk(g: &Gltf, node: usize, out: &mut Vec<usize>) {
            out.push(node);
            for c in g.list("nodes")[node]["children"].as_array().into_iter().flatten() {
                walk(g, idx(c), out);
            }
        }
        let mut out = Vec::new();
        for r in self.json["scenes"][scene]["nodes"].as_array().unwrap() {
            walk(self, idx(r), &mut out);
        }
        out
    }

    /// Morphed local positions of a primitive: base + Σ wᵢ·targetᵢ with the node's (else the
    /// mesh's) default weights.
    pub fn morphed_positions(&self, node: usize, mesh: usize, primitive: usize) -> Vec<DVec3> {
        let prim = &self.list("meshes")[mesh]["primitives"][primitive];
        let mut pos: Vec<DVec3> = self
            .accessor(idx(&prim["attributes"]["POSITION"]))
            .iter()
            .map(|p| DVec3::new(p[0], p[1], p[2]))
            .collect();
        let weights = self.list("nodes")[node]
            .get("weights")
            .or(self.list("meshes")[mesh].get("weights"))
            .and_then(|w| w.as_array())
            .map(|w| w.iter().map(|v| v.as_f64().unwrap()).collect::<Vec<_>>())
            .unwrap_or_default();
        for (t, target) in prim["targets"].as_array().into_iter().flatten().enumerate() {
            let w = weights.get(t).copied().unwrap_or(0.0);
            if let Some(a) = target.get("POSITION") {
                for (p, d) in pos.iter_mut().zip(self.accessor(idx(a))) {
                    *p += DVec3::new(d[0], d[1], d[2]) * w;
                }
            }
        }
        pos
    }

    /// Per-vertex world matrices of a skinned primitive: Σ wᵢ · world(jointᵢ) · IBMᵢ.
    pub fn skin_matrices(&self, skin: usize, prim: &Value, worlds: &[Option<DMat4>]) -> Vec<DMat4> {
        let skin = &self.list("skins")[skin];
        let joints: Vec<usize> = skin["joints"].as_array().unwrap().iter().map(idx).collect();
        let ibms: Vec<DMat4> = match skin.get("inverseBindMatrices") {
            Some(a) => self.accessor(idx(a)).iter().map(|m| DMat4::from_cols_slice(m)).collect(),
            None => vec![DMat4::IDENTITY; joints.len()],
        };
        let js = self.accessor(idx(&prim["attributes"]["JOINTS_0"]));
        let ws = self.accessor(idx(&prim["attributes"]["WEIGHTS_0"]));
        js.iter()
            .zip(&ws)
            .map(|(j, w)| {
                let mut m = DMat4::ZERO;
                for k in 0..4 {
                    let joint = j[k] as usize;
                    let jw = worlds[joints[joint]].expect("joints are in the scene");
                    m += jw * ibms[joint] * w[k];
                }
                m
            })
            .collect()
    }

    /// The world triangles of the scene, primitive instance by primitive instance, in SPEC §1
    /// order. Only modes 4, 5 and 6 give triangles.
    pub fn instances(&self, scene: usize) -> Vec<Instance> {
        let worlds = self.worlds(scene);
        let mut out = Vec::new();
        for node in self.walk_order(scene) {
            let n = &self.list("nodes")[node];
            let Some(mesh) = n["mesh"].as_u64().map(|m| m as usize) else { continue };
            let copies: Vec<(Option<usize>, DMat4)> = match self.gpu_instances(node) {
                Some(m) => m.into_iter().enumerate().map(|(k, m)| (Some(k), m)).collect(),
                None => vec![(None, DMat4::IDENTITY)],
            };
            for (instance, placed) in copies {
                for (p, prim) in
                    self.list("meshes")[mesh]["primitives"].as_array().unwrap().iter().enumerate()
                {
                    let mode = prim["mode"].as_u64().unwrap_or(4);
                    if !(4..=6).contains(&mode) {
                        continue;
                    }
                    let local = self.morphed_positions(node, mesh, p);
                    let world: Vec<DVec3> = match n["skin"].as_u64() {
                        Some(s) if prim["attributes"].get("JOINTS_0").is_some() => self
                            .skin_matrices(s as usize, prim, &worlds)
                            .iter()
                            .zip(&local)
                            .map(|(m, v)| m.transform_point3(*v))
                            .collect(),
                        _ => local
                            .iter()
                            .map(|v| (worlds[node].unwrap() * placed).transform_point3(*v))
                            .collect(),
                    };
                    let ix: Vec<usize> = match prim.get("indices") {
                        Some(a) => self.accessor(idx(a)).iter().map(|v| v[0] as usize).collect(),
                        None => (0..world.len()).collect(),
                    };
                    let mut triangles = Vec::new();
                    let mut push =
                        |a: usize, b: usize, c: usize| triangles.push([world[a], world[b], world[c]]);
                    match mode {
                        4 => ix.chunks_exact(3).for_each(|t| push(t[0], t[1], t[2])),
                        5 => (0..ix.len().saturating_sub(2)).for_each(|i| {
                            if i % 2 == 0 {
                                push(ix[i], ix[i + 1], ix[i + 2])
                            } else {
                                push(ix[i], ix[i + 2], ix[i + 1])
                            }
                        }),
                        _ => (0..ix.len().saturating_sub(2)).for_each(|i| push(ix[i + 1], ix[i + 2], ix[0])),
                    }
                    if !triangles.is_empty() {
                        out.push(Instance { node, mesh, primitive: p, instance, triangles });
                    }
                }
            }
        }
        out
    }

    /// A node's EXT_mesh_gpu_instancing transforms, each translation · rotation · scale
    /// composed from its own matrices.
    pub fn gpu_instances(&self, node: usize) -> Option<Vec<DMat4>> {
        let attrs = &self.list("nodes")[node]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"];
        let read = |name: &str| attrs.get(name).map(|a| self.accessor(idx(a)));
        let (t, r, s) = (read("TRANSLATION"), read("ROTATION"), read("SCALE"));
        let n = [&t, &r, &s].iter().find_map(|a| a.as_ref().map(|a| a.len()))?;
        Some(
            (0..n)
                .map(|k| {
                    let t = t.as_ref().map_or(DVec3::ZERO, |t| DVec3::new(t[k][0], t[k][1], t[k][2]));
                    let q = r.as_ref().map_or(glam::DQuat::IDENTITY, |r| {
                        glam::DQuat::from_xyzw(r[k][0], r[k][1], r[k][2], r[k][3]).normalize()
                    });
                    let s = s.as_ref().map_or(DVec3::ONE, |s| DVec3::new(s[k][0], s[k][1], s[k][2]));
                    DMat4::from_translation(t) * DMat4::from_quat(q) * DMat4::from_scale(s)
                })
                .collect(),
        )
    }
}

/// Bounds of a list of instances' triangles.
pub fn bounds(instances: &[Instance]) -> (DVec3, DVec3) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for t in instances.iter().flat_map(|i| &i.triangles) {
        for v in t {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
    }
    (lo, hi)
}
