//! Writing objects as a binary glTF 2.0 file: one node per object (its placement as a
//! matrix), one mesh with one indexed triangle primitive each (positions with their
//! bounds, normals, u32 indices), one metallic–roughness material each.

use glam::DMat4;
use serde_json::{json, Value};

use crate::mesh::Mesh;
use crate::scene::Material;

use super::gltf_in::MAX_SHININESS;

/// An object to write: its name, its mesh in its own space, its placement and material.
pub struct GlbObject<'a> {
    /// The node's and mesh's name.
    pub name: &'a str,
    /// Triangles in the object's space.
    pub mesh: &'a Mesh,
    /// Object to world.
    pub matrix: DMat4,
    /// Its material, written as metallic–roughness by the inverse of the import rule.
    pub material: &'a Material,
}

/// The import rule (`gltf_material`) inverted: metallic from ks, roughness from the
/// shininess; kd is what 1 − metallic gives back, and the exact values ride along in
/// `extras`.
fn material_json(name: &str, material: &Material) -> Value {
    let metallic = ((material.ks - 0.04) / 0.96).clamp(0.0, 1.0);
    let shininess = material.shininess.clamp(1.0, MAX_SHININESS);
    let alpha = (2.0 / (4.0 * shininess + 2.0)).sqrt();
    let [r, g, b] = material.color.0;
    json!({
        "name": name,
        "pbrMetallicRoughness": {
            "baseColorFactor": [r, g, b, 1.0],
            "metallicFactor": metallic,
            "roughnessFactor": alpha.sqrt(),
        },
        "extras": { "kd": material.kd, "ks": material.ks, "shininess": material.shininess },
    })
}

/// The objects as the bytes of a `.glb`, `generator` naming what wrote it.
pub fn to_glb(objects: &[GlbObject], generator: &str) -> Vec<u8> {
    let mut bin: Vec<u8> = Vec::new();
    let (mut views, mut accessors, mut meshes, mut nodes, mut materials) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (k, object) in objects.iter().enumerate() {
        let mut view = |bytes: &[u8], target: u32| {
            views.push(json!({ "buffer": 0, "byteOffset": bin.len(), "byteLength": bytes.len(), "target": target }));
            bin.extend_from_slice(bytes);
            views.len() - 1
        };
        let mesh = object.mesh;
        let floats = |v: &[[f32; 3]]| v.iter().flatten().flat_map(|f| f.to_le_bytes()).collect::<Vec<u8>>();
        let positions = view(&floats(&mesh.positions), 34962);
        let normals = view(&floats(&mesh.normals), 34962);
        let indices = view(&mesh.indices.iter().flat_map(|i| i.to_le_bytes()).collect::<Vec<u8>>(), 34963);
        let bound = |pick: fn(f32, f32) -> f32, start: f32| {
            (0..3).map(|c| mesh.positions.iter().map(|p| p[c]).fold(start, pick)).collect::<Vec<f32>>()
        };
        let base = accessors.len();
        accessors.push(json!({
            "bufferView": positions, "componentType": 5126, "count": mesh.positions.len(), "type": "VEC3",
            "min": bound(f32::min, f32::MAX), "max": bound(f32::max, f32::MIN),
        }));
        accessors
            .push(json!({ "bufferView": normals, "componentType": 5126, "count": mesh.normals.len(), "type": "VEC3" }));
        accessors.push(
            json!({ "bufferView": indices, "componentType": 5125, "count": mesh.indices.len(), "type": "SCALAR" }),
        );
        meshes.push(json!({
            "name": object.name,
            "primitives": [{ "attributes": { "POSITION": base, "NORMAL": base + 1 }, "indices": base + 2, "material": k, "mode": 4 }],
        }));
        let mut node = json!({ "name": object.name, "mesh": k });
        if object.matrix != DMat4::IDENTITY {
            node["matrix"] = json!(object.matrix.to_cols_array());
        }
        nodes.push(node);
        materials.push(material_json(object.name, object.material));
    }
    let doc = json!({
        "asset": { "version": "2.0", "generator": generator },
        "scene": 0,
        "scenes": [{ "nodes": (0..objects.len()).collect::<Vec<_>>() }],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{ "byteLength": bin.len() }],
    });
    glb_container(&doc, bin)
}

