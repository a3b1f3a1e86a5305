//! The mesh generators behind [`super::generate`]: pure functions of their parameters.

use std::collections::HashMap;
use std::f64::consts::TAU;
use std::hash::{BuildHasherDefault, Hasher};

use super::{GenError, GenMesh, GenNode, GenScene, GenTransform, MAX_SUBDIVISIONS, MAX_TRIANGLES};
use crate::rng::SplitMix64;

/// Rounds an `f64` point to the `f32` that is stored (round to nearest, deterministic).
fn to_f32(p: [f64; 3]) -> [f32; 3] {
    [p[0] as f32, p[1] as f32, p[2] as f32]
}

/// Fails with [`GenError::TooLarge`] unless `triangles <= MAX_TRIANGLES`.
fn check_triangles(triangles: u64) -> Result<(), GenError> {
    if triangles > MAX_TRIANGLES {
        return Err(GenError::TooLarge { what: "triangles", requested: triangles, limit: MAX_TRIANGLES });
    }
    Ok(())
}

/// Wraps one mesh in a scene with a single root node (identity transform) instancing it.
pub(super) fn single_node(mesh: GenMesh, node_name: &str) -> GenScene {
    GenScene {
        meshes: vec![mesh],
        nodes: vec![GenNode {
            name: node_name.to_owned(),
            mesh: Some(0),
            transform: GenTransform::Identity,
            children: Vec::new(),
        }],
        roots: vec![0],
    }
}

/// The assignment's triangle a = (-2,-2,1), b = (2,-2,1), c = (0,2,1), facing +z.
pub(super) fn assignment() -> GenMesh {
    GenMesh {
        name: "assignment_triangle".to_owned(),
        positions: vec![[-2.0, -2.0, 1.0], [2.0, -2.0, 1.0], [0.0, 2.0, 1.0]],
        indices: vec![0, 1, 2],
    }
}

/// One triangle a, b, c as typed; each coordinate must be finite and fit an f32.
pub(super) fn triangle(v: [[f64; 3]; 3]) -> Result<GenMesh, GenError> {
    if v.iter().flatten().any(|x| !x.is_finite() || x.abs() > f32::MAX as f64) {
        return Err(GenError::InvalidParameter {
            what: "vertices",
            reason: "every coordinate must be finite and fit an f32",
        });
    }
    Ok(GenMesh {
        name: "typed_triangle".to_owned(),
        positions: v.iter().map(|p| p.map(|x| x as f32)).collect(),
        indices: vec![0, 1, 2],
    })
}

/// Two triangles in z = 0 sharing the edge between vertices 1 and 2, both facing +z.
pub(super) fn shared_edge() -> GenMesh {
    GenMesh {
        name: "shared_edge".to_owned(),
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]],
        indices: vec![0, 1, 2, 2, 1, 3],
    }
}

/// Unit cube centred at the origin; vertex `v` has coordinate `+0.5` on axis `k` when
/// bit `k` of `v` is set.
pub(super) fn cube() -> GenMesh {
    // Each face as a quad a, b, c, d counter-clockwise seen from outside.
    const FACES: [[u32; 4]; 6] = [
        [1, 3, 7, 5], // +x
        [0, 4, 6, 2], // -x
        [2, 6, 7, 3], // +y
        [0, 1, 5, 4], // -y
        [4, 5, 7, 6], // +z
        [0, 2, 3, 1], // -z
    ];
    let coord = |v: u32, axis: u32| if (v >> axis) & 1 == 1 { 0.5 } else { -0.5 };
    let positions = (0..8).map(|v| [coord(v, 0), coord(v, 1), coord(v, 2)]).collect();
    let indices = FACES.iter().flat_map(|&[a, b, c, d]| [a, b, c, a, c, d]).collect();
    GenMesh { name: "cube".to_owned(), positions, indices }
}

/// Hasher for the packed `(low, high)` edge keys of the icosphere's midpoint cache: one
/// multiply and a fold, much cheaper than SipHash. Only lookups go through the map, so the
/// output never depends on its iteration order.
#[derive(Default)]
struct EdgeKeyHasher(u64);

impl Hasher for EdgeKeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b) ^ self.0.rotate_left(8));
        }
    }

    fn write_u64(&mut self, key: u64) {
        let x = key.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        self.0 = x ^ (x >> 29);
    }
}

