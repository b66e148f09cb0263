#![no_main]
//! Any bytes as an OBJ file: parsing gives a valid mesh or an error, never a panic, and a
//! mesh it accepts passes validation and subdivides.

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(mesh) = shading_study::mesh::parse_obj(text, "fuzz.obj") {
            mesh.validate("fuzz.obj").expect("an accepted mesh is valid");
            let _ = mesh.degenerate_triangle_count();
            shading_study::mesh::subdivide(&mesh, 1).validate("fuzz.obj").expect("subdividing keeps a mesh valid");
        }
    }
});
