//! The scene's look ([`Appearance`]): materials from the JSON, vertex normals, colours and
//! texture coordinates read beside the positions, and the base-colour images the shown
//! materials use, decoded once. Everything here degrades to a warning.

use glam::{DMat3, Vec2, Vec3};
use gltf::json::mesh::Semantic;
use gltf::json::texture::{MagFilter, WrappingMode};
use gltf::json::validation::Checked;
use gltf::json::{self, Root};

use super::info::{Warnings, attribute};
use super::plan::{Plan, Plans};
use crate::scene::accessor::{self, Views};
use crate::scene::appearance::{AlphaMode, Appearance, Material, TextureRef, Wrap};
use crate::scene::source::{self, Asset, UriPolicy};

/// The most bytes an image file may have.
const MAX_IMAGE_FILE: u64 = 256 << 20;

/// The file's materials as the viewport uses them.
pub(super) fn materials(root: &Root, warnings: &mut Warnings) -> Vec<Material> {
    root.materials.iter().enumerate().map(|(i, m)| material(root, i, m, warnings)).collect()
}

fn material(root: &Root, i: usize, m: &json::Material, warnings: &mut Warnings) -> Material {
    let pbr = &m.pbr_metallic_roughness;
    let f = pbr.base_color_factor.0;
    let base_color = if f.iter().all(|c| c.is_finite()) { f.map(|c| c.clamp(0.0, 1.0)) } else { [1.0; 4] };
    let alpha = match m.alpha_mode {
        Checked::Valid(json::material::AlphaMode::Mask) => {
            AlphaMode::Mask(m.alpha_cutoff.map(|c| c.0).filter(|c| c.is_finite()).unwrap_or(0.5))
        }
        Checked::Valid(json::material::AlphaMode::Blend) => AlphaMode::Blend,
        _ => AlphaMode::Opaque,
    };
    let texture = pbr.base_color_texture.as_ref().and_then(|info| {
        let here = format!("materials[{i}].pbrMetallicRoughness.baseColorTexture");
        texture_ref(root, &here, info, warnings)
    });
    Material { name: m.name.clone(), base_color, texture, alpha, double_sided: m.double_sided }
}

fn texture_ref(
    root: &Root,
    here: &str,
    info: &json::texture::Info,
    warnings: &mut Warnings,
) -> Option<TextureRef> {
    let t = info.index.value();
    let Some(tex) = root.textures.get(t) else {
        warnings.once(format!("{here}: texture {t} does not exist: the material's factor is shown"));
        return None;
    };
    let image = Some(tex.source.value()).filter(|s| *s < root.images.len());
    if image.is_none() {
        warnings.once(format!("textures[{t}]: no image trisect can decode: the material's factor is shown"));
    }
    let sampler = tex.sampler.and_then(|s| root.samplers.get(s.value()));
    let wrap = |w: Option<&Checked<WrappingMode>>| match w {
        Some(Checked::Valid(WrappingMode::ClampToEdge)) => Wrap::Clamp,
        Some(Checked::Valid(WrappingMode::MirroredRepeat)) => Wrap::Mirror,
        _ => Wrap::Repeat,
    };
    let mut texcoord = info.tex_coord;
    let transform = info.extensions.as_ref().and_then(|e| e.others.get("KHR_texture_transform")).map(|x| {
        if let Some(c) = x.get("texCoord").and_then(|c| c.as_u64()) {
            texcoord = c.min(u32::MAX as u64) as u32;
        }
        texture_transform(x)
    });
    Some(TextureRef {
        texture: t,
        image,
        texcoord,
        wrap: [wrap(sampler.map(|s| &s.wrap_s)), wrap(sampler.map(|s| &s.wrap_t))],
        nearest: matches!(sampler.and_then(|s| s.mag_filter), Some(Checked::Valid(MagFilter::Nearest))),
        transform,
    })
}

/// KHR_texture_transform's offset, rotation and scale as one 2×3 matrix (T · R · S, as the
/// extension defines it; its rotation turns u towards −v).
fn texture_transform(x: &serde_json::Value) -> [f32; 6] {
    let pair = |k: &str, d: f32| -> [f32; 2] {
        let v = x.get(k).and_then(|v| v.as_array());
        let at = |i: usize| v.and_then(|v| v.get(i)).and_then(|c| c.as_f64()).map_or(d, |c| c as f32);
        [at(0), at(1)]
    };
    let [ox, oy] = pair("offset", 0.0);
    let [sx, sy] = pair("scale", 1.0);
    let r = x.get("rotation").and_then(|r| r.as_f64()).unwrap_or(0.0);
    let (s, c) = (r.sin() as f32, r.cos() as f32);
    let m = [c * sx, s * sy, ox, -s * sx, c * sy, oy];
    if m.iter().all(|v| v.is_finite()) { m } else { [1.0, 0.0, 0.0, 0.0, 1.0, 0.0] }
}

