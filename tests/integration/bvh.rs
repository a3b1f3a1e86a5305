//! The BVH's closest hit against the obvious oracle (every triangle's f64 system), and the
//! watertightness of shared edges and vertices, on seeded rays.

use crate::support as common;

use common::{Rng, generated, sample};
use glam::DVec3;
use trisect::geom::Ray;
use trisect::geom::Rules;
use trisect::scene::bvh::brute_force;
use trisect::scene::{Scene, World};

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

fn assert_same(scene: &Scene, bvh: &World, ray: &Ray, rules: Rules) {
    let fast = bvh.closest_hit(ray, rules, None);
    let slow = brute_force(scene, ray, rules, None);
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
        let bvh = World::new(scene.clone());
        let mut hits = 0;
        for ray in seeded_rays(scene, 100 + k as u64, 600) {
            assert_same(scene, &bvh, &ray, Rules::default());
            assert_same(scene, &bvh, &ray, Rules { assignment: true });
            hits += bvh.closest_hit(&ray, Rules::default(), None).is_some() as usize;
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
        let bvh = World::new(scene.clone());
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
        let bvh = World::new(scene.clone());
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
                let hit = bvh.closest_hit(&ray, Rules::default(), None);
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
    let bvh = World::new(scene.clone());
    // The edge 1–2 runs from (1,0,0) to (0,1,0); aim at its midpoint from above.
    let ray = Ray::new(DVec3::new(0.5, 0.5, 3.0), DVec3::new(0.0, 0.0, -2.0)).unwrap();
    let hit = bvh.closest_hit(&ray, Rules::default(), None).unwrap();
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
        let bvh = World::new(scene.clone());
        let mut hits = 0;
        for ray in seeded_rays(&scene, 77, 300) {
            assert_same(&scene, &bvh, &ray, Rules::default());
            hits += bvh.closest_hit(&ray, Rules::default(), None).is_some() as usize;
        }
        assert!(hits > 100, "scale {scale}: {hits} hits");
    }
}

/// Directions with zero components, signed either way, forwards and (under assignment
/// rules) backwards: a walk that takes the octant from `d < 0` but inverts −0.0 to −∞ misses
/// everything (`--dir -0,0,-1`, and every axis-aligned ray's backward half-line under
/// assignment rules).
#[test]
fn signed_zero_directions_find_the_same_hits() {
    let scene = generated("cube.glb", trisect::generate::GenKind::Cube);
    let bvh = World::new(scene.clone());
    let mut rng = Rng::new(3);
    let mut hits = 0;
    for k in 0..400 {
        let axis = k % 3;
        let mut o = rng.vec_signed() * 0.45;
        o[axis] = if k % 2 == 0 { 3.0 } else { -3.0 };
        for sign in [1.0, -1.0] {
            for zero in [0.0, -0.0] {
                let mut d = DVec3::splat(zero);
                d[axis] = sign * (0.5 + rng.f64());
                let ray = Ray::new(o, d).unwrap();
                for rules in [Rules::default(), Rules { assignment: true }] {
                    assert_same(&scene, &bvh, &ray, rules);
                    hits += bvh.closest_hit(&ray, rules, None).is_some() as usize;
                }
                // A line through the cube always meets it under assignment rules.
                assert!(bvh.closest_hit(&ray, Rules { assignment: true }, None).is_some(), "{ray:?}");
            }
        }
    }
    assert!(hits > 2000, "{hits}");
    // The f32 display path takes the same care.
    let down = bvh.first_hit_f32(DVec3::new(0.1, 0.2, 3.0), DVec3::new(-0.0, -0.0, -1.0), None);
    assert!(down.is_some_and(|(_, s)| (s - 2.5).abs() < 1e-5), "{down:?}");
}

