//! How a scene looks, as its file says: materials (base colour factor and texture, alpha,
//! double-sidedness), vertex normals, vertex colours and texture coordinates, and the
//! base-colour images decoded and shrunk to what a terminal can show.
//!
//! None of it takes part in the maths: the hit test sees the triangles only (the one
//! exception, MASK materials under `:alpha on`, is the viewer's choice). It is loaded for the
//! viewer and `script`, not for `cast` or `check`, and a part that cannot be read (a missing
//! image, a bad accessor) is a warning, never a refusal.
//!
//! Colour spaces as glTF: factors and vertex colours are linear, images sRGB-encoded; the
//! product is linear, encoded to sRGB once for the terminal.

use glam::{DVec3, Vec2, Vec3};

use crate::srgb;

/// The largest side an image is kept at: a terminal shows a few hundred pixels at most.
pub const MAX_TEXTURE_SIDE: usize = 256;

/// The largest image (in pixels) decoded at all; a bigger one is refused with a warning
/// before its pixels are allocated (its header is read first).
pub const MAX_DECODED_PIXELS: u64 = 8192 * 8192;

/// `alphaMode`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AlphaMode {
    /// Alpha ignored.
    Opaque,
    /// Cut out where alpha < the cutoff.
    Mask(f32),
    /// See-through by alpha.
    Blend,
}

impl AlphaMode {
    /// `OPAQUE`, `MASK`, `BLEND`.
    pub fn name(&self) -> &'static str {
        match self {
            AlphaMode::Opaque => "OPAQUE",
            AlphaMode::Mask(_) => "MASK",
            AlphaMode::Blend => "BLEND",
        }
    }
}

/// A sampler's wrap mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wrap {
    /// `REPEAT` (the default).
    Repeat,
    /// `MIRRORED_REPEAT`.
    Mirror,
    /// `CLAMP_TO_EDGE`.
    Clamp,
}

impl Wrap {
    /// `u` folded into [0, 1] the way this mode says.
    fn apply(self, u: f32) -> f32 {
        match self {
            Wrap::Repeat => u - u.floor(),
            Wrap::Clamp => u.clamp(0.0, 1.0),
            Wrap::Mirror => {
                let f = u - 2.0 * (u * 0.5).floor(); // 0..2
                if f > 1.0 { 2.0 - f } else { f }
            }
        }
    }

    /// The glTF name.
    pub fn name(self) -> &'static str {
        match self {
            Wrap::Repeat => "REPEAT",
            Wrap::Mirror => "MIRRORED_REPEAT",
            Wrap::Clamp => "CLAMP_TO_EDGE",
        }
    }
}

/// A material's base-colour texture as it is sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextureRef {
    /// `textures[i]`.
    pub texture: usize,
    /// The image it shows (`textures[i].source`), if it has one trisect can decode.
    pub image: Option<usize>,
    /// Which `TEXCOORD_n`.
    pub texcoord: u32,
    /// Wrap along u and v.
    pub wrap: [Wrap; 2],
    /// Magnification is `NEAREST` (else linear).
    pub nearest: bool,
    /// `KHR_texture_transform` as the 2×3 matrix applied to (u, v, 1), rows first.
    pub transform: Option<[f32; 6]>,
}

/// One material of the file (the parts the viewport shows).
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Its name, as in the file (foreign: escape before showing).
    pub name: Option<String>,
    /// `baseColorFactor`, linear RGBA.
    pub base_color: [f32; 4],
    /// `baseColorTexture`.
    pub texture: Option<TextureRef>,
    /// `alphaMode` and `alphaCutoff`.
    pub alpha: AlphaMode,
    /// `doubleSided`.
    pub double_sided: bool,
}

/// A decoded image, shrunk to at most [`MAX_TEXTURE_SIDE`] on its longer side, with its
/// half-size levels down to 1×1 (for sampling at a pixel's footprint).
#[derive(Debug, Clone, PartialEq)]
pub struct Texture {
    /// Levels, largest first; each `(width, height, sRGB-encoded RGBA row-major)`.
    pub levels: Vec<(usize, usize, Vec<[u8; 4]>)>,
    /// The image's size in the file.
    pub source_size: (usize, usize),
}

