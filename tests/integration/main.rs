//! The integration tests, in one crate (one build, one link): a module per area. Shared
//! helpers are in `tests/support` (the seeded generator, `assert_close!`, generated and sample
//! scenes, the hostile files, the glTF oracle). `tests/README.md` says where a new test goes.

#[macro_use]
#[path = "../support/mod.rs"]
mod support;

mod app;
mod appearance;
mod architecture;
mod bvh;
mod cli;
mod corpus;
mod fuzz_regressions;
mod handout;
mod hostile;
mod invalid;
mod nav;
mod numeric;
mod practice;
mod pty;
mod schema;
mod screen;
mod script_cli;
mod snapshots;
mod system;
mod walkthrough;
mod watertight;
mod wire;
