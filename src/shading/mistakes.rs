//! The mistakes students make in the exercise's vertex shader, each an f64 variant of
//! equations (1)–(4) at a vertex: the catalogue a user's per-vertex colours are explained
//! by. [`vertex_color`] with no mistakes is [`shade`](super::shade) at a vertex.

use glam::{DMat3, DMat4, DVec3, DVec4};
use serde::{Deserialize, Serialize};

use super::{punctual, unit, LightingParams};
use crate::scene::Scene;

/// One catalogued mistake.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mistake {
    /// `n = normalMatrix * normal`, not normalized.
    NormalNotNormalized,
    /// `n = normalize(normal)`: the object-space normal, no `normalMatrix`.
    NormalWithoutNormalMatrix,
    /// `n = normalize((modelViewMatrix * vec4(normal, 1.0)).xyz)`: w = 1 adds the translation.
    NormalAsPoint,
    /// `l = uLightDirection`, not normalized.
    LightNotNormalized,
    /// `l = -normalize(uLightDirection)`: pointing from the light.
    LightNegated,
    /// `l = normalize(mat3(viewMatrix) * uLightDirection)`: taken as world space.
    LightInWorldSpace,
    /// `v = normalize(p)`: toward the surface, not the camera.
    ViewFromCamera,
    /// `v = -p`, not normalized.
    ViewNotNormalized,
    /// `v = (0, 0, 1)`: the viewer at infinity.
    ViewConstant,
    /// `r = reflect(l, n)` instead of `reflect(-l, n)`.
    ReflectWrongSign,
    /// `r` not normalized: harmless while n and l are unit (|2(n·l)n − l| = 1).
    ReflectionNotNormalized,
    /// `n·l` without `max(0, ·)`.
    DiffuseUnclamped,
    /// `pow(r·v, m)` without `max(0, ·)`: GLSL's pow of a negative base is undefined.
    SpecularUnclamped,
    /// Specular only where `n·l > 0`.
    SpecularGated,
    /// Specular multiplied by the material colour.
    SpecularTinted,
    /// Diffuse without the material colour (equation (2) read literally).
    DiffuseUntinted,
    /// Ambient multiplied by the material colour.
    AmbientTinted,
    /// `max(0, r·v) * m` instead of `max(0, r·v)^m`.
    ShininessMultiplied,
}

/// Which step of the equations a mistake changes: two mistakes of one step do not combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Step {
    NormalSpace,
    NormalLength,
    LightSpace,
    LightSign,
    LightLength,
    View,
    ViewLength,
    ReflectSign,
    ReflectLength,
    DiffuseClamp,
    SpecularClamp,
    SpecularGate,
    SpecularTint,
    DiffuseTint,
    AmbientTint,
    Shininess,
}

impl Mistake {
    /// The catalogue, in the order the equations meet them.
    pub const ALL: [Mistake; 18] = [
        Mistake::NormalNotNormalized,
        Mistake::NormalWithoutNormalMatrix,
        Mistake::NormalAsPoint,
        Mistake::LightNotNormalized,
        Mistake::LightNegated,
        Mistake::LightInWorldSpace,
        Mistake::ViewFromCamera,
        Mistake::ViewNotNormalized,
        Mistake::ViewConstant,
        Mistake::ReflectWrongSign,
        Mistake::ReflectionNotNormalized,
        Mistake::DiffuseUnclamped,
        Mistake::SpecularUnclamped,
        Mistake::SpecularGated,
        Mistake::SpecularTinted,
        Mistake::DiffuseUntinted,
        Mistake::AmbientTinted,
        Mistake::ShininessMultiplied,
    ];

    fn step(self) -> Step {
        match self {
            Mistake::NormalNotNormalized => Step::NormalLength,
            Mistake::NormalWithoutNormalMatrix | Mistake::NormalAsPoint => Step::NormalSpace,
            Mistake::LightNotNormalized => Step::LightLength,
            Mistake::LightNegated => Step::LightSign,
            Mistake::LightInWorldSpace => Step::LightSpace,
            Mistake::ViewFromCamera | Mistake::ViewConstant => Step::View,
            Mistake::ViewNotNormalized => Step::ViewLength,
            Mistake::ReflectWrongSign => Step::ReflectSign,
            Mistake::ReflectionNotNormalized => Step::ReflectLength,
            Mistake::DiffuseUnclamped => Step::DiffuseClamp,
            Mistake::SpecularUnclamped => Step::SpecularClamp,
            Mistake::SpecularGated => Step::SpecularGate,
            Mistake::SpecularTinted => Step::SpecularTint,
            Mistake::DiffuseUntinted => Step::DiffuseTint,
            Mistake::AmbientTinted => Step::AmbientTint,
            Mistake::ShininessMultiplied => Step::Shininess,
        }
    }

