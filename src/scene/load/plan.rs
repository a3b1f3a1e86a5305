//! The plan: which node uses which mesh (the instances), how each instanced mesh's
//! primitives are read (decided once per mesh), and what that implies — counted from the
//! JSON before anything large is allocated ([`crate::scene::budget`]) — and the exact counts
//! once the data is there.

use std::collections::HashMap;

use glam::DMat4;
use gltf::json::Root;
use gltf::json::mesh::{Mode, Semantic};
use gltf::json::validation::Checked;

use super::info::{Warnings, attribute, has_attribute, position_accessor, position_type_warning};
use super::instancing::GpuInstances;
use super::pose::morph_weights;
use super::{DRACO, INSTANCING, LoadOptions};
use crate::scene::accessor::{self, Views};
use crate::scene::budget::{self, Work};
use crate::scene::{MeshInfo, NodeInfo};

/// The most elements that accessors without a bufferView may expand to over all their
/// instances (beyond what they hold once each).
const DATALESS_SCENE_MAX: u64 = 1 << 20;

/// Refuse to build more world triangles than u32 ids can name.
const MAX_TRIANGLES: u64 = u32::MAX as u64 - 1;

/// How one primitive of a mesh is read: the same for every node that instantiates the mesh.
#[derive(Debug, Clone, Copy)]
pub(super) struct PrimPlan {
    pub(super) primitive: usize,
    pub(super) mode: Mode,
    /// The POSITION accessor.
    pub(super) pos: usize,
    /// It has JOINTS_0 (skinned when its node has a skin).
    pub(super) joints: bool,
    /// Morph targets.
    pub(super) targets: usize,
    /// Its data is Draco-compressed with no fallback: decoded before it is read.
    pub(super) draco: bool,
}

/// One node's use of a mesh.
pub(super) struct Instance {
    pub(super) node: usize,
    pub(super) mesh: usize,
    pub(super) skin: Option<usize>,
    /// The node's (else the mesh's) morph weights.
    pub(super) weights: Option<Vec<f64>>,
    /// `EXT_mesh_gpu_instancing`: the mesh is drawn once per instance.
    pub(super) gpu: Option<GpuInstances>,
}

/// One primitive of one instance, as the readers take it.
pub(super) struct Plan<'a> {
    pub(super) node: usize,
    pub(super) mesh: usize,
    pub(super) primitive: usize,
    pub(super) world: DMat4,
    /// The GPU instance (`EXT_mesh_gpu_instancing`), when the node has them.
    pub(super) instance: Option<u32>,
    pub(super) mode: Mode,
    /// The skin, when the node has one and the primitive has joints.
    pub(super) skin: Option<usize>,
    /// Morph weights, when any of the primitive's targets has a non-zero one.
    pub(super) weights: Option<&'a [f64]>,
}

impl Instance {
    /// How many times the mesh is drawn: its GPU instances, else once.
    pub(super) fn copies(&self) -> u64 {
        self.gpu.map_or(1, |g| g.count)
    }

    /// The plan of primitive `p` at this node, or at GPU instance `k` of it (placed by
    /// `local`, on top of the node's world transform).
    pub(super) fn plan<'a>(
        &'a self,
        p: &PrimPlan,
        nodes: &[NodeInfo],
        copy: Option<(u32, &DMat4)>,
    ) -> Plan<'a> {
        let world = nodes[self.node].world;
        Plan {
            node: self.node,
            mesh: self.mesh,
            primitive: p.primitive,
            world: copy.map_or(world, |(_, m)| world * *m),
            instance: copy.map(|(k, _)| k),
            mode: p.mode,
            skin: self.skin.filter(|_| p.joints),
            weights: self.active_weights(p).map(|_| self.weights.as_deref().unwrap_or_default()),
        }
    }

    /// How many of `p`'s targets have a non-zero weight here (`None` when none).
    pub(super) fn active_weights(&self, p: &PrimPlan) -> Option<usize> {
        let w = self.weights.as_deref()?;
        let active = w.iter().take(p.targets).filter(|v| **v != 0.0).count();
        (active > 0).then_some(active)
    }
}

/// The instances and each instanced mesh's primitive plans.
pub(super) struct Plans {
    /// One per node of the walk that has a mesh, in walk order.
    pub(super) instances: Vec<Instance>,
    /// How many instances each mesh has (nodes, times their GPU instances).
    pub(super) instanced: Vec<u64>,
    /// Per mesh, how its primitives are read (empty for a mesh no node of the scene uses).
    pub(super) prims: Vec<Vec<PrimPlan>>,
}

