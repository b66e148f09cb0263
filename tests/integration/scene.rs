//! Scene parsing, defaults and validation (CPU only).

use std::path::Path;

use glam::DVec3;
use shading_study::{scene::Rgb, MeshSource, Scene};

fn parse(json: &str) -> Result<Scene, shading_study::scene::SceneError> {
    Scene::from_json(json, Path::new("scenes/test.json"))
}

#[test]
fn empty_object_is_the_exercise() {
    let scene = parse("{}").unwrap();
    assert_eq!(scene, Scene::default());
    // EXERCISE.md's table, by hand: 0x20 = 32/255.
    assert_eq!(scene.material.color, Rgb([0.0, 1.0, 0.0]));
    assert_eq!((scene.material.kd, scene.material.ks, scene.material.shininess), (0.7, 0.7, 60.0));
    assert_eq!(scene.ambient_light.color, Rgb([32.0 / 255.0; 3]));
    assert_eq!(scene.directional_light.direction, [0.0, 0.5, -0.3]);
    assert_eq!(scene.directional_light.color, Rgb([1.0; 3]));
    assert_eq!(scene.camera.eye, [0.0, 0.0, 3.5]);
    assert_eq!((scene.camera.fov_y_deg, scene.camera.near, scene.camera.far), (45.0, 0.1, 100.0));
    assert_eq!((scene.image.width, scene.image.height), (512, 512));
    assert_eq!(scene.object.mesh, MeshSource::Suzanne);
}

#[test]
fn shipped_exercise_scene_is_the_default() {
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/exercise.json"));
    let scene = shading_study::load_scene(path).unwrap();
    assert_eq!(scene, Scene::default());
}

#[test]
fn colours_accept_hex_and_arrays() {
    let scene = parse(r##"{"material": {"color": "#80FF00"}, "ambient_light": {"color": [0.25, 0.5, 1]}}"##).unwrap();
    assert_eq!(scene.material.color, Rgb([128.0 / 255.0, 1.0, 0.0]));
    assert_eq!(scene.ambient_light.color, Rgb([0.25, 0.5, 1.0]));
}

#[test]
fn obj_paths_are_relative_to_the_scene_file() {
    let scene = parse(r#"{"object": {"mesh": {"obj": "../meshes/a.obj"}}}"#).unwrap();
    assert_eq!(scene.object.mesh, MeshSource::Obj("scenes/../meshes/a.obj".into()));
}

fn error_of(json: &str) -> String {
    parse(json).expect_err(json).to_string()
}

#[test]
fn bad_scenes_name_the_file_and_the_field() {
    let cases = [
        (r#"{"material": {"kd": -1}}"#, "material.kd"),
        (r#"{"material": {"ks": -0.5}}"#, "material.ks"),
        (r#"{"material": {"shininess": -2}}"#, "material.shininess"),
        (r#"{"directional_light": {"direction": [0, 0, 0]}}"#, "directional_light.direction"),
        (r#"{"image": {"width": 0}}"#, "image.width"),
        (r#"{"image": {"height": 0}}"#, "image.height"),
        (r#"{"camera": {"near": 0}}"#, "camera.near"),
        (r#"{"camera": {"near": 2, "far": 1}}"#, "camera.far"),
        (r#"{"camera": {"eye": [0, 0, 0]}}"#, "camera.target"),
        (r#"{"camera": {"up": [0, 0, 1]}}"#, "camera.up"),
        (r#"{"camera": {"fov_y_deg": 180}}"#, "camera.fov_y_deg"),
        (r#"{"object": {"transform": {"scale": [1, 0, 1]}}}"#, "object.transform.scale"),
        (r#"{"object": {"subdivide": 99}}"#, "object.subdivide"),
        (r#"{"object": {"mesh": {"plane": {"quads": 0}}}}"#, "object.mesh.plane.quads"),
        (r#"{"material": {"color": [2, 0, 0]}}"#, "material.color"),
        (r##"{"material": {"color": "#12345"}}"##, "material.color"),
        (r#"{"material": {"kd": "high"}}"#, "material.kd"),
        // JSON has no NaN or Infinity; an overflowing literal is how non-finite arrives.
        (r#"{"camera": {"far": 1e999}}"#, "camera.far"),
    ];
    for (json, field) in cases {
        let message = error_of(json);
        assert!(message.starts_with(&format!("scenes/test.json: {field}")), "{json} gave: {message}");
        assert!(!message.contains('\n'), "multi-line message: {message}");
    }
}

#[test]
fn non_finite_values_in_code_built_scenes_are_rejected() {
    let mut scene = Scene::default();
    scene.directional_light.direction = [f64::NAN, 0.0, 1.0];
    let message = scene.validate("<scene>").unwrap_err().to_string();
    assert!(message.starts_with("<scene>: directional_light.direction: "), "{message}");
    let mut scene = Scene::default();
    scene.material.shininess = f64::INFINITY;
    assert!(scene.validate("<scene>").unwrap_err().to_string().contains("material.shininess"));
}

#[test]
fn unknown_fields_are_named_with_the_accepted_ones() {
    let message = error_of(r#"{"material": {"shine": 3}}"#);
    assert!(message.contains("unknown field `shine`"), "{message}");
    assert!(message.contains("`shininess`"), "{message}");
}

#[test]
fn malformed_json_gives_line_and_column() {
    let message = error_of("{\n  \"material\": {\"kd\": 0.5,}\n}");
    assert!(message.starts_with("scenes/test.json: "), "{message}");
    assert!(message.contains("line 2 column "), "{message}");
    assert!(message.contains("malformed JSON"), "{message}");
}

#[test]
fn image_limit_names_the_limit() {
    let scene = parse(r#"{"image": {"width": 9000}}"#).unwrap();
    let message = scene.check_image_limit("s.json", 8192, "llvmpipe").unwrap_err().to_string();
    assert!(message.starts_with("s.json: image.width: 9000 exceeds"), "{message}");
    assert!(message.contains("8192"), "{message}");
    assert!(scene.check_image_limit("s.json", 9000, "llvmpipe").is_ok());
}

#[test]
fn model_matrix_applies_scale_then_rotation_x_y_z_then_translation() {
    let mut scene = Scene::default();
    scene.object.transform.scale = [2.0, 1.0, 1.0];
    scene.object.transform.rotation_deg = [0.0, 90.0, 0.0];
    scene.object.transform.translation = [0.0, 0.0, 1.0];
    // By hand: (1,0,0) → scale (2,0,0) → Ry(90°) maps +x to −z: (0,0,−2) → +z: (0,0,−1).
    let p = scene.model_matrix().transform_point3(DVec3::X);
    assert!((p - DVec3::new(0.0, 0.0, -1.0)).length() < 1e-12, "{p}");
    // Rx · Ry · Rz order: with x = 90° and z = 90°, +x goes to +y by Rz, then to +z by Rx.
    scene.object.transform = Default::default();
    scene.object.transform.rotation_deg = [90.0, 0.0, 90.0];
    let q = scene.model_matrix().transform_point3(DVec3::X);
    assert!((q - DVec3::Z).length() < 1e-12, "{q}");
}

#[test]
fn default_camera_looks_down_negative_z_from_3_5() {
    let scene = Scene::default();
    let origin = scene.view_matrix().transform_point3(DVec3::ZERO);
    assert!((origin - DVec3::new(0.0, 0.0, -3.5)).length() < 1e-12);
}
