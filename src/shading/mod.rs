//! The two shading models and the f64 reference of the exercise's equations (1)–(4),
//! summed over the scene's other lights with KHR_lights_punctual's attenuation: the oracle
//! the GPU passes are tested against.

use std::fmt;

use glam::DVec3;
use serde::{Deserialize, Serialize};

mod mistakes;

pub use mistakes::{vertex_color, Mistake, MistakeSet, VertexInputs};

use crate::scene::{Light, Scene, Space};

crate::names::spelled! {
    /// Where the lighting equations are evaluated.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
    pub enum ShadingModel {
        /// Per vertex, colours interpolated across triangles: the exercise's pipeline.
        Gouraud = "gouraud",
        /// Per fragment, position and normal interpolated: the reference.
        Phong = "phong",
    }
}

impl ShadingModel {
    /// Both models, test first: the order renders and reports use.
    pub const ALL: [ShadingModel; 2] = [ShadingModel::Gouraud, ShadingModel::Phong];
}

impl fmt::Display for ShadingModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A light's kind, in the order the uniforms hold them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum LightKind {
    /// Parallel light.
    Directional,
    /// Light from a point.
    Point,
    /// A point light limited to a cone.
    Spot,
}

/// One of the scene's other lights in camera space, as the equations use it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PunctualLight {
    /// Its kind.
    pub kind: LightKind,
    /// Position (point and spot).
    pub position: DVec3,
    /// Where it points (directional and spot), any non-zero length.
    pub direction: DVec3,
    /// Colour times intensity.
    pub radiance: DVec3,
    /// Range, where it has one.
    pub range: Option<f64>,
    /// cos of the inner cone angle (spot).
    pub cos_inner: f64,
    /// cos of the outer cone angle (spot).
    pub cos_outer: f64,
}

impl PunctualLight {
    /// A scene light in camera space (`view` moves world-space lights there).
    pub fn from_light(light: &Light, view: glam::DMat4) -> PunctualLight {
        let world = light.space() == Space::World;
        let point = |p: [f64; 3]| {
            let p = DVec3::from_array(p);
            if world {
                view.transform_point3(p)
            } else {
                p
            }
        };
        let vector = |d: [f64; 3]| {
            let d = DVec3::from_array(d);
            if world {
                view.transform_vector3(d)
            } else {
                d
            }
        };
        let (kind, cones) = match light {
            Light::Directional(_) => (LightKind::Directional, (0.0, 0.0)),
            Light::Point(_) => (LightKind::Point, (0.0, 0.0)),
            Light::Spot(s) => (LightKind::Spot, (s.inner_cone_deg, s.outer_cone_deg)),
        };
        PunctualLight {
            kind,
            position: light.position().map_or(DVec3::ZERO, point),
            direction: light.direction().map_or(DVec3::ZERO, vector),
            radiance: light.radiance(),
            range: light.range(),
            cos_inner: cones.0.to_radians().cos(),
            cos_outer: cones.1.to_radians().cos(),
        }
    }

    /// The scene's other lights in camera space, directional first, then point, then spot
    /// (each kind in scene order): the order of the uniforms.
    pub fn of_scene(scene: &Scene) -> Vec<PunctualLight> {
        let view = scene.view_matrix();
        let mut lights: Vec<PunctualLight> = scene.lights.iter().map(|l| PunctualLight::from_light(l, view)).collect();
        lights.sort_by_key(|l| l.kind);
        lights
    }
}

/// KHR_lights_punctual's recommended range window: clamp(1 − (d / range)⁴, 0, 1) (its text:
/// `max(min(1 − (d / range)⁴, 1), 0) / d²`, the 1/d² applied beside it), and 1 without a
/// range.
pub fn range_window(d: f64, range: Option<f64>) -> f64 {
    match range {
        Some(r) => (1.0 - (d / r).powi(4)).clamp(0.0, 1.0),
        None => 1.0,
    }
}

/// A spot's cone factor t²: t = clamp((cos θ − cos outer) / max(1e-3, cos inner − cos
/// outer), 0, 1).
pub fn cone_factor(cos_theta: f64, cos_inner: f64, cos_outer: f64) -> f64 {
    let t = ((cos_theta - cos_outer) / (cos_inner - cos_outer).max(1e-3)).clamp(0.0, 1.0);
    t * t
}

/// What one of the other lights adds at a camera-space position with unit normal n and
/// unit view vector v: a · (max(0, n·l) · kd · s ∘ material + max(0, r·v)^m · ks · s).
pub fn punctual(params: &LightingParams, light: &PunctualLight, position: DVec3, n: DVec3, v: DVec3) -> DVec3 {
    let (l, attenuation) = match light.kind {
        LightKind::Directional => (unit(-light.direction), 1.0),
        LightKind::Point | LightKind::Spot => {
            let to_light = light.position - position;
            let d = to_light.length();
            let l = unit(to_light);
            let mut a = range_window(d, light.range) / (d * d).max(1e-4);
            if light.kind == LightKind::Spot {
                a *= cone_factor(unit(light.direction).dot(-l), light.cos_inner, light.cos_outer);
            }
            (l, a)
        }
    };
    let n_dot_l = n.dot(l);
    let r = unit(2.0 * n_dot_l * n - l);
    let specular = r.dot(v).max(0.0).powf(params.shininess);
    attenuation
        * (n_dot_l.max(0.0) * params.kd * light.radiance * params.material_color
            + specular * params.ks * light.radiance)
}

