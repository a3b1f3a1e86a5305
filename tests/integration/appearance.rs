//! A scene looks like itself: base colour factors, vertex colours and textures in the
//! viewport, checked pixel by pixel against colours computed here from the file (the
//! oracle's accessors, the image decoded at full size, the sRGB curve with `powf`).

use crate::support as common;

use common::oracle::Gltf;
use common::samples_dir;
use glam::DVec3;
use trisect::geom::camera::Camera;
use trisect::render::{Framebuffer, NO_TRIANGLE, Shading, View, render_scene, render_scene_as};
use trisect::scene::{self, LoadOptions, Scene, World};

fn open(name: &str) -> Scene {
    scene::load(name, &LoadOptions { appearance: true, ..Default::default() })
        .unwrap_or_else(|e| panic!("{e}"))
}

/// A head-on view of `world`'s bounds from +Z (eye at `dist` diagonals), `size²` pixels.
fn head_on(scene: &Scene, size: usize, dist: f64) -> View {
    let b = scene.bounds.unwrap();
    let c = b.center();
    let camera = Camera::perspective(c + DVec3::Z * dist * b.diagonal(), c, 40.0);
    View { camera, width: size, height: size, pixel_aspect: 1.0 }
}

/// The barycentrics of the point pixel `i` sees on its triangle.
fn bary(scene: &Scene, view: &View, fb: &Framebuffer, i: usize) -> [f64; 3] {
    let (x, y) = ((i % fb.width) as f64 + 0.5, (i / fb.width) as f64 + 0.5);
    let (o, d) = view.pixel_ray(x, y);
    let p = o + d * fb.depth[i] as f64;
    let t = scene.triangle(fb.tri[i] as usize);
    let n = t.normal();
    let area = |u: DVec3, v: DVec3, w: DVec3| (v - u).cross(w - u).dot(n);
    let all = area(t.a, t.b, t.c);
    [area(p, t.b, t.c) / all, area(t.a, p, t.c) / all, area(t.a, t.b, p) / all]
}

fn srgb(linear: f64) -> f64 {
    let c = linear.clamp(0.0, 1.0);
    255.0 * if c <= 0.0031308 { 12.92 * c } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 }
}

/// Per pixel showing a triangle: (seen albedo, expected sRGB), for `expect(tri, bary)`.
fn compare(
    scene: &Scene,
    view: &View,
    fb: &Framebuffer,
    mut expect: impl FnMut(usize, [f64; 3]) -> [f64; 3],
) -> Vec<f64> {
    let mut errors = Vec::new();
    for i in 0..fb.tri.len() {
        if fb.tri[i] == NO_TRIANGLE {
            continue;
        }
        let got = fb.albedo[i].expect("a material colour on every surface pixel");
        let want = expect(fb.tri[i] as usize, bary(scene, view, fb, i));
        let e = [got.0 as f64 - want[0], got.1 as f64 - want[1], got.2 as f64 - want[2]];
        errors.push(e.iter().map(|v| v.abs()).fold(0.0, f64::max));
    }
    errors.sort_by(f64::total_cmp);
    errors
}

/// The assignment keeps its seed's look exactly: no material, no normals, so the material
/// shading is the flat one, pixel for pixel.
#[test]
fn the_assignment_looks_the_same_in_every_shading_that_uses_the_file() {
    let s = open("@assignment");
    let w = World::new(s);
    let view = head_on(w.scene(), 96, 2.0);
    let flat = render_scene(&w, &view, None, None);
    let material = render_scene_as(&w, &view, None, None, Shading::Material);
    assert_eq!(flat, material);
    assert!(material.tri.iter().any(|t| *t != NO_TRIANGLE));
    // The other shadings do change it.
    assert_ne!(render_scene_as(&w, &view, None, None, Shading::TriangleId).albedo, flat.albedo);
}

