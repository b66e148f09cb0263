//! Numerical stability of the lighting function at the extremes: the GPU probe against
//! the f64 reference on a matrix of hard inputs.

use glam::{DVec3, Vec3};

use crate::gpu::{AdapterReport, GpuError, Probe, ProbeInput, ProbeOutput};
use crate::report::{StabilityCase, StabilityReport, STABILITY_SCHEMA};
use crate::scene::{DirectionalSpec, Light, PointSpec, Rgb, Scene, SpotSpec};
use crate::shading::{shade, LightingParams, PunctualLight, Specialization};
use crate::uniforms::SceneUniforms;

/// A case of the extremes matrix before it runs.
pub struct Extreme {
    /// Short name.
    pub name: String,
    /// What it exercises.
    pub what: String,
    /// The scene whose uniforms the probe evaluates.
    pub scene: Scene,
    /// (camera-space position, normal of any length) per probed input.
    pub inputs: Vec<(DVec3, DVec3)>,
    /// The bound the report holds every error of the case to.
    pub tolerance: f64,
}

/// Direction at `angle` radians from +z towards +x.
fn tilted(angle: f64) -> DVec3 {
    DVec3::new(angle.sin(), 0.0, angle.cos())
}

/// The view distance of every probe point: v = unit(−position).
const DISTANCE: f64 = 3.0;

/// r·v offsets from 1 probed at each shininess: from exact reflection to a right angle.
const BELOW_ONE: [f64; 11] = [0.0, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 0.1, 0.5, 1.0, 1.5];

fn base() -> Scene {
    let mut scene = Scene::default();
    // 30° from the normal: a highlight the viewer can move through.
    scene.directional_light.direction = tilted(30f64.to_radians()).to_array();
    scene
}

/// The bound for a shininess m: r·v carries a few f32 ulps of rounding (2^-24 each just
/// below 1), and x^m multiplies an absolute error δ in x by m·x^(m−1) ≤ m; so 8 ulps times
/// m, plus 2e-6 for rounding the colour sum.
fn specular_tolerance(m: f64) -> f64 {
    2e-6 + 2f64.powi(-21) * m.max(1.0)
}

/// Points whose view vector makes r·v = 1 − e for each e of [`BELOW_ONE`], with n = +z
/// and the base light, whose reflection r lies 30° to the other side of the normal.
fn around_reflection() -> Vec<(DVec3, DVec3)> {
    let r = tilted(-30f64.to_radians());
    BELOW_ONE
        .iter()
        .map(|&e| {
            let delta = (1.0 - e).clamp(-1.0, 1.0).acos();
            let v = DVec3::new(r.x * delta.cos() - r.z * delta.sin(), 0.0, r.x * delta.sin() + r.z * delta.cos());
            (-DISTANCE * v, DVec3::Z)
        })
        .collect()
}

/// The extremes matrix, in report order.
pub fn extremes() -> Vec<Extreme> {
    [shininess_specs(), angle_specs(), term_specs(), degenerate_specs(), light_specs()].into_iter().flatten().collect()
}

/// Relative rounding allowed where the other lights scale colours far from 1 (1/d² up to
/// 1e4, intensities to 1e6): a hundred f32 ulps of the largest colour.
const LIGHT_RELATIVE: f64 = 1e-5;

/// The base scene lit only by `lights` (the exercise's lights black), and its points: on the
/// plane z = −3 of camera space facing the viewer, at x = the given offsets.
fn lit(lights: Vec<Light>, offsets: &[f64]) -> (Scene, Vec<(DVec3, DVec3)>) {
    let mut scene = base();
    scene.directional_light.color = Rgb([0.0; 3]);
    scene.ambient_light.color = Rgb([0.0; 3]);
    scene.lights = lights;
    (scene, offsets.iter().map(|&x| (DVec3::new(x, 0.0, -DISTANCE), DVec3::Z)).collect())
}

fn point_at(position: [f64; 3], intensity: f64, range: Option<f64>) -> Light {
    Light::Point(PointSpec { position, intensity, range, ..PointSpec::default() })
}

fn spot_at(position: [f64; 3], direction: [f64; 3], inner: f64, outer: f64) -> Light {
    Light::Spot(SpotSpec { position, direction, inner_cone_deg: inner, outer_cone_deg: outer, ..SpotSpec::default() })
}

