//! The static pose: morph targets at their default weights, skins at their joints' rest
//! transforms (the skinned node's own transform is then ignored, as glTF says).

use glam::{DMat4, DVec3};
use gltf::json::mesh::Semantic;
use gltf::json::{self, Root};

use super::info::attribute;
use super::plan::Plan;
use crate::scene::NodeInfo;
use crate::scene::accessor::{self, Views};

pub(super) fn morph_weights(node: &json::Node, mesh: &json::Mesh) -> Option<Vec<f64>> {
    node.weights.as_ref().or(mesh.weights.as_ref()).map(|w| w.iter().map(|v| *v as f64).collect())
}

pub(super) fn apply_morph(
    root: &Root,
    views: &Views,
    plan: &Plan,
    weights: &[f64],
    local: &mut [DVec3],
) -> Result<(), String> {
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

pub(super) fn apply_skin(
    root: &Root,
    views: &Views,
    plan: &Plan,
    skin: usize,
    nodes: &[NodeInfo],
    local: &mut [DVec3],
) -> Result<(), String> {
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
