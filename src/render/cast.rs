//! The expensive pass: one primary ray per pixel through the BVH, rows in parallel.
//!
//! Primary rays use the f32 display query [`World::first_hit_f32`] (no f64 verification):
//! about a third cheaper per ray than the exact [`World::closest_hit`], and it may differ from
//! it only within rounding of an edge, where either neighbour is a fair picture.
//!
//! Each pixel depends only on the view, the scene and its own coordinates, so the result is
//! the same whatever rayon's split. The grid is found analytically (ray/plane), anti-aliased
//! by the pixel's footprint on the plane (measured with the neighbouring pixels' rays, like a
//! GPU's `fwidth`) and faded out where its lines would be closer together than a pixel.

use glam::DVec3;
use rayon::prelude::*;

use super::color::Rgb;
use super::view::Lens;
use super::{AMBIENT, Framebuffer, Grid, NO_TRIANGLE, Shading, View};
use crate::scene::{Scene, TriangleMask, World};

/// Renders the scene: per pixel the triangle seen, its distance, its shade and the grid's
/// coverage in front of it, without the triangles in `hidden` (the hidden nodes: neither
/// drawn nor hiding what lies behind them). Any size (0×0 included), camera and scene is
/// fine; a size beyond [`super::MAX_PIXELS`] gives an empty 0×0 framebuffer.
pub fn render_scene(
    world: &World,
    view: &View,
    grid: Option<&Grid>,
    hidden: Option<&TriangleMask>,
) -> Framebuffer {
    render_scene_as(world, view, grid, hidden, Shading::Flat)
}

/// [`render_scene`] with surfaces shown as `shading` says (see [`Shading`]).
pub fn render_scene_as(
    world: &World,
    view: &View,
    grid: Option<&Grid>,
    hidden: Option<&TriangleMask>,
    shading: Shading,
) -> Framebuffer {
    let scene = world.scene();
    let mut fb = Framebuffer::empty(view.width, view.height);
    let w = fb.width;
    if w == 0 || fb.height == 0 {
        return fb;
    }
    let view = View { width: fb.width, height: fb.height, ..*view };
    let lens = Lens::of(&view);
    let grid = grid.and_then(GridPlane::new);
    let depth_range = depth_range(scene, &lens);
    fb.tri
        .par_chunks_mut(w)
        .zip(fb.depth.par_chunks_mut(w))
        .zip(fb.shade.par_chunks_mut(w))
        .zip(fb.grid.par_chunks_mut(w))
        .zip(fb.albedo.par_chunks_mut(w))
        .enumerate()
        .for_each(|(y, ((((tri, depth), shade), cover), albedo))| {
            // Per pixel of the row: the opacity of the see-through surface in front, if any.
            let mut blended: Vec<Option<f32>> = vec![None; w];
            for x in 0..w {
                let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                if !lens.in_frame(px, py) {
                    continue; // a letterbox bar: background
                }
                let (origin, dir) = lens.pixel_ray(px, py);
                let mut far = f64::INFINITY;
                // Past surfaces cut out by their material (alphaMode MASK), a few deep.
                let mut skip = 0.0;
                for _ in 0..MAX_CUTOUTS {
                    let Some((id, s)) = clipped_hit(world, &lens, origin + dir * skip, dir, hidden) else {
                        break;
                    };
                    let s = s + skip;
                    let Ok(id32) = u32::try_from(id) else { break };
                    if id32 == NO_TRIANGLE {
                        break;
                    }
                    let (sh, colour, blend) = if shading == Shading::Flat {
                        (lambert(scene, id, dir), None, None)
                    } else {
                        let next = lens.pixel_ray(px + 1.0, py);
                        let look = Pixel { scene, id, origin, dir, s, next, depth_range };
                        match look.shade(shading) {
                            None => {
                                skip = s + cut_step(s);
                                continue;
                            }
                            Some(v) => v,
                        }
                    };
                    if tri[x] == NO_TRIANGLE {
                        far = s;
                        tri[x] = id32;
                        depth[x] = s as f32;
                        (shade[x], albedo[x]) = (sh, colour);
                    } else if let (Some(front), Some(back)) = (albedo[x], colour) {
                        // Behind a see-through (BLEND) surface: what lies behind, shaded, shows
                        // through by the front's transparency (the front keeps the pixel).
                        let a = blended[x].take().unwrap_or(1.0);
                        let lit = |c: Rgb, s: u8| c.scale(s);
                        albedo[x] = Some(lit(front, shade[x]).mix(lit(back, sh), ((1.0 - a) * 255.0) as u8));
                        shade[x] = 255;
                        break;
                    }
                    match blend {
                        Some(a) if blended[x].is_none() && albedo[x].is_some() => {
                            blended[x] = Some(a);
                            skip = s + cut_step(s);
                        }
                        _ => break,
                    }
                }
                if let Some(g) = &grid {
                    cover[x] = g.coverage(&lens, px, py, origin, dir, far);
                }
            }
        });
    fb
}