/// BoxTextured's front face shows CesiumLogoFlat.png where glTF says: (0, 0) is the image's
/// top-left texel. Expected colours are the full-size image sampled at the UV interpolated
/// from the oracle's TEXCOORD_0; the viewer keeps a 256-pixel copy filtered at the pixel's
/// footprint, so a few pixels on the logo's edges differ.
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn box_textured_shows_its_texture_the_right_way_up() {
    let Some(dir) = samples_dir() else { return };
    let path = dir.join("BoxTextured/glTF/BoxTextured.gltf");
    let s = open(&path.display().to_string());
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let g = Gltf::open(&path);
    let uv = g.accessor(3);
    let image = {
        let d = png::Decoder::new(std::io::BufReader::new(
            std::fs::File::open(dir.join("BoxTextured/glTF/CesiumLogoFlat.png")).unwrap(),
        ));
        let mut d = d;
        d.set_transformations(png::Transformations::EXPAND);
        let mut r = d.read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        let info = r.next_frame(&mut buf).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgb);
        (info.width as usize, info.height as usize, buf)
    };
    let w = World::new(s);
    let view = head_on(w.scene(), 120, 1.6);
    let fb = render_scene_as(&w, &view, None, None, Shading::Material);
    let scene = w.scene();
    let errors = compare(scene, &view, &fb, |t, b| {
        let [i, j, k] = scene.triangles[t].map(|v| v as usize);
        let u = uv[i][0] * b[0] + uv[j][0] * b[1] + uv[k][0] * b[2];
        let v = uv[i][1] * b[0] + uv[j][1] * b[1] + uv[k][1] * b[2];
        let (iw, ih, px) = &image;
        let x = ((u.rem_euclid(1.0) * *iw as f64) as usize).min(iw - 1);
        let y = ((v.rem_euclid(1.0) * *ih as f64) as usize).min(ih - 1);
        let p = &px[3 * (y * iw + x)..];
        [p[0] as f64, p[1] as f64, p[2] as f64]
    });
    assert!(errors.len() > 5000, "only {} pixels on the box", errors.len());
    let median = errors[errors.len() / 2];
    let p80 = errors[errors.len() * 8 / 10];
    assert!(median <= 6.0 && p80 <= 40.0, "median error {median}, 80th percentile {p80}");
    // Upside down (v from the bottom), most pixels would be wrong.
    let flipped = compare(scene, &view, &fb, |t, b| {
        let [i, j, k] = scene.triangles[t].map(|v| v as usize);
        let u = uv[i][0] * b[0] + uv[j][0] * b[1] + uv[k][0] * b[2];
        let v = 1.0 - (uv[i][1] * b[0] + uv[j][1] * b[1] + uv[k][1] * b[2]);
        let (iw, ih, px) = &image;
        let x = ((u.rem_euclid(1.0) * *iw as f64) as usize).min(iw - 1);
        let y = ((v.rem_euclid(1.0) * *ih as f64) as usize).min(ih - 1);
        let p = &px[3 * (y * iw + x)..];
        [p[0] as f64, p[1] as f64, p[2] as f64]
    });
    assert!(flipped[flipped.len() / 2] > 4.0 * median.max(2.0), "the flip is not told apart");
}

/// BoxVertexColors and VertexColorTest: COLOR_0 interpolated in linear light, times the
/// material's factor (and VertexColorTest's texture, whose pixels are white or black where
/// sampled here), shown in sRGB.
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn vertex_colours_are_shown() {
    let Some(dir) = samples_dir() else { return };
    let path = dir.join("BoxVertexColors/glTF/BoxVertexColors.gltf");
    let s = open(&path.display().to_string());
    let g = Gltf::open(&path);
    let w = World::new(s);
    let view = head_on(w.scene(), 100, 1.6);
    let fb = render_scene_as(&w, &view, None, None, Shading::Material);
    let scene = w.scene();
    // Each primitive instance's COLOR_0 accessor, by the scene's vertex index.
    let mut colour = vec![[1.0f64; 3]; scene.vertices.len()];
    let mut base = 0;
    for p in &scene.primitives {
        let prim = &g.json["meshes"][p.mesh as usize]["primitives"][p.primitive as usize];
        let pos = g.accessor(prim["attributes"]["POSITION"].as_u64().unwrap() as usize).len();
        if let Some(c) = prim["attributes"]["COLOR_0"].as_u64() {
            for (k, c) in g.accessor(c as usize).iter().enumerate() {
                colour[base + k] = [c[0], c[1], c[2]];
            }
        }
        base += pos;
    }
    assert_eq!(base, scene.vertices.len());
    let errors = compare(scene, &view, &fb, |t, b| {
        let [i, j, k] = scene.triangles[t].map(|v| v as usize);
        std::array::from_fn(|n| srgb(colour[i][n] * b[0] + colour[j][n] * b[1] + colour[k][n] * b[2]))
    });
    assert!(errors.len() > 3000, "only {} pixels", errors.len());
    assert!(
        errors[errors.len() * 99 / 100] <= 2.0,
        "99th percentile error {}",
        errors[errors.len() * 99 / 100]
    );
    let distinct: std::collections::BTreeSet<_> =
        fb.albedo.iter().flatten().map(|c| (c.0 / 32, c.1 / 32, c.2 / 32)).collect();
    assert!(distinct.len() >= 8, "vertex colours vary across the faces: {distinct:?}");
}