impl Plans {
    /// Some node is skinned by a skin whose mesh has joints.
    pub(super) fn uses_skin(&self) -> bool {
        self.instances.iter().any(|i| i.skin.is_some() && self.prims[i.mesh].iter().any(|p| p.joints))
    }

    /// Some primitive instance has morph targets with a weight.
    pub(super) fn uses_morph(&self) -> bool {
        self.instances.iter().any(|i| self.prims[i.mesh].iter().any(|p| i.active_weights(p).is_some()))
    }
}

/// The instances of the walk, then how each instanced mesh's primitives are read; a
/// primitive that cannot be read is skipped with a warning (and noted in `meshes`).
pub(super) fn plan(
    root: &Root,
    order: &[usize],
    meshes: &mut [MeshInfo],
    warnings: &mut Warnings,
) -> Result<Plans, String> {
    let mut instances = Vec::new();
    let mut instanced = vec![0u64; root.meshes.len()];
    for &n in order {
        let node = &root.nodes[n];
        let Some(mesh_index) = node.mesh.map(|m| m.value()) else { continue };
        let mesh = root
            .meshes
            .get(mesh_index)
            .ok_or_else(|| format!("nodes[{n}].mesh: mesh {mesh_index} does not exist"))?;
        let mut gpu = GpuInstances::of(root, n, node)?;
        if gpu.is_some_and(|g| g.accessors().next().is_none()) {
            warnings.once(format!(
                "nodes[{n}].extensions.{INSTANCING} has no TRANSLATION, ROTATION or SCALE: one instance, at the node"
            ));
            gpu = None;
        }
        if gpu.is_some() && node.skin.is_some() {
            warnings.once(format!(
                "nodes[{n}]: {INSTANCING} on a skinned node is ignored (skinned vertices follow their joints)"
            ));
            gpu = None;
        }
        let skin = match node.skin.map(|s| s.value()) {
            Some(s) if s >= root.skins.len() => {
                return Err(format!("nodes[{n}].skin: skin {s} does not exist"));
            }
            other => other,
        };
        let copies = gpu.map_or(1, |g| g.count);
        instanced[mesh_index] = instanced[mesh_index].saturating_add(copies);
        instances.push(Instance { node: n, mesh: mesh_index, skin, weights: morph_weights(node, mesh), gpu });
    }
    let mut prims: Vec<Vec<PrimPlan>> = vec![Vec::new(); root.meshes.len()];
    for (mesh_index, mesh) in root.meshes.iter().enumerate() {
        if instanced[mesh_index] == 0 {
            continue;
        }
        for (p, prim) in mesh.primitives.iter().enumerate() {
            if let Some(plan) =
                primitive_plan(root, mesh_index, p, prim, &mut meshes[mesh_index].primitives[p], warnings)?
            {
                prims[mesh_index].push(plan);
            }
        }
    }
    Ok(Plans { instances, instanced, prims })
}

/// How primitive `p` of mesh `mesh_index` is read, or `None` when it is skipped (points and
/// lines, no POSITION). Draco without a fallback is decoded before it is read.
fn primitive_plan(
    root: &Root,
    mesh_index: usize,
    p: usize,
    prim: &gltf::json::mesh::Primitive,
    info: &mut crate::scene::PrimitiveInfo,
    warnings: &mut Warnings,
) -> Result<Option<PrimPlan>, String> {
    let here = format!("meshes[{mesh_index}].primitives[{p}]");
    let mode = match prim.mode {
        Checked::Valid(m) => m,
        Checked::Invalid => return Err(format!("{here}.mode is not a valid primitive mode")),
    };
    if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
        let why = format!("mode {} skipped (trisect casts against triangles only)", info.mode);
        warnings.once(format!("{here}: {why}"));
        info.skipped = Some(why);
        return Ok(None);
    }
    let Some(pos) = position_accessor(prim) else {
        let why = "no POSITION attribute: skipped".to_string();
        warnings.once(format!("{here}: {why}"));
        info.skipped = Some(why);
        return Ok(None);
    };
    let mut draco = false;
    if prim.extensions.as_ref().is_some_and(|e| e.others.contains_key(DRACO)) {
        let has_fallback = root.accessors.get(pos).is_some_and(|a| a.buffer_view.is_some());
        if !has_fallback || root.extensions_required.iter().any(|e| e == DRACO) {
            if super::draco::extension(prim).is_none() || prim.indices.is_none() || mode != Mode::Triangles {
                return Err(format!(
                    "{here}.extensions.{DRACO} needs a bufferView, attributes, indices and TRIANGLES"
                ));
            }
            draco = true;
            let n = prim.indices.map(|i| i.value()).unwrap_or(pos);
            let n = root.accessors.get(n).map_or(0, |a| a.count.0 as usize);
            info.declared = Some(n / 3);
        } else {
            warnings.once(format!("{here}: {DRACO} ignored; reading the uncompressed fallback"));
        }
    }
    if let Some(w) = position_type_warning(root, pos) {
        warnings.once(format!("{here}.attributes.POSITION: {w}"));
    }
    Ok(Some(PrimPlan {
        primitive: p,
        mode,
        pos,
        joints: has_attribute(prim, |s| matches!(s, Semantic::Joints(0))),
        targets: prim.targets.as_ref().map(|t| t.len()).unwrap_or(0),
        draco,
    }))
}