impl Texture {
    /// The bytes it keeps.
    pub fn bytes(&self) -> usize {
        self.levels.iter().map(|l| l.2.len() * 4).sum()
    }

    /// The texel at (u, v) (already wrapped into [0, 1]) of level `lod`, nearest or bilinear,
    /// as linear RGBA.
    fn sample(&self, u: f32, v: f32, lod: f32, nearest: bool) -> [f32; 4] {
        let top = self.levels.len() - 1;
        let k = if lod.is_finite() { (lod.max(0.0).round() as usize).min(top) } else { 0 };
        let (w, h, px) = &self.levels[k];
        let lin = |p: [u8; 4]| {
            [
                srgb::srgb_to_linear(p[0]) as f32,
                srgb::srgb_to_linear(p[1]) as f32,
                srgb::srgb_to_linear(p[2]) as f32,
                p[3] as f32 / 255.0,
            ]
        };
        let (x, y) = (u * *w as f32 - 0.5, v * *h as f32 - 0.5);
        let at = |i: isize, j: isize| {
            let i = i.clamp(0, *w as isize - 1) as usize;
            let j = j.clamp(0, *h as isize - 1) as usize;
            lin(px[j * w + i])
        };
        if nearest || k > 0 {
            // Smaller levels are already box-filtered: their nearest texel is the footprint.
            return at(x.round() as isize, y.round() as isize);
        }
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (i, j) = (x0 as isize, y0 as isize);
        let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
        std::array::from_fn(|n| {
            let top = a[n] + (b[n] - a[n]) * fx;
            let bottom = c[n] + (d[n] - c[n]) * fx;
            top + (bottom - top) * fy
        })
    }
}

/// Everything the viewport needs to draw a scene as its file says.
///
/// Invariants: `primitive_material` is as long as the scene's `primitives`; each per-vertex
/// array is empty (no primitive has the attribute) or as long as the scene's `vertices`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Appearance {
    /// The file's materials.
    pub materials: Vec<Material>,
    /// Decoded base-colour images by image index (`None`: not used by a shown material, or
    /// not decodable, with a warning).
    pub images: Vec<Option<Texture>>,
    /// Per primitive instance, its material (`None`: the default material).
    pub primitive_material: Vec<Option<u32>>,
    /// World-space unit normals per world vertex (zero where the primitive has none).
    pub normals: Vec<Vec3>,
    /// Linear RGBA vertex colours (`COLOR_0`; white where the primitive has none).
    pub colors: Vec<[f32; 4]>,
    /// Per world vertex, the texture coordinates its material's base-colour texture reads.
    pub uvs: Vec<Vec2>,
}

/// What one surface point looks like.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// Linear RGBA base colour; `None` when the file says nothing about it (no material,
    /// no vertex colours): the viewer's own triangle colour is used.
    pub base: Option<[f32; 4]>,
    /// The shading normal (unit), interpolated from the vertex normals, else `None`.
    pub normal: Option<DVec3>,
    /// The material is double-sided.
    pub double_sided: bool,
    /// Cut out here (MASK below its cutoff).
    pub cut: bool,
    /// See-through: BLEND with this opacity (below 1).
    pub blend: Option<f32>,
    /// Its material says which side is the front (not double-sided): a back face is drawn
    /// unlit.
    pub one_sided: bool,
}

