//! What the scene tells about the file (for `inspect` and the scene panel): meshes and
//! their primitives, cameras, names, warnings; and the names of glTF's enums.

use gltf::json::mesh::{Mode, Semantic};
use gltf::json::validation::Checked;
use gltf::json::{self, Root};

use crate::safe::kept;
use crate::scene::accessor;
use crate::scene::{CameraInfo, CameraProjection, MeshInfo, NodeInfo, PrimitiveInfo};

/// Warnings, each said once, and at most [`WARNINGS_MAX`] of them (then how many more).
#[derive(Default)]
pub(super) struct Warnings {
    pub(super) list: Vec<String>,
    pub(super) seen: std::collections::HashSet<String>,
    pub(super) more: usize,
}

/// The most distinct warnings kept; the rest are counted.
pub(super) const WARNINGS_MAX: usize = 200;

impl Warnings {
    pub(super) fn once(&mut self, w: String) {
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

    pub(super) fn into_list(mut self) -> Vec<String> {
        if self.more > 0 {
            self.list.push(format!("… and {} more warnings", self.more));
        }
        self.list
    }
}

/// A name from the file as kept: a very long one is cut once, here (see [`kept`]).
pub(super) fn kept_name(n: &Option<String>) -> Option<String> {
    n.clone().map(kept)
}

/// A POSITION accessor of a type glTF does not allow: integers without KHR_mesh_quantization
/// declared, or 32-bit integers at all. Such files are read as the numbers say, with a
/// warning, since other viewers may refuse or misread them.
pub(super) fn position_type_warning(root: &Root, pos: usize) -> Option<String> {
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

pub(super) fn position_accessor(prim: &json::mesh::Primitive) -> Option<usize> {
    prim.attributes.iter().find_map(|(k, v)| match k {
        Checked::Valid(Semantic::Positions) => Some(v.value()),
        _ => None,
    })
}

pub(super) fn attribute(prim: &json::mesh::Primitive, f: impl Fn(&Semantic) -> bool) -> Option<usize> {
    prim.attributes.iter().find_map(|(k, v)| match k {
        Checked::Valid(s) if f(s) => Some(v.value()),
        _ => None,
    })
}

pub(super) fn has_attribute(prim: &json::mesh::Primitive, f: impl Fn(&Semantic) -> bool) -> bool {
    attribute(prim, f).is_some()
}

/// The accessor of the attribute named `name` (`POSITION`, `TEXCOORD_0`, `_CUSTOM`, …).
pub(super) fn attribute_by_name(prim: &json::mesh::Primitive, name: &str) -> Option<usize> {
    prim.attributes.iter().find(|(k, _)| semantic_name(k) == name).map(|(_, v)| v.value())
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

pub(super) fn mesh_infos(root: &Root) -> Vec<MeshInfo> {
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
                        declared: None,
                    }
                })
                .collect(),
        })
        .collect()
}

pub(super) fn camera_infos(
    root: &Root,
    nodes: &[NodeInfo],
    order: &[usize],
) -> Result<Vec<CameraInfo>, String> {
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
