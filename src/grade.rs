//! Grading a user's vertex shader from its read-back per-vertex values: the probe scenes,
//! the comparison with the f64 equations and the diagnosis by the catalogue of mistakes.
//! Pure: the GPU work and the files are the application's.

use glam::DVec3;

use crate::gpu::VertexValues;
use crate::mesh::Mesh;
use crate::scene::{Rgb, Scene};
use crate::shading::{vertex_color, Mistake, MistakeSet, VertexInputs};

/// The tolerance never passes this, whatever the GPU's own error.
pub const TOLERANCE_CAP: f64 = 1e-4;
/// The tolerance is this many times the crate's own Gouraud error on the probes: f32
/// evaluation orders differ between shaders by a few ulps of the same terms, and a
/// mistaken shader's f32 path can be steeper than the equations' (pow at m = 60 of a dot
/// product with an unnormalized vector: 1.5e-5 measured on lavapipe, where the equations'
/// own error is 2.9e-6).
pub const TOLERANCE_MARGIN: f64 = 8.0;
/// The tolerance is at least this, so a GPU that happens to match f64 closely does not
/// fail a shader for evaluating in another order.
pub const TOLERANCE_FLOOR: f64 = 1e-6;

/// A scene a shader is graded on, and what it tells apart.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeScene {
    /// Short name.
    pub name: &'static str,
    /// What it changes and which mistakes that shows.
    pub why: &'static str,
    /// The scene.
    pub scene: Scene,
    /// Whether the verdict is taken on it. The non-uniform scale's is a note: the
    /// exercise's own advice for normals differs from `normalMatrix` there.
    pub in_verdict: bool,
}

/// The exercise's scene (or the user's) and the probes that tell mistakes apart that
/// coincide on it.
pub fn probe_scenes(base: &Scene) -> Vec<ProbeScene> {
    let probe = |name, why, edit: &dyn Fn(&mut Scene), in_verdict| {
        let mut scene = base.clone();
        edit(&mut scene);
        ProbeScene { name, why, scene, in_verdict }
    };
    vec![
        probe("scene", "the scene as given", &|_| {}, true),
        probe(
            "rotated",
            "the object turned about three axes: normals must turn with it (normalMatrix)",
            &|s| s.object.transform.rotation_deg = [25.0, 40.0, 10.0],
            true,
        ),
        probe(
            "scaled",
            "a uniform scale of 1.6: normalMatrix scales normals by 1/1.6, so an unnormalized normal shows",
            &|s| s.object.transform.scale = [1.6, 1.6, 1.6],
            true,
        ),
        probe(
            "camera",
            "the camera moved and turned: world and camera space differ, and v varies",
            &|s| {
                s.camera.eye = [1.8, 1.2, 2.6];
                s.camera.target = [0.1, -0.1, 0.0];
                s.camera.up = [0.1, 1.0, 0.0];
            },
            true,
        ),
        probe(
            "material",
            "another material and light: a colour in every channel, a light direction of length 1.8 from the front",
            &|s| {
                s.material.color = Rgb([0.8, 0.35, 0.2]);
                s.material.kd = 0.6;
                s.material.ks = 0.45;
                s.material.shininess = 12.0;
                s.ambient_light.color = Rgb([0.15, 0.1, 0.2]);
                s.directional_light.color = Rgb([1.0, 0.85, 0.7]);
                s.directional_light.direction = [0.6, 0.9, 1.4];
            },
            true,
        ),
        probe(
            "non-uniform",
            "a non-uniform scale (1, 1.6, 0.7): normalMatrix and modelViewMatrix differ for normals",
            &|s| s.object.transform.scale = [1.0, 1.6, 0.7],
            false,
        ),
    ]
}

/// The f64 colours of every vertex of `mesh` under `scene` with `mistakes`.
pub fn expected_colors(scene: &Scene, mesh: &Mesh, mistakes: MistakeSet) -> Vec<DVec3> {
    let inputs = VertexInputs::of(scene);
    mesh.positions
        .iter()
        .zip(&mesh.normals)
        .map(|(p, n)| {
            vertex_color(&inputs, DVec3::from_array(p.map(f64::from)), DVec3::from_array(n.map(f64::from)), mistakes).0
        })
        .collect()
}

/// How far a shader's colours lie from expected ones.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VertexError {
    /// The largest channel difference over all vertices (infinite where exactly one of
    /// the two is not finite).
    pub max: f64,
    /// The vertex where it is largest.
    pub worst_vertex: usize,
    /// Vertices off by more than the tolerance.
    pub over: usize,
}

/// One channel's difference, in units that f32 keeps equally well at any size: absolute up
/// to 1, beyond 1 relative and divided by 1 + log2 of the value. A GPU's pow(x, m) is
/// exp2(m · log2 x), whose error in the exponent grows with log2 of the result, and a
/// mistaken shader's colours reach 1e8 (an unnormalized v at m = 60) and beyond f32's
/// range. NaN or infinity against NaN or infinity is no difference (the same undefined pow,
/// the same overflow); a finite value against a non-finite one is infinitely far.
fn channel_difference(observed: f64, expected: f64) -> f64 {
    // Past f32's range the GPU's value is infinite: so is the f64 variant's, as f32 sees it.
    let expected = if expected.abs() > f64::from(f32::MAX) { expected * f64::INFINITY } else { expected };
    match (observed.is_finite(), expected.is_finite()) {
        (true, true) => {
            let size = expected.abs().max(1.0);
            (observed - expected).abs() / (size * (1.0 + size.log2()))
        }
        (false, false) => 0.0,
        _ => f64::INFINITY,
    }
}