/// A light case: its tolerance is the largest of `floor` and [`LIGHT_RELATIVE`] of the
/// largest colour channel the f64 reference gives on its inputs.
fn light_case(name: &str, what: &str, (scene, inputs): (Scene, Vec<(DVec3, DVec3)>), floor: f64) -> Extreme {
    let params = LightingParams::from_scene(&scene);
    let peak = inputs.iter().map(|&(p, n)| shade(&params, p, n).color.max_element()).fold(0.0, f64::max);
    Extreme { name: name.into(), what: what.into(), scene, inputs, tolerance: floor.max(LIGHT_RELATIVE * peak) }
}

/// The other lights at their extremes: a point light on and inside the surface, ranges
/// tiny and huge, intensities 0 and 1e6, a hard cone edge, a spot pointing away, 8 at once.
fn light_specs() -> Vec<Extreme> {
    let near = [0.0, 1e-6, 1e-3, 1e-2, 0.1, 1.0];
    let surface = -DISTANCE;
    let base_tolerance = specular_tolerance(60.0);
    // A hard edge divides by the floor 1e-3: f32's rounding of cos θ and of the cone's
    // cosines (about 6e-8 each) becomes up to 1.2e-4 in t and 2.4e-4 in t², times the light.
    // The spot is 1 above the surface: a point at x sees it at atan(x) from its axis.
    let edge = [29.9f64, 29.99, 30.0, 30.01, 30.1].map(|a: f64| a.to_radians().tan());
    vec![
        light_case(
            "point on the surface",
            "point lights on the surface (d = 0 at the first point) and 1e-3 above it: d from 0 to 1, \
             1/max(d², 1e-4) up to 1e4",
            lit(vec![point_at([0.0, 0.0, surface], 1.0, None), point_at([0.0, 0.0, surface + 1e-3], 1.0, None)], &near),
            base_tolerance,
        ),
        light_case(
            "point inside the object",
            "a point light 0.5 behind the surface: n·l < 0, nothing lit",
            lit(vec![point_at([0.0, 0.0, surface - 0.5], 1.0, None)], &near),
            base_tolerance,
        ),
        light_case(
            "range tiny and huge",
            "ranges 1e-30, 1e-6 (nothing lit) and 1e30 (window 1, (d/range)⁴ underflows)",
            lit(
                vec![
                    point_at([0.0, 0.0, surface + 1.0], 1.0, Some(1e-30)),
                    point_at([0.0, 0.0, surface + 1.0], 1.0, Some(1e-6)),
                    point_at([0.0, 0.0, surface + 1.0], 1.0, Some(1e30)),
                ],
                &near,
            ),
            base_tolerance,
        ),
        light_case(
            "intensity 0",
            "a point light of intensity 0 at 1: nothing lit",
            lit(vec![point_at([0.0, 0.0, surface + 1.0], 0.0, None)], &near),
            base_tolerance,
        ),
        light_case(
            "intensity 1e6",
            "a point light of intensity 1e6 at 1: colours to 1e6",
            lit(vec![point_at([0.0, 0.0, surface + 1.0], 1e6, None)], &near),
            base_tolerance,
        ),
        light_case(
            "hard cone edge",
            "a spot with inner 30° and outer 30.000001° (cos inner − cos outer under the 1e-3 floor), points across \
             the edge",
            lit(vec![spot_at([0.0, 0.0, surface + 1.0], [0.0, 0.0, -1.0], 30.0, 30.000001)], &edge),
            5e-4,
        ),
        light_case(
            "spot pointing away",
            "a spot 1 in front of the surface pointing away from it: nothing lit",
            lit(vec![spot_at([0.0, 0.0, surface + 1.0], [0.0, 0.0, 1.0], 10.0, 30.0)], &near),
            base_tolerance,
        ),
        light_case(
            "8 lights at once",
            "2 directional, 3 point and 3 spot lights summed",
            lit(
                vec![
                    Light::Directional(DirectionalSpec { direction: [0.3, 0.0, -1.0], ..DirectionalSpec::default() }),
                    Light::Directional(DirectionalSpec { direction: [-0.2, 0.4, -1.0], ..DirectionalSpec::default() }),
                    point_at([0.3, 0.0, surface + 0.5], 0.2, None),
                    point_at([-0.4, 0.2, surface + 0.8], 0.3, Some(2.0)),
                    point_at([0.0, -0.5, surface + 0.3], 0.1, None),
                    spot_at([0.0, 0.0, surface + 1.0], [0.0, 0.0, -1.0], 10.0, 40.0),
                    spot_at([0.5, 0.0, surface + 1.0], [-0.3, 0.0, -1.0], 20.0, 25.0),
                    spot_at([-0.5, 0.3, surface + 2.0], [0.2, -0.1, -1.0], 0.0, 15.0),
                ],
                &near,
            ),
            base_tolerance,
        ),
    ]
}

