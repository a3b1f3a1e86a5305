//! trisect: aim a ray at a glTF scene and see the 3×3 linear system that decides the hit.
//!
//! Data flow:
//!
//! ```text
//! .gltf/.glb ──scene::open──▶ World { Scene (world triangles in f64, each with its origin),
//!                                      BVH (PLOC → eight-wide, f32, conservative) }
//!                                  │
//! Ray (r, d) ──World::closest_hit──▶ Hit (triangle id) ──geom::system::solve──▶ Solution
//!                                                       (A, b, steps, det, β, γ, t, verdict)
//! ```
//!
//! The viewer: terminal event (or script token) → `input::Key` → `app::keymap` →
//! `app::Action` → `app::update` → `ui::draw`; the loop is `driver::run`, the same for the
//! terminal (`term`) and for scripts (`headless`).
//!
//! ```
//! use trisect::{geom::{Ray, Rules}, scene};
//! let (world, _) = scene::open("@assignment", &Default::default(), &scene::Progress::new()).unwrap();
//! let ray = Ray::new([0.0, 0.0, 5.0].into(), [0.0, 0.0, -1.0].into()).unwrap();
//! let hit = world.closest_hit(&ray, Rules::default(), None).unwrap();
//! assert_eq!((hit.beta, hit.gamma, hit.t), (0.25, 0.5, 4.0));
//! ```

pub mod app;
pub mod batch;
pub mod cli;
pub mod commands;
pub mod config;
pub mod driver;
pub mod error;
pub mod fmt;
pub mod fsx;
pub mod generate;
pub mod geom;
pub mod headless;
pub mod input;
pub mod recording;
pub mod render;
pub mod report;
pub mod rng;
pub mod safe;
pub mod scene;
pub mod srgb;
pub mod term;
pub mod ui;
pub mod walkthrough;
pub mod wire;

pub use error::{Error, Result};
