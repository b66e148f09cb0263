//! The scene a study renders: one object and its material (or several objects, each with
//! its own, written out or taken from a glTF file), the exercise's ambient and
//! directional light and up to eight more lights (directional, point and spot, named after
//! glTF's KHR_lights_punctual), a perspective camera and the image. Every field defaults to
//! the exercise, so `{}` is the exercise scene.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use glam::{DMat3, DMat4, DVec3};
use serde::{Deserialize, Serialize};

mod color;
mod lights;
mod objects;
mod views;

pub use color::Rgb;
pub use lights::{DirectionalSpec, Light, PointSpec, Space, SpotSpec, MAX_LIGHTS};
pub use objects::{MaterialOverride, NamedObject};
pub use views::{ViewParameter, ViewPoint, ViewRange};

/// A scene, as read from `assets/scenes/*.json`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scene {
    /// The one object.
    pub object: Object,
    /// Several objects instead of `object`, each with its own mesh, transform and
    /// material.
    #[serde(skip_serializing_if = "Vec::is_empty", deserialize_with = "objects_listed")]
    pub objects: Vec<NamedObject>,
    /// A glTF 2.0 file (`.gltf` or `.glb`, relative to the scene file) whose default
    /// scene's triangles become objects after `objects`; its lights and first camera are
    /// used where the scene gives none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gltf: Option<PathBuf>,
    /// Material fields replacing an object's own, by object name.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub materials: BTreeMap<String, MaterialOverride>,
    /// The object's material, and that of every object without its own.
    pub material: Material,
    /// The ambient light.
    pub ambient_light: AmbientLight,
    /// The directional light.
    pub directional_light: DirectionalLight,
    /// More lights, at most [`MAX_LIGHTS`]; none in the exercise.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub lights: Vec<Light>,
    /// The perspective camera.
    pub camera: Camera,
    /// The rendered image.
    pub image: Image,
    /// What moves and over which range, for `refine` and `plan` (e.g.
    /// `{"rotation_y_deg": [0, 360]}`); none when the scene holds still.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub views: Option<ViewRange>,
    /// Whether a scene with `gltf` gives its camera (the glTF's camera, or a framing of
    /// its bounds, is used when it does not); false without `gltf`.
    #[serde(skip)]
    pub camera_given: bool,
}

/// The object: a mesh, optionally subdivided, placed by a model transform.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Object {
    /// Where the triangles come from.
    pub mesh: MeshSource,
    /// Levels of midpoint subdivision (each multiplies the triangles by 4).
    pub subdivide: u32,
    /// Model transform: scale, then rotation, then translation.
    pub transform: Transform,
    /// A column-major model matrix instead of `transform`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub matrix: Option<[f64; 16]>,
}

/// Where an object's triangles come from.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum MeshSource {
    /// Blender's Suzanne, built into the binary (`assets/suzanne.obj`).
    #[default]
    Suzanne,
    /// A Wavefront OBJ file; a relative path is relative to the scene file.
    Obj(PathBuf),
    /// A unit UV sphere.
    UvSphere {
        /// Columns around the axis (≥ 3).
        segments: u32,
        /// Rows from pole to pole (≥ 2).
        rings: u32,
    },
    /// A unit icosphere: an icosahedron split `level` times, projected onto the sphere.
    Icosphere {
        /// Subdivision level (0 = icosahedron).
        level: u32,
    },
    /// The square [-1, 1]² in the z = 0 plane facing +z, as `quads × quads` quads.
    Plane {
        /// Quads along each side (≥ 1).
        quads: u32,
    },
    /// One triangle primitive of a glTF mesh, in the mesh's own space.
    Gltf {
        /// The `.gltf` or `.glb` file; a relative path is relative to the scene file.
        file: PathBuf,
        /// Index into the file's `meshes`.
        mesh: usize,
        /// Index into that mesh's `primitives`.
        primitive: usize,
    },
}

/// Scale, then rotation, then translation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Transform {
    /// Translation in world units.
    pub translation: [f64; 3],
    /// Euler angles in degrees, applied as Rx · Ry · Rz (three.js's "XYZ" order).
    pub rotation_deg: [f64; 3],
    /// Per-axis scale; non-uniform scale is allowed, zero is not.
    pub scale: [f64; 3],
}

