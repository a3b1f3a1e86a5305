//! Renderer tests: projection round trips, the assignment scene, the grid, the depth-tested
//! overlay, determinism and degenerate inputs (the encoders' own tests are in `encode.rs`).

use glam::DVec3;

use super::*;
use crate::generate::{self, GenKind};
use crate::geom::camera::Projection;
use crate::geom::{Camera, Ray};
use crate::scene::{self, Bounds, PrimitiveInstance, Scene, World};

/// The crate's SplitMix64, with the draws these tests use.
struct Rng(crate::rng::SplitMix64);

impl Rng {
    fn f64(&mut self) -> f64 {
        self.0.next_f64()
    }

    fn signed(&mut self) -> DVec3 {
        DVec3::new(self.f64() * 2.0 - 1.0, self.f64() * 2.0 - 1.0, self.f64() * 2.0 - 1.0)
    }
}

fn assignment_view(width: usize, height: usize) -> View {
    View {
        camera: Camera::perspective(DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO, 60.0),
        width,
        height,
        pixel_aspect: 1.0,
    }
}

fn assignment() -> World {
    let s = scene::load("@assignment", &Default::default()).expect("built-in scene");
    World::new(s)
}

/// A scene straight from vertex and index arrays (one primitive, no file).
fn scene_from(vertices: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Scene {
    let mut bounds: Option<Bounds> = None;
    for &v in &vertices {
        bounds = Some(bounds.map_or(Bounds::point(v), |mut b| {
            b.include(v);
            b
        }));
    }
    let count = triangles.len() as u32;
    Scene {
        name: "test".into(),
        vertices,
        triangles,
        primitives: vec![PrimitiveInstance {
            node: 0,
            mesh: 0,
            primitive: 0,
            instance: None,
            first: 0,
            count,
            mirrored: false,
        }],
        document: Default::default(),
        warnings: Vec::new(),
        bounds,
        pose: "static pose".into(),
        appearance: Default::default(),
    }
}

fn icosphere(subdivisions: u32) -> Scene {
    let g = generate::generate(&GenKind::Icosphere { subdivisions, radius: 1.0 }).expect("icosphere");
    let m = &g.meshes[0];
    let vertices = m.positions.iter().map(|p| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)).collect();
    let triangles = m.indices.chunks(3).map(|t| [t[0], t[1], t[2]]).collect();
    scene_from(vertices, triangles)
}

fn mark_at(ov: &Overlay, x: usize, y: usize) -> Mark {
    ov.marks[y * ov.width + x]
}

fn count(ov: &Overlay, f: impl Fn(Mark) -> bool) -> usize {
    ov.marks.iter().filter(|m| f(**m)).count()
}

#[test]
fn project_and_pixel_ray_are_inverse() {
    let mut rng = Rng(crate::rng::SplitMix64::new(7));
    let cameras = [
        Camera::perspective(DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO, 60.0),
        Camera::perspective(DVec3::new(3.0, -2.0, 1.5), DVec3::new(0.5, 0.2, -0.3), 35.0),
        Camera { up: DVec3::Z, ..Camera::perspective(DVec3::new(0.0, -8.0, 0.0), DVec3::ZERO, 90.0) },
        Camera {
            projection: Projection::Orthographic { ymag: 2.5 },
            ..Camera::perspective(DVec3::new(1.0, 4.0, 6.0), DVec3::ZERO, 60.0)
        },
    ];
    for (ci, cam) in cameras.iter().enumerate() {
        for (w, h, pa) in [(80, 48, 1.0), (37, 19, 2.0)] {
            let view = View { camera: *cam, width: w, height: h, pixel_aspect: pa };
            let f = cam.basis().forward;
            for _ in 0..300 {
                // World → pixel → ray: the point lies on the ray at its ray distance.
                let p = cam.target + rng.signed() * 4.0;
                if (p - cam.eye).dot(f) < 0.5 {
                    continue;
                }
                let Some((x, y, depth)) = view.project(p) else { panic!("camera {ci}: {p} not projected") };
                let (o, d) = view.pixel_ray(x, y);
                let s = view.ray_distance(p);
                let miss = (o + d * s - p).length();
                assert!(
                    miss < 1e-9 * (1.0 + s),
                    "camera {ci} {w}x{h}: {p} → ({x}, {y}) → ray misses by {miss}"
                );
                assert!((depth - (p - cam.eye).dot(f)).abs() < 1e-9, "camera {ci}: depth {depth}");
                // Pixel → ray → point → pixel.
                let (px, py) = (rng.f64() * w as f64, rng.f64() * h as f64);
                let (o, d) = view.pixel_ray(px, py);
                let q = o + d * (0.5 + rng.f64() * 20.0);
                let (qx, qy, _) = view.project(q).expect("a point on a pixel ray projects");
                assert!(
                    (qx - px).abs() < 1e-7 && (qy - py).abs() < 1e-7,
                    "camera {ci}: ({px}, {py}) → ({qx}, {qy})"
                );
            }
        }
    }
}

