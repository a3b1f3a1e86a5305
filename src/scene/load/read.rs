//! Reading the geometry: each primitive instance's positions in world space (posed), its
//! indices expanded into triangles, straight into the world arrays.

use std::collections::HashSet;

use glam::{DMat4, DVec3};
use gltf::json::Root;
use gltf::json::mesh::Mode;
use rayon::prelude::*;

use super::info::Warnings;
use super::look::Look;
use super::plan::{Plan, Plans};
use super::pose::{apply_morph, apply_skin};
use super::{INSTANCING, go_on};
use crate::scene::accessor::{self, Views};
use crate::scene::{Bounds, MeshInfo, NodeInfo, PrimitiveInstance, Progress};

/// The world geometry of the scene shown.
pub(super) struct Geometry {
    pub(super) vertices: Vec<DVec3>,
    pub(super) triangles: Vec<[u32; 3]>,
    pub(super) primitives: Vec<PrimitiveInstance>,
    /// Per node, the world triangles it contributes.
    pub(super) node_triangles: Vec<usize>,
}

/// Reads every primitive instance, in walk order, into arrays reserved for the exact counts.
#[allow(clippy::too_many_arguments)]
pub(super) fn geometry(
    root: &Root,
    views: &Views,
    plans: &Plans,
    nodes: &[NodeInfo],
    (planned, planned_vertices, planned_instances): (u64, u64, usize),
    (meshes, mut look): (&mut [MeshInfo], Option<&mut Look>),
    warnings: &mut Warnings,
    progress: &Progress,
) -> Result<Geometry, String> {
    let mut vertices: Vec<DVec3> = Vec::new();
    vertices
        .try_reserve_exact(planned_vertices as usize)
        .map_err(|_| format!("cannot allocate {planned_vertices} world vertices"))?;
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    triangles
        .try_reserve_exact(planned as usize)
        .map_err(|_| format!("cannot allocate {planned} world triangles"))?;
    let mut primitives = Vec::with_capacity(planned_instances);
    let mut node_triangles = vec![0usize; nodes.len()];
    let mut scratch = Vec::new();
    let mut warned_leftover = HashSet::new();
    progress.phase("reading the geometry");
    for inst in &plans.instances {
        let prims = &plans.prims[inst.mesh];
        let copies = match &inst.gpu {
            Some(g) if !prims.is_empty() => {
                let here = format!("nodes[{}].extensions.{INSTANCING}", inst.node);
                Some(g.matrices(root, views, &here)?)
            }
            _ => None,
        };
        let copies: Vec<Option<(u32, &DMat4)>> = match &copies {
            Some(m) => m.iter().enumerate().map(|(k, m)| Some((k as u32, m))).collect(),
            None => vec![None],
        };
        for (copy, pp) in copies.iter().flat_map(|c| prims.iter().map(move |p| (*c, p))) {
            go_on(progress)?;
            progress.fraction(triangles.len() as f64 / planned.max(1) as f64);
            let plan = inst.plan(pp, nodes, copy);
            let here = format!("meshes[{}].primitives[{}]", plan.mesh, plan.primitive);
            let prim = &root.meshes[plan.mesh].primitives[plan.primitive];
            let base = vertices.len();
            let vcount = read_world_positions(root, views, &plan, pp.pos, nodes, &mut vertices)
                .map_err(|e| format!("{here}: {e}"))?;
            if base + vcount > u32::MAX as usize {
                return Err("the scene has more than 4 billion world vertices".into());
            }
            if let Some(look) = look.as_deref_mut() {
                look.primitive(root, views, &plan, base, vcount, warnings);
            }
            let first = triangles.len();
            scratch.clear();
            let mut direct = None;
            let index_type = match prim.indices.map(|i| i.value()) {
                Some(ix) if plan.mode == Mode::Triangles => {
                    let (l, leftover) = accessor::read_triangles(
                        root,
                        views,
                        ix,
                        &format!("{here}.indices"),
                        vcount,
                        base as u32,
                        &mut triangles,
                    )?;
                    direct = Some(leftover);
                    Some(l.type_name())
                }
                Some(ix) => {
                    let l = accessor::read_indices(
                        root,
                        views,
                        ix,
                        &format!("{here}.indices"),
                        vcount,
                        &mut scratch,
                    )?;
                    Some(l.type_name())
                }
                None => None,
            };
            let leftover = match direct {
                Some(leftover) => leftover,
                None => expand(
                    plan.mode,
                    if index_type.is_some() { Some(&scratch) } else { None },
                    vcount,
                    base as u32,
                    &mut triangles,
                ),
            };
            if leftover > 0 && warned_leftover.insert((plan.mesh, plan.primitive)) {
                warnings.once(format!(
                    "{here}: the last {leftover} indices do not form a triangle and are ignored"
                ));
            }
            let count = triangles.len() - first;
            node_triangles[plan.node] += count;
            if count > 0 {
                primitives.push(PrimitiveInstance {
                    node: plan.node as u32,
                    mesh: plan.mesh as u32,
                    primitive: plan.primitive as u32,
                    instance: plan.instance,
                    first: first as u32,
                    count: count as u32,
                    mirrored: plan.world.determinant() < 0.0 && plan.skin.is_none(),
                });
                if let Some(look) = look.as_deref_mut() {
                    look.push_material(root, &plan);
                }
            }
            let info = &mut meshes[plan.mesh].primitives[plan.primitive];
            info.triangles = count;
            info.index_type = index_type;
        }
    }
    Ok(Geometry { vertices, triangles, primitives, node_triangles })
}

