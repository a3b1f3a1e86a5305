//! `EXT_mesh_gpu_instancing`: a node that draws its mesh once per instance, each instance
//! placed by its own translation, rotation and scale (read from accessors, one element per
//! instance) on top of the node's world transform.
//!
//! Numbering (SPEC §1 extended): such a node contributes instance 0's primitives, then
//! instance 1's, and so on; each triangle's origin names its instance.

use glam::{DMat4, DQuat, DVec3};
use gltf::json::accessor::ComponentType;
use gltf::json::{self, Root};

use super::INSTANCING;
use crate::scene::accessor::{self, Views};

/// The per-instance accessors of one node, and how many instances they declare.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct GpuInstances {
    translation: Option<usize>,
    rotation: Option<usize>,
    scale: Option<usize>,
    /// Instances, as the accessors' `count` declares (checked against their data by
    /// [`GpuInstances::check`] before anything is read).
    pub(super) count: u64,
}

impl GpuInstances {
    /// The node's instancing, if it has the extension: `Ok(None)` without it, an error naming
    /// the attribute when it is malformed. An extension with none of the three attributes is
    /// one instance at the node (with a warning from the caller).
    pub(super) fn of(root: &Root, n: usize, node: &json::Node) -> Result<Option<GpuInstances>, String> {
        let Some(ext) = node.extensions.as_ref().and_then(|e| e.others.get(INSTANCING)) else {
            return Ok(None);
        };
        let here = format!("nodes[{n}].extensions.{INSTANCING}");
        let attributes = match ext.get("attributes") {
            Some(serde_json::Value::Object(a)) => a,
            Some(_) => return Err(format!("{here}.attributes is not an object")),
            None => return Err(format!("{here} has no attributes")),
        };
        let mut count: Option<(u64, &str)> = None;
        let mut pick = |name: &'static str, dims: usize| -> Result<Option<usize>, String> {
            let Some(v) = attributes.get(name) else { return Ok(None) };
            let path = format!("{here}.attributes.{name}");
            let a = v
                .as_u64()
                .and_then(|a| usize::try_from(a).ok())
                .ok_or_else(|| format!("{path} is not an accessor index"))?;
            let l = accessor::layout(root, a).map_err(|e| format!("{path}: {e}"))?;
            if l.dims != dims || l.columns != 1 {
                return Err(format!("{path} (accessors[{a}]) has {} components, not {dims}", l.dims));
            }
            let float_or_norm = l.component == ComponentType::F32
                || (l.normalized && matches!(l.component, ComponentType::I8 | ComponentType::I16))
                || (name != "ROTATION"
                    && l.normalized
                    && matches!(l.component, ComponentType::U8 | ComponentType::U16));
            if !float_or_norm {
                return Err(format!(
                    "{path} (accessors[{a}]) is {}: {INSTANCING} allows f32 or normalised integers",
                    l.type_name()
                ));
            }
            let c = l.count as u64;
            match count {
                Some((other, by)) if other != c => {
                    return Err(format!(
                        "{path} (accessors[{a}]) has {c} elements but {by} has {other}: the counts must agree"
                    ));
                }
                _ => count = Some((c, name)),
            }
            Ok(Some(a))
        };
        let translation = pick("TRANSLATION", 3)?;
        let rotation = pick("ROTATION", 4)?;
        let scale = pick("SCALE", 3)?;
        let count = count.map_or(1, |(c, _)| c);
        Ok(Some(GpuInstances { translation, rotation, scale, count }))
    }

    /// The accessors it reads.
    pub(super) fn accessors(&self) -> impl Iterator<Item = usize> + '_ {
        [self.translation, self.rotation, self.scale].into_iter().flatten()
    }

    /// Checks that every accessor's data holds `count` elements.
    pub(super) fn check(&self, root: &Root, views: &Views) -> Result<(), String> {
        for a in self.accessors() {
            accessor::check_extent(root, views, a)?;
        }
        Ok(())
    }

    /// Each instance's local transform T·R·S, in order. Only after [`GpuInstances::check`]
    /// and the budget (which bounds `count` by the primitive instances it implies).
    pub(super) fn matrices(&self, root: &Root, views: &Views, here: &str) -> Result<Vec<DMat4>, String> {
        let n = self.count as usize;
        let mut t = vec![DVec3::ZERO; n];
        let mut r = vec![DQuat::IDENTITY; n];
        let mut s = vec![DVec3::ONE; n];
        let at = |name: &str| format!("{here}.attributes.{name}");
        if let Some(a) = self.translation {
            accessor::read_f64_prefix(root, views, a, &at("TRANSLATION"), n, |i, c| {
                t[i] = DVec3::new(c[0], c[1], c[2]);
            })?;
        }
        if let Some(a) = self.rotation {
            accessor::read_f64_prefix(root, views, a, &at("ROTATION"), n, |i, c| {
                let q = DQuat::from_xyzw(c[0], c[1], c[2], c[3]);
                // Normalised as a node's rotation is; a zero quaternion is no rotation.
                r[i] = if q.length_squared() > 0.0 { q.normalize() } else { DQuat::IDENTITY };
            })?;
        }
        if let Some(a) = self.scale {
            accessor::read_f64_prefix(root, views, a, &at("SCALE"), n, |i, c| {
                s[i] = DVec3::new(c[0], c[1], c[2]);
            })?;
        }
        let mats: Vec<DMat4> =
            (0..n).map(|i| DMat4::from_scale_rotation_translation(s[i], r[i], t[i])).collect();
        if let Some(i) = mats.iter().position(|m| !m.is_finite()) {
            return Err(format!("{here}: instance {i}'s transform is not finite"));
        }
        Ok(mats)
    }
}
