#![no_main]
//! Any bytes as a glTF asset (`.glb` when they start with its magic, else `.gltf` JSON with
//! its buffers in `data:` URIs): reading gives objects whose meshes are valid, or an error,
//! never a panic, a hang or unbounded memory (a node cycle, a count past its buffer).

use std::path::PathBuf;
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use shading_study::asset::{import, GltfFile};
use shading_study::scene::MeshSource;

fn folder() -> &'static PathBuf {
    static FOLDER: OnceLock<PathBuf> = OnceLock::new();
    FOLDER.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("shading-study-fuzz-gltf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a scratch folder");
        dir
    })
}

fuzz_target!(|data: &[u8]| {
    let name = if data.starts_with(b"glTF") { "asset.glb" } else { "asset.gltf" };
    let path = folder().join(name);
    std::fs::write(&path, data).expect("the scratch file is written");
    let Ok(imported) = import(&path) else { return };
    let file = GltfFile::open(&path).expect("an asset that imports opens again");
    for object in &imported.objects {
        if let MeshSource::Gltf { mesh, primitive, .. } = &object.mesh {
            if let Ok((mesh, _)) = file.primitive(*mesh, *primitive) {
                mesh.validate("fuzz.gltf").expect("an accepted primitive is a valid mesh");
            }
        }
    }
});