impl Default for Transform {
    fn default() -> Self {
        Self { translation: [0.0; 3], rotation_deg: [0.0; 3], scale: [1.0; 3] }
    }
}

/// The material of equations (2) and (4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Material {
    /// `uMaterialColor`: tints the diffuse term.
    pub color: Rgb,
    /// `uKd`: diffuse coefficient.
    pub kd: f64,
    /// `uKs`: specular coefficient.
    pub ks: f64,
    /// `uShininess`: the specular exponent m.
    pub shininess: f64,
}

impl Default for Material {
    fn default() -> Self {
        Self { color: Rgb::from_hex(0x00ff00), kd: 0.7, ks: 0.7, shininess: 60.0 }
    }
}

/// The ambient light of equation (1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AmbientLight {
    /// `uLightAmbientColor`.
    pub color: Rgb,
}

impl Default for AmbientLight {
    fn default() -> Self {
        Self { color: Rgb::from_hex(0x202020) }
    }
}

/// The directional light.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DirectionalLight {
    /// `uLightDirection`: toward the light, in camera space, any non-zero length.
    pub direction: [f64; 3],
    /// `uLightColor`.
    pub color: Rgb,
}

impl Default for DirectionalLight {
    fn default() -> Self {
        Self { direction: [0.0, 0.5, -0.3], color: Rgb::from_hex(0xffffff) }
    }
}

/// A perspective camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Camera {
    /// Eye position, world space.
    pub eye: [f64; 3],
    /// Point looked at, world space.
    pub target: [f64; 3],
    /// Up direction, world space.
    pub up: [f64; 3],
    /// Vertical field of view in degrees, in (0, 180).
    pub fov_y_deg: f64,
    /// Near clip distance, > 0.
    pub near: f64,
    /// Far clip distance, > near.
    pub far: f64,
}

impl Default for Camera {
    fn default() -> Self {
        Self { eye: [0.0, 0.0, 3.5], target: [0.0; 3], up: [0.0, 1.0, 0.0], fov_y_deg: 45.0, near: 0.1, far: 100.0 }
    }
}

/// The rendered image.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Colour of pixels the object does not cover.
    pub background: Rgb,
}

impl Default for Image {
    fn default() -> Self {
        Self { width: 512, height: 512, background: Rgb::from_hex(0x000000) }
    }
}

/// A scene that could not be read or is not valid. Displays as `file: field: problem`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {field}: {message}")]
pub struct SceneError {
    /// The scene file, or `<scene>` for a scene built in code.
    pub file: String,
    /// The field path (`camera.near`), or `line L column C` for malformed JSON.
    pub field: String,
    /// What is wrong and what would fix it.
    pub message: String,
}

/// Largest accepted subdivision level: Suzanne at 7 is 15.8 M triangles.
pub const MAX_SUBDIVIDE: u32 = 7;
/// Largest accepted icosphere level (20 · 4^9 = 5.2 M triangles).
pub const MAX_ICOSPHERE_LEVEL: u32 = 9;
/// Largest accepted UV-sphere segment count, ring count and plane quads per side.
pub const MAX_GRID: u32 = 4096;