#[test]
fn pixel_ray_agrees_with_the_camera() {
    let view = assignment_view(40, 20);
    let (o, d) = view.pixel_ray(31.5, 4.5);
    let (u, v) = (2.0 * 31.5 / 40.0 - 1.0, 1.0 - 2.0 * 4.5 / 20.0);
    let (co, cd) = view.camera.ray_through(u, v, view.aspect());
    assert!((o - co).length() < 1e-12 && (d - cd).length() < 1e-12, "{o} {d} vs {co} {cd}");
    // Behind a perspective camera nothing projects.
    assert_eq!(view.project(DVec3::new(0.0, 0.0, 11.0)), None);
}

#[test]
fn assignment_scene_centre_hits_corner_misses() {
    let w = assignment();
    let view = assignment_view(40, 20);
    let fb = render_scene(&w, &view, None, None);
    assert_eq!((fb.width, fb.height, fb.tri.len()), (40, 20, 800));
    let centre = 10 * 40 + 20;
    assert_eq!(fb.tri[centre], 0, "centre pixel should see triangle 0");
    assert_eq!(fb.tri[0], NO_TRIANGLE, "corner pixel should see nothing");
    assert_eq!(fb.depth[0], f32::INFINITY);
    let d = fb.depth[centre] as f64;
    assert!((d - 9.0).abs() < 0.01, "centre depth {d}, expected ≈ 9");
    // Seen head-on the triangle is fully lit.
    assert!(fb.shade[centre] >= 250, "shade {}", fb.shade[centre]);
}

#[test]
fn faces_on_the_bounding_box_are_seen_from_the_front() {
    // A closed unit cube seen face-on: its front face lies on the scene's bounds, where a
    // traversal that starts at the box's entry could cull it and show the back face.
    let g = generate::generate(&GenKind::Cube).expect("cube");
    let m = &g.meshes[0];
    let vertices = m.positions.iter().map(|p| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)).collect();
    let s = scene_from(vertices, m.indices.chunks(3).map(|t| [t[0], t[1], t[2]]).collect());
    let w = World::new(s);
    let s = w.scene();
    let view = View {
        camera: Camera::perspective(DVec3::new(0.0, 0.0, 3.0), DVec3::ZERO, 40.0),
        width: 30,
        height: 30,
        pixel_aspect: 1.0,
    };
    let fb = render_scene(&w, &view, None, None);
    let centre = 15 * 30 + 15;
    let front = s.triangle(fb.tri[centre] as usize);
    assert!(front.a.z == 0.5 && front.b.z == 0.5 && front.c.z == 0.5, "centre sees {front:?}");
    let d = fb.depth[centre] as f64;
    assert!((d - 2.5).abs() < 0.01, "centre depth {d}, expected ≈ 2.5 (front face)");
}

#[test]
fn grid_lines_cover_only_lines_in_front_of_the_surface() {
    let w = assignment();
    let view = assignment_view(160, 80);
    let fb = render_scene(&w, &view, Some(&Grid::assignment()), None);
    let at = |p: DVec3| {
        let (x, y, _) = view.project(p).expect("in view");
        fb.grid[y as usize * fb.width + x as usize]
    };
    assert!(at(DVec3::new(5.0, 0.3, 0.0)) > 128, "on the line x = 5");
    assert_eq!(at(DVec3::new(5.5, 3.5, 0.0)), 0, "inside a grid cell");
    assert_eq!(at(DVec3::new(11.0, 0.5, 0.0)), 0, "past the last line");
    // The triangle (z = 1) is in front of the grid (z = 0) at the centre.
    assert_eq!(fb.grid[40 * fb.width + 80], 0);
    assert!(fb.grid.iter().filter(|&&g| g > 0).count() > 100);
}