/// The texture coordinate set primitive `prim` reads for its material's base colour.
fn texcoord_set(root: &Root, materials: &[Material], prim: &json::mesh::Primitive) -> Option<u32> {
    let m = prim.material.map(|m| m.value()).filter(|m| *m < root.materials.len())?;
    materials[m].texture.as_ref().map(|t| t.texcoord)
}

/// The accessors the look reads (normals, colours, the texture coordinates in use), for the
/// views to resolve.
pub(super) fn needed_accessors(root: &Root, plans: &Plans, materials: &[Material]) -> Vec<usize> {
    let mut out = Vec::new();
    for (mesh, prims) in plans.prims.iter().enumerate() {
        for p in prims {
            let prim = &root.meshes[mesh].primitives[p.primitive];
            out.extend(attribute(prim, |s| *s == Semantic::Normals));
            out.extend(attribute(prim, |s| *s == Semantic::Colors(0)));
            if let Some(set) = texcoord_set(root, materials, prim) {
                out.extend(attribute(prim, |s| *s == Semantic::TexCoords(set)));
            }
        }
    }
    out.retain(|a| *a < root.accessors.len());
    out
}

/// The images the shown primitives' materials use, and the bufferViews that hold them.
pub(super) fn needed_images(root: &Root, plans: &Plans, materials: &[Material]) -> (Vec<bool>, Vec<usize>) {
    let mut images = vec![false; root.images.len()];
    for (mesh, prims) in plans.prims.iter().enumerate() {
        for p in prims {
            let prim = &root.meshes[mesh].primitives[p.primitive];
            let m = prim.material.map(|m| m.value()).and_then(|m| materials.get(m));
            if let Some(i) = m.and_then(|m| m.texture.as_ref()).and_then(|t| t.image) {
                images[i] = true;
            }
        }
    }
    let views = (0..images.len())
        .filter(|i| images[*i])
        .filter_map(|i| root.images[i].buffer_view.map(|v| v.value()))
        .filter(|v| *v < root.buffer_views.len())
        .collect();
    (images, views)
}

/// Builds the per-vertex arrays primitive instance by primitive instance.
pub(super) struct Look {
    pub(super) appearance: Appearance,
    vertices: usize,
}

impl Look {
    pub(super) fn new(materials: Vec<Material>, vertices: usize) -> Look {
        Look { appearance: Appearance { materials, ..Default::default() }, vertices }
    }

    /// Records the material of the primitive instance just added to the scene's list.
    pub(super) fn push_material(&mut self, root: &Root, plan: &Plan) {
        let prim = &root.meshes[plan.mesh].primitives[plan.primitive];
        let m = prim.material.map(|m| m.value()).filter(|m| *m < root.materials.len());
        self.appearance.primitive_material.push(m.map(|m| m as u32));
    }

    /// Reads the look of one primitive instance whose world vertices are `base..base + n`.
    pub(super) fn primitive(
        &mut self,
        root: &Root,
        views: &Views,
        plan: &Plan,
        base: usize,
        n: usize,
        warnings: &mut Warnings,
    ) {
        let prim = &root.meshes[plan.mesh].primitives[plan.primitive];
        let here = format!("meshes[{}].primitives[{}]", plan.mesh, plan.primitive);
        let total = self.vertices;
        // Normals follow the node's transform (inverse transpose); a skinned or morphed
        // primitive's would need its joints and targets too, so it shows face normals.
        let normal_matrix = DMat3::from_mat4(plan.world).inverse().transpose();
        if let Some(a) = attribute(prim, |s| *s == Semantic::Normals)
            && plan.skin.is_none()
            && plan.weights.is_none()
            && normal_matrix.is_finite()
        {
            let out = grow(&mut self.appearance.normals, total, base, n, Vec3::ZERO);
            let r = read(root, views, (a, n), 3, "NORMAL", |i, c| {
                let v = normal_matrix * glam::DVec3::new(c[0], c[1], c[2]);
                out[i] = v.try_normalize().unwrap_or_default().as_vec3();
            });
            if let Err(e) = r {
                warnings.once(format!("{here}.attributes.NORMAL: {e}: face normals are shown"));
                out.fill(Vec3::ZERO);
            }
        }
        if let Some(a) = attribute(prim, |s| *s == Semantic::Colors(0)) {
            let out = grow(&mut self.appearance.colors, total, base, n, [1.0; 4]);
            let dims = accessor::layout(root, a).map(|l| l.dims).unwrap_or(0);
            let r = if dims == 3 || dims == 4 {
                read(root, views, (a, n), dims, "COLOR_0", |i, c| {
                    out[i] =
                        [c[0] as f32, c[1] as f32, c[2] as f32, if dims == 4 { c[3] as f32 } else { 1.0 }]
                            .map(|v| if v.is_finite() { v.clamp(0.0, 1.0) } else { 1.0 });
                })
            } else {
                Err(format!("has {dims} components, not 3 or 4"))
            };
            if let Err(e) = r {
                warnings.once(format!("{here}.attributes.COLOR_0: {e}: vertex colours are not shown"));
                out.fill([1.0; 4]);
            }
        }
        if let Some(set) = texcoord_set(root, &self.appearance.materials, prim) {
            match attribute(prim, |s| *s == Semantic::TexCoords(set)) {
                Some(a) => {
                    let out = grow(&mut self.appearance.uvs, total, base, n, Vec2::ZERO);
                    let name = format!("TEXCOORD_{set}");
                    if let Err(e) = read(root, views, (a, n), 2, &name, |i, c| {
                        out[i] = Vec2::new(c[0] as f32, c[1] as f32);
                    }) {
                        warnings.once(format!("{here}.attributes.{name}: {e}: the texture is not shown"));
                    }
                }
                None => warnings.once(format!(
                    "{here}: its material's texture reads TEXCOORD_{set}, which it lacks: the texture is not shown"
                )),
            }
        }
    }
}