/// Each vertex's largest channel difference.
pub fn vertex_differences(observed: &[VertexValues], expected: &[DVec3]) -> Vec<f64> {
    observed
        .iter()
        .zip(expected)
        .map(|(o, e)| (0..3).map(|c| channel_difference(f64::from(o.color[c]), e[c])).fold(0.0, f64::max))
        .collect()
}

/// The error of observed colours against expected ones under `tolerance`.
pub fn vertex_error(differences: &[f64], tolerance: f64) -> VertexError {
    let (worst_vertex, max) =
        differences.iter().copied().enumerate().fold((0, 0.0), |(k, m), (i, d)| if d > m { (i, d) } else { (k, m) });
    VertexError { max, worst_vertex, over: differences.iter().filter(|&&d| d > tolerance).count() }
}

/// A shader's values on one probe scene, and its expected colours.
pub struct Observed<'a> {
    /// The probe.
    pub probe: &'a ProbeScene,
    /// What the shader wrote at each vertex.
    pub values: &'a [VertexValues],
}

/// The smallest sets of catalogued mistakes that explain the shader's colours within
/// `tolerance` on every probe of the verdict: the empty set alone when it equals the
/// equations; several sets of one size when the probes cannot tell them apart; none when
/// nothing in the catalogue (up to pairs) explains it.
pub fn diagnose(observed: &[Observed], mesh: &Mesh, tolerance: f64) -> Vec<MistakeSet> {
    let explains = |set: MistakeSet| {
        observed.iter().filter(|o| o.probe.in_verdict).all(|o| {
            let expected = expected_colors(&o.probe.scene, mesh, set);
            vertex_error(&vertex_differences(o.values, &expected), tolerance).max <= tolerance
        })
    };
    let candidates = MistakeSet::up_to_pairs();
    for size in 0..=2 {
        let found: Vec<MistakeSet> = candidates.iter().copied().filter(|s| s.len() == size && explains(*s)).collect();
        if !found.is_empty() {
            return found;
        }
    }
    Vec::new()
}

/// What a shader's `gl_Position` is, against the exercise's transform.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PositionVerdict {
    /// `projectionMatrix * modelViewMatrix * vec4(position, 1.0)`.
    Correct,
    /// `modelViewMatrix * vec4(position, 1.0)`: the projection left out.
    ProjectionLeftOut,
    /// `projectionMatrix * vec4(position, 1.0)`: the model-view left out.
    ModelViewLeftOut,
    /// w is 0 (a direction, `vec4(position, 0.0)`): nothing can be drawn.
    WIsZero,
    /// Something else.
    Differs,
}

impl PositionVerdict {
    /// In words.
    pub fn describe(self) -> &'static str {
        match self {
            PositionVerdict::Correct => "gl_Position is projectionMatrix * modelViewMatrix * vec4(position, 1.0)",
            PositionVerdict::ProjectionLeftOut => "gl_Position leaves out projectionMatrix",
            PositionVerdict::ModelViewLeftOut => "gl_Position leaves out modelViewMatrix",
            PositionVerdict::WIsZero => "gl_Position has w = 0: write vec4(position, 1.0), not vec4(position, 0.0)",
            PositionVerdict::Differs => "gl_Position is not projectionMatrix * modelViewMatrix * vec4(position, 1.0)",
        }
    }
}

/// The largest difference of the shader's clip positions from the exercise's, relative to
/// each position's size, and what the positions are.
pub fn judge_positions(scene: &Scene, mesh: &Mesh, values: &[VertexValues]) -> (PositionVerdict, f64) {
    let inputs = VertexInputs::of(scene);
    let relative = |transform: &dyn Fn(DVec3) -> glam::DVec4| {
        mesh.positions
            .iter()
            .zip(values)
            .map(|(p, v)| {
                let expected = transform(DVec3::from_array(p.map(f64::from)));
                let observed = glam::DVec4::from_array(v.clip.map(f64::from));
                let d = (observed - expected).abs().max_element();
                if d.is_nan() {
                    f64::INFINITY
                } else {
                    d / expected.abs().max_element().max(1.0)
                }
            })
            .fold(0.0, f64::max)
    };
    // f32 matrices against f64: a few ulps of the largest coordinate.
    const CLOSE: f64 = 1e-4;
    let exercise = relative(&|p| inputs.clip_position(p));
    if exercise <= CLOSE {
        return (PositionVerdict::Correct, exercise);
    }
    if values.iter().all(|v| v.clip[3] == 0.0) {
        return (PositionVerdict::WIsZero, exercise);
    }
    if relative(&|p| inputs.model_view * p.extend(1.0)) <= CLOSE {
        return (PositionVerdict::ProjectionLeftOut, exercise);
    }
    if relative(&|p| inputs.projection * p.extend(1.0)) <= CLOSE {
        return (PositionVerdict::ModelViewLeftOut, exercise);
    }
    (PositionVerdict::Differs, exercise)
}

/// The names of a set's mistakes, joined.
pub fn set_names(set: MistakeSet) -> Vec<String> {
    set.iter().map(Mistake::name).collect()
}