#[test]
fn overlay_ray_partly_hidden_with_arrow_and_hit_point() {
    let w = assignment();
    let view = assignment_view(160, 80);
    let fb = render_scene(&w, &view, None, None);
    // From beside and behind the triangle up to its centre (0,0,1), from behind: the part
    // whose image overlaps the triangle is hidden by it.
    let ray = Ray::new(DVec3::new(4.0, 0.0, -2.0), DVec3::new(-4.0, 0.0, 3.0)).expect("ray");
    let hit = w.closest_hit(&ray, Default::default(), None).expect("the ray hits the triangle");
    assert_eq!(hit.triangle, 0);
    let p = ray.at(hit.t);
    assert!((p - DVec3::new(0.0, 0.0, 1.0)).length() < 1e-12, "{p}");
    let input = OverlayInput {
        ray: Some(ray),
        ray_length: 10.0,
        hit_point: Some(p),
        plane_point: None,
        focus: None,
        emphasis: None,
        sign_lines: None,
        gizmo: false,
    };
    let ov = draw_overlay(&fb, &view, &input);
    let visible = count(&ov, |m| m == Mark::RayVisible);
    let hidden = count(&ov, |m| m == Mark::RayHidden);
    assert!(visible >= 3 && hidden >= 3, "visible {visible}, hidden {hidden}");
    let arrows: Vec<Mark> = ov.marks.iter().copied().filter(|m| matches!(m, Mark::Arrow(_))).collect();
    assert_eq!(arrows, vec![Mark::Arrow(ArrowDir::Left)]);
    let (hx, hy, _) = view.project(p).expect("hit in view");
    assert_eq!(mark_at(&ov, hx as usize, hy as usize), Mark::HitPoint);
    assert_eq!(count(&ov, |m| m == Mark::HitPoint), 1);
    let (ox, oy, _) = view.project(ray.origin).expect("origin in view");
    assert_eq!(mark_at(&ov, ox as usize, oy as usize), Mark::Origin);
    // Every hidden pixel lies over the triangle, every visible one (but the end) off it.
    for (i, m) in ov.marks.iter().enumerate() {
        if *m == Mark::RayHidden {
            assert_eq!(fb.tri[i], 0, "hidden ray pixel {i} not over the triangle");
        }
    }

    // Missing: drawn to ray_length, the arrowhead at the far end.
    let miss = Ray::new(DVec3::new(0.0, -3.0, 2.0), DVec3::new(4.0, 4.0, 1.0)).expect("ray");
    let input = OverlayInput { ray: Some(miss), hit_point: None, ray_length: 1.5, ..input };
    let ov = draw_overlay(&fb, &view, &input);
    let (ex, ey, _) = view.project(miss.at(1.5)).expect("end in view");
    assert_eq!(mark_at(&ov, ex as usize, ey as usize), Mark::Arrow(ArrowDir::UpRight));
    assert_eq!(count(&ov, |m| m == Mark::HitPoint), 0);
}