/// The uniforms of the equations, in f64.
#[derive(Debug, Clone, PartialEq)]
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
    /// The scene's other lights, in camera space, in uniform order.
    pub lights: Vec<PunctualLight>,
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
            lights: PunctualLight::of_scene(scene),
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
    /// The largest channel of what the scene's other lights add (0 without them): their
    /// lit pools, judged like highlights.
    pub others: f64,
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
    Shading { color, diffuse, specular, n_dot_l, others: 0.0 }
}

/// Lighting at a camera-space position with a camera-space normal of any length, as the
/// shaders' `shade` computes it: the exercise's lights, then the others summed. The
/// factors are the exercise light's.
pub fn shade(params: &LightingParams, position: DVec3, normal: DVec3) -> Shading {
    let (n, v) = (unit(normal), unit(-position));
    let mut s = lighting(params, n, unit(params.light_direction), v);
    let others: DVec3 = params.lights.iter().map(|light| punctual(params, light, position, n, v)).sum();
    s.color += others;
    s.others = others.max_element();
    s
}

/// The value an 8-bit framebuffer shows for a lighting value: clamp to 0..1, no encoding.
pub fn displayed(value: f64) -> f64 {
    value.clamp(0.0, 1.0)
}

/// Which lighting terms and lights a pipeline evaluates. A scene that zeroes a term gets a
/// pipeline without its code (WGSL override constants), and one without other lights a
/// pipeline without their loops, so its costs are those of what it requires.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Specialization {
    /// The ambient term: off when the ambient light is black.
    pub ambient: bool,
    /// The diffuse term: off when kd = 0 or kd · light · material is black for every light.
    pub diffuse: bool,
    /// The specular term: off when ks = 0 or every light is black.
    pub specular: bool,
    /// Directional lights of the `lights` list the pipeline loops over.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub directional_lights: u32,
    /// Point lights it loops over.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub point_lights: u32,
    /// Spot lights it loops over.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub spot_lights: u32,
}

fn is_zero(n: &u32) -> bool {
    *n == 0
}

impl Specialization {
    /// Every term on and no other lights: the exercise's shader as written.
    pub const GENERAL: Specialization = Specialization {
        ambient: true,
        diffuse: true,
        specular: true,
        directional_lights: 0,
        point_lights: 0,
        spot_lights: 0,
    };

    /// The terms a scene's uniforms can make non-zero, and its lights.
    pub fn for_scene(scene: &Scene) -> Specialization {
        // Several objects share one pass: what any of their materials needs.
        if !scene.objects.is_empty() {
            return (0..scene.object_count())
                .map(|k| Specialization::for_scene(&scene.object_scene(k)))
                .reduce(Specialization::union)
                .unwrap_or(Specialization::GENERAL);
        }
        let p = LightingParams::from_scene(scene);
        let nonzero = |v: DVec3| v.max_element() > 0.0;
        let lit = p.lights.iter().fold(p.light_color, |sum, l| sum + l.radiance);
        let count = |kind: LightKind| p.lights.iter().filter(|l| l.kind == kind).count() as u32;
        Specialization {
            ambient: nonzero(p.ambient_color),
            diffuse: nonzero(p.kd * lit * p.material_color),
            specular: nonzero(p.ks * lit),
            directional_lights: count(LightKind::Directional),
            point_lights: count(LightKind::Point),
            spot_lights: count(LightKind::Spot),
        }
    }

    /// Every term either needs, and the lights of both.
    pub fn union(self, other: Specialization) -> Specialization {
        Specialization {
            ambient: self.ambient || other.ambient,
            diffuse: self.diffuse || other.diffuse,
            specular: self.specular || other.specular,
            directional_lights: self.directional_lights.max(other.directional_lights),
            point_lights: self.point_lights.max(other.point_lights),
            spot_lights: self.spot_lights.max(other.spot_lights),
        }
    }

    /// The same terms with every light of `scene` (for comparing a specialization's terms
    /// on a scene with other lights).
    pub fn with_lights_of(self, scene: &Scene) -> Specialization {
        let lights = Specialization::for_scene(scene);
        Specialization {
            directional_lights: lights.directional_lights,
            point_lights: lights.point_lights,
            spot_lights: lights.spot_lights,
            ..self
        }
    }

    /// The WGSL override constants that select it.
    pub fn constants(self) -> [(&'static str, f64); 6] {
        let flag = |on: bool| if on { 1.0 } else { 0.0 };
        [
            ("USE_AMBIENT", flag(self.ambient)),
            ("USE_DIFFUSE", flag(self.diffuse)),
            ("USE_SPECULAR", flag(self.specular)),
            ("DIRECTIONAL_LIGHTS", f64::from(self.directional_lights)),
            ("POINT_LIGHTS", f64::from(self.point_lights)),
            ("SPOT_LIGHTS", f64::from(self.spot_lights)),
        ]
    }
}