/// A scene's parameters as the GPU gets them, the uniforms' f32 values widened: the
/// reference then differs from the GPU by the GPU's arithmetic alone, not by the rounding
/// of its inputs (which a light 1e-3 from the surface amplifies by 1/d).
pub fn probed_params(scene: &Scene) -> LightingParams {
    let uniforms = SceneUniforms::from_scene(scene);
    let mut params = LightingParams::from_scene(scene);
    params.light_direction = DVec3::from(uniforms.light_direction.map(f64::from));
    params.shininess = f64::from(uniforms.shininess);
    params.kd = f64::from(uniforms.kd);
    params.ks = f64::from(uniforms.ks);
    params.material_color = DVec3::from(uniforms.material_color.map(f64::from));
    params.ambient_color = DVec3::from(uniforms.light_ambient_color.map(f64::from));
    params.light_color = DVec3::from(uniforms.light_color.map(f64::from));
    params.lights = lights_as_uniforms(&uniforms, &params.lights);
    params
}

/// The scene's other lights as the GPU gets them: the uniforms' f32 values, widened.
fn lights_as_uniforms(uniforms: &SceneUniforms, lights: &[PunctualLight]) -> Vec<PunctualLight> {
    let widen = |v: [f32; 3]| Vec3::from_array(v).as_dvec3();
    lights
        .iter()
        .zip(&uniforms.lights)
        .map(|(light, u)| PunctualLight {
            kind: light.kind,
            position: widen(u.position),
            direction: widen(u.direction),
            radiance: widen(u.radiance),
            range: (u.range > 0.0).then_some(f64::from(u.range)),
            cos_inner: f64::from(u.cos_inner),
            cos_outer: f64::from(u.cos_outer),
        })
        .collect()
}

/// Shininess from 0 to 1e6, around the exact reflection.
fn shininess_specs() -> Vec<Extreme> {
    let mut out = Vec::new();
    for m in [0.0, 1e-3, 1.0, 60.0, 1e3, 1e4, 1e5, 1e6] {
        let mut scene = base();
        scene.material.shininess = m;
        let inputs = around_reflection();
        out.push(Extreme {
            name: format!("shininess {m:e}"),
            what: format!("m = {m}, r·v from 1 down to −0.5, including 1 − 1e-7"),
            scene,
            inputs,
            tolerance: specular_tolerance(m),
        });
    }
    out
}

/// Angles at the edges: n·l through 0, a grazing view, the light along the view.
fn angle_specs() -> Vec<Extreme> {
    let mut out = Vec::new();
    let n = DVec3::Z;
    let c_values = [1.0, 0.5, 1e-3, 0.0, -1e-3, -1.0];
    let mut inputs = Vec::new();
    for c in c_values {
        // The normal at acos(c) from the light (which is 30° from +z); the view is head-on.
        let angle = 30f64.to_radians() - f64::acos(c);
        inputs.push((DVec3::new(0.0, 0.0, -DISTANCE), tilted(angle)));
    }
    out.push(Extreme {
        name: "n·l".into(),
        what: "n·l = 1, 0.5, 1e-3, 0, −1e-3, −1".into(),
        scene: base(),
        inputs,
        tolerance: specular_tolerance(60.0),
    });
    out.push(Extreme {
        name: "grazing view".into(),
        what: "v at 89.9° to 90° from n".into(),
        scene: base(),
        inputs: [89.9, 89.99, 89.999, 90.0].iter().map(|&a: &f64| (-DISTANCE * tilted(a.to_radians()), n)).collect(),
        tolerance: specular_tolerance(60.0),
    });
    let mut parallel = base();
    parallel.directional_light.direction = [0.0, 0.0, 1.0];
    out.push(Extreme {
        name: "light along the view".into(),
        what: "l = v = +z, normals tilted 0° to 80°".into(),
        scene: parallel,
        inputs: [0.0, 1e-4, 0.01, 10.0, 45.0, 80.0]
            .iter()
            .map(|&a: &f64| (DVec3::new(0.0, 0.0, -DISTANCE), tilted(a.to_radians())))
            .collect(),
        tolerance: specular_tolerance(60.0),
    });
    out
}

/// Terms switched off: a black light, no diffuse or specular.
fn term_specs() -> Vec<Extreme> {
    let mut out = Vec::new();
    let mut black = base();
    black.directional_light.color = Rgb([0.0; 3]);
    out.push(Extreme {
        name: "black light".into(),
        what: "uLightColor = 0: only the ambient term remains".into(),
        scene: black,
        inputs: around_reflection(),
        tolerance: specular_tolerance(60.0),
    });
    let mut dark = base();
    dark.material.kd = 0.0;
    dark.material.ks = 0.0;
    out.push(Extreme {
        name: "kd = ks = 0".into(),
        what: "no diffuse and no specular contribution".into(),
        scene: dark,
        inputs: around_reflection(),
        tolerance: specular_tolerance(60.0),
    });
    out
}