impl Scene {
    /// Parses and validates a scene from JSON text. `file` names the source in errors and
    /// anchors relative OBJ paths (its parent folder). What the text leaves out keeps the
    /// exercise's value.
    ///
    /// ```
    /// use shading_study::Scene;
    ///
    /// let scene = Scene::from_json(r#"{ "material": { "shininess": 200 } }"#, "sharp.json".as_ref())?;
    /// assert_eq!((scene.material.shininess, scene.image.width), (200.0, Scene::default().image.width));
    /// let error = Scene::from_json(r#"{ "material": { "shininess": -1 } }"#, "bad.json".as_ref()).unwrap_err();
    /// assert!(error.to_string().starts_with("bad.json"), "{error}");
    /// # Ok::<(), shading_study::scene::SceneError>(())
    /// ```
    pub fn from_json(text: &str, file: &Path) -> Result<Scene, SceneError> {
        let file_name = file.display().to_string();
        let deserializer = &mut serde_json::Deserializer::from_str(text);
        let mut scene: Scene = serde_path_to_error::deserialize(deserializer).map_err(|err| {
            // serde_path_to_error writes `?` for a position it cannot name.
            let path = err.path().to_string().replace(".?", "").replace('?', "");
            let inner = err.into_inner();
            let position = format!("line {} column {}", inner.line(), inner.column());
            let field = match (path.as_str(), inner.is_syntax() || inner.is_eof()) {
                ("." | "", _) => position,
                (_, true) => format!("{path} ({position})"),
                (_, false) => path,
            };
            SceneError { file: file_name.clone(), field, message: json_message(&inner) }
        })?;
        let folder = file.parent().unwrap_or(Path::new(""));
        let anchor = |path: &mut PathBuf| {
            if path.is_relative() {
                *path = folder.join(&*path);
            }
        };
        for mesh in std::iter::once(&mut scene.object.mesh).chain(scene.objects.iter_mut().map(|o| &mut o.mesh)) {
            match mesh {
                MeshSource::Obj(path) | MeshSource::Gltf { file: path, .. } => anchor(path),
                _ => {}
            }
        }
        if let Some(path) = &mut scene.gltf {
            anchor(path);
        }
        // Only a glTF's camera can stand in for the scene's.
        scene.camera_given = scene.gltf.is_some()
            && serde_json::from_str::<serde_json::Value>(text).is_ok_and(|v| v.get("camera").is_some());
        scene.validate(&file_name)?;
        Ok(scene)
    }

    /// Checks every value the renderer relies on. `file` names the source in errors.
    pub fn validate(&self, file: &str) -> Result<(), SceneError> {
        let check = Checks { file };
        check.object("object", &self.object)?;
        check.material("material", &self.material)?;
        check.objects(self)?;
        check.unit_color("ambient_light.color", self.ambient_light.color)?;
        check.unit_color("directional_light.color", self.directional_light.color)?;
        let direction = self.directional_light.direction;
        check.finite3("directional_light.direction", direction)?;
        if DVec3::from_array(direction).length() == 0.0 {
            return Err(check.fail(
                "directional_light.direction",
                "is zero-length; give the direction toward the light, e.g. [0, 0.5, -0.3]".into(),
            ));
        }
        check.lights(&self.lights)?;
        check.camera(&self.camera)?;
        if self.image.width == 0 {
            return Err(check.fail("image.width", "is 0; use at least 1 pixel".into()));
        }
        if self.image.height == 0 {
            return Err(check.fail("image.height", "is 0; use at least 1 pixel".into()));
        }
        check.unit_color("image.background", self.image.background)?;
        match &self.views {
            Some(range) => range.check().map_err(|(parameter, message)| {
                check.fail(
                    &if parameter.is_empty() { "views".to_owned() } else { format!("views.{parameter}") },
                    message,
                )
            }),
            None => Ok(()),
        }
    }

    /// Rejects an image larger than a device's `max_texture_dimension_2d`.
    pub fn check_image_limit(&self, file: &str, limit: u32, device: &str) -> Result<(), SceneError> {
        for (field, value) in [("image.width", self.image.width), ("image.height", self.image.height)] {
            if value > limit {
                return Err(SceneError {
                    file: file.to_owned(),
                    field: field.to_owned(),
                    message: format!(
                        "{value} exceeds the largest image {device} can render, {limit} pixels; use ≤ {limit}"
                    ),
                });
            }
        }
        Ok(())
    }

    /// Bytes a study of this image may hold at once. With `whole` frames (a case another
    /// is judged against, one of several objects, a render) two frames of f32 colour and
    /// terms (32 bytes a pixel each) and the per-pixel maps of their diff (about 36 more);
    /// a case diffed band by band as it is drawn keeps only the maps and the displayed
    /// colours (measured at 54 bytes a pixel; 60 allowed). Render targets are bounded by a
    /// band of rows on any adapter.
    pub fn memory_needed(&self, whole: bool) -> u64 {
        let pixels = u64::from(self.image.width) * u64::from(self.image.height);
        pixels * if whole { 100 } else { 60 }
    }

    /// Rejects an image whose frames would not fit in `available` bytes.
    pub fn check_memory(&self, file: &str, available: u64, whole: bool) -> Result<(), SceneError> {
        let needed = self.memory_needed(whole);
        if needed <= available {
            return Ok(());
        }
        let gib = |b: u64| b as f64 / f64::from(1u32 << 30);
        Err(SceneError {
            file: file.to_owned(),
            field: "image".to_owned(),
            message: format!(
                "{} × {} needs about {:.1} GiB for its {} but {:.1} GiB is available; use a smaller image",
                self.image.width,
                self.image.height,
                gib(needed),
                if whole { "float frames and their diff" } else { "diff" },
                gib(available)
            ),
        })
    }

