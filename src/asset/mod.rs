//! Assets other tools write: a glTF 2.0 file's default scene as objects (every triangle
//! primitive of every node, placed by the node hierarchy), its KHR_lights_punctual lights
//! and its first camera; and objects written back out as a `.glb`.

mod glb;
mod gltf_checks;
mod gltf_in;

pub use glb::{glb_container, to_glb, GlbObject};
pub use gltf_in::{gltf_material, import, resolve, GltfFile, Imported, MAX_SHININESS};
