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

/// A one-triangle scene with the vertices a person typed (`:tri a b c`): the assignment
/// scene's structure (node "triangle", a mesh renamed "typed_triangle") with these vertices,
/// kept in f64 as typed — so a typed 0.1 stays the 0.1 the walkthrough reads as 1/10, not the
/// f32 0.100000001490116… a glTF file would store. Degenerate triangles are allowed (they
/// are a case worth seeing); non-finite ones and numbers beyond ±1e100 are refused.
pub fn typed_triangle(v: [DVec3; 3]) -> Result<super::Scene, String> {
    for (p, name) in v.iter().zip(["a", "b", "c"]) {
        if !p.is_finite() || p.abs().max_element() > crate::geom::RAY_LIMIT {
            return Err(format!("vertex {name} must be finite and within ±1e100"));
        }
    }
    let mut scene =
        super::load::load("@assignment", &super::LoadOptions::default()).map_err(|e| e.to_string())?;
    if scene.triangles.len() != 1 || scene.vertices.len() != 3 {
        return Err("the built-in scene is not one triangle".into());
    }
    let [ia, ib, ic] = scene.triangles[0];
    for (i, p) in [ia, ib, ic].into_iter().zip(v) {
        scene.vertices[i as usize] = p;
    }
    let mut bounds = super::Bounds::point(v[0]);
    bounds.include(v[1]);
    bounds.include(v[2]);
    scene.bounds = Some(bounds);
    if let Some(mesh) = scene.document.meshes.get_mut(0) {
        mesh.name = Some("typed_triangle".into());
    }
    Ok(scene)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_typed_triangle_keeps_its_f64_vertices_in_order() {
        let v = [DVec3::new(0.1, 0.0, 0.0), DVec3::new(1.0, 0.25, 0.0), DVec3::new(0.0, 1.0, -0.3)];
        let s = typed_triangle(v).unwrap();
        assert_eq!(s.len(), 1);
        let t = s.triangle(0);
        assert_eq!((t.a, t.b, t.c), (v[0], v[1], v[2]));
        assert_eq!(
            s.bounds.map(|b| (b.min, b.max)),
            Some((DVec3::new(0.0, 0.0, -0.3), DVec3::new(1.0, 1.0, 0.0)))
        );
        assert_eq!(s.document.meshes[0].name.as_deref(), Some("typed_triangle"));
        assert!(typed_triangle([DVec3::ZERO, DVec3::X, DVec3::new(f64::NAN, 0.0, 0.0)]).is_err());
    }
}