/// Degenerate inputs: normals of extreme or zero length, 0^0.
fn degenerate_specs() -> Vec<Extreme> {
    let mut out = Vec::new();
    let n = DVec3::Z;
    out.push(Extreme {
        name: "unnormalized normals".into(),
        what: "normals of length 1e-20, 1e-3, 1e3 and 1e20".into(),
        scene: base(),
        inputs: [1e-20, 1e-3, 1e3, 1e20].iter().map(|&s| (DVec3::new(0.0, 0.0, -DISTANCE), s * tilted(0.3))).collect(),
        tolerance: specular_tolerance(60.0),
    });
    out.push(Extreme {
        name: "denormal-length normals".into(),
        what: "normals of length 1e-39 and 1e-45 (subnormal f32) and 0: the zero vector, no NaN".into(),
        scene: base(),
        inputs: [1e-39, 1e-45, 0.0].iter().map(|&s| (DVec3::new(0.0, 0.0, -DISTANCE), s * DVec3::X)).collect(),
        tolerance: specular_tolerance(60.0),
    });
    let mut zero = base();
    zero.material.shininess = 0.0;
    out.push(Extreme {
        name: "pow(0, 0)".into(),
        what: "m = 0 with r·v ≤ 0: max(0, r·v)^0 is defined as 1".into(),
        scene: zero,
        inputs: [90.0, 120.0, 180.0]
            .iter()
            .map(|&a: &f64| (-DISTANCE * tilted(-30f64.to_radians() + a.to_radians()), n))
            .collect(),
        tolerance: specular_tolerance(0.0),
    });
    out
}

/// Runs the extremes matrix on the probe.
pub fn stability(probe: &Probe, adapter: &AdapterReport) -> Result<StabilityReport, GpuError> {
    let mut cases = Vec::new();
    for spec in extremes() {
        let uniforms = SceneUniforms::from_scene(&spec.scene);
        let inputs: Vec<ProbeInput> = spec.inputs.iter().map(|&(p, n)| ProbeInput::at(p, n)).collect();
        let specialization = Specialization::GENERAL.with_lights_of(&spec.scene);
        let outputs = probe.run_specialized(&uniforms, specialization, &inputs)?;
        cases.push(judge(spec, &inputs, &outputs));
    }
    Ok(StabilityReport { schema: STABILITY_SCHEMA.to_owned(), adapter: adapter.clone(), cases })
}

