//! Loading what a scene names: the scene file, checked, and each object's mesh (the
//! built-in Suzanne and shapes, OBJ and glTF files), subdivided and placed.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::asset::GltfFile;
use crate::error::Error;
use crate::io::read_text;
use crate::mesh::{self, Mesh};
use crate::scene::{MeshSource, Object, Scene};

/// Suzanne, built in so `{}` renders without files.
const SUZANNE_OBJ: &str = include_str!("../assets/suzanne.obj");

/// Reads and validates a scene file.
pub fn load_scene(path: &Path) -> Result<Scene, Error> {
    let mut scene = Scene::from_json(&read_text(path)?, path)?;
    crate::asset::resolve(&mut scene, &path.display().to_string())?;
    Ok(scene)
}

/// Builds the scene's mesh: each object's source, then its subdivision; several objects
/// become the parts of one mesh, in order. Each glTF file is read once.
pub fn load_mesh(scene: &Scene) -> Result<Mesh, Error> {
    let mut files = HashMap::new();
    if scene.objects.is_empty() {
        return object_mesh(&scene.object, &mut files);
    }
    let meshes = scene
        .objects
        .iter()
        .map(|named| {
            let object = named.as_object();
            let mut mesh = object_mesh(&object, &mut files)?;
            // A mirroring placement turns the triangles inside out: wind them back.
            if (Scene { object, ..Scene::default() }).model_matrix().determinant() < 0.0 {
                for t in mesh.indices.chunks_exact_mut(3) {
                    t.swap(1, 2);
                }
            }
            Ok(mesh)
        })
        .collect::<Result<Vec<_>, Error>>()?;
    Ok(Mesh::concatenate(&meshes))
}

/// One object's mesh: its source, then its subdivision; `files` keeps the glTF files read.
fn object_mesh(object: &Object, files: &mut HashMap<PathBuf, GltfFile>) -> Result<Mesh, Error> {
    let base = match &object.mesh {
        MeshSource::Suzanne => mesh::parse_obj(SUZANNE_OBJ, "suzanne (built in)")?,
        MeshSource::Obj(path) => mesh::parse_obj(&read_text(path)?, &path.display().to_string())?,
        MeshSource::UvSphere { segments, rings } => mesh::uv_sphere(*segments, *rings),
        MeshSource::Icosphere { level } => mesh::icosphere(*level),
        MeshSource::Plane { quads } => mesh::plane(*quads),
        MeshSource::Gltf { file, mesh, primitive } => {
            let gltf = match files.entry(file.clone()) {
                std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
                std::collections::hash_map::Entry::Vacant(e) => e.insert(GltfFile::open(file)?),
            };
            gltf.primitive(*mesh, *primitive)?.0
        }
    };
    Ok(mesh::subdivide(&base, object.subdivide))
}