/// The f32 display path (`first_hit_f32`, the viewport's primary rays) sees the same first
/// surface as the f64 closest hit wherever the hit is not within rounding of an edge: in
/// particular the faces that lie on the scene's bounds, which a near limit of 1e-4 at the
/// bounds culled for rays entering against an axis (a cube seen from +z showed its bottom
/// face).
#[test]
fn the_display_path_sees_the_same_first_surface() {
    let scenes = [
        generated("cube.glb", trisect::generate::GenKind::Cube),
        generated("icosphere.glb", trisect::generate::GenKind::Icosphere { subdivisions: 3, radius: 1.0 }),
        generated("nested.gltf", trisect::generate::GenKind::Nested),
        generated("terrain.glb", trisect::generate::GenKind::Terrain { cells: 20, extent: 10.0, seed: 3 }),
    ];
    for (k, scene) in scenes.iter().enumerate() {
        let bvh = World::new(scene.clone());
        let mut compared = 0;
        let mut rays = seeded_rays(scene, 40 + k as u64, 1000);
        // Axis-aligned rays from outside, both ways along each axis, onto the bounds' faces.
        let b = scene.bounds.unwrap();
        let mut rng = Rng::new(k as u64);
        for axis in 0..3 {
            for sign in [1.0, -1.0] {
                for _ in 0..50 {
                    let mut o = b.center() + (b.max - b.min) * 0.45 * rng.vec_signed();
                    o[axis] = b.center()[axis] - sign * (b.max - b.min).max_element() * 2.0;
                    let mut d = DVec3::ZERO;
                    d[axis] = sign;
                    rays.push(Ray::new(o, d).unwrap());
                }
            }
        }
        for ray in &rays {
            let Some(h) = bvh.closest_hit(ray, Rules::default(), None) else { continue };
            let on_edge = [h.beta, h.gamma, 1.0 - h.beta - h.gamma].iter().any(|v| v.abs() < 1e-3);
            let t = scene.triangle(h.triangle);
            let edge = (t.b - t.a).length().min((t.c - t.a).length());
            if on_edge || h.t * ray.dir.length() < 1e-3 * edge {
                continue;
            }
            let shown = bvh.first_hit_f32(ray.origin, ray.dir, None);
            let ok = shown.is_some_and(|(_, s)| (s - h.t).abs() <= 1e-4 * (h.t.abs() + 1.0));
            assert!(ok, "{}: ray {ray:?}: closest hit {h:?}, display path {shown:?}", scene.name);
            compared += 1;
        }
        assert!(compared > 300, "{}: only {compared} rays compared", scene.name);
    }
}

/// Renumbering the vertices for locality (what every `World` does) changes no triangle and
/// no hit: each closest hit is the brute force's on the scene as loaded.
#[test]
fn localized_vertices_change_no_triangle_and_no_hit() {
    let scene = generated("nested.gltf", trisect::generate::GenKind::Nested);
    let world = World::new(scene.clone());
    let local = world.scene();
    assert_ne!(local.triangles, scene.triangles, "the renumbering should move something");
    for i in 0..scene.len() {
        assert_eq!(local.triangle(i), scene.triangle(i), "triangle {i}");
        assert_eq!(local.origin(i), scene.origin(i));
    }
    for ray in seeded_rays(&scene, 11, 500) {
        assert_eq!(
            world.closest_hit(&ray, Rules::default(), None),
            brute_force(&scene, &ray, Rules::default(), None)
        );
    }
}

