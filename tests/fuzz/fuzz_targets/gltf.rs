//! glTF JSON → world triangles: any text either fails with a one-line message or loads a
//! scene that keeps `Scene`'s promises (finite vertices, indices in range, runs that cover
//! the triangles, bounds exactly when there are triangles).
#![no_main]

use libfuzzer_sys::fuzz_target;
use trisect::scene::source::Origin;
use trisect::scene::{self, LoadOptions};

fuzz_target!(|data: &[u8]| {
    let origin = Origin { name: "fuzz.gltf".into(), dir: None };
    match scene::load_bytes(origin, data.to_vec(), &LoadOptions::default()) {
        Ok(s) => {
            for t in &s.triangles {
                for &v in t {
                    assert!(s.vertices[v as usize].is_finite());
                }
            }
            let mut next = 0;
            for p in &s.primitives {
                assert_eq!(p.first, next);
                next += p.count;
            }
            assert_eq!(next as usize, s.len());
            assert_eq!(s.bounds.is_some(), !s.is_empty());
            assert!(s.warnings.iter().all(|w| !w.contains('\n')));
            let _ = trisect::commands::inspect::to_json(&s);
        }
        Err(e) => {
            let msg = e.to_string();
            assert!(!msg.contains('\n'), "{msg:?}");
            assert!(msg.starts_with("fuzz.gltf: "), "{msg}");
        }
    }
});
