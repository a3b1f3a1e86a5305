//! The GLB container: any bytes split into chunks without panicking, every range inside the
//! file, and the whole load from there (JSON, buffers, triangles) never panics.
#![no_main]

use libfuzzer_sys::fuzz_target;
use trisect::scene::source::{Asset, Origin};
use trisect::scene::{self, LoadOptions};

fn origin() -> Origin {
    Origin { name: "fuzz.glb".into(), dir: None }
}

fuzz_target!(|data: &[u8]| {
    if let Ok(asset) = Asset::from_bytes(origin(), data.to_vec()) {
        assert!(asset.json.end <= data.len() && asset.json.start <= asset.json.end);
        if let Some(bin) = &asset.bin {
            assert!(bin.end <= data.len() && bin.start <= bin.end);
        }
        let _ = (asset.json_bytes(), asset.bin_bytes());
    }
    if let Ok(s) = scene::load_bytes(origin(), data.to_vec(), &LoadOptions::default()) {
        for t in &s.triangles {
            for &v in t {
                assert!(s.vertices[v as usize].is_finite());
            }
        }
    }
});