/// TextureCoordinateTest: each square shows its part of the template the right way round
/// (glTF's (0, 0) is the image's top-left). At a grid of points on every textured triangle,
/// the surface is the material's factor times the full-size image at the UV interpolated
/// from the oracle's TEXCOORD_0; with u or v flipped it would not be (the template is
/// mirror-symmetric but for its corner labels, so the labels decide).
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn texture_coordinates_start_at_the_top_left_of_the_image() {
    let Some(dir) = samples_dir() else { return };
    let base = dir.join("TextureCoordinateTest/glTF");
    let path = base.join("TextureCoordinateTest.gltf");
    let s = open(&path.display().to_string());
    let g = Gltf::open(&path);
    let mut d = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(base.join("TextureCoordinateTemplate.png")).unwrap(),
    ));
    d.set_transformations(png::Transformations::EXPAND);
    let mut r = d.read_info().unwrap();
    let mut img = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut img).unwrap();
    let (iw, ih) = (info.width as f64, info.height as f64);
    let ap = &s.appearance;
    // Per point: what is shown, what the image gives there, and what it would give flipped.
    let samples = |flip: (bool, bool)| {
        let mut out = Vec::new();
        let mut first_vertex = 0;
        for (k, p) in s.primitives.iter().enumerate() {
            let prim = &g.json["meshes"][p.mesh as usize]["primitives"][p.primitive as usize];
            let count = g.accessor(prim["attributes"]["POSITION"].as_u64().unwrap() as usize).len();
            let m = &ap.materials[ap.primitive_material[k].unwrap() as usize];
            if m.texture.is_some() {
                let uv = g.accessor(prim["attributes"]["TEXCOORD_0"].as_u64().unwrap() as usize);
                for t in p.first as usize..(p.first + p.count) as usize {
                    let tri = s.triangles[t];
                    let local = tri.map(|v| v as usize - first_vertex);
                    const N: usize = 60;
                    for (i, j) in (1..N).flat_map(|i| (1..N - i).map(move |j| (i, j))) {
                        let b = [i as f64 / N as f64, j as f64 / N as f64, 1.0 - (i + j) as f64 / N as f64];
                        let at = |c: usize| (0..3).map(|n| uv[local[n]][c] * b[n]).sum::<f64>();
                        let texel = |u: f64, v: f64| {
                            let x = ((u * iw) as usize).min(iw as usize - 1);
                            let y = ((v * ih) as usize).min(ih as usize - 1);
                            let t = img[4 * (y * iw as usize + x)] as f64 / 255.0;
                            srgb(t.powf(2.2) * m.base_color[0].max(m.base_color[2]) as f64)
                        };
                        let (u, v) = (at(0), at(1));
                        let want = texel(u, v);
                        let other = texel(if flip.0 { 1.0 - u } else { u }, if flip.1 { 1.0 - v } else { v });
                        let got = ap.surface(k, tri, b, 0.0).base.unwrap();
                        out.push((srgb(got[0].max(got[2]) as f64), want, other));
                    }
                }
            }
            first_vertex += count;
        }
        out
    };
    for flip in [(true, false), (false, true)] {
        // Where the flipped image differs clearly, the surface is mostly the unflipped one
        // (thin strokes are greyed by the 256-pixel copy, so not always).
        let telling: Vec<_> = samples(flip).into_iter().filter(|(_, w, o)| (w - o).abs() > 80.0).collect();
        assert!(telling.len() > 50, "flip {flip:?}: only {} telling points", telling.len());
        let right = telling.iter().filter(|(g, w, o)| (g - w).abs() < (g - o).abs()).count();
        assert!(
            right * 100 >= telling.len() * 65, // a flipped sampling would give about 30 %
            "flip {flip:?}: {right} of {} points follow the file's orientation",
            telling.len()
        );
    }
}

