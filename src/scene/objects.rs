//! Several objects in one scene: each named, with its own mesh, placement and material,
//! and material fields replaced by name; what each object's draw is built from, and their
//! checks.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::{Checks, Material, MeshSource, Object, Rgb, Scene, SceneError, Transform};

/// One of several objects: a name, a mesh, its placement and its material.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NamedObject {
    /// How reports name it; unique in the scene.
    pub name: String,
    /// Where the triangles come from.
    pub mesh: MeshSource,
    /// Levels of midpoint subdivision.
    pub subdivide: u32,
    /// Model transform: scale, then rotation, then translation.
    pub transform: Transform,
    /// A column-major model matrix instead of `transform` (what glTF nodes give).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub matrix: Option<[f64; 16]>,
    /// Its material; the scene's `material` when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub material: Option<Material>,
    /// What importing it changed or left out (flat shading, textures), for the report.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// The name of its glTF material, where the asset gives one: `materials` may replace
    /// fields by it (the object's own name wins where both are given).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub material_name: Option<String>,
}

/// Material fields that replace an object's own; absent ones are kept.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MaterialOverride {
    /// Replaces `color`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub color: Option<Rgb>,
    /// Replaces `kd`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kd: Option<f64>,
    /// Replaces `ks`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ks: Option<f64>,
    /// Replaces `shininess`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shininess: Option<f64>,
}

impl MaterialOverride {
    /// `material` with the given fields replaced.
    pub fn apply(&self, material: &Material) -> Material {
        Material {
            color: self.color.unwrap_or(material.color),
            kd: self.kd.unwrap_or(material.kd),
            ks: self.ks.unwrap_or(material.ks),
            shininess: self.shininess.unwrap_or(material.shininess),
        }
    }
}

impl NamedObject {
    /// Its mesh, subdivision and placement.
    pub fn as_object(&self) -> Object {
        Object {
            mesh: self.mesh.clone(),
            subdivide: self.subdivide,
            transform: self.transform.clone(),
            matrix: self.matrix,
        }
    }
}

impl Scene {
    /// How many objects the scene draws.
    pub fn object_count(&self) -> usize {
        self.objects.len().max(1)
    }

    /// The objects' names: `object` for the one object.
    pub fn object_names(&self) -> Vec<String> {
        if self.objects.is_empty() {
            return vec!["object".to_owned()];
        }
        self.objects.iter().map(|o| o.name.clone()).collect()
    }

    /// Object `k` alone, with its own material: what its draw's uniforms are built from.
    pub fn object_scene(&self, k: usize) -> Scene {
        let mut scene = Scene { objects: Vec::new(), materials: BTreeMap::new(), gltf: None, ..self.clone() };
        let (name, material_name) = match self.objects.get(k) {
            Some(named) => {
                scene.object = named.as_object();
                scene.material = named.material.clone().unwrap_or_else(|| self.material.clone());
                (named.name.clone(), named.material_name.clone())
            }
            None => ("object".to_owned(), None),
        };
        // By the object's own name first, then by its material's.
        let replacement = self.materials.get(&name).or_else(|| material_name.and_then(|m| self.materials.get(&m)));
        if let Some(replacement) = replacement {
            scene.material = replacement.apply(&scene.material);
        }
        scene
    }

    /// The glTF material names the objects carry, each once, in object order.
    pub fn material_names(&self) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        for name in self.objects.iter().filter_map(|o| o.material_name.as_ref()) {
            if !names.contains(name) {
                names.push(name.clone());
            }
        }
        names
    }

    /// Rejects material replacements naming no object and no material, once every object
    /// is known.
    pub fn check_material_names(&self, file: &str) -> Result<(), SceneError> {
        let (objects, materials) = (self.object_names(), self.material_names());
        match self.materials.keys().find(|name| !objects.contains(name) && !materials.contains(name)) {
            Some(name) => Err(SceneError {
                file: file.to_owned(),
                field: format!("materials.{name}"),
                message: if materials.is_empty() {
                    format!("names no object; use one of {}", objects.join(", "))
                } else {
                    format!(
                        "names no object and no material; use one of {} (objects) or {} (the glTF's materials)",
                        objects.join(", "),
                        materials.join(", ")
                    )
                },
            }),
            None => Ok(()),
        }
    }
}

impl Checks<'_> {
    /// The object list: unique, non-empty names, each object's mesh and placement and
    /// material, and the material replacements (their names once every object is known).
    pub(super) fn objects(&self, scene: &Scene) -> Result<(), SceneError> {
        if !scene.objects.is_empty() && scene.object != Object::default() {
            return Err(self.fail("object", "is given with `objects`; move it into the `objects` list".into()));
        }
        let mut names: Vec<&str> = Vec::new();
        for (k, named) in scene.objects.iter().enumerate() {
            let at = format!("objects[{k}]");
            if named.name.trim().is_empty() {
                return Err(self.fail(&format!("{at}.name"), "is empty; name the object, e.g. \"floor\"".into()));
            }
            if names.contains(&named.name.as_str()) {
                return Err(self.fail(
                    &format!("{at}.name"),
                    format!("`{}` names another object too; give each object its own name", named.name),
                ));
            }
            names.push(&named.name);
            self.object(&at, &named.as_object())?;
            if let Some(material) = &named.material {
                self.material(&format!("{at}.material"), material)?;
            }
        }
        for (name, replacement) in &scene.materials {
            self.material(&format!("materials.{name}"), &replacement.apply(&scene.material))?;
        }
        // A glTF's objects are named only once the file is read (`asset::resolve`).
        match scene.gltf {
            None => scene.check_material_names(self.file),
            Some(_) => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scene_draws_its_one_object_or_each_of_its_list() {
        let scene = Scene::from_json("{}", std::path::Path::new("s.json")).unwrap();
        assert_eq!((scene.object_count(), scene.object_names()), (1, vec!["object".to_owned()]));
        let listed = r#"{"objects": [{"name": "floor"}, {"name": "ball"}, {"name": "cup"}]}"#;
        let scene = Scene::from_json(listed, std::path::Path::new("s.json")).unwrap();
        assert_eq!(
            (scene.object_count(), scene.object_names()),
            (3, vec!["floor".into(), "ball".into(), "cup".into()])
        );
    }

    #[test]
    fn an_objects_scene_is_that_object_alone_with_its_material_resolved() {
        let text = r#"{"objects": [{"name": "floor"}, {"name": "ball", "material": {"ks": 0.9}}],
                       "materials": {"floor": {"kd": 0.25}}}"#;
        let mut scene = Scene::from_json(text, std::path::Path::new("s.json")).unwrap();
        scene.gltf = Some("still-life.glb".into());
        for (k, (kd, ks)) in [(0.25, scene.material.ks), (scene.material.kd, 0.9)].into_iter().enumerate() {
            let own = scene.object_scene(k);
            assert!(own.objects.is_empty() && own.materials.is_empty() && own.gltf.is_none(), "{own:?}");
            assert_eq!((own.material.kd, own.material.ks), (kd, ks), "object {k}");
        }
    }
}