    /// Its JSON name.
    pub fn name(self) -> String {
        serde_json::to_value(self).ok().and_then(|v| v.as_str().map(str::to_owned)).unwrap_or_default()
    }

    /// Names a line making it uses (GLSL's and WGSL's), to point at the line it most
    /// likely lives on.
    pub fn hints(self) -> &'static [&'static str] {
        match self {
            Mistake::NormalNotNormalized | Mistake::NormalWithoutNormalMatrix | Mistake::NormalAsPoint => {
                &["normalMatrix", "normal_matrix", "normal)"]
            }
            Mistake::LightNotNormalized | Mistake::LightNegated | Mistake::LightInWorldSpace => {
                &["uLightDirection", "light_direction"]
            }
            Mistake::ViewFromCamera | Mistake::ViewNotNormalized | Mistake::ViewConstant => &[" v =", " v="],
            Mistake::ReflectWrongSign | Mistake::ReflectionNotNormalized => &["reflect"],
            Mistake::DiffuseUnclamped | Mistake::SpecularGated => &["dot(n, l)", "dot(l, n)"],
            Mistake::SpecularUnclamped => &["dot(r, v)", "dot(v, r)"],
            Mistake::SpecularTinted => &["uKs", "scene.ks"],
            Mistake::DiffuseUntinted => &["uKd", "scene.kd"],
            Mistake::AmbientTinted => &["uLightAmbientColor", "light_ambient_color"],
            Mistake::ShininessMultiplied => &["uShininess", "shininess"],
        }
    }

    /// What it is, as the shader would read.
    pub fn describe(self) -> &'static str {
        match self {
            Mistake::NormalNotNormalized => "the normal is not normalized after `normalMatrix * normal`",
            Mistake::NormalWithoutNormalMatrix => {
                "the normal is used in object space: it does not go through `normalMatrix`"
            }
            Mistake::NormalAsPoint => {
                "the normal goes through `modelViewMatrix` as a point (`vec4(normal, 1.0)`): w must be 0"
            }
            Mistake::LightNotNormalized => "`uLightDirection` is not normalized",
            Mistake::LightNegated => "`l` points from the light: it is `-uLightDirection`, not `uLightDirection`",
            Mistake::LightInWorldSpace => {
                "`uLightDirection` is taken as world space (multiplied by `viewMatrix`): it is already camera space"
            }
            Mistake::ViewFromCamera => "`v` is `normalize(p)`: the vector toward the camera is `-p`",
            Mistake::ViewNotNormalized => "`v = -p` is not normalized",
            Mistake::ViewConstant => "`v` is the constant (0, 0, 1), not the direction from the vertex to the camera",
            Mistake::ReflectWrongSign => "`reflect(l, n)` where the reflection of the light is `reflect(-l, n)`",
            Mistake::ReflectionNotNormalized => "`r` is not normalized",
            Mistake::DiffuseUnclamped => "`n·l` has no `max(0.0, ·)`: faces turned away get negative light",
            Mistake::SpecularUnclamped => "`r·v` has no `max(0.0, ·)` before `pow`",
            Mistake::SpecularGated => "the specular term is gated by `n·l > 0`, which the exercise does not do",
            Mistake::SpecularTinted => "the specular term is multiplied by `uMaterialColor`",
            Mistake::DiffuseUntinted => "the diffuse term lacks `uMaterialColor`",
            Mistake::AmbientTinted => "the ambient term is multiplied by `uMaterialColor`",
            Mistake::ShininessMultiplied => "`uShininess` multiplies `r·v` instead of being its exponent (`pow`)",
        }
    }
}

/// A set of mistakes made together, at most one per step of the equations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub struct MistakeSet(u32);

impl MistakeSet {
    /// No mistake: the exercise's equations.
    pub const NONE: MistakeSet = MistakeSet(0);

    /// The set of `mistakes`, or none where two change one step.
    pub fn of(mistakes: &[Mistake]) -> Option<MistakeSet> {
        let mut set = MistakeSet::NONE;
        for &m in mistakes {
            if set.iter().any(|other| other.step() == m.step()) {
                return None;
            }
            set.0 |= 1 << m as u32;
        }
        Some(set)
    }

    /// Whether it holds `mistake`.
    pub fn has(self, mistake: Mistake) -> bool {
        self.0 & (1 << mistake as u32) != 0
    }

    /// Its mistakes, in catalogue order.
    pub fn iter(self) -> impl Iterator<Item = Mistake> {
        Mistake::ALL.into_iter().filter(move |&m| self.has(m))
    }

    /// How many.
    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    /// Whether it is [`MistakeSet::NONE`].
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Every set of at most two mistakes, the empty one first.
    pub fn up_to_pairs() -> Vec<MistakeSet> {
        let mut sets = vec![MistakeSet::NONE];
        sets.extend(Mistake::ALL.iter().filter_map(|&m| MistakeSet::of(&[m])));
        for (i, &a) in Mistake::ALL.iter().enumerate() {
            sets.extend(Mistake::ALL[i + 1..].iter().filter_map(|&b| MistakeSet::of(&[a, b])));
        }
        sets
    }
}