/// Triangle-id shading gives each triangle one colour of its own; depth runs from near
/// (bright) to far.
#[test]
fn triangle_ids_and_depth_shade_as_they_say() {
    let s = open("@assignment");
    let w = World::new(s);
    let b = w.scene().bounds.unwrap();
    let view = View {
        camera: Camera::perspective(b.center() + DVec3::new(0.3, -1.0, 1.0) * b.diagonal(), b.center(), 40.0),
        width: 80,
        height: 80,
        pixel_aspect: 1.0,
    };
    let fb = render_scene_as(&w, &view, None, None, Shading::TriangleId);
    let mut by_tri = std::collections::BTreeMap::new();
    for i in 0..fb.tri.len() {
        if fb.tri[i] != NO_TRIANGLE {
            let c = fb.albedo[i].unwrap();
            assert_eq!(*by_tri.entry(fb.tri[i]).or_insert(c), c);
        }
    }
    assert!(!by_tri.is_empty());
    let fb = render_scene_as(&w, &view, None, None, Shading::Depth);
    let seen: Vec<(f32, u8)> = (0..fb.tri.len())
        .filter(|i| fb.tri[*i] != NO_TRIANGLE)
        .map(|i| (fb.depth[i], fb.albedo[i].unwrap().0))
        .collect();
    for (a, b) in seen.iter().zip(seen.iter().skip(1)) {
        if a.0 < b.0 {
            assert!(a.1 >= b.1, "nearer is not darker: {a:?} {b:?}");
        }
    }
}

