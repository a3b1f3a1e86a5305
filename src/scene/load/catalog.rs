//! What a file holds besides geometry, as `inspect` lists it (after gltf-transform's
//! `inspect`): materials, textures, images, samplers and animations, from the JSON; with
//! [`LoadOptions::describe`](super::LoadOptions), each image's size in pixels is read from
//! its header (never its pixels).

use gltf::json::Root;
use gltf::json::validation::Checked;

use super::info::kept_name;
use crate::scene::accessor::Views;
use crate::scene::source::{self, Asset, UriPolicy};

/// A material, as listed.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialEntry {
    /// Its name.
    pub name: Option<String>,
    /// `baseColorFactor` (linear RGBA).
    pub base_color: [f64; 4],
    /// The textures it uses, as `(slot, texture index)`: `baseColor`, `metallicRoughness`,
    /// `normal`, `occlusion`, `emissive`.
    pub textures: Vec<(&'static str, usize)>,
    /// `OPAQUE`, `MASK` or `BLEND`.
    pub alpha_mode: &'static str,
    /// `alphaCutoff` when MASK.
    pub alpha_cutoff: Option<f64>,
    /// `doubleSided`.
    pub double_sided: bool,
}

/// A texture: its image and sampler.
#[derive(Debug, Clone, PartialEq)]
pub struct TextureEntry {
    /// Its name.
    pub name: Option<String>,
    /// `source`.
    pub image: Option<usize>,
    /// `sampler`.
    pub sampler: Option<usize>,
}

/// An image.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageEntry {
    /// Its name.
    pub name: Option<String>,
    /// `mimeType`, else what its first bytes say (`image/png`, `image/jpeg`), if known.
    pub mime: Option<String>,
    /// Where its bytes are: `file NAME`, `data: URI`, `bufferView N`.
    pub stored: String,
    /// Its bytes, when known.
    pub bytes: Option<u64>,
    /// Width and height in pixels, from its header (with `describe`).
    pub size: Option<(u32, u32)>,
}

/// A sampler.
#[derive(Debug, Clone, PartialEq)]
pub struct SamplerEntry {
    /// Its name.
    pub name: Option<String>,
    /// `magFilter`, `minFilter` (glTF's names), when given.
    pub filters: [Option<&'static str>; 2],
    /// `wrapS`, `wrapT`.
    pub wrap: [&'static str; 2],
}

/// An animation (not played: the static pose is shown).
#[derive(Debug, Clone, PartialEq)]
pub struct AnimationEntry {
    /// Its name.
    pub name: Option<String>,
    /// Channels.
    pub channels: usize,
    /// Seconds from the earliest to the latest keyframe, from the input accessors' `min` and
    /// `max` (none when they do not say).
    pub duration: Option<f64>,
}

/// Everything listed, in file order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Catalog {
    /// `materials`.
    pub materials: Vec<MaterialEntry>,
    /// `textures`.
    pub textures: Vec<TextureEntry>,
    /// `images`.
    pub images: Vec<ImageEntry>,
    /// `samplers`.
    pub samplers: Vec<SamplerEntry>,
    /// `animations`.
    pub animations: Vec<AnimationEntry>,
}

fn alpha_name(m: &gltf::json::Material) -> &'static str {
    match m.alpha_mode {
        Checked::Valid(gltf::json::material::AlphaMode::Mask) => "MASK",
        Checked::Valid(gltf::json::material::AlphaMode::Blend) => "BLEND",
        _ => "OPAQUE",
    }
}

/// The catalog of `root`; image sizes from their headers when `headers`.
pub(super) fn catalog(
    root: &Root,
    asset: &Asset,
    views: Option<&Views>,
    policy: UriPolicy,
    headers: bool,
) -> Catalog {
    let materials = root
        .materials
        .iter()
        .map(|m| {
            let pbr = &m.pbr_metallic_roughness;
            let mut textures = Vec::new();
            textures.extend(pbr.base_color_texture.as_ref().map(|t| ("baseColor", t.index.value())));
            textures.extend(
                pbr.metallic_roughness_texture.as_ref().map(|t| ("metallicRoughness", t.index.value())),
            );
            textures.extend(m.normal_texture.as_ref().map(|t| ("normal", t.index.value())));
            textures.extend(m.occlusion_texture.as_ref().map(|t| ("occlusion", t.index.value())));
            textures.extend(m.emissive_texture.as_ref().map(|t| ("emissive", t.index.value())));
            let alpha_mode = alpha_name(m);
            MaterialEntry {
                name: kept_name(&m.name),
                base_color: pbr.base_color_factor.0.map(|c| c as f64),
                textures,
                alpha_mode,
                alpha_cutoff: (alpha_mode == "MASK").then(|| m.alpha_cutoff.map_or(0.5, |c| c.0 as f64)),
                double_sided: m.double_sided,
            }
        })
        .collect();
    let textures = root
        .textures
        .iter()
        .map(|t| TextureEntry {
            name: kept_name(&t.name),
            image: Some(t.source.value()).filter(|s| *s < root.images.len()),
            sampler: t.sampler.map(|s| s.value()),
        })
        .collect();
    let images = root.images.iter().map(|img| image(root, asset, views, policy, headers, img)).collect();
    let samplers = root
        .samplers
        .iter()
        .map(|s| {
            use gltf::json::texture::{MagFilter, MinFilter, WrappingMode};
            let mag = s.mag_filter.map(|f| match f {
                Checked::Valid(MagFilter::Nearest) => "NEAREST",
                Checked::Valid(MagFilter::Linear) => "LINEAR",
                Checked::Invalid => "invalid",
            });
            let min = s.min_filter.map(|f| match f {
                Checked::Valid(MinFilter::Nearest) => "NEAREST",
                Checked::Valid(MinFilter::Linear) => "LINEAR",
                Checked::Valid(MinFilter::NearestMipmapNearest) => "NEAREST_MIPMAP_NEAREST",
                Checked::Valid(MinFilter::LinearMipmapNearest) => "LINEAR_MIPMAP_NEAREST",
                Checked::Valid(MinFilter::NearestMipmapLinear) => "NEAREST_MIPMAP_LINEAR",
                Checked::Valid(MinFilter::LinearMipmapLinear) => "LINEAR_MIPMAP_LINEAR",
                Checked::Invalid => "invalid",
            });
            let wrap = |w: &Checked<WrappingMode>| match w {
                Checked::Valid(WrappingMode::ClampToEdge) => "CLAMP_TO_EDGE",
                Checked::Valid(WrappingMode::MirroredRepeat) => "MIRRORED_REPEAT",
                Checked::Valid(WrappingMode::Repeat) => "REPEAT",
                Checked::Invalid => "invalid",
            };
            SamplerEntry {
                name: kept_name(&s.name),
                filters: [mag, min],
                wrap: [wrap(&s.wrap_s), wrap(&s.wrap_t)],
            }
        })
        .collect();
    let animations = root
        .animations
        .iter()
        .map(|a| {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for s in &a.samplers {
                let Some(acc) = root.accessors.get(s.input.value()) else { continue };
                let first = |v: &Option<serde_json::Value>| {
                    v.as_ref().and_then(|v| v.as_array()).and_then(|v| v.first()).and_then(|x| x.as_f64())
                };
                if let (Some(min), Some(max)) = (first(&acc.min), first(&acc.max)) {
                    lo = lo.min(min);
                    hi = hi.max(max);
                }
            }
            AnimationEntry {
                name: kept_name(&a.name),
                channels: a.channels.len(),
                duration: (hi >= lo && (hi - lo).is_finite()).then_some(hi - lo),
            }
        })
        .collect();
    Catalog { materials, textures, images, samplers, animations }
}

