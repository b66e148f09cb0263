//! The Rust mirror of the WGSL `SceneUniforms` block, built from a [`Scene`].
//!
//! | field | exercise uniform | meaning |
//! |---|---|---|
//! | `model_view` | (three.js `modelViewMatrix`) | object → camera space |
//! | `projection` | (three.js `projectionMatrix`) | camera → clip space, wgpu depth 0..1 |
//! | `normal_matrix` | (three.js `normalMatrix`) | inverse transpose of `model_view`'s 3×3 |
//! | `material_color` | `uMaterialColor` | material colour, tints the diffuse term |
//! | `kd` | `uKd` | diffuse coefficient |
//! | `light_ambient_color` | `uLightAmbientColor` | ambient light colour |
//! | `ks` | `uKs` | specular coefficient |
//! | `light_direction` | `uLightDirection` | toward the light, camera space |
//! | `shininess` | `uShininess` | specular exponent m |
//! | `light_color` | `uLightColor` | directional light colour |
//! | `lights` | — | the scene's other lights, camera space, directional then point then spot |

use bytemuck::{Pod, Zeroable};

use crate::scene::{Scene, MAX_LIGHTS};
use crate::shading::PunctualLight;

/// The scene's other lights as the uniform block holds them.
fn lights(scene: &Scene) -> [LightUniform; MAX_LIGHTS] {
    let mut out = [LightUniform::zeroed(); MAX_LIGHTS];
    for (slot, light) in out.iter_mut().zip(PunctualLight::of_scene(scene)) {
        *slot = LightUniform {
            position: light.position.as_vec3().to_array(),
            range: light.range.unwrap_or(0.0) as f32,
            direction: light.direction.as_vec3().to_array(),
            cos_outer: light.cos_outer as f32,
            radiance: light.radiance.as_vec3().to_array(),
            cos_inner: light.cos_inner as f32,
        };
    }
    out
}

/// `SceneUniforms` in `shaders/lighting.wgsl`, byte for byte (WGSL uniform layout: vec3
/// and mat3 columns align to 16 bytes, so each vec3 shares its slot with a scalar).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct SceneUniforms {
    /// Object to camera space, column-major.
    pub model_view: [[f32; 4]; 4],
    /// Camera to clip space, column-major.
    pub projection: [[f32; 4]; 4],
    /// Normal matrix columns; the fourth float of each is padding.
    pub normal_matrix: [[f32; 4]; 3],
    /// `uMaterialColor`.
    pub material_color: [f32; 3],
    /// `uKd`.
    pub kd: f32,
    /// `uLightAmbientColor`.
    pub light_ambient_color: [f32; 3],
    /// `uKs`.
    pub ks: f32,
    /// `uLightDirection`.
    pub light_direction: [f32; 3],
    /// `uShininess`.
    pub shininess: f32,
    /// `uLightColor`.
    pub light_color: [f32; 3],
    /// Padding to a 16-byte multiple.
    pub _pad0: f32,
    /// The scene's other lights, in [`PunctualLight::of_scene`] order; unused slots zero.
    pub lights: [LightUniform; MAX_LIGHTS],
}

/// `Light` in `shaders/lighting.wgsl`: one of the scene's other lights in camera space.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct LightUniform {
    /// Position (point and spot).
    pub position: [f32; 3],
    /// Range; 0 for none.
    pub range: f32,
    /// Where it points (directional and spot).
    pub direction: [f32; 3],
    /// cos of the outer cone angle (spot).
    pub cos_outer: f32,
    /// Colour times intensity.
    pub radiance: [f32; 3],
    /// cos of the inner cone angle (spot).
    pub cos_inner: f32,
}

impl SceneUniforms {
    /// The scene's matrices (computed in f64, then rounded) and material and light values.
    pub fn from_scene(scene: &Scene) -> Self {
        let normal = scene.normal_matrix().as_mat3();
        let column = |c: glam::Vec3| [c.x, c.y, c.z, 0.0];
        let rgb = |c: crate::scene::Rgb| c.to_vec().as_vec3().to_array();
        SceneUniforms {
            model_view: scene.model_view_matrix().as_mat4().to_cols_array_2d(),
            projection: scene.projection_matrix().as_mat4().to_cols_array_2d(),
            normal_matrix: [column(normal.x_axis), column(normal.y_axis), column(normal.z_axis)],
            material_color: rgb(scene.material.color),
            kd: scene.material.kd as f32,
            light_ambient_color: rgb(scene.ambient_light.color),
            ks: scene.material.ks as f32,
            light_direction: glam::DVec3::from_array(scene.directional_light.direction).as_vec3().to_array(),
            shininess: scene.material.shininess as f32,
            light_color: rgb(scene.directional_light.color),
            _pad0: 0.0,
            lights: lights(scene),
        }
    }
}

/// The uniform block a user's three.js-style GLSL reads (`ShadingStudyThree` in the
/// generated prelude, std140): three.js's built-in matrices and camera position, then the
/// exercise's uniforms under their exercise names.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct ThreeUniforms {
    /// `modelMatrix`: object to world space.
    pub model: [[f32; 4]; 4],
    /// `modelViewMatrix`: object to camera space.
    pub model_view: [[f32; 4]; 4],
    /// `projectionMatrix`.
    pub projection: [[f32; 4]; 4],
    /// `viewMatrix`: world to camera space.
    pub view: [[f32; 4]; 4],
    /// `normalMatrix` columns; the fourth float of each is padding.
    pub normal_matrix: [[f32; 4]; 3],
    /// `cameraPosition`, world space.
    pub camera_position: [f32; 3],
    /// Padding: std140 starts the next vec3 at 16 bytes.
    pub _pad0: f32,
    /// `uMaterialColor`.
    pub material_color: [f32; 3],
    /// `uKd`.
    pub kd: f32,
    /// `uLightAmbientColor`.
    pub light_ambient_color: [f32; 3],
    /// `uKs`.
    pub ks: f32,
    /// `uLightDirection`.
    pub light_direction: [f32; 3],
    /// `uShininess`.
    pub shininess: f32,
    /// `uLightColor`.
    pub light_color: [f32; 3],
    /// Padding to a 16-byte multiple.
    pub _pad1: f32,
}

impl ThreeUniforms {
    /// The scene's values under three.js's and the exercise's names.
    pub fn from_scene(scene: &Scene) -> Self {
        let own = SceneUniforms::from_scene(scene);
        ThreeUniforms {
            model: scene.model_matrix().as_mat4().to_cols_array_2d(),
            model_view: own.model_view,
            projection: own.projection,
            view: scene.view_matrix().as_mat4().to_cols_array_2d(),
            normal_matrix: own.normal_matrix,
            camera_position: glam::DVec3::from_array(scene.camera.eye).as_vec3().to_array(),
            _pad0: 0.0,
            material_color: own.material_color,
            kd: own.kd,
            light_ambient_color: own.light_ambient_color,
            ks: own.ks,
            light_direction: own.light_direction,
            shininess: own.shininess,
            light_color: own.light_color,
            _pad1: 0.0,
        }
    }
}