/// Images that cannot be decoded — a PNG header asking for 10 billion pixels, bytes that
/// are no image, a texture that does not exist — are warnings: the geometry loads, the
/// material shows its factor, nothing is allocated by the header's numbers.
#[test]
fn undecodable_images_are_warnings_not_errors() {
    use base64::Engine as _;
    let b64 = |b: &[u8]| base64::engine::general_purpose::STANDARD.encode(b);
    let tri: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0.].iter().flat_map(|v| v.to_le_bytes()).collect();
    let uv: Vec<u8> = [0f32, 0., 1., 0., 0., 1.].iter().flat_map(|v| v.to_le_bytes()).collect();
    let mut huge = b"\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR".to_vec();
    huge.extend_from_slice(&100_000u32.to_be_bytes());
    huge.extend_from_slice(&100_000u32.to_be_bytes());
    huge.extend_from_slice(&[8, 6, 0, 0, 0]);
    let crc = crc32(&huge[12..]);
    huge.extend_from_slice(&crc.to_be_bytes());
    // An empty IDAT: the header is complete, and no pixel data follows.
    huge.extend_from_slice(b"\0\0\0\0IDAT");
    huge.extend_from_slice(&crc32(b"IDAT").to_be_bytes());
    let json = serde_json::json!({"asset": {"version": "2.0"},
        "meshes": [{"primitives": [
            {"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "material": 0},
            {"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "material": 1},
            {"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "material": 2}]}],
        "materials": [
            {"pbrMetallicRoughness": {"baseColorFactor": [1, 0, 0, 1], "baseColorTexture": {"index": 0}}},
            {"pbrMetallicRoughness": {"baseColorTexture": {"index": 1}}},
            {"pbrMetallicRoughness": {"baseColorTexture": {"index": 7}}}],
        "textures": [{"source": 0}, {"source": 1}],
        "images": [{"uri": format!("data:image/png;base64,{}", b64(&huge))}, {"uri": format!("data:image/png;base64,{}", b64(b"not an image"))}],
        "nodes": [{"mesh": 0}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
                      {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 1, "byteLength": 24}],
        "buffers": [{"byteLength": 36, "uri": format!("data:application/octet-stream;base64,{}", b64(&tri))},
                    {"byteLength": 24, "uri": format!("data:application/octet-stream;base64,{}", b64(&uv))}]});
    let path = common::scratch("appearance").join("bad-images.gltf");
    std::fs::write(&path, json.to_string()).unwrap();
    let s = open(&path.display().to_string());
    assert_eq!(s.len(), 3);
    let w = |needle: &str| s.warnings.iter().any(|w| w.contains(needle));
    assert!(w("images[0]: is 100000×100000 pixels"), "{:?}", s.warnings);
    assert!(w("images[1]: not a PNG or JPEG image"), "{:?}", s.warnings);
    assert!(w("texture 7 does not exist"), "{:?}", s.warnings);
    assert!(s.appearance.images.iter().all(|i| i.is_none()));
    // The factor stays: red.
    let surface = s.appearance.surface(0, s.triangles[0], [1.0, 0.0, 0.0], 0.0);
    assert_eq!(surface.base, Some([1.0, 0.0, 0.0, 1.0]));
    // `cast` does not read the look at all.
    let plain = scene::load(&path.display().to_string(), &LoadOptions::default()).unwrap();
    assert!(plain.warnings.is_empty() && plain.appearance.materials.is_empty(), "{:?}", plain.warnings);
}

/// CRC-32 (PNG's), for a hand-made chunk.
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for b in bytes {
        c ^= *b as u32;
        for _ in 0..8 {
            c = if c & 1 == 1 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
        }
    }
    !c
}

/// `inspect` lists what a file holds besides geometry, like gltf-transform's: materials with
/// their textures, images with size in pixels (from the header, checked here against the
/// decoder) and bytes, samplers, animations with their duration, and what trisect does
/// with each extension; the JSON keeps full precision.
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn inspect_lists_materials_images_samplers_and_animations() {
    let Some(dir) = samples_dir() else { return };
    let bin = env!("CARGO_BIN_EXE_trisect");
    let run = |args: &[&str]| {
        let out = std::process::Command::new(bin).args(args).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let man = dir.join("CesiumMan/glTF-Binary/CesiumMan.glb").display().to_string();
    let text = run(&["inspect", &man]);
    for want in [
        "0 \"Cesium_Man-effect\": base colour (1, 1, 1, 1); baseColor texture 0; OPAQUE",
        "0: image 0, sampler 0",
        "0: 1024×1024 px, 205 KiB, image/jpeg, bufferView 8",
        "0: mag LINEAR, min NEAREST_MIPMAP_LINEAR, wrap REPEAT × REPEAT",
        "0: 57 channels, 1.958 s",
    ] {
        assert!(text.contains(want), "'{want}' not in\n{text}");
    }
    let json: serde_json::Value = serde_json::from_str(&run(&["inspect", &man, "--format", "json"])).unwrap();
    let d = json["animation_clips"][0]["duration"].as_f64().unwrap();
    assert!((d - 1.958).abs() < 5e-4 && d != 1.958, "full precision: {d}");
    assert_eq!(json["animations"], 1);
    // The header's size is the decoder's.
    let g = Gltf::open(std::path::Path::new(&man));
    let view = &g.json["bufferViews"][8];
    let off = view["byteOffset"].as_u64().unwrap_or(0) as usize;
    let len = view["byteLength"].as_u64().unwrap() as usize;
    let jpeg = &g.buffers[0][off..off + len];
    let mut d = zune_jpeg::JpegDecoder::new(zune_jpeg::zune_core::bytestream::ZCursor::new(jpeg));
    d.decode_headers().unwrap();
    assert_eq!(d.dimensions(), Some((1024, 1024)));
    assert_eq!(json["images"][0]["bytes"], len as u64);
    // Extensions say what trisect does with them.
    let text =
        run(&["inspect", &dir.join("SimpleInstancing/glTF/SimpleInstancing.gltf").display().to_string()]);
    assert!(text.contains("  EXT_mesh_gpu_instancing: read"), "{text}");
    let text = run(&["inspect", &dir.join("Box/glTF-Draco/Box.gltf").display().to_string()]);
    assert!(text.contains("KHR_draco_mesh_compression, required: decoded (in a child process"), "{text}");
    // Cameras state their clipping planes and aspect.
    let text = run(&["inspect", &dir.join("Cameras/glTF/Cameras.gltf").display().to_string()]);
    assert!(text.contains("perspective, yfov 40.107°, aspect 1, znear 0.01, zfar 100"), "{text}");
    assert!(text.contains("orthographic, xmag 1 ymag 1, znear 0.01, zfar 100"), "{text}");
}

/// A glTF camera is looked through as authored: its aspect ratio letterboxed into the
/// viewport (bars are background), its clipping planes honoured.
#[test]
fn gltf_cameras_keep_their_aspect_and_clipping_planes() {
    use trisect::geom::camera::Frame;
    let w = World::new(open("@assignment"));
    let c = w.scene().bounds.unwrap().center();
    let base = Camera::perspective(c + DVec3::Z * 6.0, c, 60.0);
    let view = |frame: Option<Frame>| View {
        camera: Camera { frame, ..base },
        width: 60,
        height: 60,
        pixel_aspect: 1.0,
    };
    let drawn = |fb: &Framebuffer, rows: std::ops::Range<usize>| {
        rows.flat_map(|y| (0..fb.width).map(move |x| (x, y)))
            .filter(|(x, y)| fb.tri[y * fb.width + x] != NO_TRIANGLE)
            .count()
    };
    // Aspect 2 in a square viewport: the picture is the middle half of the rows.
    let wide = view(Some(Frame { aspect: Some(2.0), znear: 0.0, zfar: None }));
    assert!(!wide.in_frame(30.0, 5.0) && wide.in_frame(30.0, 30.0) && wide.in_frame(0.5, 30.0));
    let fb = render_scene_as(&w, &wide, None, None, Shading::Material);
    assert_eq!(drawn(&fb, 0..14) + drawn(&fb, 46..60), 0, "the bars show nothing");
    assert!(drawn(&fb, 16..44) > 0);
    // The authored width fills the viewport: the same scene point is at the same column.
    let plain = view(None);
    let p = w.scene().triangle(0).centroid();
    let (xa, _, _) = wide.project(p).unwrap();
    let (xb, _, _) = plain.project(p).unwrap();
    assert!((xa - 30.0).abs() < (xb - 30.0).abs() + 1e-9, "letterboxing shows more across, not less");
    // Aspect 1/2: pillarboxed, the middle half of the columns.
    let tall = view(Some(Frame { aspect: Some(0.5), znear: 0.0, zfar: None }));
    assert!(!tall.in_frame(5.0, 30.0) && tall.in_frame(30.0, 30.0) && tall.in_frame(30.0, 0.5));
    // Clipping: a near plane beyond the scene shows nothing, a far plane before it too; planes
    // around it show what the free camera shows.
    let d = (base.eye - c).length();
    for (znear, zfar, visible) in
        [(d + 50.0, None, false), (0.0, Some(d * 0.1), false), (0.01, Some(d * 10.0), true)]
    {
        let fb =
            render_scene_as(&w, &view(Some(Frame { aspect: None, znear, zfar })), None, None, Shading::Flat);
        assert_eq!(drawn(&fb, 0..60) > 0, visible, "znear {znear} zfar {zfar:?}");
        if visible {
            assert_eq!(fb.tri, render_scene(&w, &plain, None, None).tri);
        }
    }
}

/// Two triangles facing +Z, one behind the other: the front one (z = 1) in `front`, the back
/// one (z = 0) opaque red with the default sides.
fn two_layers(name: &str, front: serde_json::Value) -> World {
    use base64::Engine as _;
    let v: Vec<u8> = [-1f32, -1., 1., 1., -1., 1., 0., 1., 1., -1., -1., 0., 1., -1., 0., 0., 1., 0.]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&v)
    );
    let json = serde_json::json!({"asset": {"version": "2.0"},
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}, {"attributes": {"POSITION": 1}, "material": 1}]}],
        "materials": [front, {"pbrMetallicRoughness": {"baseColorFactor": [1, 0, 0, 1]}}],
        "nodes": [{"mesh": 0}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
                      {"bufferView": 0, "byteOffset": 36, "componentType": 5126, "count": 3, "type": "VEC3"}],
        "bufferViews": [{"buffer": 0, "byteLength": 72}],
        "buffers": [{"byteLength": 72, "uri": uri}]});
    let path = common::scratch("appearance").join(name);
    std::fs::write(&path, json.to_string()).unwrap();
    World::new(open(&path.display().to_string()))
}