impl Appearance {
    /// The surface of triangle `tri` (vertex indices), of primitive instance `prim`, at
    /// barycentrics (α, β, γ) for vertices (a, b, c); `lod` is the footprint of a pixel in
    /// texels of the largest level, log2.
    pub fn surface(&self, prim: usize, tri: [u32; 3], bary: [f64; 3], lod: f32) -> Surface {
        let material =
            self.primitive_material.get(prim).copied().flatten().and_then(|m| self.materials.get(m as usize));
        let lerp3 = |v: &[Vec3]| -> Option<Vec3> {
            let [a, b, c] = tri.map(|i| v.get(i as usize).copied());
            let n = a? * bary[0] as f32 + b? * bary[1] as f32 + c? * bary[2] as f32;
            Some(n)
        };
        let normal = lerp3(&self.normals).and_then(|n| n.as_dvec3().try_normalize());
        let vertex_color: Option<[f32; 4]> = {
            let [a, b, c] = tri.map(|i| self.colors.get(i as usize).copied());
            match (a, b, c) {
                (Some(a), Some(b), Some(c)) => Some(std::array::from_fn(|k| {
                    (a[k] as f64 * bary[0] + b[k] as f64 * bary[1] + c[k] as f64 * bary[2]) as f32
                })),
                _ => None,
            }
        };
        let mut base: Option<[f32; 4]> = material.map(|m| m.base_color);
        if let Some(vc) = vertex_color {
            let b = base.unwrap_or([1.0; 4]);
            base = Some(std::array::from_fn(|k| b[k] * vc[k]));
        }
        if let Some(m) = material
            && let Some(t) = &m.texture
            && let Some(tex) = t.image.and_then(|i| self.images.get(i)).and_then(|t| t.as_ref())
        {
            let [a, b, c] = tri.map(|i| self.uvs.get(i as usize).copied());
            if let (Some(a), Some(b), Some(c)) = (a, b, c) {
                let mut uv = a * bary[0] as f32 + b * bary[1] as f32 + c * bary[2] as f32;
                if let Some(m) = t.transform {
                    uv = Vec2::new(m[0] * uv.x + m[1] * uv.y + m[2], m[3] * uv.x + m[4] * uv.y + m[5]);
                }
                let (u, v) = (t.wrap[0].apply(uv.x), t.wrap[1].apply(uv.y));
                let texel = tex.sample(u, v, lod, t.nearest);
                let b = base.unwrap_or([1.0; 4]);
                base = Some(std::array::from_fn(|k| b[k] * texel[k]));
            }
        }
        let cut = match material.map(|m| m.alpha) {
            Some(AlphaMode::Mask(cutoff)) => base.is_some_and(|b| b[3] < cutoff),
            _ => false,
        };
        let blend = match material.map(|m| m.alpha) {
            Some(AlphaMode::Blend) => base.map(|b| b[3].clamp(0.0, 1.0)).filter(|a| *a < 1.0),
            _ => None,
        };
        let double_sided = material.is_some_and(|m| m.double_sided);
        Surface { base, normal, double_sided, cut, blend, one_sided: material.is_some() && !double_sided }
    }