/// Hidden nodes are skipped by a mask, not by rebuilding the BVH: the masked closest hit
/// equals brute force over the visible triangles, never lands on a hidden one, and the
/// display path skips the same triangles.
#[test]
fn bvh_equals_brute_force_with_hidden_nodes() {
    use trisect::scene::TriangleMask;
    use trisect::scene::bvh::brute_force;
    let mut scenes = vec![generated("nested.gltf", trisect::generate::GenKind::Nested)];
    scenes.extend(sample("NegativeScaleTest/glTF-Binary/NegativeScaleTest.glb"));
    for (k, scene) in scenes.iter().enumerate() {
        let bvh = World::new(scene.clone());
        let nodes: Vec<u32> = {
            let mut n: Vec<u32> = scene.primitives.iter().map(|p| p.node).collect();
            n.dedup();
            n
        };
        let mut rng = Rng::new(500 + k as u64);
        let mut changed = 0;
        for round in 0..6 {
            // Hide a seeded subset of the mesh nodes (round 0 hides none, the last all).
            let hidden: Vec<u32> =
                nodes.iter().copied().filter(|_| round == 5 || (round > 0 && rng.f64() < 0.4)).collect();
            let mask = TriangleMask::of_instances(scene, |p| hidden.contains(&p.node));
            for ray in seeded_rays(scene, 600 + round, 200) {
                for rules in [Rules::default(), Rules { assignment: true }] {
                    let fast = bvh.closest_hit(&ray, rules, Some(&mask));
                    let slow = brute_force(scene, &ray, rules, Some(&mask));
                    assert_eq!(
                        fast.map(|h| (h.triangle, h.t)),
                        slow.map(|h| (h.triangle, h.t)),
                        "{}: hidden nodes {hidden:?}, ray {ray:?} ({rules:?})",
                        scene.name
                    );
                    if let Some(h) = fast {
                        assert!(!mask.contains(h.triangle), "{}: hit a hidden triangle", scene.name);
                    }
                    let all = bvh.closest_hit(&ray, rules, None);
                    changed += (all.map(|h| h.triangle) != fast.map(|h| h.triangle)) as usize;
                }
                if let Some((id, _)) = bvh.first_hit_f32(ray.origin, ray.dir, Some(&mask)) {
                    assert!(!mask.contains(id), "{}: the display path shows a hidden triangle", scene.name);
                }
            }
            if round == 5 {
                assert_eq!(mask.count(), scene.len());
                let ray = seeded_rays(scene, 1, 1)[0];
                assert_eq!(bvh.closest_hit(&ray, Rules::default(), Some(&mask)), None);
            }
        }
        assert!(
            changed > 50,
            "{}: hiding changed only {changed} hits: the test is not testing much",
            scene.name
        );
    }
}

/// The AVX2 node test (where the CPU has it) visits what the portable one does: closest hits and display hits are bit-for-bit the same, on generated scenes and a
/// sample model, for rays from outside, from inside, along the axes and with signed zeros.
#[test]
fn wide_and_narrow_node_tests_give_identical_hits() {
    let mut scenes = vec![
        generated("icosphere.glb", trisect::generate::GenKind::Icosphere { subdivisions: 5, radius: 1.0 }),
        generated("nested.gltf", trisect::generate::GenKind::Nested),
        generated("cube.glb", trisect::generate::GenKind::Cube),
        generated("soup.glb", trisect::generate::GenKind::Soup { count: 5000, size: 0.05, seed: 9 }),
    ];
    scenes.extend(sample("Fox/glTF/Fox.gltf"));
    let wide_cpu = World::new(scenes[0].clone()).is_wide();
    if !wide_cpu {
        eprintln!("this CPU has no AVX2: only the portable node test runs here");
    }
    for (k, scene) in scenes.iter().enumerate() {
        let mut wide = World::new(scene.clone());
        let mut narrow = World::new(scene.clone());
        wide.set_wide(true);
        narrow.set_wide(false);
        assert!(!narrow.is_wide());
        assert_eq!(wide.is_wide(), wide_cpu);
        let mut rays = seeded_rays(scene, 900 + k as u64, 3000);
        let b = scene.bounds.unwrap();
        for axis in 0..3 {
            for sign in [1.0, -1.0, -0.0] {
                let mut d = DVec3::splat(0.0);
                d[axis] = if sign == -0.0 { -1.0 } else { sign };
                let mut o = b.center();
                o[axis] -= d[axis] * (b.max - b.min).max_element() * 3.0;
                rays.push(Ray::new(o, d).unwrap());
            }
        }
        let mut hits = 0;
        for ray in &rays {
            for rules in [Rules::default(), Rules { assignment: true }] {
                let w = wide.closest_hit(ray, rules, None);
                assert_eq!(w, narrow.closest_hit(ray, rules, None), "{}: ray {ray:?} {rules:?}", scene.name);
                hits += w.is_some() as usize;
            }
            let shown = wide.first_hit_f32(ray.origin, ray.dir, None);
            assert_eq!(
                shown,
                narrow.first_hit_f32(ray.origin, ray.dir, None),
                "{}: display ray {ray:?}",
                scene.name
            );
        }
        assert!(hits > rays.len() / 2, "{}: only {hits} hits in {} rays", scene.name, rays.len());
    }
}