/// alphaMode MASK cuts the surface out of the picture where alpha < alphaCutoff: the
/// viewport sees what lies behind; the hit test does too only behind `:alpha on` (by default
/// the maths is about triangles).
#[test]
fn masked_materials_let_the_picture_through() {
    let w = two_layers(
        "mask.gltf",
        serde_json::json!({"pbrMetallicRoughness": {"baseColorFactor": [0, 1, 0, 0.2]}, "alphaMode": "MASK", "alphaCutoff": 0.5}),
    );
    let view = View {
        camera: Camera::perspective(DVec3::new(0.0, 0.0, 5.0), DVec3::new(0.0, 0.0, 0.5), 40.0),
        width: 40,
        height: 40,
        pixel_aspect: 1.0,
    };
    let centre = 20 * 40 + 20;
    let material = render_scene_as(&w, &view, None, None, Shading::Material);
    assert_eq!(material.tri[centre], 1, "the masked front triangle is seen through");
    assert_eq!(material.albedo[centre].map(|c| (c.0, c.1)), Some((255, 0)));
    let flat = render_scene_as(&w, &view, None, None, Shading::Flat);
    assert_eq!(flat.tri[centre], 0, "flat shading shows the triangles as they are");
    let ray = trisect::geom::Ray::new(DVec3::new(0.0, 0.0, 5.0), DVec3::new(0.0, 0.0, -1.0)).unwrap();
    let hit = w.closest_hit(&ray, Default::default(), None).unwrap();
    assert_eq!(hit.triangle, 0, "the hit test ignores materials");
    // Behind `:alpha on`, the viewer's hit test lets the ray through the cut-out too.
    use trisect::app::{App, AppOptions, update};
    let mut app = App::new(w, AppOptions::sized((100, 30)));
    let run = |app: &mut App, line: &str| {
        for a in trisect::app::command::parse(line).unwrap() {
            update(app, a);
        }
    };
    run(&mut app, "ray 0,0,5 0,0,-1");
    assert_eq!(app.query.closest.map(|h| h.triangle), Some(0));
    run(&mut app, "alpha on");
    assert_eq!(app.query.closest.map(|h| (h.triangle, h.t)), Some((1, 5.0)), "through the cut-out");
    run(&mut app, "alpha off");
    assert_eq!(app.query.closest.map(|h| h.triangle), Some(0));
}