/// The slice `base..base + n` of a per-vertex array, creating the array (as long as every
/// world vertex, filled with `fill`) the first time a primitive has the attribute.
fn grow<T: Copy>(v: &mut Vec<T>, total: usize, base: usize, n: usize, fill: T) -> &mut [T] {
    if v.is_empty() {
        *v = vec![fill; total];
    }
    &mut v[base..base + n]
}

/// Reads an accessor of `dims` components whose count must be `n`, the primitive's vertex
/// count; `f(i, components)` for each element.
fn read(
    root: &Root,
    views: &Views,
    (a, n): (usize, usize),
    dims: usize,
    what: &str,
    f: impl FnMut(usize, &[f64]),
) -> Result<(), String> {
    let l = accessor::layout(root, a)?;
    if l.dims != dims || l.columns != 1 {
        return Err(format!("accessors[{a}] has {} components, not {dims}", l.dims));
    }
    if l.count != n {
        return Err(format!("accessors[{a}] has {} elements for {n} vertices", l.count));
    }
    accessor::check_extent(root, views, a)?;
    accessor::read_f64(root, views, a, what, f).map(|_| ())
}

/// Decodes the images marked in `needed`, each once; an image that cannot be read or
/// decoded is a warning (its materials show their factor).
pub(super) fn decode_images(
    asset: &Asset,
    root: &Root,
    views: &Views,
    needed: &[bool],
    policy: UriPolicy,
    budget: u64,
    warnings: &mut Warnings,
) -> Vec<Option<crate::scene::appearance::Texture>> {
    use rayon::prelude::*;
    // One image per task: at most one full-size decode per core is alive at once.
    let decoded: Vec<Option<Result<crate::scene::appearance::Texture, String>>> = root
        .images
        .par_iter()
        .enumerate()
        .with_max_len(1)
        .map(|(i, img)| {
            if !needed[i] {
                return None;
            }
            let bytes: Result<std::borrow::Cow<[u8]>, String> = match (&img.uri, img.buffer_view) {
                (Some(uri), _) => source::read_uri(asset, uri, policy, MAX_IMAGE_FILE).map(Into::into),
                (None, Some(v)) => views
                    .view_bytes(v.value())
                    .map(Into::into)
                    .ok_or_else(|| "its bufferView has no data".into()),
                (None, None) => Err("it has neither a uri nor a bufferView".into()),
            };
            Some(bytes.and_then(|b| super::images::decode(&b, budget)))
        })
        .collect();
    decoded
        .into_iter()
        .enumerate()
        .map(|(i, d)| match d? {
            Ok(t) => Some(t),
            Err(e) => {
                warnings.once(format!("images[{i}]: {e}: its materials show their factor"));
                None
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// KHR_texture_transform: T(offset) · R(rotation) · S(scale), its rotation turning u
    /// towards −v, as the extension's example matrix.
    #[test]
    fn texture_transforms_compose_as_the_extension_says() {
        let m = texture_transform(
            &serde_json::json!({"offset": [0.5, 0.0], "rotation": std::f64::consts::FRAC_PI_2, "scale": [2.0, 3.0]}),
        );
        let apply = |u: f32, v: f32| (m[0] * u + m[1] * v + m[2], m[3] * u + m[4] * v + m[5]);
        let (u, v) = apply(1.0, 0.0);
        assert!((u - 0.5).abs() < 1e-6 && (v + 2.0).abs() < 1e-6, "({u}, {v})");
        let (u, v) = apply(0.0, 1.0);
        assert!((u - 3.5).abs() < 1e-6 && v.abs() < 1e-6, "({u}, {v})");
        // Defaults: the identity; non-finite values fall back to it.
        assert_eq!(texture_transform(&serde_json::json!({})), [1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        assert_eq!(
            texture_transform(&serde_json::json!({"scale": [1e39, 1.0]})),
            [1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        );
    }
}
