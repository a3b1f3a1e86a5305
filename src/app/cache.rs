//! The viewport as it is drawn: the scene's render (kept while the camera, the size, the
//! grid and the hidden nodes stay the same), the overlay on it (ray, hit point, focus edges,
//! gizmo) and the cells they encode to.

use super::App;
use crate::render::{self, CellGrid, Framebuffer, Grid, OverlayInput, Palette};

/// The cached render and what it was made for.
#[derive(Debug, Default)]
pub struct Cache {
    /// The scene render and the view it was made for.
    pub framebuffer: Option<(render::View, Framebuffer)>,
    /// The grid it was made with.
    pub grid: Option<Grid>,
    /// The hidden-triangle mask generation it was made with.
    pub mask: u64,
    /// The shading it was made with.
    pub shading: render::Shading,
    /// The viewport as cells (scene + overlay), ready to draw.
    pub cells: CellGrid,
}

/// Re-renders the scene if the view changed, then redraws the overlay and encodes the cells.
pub(super) fn refresh(app: &mut App) {
    let areas = app.areas();
    let (px, py) = app.view.cells.pixels_per_cell();
    let view = render::View {
        camera: app.view_camera(),
        width: areas.viewport.width as usize * px,
        height: areas.viewport.height as usize * py,
        pixel_aspect: app.view.cells.pixel_aspect(),
    };
    let grid = app.view.grid.filter(|_| app.view.show_grid);
    let cache = &mut app.cache;
    let stale = match &cache.framebuffer {
        Some((v, _)) => {
            *v != view
                || cache.grid != grid
                || cache.mask != app.nav.mask_generation
                || cache.shading != app.view.shading
        }
        None => true,
    };
    if stale {
        let shading = app.view.shading;
        let fb = render::render_scene_as(&app.world, &view, grid.as_ref(), app.nav.mask.as_ref(), shading);
        cache.framebuffer = Some((view, fb));
        cache.shading = shading;
        cache.grid = grid;
        cache.mask = app.nav.mask_generation;
    }
    let Some((view, fb)) = &cache.framebuffer else { return };
    let q = &app.query;
    let scene = app.world.scene();
    let input = OverlayInput {
        ray: Some(q.ray),
        ray_length: render::reach_past(scene.bounds, &q.ray),
        hit_point: q.closest.map(|h| q.ray.at(h.t)),
        plane_point: q.solution.as_ref().and_then(|s| s.x).map(|x| (q.ray.at(x[2]), x[2])),
        focus: q.focus.map(|f| scene.triangle(f)),
        emphasis: app.walk.as_ref().and_then(|w| w.emphasis()),
        // Across the scene: its diagonal, or ten times the triangle's longest edge.
        sign_lines: app.view.sign_lines.then(|| {
            let edge = q.focus.map(|f| {
                let t = scene.triangle(f);
                (t.b - t.a).length().max((t.c - t.b).length()).max((t.a - t.c).length())
            });
            let diag = scene.bounds.map(|b| b.diagonal()).unwrap_or(0.0);
            diag.max(10.0 * edge.unwrap_or(1.0))
        }),
        gizmo: true,
    };
    let overlay = render::draw_overlay(fb, view, &input);
    let palette = Palette {
        hit: q.closest.map(|h| h.triangle as u32),
        focus: q.focus.map(|f| f as u32),
        color: app.view.color,
        mode: app.view.cells,
        colors: app.view.colors,
    };
    cache.cells = render::encode(fb, &overlay, &palette);
}
