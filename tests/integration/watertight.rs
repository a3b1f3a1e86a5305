//! Watertightness: a million seeded rays from inside closed meshes — an icosphere, a cube and
//! the corpus' Fox (closed once its positions are welded) — most of them aimed exactly at
//! vertices and edge midpoints, where an f32 test lets rays slip between triangles. Every one
//! must hit, and a sample agrees with brute force.

use crate::support as common;

use common::{Rng, generated, sample};
use glam::DVec3;
use trisect::generate::GenKind;
use trisect::geom::Ray;
use trisect::scene::bvh::{Rules, brute_force};
use trisect::scene::{Scene, World};

/// Rays per scene: three scenes make a million.
const PER_SCENE: usize = 333_334;

/// Is `p` inside the closed mesh? Odd crossings along three unrelated directions.
fn inside(bvh: &World, p: DVec3) -> bool {
    [DVec3::new(0.31, 0.87, 0.38), DVec3::new(-0.72, 0.11, 0.68), DVec3::new(0.05, -0.64, -0.77)]
        .iter()
        .all(|d| bvh.all_hits(&Ray::new(p, *d).unwrap(), Rules::default(), None).len() % 2 == 1)
}

/// Interior points: random points of the bounds that the parity test puts inside, kept away
/// from the surface so that no ray starts on it.
fn interior_points(scene: &Scene, bvh: &World, rng: &mut Rng, n: usize) -> Vec<DVec3> {
    let b = scene.bounds.unwrap();
    let (c, half) = (b.center(), (b.max - b.min) * 0.5);
    let mut out = Vec::new();
    for _ in 0..100_000 {
        if out.len() == n {
            break;
        }
        let p = c + half * rng.vec_signed();
        let near = bvh.closest_hit(&Ray::new(p, rng.unit_vector()).unwrap(), Rules::default(), None);
        if inside(bvh, p) && near.is_some_and(|h| h.t > 1e-3 * b.diagonal()) {
            out.push(p);
        }
    }
    assert_eq!(out.len(), n, "{}: found only {} interior points", scene.name, out.len());
    out
}

/// Seeded rays from interior points: a third through vertices, a third through edge
/// midpoints, a third through random points of triangles; d of random length.
fn rays_from_inside(scene: &Scene, bvh: &World, seed: u64) -> Vec<Ray> {
    let mut rng = Rng::new(seed);
    let origins = interior_points(scene, bvh, &mut rng, 64);
    let v = |i: u32| scene.vertices[i as usize];
    let mut rays = Vec::with_capacity(PER_SCENE);
    while rays.len() < PER_SCENE {
        let t = scene.triangles[(rng.u64() % scene.triangles.len() as u64) as usize];
        let k = (rng.u64() % 3) as usize;
        let target = match rays.len() % 3 {
            0 => v(t[k]),
            1 => (v(t[k]) + v(t[(k + 1) % 3])) * 0.5,
            _ => {
                let (b, g) = (rng.f64(), rng.f64());
                let (b, g) = if b + g > 1.0 { (1.0 - b, 1.0 - g) } else { (b, g) };
                v(t[0]) + (v(t[1]) - v(t[0])) * b + (v(t[2]) - v(t[0])) * g
            }
        };
        let origin = origins[(rng.u64() % origins.len() as u64) as usize];
        let len = 0.25 + 4.0 * rng.f64();
        rays.push(Ray::new(origin, (target - origin) * len).unwrap());
    }
    rays
}

fn assert_watertight(scene: &Scene, seed: u64) {
    let bvh = World::new(scene.clone());
    let rays = rays_from_inside(scene, &bvh, seed);
    let hits = bvh.cast_many(&rays, Rules::default());
    let missed: Vec<(usize, &Ray)> = rays.iter().enumerate().filter(|(i, _)| hits[*i].is_none()).collect();
    assert!(
        missed.is_empty(),
        "{}: {} of {} rays from inside slipped through; the first: {:?}",
        scene.name,
        missed.len(),
        rays.len(),
        &missed[..missed.len().min(5)]
    );
    for (i, ray) in rays.iter().enumerate().step_by(997) {
        let slow = brute_force(scene, ray, Rules::default(), None);
        assert_eq!(hits[i].map(|h| h.triangle), slow.map(|h| h.triangle), "{}: ray {i} {ray:?}", scene.name);
    }
}

#[test]
fn icosphere_is_watertight() {
    assert_watertight(&generated("icosphere.glb", GenKind::Icosphere { subdivisions: 3, radius: 1.0 }), 1);
}

#[test]
fn cube_is_watertight() {
    assert_watertight(&generated("cube.glb", GenKind::Cube), 2);
}

#[test]
fn fox_is_watertight() {
    let Some(fox) = sample("Fox/glTF/Fox.gltf") else { return };
    assert_watertight(&fox, 3);
}
