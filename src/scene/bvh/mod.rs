//! The acceleration structure: closest hit as `Option<Hit>` with our triangle ids.
//!
//! [`ploc`] builds a binary tree, which [`wide`] collapses into eight-wide nodes and
//! [`walk`] walks; the triangles are stored in the tree's slot order, four to a block
//! ([`leaf`]), which nothing outside this module sees. The BVH works in f32 in a normalised
//! frame (the scene's bounds mapped to about [−1, 1]³ by a power-of-two scale, so any scene
//! from 1e−20 to 1e20 metres fits f32 well). Its tests are conservative — padded boxes and a triangle filter
//! that only rejects what its own rounding-error bound proves to be a miss — and every
//! candidate is decided by the f64 system, so the result is exactly the brute-force one:
//!
//! * the hit is the smallest t (t ≥ 0 within rounding, or smallest |t| under assignment
//!   rules) among triangles whose f64 system says hit;
//! * triangles whose t is within a relative 1e−12 of that minimum tie, and the lowest
//!   triangle index wins.

mod batch;
mod build;
pub mod leaf;
pub mod oracle;
pub mod ploc;
mod query;
pub mod walk;
pub mod wide;

pub use build::BuildQuality;
pub use oracle::brute_force;

use std::time::Duration;

use glam::DVec3;
use rayon::prelude::*;

use super::{Bounds, Scene};
pub use crate::geom::Rules;

/// A closest hit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Global triangle index.
    pub triangle: usize,
    /// Ray parameter, in units of d (not a distance unless |d| = 1).
    pub t: f64,
    /// Barycentric β (weight of b), re-solved in f64.
    pub beta: f64,
    /// Barycentric γ (weight of c), re-solved in f64.
    pub gamma: f64,
}

/// Box padding and triangle-filter slack in the normalised frame (scene ≈ [−1, 1]³).
const PAD: f32 = 1.0 / 32768.0;
/// Absolute error bound of a projected coordinate in the triangle filter (normalised frame,
/// coordinates ≤ 2.5 in magnitude): 64 f32 roundoffs, far above the handful that occur.
const FILTER_E: f32 = 64.0 * (f32::EPSILON / 2.0) * 2.5;
/// Relative tie tolerance on t.
const TIE: f64 = 1e-12;

/// Maps world space to the BVH's normalised frame: `p' = (p − center) · inv_scale`.
#[derive(Debug, Clone, Copy)]
struct Frame {
    center: DVec3,
    scale: f64,
}

impl Frame {
    fn of(bounds: Option<Bounds>) -> Frame {
        let Some(b) = bounds else { return Frame { center: DVec3::ZERO, scale: 1.0 } };
        let half = ((b.max - b.min) * 0.5).max_element();
        // A power of two at or above the half-extent: exact to apply, keeps coordinates ≤ 1.
        let scale = if half > 0.0 && half.is_finite() { 2f64.powi(half.log2().ceil() as i32) } else { 1.0 };
        Frame { center: b.center(), scale }
    }

    fn point(&self, p: DVec3) -> DVec3 {
        (p - self.center) / self.scale
    }
}

/// The acceleration structure over a scene's triangles.
pub struct Bvh {
    nodes: Vec<wide::Node>,
    /// The leaves' triangles in f32, four to a block, and their ids.
    blocks: Vec<leaf::Block>,
    /// Per slot (block `b`'s lane `l` is slot `4b + l`) the triangle's vertex indices, so
    /// that a candidate's f64 vertices are fetched without going through the scene's
    /// triangle table (zeros in unused lanes).
    verts: Vec<[u32; 3]>,
    frame: Frame,
    /// Padded bounds in the normalised frame.
    lo: DVec3,
    hi: DVec3,
    /// Node tests take eight lanes of AVX2 (found at run time) rather than a portable loop.
    wide: bool,
    /// Triangles found through an identical lower-numbered one.
    dups: Duplicates,
    stats: BuildStats,
}

/// Build timings and work, for benchmarks, tests of the bound and the progress line.
#[derive(Debug, Clone, Copy, Default)]
pub struct BuildStats {
    /// Time of the tree itself (the triangles it holds found, the binary tree, our collapse to
    /// eight-wide).
    pub core: Duration,
    /// The binary tree's work ([`ploc`]; zero for obvhs' presets).
    pub ploc: ploc::PlocStats,
    /// Degenerate triangles (two equal vertices) left out: no ray can hit them.
    pub degenerate: usize,
    /// Triangles left out as exact duplicates of a lower-numbered one, found through it.
    pub duplicates: usize,
}

fn to_f32(p: DVec3) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

impl Bvh {
    /// What the last build did: its work, and the triangles it left out.
    pub fn stats(&self) -> BuildStats {
        self.stats
    }

    /// Chooses the portable node test (`false`) or the AVX2 one (`true`, the default where
    /// the CPU has AVX2; ignored where it has not). Both visit the same nodes and give the
    /// same hits; the choice exists for benchmarks and the test that checks it.
    pub fn set_wide(&mut self, on: bool) {
        self.wide = on && walk::available();
    }

    /// Whether closest-hit queries use the eight-wide node test.
    pub fn is_wide(&self) -> bool {
        self.wide
    }

    /// Bytes held (approximate), for the memory figures.
    pub fn heap_bytes(&self) -> usize {
        std::mem::size_of_val(&self.nodes[..])
            + std::mem::size_of_val(&self.blocks[..])
            + std::mem::size_of_val(&self.verts[..])
    }
}

/// Triangles that share their three vertices (exactly, in order) with a lower-numbered one:
/// they have the same system for every ray, so the BVH holds only the lowest of each group
/// (its representative) and the others are found through it.
#[derive(Debug, Default)]
pub struct Duplicates {
    /// Representatives with at least one duplicate, ascending.
    reps: Vec<u32>,
    /// `members[start[k]..start[k + 1]]` are the duplicates of `reps[k]`, ascending.
    start: Vec<u32>,
    members: Vec<u32>,
}

impl Duplicates {
    fn from_pairs(mut pairs: Vec<(u32, u32)>) -> Duplicates {
        pairs.par_sort_unstable();
        let mut d = Duplicates::default();
        for (rep, member) in pairs {
            if d.reps.last() != Some(&rep) {
                d.reps.push(rep);
                d.start.push(d.members.len() as u32);
            }
            d.members.push(member);
        }
        d.start.push(d.members.len() as u32);
        d
    }

    /// The duplicates of representative `rep` (empty for most triangles).
    pub fn of(&self, rep: u32) -> &[u32] {
        match self.reps.binary_search(&rep) {
            Ok(k) => &self.members[self.start[k] as usize..self.start[k + 1] as usize],
            Err(_) => &[],
        }
    }
}

fn triangle_at(scene: &Scene, v: [u32; 3]) -> crate::geom::Triangle {
    let p = |i: u32| scene.vertices[i as usize];
    crate::geom::Triangle::new(p(v[0]), p(v[1]), p(v[2]))
}

/// Gives the memory freed by the build (PLOC's buffers, the AABBs) back to the system, so
/// that the resident size after opening is what the scene and BVH hold.
fn release_free_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only returns free heap pages to the kernel.
    unsafe {
        libc::malloc_trim(0);
    }
}

/// The resident and peak memory of the process, from /proc (Linux), in bytes.
pub fn memory_usage() -> Option<(u64, u64)> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let field = |name: &str| -> Option<u64> {
        let line = status.lines().find(|l| l.starts_with(name))?;
        Some(line.split_whitespace().nth(1)?.parse::<u64>().ok()? * 1024)
    };
    Some((field("VmRSS:")?, field("VmHWM:")?))
}