/// Sphere of `radius` from an icosahedron subdivided `subdivisions` times, each step
/// splitting every triangle into four through its edge midpoints (pushed onto the sphere).
/// Midpoints are shared through a per-step edge map, so the mesh stays watertight.
pub(super) fn icosphere(subdivisions: u32, radius: f64) -> Result<GenMesh, GenError> {
    if subdivisions > MAX_SUBDIVISIONS {
        return Err(GenError::TooLarge {
            what: "icosphere subdivisions",
            requested: u64::from(subdivisions),
            limit: u64::from(MAX_SUBDIVISIONS),
        });
    }
    if !(radius.is_finite() && radius > 0.0) {
        return Err(GenError::InvalidParameter { what: "radius", reason: "must be finite and > 0" });
    }
    let final_triangles = 20u64 << (2 * subdivisions);
    check_triangles(final_triangles)?;
    let final_vertices = (10u64 << (2 * subdivisions)) + 2;

    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let base: [[f64; 3]; 12] = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    // Counter-clockwise seen from outside.
    const FACES: [[u32; 3]; 20] = [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];

    // Sizes are bounded by MAX_SUBDIVISIONS, so these fit in usize and u32.
    let mut verts: Vec<[f64; 3]> = Vec::with_capacity(final_vertices as usize);
    verts.extend(base.iter().map(|&p| normalize(p)));
    let mut tris: Vec<[u32; 3]> = FACES.to_vec();
    let mut midpoints: HashMap<u64, u32, BuildHasherDefault<EdgeKeyHasher>> = HashMap::default();

    for _ in 0..subdivisions {
        // Every edge is shared by two triangles: 3F/2 edges, each adding one vertex.
        midpoints.clear();
        midpoints.reserve(tris.len() * 3 / 2);
        let mut next = Vec::with_capacity(tris.len() * 4);
        for &[a, b, c] in &tris {
            let ab = midpoint(&mut verts, &mut midpoints, a, b);
            let bc = midpoint(&mut verts, &mut midpoints, b, c);
            let ca = midpoint(&mut verts, &mut midpoints, c, a);
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }
    debug_assert_eq!(verts.len() as u64, final_vertices);
    debug_assert_eq!(tris.len() as u64, final_triangles);

    let positions = verts.iter().map(|&[x, y, z]| to_f32([x * radius, y * radius, z * radius])).collect();
    let indices = tris.into_iter().flatten().collect();
    Ok(GenMesh { name: "icosphere".to_owned(), positions, indices })
}

/// Index of the (unit-sphere) midpoint of edge `a`–`b`, created on first use.
fn midpoint(
    verts: &mut Vec<[f64; 3]>,
    cache: &mut HashMap<u64, u32, BuildHasherDefault<EdgeKeyHasher>>,
    a: u32,
    b: u32,
) -> u32 {
    let key = (u64::from(a.min(b)) << 32) | u64::from(a.max(b));
    *cache.entry(key).or_insert_with(|| {
        let (p, q) = (verts[a as usize], verts[b as usize]);
        let index = verts.len() as u32;
        verts.push(normalize([p[0] + q[0], p[1] + q[1], p[2] + q[2]]));
        index
    })
}

/// `p / |p|` (callers never pass the zero vector).
fn normalize([x, y, z]: [f64; 3]) -> [f64; 3] {
    let len = (x * x + y * y + z * z).sqrt();
    [x / len, y / len, z / len]
}

/// Seeded height field over a `cells x cells` grid spanning `[-extent/2, extent/2]^2`.
///
/// Height is four sinusoid octaves (seeded direction, phase and amplitude; wavelength
/// halving, amplitude halving from 8% of `extent`) plus per-vertex noise of at most 5% of
/// the cell size, so slopes stay moderate at any resolution. Vertex `(i, j)` (x index `i`,
/// y index `j`) has index `j * (cells + 1) + i`.
pub(super) fn terrain(cells: u32, extent: f64, seed: u64) -> Result<GenMesh, GenError> {
    if cells == 0 {
        return Err(GenError::InvalidParameter { what: "cells", reason: "must be >= 1" });
    }
    if !(extent.is_finite() && extent > 0.0) {
        return Err(GenError::InvalidParameter { what: "extent", reason: "must be finite and > 0" });
    }
    check_triangles(u64::from(cells).saturating_mul(u64::from(cells)).saturating_mul(2))?;

    struct Octave {
        dir: [f64; 2],
        wavenumber: f64,
        phase: f64,
        amplitude: f64,
    }
    let mut rng = SplitMix64::new(seed);
    let octaves: Vec<Octave> = (0..4)
        .map(|k| {
            let angle = rng.range(0.0, TAU);
            let phase = rng.range(0.0, TAU);
            let gain = rng.range(0.75, 1.25);
            let octave_scale = f64::from(1u32 << k);
            Octave {
                dir: [angle.cos(), angle.sin()],
                wavenumber: TAU * 1.5 * octave_scale / extent,
                phase,
                amplitude: 0.08 * extent * gain / octave_scale,
            }
        })
        .collect();
    let cell = extent / f64::from(cells);
    let noise = 0.05 * cell;

    let side = cells as usize + 1;
    let mut positions = Vec::with_capacity(side * side);
    for j in 0..=cells {
        let y = extent * (f64::from(j) / f64::from(cells)) - extent / 2.0;
        for i in 0..=cells {
            let x = extent * (f64::from(i) / f64::from(cells)) - extent / 2.0;
            let smooth: f64 = octaves
                .iter()
                .map(|o| o.amplitude * (o.wavenumber * (o.dir[0] * x + o.dir[1] * y) + o.phase).sin())
                .sum();
            let z = smooth + rng.range(-noise, noise);
            positions.push(to_f32([x, y, z]));
        }
    }

    let side = cells + 1;
    let mut indices = Vec::with_capacity(6 * cells as usize * cells as usize);
    for j in 0..cells {
        for i in 0..cells {
            let a = j * side + i;
            let (b, c, d) = (a + 1, a + side, a + side + 1);
            indices.extend_from_slice(&[a, b, d, a, d, c]);
        }
    }
    Ok(GenMesh { name: "terrain".to_owned(), positions, indices })
}

/// `count` unrelated triangles in `[0,1]^3`: per triangle a centre uniform in the cube,
/// then three vertices offset from it uniformly in `[-size/2, size/2]^3` and clamped to
/// the cube. Vertices are never shared (triangle `t` uses indices `3t, 3t+1, 3t+2`).
pub(super) fn soup(count: u32, size: f64, seed: u64) -> Result<GenMesh, GenError> {
    if count == 0 {
        return Err(GenError::InvalidParameter { what: "count", reason: "must be >= 1" });
    }
    if !(size.is_finite() && size >= 0.0) {
        return Err(GenError::InvalidParameter { what: "size", reason: "must be finite and >= 0" });
    }
    check_triangles(u64::from(count))?;

    let mut rng = SplitMix64::new(seed);
    let half = size / 2.0;
    let mut positions = Vec::with_capacity(3 * count as usize);
    for _ in 0..count {
        let centre = [rng.next_f64(), rng.next_f64(), rng.next_f64()];
        for _ in 0..3 {
            let mut p = [0.0; 3];
            for (out, c) in p.iter_mut().zip(centre) {
                *out = (c + rng.range(-half, half)).clamp(0.0, 1.0);
            }
            positions.push(to_f32(p));
        }
    }
    let indices = (0..3 * count).collect();
    Ok(GenMesh { name: "soup".to_owned(), positions, indices })
}

/// The hierarchy of [`super::GenKind::Nested`]:
///
/// ```text
/// 0 root            identity, no mesh
/// ├─ 1 left_group   TRS, no mesh (groups only)
/// │  ├─ 2 left_sphere   TRS, icosphere
/// │  └─ 3 left_box      TRS, rotated 30° about z, non-uniform scale (2, 0.5, 1), cube
/// └─ 4 right_arm    matrix: 90° about y, then (2,0,0); cube
///    └─ 5 right_mirror  TRS with scale (-1,1,1) (determinant < 0), icosphere
///       └─ 6 right_tip  matrix: uniform scale 0.5, then (1,0,0); cube
/// ```
pub(super) fn nested() -> Result<GenScene, GenError> {
    let sphere = GenMesh { name: "icosphere_s1".to_owned(), ..icosphere(1, 0.5)? };
    const IDENTITY_Q: [f64; 4] = [0.0, 0.0, 0.0, 1.0];
    // Column-major: rotation by 90° about +y (x -> -z), then translation (2, 0, 0).
    #[rustfmt::skip]
    const ARM: [f64; 16] = [
        0.0, 0.0, -1.0, 0.0,
        0.0, 1.0,  0.0, 0.0,
        1.0, 0.0,  0.0, 0.0,
        2.0, 0.0,  0.0, 1.0,
    ];
    // Column-major: uniform scale 0.5, then translation (1, 0, 0).
    #[rustfmt::skip]
    const TIP: [f64; 16] = [
        0.5, 0.0, 0.0, 0.0,
        0.0, 0.5, 0.0, 0.0,
        0.0, 0.0, 0.5, 0.0,
        1.0, 0.0, 0.0, 1.0,
    ];
    let half_angle = 30f64.to_radians() / 2.0;
    let node = |name: &str, mesh: Option<usize>, transform: GenTransform, children: Vec<usize>| GenNode {
        name: name.to_owned(),
        mesh,
        transform,
        children,
    };
    let nodes = vec![
        node("root", None, GenTransform::Identity, vec![1, 4]),
        node(
            "left_group",
            None,
            GenTransform::Trs { translation: [-2.0, 0.0, 0.0], rotation: IDENTITY_Q, scale: [1.0; 3] },
            vec![2, 3],
        ),
        node(
            "left_sphere",
            Some(0),
            GenTransform::Trs { translation: [0.0, 0.0, 1.0], rotation: IDENTITY_Q, scale: [1.0; 3] },
            vec![],
        ),
        node(
            "left_box",
            Some(1),
            GenTransform::Trs {
                translation: [0.0, 0.0, -1.0],
                rotation: [0.0, 0.0, half_angle.sin(), half_angle.cos()],
                scale: [2.0, 0.5, 1.0],
            },
            vec![],
        ),
        node("right_arm", Some(1), GenTransform::Matrix(ARM), vec![5]),
        node(
            "right_mirror",
            Some(0),
            GenTransform::Trs { translation: [0.0, 1.5, 0.0], rotation: IDENTITY_Q, scale: [-1.0, 1.0, 1.0] },
            vec![6],
        ),
        node("right_tip", Some(1), GenTransform::Matrix(TIP), vec![]),
    ];
    Ok(GenScene { meshes: vec![sphere, cube()], nodes, roots: vec![0] })
}