/// How many cut-out surfaces a pixel looks through before it gives up (shows background).
const MAX_CUTOUTS: usize = 8;

/// How far past a cut-out surface at distance `s` the next search starts: a relative step
/// beyond f32 rounding of the display query.
fn cut_step(s: f64) -> f64 {
    s.abs() * 1e-5 + 1e-9
}

/// [`primary_hit`] between a glTF camera's clipping planes (along forward): the ray starts
/// at the near plane, and what lies beyond the far plane is not seen.
fn clipped_hit(
    world: &World,
    lens: &Lens,
    origin: DVec3,
    dir: DVec3,
    hidden: Option<&TriangleMask>,
) -> Option<(usize, f64)> {
    let Some((znear, zfar)) = lens.clip else { return primary_hit(world, origin, dir, hidden) };
    let cos = dir.dot(lens.basis.forward);
    if cos <= 0.0 {
        return None;
    }
    // Forward depth grows by `cos` per unit along the ray (from the eye plane for a
    // perspective camera, from the pixel's origin on it for an orthographic one).
    let start = znear / cos;
    let (id, s) = primary_hit(world, origin + dir * start, dir, hidden)?;
    let s = s + start;
    (s * cos <= zfar).then_some((id, s))
}

/// The first triangle not in `hidden` along `origin + s·dir` (`dir` a unit vector) and its
/// distance `s ≥ 0`.
fn primary_hit(
    world: &World,
    origin: DVec3,
    dir: DVec3,
    hidden: Option<&TriangleMask>,
) -> Option<(usize, f64)> {
    // `dir` is a unit vector, so the parameter is a distance.
    world.first_hit_f32(origin, dir, hidden).map(|(id, s)| (id, s.max(0.0)))
}

/// Two-sided Lambert shade of triangle `id` seen along the unit direction `dir`, over the
/// ambient floor; a degenerate triangle gets the floor.
fn lambert(scene: &Scene, id: usize, dir: DVec3) -> u8 {
    lambert_of(scene.triangle(id).normal().try_normalize(), dir)
}

/// The two-sided head-light Lambert shade of a surface with unit normal `n` (none: the
/// floor) seen along `dir`.
fn lambert_of(n: Option<DVec3>, dir: DVec3) -> u8 {
    let cos = n.map_or(0.0, |n| n.dot(dir).abs().min(1.0));
    let s = AMBIENT + (1.0 - AMBIENT) * cos;
    (s * 255.0).round().clamp(0.0, 255.0) as u8
}

/// The nearest and farthest distance of the scene's bounds from the camera (for
/// [`Shading::Depth`]).
fn depth_range(scene: &Scene, lens: &Lens) -> (f64, f64) {
    let Some(b) = scene.bounds else { return (0.0, 1.0) };
    let d = lens.distance(b.center());
    let r = 0.5 * b.diagonal();
    ((d - r).max(0.0), (d + r).max(1e-300))
}

