//! trisect: aim a ray at a glTF scene and see the 3×3 linear system that decides the hit.
//!
//! Data flow:
//!
//! ```text
//! .gltf/.glb ──scene::load──▶ Scene (world triangles in f64, each with its origin)
//!                                  │
//!                     scene::Bvh::build (obvhs PLOC → 8-wide, f32, conservative)
//!                                  │
//! Ray (r, d) ──Bvh::closest_hit──▶ Hit (triangle id) ──geom::system::solve──▶ Solution
//!                                                      (A, b, steps, det, β, γ, t, verdict)
//! ```
//!
//! ```
//! use trisect::{geom::Ray, scene};
//! let s = scene::load("@assignment", &Default::default()).unwrap();
//! let ray = Ray::new([0.0, 0.0, 5.0].into(), [0.0, 0.0, -1.0].into()).unwrap();
//! let hit = scene::Bvh::build(&s).closest_hit(&s, &ray, Default::default()).unwrap();
//! assert_eq!((hit.beta, hit.gamma, hit.t), (0.25, 0.5, 4.0));
//! ```

pub mod app;
pub mod batch;
pub mod cli;
pub mod driver;
pub mod error;
pub mod fmt;
pub mod fsx;
pub mod generate;
pub mod geom;
pub mod headless;
pub mod input;
pub mod inspect;
pub mod progress;
pub mod render;
pub mod report;
pub mod safe;
pub mod scene;
pub mod term;
pub mod ui;
pub mod walkthrough;

pub use error::{Error, Result};