    /// The UV area (in texels² of the largest level) per world area of triangle `tri` of
    /// primitive instance `prim`, square-rooted: texels per world unit, for the footprint.
    pub fn texel_density(&self, prim: usize, tri: [u32; 3], world_area: f64) -> Option<f64> {
        let m = self
            .primitive_material
            .get(prim)
            .copied()
            .flatten()
            .and_then(|m| self.materials.get(m as usize))?;
        let t = m.texture.as_ref()?;
        let tex = t.image.and_then(|i| self.images.get(i)).and_then(|t| t.as_ref())?;
        let [a, b, c] = tri.map(|i| self.uvs.get(i as usize).copied());
        let (a, b, c) = (a?, b?, c?);
        let (w, h) = (tex.levels[0].0 as f64, tex.levels[0].1 as f64);
        let (e1, e2) =
            ((b - a).as_dvec2() * glam::DVec2::new(w, h), (c - a).as_dvec2() * glam::DVec2::new(w, h));
        let uv_area = 0.5 * (e1.x * e2.y - e1.y * e2.x).abs();
        (world_area > 0.0 && uv_area > 0.0).then(|| (uv_area / world_area).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker() -> Texture {
        // 2×2: red, green / blue, white.
        let px = vec![[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255], [255, 255, 255, 255]];
        Texture { levels: vec![(2, 2, px)], source_size: (2, 2) }
    }

    #[test]
    fn a_texture_transform_moves_the_lookup() {
        // Offset u by a half: (0.25, 0.25) reads the green texel at (0.75, 0.25).
        let r = TextureRef {
            texture: 0,
            image: Some(0),
            texcoord: 0,
            wrap: [Wrap::Repeat; 2],
            nearest: true,
            transform: Some([1.0, 0.0, 0.5, 0.0, 1.0, 0.0]),
        };
        let m = Material {
            name: None,
            base_color: [1.0; 4],
            texture: Some(r),
            alpha: AlphaMode::Opaque,
            double_sided: false,
        };
        let ap = Appearance {
            materials: vec![m],
            images: vec![Some(checker())],
            primitive_material: vec![Some(0)],
            uvs: vec![Vec2::new(0.25, 0.25); 3],
            ..Default::default()
        };
        assert_eq!(ap.surface(0, [0, 1, 2], [1.0, 0.0, 0.0], 0.0).base, Some([0.0, 1.0, 0.0, 1.0]));
    }

    #[test]
    fn wrap_modes_fold_as_gltf_says() {
        assert_eq!(Wrap::Repeat.apply(1.25), 0.25);
        assert_eq!(Wrap::Repeat.apply(-0.25), 0.75);
        assert_eq!(Wrap::Clamp.apply(1.5), 1.0);
        assert_eq!(Wrap::Mirror.apply(1.25), 0.75);
        assert_eq!(Wrap::Mirror.apply(2.25), 0.25);
    }

    #[test]
    fn texels_are_addressed_with_v_down_from_the_top_row() {
        let t = checker();
        // glTF: (0, 0) is the image's first (top-left) texel.
        assert_eq!(t.sample(0.25, 0.25, 0.0, true), [1.0, 0.0, 0.0, 1.0]);
        assert_eq!(t.sample(0.75, 0.25, 0.0, true), [0.0, 1.0, 0.0, 1.0]);
        assert_eq!(t.sample(0.25, 0.75, 0.0, true), [0.0, 0.0, 1.0, 1.0]);
        // Bilinear at the centre: the mean of the four.
        let m = t.sample(0.5, 0.5, 0.0, false);
        assert!((m[0] - 0.5).abs() < 1e-6 && (m[1] - 0.5).abs() < 1e-6 && (m[2] - 0.5).abs() < 1e-6);
    }

    #[test]
    fn factor_vertex_colour_and_texture_multiply_and_mask_cuts() {
        let tex = checker();
        let material = Material {
            name: None,
            base_color: [0.5, 1.0, 1.0, 0.4],
            texture: Some(TextureRef {
                texture: 0,
                image: Some(0),
                texcoord: 0,
                wrap: [Wrap::Repeat; 2],
                nearest: true,
                transform: None,
            }),
            alpha: AlphaMode::Mask(0.5),
            double_sided: true,
        };
        let ap = Appearance {
            materials: vec![material],
            images: vec![Some(tex)],
            primitive_material: vec![Some(0)],
            normals: vec![Vec3::Z; 3],
            colors: vec![[1.0, 1.0, 0.5, 1.0]; 3],
            uvs: vec![Vec2::new(0.25, 0.25); 3],
        };
        let s = ap.surface(0, [0, 1, 2], [0.2, 0.3, 0.5], 0.0);
        assert_eq!(s.base, Some([0.5, 0.0, 0.0, 0.4]));
        assert_eq!(s.normal, Some(DVec3::Z));
        assert!(s.cut && s.double_sided);
        // Without a material or colours the viewer's own colour is used.
        let bare = Appearance { primitive_material: vec![None], ..Default::default() };
        assert_eq!(bare.surface(0, [0, 1, 2], [1.0, 0.0, 0.0], 0.0).base, None);
    }
}