/// A miss marks where the ray's line meets the plane; with t < 0 that point is behind r and
/// joined to it by a dashed line (issue 16: "but it crosses it").
#[test]
fn a_miss_marks_its_plane_point_and_a_line_behind_r() {
    let w = assignment();
    let view = assignment_view(160, 80);
    let fb = render_scene(&w, &view, None, None);
    let tri = w.scene().triangle(0);
    // In front: r above the plane, d down, the plane point (1.5, 1.5, 1) outside edge bc.
    let ahead = Ray::new(DVec3::new(1.5, 1.5, 3.0), DVec3::new(0.0, 0.0, -1.0)).expect("ray");
    let p = ahead.at(2.0);
    let input = OverlayInput {
        ray: Some(ahead),
        ray_length: 4.0,
        hit_point: None,
        plane_point: Some((p, 2.0)),
        focus: Some(tri),
        emphasis: None,
        sign_lines: None,
        gizmo: false,
    };
    let ov = draw_overlay(&fb, &view, &input);
    let (px, py, _) = view.project(p).expect("plane point in view");
    assert_eq!(mark_at(&ov, px as usize, py as usize), Mark::PlanePoint);
    assert_eq!(count(&ov, |m| m == Mark::PlanePoint), 1);
    assert_eq!(count(&ov, |m| m == Mark::Behind), 0, "t ≥ 0: nothing behind r");
    // A hit has no plane point mark: the hit point is that point.
    let ov = draw_overlay(&fb, &view, &OverlayInput { hit_point: Some(p), ..input });
    assert_eq!(count(&ov, |m| m == Mark::PlanePoint), 0);

    // Behind: r = (0, 0, 3) with d = (0.5, 0.2, 1) meets z = 1 at t = −2, at (−1, −0.4, 1),
    // inside the triangle: the dashed line runs from r back to there, every pixel of it
    // between the two, about half of them drawn.
    let away = Ray::new(DVec3::new(0.0, 0.0, 3.0), DVec3::new(0.5, 0.2, 1.0)).expect("ray");
    let q = away.at(-2.0);
    assert!((q - DVec3::new(-1.0, -0.4, 1.0)).length() < 1e-12);
    let input = OverlayInput { ray: Some(away), plane_point: Some((q, -2.0)), ..input };
    let ov = draw_overlay(&fb, &view, &input);
    let (ox, oy, _) = view.project(away.origin).expect("r in view");
    let (qx, qy, _) = view.project(q).expect("plane point in view");
    let behind: Vec<(usize, usize)> = ov
        .marks
        .iter()
        .enumerate()
        .filter(|(_, m)| **m == Mark::Behind)
        .map(|(i, _)| (i % ov.width, i / ov.width))
        .collect();
    let span = (qx - ox).abs().max((qy - oy).abs());
    assert!(
        behind.len() as f64 >= 0.35 * span && (behind.len() as f64) <= 0.65 * span + 2.0,
        "dashed: {} of {span}",
        behind.len()
    );
    for (x, y) in behind {
        let (x, y) = (x as f64 + 0.5, y as f64 + 0.5);
        let inside = |v: f64, a: f64, b: f64| v >= a.min(b) - 1.0 && v <= a.max(b) + 1.0;
        assert!(inside(x, ox, qx) && inside(y, oy, qy), "({x}, {y}) is between r and the plane point");
    }
    assert_eq!(mark_at(&ov, qx as usize, qy as usize), Mark::PlanePoint);
    // The sign lines: the three edges' lines drawn on past the vertices, every mark of them
    // on one of the three lines through the projected vertices.
    let ov = draw_overlay(&fb, &view, &OverlayInput { sign_lines: Some(6.0), ..input });
    let proj = |p: DVec3| view.project(p).map(|(x, y, _)| (x, y)).expect("in view");
    let (a, b, c) = (proj(tri.a), proj(tri.b), proj(tri.c));
    let dist = |p: (f64, f64), q: (f64, f64), x: (f64, f64)| {
        let (dx, dy) = (q.0 - p.0, q.1 - p.1);
        ((x.0 - p.0) * dy - (x.1 - p.1) * dx).abs() / dx.hypot(dy)
    };
    let lines: Vec<(f64, f64)> = ov
        .marks
        .iter()
        .enumerate()
        .filter(|(_, m)| **m == Mark::SignLine)
        .map(|(i, _)| ((i % ov.width) as f64 + 0.5, (i / ov.width) as f64 + 0.5))
        .collect();
    assert!(lines.len() > 40, "{} sign-line pixels", lines.len());
    for x in &lines {
        let near =
            [(a, b), (b, c), (c, a)].iter().map(|(p, q)| dist(*p, *q, *x)).fold(f64::INFINITY, f64::min);
        assert!(near < 1.5, "{x:?} is on none of the edge lines ({near})");
    }
    let beyond = lines.iter().filter(|x| x.1 > a.1.max(b.1) + 2.0 || x.1 < c.1 - 2.0).count();
    assert!(beyond > 10, "the lines go on past the triangle: {beyond}");
    assert_eq!(count(&draw_overlay(&fb, &view, &input), |m| m == Mark::SignLine), 0, "off by default");
    // The seven regions: each pixel's region is what the solver says of the pixel ray's point
    // on the plane (β and γ of its system), inside is not shaded, and all six outer regions
    // show; none without the sign lines.
    let lens = super::view::Lens::of(&view);
    let mut seen = [0usize; 7];
    let mut checked = 0;
    for (i, r) in ov.regions.iter().enumerate() {
        seen[*r as usize] += 1;
        if i % 7 != 0 {
            continue; // a sample is enough for the oracle
        }
        let (x, y) = ((i % ov.width) as f64 + 0.5, (i / ov.width) as f64 + 0.5);
        let (o, d) = lens.pixel_ray(x, y);
        let s = crate::geom::system::solve(&tri, &crate::geom::Ray::new(o, d).unwrap());
        let Some([beta, gamma, t]) = s.x else { continue };
        let on_edge = [beta, gamma, 1.0 - beta - gamma].iter().any(|v| v.abs() < 1e-9);
        if on_edge || t <= 0.0 || (t as f32) > fb.depth[i] * 1.01 {
            continue;
        }
        let want = super::sign_region(beta, gamma);
        let within = (o + d * t - (tri.a + tri.b + tri.c) / 3.0).length() <= 6.0 + 4.4;
        if within {
            assert_eq!(*r, want, "pixel ({x}, {y}): β {beta}, γ {gamma}");
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked} pixels checked against the solver");
    assert!(seen[1..].iter().all(|n| *n > 0), "every outer region shows: {seen:?}");
    assert!(draw_overlay(&fb, &view, &input).regions.is_empty(), "no regions without the sign lines");
    // The verdict page's emphasis of it: the same segment, solid and thick.
    let ov = draw_overlay(&fb, &view, &OverlayInput { emphasis: Some(Emphasis::Behind), ..input });
    assert!(count(&ov, |m| m == Mark::Emphasis) as f64 >= 1.5 * span);
}

#[test]
fn focus_edges_emphasis_and_gizmo() {
    let w = assignment();
    let s = w.scene();
    let view = assignment_view(120, 60);
    let fb = render_scene(&w, &view, None, None);
    let tri = s.triangle(0);
    let input = OverlayInput {
        ray: None,
        ray_length: 0.0,
        hit_point: None,
        plane_point: None,
        focus: Some(tri),
        emphasis: None,
        sign_lines: None,
        gizmo: false,
    };
    let ov = draw_overlay(&fb, &view, &input);
    for mid in [(tri.a + tri.b) / 2.0, (tri.b + tri.c) / 2.0, (tri.c + tri.a) / 2.0] {
        let (x, y, _) = view.project(mid).expect("in view");
        let near = (-1i64..=1).any(|dy| {
            (-1i64..=1)
                .any(|dx| mark_at(&ov, (x as i64 + dx) as usize, (y as i64 + dy) as usize) == Mark::FocusEdge)
        });
        assert!(near, "no focus edge near the midpoint {mid}");
    }
    let edges = count(&ov, |m| m == Mark::FocusEdge);

    let ov =
        draw_overlay(&fb, &view, &OverlayInput { emphasis: Some(Emphasis::EdgeAB), gizmo: true, ..input });
    let emph = count(&ov, |m| m == Mark::Emphasis);
    let (ax, _, _) = view.project(tri.a).expect("a");
    let (bx, _, _) = view.project(tri.b).expect("b");
    assert!(emph as f64 >= 1.8 * (bx - ax), "thick emphasis: {emph} pixels for {} columns", bx - ax);
    assert!(count(&ov, |m| m == Mark::FocusEdge) < edges, "the emphasis covers edge ab");
    // The gizmo: X to the right of its centre, Y above it, in the bottom-left corner.
    for (i, m) in ov.marks.iter().enumerate() {
        if matches!(m, Mark::AxisX | Mark::AxisY | Mark::AxisZ) {
            let (x, y) = (i % ov.width, i / ov.width);
            assert!(x < ov.width / 4 && y > ov.height / 2, "axis mark at ({x}, {y})");
        }
    }
    let xs: Vec<usize> =
        ov.marks.iter().enumerate().filter(|(_, m)| **m == Mark::AxisX).map(|(i, _)| i % ov.width).collect();
    let ys: Vec<usize> =
        ov.marks.iter().enumerate().filter(|(_, m)| **m == Mark::AxisY).map(|(i, _)| i / ov.width).collect();
    assert!(xs.len() >= 5 && ys.len() >= 5, "x {xs:?} y {ys:?}");
    assert!(xs.iter().max() > xs.iter().min().map(|m| m + 4).as_ref());
    assert!(count(&ov, |m| m == Mark::AxisZ) >= 1, "Z points at the viewer: a dot");
}

#[test]
fn rendering_is_deterministic_across_runs_and_threads() {
    let s = icosphere(4);
    let w = World::new(s);
    let s = w.scene();
    let cam = Camera::perspective(DVec3::new(1.2, 1.5, 2.5), DVec3::ZERO, 50.0);
    let view = View { camera: cam, width: 97, height: 61, pixel_aspect: 1.0 };
    let grid = Grid { axis: 1, offset: -1.0, center: DVec3::ZERO, spacing: 0.25, half_count: 12 };
    let ray = Ray::new(DVec3::new(2.0, 0.3, 0.4), DVec3::new(-1.0, 0.05, -0.1)).expect("ray");
    let hit = w.closest_hit(&ray, Default::default(), None);
    let input = OverlayInput {
        ray: Some(ray),
        ray_length: reach_past(s.bounds, &ray),
        hit_point: hit.map(|h| ray.at(h.t)),
        plane_point: None,
        focus: hit.map(|h| s.triangle(h.triangle)),
        emphasis: Some(Emphasis::Ray),
        sign_lines: None,
        gizmo: true,
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        pool.install(|| {
            let fb = render_scene(&w, &view, Some(&grid), None);
            let ov = draw_overlay(&fb, &view, &input);
            let cells: Vec<CellGrid> = [CellMode::HalfBlock, CellMode::Braille, CellMode::Ascii]
                .into_iter()
                .map(|mode| {
                    let pal = Palette {
                        hit: hit.map(|h| h.triangle as u32),
                        focus: None,
                        color: ColorMode::Ansi256,
                        mode,
                        colors: Default::default(),
                    };
                    encode(&fb, &ov, &pal)
                })
                .collect();
            (fb, ov, cells)
        })
    };
    let (fb1, ov1, cells1) = run(1);
    let (fb2, ov2, cells2) = run(3);
    let (fb3, _, _) = run(3);
    // Bit for bit, depths included.
    let bits = |fb: &Framebuffer| fb.depth.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&fb1), bits(&fb2));
    assert_eq!(fb1, fb2);
    assert_eq!(fb2, fb3);
    assert_eq!(ov1, ov2);
    assert_eq!(cells1, cells2);
    assert!(fb1.tri.iter().filter(|&&t| t != NO_TRIANGLE).count() > 500, "the sphere is in view");
    assert!(hit.is_some(), "the ray hits the sphere");
}