/// Reads a primitive's positions in world space into `out` (morph targets and skins applied),
/// returning the vertex count.
fn read_world_positions(
    root: &Root,
    views: &Views,
    plan: &Plan,
    pos: usize,
    nodes: &[NodeInfo],
    out: &mut Vec<DVec3>,
) -> Result<usize, String> {
    let l = accessor::layout(root, pos)?;
    if l.dims != 3 {
        return Err(format!("attributes.POSITION (accessors[{pos}]) has {} components, not 3", l.dims));
    }
    let base = out.len();
    out.try_reserve(l.count).map_err(|_| format!("cannot allocate {} vertices", l.count))?;
    accessor::read_vec3(root, views, pos, "POSITION", out)?;
    let local = &mut out[base..];
    if let Some(w) = plan.weights {
        apply_morph(root, views, plan, w, local)?;
    }
    if let Some(skin) = plan.skin {
        apply_skin(root, views, plan, skin, nodes, local)?;
    } else {
        let m = plan.world;
        if m != DMat4::IDENTITY {
            let apply = |p: &mut DVec3| *p = m.transform_point3(*p);
            if local.len() > 1 << 16 {
                local.par_iter_mut().for_each(apply);
            } else {
                local.iter_mut().for_each(apply);
            }
        }
    }
    let limit = crate::geom::RAY_LIMIT;
    let bad = |p: &DVec3| !p.is_finite() || p.abs().max_element() > limit;
    let first_bad = if local.len() > 1 << 16 {
        local.par_iter().with_min_len(1 << 14).position_first(bad)
    } else {
        local.iter().position(bad)
    };
    if let Some(k) = first_bad {
        let why = if local[k].is_finite() {
            "lies beyond ±1e100, too far out to solve in f64"
        } else {
            "is not finite"
        };
        return Err(format!("attributes.POSITION (accessors[{pos}]): vertex {k} {why}"));
    }
    Ok(l.count)
}

/// Expands a primitive's indices (or `0..vcount` when not indexed) into triangles, offset by
/// `base`. Returns the number of trailing indices that form no triangle.
fn expand(mode: Mode, indices: Option<&[u32]>, vcount: usize, base: u32, out: &mut Vec<[u32; 3]>) -> usize {
    let n = indices.map(|i| i.len()).unwrap_or(vcount);
    let at = |k: usize| -> u32 { base + indices.map(|i| i[k]).unwrap_or(k as u32) };
    match mode {
        Mode::Triangles => {
            match indices {
                Some(ix) => out.extend(ix.chunks_exact(3).map(|t| [base + t[0], base + t[1], base + t[2]])),
                None => out.extend((0..n / 3).map(|t| {
                    let k = base + 3 * t as u32;
                    [k, k + 1, k + 2]
                })),
            }
            n % 3
        }
        Mode::TriangleStrip => {
            // glTF: p_i = {v_i, v_{i+(1+i%2)}, v_{i+(2−i%2)}}.
            for i in 0..n.saturating_sub(2) {
                let odd = i % 2;
                out.push([at(i), at(i + 1 + odd), at(i + 2 - odd)]);
            }
            0
        }
        Mode::TriangleFan => {
            // glTF: p_i = {v_{i+1}, v_{i+2}, v_0}.
            for i in 0..n.saturating_sub(2) {
                out.push([at(i + 1), at(i + 2), at(0)]);
            }
            0
        }
        _ => 0,
    }
}

pub(super) fn bounds_of(vertices: &[DVec3], triangles: &[[u32; 3]]) -> Option<Bounds> {
    let fold = |b: Option<Bounds>, t: &[u32; 3]| {
        let mut b = b.unwrap_or(Bounds::point(vertices[t[0] as usize]));
        for &v in t {
            b.include(vertices[v as usize]);
        }
        Some(b)
    };
    if triangles.len() > 1 << 16 {
        triangles.par_chunks(1 << 14).map(|c| c.iter().fold(None, fold)).reduce(
            || None,
            |a, b| match (a, b) {
                (Some(a), Some(b)) => Some(a.union(&b)),
                (a, None) => a,
                (None, b) => b,
            },
        )
    } else {
        triangles.iter().fold(None, fold)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_follow_the_gltf_spec() {
        let mut out = Vec::new();
        expand(Mode::TriangleStrip, None, 5, 10, &mut out);
        assert_eq!(out, vec![[10, 11, 12], [11, 13, 12], [12, 13, 14]]);
        out.clear();
        expand(Mode::TriangleFan, Some(&[7, 8, 9, 6]), 10, 0, &mut out);
        assert_eq!(out, vec![[8, 9, 7], [9, 6, 7]]);
        out.clear();
        assert_eq!(expand(Mode::Triangles, Some(&[0, 1, 2, 3]), 4, 1, &mut out), 1);
        assert_eq!(out, vec![[1, 2, 3]]);
    }
}