/// A scene's uniforms in f64, as a vertex shader sees them.
#[derive(Debug, Clone, PartialEq)]
pub struct VertexInputs {
    /// `modelViewMatrix`.
    pub model_view: DMat4,
    /// `normalMatrix`.
    pub normal_matrix: DMat3,
    /// `viewMatrix`.
    pub view: DMat4,
    /// `projectionMatrix`.
    pub projection: DMat4,
    /// The material and lights.
    pub params: LightingParams,
}

impl VertexInputs {
    /// The scene's.
    pub fn of(scene: &Scene) -> VertexInputs {
        VertexInputs {
            model_view: scene.model_view_matrix(),
            normal_matrix: scene.normal_matrix(),
            view: scene.view_matrix(),
            projection: scene.projection_matrix(),
            params: LightingParams::from_scene(scene),
        }
    }

    /// `projectionMatrix * modelViewMatrix * vec4(position, 1.0)`: the exercise's
    /// `gl_Position`.
    pub fn clip_position(&self, position: DVec3) -> DVec4 {
        self.projection * self.model_view * position.extend(1.0)
    }
}

/// The colour a vertex shader with `mistakes` computes at one vertex (object-space
/// position and normal), with its factors (diffuse, specular, n·l) for the lit render.
/// The scene's other lights are added as the crate's equations add them.
pub fn vertex_color(inputs: &VertexInputs, position: DVec3, normal: DVec3, mistakes: MistakeSet) -> (DVec3, [f64; 3]) {
    let params = &inputs.params;
    let p = (inputs.model_view * position.extend(1.0)).truncate();
    let transformed = if mistakes.has(Mistake::NormalWithoutNormalMatrix) {
        normal
    } else if mistakes.has(Mistake::NormalAsPoint) {
        (inputs.model_view * normal.extend(1.0)).truncate()
    } else {
        inputs.normal_matrix * normal
    };
    let n = if mistakes.has(Mistake::NormalNotNormalized) { transformed } else { unit(transformed) };
    let mut l = params.light_direction;
    if mistakes.has(Mistake::LightInWorldSpace) {
        l = (inputs.view * l.extend(0.0)).truncate();
    }
    if !mistakes.has(Mistake::LightNotNormalized) {
        l = unit(l);
    }
    if mistakes.has(Mistake::LightNegated) {
        l = -l;
    }
    let v = if mistakes.has(Mistake::ViewConstant) {
        DVec3::Z
    } else {
        let toward = if mistakes.has(Mistake::ViewFromCamera) { p } else { -p };
        if mistakes.has(Mistake::ViewNotNormalized) {
            toward
        } else {
            unit(toward)
        }
    };
    let n_dot_l = n.dot(l);
    // reflect(-l, n) = 2(n·l)n − l; reflect(l, n) is its negation.
    let reflected = 2.0 * n_dot_l * n - l;
    let reflected = if mistakes.has(Mistake::ReflectWrongSign) { -reflected } else { reflected };
    let r = if mistakes.has(Mistake::ReflectionNotNormalized) { reflected } else { unit(reflected) };
    let diffuse = if mistakes.has(Mistake::DiffuseUnclamped) { n_dot_l } else { n_dot_l.max(0.0) };
    let r_dot_v = r.dot(v);
    let base = if mistakes.has(Mistake::SpecularUnclamped) { r_dot_v } else { r_dot_v.max(0.0) };
    let mut specular = if mistakes.has(Mistake::ShininessMultiplied) {
        base * params.shininess
    } else if base < 0.0 {
        // A GPU's pow(x, y) is exp2(y · log2(x)): NaN for a negative base.
        f64::NAN
    } else {
        base.powf(params.shininess)
    };
    if mistakes.has(Mistake::SpecularGated) && n_dot_l <= 0.0 {
        specular = 0.0;
    }
    let ambient = if mistakes.has(Mistake::AmbientTinted) {
        params.ambient_color * params.material_color
    } else {
        params.ambient_color
    };
    let diffuse_color = if mistakes.has(Mistake::DiffuseUntinted) {
        params.light_color
    } else {
        params.light_color * params.material_color
    };
    let specular_color = if mistakes.has(Mistake::SpecularTinted) {
        params.light_color * params.material_color
    } else {
        params.light_color
    };
    let mut color = ambient + diffuse * params.kd * diffuse_color + specular * params.ks * specular_color;
    // The other lights as the crate's equations add them, at the correct n and v.
    let (n_true, v_true) = (unit(inputs.normal_matrix * normal), unit(-p));
    for light in &params.lights {
        color += punctual(params, light, p, n_true, v_true);
    }
    (color, [diffuse, specular, n_dot_l])
}