/// The README's textured screen: BoxTextured's class map and the colours of a row of its
/// cells, as `script --format ansi` prints them (the texture's colours vary across the face).
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn the_readme_textured_screen_is_current() {
    use trisect::headless::{self, ScriptFormat, ScriptRun};
    let Some(dir) = samples_dir() else { return };
    let keys = ":ray 5,5,5 1,1,1<Enter>:panel off<Enter>:grid off<Enter>:cam 0,0.4,2.2 0,0,0 40<Enter>";
    let shot = |format| {
        let run = ScriptRun {
            scene: dir.join("BoxTextured/glTF/BoxTextured.gltf").display().to_string(),
            items: trisect::input::parse_script(keys).unwrap(),
            size: (48, 18),
            format,
            color: trisect::render::ColorMode::TrueColor,
        };
        headless::run(&run, &LoadOptions { appearance: true, ..Default::default() }).unwrap()
    };
    let text = shot(ScriptFormat::Text);
    let ansi = shot(ScriptFormat::Ansi);
    // Row 12 of the viewport, cells 12–28 step 2: each cell's top and bottom colour.
    let row = ansi.lines().nth(12).unwrap();
    let mut cells = Vec::new();
    let (mut fg, mut bg) = (String::new(), String::new());
    let mut rest = row;
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix("\u{1b}[") {
            let end = r.find('m').unwrap();
            let parts: Vec<&str> = r[..end].split(';').collect();
            let mut k = 0;
            while k < parts.len() {
                match (parts[k], parts.get(k + 1)) {
                    ("38", Some(&"2")) => {
                        fg = format!(
                            "#{:02x}{:02x}{:02x}",
                            parts[k + 2].parse::<u8>().unwrap(),
                            parts[k + 3].parse::<u8>().unwrap(),
                            parts[k + 4].parse::<u8>().unwrap()
                        );
                        k += 5;
                    }
                    ("48", Some(&"2")) => {
                        bg = format!(
                            "#{:02x}{:02x}{:02x}",
                            parts[k + 2].parse::<u8>().unwrap(),
                            parts[k + 3].parse::<u8>().unwrap(),
                            parts[k + 4].parse::<u8>().unwrap()
                        );
                        k += 5;
                    }
                    ("38", Some(&"5")) | ("48", Some(&"5")) => {
                        let c = trisect::render::color::xterm_rgb(parts[k + 2].parse().unwrap());
                        let hex = format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2);
                        if parts[k] == "38" {
                            fg = hex
                        } else {
                            bg = hex
                        }
                        k += 3;
                    }
                    _ => k += 1,
                }
            }
            rest = &r[end + 1..];
        } else {
            let ch = rest.chars().next().unwrap();
            let (top, bottom) = if ch == '▄' { (bg.clone(), fg.clone()) } else { (fg.clone(), bg.clone()) };
            cells.push(format!("{top} / {bottom}"));
            rest = &rest[ch.len_utf8()..];
        }
    }
    let table: String = (12..=28)
        .step_by(2)
        .map(|c| {
            format!("| {c} | `{}` | {} |\n", text.lines().nth(12).unwrap().chars().nth(c).unwrap(), cells[c])
        })
        .collect();
    let expected =
        format!("```text\n{text}```\n\n| column | class | top / bottom pixel |\n|---|---|---|\n{table}");
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let section = readme.split("### How a scene looks").nth(1).expect("README has the section");
    assert!(section.contains(&expected), "update the README's textured screen to:\n{expected}");
}