/// Counts before allocating: what the plans imply, from the JSON alone, checked against
/// what trisect can index, the triangle ceiling, and the allowance of accessors without a
/// bufferView. The work and what contributes most to it (for later messages).
pub(super) fn count(root: &Root, plans: &Plans, opts: &LoadOptions) -> Result<(Work, String), String> {
    let (work, biggest) = estimate_work(root, &plans.instances, &plans.prims, &plans.instanced);
    if work.triangles > MAX_TRIANGLES {
        return Err(format!(
            "the scene expands to {} world triangles, more than trisect can index ({MAX_TRIANGLES})",
            work.triangles
        ));
    }
    if work.vertices > u32::MAX as u64 {
        return Err(format!(
            "the scene expands to {} world vertices, more than trisect can index ({})",
            work.vertices,
            u32::MAX
        ));
    }
    // The ceiling needs no data: checked before any buffer is read, and before anything
    // loops over primitive instances (which it bounds).
    budget::check_ceiling(&work, budget::Limits::new(opts.max_triangles), &biggest)?;
    check_dataless(root, &plans.instances, &plans.prims)?;
    let work = Work { morph: morph_work(root, &plans.instances, &plans.prims), ..work };
    Ok((work, biggest))
}

/// The exact counts, now that every count is checked against its data: world triangles,
/// world vertices and primitive instances. Every instance gets its own world vertices, so
/// they are counted per instance.
pub(super) fn exact(root: &Root, views: &Views, plans: &Plans) -> Result<(u64, u64, usize), String> {
    let mut counts = HashMap::new();
    for (mesh, prims) in plans.prims.iter().enumerate() {
        if plans.instanced[mesh] == 0 {
            continue;
        }
        for p in prims {
            counts.insert((mesh, p.primitive), triangle_count(root, views, mesh, p)?);
        }
    }
    let (mut triangles, mut vertices, mut instances) = (0u64, 0u64, 0usize);
    for inst in &plans.instances {
        if let Some(g) = &inst.gpu {
            g.check(root, views).map_err(|e| format!("nodes[{}].extensions.{INSTANCING}: {e}", inst.node))?;
        }
        let copies = inst.copies();
        for p in &plans.prims[inst.mesh] {
            let (v, n) = counts[&(inst.mesh, p.primitive)];
            triangles += n as u64 * copies;
            vertices += v as u64 * copies;
            instances += copies as usize;
        }
    }
    Ok((triangles, vertices, instances))
}