/// One pixel's hit, for the shadings that need more than the face.
struct Pixel<'a> {
    scene: &'a Scene,
    id: usize,
    origin: DVec3,
    dir: DVec3,
    s: f64,
    /// The ray of the pixel to the right (its footprint on the surface).
    next: (DVec3, DVec3),
    depth_range: (f64, f64),
}

impl Pixel<'_> {
    /// The shade and the surface colour (sRGB) under `shading`; `None` where the material
    /// cuts the surface out (alphaMode MASK below its cutoff), in the material shading.
    fn shade(&self, shading: Shading) -> Option<(u8, Option<Rgb>, Option<f32>)> {
        let scene = self.scene;
        let t = scene.triangle(self.id);
        let face = t.normal().try_normalize();
        match shading {
            Shading::Flat => Some((lambert_of(face, self.dir), None, None)),
            Shading::TriangleId => Some((lambert_of(face, self.dir), Some(id_color(self.id)), None)),
            Shading::Depth => {
                let (near, far) = self.depth_range;
                let k = 1.0 - ((self.s - near) / (far - near)).clamp(0.0, 1.0);
                let g = (40.0 + 215.0 * k).round() as u8;
                Some((255, Some(Rgb(g, g, g)), None))
            }
            Shading::Material | Shading::Normals => {
                let p = self.origin + self.dir * self.s;
                let bary = barycentric(&t, p);
                let prim = scene.instance_index(self.id);
                let ap = &scene.appearance;
                let tri = scene.triangles[self.id];
                // The pixel's footprint on the triangle's plane, in texels (log2).
                let lod = face
                    .and_then(|n| {
                        let (o, d) = self.next;
                        let dn = d.dot(n);
                        let step = ((t.a - o).dot(n) / dn * d + o - p).length();
                        let density = ap.texel_density(prim, tri, 0.5 * t.normal().length())?;
                        (dn != 0.0 && step.is_finite()).then(|| (step * density).max(1e-9).log2() as f32)
                    })
                    .unwrap_or(0.0);
                let surface = ap.surface(prim, tri, bary, lod);
                let n = surface.normal.or(face);
                // A one-sided material's back face (its winding, mirrored instances flipped,
                // turned away from the eye) gets only the ambient floor.
                let mirrored = scene.primitives[prim].mirrored;
                let back = face.is_some_and(|f| (f.dot(self.dir) > 0.0) != mirrored);
                let shade = if surface.one_sided && back {
                    lambert_of(None, self.dir)
                } else {
                    lambert_of(n, self.dir)
                };
                if shading == Shading::Normals {
                    let n = n.unwrap_or(DVec3::ZERO);
                    let c = |v: f64| ((v * 0.5 + 0.5) * 255.0).round().clamp(0.0, 255.0) as u8;
                    return Some((shade, Some(Rgb(c(n.x), c(n.y), c(n.z))), None));
                }
                if surface.cut {
                    return None;
                }
                Some((shade, surface.base.map(to_rgb), surface.blend))
            }
        }
    }
}

/// A linear RGBA colour as the terminal's sRGB (alpha dropped).
fn to_rgb(c: [f32; 4]) -> Rgb {
    let e = |v: f32| crate::srgb::linear_to_srgb(v as f64);
    Rgb(e(c[0]), e(c[1]), e(c[2]))
}

