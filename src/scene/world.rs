//! A scene and its BVH, built together and kept together (as parry's `TriMesh` owns its
//! BVH): a BVH can only be asked about the scene it was built over, and every way of opening
//! a scene — the command line, the viewer at start and on a scene switch, scripts — is
//! [`open`], so each gets the same BVH (vertices renumbered for locality).

use std::time::{Duration, Instant};

use glam::DVec3;

use super::bvh::{self, BuildQuality, BuildStats, Bvh};
use super::progress::{Cancelled, Progress};
use super::{Hit, LoadOptions, Scene, TriangleMask};
use crate::error::{Error, Result};
use crate::geom::{Ray, Rules};

/// A scene with its BVH.
pub struct World {
    scene: Scene,
    bvh: Bvh,
}

/// How long opening took.
#[derive(Debug, Clone, Copy, Default)]
pub struct Timings {
    /// Reading and flattening the file.
    pub load: Duration,
    /// Building the BVH.
    pub build: Duration,
}

/// Opens a scene by name (a path or a built-in such as `@assignment`) and builds its BVH,
/// reporting to `progress` and stopping when it is cancelled (`Error::Cancelled`).
pub fn open(name: &str, opts: &LoadOptions, progress: &Progress) -> Result<(World, Timings)> {
    let t0 = Instant::now();
    let scene = super::load::load_with(name, opts, progress)?;
    let load = t0.elapsed();
    let t1 = Instant::now();
    let world = World::build(scene, BuildQuality::default(), progress).map_err(|_| Error::Cancelled)?;
    Ok((world, Timings { load, build: t1.elapsed() }))
}

impl World {
    /// The BVH built over `scene` (its vertices renumbered for locality; triangles, origins
    /// and positions unchanged).
    pub fn new(scene: Scene) -> World {
        World::with_quality(scene, BuildQuality::default())
    }

    /// [`World::new`] with one of obvhs' presets for the binary tree (for benchmarks).
    pub fn with_quality(scene: Scene, quality: BuildQuality) -> World {
        World::build(scene, quality, &Progress::new()).expect("a build nobody can cancel")
    }

    /// Builds, reporting to `progress`; `Err` when it is cancelled.
    pub fn build(mut scene: Scene, quality: BuildQuality, progress: &Progress) -> Result<World, Cancelled> {
        progress.phase(&format!(
            "building the BVH over {}",
            crate::fmt::count(scene.len(), "triangle", "triangles")
        ));
        let bvh = Bvh::build_localized(&mut scene, quality, progress)?;
        Ok(World { scene, bvh })
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The scene, taking it back (the BVH is dropped).
    pub fn into_scene(self) -> Scene {
        self.scene
    }

    /// Renames the scene (what messages and JSON call it; the geometry is unchanged).
    pub fn rename(&mut self, name: String) {
        self.scene.name = name;
    }

    /// What the build did: its work, and the triangles it left out.
    pub fn bvh_stats(&self) -> BuildStats {
        self.bvh.stats()
    }

    /// Bytes the BVH holds (approximate).
    pub fn bvh_bytes(&self) -> usize {
        self.bvh.heap_bytes()
    }

    /// Chooses the portable node test (`false`) or the AVX2 one (`true`, the default where
    /// the CPU has it): the same nodes and the same hits, for benchmarks and their test.
    pub fn set_wide(&mut self, on: bool) {
        self.bvh.set_wide(on);
    }

    /// Whether the AVX2 node test is in use.
    pub fn is_wide(&self) -> bool {
        self.bvh.is_wide()
    }

    /// The closest hit of `ray` under `rules` among the triangles not in `hidden`: exactly
    /// [`World::brute_force`]'s answer.
    pub fn closest_hit(&self, ray: &Ray, rules: Rules, hidden: Option<&TriangleMask>) -> Option<Hit> {
        self.bvh.closest_hit(&self.scene, ray, rules, hidden)
    }

    /// Every triangle not in `hidden` that the ray crosses, by t then index.
    pub fn all_hits(&self, ray: &Ray, rules: Rules, hidden: Option<&TriangleMask>) -> Vec<Hit> {
        self.bvh.all_hits(&self.scene, ray, rules, hidden)
    }

    /// The first surface along `origin + s·dir` for display (f32, not verified): the
    /// triangle and `s` in units of `dir`.
    pub fn first_hit_f32(
        &self,
        origin: DVec3,
        dir: DVec3,
        hidden: Option<&TriangleMask>,
    ) -> Option<(usize, f64)> {
        self.bvh.first_hit_f32(origin, dir, hidden)
    }

    /// The closest hits of many rays, on every core, in input order.
    pub fn cast_many(&self, rays: &[Ray], rules: Rules) -> Vec<Option<Hit>> {
        self.bvh.cast_many(&self.scene, rays, rules)
    }

    /// The oracle: every triangle's f64 system (for tests).
    pub fn brute_force(&self, ray: &Ray, rules: Rules, hidden: Option<&TriangleMask>) -> Option<Hit> {
        bvh::brute_force(&self.scene, ray, rules, hidden)
    }
}