/// One case's verdict from what the probe gave for its inputs: the largest error of each
/// quantity against the f64 reference on the same f32 inputs (a NaN counts as infinite),
/// passed when every output is finite and every error within the case's tolerance.
fn judge(spec: Extreme, inputs: &[ProbeInput], outputs: &[ProbeOutput]) -> StabilityCase {
    let params = probed_params(&spec.scene);
    let mut errors = [0f64; 4];
    let mut finite = true;
    for (input, out) in inputs.iter().zip(outputs) {
        let widen = |v: [f32; 4]| Vec3::new(v[0], v[1], v[2]).as_dvec3();
        let s = shade(&params, widen(input.position), widen(input.normal));
        let ProbeOutput { color_diffuse: c, specular_n_dot_l: t } = *out;
        finite &= c.iter().chain(&t).all(|v| v.is_finite());
        // f64::max passes over a NaN: it is made infinite before any maximum is taken.
        let gap = |got: f32, want: f64| {
            let e = (f64::from(got) - want).abs();
            if e.is_nan() {
                f64::INFINITY
            } else {
                e
            }
        };
        let color = (0..3).map(|k| gap(c[k], s.color[k])).fold(0.0, f64::max);
        let values = [color, gap(c[3], s.diffuse), gap(t[0], s.specular), gap(t[1], s.n_dot_l)];
        for (e, v) in errors.iter_mut().zip(values) {
            *e = e.max(v);
        }
    }
    let passed = finite && errors.iter().all(|&e| e <= spec.tolerance);
    StabilityCase {
        name: spec.name,
        what: spec.what,
        inputs: inputs.len() as u32,
        color_error: errors[0],
        diffuse_error: errors[1],
        specular_error: errors[2],
        n_dot_l_error: errors[3],
        tolerance: spec.tolerance,
        finite,
        passed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A case of one input whose reference is known exactly: head-on, the light along the
    /// view and the normal, so n·l = r·v = 1, diffuse = specular = 1 and each channel is
    /// ambient + kd·light·material + ks·light (the scene's defaults, in f32 as the GPU has them).
    fn head_on() -> (Extreme, ProbeInput, ProbeOutput) {
        let mut scene = Scene::default();
        scene.directional_light.direction = [0.0, 0.0, 1.0];
        let u = SceneUniforms::from_scene(&scene);
        let channel = |k: usize| {
            u.light_ambient_color[k] + u.kd * u.light_color[k] * u.material_color[k] + u.ks * u.light_color[k]
        };
        let out = ProbeOutput {
            color_diffuse: [channel(0), channel(1), channel(2), 1.0],
            specular_n_dot_l: [1.0, 1.0, 0.0, 0.0],
        };
        let input = ProbeInput { position: [0.0, 0.0, -3.0, 1.0], normal: [0.0, 0.0, 1.0, 0.0] };
        let spec = Extreme { name: "head on".into(), what: "n = l = v".into(), scene, inputs: vec![], tolerance: 1e-3 };
        (spec, input, out)
    }

    fn judged(change: impl Fn(&mut ProbeOutput)) -> StabilityCase {
        let (spec, input, mut out) = head_on();
        change(&mut out);
        judge(spec, &[input], &[out])
    }

    #[test]
    fn each_error_is_how_far_its_own_output_is_from_the_reference() {
        let exact = judged(|_| {});
        assert!(exact.passed && exact.finite, "{exact:?}");
        // The f32 sum of three terms against f64: a few ulps of a colour near 1.
        assert!(exact.color_error < 1e-6, "{exact:?}");
        assert_eq!([exact.diffuse_error, exact.specular_error, exact.n_dot_l_error], [0.0; 3]);
        // Each output moved by a power of two, exact in f32 and f64: that error alone.
        let moved = |k: usize, by: f32| {
            judged(move |o| if k < 4 { o.color_diffuse[k] += by } else { o.specular_n_dot_l[k - 4] += by })
        };
        for k in 0..3 {
            let c = moved(k, -2f32.powi(-12));
            assert!((c.color_error - 2f64.powi(-12)).abs() < 1e-6, "channel {k}: {c:?}");
            assert_eq!([c.diffuse_error, c.specular_error, c.n_dot_l_error], [0.0; 3]);
        }
        let quantities = |c: &StabilityCase| [c.diffuse_error, c.specular_error, c.n_dot_l_error];
        for (k, at) in [(3, 0), (4, 1), (5, 2)] {
            let mut expected = [0.0; 3];
            expected[at] = 2f64.powi(-11);
            assert_eq!(quantities(&moved(k, -2f32.powi(-11))), expected, "output {k}");
            assert_eq!(quantities(&moved(k, 2f32.powi(-11))), expected, "output {k}");
        }
    }

    #[test]
    fn a_case_passes_at_its_tolerance_and_fails_past_it_or_on_a_non_finite_output() {
        // 2^-10 is just under the tolerance 1e-3 and 2^-9 over it.
        let under = judged(|o| o.specular_n_dot_l[0] -= 2f32.powi(-10));
        assert!(under.passed, "{under:?}");
        let over = judged(|o| o.specular_n_dot_l[0] -= 2f32.powi(-9));
        assert!(!over.passed && over.finite, "{over:?}");
        let (mut spec, input, out) = head_on();
        spec.tolerance = 0.0;
        let exact_tolerance = judge(spec, &[input], &[ProbeOutput { specular_n_dot_l: [1.0, 1.0, 0.0, 0.0], ..out }]);
        assert_eq!(exact_tolerance.specular_error, 0.0);
        // The colour's few ulps exceed a tolerance of 0; the specular alone is at it.
        assert!(!exact_tolerance.passed);
        for bad in [f32::NAN, f32::INFINITY] {
            let c = judged(|o| o.specular_n_dot_l[2] = bad);
            assert!(!c.finite && !c.passed, "{bad}: {c:?}");
            let c = judged(|o| o.specular_n_dot_l[1] = bad);
            assert!(!c.finite && !c.passed && c.n_dot_l_error == f64::INFINITY, "{bad}: {c:?}");
        }
        // One bad input of two spoils the case; the good one does not mend it.
        let (spec, input, out) = head_on();
        let nan = ProbeOutput { color_diffuse: [f32::NAN; 4], ..out };
        let c = judge(spec, &[input, input], &[nan, out]);
        assert!(!c.finite && !c.passed && c.color_error == f64::INFINITY && c.inputs == 2, "{c:?}");
    }
}
