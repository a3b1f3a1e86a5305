//! The BVH's closest hit against the obvious oracle (every triangle's f64 system), and the
//! watertightness of shared edges and vertices, on seeded rays.

mod common;

use common::{Rng, generated, sample};
use glam::DVec3;
use trisect::geom::Ray;
use trisect::scene::bvh::{Rules, brute_force};
use trisect::scene::{Bvh, Scene};

/// Rays from a box around the scene towards random points inside it, plus rays in random
/// directions from inside: the two kinds of incoherent rays.
fn seeded_rays(scene: &Scene, seed: u64, n: usize) -> Vec<Ray> {
    let b = scene.bounds.expect("scene has triangles");
    let c = b.center();
    let half = (b.max - b.min) * 0.5005;
    let mut rng = Rng::new(seed);
    let mut rays = Vec::with_capacity(n);
    while rays.len() < n {
        let inside = c + half * rng.vec_signed();
        let (origin, target) = if rays.len() % 2 == 0 {
            let dir = rng.unit_vector();
            (c + dir * half.length() * 1.7, inside)
        } else {
            (inside, inside + rng.unit_vector() * half.length())
        };
        // A random length keeps t's units honest: d is never normalised.
        let len = 0.1 + 3.0 * rng.f64();
        if let Ok(r) = Ray::new(origin, (target - origin).normalize() * len) {
            rays.push(r);
        }
    }
    rays
}

fn assert_same(scene: &Scene, bvh: &Bvh, ray: &Ray, rules: Rules) {
    let fast = bvh.closest_hit(scene, ray, rules);
    let slow = brute_force(scene, ray, rules);
    assert_eq!(
        fast.map(|h| h.triangle),
        slow.map(|h| h.triangle),
        "scene {}: ray r = {:?} d = {:?} ({rules:?}): bvh {fast:?} vs brute force {slow:?}",
        scene.name,
        ray.origin,
        ray.dir
    );
    if let (Some(f), Some(s)) = (fast, slow) {
        assert_eq!(f.t, s.t, "scene {}: ray {ray:?}", scene.name);
    }
}

#[test]
fn bvh_equals_brute_force_on_generated_scenes() {
    let scenes = [
        generated("icosphere.glb", trisect::generate::GenKind::Icosphere { subdivisions: 4, radius: 1.0 }),
        generated("nested.gltf", trisect::generate::GenKind::Nested),
        generated("cube.glb", trisect::generate::GenKind::Cube),
        generated("soup.glb", trisect::generate::GenKind::Soup { count: 3000, size: 0.05, seed: 7 }),
        generated("terrain.glb", trisect::generate::GenKind::Terrain { cells: 30, extent: 10.0, seed: 3 }),
    ];
    for (k, scene) in scenes.iter().enumerate() {
        let bvh = Bvh::build(scene);
        let mut hits = 0;
        for ray in seeded_rays(scene, 100 + k as u64, 600) {
            assert_same(scene, &bvh, &ray, Rules::default());
            assert_same(scene, &bvh, &ray, Rules { assignment: true });
            hits += bvh.closest_hit(scene, &ray, Rules::default()).is_some() as usize;
        }
        assert!(hits > 100, "{}: only {hits} hits: the test rays are not testing much", scene.name);
    }
}

#[test]
fn bvh_equals_brute_force_on_sample_models() {
    for path in [
        "Suzanne/glTF/Suzanne.gltf",
        "NegativeScaleTest/glTF-Binary/NegativeScaleTest.glb",
        "Fox/glTF/Fox.gltf",
    ] {
        let Some(scene) = sample(path) else { return };
        let bvh = Bvh::build(&scene);
        for ray in seeded_rays(&scene, 5, 300) {
            assert_same(&scene, &bvh, &ray, Rules::default());
        }
    }
}

/// Rays from the centre of a closed mesh through each vertex and each edge midpoint — the
/// places where an f32 test would let a ray slip between triangles — must all hit.
#[test]
fn closed_meshes_are_watertight_at_vertices_and_edges() {
    for scene in [
        generated("icosphere.glb", trisect::generate::GenKind::Icosphere { subdivisions: 3, radius: 1.0 }),
        generated("cube.glb", trisect::generate::GenKind::Cube),
    ] {
        let bvh = Bvh::build(&scene);
        let centre = scene.bounds.unwrap().center();
        let mut rng = Rng::new(9);
        let mut targets: Vec<DVec3> = scene.vertices.clone();
        for t in &scene.triangles {
            for k in 0..3 {
                let (a, b) = (scene.vertices[t[k] as usize], scene.vertices[t[(k + 1) % 3] as usize]);
                targets.push((a + b) * 0.5);
            }
        }
        for (i, target) in targets.iter().enumerate() {
            // From the centre, and from a random interior point.
            let jitter = (rng.vec_signed() * 0.2).clamp_length_max(0.2);
            for origin in [centre, centre + jitter] {
                let ray = Ray::new(origin, *target - origin).unwrap();
                let hit = bvh.closest_hit(&scene, &ray, Rules::default());
                assert!(
                    hit.is_some(),
                    "{}: ray {i} from {origin:?} to {target:?} slipped through",
                    scene.name
                );
                assert_same(&scene, &bvh, &ray, Rules::default());
            }
        }
    }
}

#[test]
fn shared_edge_ties_go_to_the_lower_index() {
    let scene = generated("shared_edge.gltf", trisect::generate::GenKind::SharedEdge);
    let bvh = Bvh::build(&scene);
    // The edge 1–2 runs from (1,0,0) to (0,1,0); aim at its midpoint from above.
    let ray = Ray::new(DVec3::new(0.5, 0.5, 3.0), DVec3::new(0.0, 0.0, -2.0)).unwrap();
    let hit = bvh.closest_hit(&scene, &ray, Rules::default()).unwrap();
    assert_eq!(hit.triangle, 0);
    assert_eq!(hit.t, 1.5);
    // Both triangles' own systems say hit.
    for i in 0..2 {
        let s = trisect::geom::system::solve(&scene.triangle(i), &ray);
        assert!(s.hit(false), "triangle {i}: {s:?}");
    }
}

#[test]
fn tiny_and_huge_scenes_agree_with_brute_force() {
    let base =
        generated("icosphere.glb", trisect::generate::GenKind::Icosphere { subdivisions: 2, radius: 1.0 });
    for scale in [1e-20, 1e20] {
        let mut scene = base.clone();
        for v in &mut scene.vertices {
            *v = *v * scale + DVec3::splat(3.0 * scale);
        }
        scene.bounds = scene.bounds.map(|b| trisect::scene::Bounds {
            min: b.min * scale + DVec3::splat(3.0 * scale),
            max: b.max * scale + DVec3::splat(3.0 * scale),
        });
        let bvh = Bvh::build(&scene);
        let mut hits = 0;
        for ray in seeded_rays(&scene, 77, 300) {
            assert_same(&scene, &bvh, &ray, Rules::default());
            hits += bvh.closest_hit(&scene, &ray, Rules::default()).is_some() as usize;
        }
        assert!(hits > 100, "scale {scale}: {hits} hits");
    }
}