#[test]
fn degenerate_inputs_do_not_panic() {
    let world = assignment();
    let s = world.scene();
    let empty = scene_from(Vec::new(), Vec::new());
    let empty = World::new(empty);
    let tri = s.triangle(0);
    let cameras = [
        Camera::perspective(DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO, 60.0),
        Camera::perspective(DVec3::ONE, DVec3::ONE, 60.0),
        Camera::perspective(DVec3::new(0.0, 5.0, 0.0), DVec3::ZERO, 179.9),
        Camera::perspective(DVec3::new(0.0, 0.0, 1.0), DVec3::new(0.0, 0.0, 0.5), 0.0),
        Camera {
            projection: Projection::Orthographic { ymag: 0.0 },
            ..Camera::perspective(DVec3::new(0.0, 0.0, 3.0), DVec3::ZERO, 60.0)
        },
    ];
    let rays = [
        Ray::new(DVec3::new(0.0, 0.0, 12.0), DVec3::new(0.0, 0.0, 1.0)),
        Ray::new(DVec3::new(0.0, 0.0, 10.0), DVec3::new(0.0, 0.0, -1.0)),
        Ray::new(DVec3::new(0.0, 0.0, 20.0), DVec3::new(0.3, 0.1, -1.0)),
        Ray::new(DVec3::new(-1e6, 3.0, 9.99), DVec3::new(1.0, 0.0, 0.0)),
        Ray::new(DVec3::new(0.0, 0.0, 5.0), DVec3::new(1e-300, 0.0, 0.0)),
    ];
    let sizes = [(0, 0), (0, 7), (5, 0), (1, 1), (2, 3), (17, 9)];
    for cam in cameras {
        for (w, h) in sizes {
            for world in [&world, &empty] {
                let scene = world.scene();
                let view = View { camera: cam, width: w, height: h, pixel_aspect: 2.0 };
                let fb = render_scene(world, &view, Some(&Grid::assignment()), None);
                assert_eq!(fb.tri.len(), w * h);
                for ray in rays.iter().flatten() {
                    let input = OverlayInput {
                        ray: Some(*ray),
                        ray_length: reach_past(scene.bounds, ray),
                        hit_point: Some(ray.at(1.0)),
                        plane_point: None,
                        focus: Some(tri),
                        emphasis: Some(Emphasis::Ray),
                        sign_lines: None,
                        gizmo: true,
                    };
                    let ov = draw_overlay(&fb, &view, &input);
                    assert_eq!(ov.marks.len(), w * h);
                    for mode in [CellMode::HalfBlock, CellMode::Braille, CellMode::Ascii] {
                        for color in
                            [ColorMode::TrueColor, ColorMode::Ansi256, ColorMode::Ansi16, ColorMode::Mono]
                        {
                            let cells = encode(
                                &fb,
                                &ov,
                                &Palette {
                                    hit: Some(0),
                                    focus: Some(0),
                                    color,
                                    mode,
                                    colors: Default::default(),
                                },
                            );
                            assert_eq!(cells.cells.len(), cells.cols * cells.rows);
                        }
                    }
                }
            }
        }
    }
    // A size too large to allocate renders nothing; a mismatched overlay is ignored.
    let huge = View { camera: cameras[0], width: usize::MAX, height: 3, pixel_aspect: 1.0 };
    assert_eq!(render_scene(&world, &huge, None, None).tri.len(), 0);
    let fb = render_scene(&world, &assignment_view(4, 4), None, None);
    let stale = Overlay { width: 9, height: 9, marks: vec![Mark::HitPoint; 81], regions: Vec::new() };
    let pal = Palette {
        hit: None,
        focus: None,
        color: ColorMode::Mono,
        mode: CellMode::Ascii,
        colors: Default::default(),
    };
    assert!(encode(&fb, &stale, &pal).cells.iter().all(|c| c.ch != 'X'));
}