    /// Model matrix: the object's `matrix`, or translation · Rx · Ry · Rz · scale.
    pub fn model_matrix(&self) -> DMat4 {
        if let Some(matrix) = self.object.matrix {
            return DMat4::from_cols_array(&matrix);
        }
        let t = &self.object.transform;
        let [rx, ry, rz] = t.rotation_deg.map(f64::to_radians);
        DMat4::from_translation(DVec3::from_array(t.translation))
            * DMat4::from_rotation_x(rx)
            * DMat4::from_rotation_y(ry)
            * DMat4::from_rotation_z(rz)
            * DMat4::from_scale(DVec3::from_array(t.scale))
    }

    /// View matrix: world to camera space (right-handed, camera looks down −z).
    pub fn view_matrix(&self) -> DMat4 {
        let c = &self.camera;
        DMat4::look_at_rh(DVec3::from_array(c.eye), DVec3::from_array(c.target), DVec3::from_array(c.up))
    }

    /// Model-view matrix: object to camera space.
    pub fn model_view_matrix(&self) -> DMat4 {
        self.view_matrix() * self.model_matrix()
    }

    /// Inverse transpose of the model-view's upper 3×3.
    pub fn normal_matrix(&self) -> DMat3 {
        DMat3::from_mat4(self.model_view_matrix()).inverse().transpose()
    }

    /// Projection to wgpu clip space (depth 0..1), aspect from the image size.
    pub fn projection_matrix(&self) -> DMat4 {
        let c = &self.camera;
        let aspect = f64::from(self.image.width) / f64::from(self.image.height);
        DMat4::perspective_rh(c.fov_y_deg.to_radians(), aspect, c.near, c.far)
    }
}

/// The checks `Scene::validate` makes, each naming the file and field it rejects.
struct Checks<'a> {
    file: &'a str,
}