/// `cast_many` walks its rays in interleaved groups on every core: every result is still
/// the brute-force one, in input order, under both rules, for one ray, less than a group,
/// and many groups on several threads (with a last group that is not full).
#[test]
fn batches_of_interleaved_walks_equal_brute_force() {
    let scene = generated("soup.glb", trisect::generate::GenKind::Soup { count: 2000, size: 0.08, seed: 21 });
    let bvh = World::new(scene.clone());
    for n in [1, 37, 5003] {
        let rays = seeded_rays(&scene, 4000 + n as u64, n);
        for rules in [Rules::default(), Rules { assignment: true }] {
            let many = bvh.cast_many(&rays, rules);
            assert_eq!(many.len(), rays.len());
            let mut hits = 0;
            for (k, (ray, got)) in rays.iter().zip(&many).enumerate() {
                assert_eq!(*got, bvh.closest_hit(ray, rules, None), "ray {k} of {n} ({rules:?})");
                // The brute force costs a pass over every triangle: every seventh ray.
                if k % 7 == 0 {
                    let slow = brute_force(&scene, ray, rules, None);
                    assert_eq!(got.map(|h| (h.triangle, h.t)), slow.map(|h| (h.triangle, h.t)), "ray {k}");
                }
                hits += got.is_some() as usize;
            }
            assert!(n < 100 || hits > n / 10, "only {hits} of {n} rays hit: the test is not testing much");
        }
    }
}

/// A scene made directly: `tris` as vertex triples, one primitive instance per `per` triangles
/// (so that masks can hide some of them), nodes numbered by instance.
fn direct_scene(name: &str, vertices: Vec<DVec3>, tris: Vec<[u32; 3]>, per: usize) -> Scene {
    use trisect::scene::{Bounds, PrimitiveInstance};
    let mut bounds: Option<Bounds> = None;
    for t in &tris {
        for &v in t {
            let p = vertices[v as usize];
            bounds = Some(bounds.map_or(Bounds::point(p), |b| b.union(&Bounds::point(p))));
        }
    }
    let primitives = (0..tris.len().div_ceil(per))
        .map(|k| PrimitiveInstance {
            node: k as u32,
            mesh: 0,
            primitive: 0,
            instance: None,
            first: (k * per) as u32,
            count: per.min(tris.len() - k * per) as u32,
            mirrored: false,
        })
        .collect();
    Scene {
        name: name.into(),
        vertices,
        triangles: tris,
        primitives,
        document: Default::default(),
        warnings: Vec::new(),
        bounds,
        pose: "static".into(),
        appearance: Default::default(),
    }
}