/// A binary glTF of `doc` and its one buffer `bin`: the 12-byte header, then the JSON and
/// BIN chunks, each padded to 4 bytes (JSON with spaces, BIN with zeros).
pub fn glb_container(doc: &Value, mut bin: Vec<u8>) -> Vec<u8> {
    let mut text = serde_json::to_vec(doc).expect("the document serializes");
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let mut out = Vec::with_capacity(28 + text.len() + bin.len());
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&((12 + 8 + text.len() + 8 + bin.len()) as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Rgb;

    #[test]
    fn a_written_glb_reads_back_as_its_mesh_placement_and_material() {
        let mesh = Mesh {
            positions: vec![[0.0, 0.0, 0.0], [2.0, 0.0, -1.0], [0.0, 3.0, 0.5]],
            normals: vec![[0.0, 0.0, 1.0]; 3],
            indices: vec![0, 1, 2],
            parts: Vec::new(),
        };
        // metallic 0.7: ks = 0.04 + 0.96 · 0.7 and kd = 1 − 0.7, as the import rule reads them.
        let material = Material { color: Rgb([0.5, 0.25, 1.0]), kd: 0.3, ks: 0.04 + 0.96 * 0.7, shininess: 60.0 };
        let matrix = DMat4::from_translation(glam::DVec3::new(1.0, 2.0, 3.0));
        let objects = [
            GlbObject { name: "moved", mesh: &mesh, matrix, material: &material },
            GlbObject { name: "still", mesh: &mesh, matrix: DMat4::IDENTITY, material: &material },
        ];
        let bytes = to_glb(&objects, "test");
        assert_eq!(&bytes[..4], b"glTF");
        assert_eq!(u32::from_le_bytes(bytes[4..8].try_into().unwrap()), 2);
        assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize, bytes.len());
        // glTF's chunks start and end 4-aligned: the JSON padded with spaces, the BIN with zeros.
        for objects in [&objects[..1], &objects[..]] {
            let bytes = to_glb(objects, "test");
            let json = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
            let bin = u32::from_le_bytes(bytes[20 + json..24 + json].try_into().unwrap()) as usize;
            assert!(json.is_multiple_of(4) && bin.is_multiple_of(4) && bytes.len() == 28 + json + bin, "{json} {bin}");
            assert_eq!(&bytes[24 + json..28 + json], b"BIN\0");
        }
        let glb = gltf::Gltf::from_slice(&bytes).unwrap();
        let blob = glb.blob.clone().unwrap();
        assert_eq!(glb.document.meshes().count(), 2);
        let nodes: Vec<_> = glb.document.nodes().collect();
        assert_eq!(nodes[0].transform().matrix(), matrix.as_mat4().to_cols_array_2d());
        assert_eq!(nodes[1].transform().matrix(), glam::Mat4::IDENTITY.to_cols_array_2d());
        for m in glb.document.meshes() {
            let primitive = m.primitives().next().unwrap();
            let reader = primitive.reader(|_| Some(&blob[..]));
            assert_eq!(reader.read_positions().unwrap().collect::<Vec<_>>(), mesh.positions);
            assert_eq!(reader.read_normals().unwrap().collect::<Vec<_>>(), mesh.normals);
            assert_eq!(reader.read_indices().unwrap().into_u32().collect::<Vec<_>>(), mesh.indices);
            let bounds = primitive.bounding_box();
            assert_eq!((bounds.min, bounds.max), ([0.0, 0.0, -1.0], [2.0, 3.0, 0.5]));
            // The import rule gives the material back, to the f32 rounding of the factors.
            let (read, _) = super::super::gltf_in::gltf_material(&primitive.material());
            assert_eq!(read.color, material.color);
            for (got, want) in [(read.kd, material.kd), (read.ks, material.ks), (read.shininess / 60.0, 1.0)] {
                assert!((got - want).abs() < 1e-5, "{read:?}");
            }
        }
    }
}