#[test]
fn reach_past_goes_beyond_the_scene() {
    let b = Bounds { min: DVec3::splat(-1.0), max: DVec3::splat(1.0) };
    let ray = Ray::new(DVec3::new(5.0, 0.0, 0.0), DVec3::new(-2.0, 0.0, 0.0)).expect("ray");
    let t = reach_past(Some(b), &ray);
    assert!(ray.at(t).x < -1.0, "end {}", ray.at(t));
    assert_eq!(reach_past(None, &ray), 0.5);
}

/// Hidden triangles are neither drawn nor hide what lies behind them.
#[test]
fn hidden_triangles_are_not_drawn() {
    // Two squares facing the camera: the front one (triangles 0, 1) at z = 1 covers the
    // back one (2, 3) at z = 0.
    let square = |z: f64| {
        [
            DVec3::new(-1.0, -1.0, z),
            DVec3::new(1.0, -1.0, z),
            DVec3::new(1.0, 1.0, z),
            DVec3::new(-1.0, 1.0, z),
        ]
    };
    let vertices: Vec<DVec3> = square(1.0).into_iter().chain(square(0.0)).collect();
    let s = scene_from(vertices, vec![[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]]);
    let w = World::new(s);
    let view = View {
        camera: Camera::perspective(DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, 30.0),
        width: 20,
        height: 20,
        pixel_aspect: 1.0,
    };
    let seen = |fb: &Framebuffer| {
        let mut ids: Vec<u32> = fb.tri.iter().copied().filter(|t| *t != NO_TRIANGLE).collect();
        ids.sort_unstable();
        ids.dedup();
        ids
    };
    let all = render_scene(&w, &view, None, None);
    assert_eq!(seen(&all), vec![0, 1]);
    let mut front = scene::TriangleMask::new(4);
    front.insert_range(0..2);
    let behind = render_scene(&w, &view, None, Some(&front));
    assert_eq!(seen(&behind), vec![2, 3], "hiding the front square shows the back one");
    let centre = 10 * 20 + 10;
    assert!(behind.depth[centre] > all.depth[centre], "the back square is farther");
    assert_eq!(render_scene(&w, &view, None, None), all, "no mask is the plain render");
}
