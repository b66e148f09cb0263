#![no_main]
//! Any bytes as a scene file: parsing and validation return a value or an error, never
//! panic.

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(scene) = shading_study::Scene::from_json(text, std::path::Path::new("fuzz.json")) {
            // A valid scene's matrices are finite.
            let _ = scene.model_view_matrix();
            let _ = scene.projection_matrix();
        }
    }
});
