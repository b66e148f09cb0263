//! The two shading models and the f64 reference of the exercise's equations (1)–(4), the
//! oracle the GPU passes are tested against.

use std::fmt;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::scene::Scene;

/// Where the lighting equations are evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShadingModel {
    /// Per vertex, colours interpolated across triangles: the exercise's pipeline.
    Gouraud,
    /// Per fragment, position and normal interpolated: the reference.
    Phong,
}

impl ShadingModel {
    /// Both models, test first: the order renders and reports use.
    pub const ALL: [ShadingModel; 2] = [ShadingModel::Gouraud, ShadingModel::Phong];

    /// Lowercase name: shader stem, output file stem, JSON key and wgpu label.
    pub fn name(self) -> &'static str {
        match self {
            ShadingModel::Gouraud => "gouraud",
            ShadingModel::Phong => "phong",
        }
    }
}

impl fmt::Display for ShadingModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The uniforms of the equations, in f64.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightingParams {
    /// `uMaterialColor`.
    pub material_color: DVec3,
    /// `uKd`.
    pub kd: f64,
    /// `uKs`.
    pub ks: f64,
    /// `uShininess`.
    pub shininess: f64,
    /// `uLightAmbientColor`.
    pub ambient_color: DVec3,
    /// `uLightDirection`, toward the light, camera space, any non-zero length.
    pub light_direction: DVec3,
    /// `uLightColor`.
    pub light_color: DVec3,
}

impl LightingParams {
    /// The scene's uniforms.
    pub fn from_scene(scene: &Scene) -> Self {
        LightingParams {
            material_color: scene.material.color.to_vec(),
            kd: scene.material.kd,
            ks: scene.material.ks,
            shininess: scene.material.shininess,
            ambient_color: scene.ambient_light.color.to_vec(),
            light_direction: DVec3::from_array(scene.directional_light.direction),
            light_color: scene.directional_light.color.to_vec(),
        }
    }
}

/// The lighting at one point and the factors it is made of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shading {
    /// i = i_amb + i_dif + i_spec, unclamped.
    pub color: DVec3,
    /// max(0, n·l).
    pub diffuse: f64,
    /// max(0, r·v)^m, with 0^0 = 1.
    pub specular: f64,
    /// n·l before clamping.
    pub n_dot_l: f64,
}

/// v / |v|, and the zero vector for vectors shorter than 1e-30 (the shaders' `unit`).
pub fn unit(v: DVec3) -> DVec3 {
    let largest = v.abs().max_element();
    if largest >= 1e-30 {
        let scaled = v / largest;
        scaled / scaled.length()
    } else {
        DVec3::ZERO
    }
}

/// Equations (1)–(4) for unit vectors n, l, v. Specular is not gated by n·l.
pub fn lighting(params: &LightingParams, n: DVec3, l: DVec3, v: DVec3) -> Shading {
    let n_dot_l = n.dot(l);
    let diffuse = n_dot_l.max(0.0);
    let r = unit(2.0 * n_dot_l * n - l);
    // powf(0, 0) = 1 and powf(0, m > 0) = 0: the convention the shaders implement.
    let specular = r.dot(v).max(0.0).powf(params.shininess);
    let color = params.ambient_color
        + diffuse * params.kd * params.light_color * params.material_color
        + specular * params.ks * params.light_color;
    Shading { color, diffuse, specular, n_dot_l }
}

/// Lighting at a camera-space position with a camera-space normal of any length, as the
/// shaders' `shade` computes it.
pub fn shade(params: &LightingParams, position: DVec3, normal: DVec3) -> Shading {
    lighting(params, unit(normal), unit(params.light_direction), unit(-position))
}

/// The value an 8-bit framebuffer shows for a lighting value: clamp to 0..1, no encoding.
pub fn displayed(value: f64) -> f64 {
    value.clamp(0.0, 1.0)
}

/// Which lighting terms a pipeline evaluates. A scene that zeroes a term gets a pipeline
/// without its code (WGSL override constants), so its costs are those of what it requires.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Specialization {
    /// The ambient term: off when the ambient light is black.
    pub ambient: bool,
    /// The diffuse term: off when kd = 0 or kd · light · material is black.
    pub diffuse: bool,
    /// The specular term: off when ks = 0 or the light is black.
    pub specular: bool,
}

impl Specialization {
    /// Every term on: the exercise's shader as written.
    pub const GENERAL: Specialization = Specialization { ambient: true, diffuse: true, specular: true };

    /// The terms a scene's uniforms can make non-zero.
    pub fn for_scene(scene: &Scene) -> Specialization {
        let p = LightingParams::from_scene(scene);
        let nonzero = |v: DVec3| v.max_element() > 0.0;
        Specialization {
            ambient: nonzero(p.ambient_color),
            diffuse: nonzero(p.kd * p.light_color * p.material_color),
            specular: nonzero(p.ks * p.light_color),
        }
    }

    /// The WGSL override constants that select it.
    pub fn constants(self) -> [(&'static str, f64); 3] {
        let flag = |on: bool| if on { 1.0 } else { 0.0 };
        [
            ("USE_AMBIENT", flag(self.ambient)),
            ("USE_DIFFUSE", flag(self.diffuse)),
            ("USE_SPECULAR", flag(self.specular)),
        ]
    }
}