pub(super) fn needed_accessors(
    root: &Root,
    instances: &[Instance],
    prim_plans: &[Vec<PrimPlan>],
) -> Vec<usize> {
    let mut out = Vec::new();
    for (mesh, plans) in prim_plans.iter().enumerate() {
        for p in plans {
            let prim = &root.meshes[mesh].primitives[p.primitive];
            out.push(p.pos);
            out.extend(prim.indices.map(|i| i.value()));
            if p.joints {
                for set in 0..4 {
                    out.extend(attribute(prim, |x| *x == Semantic::Joints(set)));
                    out.extend(attribute(prim, |x| *x == Semantic::Weights(set)));
                }
            }
        }
    }
    // Per instance: morph targets with a weight, and skins' inverse bind matrices.
    let mut targets_of = vec![false; root.meshes.len()];
    let mut skins = vec![false; root.skins.len()];
    for inst in instances {
        let plans = &prim_plans[inst.mesh];
        if let Some(g) = &inst.gpu
            && !plans.is_empty()
        {
            out.extend(g.accessors());
        }
        if !targets_of[inst.mesh] && plans.iter().any(|p| inst.active_weights(p).is_some()) {
            targets_of[inst.mesh] = true;
            for p in plans {
                let prim = &root.meshes[inst.mesh].primitives[p.primitive];
                for t in prim.targets.iter().flatten() {
                    out.extend(t.positions.map(|p| p.value()));
                }
            }
        }
        if let Some(s) = inst.skin
            && plans.iter().any(|p| p.joints)
        {
            skins[s] = true;
        }
    }
    for (s, used) in skins.iter().enumerate() {
        if *used {
            out.extend(root.skins[s].inverse_bind_matrices.map(|a| a.value()));
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// Accessors without a bufferView (zeros, backed by no bytes) used by the scene: each no
/// larger than [`budget::dataless_cap`], and all of them, over every instance, no more than
/// they hold once each or [`DATALESS_SCENE_MAX`]: instancing must not multiply them.
fn check_dataless(root: &Root, instances: &[Instance], prim_plans: &[Vec<PrimPlan>]) -> Result<(), String> {
    let (mut dataless, mut distinct) = (0u64, HashMap::new());
    for inst in instances {
        for p in prim_plans[inst.mesh].iter().filter(|p| !p.draco) {
            let prim = &root.meshes[inst.mesh].primitives[p.primitive];
            let roles = [(Some(p.pos), "attributes.POSITION"), (prim.indices.map(|i| i.value()), "indices")];
            for (a, role) in roles {
                let Some(acc) = a.and_then(|a| root.accessors.get(a)) else { continue };
                if acc.buffer_view.is_some() {
                    continue;
                }
                let a = a.expect("present");
                if !budget::sparse_consistent(root, acc) {
                    continue; // its sparse views are too short: the load says so, exactly
                }
                if acc.count.0 > budget::dataless_cap(root, acc) {
                    return Err(format!(
                        "meshes[{}].primitives[{}].{role}: accessors[{a}]: count {} without a bufferView is implausible: refused",
                        inst.mesh, p.primitive, acc.count.0
                    ));
                }
                dataless = dataless.saturating_add(acc.count.0);
                distinct.insert(a, acc.count.0);
            }
        }
    }
    let cap = distinct.values().sum::<u64>().max(DATALESS_SCENE_MAX);
    if dataless > cap {
        return Err(format!(
            "accessors without a bufferView expand to {dataless} world elements across instances, more than {cap}: refused"
        ));
    }
    Ok(())
}

/// Morph-target vertex updates over every instance: per instance with weights, its mesh's
/// primitives that have targets (a loop over primitive instances, which the ceiling bounds).
fn morph_work(root: &Root, instances: &[Instance], prim_plans: &[Vec<PrimPlan>]) -> u64 {
    let morphed: Vec<Vec<&PrimPlan>> =
        prim_plans.iter().map(|plans| plans.iter().filter(|p| p.targets > 0).collect()).collect();
    let mut work = 0u64;
    for inst in instances.iter().filter(|i| i.weights.as_ref().is_some_and(|w| !w.is_empty())) {
        for p in &morphed[inst.mesh] {
            if let Some(active) = inst.active_weights(p) {
                let per_copy = budget::elements(root, p.pos).saturating_mul(active as u64);
                work = work.saturating_add(per_copy.saturating_mul(inst.copies()));
            }
        }
    }
    work
}

/// The bytes the needed compressed views decode to.
pub(super) fn decoded_views(root: &Root, needed_views: &[bool]) -> u64 {
    root.buffer_views
        .iter()
        .zip(needed_views)
        .filter(|(_, n)| **n)
        .map(|(v, _)| budget::decoded_bytes(v))
        .fold(0u64, u64::saturating_add)
}

/// The work the plans imply, from the JSON ([`budget`]), and what contributes most to it
/// (named for the message).
fn estimate_work(
    root: &Root,
    instances: &[Instance],
    prim_plans: &[Vec<PrimPlan>],
    instanced: &[u64],
) -> (Work, String) {
    let mut work = Work::default();
    // Per mesh: (triangles, vertices, primitives) of one instance.
    let mut per_mesh = vec![(0u64, 0u64, 0u64); root.meshes.len()];
    for (mesh, plans) in prim_plans.iter().enumerate() {
        if instanced[mesh] == 0 {
            continue;
        }
        for p in plans {
            let prim = &root.meshes[mesh].primitives[p.primitive];
            let v = budget::elements(root, p.pos);
            let n = prim.indices.map(|i| budget::elements(root, i.value())).unwrap_or(v);
            let t = if p.mode == Mode::Triangles { n / 3 } else { n.saturating_sub(2) };
            let m = &mut per_mesh[mesh];
            *m = (m.0.saturating_add(t), m.1.saturating_add(v), m.2 + 1);
            if p.joints {
                work.skinned_max = work.skinned_max.max(v);
            }
            if p.mode != Mode::Triangles && prim.indices.is_some() {
                work.indices_max = work.indices_max.max(n);
            }
        }
    }
    for inst in instances {
        let (t, v, p) = per_mesh[inst.mesh];
        let k = inst.copies();
        work.triangles = work.triangles.saturating_add(t.saturating_mul(k));
        work.vertices = work.vertices.saturating_add(v.saturating_mul(k));
        work.instances = work.instances.saturating_add(p.saturating_mul(k));
    }
    let biggest = (0..root.meshes.len())
        .filter(|&m| instanced[m] > 0)
        .max_by_key(|&m| {
            (per_mesh[m].0.saturating_mul(instanced[m]), per_mesh[m].2.saturating_mul(instanced[m]))
        })
        .map(|m| {
            let (t, _, p) = per_mesh[m];
            format!(
                "the most from meshes[{m}]: {} primitives and {} triangles, {} times",
                budget::group(p),
                budget::group(t),
                budget::group(instanced[m])
            )
        })
        .unwrap_or_else(|| "no mesh".into());
    (work, biggest)
}

pub(super) fn needed_views_and_buffers(
    root: &Root,
    accessors: &[usize],
) -> Result<(Vec<bool>, Vec<bool>), String> {
    let mut views = vec![false; root.buffer_views.len()];
    let mut mark = |v: usize, path: &str| -> Result<(), String> {
        match views.get_mut(v) {
            Some(m) => {
                *m = true;
                Ok(())
            }
            None => Err(format!("{path}: bufferView {v} does not exist")),
        }
    };
    for &a in accessors {
        let acc = root.accessors.get(a).ok_or_else(|| format!("accessors[{a}] does not exist"))?;
        if let Some(v) = acc.buffer_view {
            mark(v.value(), &format!("accessors[{a}].bufferView"))?;
        }
        if let Some(s) = &acc.sparse {
            mark(s.indices.buffer_view.value(), &format!("accessors[{a}].sparse.indices"))?;
            mark(s.values.buffer_view.value(), &format!("accessors[{a}].sparse.values"))?;
        }
    }
    let mut buffers = vec![false; root.buffers.len()];
    for (i, v) in root.buffer_views.iter().enumerate() {
        if !views[i] {
            continue;
        }
        for b in accessor::view_buffers(v) {
            *buffers.get_mut(b).ok_or_else(|| format!("bufferViews[{i}]: buffer {b} does not exist"))? = true;
        }
    }
    Ok((views, buffers))
}

/// (vertices, triangles) of one primitive, from checked counts. POSITION is checked even
/// when indexed: its count sizes the vertex array.
fn triangle_count(
    root: &Root,
    views: &Views,
    mesh: usize,
    plan: &PrimPlan,
) -> Result<(usize, usize), String> {
    let prim = &root.meshes[mesh].primitives[plan.primitive];
    let here = format!("meshes[{mesh}].primitives[{}]", plan.primitive);
    let vertices =
        checked_count(root, views, plan.pos).map_err(|e| format!("{here}.attributes.POSITION: {e}"))?;
    let n = match prim.indices {
        Some(i) => checked_count(root, views, i.value()).map_err(|e| format!("{here}.indices: {e}"))?,
        None => vertices,
    };
    let triangles = match plan.mode {
        Mode::Triangles => n / 3,
        _ => n.saturating_sub(2),
    };
    Ok((vertices, triangles))
}

/// An accessor's count after checking that its data really holds that many elements.
fn checked_count(root: &Root, views: &Views, index: usize) -> Result<usize, String> {
    let l = accessor::check_extent(root, views, index)?;
    let acc = &root.accessors[index];
    if acc.buffer_view.is_none() {
        // An all-zero accessor's count is backed by no data, so cap it by the sparse data it
        // carries (if any).
        let sparse = acc.sparse.as_ref().map(|s| s.count.0).unwrap_or(0);
        if l.count as u64 > sparse.saturating_mul(1024).max(1 << 20) {
            return Err(format!(
                "accessors[{index}]: count {} without a bufferView is implausible: refused",
                l.count
            ));
        }
    }
    Ok(l.count)
}
