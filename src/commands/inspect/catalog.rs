//! `inspect`'s sections on what a file holds besides geometry: materials, textures, images,
//! samplers, animations and extensions (what trisect does with each), in text and JSON.

use serde_json::{Value, json};

use crate::fmt::json_num;
use crate::fmt::{bytes, rounded};
use crate::safe::safe;
use crate::scene::{Document, extension_support};

fn name(n: &Option<String>) -> String {
    n.as_ref().map(|n| format!(" \"{}\"", safe(n))).unwrap_or_default()
}

/// The text lines, each section only when the file has some.
pub(super) fn text(d: &Document) -> Vec<String> {
    let c = &d.catalog;
    let mut out = Vec::new();
    if !c.materials.is_empty() {
        out.push("materials".to_string());
        for (i, m) in c.materials.iter().enumerate() {
            let f = m.base_color.map(|v| rounded(v, 3)).join(", ");
            let tex: Vec<String> = m.textures.iter().map(|(slot, t)| format!("{slot} texture {t}")).collect();
            let alpha = match m.alpha_cutoff {
                Some(c) => format!("{} (cutoff {})", m.alpha_mode, rounded(c, 3)),
                None => m.alpha_mode.to_string(),
            };
            let sides = if m.double_sided { ", double-sided" } else { "" };
            let tex = if tex.is_empty() { String::new() } else { format!("; {}", tex.join(", ")) };
            out.push(format!("  {i}{}: base colour ({f}){tex}; {alpha}{sides}", name(&m.name)));
        }
    }
    if !c.textures.is_empty() {
        out.push("textures".to_string());
        for (i, t) in c.textures.iter().enumerate() {
            let image = t.image.map_or("no image trisect can decode".to_string(), |s| format!("image {s}"));
            let sampler = t.sampler.map_or("default sampler".to_string(), |s| format!("sampler {s}"));
            out.push(format!("  {i}{}: {image}, {sampler}", name(&t.name)));
        }
    }
    if !c.images.is_empty() {
        out.push("images".to_string());
        for (i, img) in c.images.iter().enumerate() {
            let size = img.size.map(|(w, h)| format!("{w}×{h} px, ")).unwrap_or_default();
            let b = img.bytes.map(|b| format!("{}, ", bytes(b))).unwrap_or_default();
            let mime = img.mime.as_deref().map(|m| format!("{}, ", safe(m))).unwrap_or_default();
            out.push(format!("  {i}{}: {size}{b}{mime}{}", name(&img.name), safe(&img.stored)));
        }
    }
    if !c.samplers.is_empty() {
        out.push("samplers".to_string());
        for (i, s) in c.samplers.iter().enumerate() {
            let f = |f: Option<&str>| f.unwrap_or("default").to_string();
            out.push(format!(
                "  {i}{}: mag {}, min {}, wrap {} × {}",
                name(&s.name),
                f(s.filters[0]),
                f(s.filters[1]),
                s.wrap[0],
                s.wrap[1]
            ));
        }
    }
    if !c.animations.is_empty() {
        out.push("animations (not played: the static pose is shown)".to_string());
        for (i, a) in c.animations.iter().enumerate() {
            let dur = a.duration.map(|s| format!(", {} s", rounded(s, 3))).unwrap_or_default();
            out.push(format!(
                "  {i}{}: {}{dur}",
                name(&a.name),
                crate::fmt::count(a.channels, "channel", "channels")
            ));
        }
    }
    if !d.extensions_used.is_empty() {
        out.push("extensions (what trisect does with each)".to_string());
        for e in &d.extensions_used {
            let req = if d.extensions_required.contains(e) { ", required" } else { "" };
            out.push(format!("  {}{req}: {}", safe(e), extension_support(e)));
        }
    }
    out
}

/// The JSON members: `materials`, `textures`, `images`, `samplers`, `animation_clips` (the
/// older `animations` is their count), `extensions`, at full precision.
pub(super) fn json(d: &Document) -> [(&'static str, Value); 6] {
    let c = &d.catalog;
    let materials = c
        .materials
        .iter()
        .enumerate()
        .map(|(i, m)| {
            json!({"index": i, "name": m.name, "base_color": m.base_color.map(json_num),
                   "textures": m.textures.iter().map(|(slot, t)| json!({"slot": slot, "texture": t})).collect::<Vec<_>>(),
                   "alpha_mode": m.alpha_mode, "alpha_cutoff": m.alpha_cutoff.map(json_num), "double_sided": m.double_sided})
        })
        .collect();
    let textures = c
        .textures
        .iter()
        .enumerate()
        .map(|(i, t)| json!({"index": i, "name": t.name, "image": t.image, "sampler": t.sampler}))
        .collect();
    let images = c
        .images
        .iter()
        .enumerate()
        .map(|(i, img)| {
            json!({"index": i, "name": img.name, "mime_type": img.mime, "stored": img.stored, "bytes": img.bytes,
                   "width": img.size.map(|s| s.0), "height": img.size.map(|s| s.1)})
        })
        .collect();
    let samplers = c
        .samplers
        .iter()
        .enumerate()
        .map(|(i, s)| {
            json!({"index": i, "name": s.name, "mag_filter": s.filters[0], "min_filter": s.filters[1],
                   "wrap_s": s.wrap[0], "wrap_t": s.wrap[1]})
        })
        .collect();
    let animations = c
        .animations
        .iter()
        .enumerate()
        .map(|(i, a)| json!({"index": i, "name": a.name, "channels": a.channels, "duration": a.duration.map(json_num)}))
        .collect();
    let extensions = d
        .extensions_used
        .iter()
        .map(|e| json!({"name": e, "required": d.extensions_required.contains(e), "trisect": extension_support(e)}))
        .collect();
    [
        ("materials", Value::Array(materials)),
        ("textures", Value::Array(textures)),
        ("images", Value::Array(images)),
        ("samplers", Value::Array(samplers)),
        ("animation_clips", Value::Array(animations)),
        ("extensions", Value::Array(extensions)),
    ]
}