/// BLEND is drawn see-through (the front triangle keeps the pixel, what lies behind shows by
/// its transparency), and a one-sided material's back face is unlit.
#[test]
fn blended_surfaces_show_what_is_behind_and_back_faces_are_dark() {
    let w = two_layers(
        "blend.gltf",
        serde_json::json!({"pbrMetallicRoughness": {"baseColorFactor": [0, 1, 0, 0.5]}, "alphaMode": "BLEND", "doubleSided": true}),
    );
    let view = |z: f64| View {
        camera: Camera::perspective(DVec3::new(0.0, 0.0, z), DVec3::new(0.0, 0.0, 0.5), 40.0),
        width: 40,
        height: 40,
        pixel_aspect: 1.0,
    };
    let centre = 20 * 40 + 20;
    let fb = render_scene_as(&w, &view(5.0), None, None, Shading::Material);
    assert_eq!(fb.tri[centre], 0, "the see-through triangle keeps the pixel");
    let c = fb.albedo[centre].unwrap();
    assert!(c.0 > 60 && c.1 > 60 && c.2 == 0, "green over red: {c:?}");
    // From behind, the one-sided red triangle faces away: it is at the ambient floor.
    let fb = render_scene_as(&w, &view(-5.0), None, None, Shading::Material);
    let red = (0..fb.tri.len()).find(|i| fb.tri[*i] == 1).expect("the red triangle is seen");
    assert_eq!(fb.shade[red], (trisect::render::AMBIENT * 255.0).round() as u8);
    // Flat shading lights both sides alike.
    let flat = render_scene_as(&w, &view(-5.0), None, None, Shading::Flat);
    assert!(flat.shade[red] > 200, "{}", flat.shade[red]);
}

/// VertexColorTest: the "Test" row's checks are multiplied by red, green or blue vertex
/// colours, which zero the other two channels (an engine that ignores COLOR_0 shows a
/// cyan, magenta or yellow X there). Wherever all three of a triangle's vertices have a
/// channel at 0, every pixel of it has that channel at 0; and such pixels exist.
#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn vertex_colours_multiply_the_texture() {
    let Some(dir) = samples_dir() else { return };
    let s = open(&dir.join("VertexColorTest/glTF-Binary/VertexColorTest.glb").display().to_string());
    let w = World::new(s);
    let view = head_on(w.scene(), 160, 1.2);
    let fb = render_scene_as(&w, &view, None, None, Shading::Material);
    let scene = w.scene();
    let colors = &scene.appearance.colors;
    assert_eq!(colors.len(), scene.vertices.len());
    let mut zeroed = 0;
    for i in 0..fb.tri.len() {
        if fb.tri[i] == NO_TRIANGLE {
            continue;
        }
        let tri = scene.triangles[fb.tri[i] as usize].map(|v| colors[v as usize]);
        let c = fb.albedo[i].unwrap();
        for (k, got) in [c.0, c.1, c.2].into_iter().enumerate() {
            if tri.iter().all(|v| v[k] == 0.0) {
                assert_eq!(got, 0, "pixel {i}: channel {k} should be zeroed by COLOR_0 {tri:?}");
                zeroed += 1;
            }
        }
    }
    assert!(zeroed > 200, "only {zeroed} zeroed channels seen");
}