/// Barycentric coordinates (α, β, γ) of `p`'s projection onto triangle `t`'s plane, for
/// (a, b, c); (1, 0, 0) for a degenerate triangle.
fn barycentric(t: &crate::geom::Triangle, p: DVec3) -> [f64; 3] {
    let (e1, e2, q) = (t.b - t.a, t.c - t.a, p - t.a);
    let (d11, d12, d22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let (q1, q2) = (q.dot(e1), q.dot(e2));
    let det = d11 * d22 - d12 * d12;
    if det.is_nan() || det.abs() == 0.0 {
        return [1.0, 0.0, 0.0];
    }
    let b = ((d22 * q1 - d12 * q2) / det).clamp(0.0, 1.0);
    let c = ((d11 * q2 - d12 * q1) / det).clamp(0.0, 1.0 - b);
    [1.0 - b - c, b, c]
}

/// A colour of its own for triangle `id`: hues spread by the golden ratio, bright enough to
/// read on either background.
fn id_color(id: usize) -> Rgb {
    let h = (id as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40; // 24 bits
    let hue = (h as f64 / (1u64 << 24) as f64) * 6.0;
    let (k, f) = (hue.floor() as u32 % 6, hue - hue.floor());
    let (hi, lo) = (230.0, 70.0);
    let up = lo + (hi - lo) * f;
    let down = hi - (hi - lo) * f;
    let (r, g, b) = match k {
        0 => (hi, up, lo),
        1 => (down, hi, lo),
        2 => (lo, hi, up),
        3 => (lo, down, hi),
        4 => (up, lo, hi),
        _ => (hi, lo, down),
    };
    Rgb(r as u8, g as u8, b as u8)
}

/// A validated grid: the plane axis, the two in-plane axes and the extent in cells.
struct GridPlane {
    axis: usize,
    across: [usize; 2],
    offset: f64,
    center: DVec3,
    spacing: f64,
    half: f64,
}

impl GridPlane {
    fn new(g: &Grid) -> Option<GridPlane> {
        let across = match g.axis {
            0 => [1, 2],
            1 => [0, 2],
            2 => [0, 1],
            _ => return None,
        };
        let ok = g.spacing.is_finite() && g.spacing > 0.0 && g.offset.is_finite() && g.center.is_finite();
        ok.then_some(GridPlane {
            axis: g.axis,
            across,
            offset: g.offset,
            center: g.center,
            spacing: g.spacing,
            half: g.half_count as f64,
        })
    }

    /// The in-plane coordinates (in cells, relative to the centre) where the ray meets the
    /// plane, and the distance along the unit ray; `None` when it does not ahead.
    fn hit(&self, origin: DVec3, dir: DVec3) -> Option<([f64; 2], f64)> {
        let dk = dir[self.axis];
        if dk == 0.0 {
            return None;
        }
        let t = (self.offset - origin[self.axis]) / dk;
        if !(t > 0.0 && t.is_finite()) {
            return None;
        }
        let q = origin + dir * t;
        let cell = |a: usize| (q[a] - self.center[a]) / self.spacing;
        Some(([cell(self.across[0]), cell(self.across[1])], t))
    }

    /// Coverage 0..=255 of the grid at the pixel centred at `(px, py)` whose ray is
    /// `(origin, dir)`, when the grid is nearer than `far`.
    fn coverage(&self, lens: &Lens, px: f64, py: f64, origin: DVec3, dir: DVec3, far: f64) -> u8 {
        let Some((q, t)) = self.hit(origin, dir) else { return 0 };
        if t >= far {
            return 0;
        }
        // The footprint of the pixel on the plane, in cells, from its neighbours' rays; at
        // the horizon a neighbour misses the plane and the grid is too dense to draw.
        let (ox, dx) = lens.pixel_ray(px + 1.0, py);
        let (oy, dy) = lens.pixel_ray(px, py + 1.0);
        let (Some((qx, _)), Some((qy, _))) = (self.hit(ox, dx), self.hit(oy, dy)) else { return 0 };
        let mut best: f64 = 0.0;
        for k in 0..2 {
            let other = 1 - k;
            // Lines of constant coordinate k, spanning the square along the other axis.
            let fw = (qx[k] - q[k]).abs() + (qy[k] - q[k]).abs();
            let nearest = q[k].round();
            if nearest.abs() > self.half || q[other].abs() > self.half || fw.is_nan() || fw <= 0.0 {
                continue;
            }
            let dist = (q[k] - nearest).abs();
            // About one pixel wide, and fading out where lines come closer than ~4 pixels,
            // so that the distant grid does not turn into moiré.
            let line = (1.0 - 2.0 * dist / fw).clamp(0.0, 1.0);
            let fade = (2.0 - 6.0 * fw).clamp(0.0, 1.0);
            best = best.max(line * fade);
        }
        (best * 0.8 * 255.0).round() as u8
    }
}