fn image(
    root: &Root,
    asset: &Asset,
    views: Option<&Views>,
    policy: UriPolicy,
    headers: bool,
    img: &gltf::json::Image,
) -> ImageEntry {
    /// Enough of a file for its header (a JPEG's SOF may follow EXIF data).
    const HEADER: u64 = 1 << 20;
    let mut mime = img.mime_type.as_ref().map(|m| crate::safe::kept(m.0.clone()));
    let (stored, bytes, head): (String, Option<u64>, Option<Vec<u8>>) = match (&img.uri, img.buffer_view) {
        (Some(uri), _) if uri.get(..5).is_some_and(|p| p.eq_ignore_ascii_case("data:")) => {
            // Decoded only to read its header; its size is the base64 payload's otherwise.
            let data = if headers { source::read_uri(asset, uri, policy, u64::MAX).ok() } else { None };
            let bytes = data.as_ref().map(|d| d.len() as u64).or_else(|| base64_len(uri));
            ("data: URI".into(), bytes, data)
        }
        (Some(uri), _) => {
            let size =
                asset.origin.dir.as_ref().and_then(|d| std::fs::metadata(d.join(uri)).ok()).map(|m| m.len());
            let head = if headers { source::read_uri(asset, uri, policy, HEADER).ok() } else { None };
            (format!("file {}", crate::safe::kept(uri.clone())), size, head)
        }
        (None, Some(v)) => {
            let len = root.buffer_views.get(v.value()).map(|b| b.byte_length.0);
            let head = views
                .filter(|_| headers)
                .and_then(|vs| vs.view_bytes(v.value()))
                .map(|b| b[..b.len().min(HEADER as usize)].to_vec());
            (format!("bufferView {}", v.value()), len, head)
        }
        (None, None) => ("nowhere (no uri, no bufferView)".into(), None, None),
    };
    let size = head.as_deref().and_then(|h| {
        let (m, size) = header_size(h)?;
        mime.get_or_insert_with(|| m.to_string());
        Some(size)
    });
    ImageEntry { name: kept_name(&img.name), mime, stored, bytes, size }
}

/// The bytes a base64 `data:` URI holds, from its payload's length.
fn base64_len(uri: &str) -> Option<u64> {
    let (meta, payload) = uri.split_once(',')?;
    if !meta.to_ascii_lowercase().ends_with(";base64") {
        return None;
    }
    Some(payload.trim_end_matches('=').len() as u64 * 3 / 4)
}

/// The MIME type and pixel size a PNG or JPEG header gives.
pub(super) fn header_size(b: &[u8]) -> Option<(&'static str, (u32, u32))> {
    if b.starts_with(b"\x89PNG\r\n\x1a\n") && b.len() >= 24 && &b[12..16] == b"IHDR" {
        let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
        return Some(("image/png", (be(16), be(20))));
    }
    if b.starts_with(&[0xFF, 0xD8]) {
        // Markers after SOI: each FF xx with a 2-byte length, until a start of frame.
        let mut i = 2;
        while i + 9 < b.len() {
            if b[i] != 0xFF {
                return None;
            }
            let marker = b[i + 1];
            if marker == 0xFF {
                i += 1;
                continue;
            }
            let len = u16::from_be_bytes([b[i + 2], b[i + 3]]) as usize;
            let sof = matches!(marker, 0xC0..=0xCF) && !matches!(marker, 0xC4 | 0xC8 | 0xCC);
            if sof {
                let h = u16::from_be_bytes([b[i + 5], b[i + 6]]) as u32;
                let w = u16::from_be_bytes([b[i + 7], b[i + 8]]) as u32;
                return Some(("image/jpeg", (w, h)));
            }
            i += 2 + len;
        }
    }
    None
}