impl Checks<'_> {
    fn fail(&self, field: &str, message: String) -> SceneError {
        SceneError { file: self.file.to_owned(), field: field.to_owned(), message }
    }

    fn finite3(&self, field: &str, v: [f64; 3]) -> Result<(), SceneError> {
        if v.iter().all(|c| c.is_finite()) {
            Ok(())
        } else {
            Err(self.fail(field, format!("{v:?} has a non-finite component; use finite numbers")))
        }
    }

    fn non_negative(&self, field: &str, v: f64) -> Result<(), SceneError> {
        if !v.is_finite() {
            Err(self.fail(field, format!("{v} is not finite; use a finite number ≥ 0")))
        } else if v < 0.0 {
            Err(self.fail(field, format!("{v} is negative; use a value ≥ 0")))
        } else {
            Ok(())
        }
    }

    fn unit_color(&self, field: &str, c: Rgb) -> Result<(), SceneError> {
        if c.0.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)) {
            Ok(())
        } else {
            Err(self.fail(field, format!("{:?} is outside 0..1; give each component in 0..1", c.0)))
        }
    }

    /// A count in `range`, or the message naming the range.
    fn count(
        &self,
        field: &str,
        value: u32,
        range: std::ops::RangeInclusive<u32>,
        what: &str,
    ) -> Result<(), SceneError> {
        if range.contains(&value) {
            Ok(())
        } else {
            Err(self.fail(field, format!("{value} is {what}; use {}..={}", range.start(), range.end())))
        }
    }

    fn material(&self, at: &str, material: &Material) -> Result<(), SceneError> {
        self.unit_color(&format!("{at}.color"), material.color)?;
        self.non_negative(&format!("{at}.kd"), material.kd)?;
        self.non_negative(&format!("{at}.ks"), material.ks)?;
        self.non_negative(&format!("{at}.shininess"), material.shininess)
    }

    fn object(&self, at: &str, object: &Object) -> Result<(), SceneError> {
        match &object.mesh {
            MeshSource::Suzanne | MeshSource::Obj(_) | MeshSource::Gltf { .. } => {}
            MeshSource::UvSphere { segments, rings } => {
                self.count(&format!("{at}.mesh.uv_sphere.segments"), *segments, 3..=MAX_GRID, "out of range")?;
                self.count(&format!("{at}.mesh.uv_sphere.rings"), *rings, 2..=MAX_GRID, "out of range")?;
            }
            MeshSource::Icosphere { level } => {
                self.count(&format!("{at}.mesh.icosphere.level"), *level, 0..=MAX_ICOSPHERE_LEVEL, "too fine")?;
            }
            MeshSource::Plane { quads } => {
                self.count(&format!("{at}.mesh.plane.quads"), *quads, 1..=MAX_GRID, "out of range")?
            }
        }
        self.count(&format!("{at}.subdivide"), object.subdivide, 0..=MAX_SUBDIVIDE, "too many levels")?;
        if let Some(matrix) = object.matrix {
            if !matrix.iter().all(|v| v.is_finite()) || DMat4::from_cols_array(&matrix).determinant().abs() < 1e-12 {
                return Err(self.fail(
                    &format!("{at}.matrix"),
                    "is not an invertible finite matrix; give 16 column-major numbers of a placement".into(),
                ));
            }
        }
        let transform = &object.transform;
        self.finite3(&format!("{at}.transform.translation"), transform.translation)?;
        self.finite3(&format!("{at}.transform.rotation_deg"), transform.rotation_deg)?;
        self.finite3(&format!("{at}.transform.scale"), transform.scale)?;
        if transform.scale.contains(&0.0) {
            return Err(self.fail(
                &format!("{at}.transform.scale"),
                format!(
                    "{:?} has a zero component, which flattens the object and leaves no normal matrix; use non-zero scales",
                    transform.scale
                ),
            ));
        }
        Ok(())
    }

    fn camera(&self, camera: &Camera) -> Result<(), SceneError> {
        self.finite3("camera.eye", camera.eye)?;
        self.finite3("camera.target", camera.target)?;
        self.finite3("camera.up", camera.up)?;
        let forward = DVec3::from_array(camera.target) - DVec3::from_array(camera.eye);
        if forward.length() == 0.0 {
            return Err(self.fail("camera.target", "equals camera.eye; look at a point away from the eye".into()));
        }
        let up = DVec3::from_array(camera.up);
        if up.length() == 0.0 {
            return Err(self.fail("camera.up", "is zero-length; use e.g. [0, 1, 0]".into()));
        }
        if forward.normalize().cross(up.normalize()).length() < 1e-9 {
            return Err(self.fail(
                "camera.up",
                format!("{:?} is parallel to the view direction; pick an up vector across it", camera.up),
            ));
        }
        if !(camera.fov_y_deg.is_finite() && camera.fov_y_deg > 0.0 && camera.fov_y_deg < 180.0) {
            return Err(self.fail("camera.fov_y_deg", format!("{} is outside (0, 180); use e.g. 45", camera.fov_y_deg)));
        }
        if !(camera.near.is_finite() && camera.near > 0.0) {
            return Err(self.fail("camera.near", format!("{} must be > 0; use e.g. 0.1", camera.near)));
        }
        if !(camera.far.is_finite() && camera.far > camera.near) {
            return Err(
                self.fail("camera.far", format!("{} must be finite and > camera.near ({})", camera.far, camera.near))
            );
        }
        Ok(())
    }
}

/// serde_json's message without its trailing " at line L column C" (the field path or the
/// position is reported separately), with the position kept for syntax errors.
/// `objects`, refused when given empty: such a scene would draw nothing (left out, the
/// scene draws `object`).
fn objects_listed<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<Vec<NamedObject>, D::Error> {
    let objects = Vec::<NamedObject>::deserialize(deserializer)?;
    if objects.is_empty() {
        return Err(serde::de::Error::custom(
            "is an empty list, so the scene would draw nothing; list at least one object, or leave `objects` out to \
             draw `object`",
        ));
    }
    Ok(objects)
}

fn json_message(err: &serde_json::Error) -> String {
    let text = err.to_string();
    let suffix = format!(" at line {} column {}", err.line(), err.column());
    let message = text.strip_suffix(&suffix).unwrap_or(&text).to_owned();
    if err.is_syntax() || err.is_eof() {
        format!("malformed JSON: {message}")
    } else {
        message
    }
}