/// Degenerate triangles (two equal vertices: no ray can hit them) are left out of the BVH,
/// and exact duplicates are held once and found through the lowest: closest hits, hits
/// behind hidden nodes and every hit along the ray stay exactly the brute force's (#19).
#[test]
fn duplicates_and_degenerate_triangles_keep_every_answer() {
    use trisect::scene::TriangleMask;
    use trisect::scene::bvh::brute_force;
    let mut rng = Rng::new(1919);
    let mut vertices = Vec::new();
    let mut tris = Vec::new();
    let mut originals = Vec::new();
    for _ in 0..400 {
        let c = rng.vec_signed() * 2.0;
        let base = vertices.len() as u32;
        for _ in 0..3 {
            vertices.push(c + rng.vec_signed() * 0.4);
        }
        originals.push([base, base + 1, base + 2]);
    }
    tris.extend_from_slice(&originals);
    for k in 0..2000 {
        let t = originals[(rng.u64() % originals.len() as u64) as usize];
        match k % 5 {
            // The same indices, or the same positions under other indices: duplicates.
            0 => tris.push(t),
            1 => {
                let base = vertices.len() as u32;
                vertices.extend(t.map(|v| vertices[v as usize]));
                tris.push([base, base + 1, base + 2]);
            }
            // Two equal vertices (by index or by position): degenerate.
            2 => tris.push([t[0], t[0], t[1]]),
            3 => {
                vertices.push(vertices[t[2] as usize]);
                tris.push([t[0], t[2], vertices.len() as u32 - 1]);
            }
            // The same vertices in another order: a different triangle (other β, γ).
            _ => tris.push([t[1], t[2], t[0]]),
        }
    }
    let scene = direct_scene("duplicates", vertices, tris, 7);
    let bvh = World::new(scene.clone());
    let stats = bvh.bvh_stats();
    assert_eq!(stats.degenerate, 800, "{stats:?}");
    assert!(stats.duplicates >= 800, "{stats:?}");
    let mut rng = Rng::new(7);
    let mut hits_on_duplicates = 0;
    for round in 0..4 {
        let hidden: Vec<u32> =
            (0..scene.primitives.len() as u32).filter(|_| round > 0 && rng.f64() < 0.5).collect();
        let mask = TriangleMask::of_instances(&scene, |p| hidden.contains(&p.node));
        for ray in seeded_rays(&scene, 70 + round, 400) {
            for rules in [Rules::default(), Rules { assignment: true }] {
                let fast = bvh.closest_hit(&ray, rules, Some(&mask));
                let slow = brute_force(&scene, &ray, rules, Some(&mask));
                assert_eq!(
                    fast.map(|h| (h.triangle, h.t)),
                    slow.map(|h| (h.triangle, h.t)),
                    "{ray:?} {rules:?}"
                );
                hits_on_duplicates += fast.is_some_and(|h| h.triangle >= 400) as usize;
                // Every hit along the line: each triangle's own system, in order of t.
                let all: Vec<usize> =
                    bvh.all_hits(&ray, rules, Some(&mask)).iter().map(|h| h.triangle).collect();
                let mut expected: Vec<(f64, usize)> = (0..scene.len())
                    .filter(|&i| !mask.contains(i))
                    .filter_map(|i| {
                        let s = trisect::geom::system::solve_quiet(&scene.triangle(i), &ray);
                        let (x, c) = (s.x?, s.conditions?);
                        c.hit(rules.assignment).then_some((x[2], i))
                    })
                    .collect();
                expected.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                assert_eq!(all, expected.iter().map(|e| e.1).collect::<Vec<_>>(), "{ray:?} {rules:?}");
            }
            if let Some((id, _)) = bvh.first_hit_f32(ray.origin, ray.dir, Some(&mask)) {
                assert!(!mask.contains(id));
            }
        }
    }
    assert!(hits_on_duplicates > 20, "hidden originals must expose their duplicates: {hits_on_duplicates}");
}

/// A million identical triangles (a tiny file can say so) are held once: the build does
/// linear work and a ray meets one leaf, not a million (#19). Concentric ones, which no
/// deduplication removes, still build in linear work thanks to the clustering's guard.
#[test]
fn identical_and_nested_triangles_build_in_linear_work() {
    let n = 1 << 20;
    let vertices = vec![DVec3::new(-1.0, -1.0, 0.0), DVec3::new(1.0, -1.0, 0.0), DVec3::new(0.0, 1.0, 0.0)];
    let scene = direct_scene("identical", vertices, vec![[0, 1, 2]; n], 1 << 16);
    let bvh = World::new(scene.clone());
    assert_eq!(bvh.bvh_stats().duplicates, n - 1);
    let ray = Ray::new(DVec3::new(0.1, 0.0, 5.0), DVec3::new(0.0, 0.0, -1.0)).unwrap();
    assert_eq!(bvh.closest_hit(&ray, Rules::default(), None).map(|h| h.triangle), Some(0));
    assert_eq!(bvh.all_hits(&ray, Rules::default(), None).len(), n);

    let n = 200_000;
    let mut vertices = Vec::with_capacity(3 * n);
    for i in 0..n {
        let s = 1.0 + i as f64 * 1e-3;
        vertices.extend([DVec3::new(-s, -s, 0.0), DVec3::new(s, -s, 0.0), DVec3::new(0.0, s, 0.0)]);
    }
    let tris = (0..n as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    let scene = direct_scene("concentric", vertices, tris, 1 << 16);
    let bvh = World::new(scene.clone());
    let stats = bvh.bvh_stats().ploc;
    assert!(stats.work <= 16 * n + 64, "{stats:?}");
    // All overlap at this point; the lowest index wins the tie at t = 5.
    let ray = Ray::new(DVec3::new(0.0, 0.0, 5.0), DVec3::new(0.0, 0.0, -1.0)).unwrap();
    assert_eq!(bvh.closest_hit(&ray, Rules::default(), None).map(|h| h.triangle), Some(0));
}
