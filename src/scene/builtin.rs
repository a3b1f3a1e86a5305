//! Scenes embedded in the binary, reachable by name (`@assignment`).
//!
//! The assignment scene (SPEC §4) is the same file as `scenes/assignment.gltf`: a blue
//! triangle a = (−2,−2,1), b = (2,−2,1), c = (0,2,1), looked at from (0,0,10), with the ray
//! r = (0,−3,2), d = (4,4,1).

use glam::DVec3;

/// The assignment scene, as shipped in `scenes/`.
pub const ASSIGNMENT_GLTF: &[u8] = include_bytes!("../../scenes/assignment.gltf");

/// Names of the built-in scenes.
pub const NAMES: &[&str] = &["@assignment"];

/// The bytes of a built-in scene by name.
pub fn lookup(name: &str) -> Option<&'static [u8]> {
    match name {
        "@assignment" => Some(ASSIGNMENT_GLTF),
        _ => None,
    }
}

/// Whether a scene named `name` is the built-in assignment scene (which starts with the
/// assignment's camera, ray, grid and animation).
pub fn is_assignment(name: &str) -> bool {
    name == "@assignment"
}

/// The assignment's starting ray origin r.
pub const ASSIGNMENT_ORIGIN: DVec3 = DVec3::new(0.0, -3.0, 2.0);
/// The assignment's starting ray direction d (not normalised).
pub const ASSIGNMENT_DIR: DVec3 = DVec3::new(4.0, 4.0, 1.0);
/// The assignment's camera position.
pub const ASSIGNMENT_EYE: DVec3 = DVec3::new(0.0, 0.0, 10.0);
/// The assignment's camera target.
pub const ASSIGNMENT_TARGET: DVec3 = DVec3::ZERO;
/// The assignment's vertical field of view, degrees.
pub const ASSIGNMENT_FOV_DEGREES: f64 = 60.0;
