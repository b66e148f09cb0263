//! The lighting function at the extremes, on the GPU through the probe (the render
//! pipelines' own WGSL), against the f64 reference.

use crate::{common, oracle};

use glam::Vec3;
use shading_study::{
    gpu::Probe, gpu::ProbeInput, shading::shade, shading::unit, shading::LightingParams, shading::Specialization,
    stability::extremes, stability::stability, uniforms::SceneUniforms, Scene,
};

/// Each dot product of two unit vectors on the GPU (n·l, and r·v after r is formed and
/// normalized) is within 8 f32 ulps of 1 of the f64 value: each unit vector carries at most
/// two roundings per component (divide, square root), the reflection three more, the dot
/// three (products and sums). 8 · 2⁻²⁴ = 2⁻²¹. Measured on lavapipe and llvmpipe: 1–2 ulps.
const DOT: f64 = 1.0 / (1u64 << 21) as f64;
/// Rounding of a sum of a few f32 terms near 1 (the colour; pow's own last bits): 4 ulps.
const SUM: f64 = 4.0 / (1u64 << 24) as f64;

/// How far the GPU's max(0, r·v)^m can be from the f64 value x^m when its r·v is within
/// `DOT` of x: the image of [x − DOT, x + DOT] under t ↦ max(0, t)^m, plus pow's rounding.
/// It grows with m: at x = 1 it is about m · DOT.
fn specular_bound(x: f64, m: f64) -> f64 {
    let f = |t: f64| t.max(0.0).powf(m);
    let (lo, hi, at) = (f(x - DOT), f(x + DOT), f(x));
    (at - lo).abs().max((hi - at).abs()) + SUM * at + SUM
}

#[test]
fn every_quantity_of_every_extreme_case_is_within_its_own_derived_bound() {
    let (ctx, _) = common::gpu();
    let probe = Probe::new(ctx).unwrap();
    let extremes = extremes();
    assert!(extremes.len() >= 16);
    for case in &extremes {
        let params = LightingParams::from_scene(&case.scene);
        let inputs: Vec<ProbeInput> = case.inputs.iter().map(|&(p, n)| ProbeInput::at(p, n)).collect();
        let specialization = Specialization::GENERAL.with_lights_of(&case.scene);
        let outputs = probe.run_specialized(&SceneUniforms::from_scene(&case.scene), specialization, &inputs).unwrap();
        for (input, out) in inputs.iter().zip(&outputs) {
            let widen = |v: [f32; 4]| Vec3::new(v[0], v[1], v[2]).as_dvec3();
            let (position, normal) = (widen(input.position), widen(input.normal));
            let expected = shade(&params, position, normal);
            // r·v of the f64 reference, from the same unit vectors.
            let (n, l, v) = (unit(normal), unit(params.light_direction), unit(-position));
            let r_dot_v = unit(2.0 * n.dot(l) * n - l).dot(v);
            let (c, t) = (out.color_diffuse, out.specular_n_dot_l);
            let what = format!("{}: input {input:?}", case.name);
            assert!(c.iter().chain(&t).all(|v| v.is_finite()), "{what}: not finite: {out:?}");
            // n·l and the diffuse factor max(0, n·l) (1-Lipschitz): the dot's bound, whatever m.
            assert!((f64::from(t[1]) - expected.n_dot_l).abs() <= DOT, "{what}: n·l {} vs {}", t[1], expected.n_dot_l);
            assert!(
                (f64::from(c[3]) - expected.diffuse).abs() <= DOT,
                "{what}: diffuse {} vs {}",
                c[3],
                expected.diffuse
            );
            let specular = specular_bound(r_dot_v, params.shininess);
            let got = f64::from(t[0]);
            assert!(
                (got - expected.specular).abs() <= specular,
                "{what}: specular {got} vs {} (bound {specular:e})",
                expected.specular
            );
            if !case.scene.lights.is_empty() {
                // The other lights scale colours far from 1: their sum is held to the case's
                // own tolerance (a relative one), against the f64 equations on the f32
                // inputs the GPU got (a light 1e-3 from the surface amplifies their rounding).
                let exact = shade(&shading_study::stability::probed_params(&case.scene), position, normal);
                for (k, &got) in c.iter().take(3).enumerate() {
                    let error = (f64::from(got) - exact.color[k]).abs();
                    assert!(
                        error <= case.tolerance,
                        "{what}: channel {k} off by {error:e} (tolerance {:e})",
                        case.tolerance
                    );
                }
                continue;
            }
            // Each channel: kd · light · material · Δdiffuse + ks · light · Δspecular + rounding.
            for (k, &got) in c.iter().take(3).enumerate() {
                let light = params.light_color[k];
                let bound = params.kd * light * params.material_color[k] * DOT + params.ks * light * specular + SUM;
                let error = (f64::from(got) - expected.color[k]).abs();
                assert!(error <= bound, "{what}: channel {k} off by {error:e} (bound {bound:e})");
            }
        }
    }
}

#[test]
fn the_specular_bound_grows_with_shininess_and_the_report_agrees_with_the_probe() {
    // At the exact reflection the bound is m · 2⁻²¹ to first order (plus pow's rounding);
    // the dot bounds do not depend on m.
    for m in [60.0, 1e3, 1e4] {
        let b = specular_bound(1.0, m) - 2.0 * SUM;
        assert!((b / (m * DOT) - 1.0).abs() < 0.01, "m = {m}: {b:e}");
    }
    let (ctx, _) = common::gpu();
    let report = stability(&Probe::new(ctx).unwrap(), &ctx.report).unwrap();
    assert_eq!(report.schema, "shading-study/stability/1");
    assert_eq!(report.cases.len(), extremes().len());
    for case in &report.cases {
        assert!(case.finite, "{}: a NaN or infinity came out", case.name);
        // Every case holds at the tolerance its derivation gives, on the software drivers.
        assert!(case.passed, "{case:?}");
        // Errors that do not grow with m stay at the dot's bound in every case.
        assert!(case.diffuse_error <= DOT && case.n_dot_l_error <= DOT, "{case:?}");
    }
    // Where f32 breaks down: at m = 1e6 the specular factor is off by more than 1 %.
    let huge = report.cases.iter().find(|c| c.name == "shininess 1e6").unwrap();
    assert!(huge.specular_error > 0.01, "{huge:?}");
}

#[test]
fn pow_0_0_is_1_and_degenerate_normals_are_not_nan_on_the_gpu() {
    let (ctx, _) = common::gpu();
    let probe = Probe::new(ctx).unwrap();
    let mut scene = Scene::default();
    scene.material.shininess = 0.0;
    let head_on = [0.0, 0.0, -3.0, 1.0];
    let inputs = [
        // Normal facing away from the viewer and light: r·v < 0, yet 0^0 = 1.
        ProbeInput { position: head_on, normal: [0.0, 0.0, -1.0, 0.0] },
        ProbeInput { position: head_on, normal: [1e-39, 0.0, 0.0, 0.0] },
        ProbeInput { position: head_on, normal: [0.0; 4] },
        ProbeInput { position: [0.0; 4], normal: [0.0, 0.0, 1.0, 0.0] },
    ];
    let out = probe.run(&SceneUniforms::from_scene(&scene), &inputs).unwrap();
    assert_eq!(out[0].specular_n_dot_l[0], 1.0);
    for o in &out {
        assert!(o.color_diffuse.iter().chain(&o.specular_n_dot_l).all(|v| v.is_finite()), "{o:?}");
    }
    // The reference's unit() agrees: tiny vectors are the zero vector.
    assert_eq!(unit(glam::DVec3::new(1e-39, 0.0, 0.0)), glam::DVec3::ZERO);
    assert_eq!(unit(glam::DVec3::new(0.0, 3e20, 0.0)), glam::DVec3::Y);
}

/// The cases' names, in report order: the matrix the report and FINDINGS.md tabulate.
const CASES: [&str; 24] = [
    "shininess 0e0",
    "shininess 1e-3",
    "shininess 1e0",
    "shininess 6e1",
    "shininess 1e3",
    "shininess 1e4",
    "shininess 1e5",
    "shininess 1e6",
    "n·l",
    "grazing view",
    "light along the view",
    "black light",
    "kd = ks = 0",
    "unnormalized normals",
    "denormal-length normals",
    "pow(0, 0)",
    "point on the surface",
    "point inside the object",
    "range tiny and huge",
    "intensity 0",
    "intensity 1e6",
    "hard cone edge",
    "spot pointing away",
    "8 lights at once",
];

/// The specular bound of a case at shininess m, from its derivation: 2e-6 for the colour
/// sum's rounding plus 8 f32 ulps of r·v below 1 (2⁻²¹) amplified by m (at least 1).
fn derived_tolerance(m: f64) -> f64 {
    2e-6 + m.max(1.0) / (1u64 << 21) as f64
}

/// r·v, n·l and the angle between v and n of an input, from the scene's exercise light in
/// f64 with nothing of the crate: v = unit(−p), r = 2(n·l)n − l.
fn geometry(scene: &Scene, p: glam::DVec3, normal: glam::DVec3) -> (f64, f64, f64) {
    let (n, v) = (normal.normalize(), (-p).normalize());
    let l = glam::DVec3::from(scene.directional_light.direction).normalize();
    let r = 2.0 * n.dot(l) * n - l;
    // atan2 of sine and cosine keeps small angles that acos near 1 would round away.
    (r.dot(v), n.dot(l), v.cross(n).length().atan2(v.dot(n)).to_degrees())
}

fn close(got: &[f64], want: &[f64], within: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: {got:?} vs {want:?}");
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= within, "{what}: {got:?} vs {want:?}");
    }
}

#[test]
fn every_extreme_case_probes_the_inputs_its_description_names() {
    let cases = extremes();
    let names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, CASES);
    let case = |name: &str| cases.iter().find(|c| c.name == name).unwrap();
    let dist = |c: &shading_study::stability::Extreme| c.inputs.iter().map(|&(p, _)| p.length()).collect::<Vec<_>>();
    // The exercise's light 30° from +z toward +x, the view 3 away, wherever the scene is the base.
    let below_one = [0.0, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 0.1, 0.5, 1.0, 1.5];
    let around: Vec<f64> = below_one.iter().map(|e| 1.0 - e).collect();
    for m in [0.0, 1e-3, 1.0, 60.0, 1e3, 1e4, 1e5, 1e6] {
        let c = case(&format!("shininess {m:e}"));
        assert_eq!(c.scene.material.shininess, m);
        let l = glam::DVec3::from(c.scene.directional_light.direction).normalize();
        close(&[l.z, l.x, l.y], &[30f64.to_radians().cos(), 0.5, 0.0], 1e-15, &c.name);
        let r_dot_v: Vec<f64> = c.inputs.iter().map(|&(p, n)| geometry(&c.scene, p, n).0).collect();
        close(&r_dot_v, &around, 1e-14, &c.name);
        close(&dist(c), &[3.0; 11], 1e-14, &c.name);
        assert!((c.tolerance - derived_tolerance(m)).abs() <= 1e-18, "{}: {}", c.name, c.tolerance);
    }
    let n_dot_l = case("n·l");
    let values: Vec<f64> = n_dot_l.inputs.iter().map(|&(p, n)| geometry(&n_dot_l.scene, p, n).1).collect();
    close(&values, &[1.0, 0.5, 1e-3, 0.0, -1e-3, -1.0], 1e-15, "n·l");
    // Each normal is the light turned by acos(n·l) toward the view (+z) and past it, not
    // away from it: (l × n)·y = sin(−acos c) = −√(1 − c²).
    let l = glam::DVec3::from(n_dot_l.scene.directional_light.direction).normalize();
    let turned: Vec<f64> = n_dot_l.inputs.iter().map(|&(_, n)| l.cross(n.normalize()).y).collect();
    let want: Vec<f64> = [1.0f64, 0.5, 1e-3, 0.0, -1e-3, -1.0].iter().map(|c| -(1.0 - c * c).sqrt()).collect();
    close(&turned, &want, 1e-12, "n·l: the normals' turn");
    let grazing = case("grazing view");
    let angles: Vec<f64> = grazing.inputs.iter().map(|&(p, n)| geometry(&grazing.scene, p, n).2).collect();
    close(&angles, &[89.9, 89.99, 89.999, 90.0], 1e-9, "grazing view");
    let along = case("light along the view");
    assert_eq!(along.scene.directional_light.direction, [0.0, 0.0, 1.0]);
    let tilts: Vec<f64> = along.inputs.iter().map(|&(p, n)| geometry(&along.scene, p, n).2).collect();
    close(&tilts, &[0.0, 1e-4, 0.01, 10.0, 45.0, 80.0], 1e-9, "light along the view");
    for name in ["black light", "kd = ks = 0"] {
        let c = case(name);
        let r_dot_v: Vec<f64> = c.inputs.iter().map(|&(p, n)| geometry(&c.scene, p, n).0).collect();
        close(&r_dot_v, &around, 1e-14, name);
    }
    assert_eq!(case("black light").scene.directional_light.color.0, [0.0; 3]);
    let dark = &case("kd = ks = 0").scene.material;
    assert_eq!((dark.kd, dark.ks), (0.0, 0.0));
    let lengths = |c: &shading_study::stability::Extreme| c.inputs.iter().map(|&(_, n)| n.length()).collect::<Vec<_>>();
    let long = case("unnormalized normals");
    for (got, want) in lengths(long).iter().zip([1e-20, 1e-3, 1e3, 1e20]) {
        assert!((got / want - 1.0).abs() < 1e-15, "unnormalized: {got:e}");
    }
    assert_eq!(lengths(case("denormal-length normals")), [1e-39, 1e-45, 0.0]);
    // Where the description has the view head-on: the point 3 in front of the camera.
    for name in ["n·l", "light along the view", "unnormalized normals", "denormal-length normals"] {
        assert!(case(name).inputs.iter().all(|&(p, _)| p == glam::DVec3::new(0.0, 0.0, -3.0)), "{name}");
    }
    let zero = case("pow(0, 0)");
    assert_eq!(zero.scene.material.shininess, 0.0);
    let r_dot_v: Vec<f64> = zero.inputs.iter().map(|&(p, n)| geometry(&zero.scene, p, n).0).collect();
    close(&r_dot_v, &[0.0, -0.5, -1.0], 1e-15, "pow(0, 0)");
    assert!((zero.tolerance - derived_tolerance(0.0)).abs() <= 1e-18);
    for name in &CASES[8..16] {
        if *name != "pow(0, 0)" {
            assert!((case(name).tolerance - derived_tolerance(60.0)).abs() <= 1e-18, "{name}");
        }
    }
    the_light_cases_are_the_lights_their_descriptions_name(&cases);
}

fn the_light_cases_are_the_lights_their_descriptions_name(cases: &[shading_study::stability::Extreme]) {
    use shading_study::scene::Light;
    let case = |name: &str| cases.iter().find(|c| c.name == name).unwrap();
    let base = derived_tolerance(60.0);
    for c in cases.iter().filter(|c| !c.scene.lights.is_empty()) {
        // Only the case's own lights: the exercise's two are black; the points lie on the
        // plane 3 in front of the camera, facing it.
        assert_eq!(c.scene.directional_light.color.0, [0.0; 3], "{}", c.name);
        assert_eq!(c.scene.ambient_light.color.0, [0.0; 3], "{}", c.name);
        for &(p, n) in &c.inputs {
            assert_eq!((p.y, p.z, n), (0.0, -3.0, glam::DVec3::Z), "{}", c.name);
        }
        // The tolerance: the floor, or 1e-5 of the largest channel the oracle gives.
        let peak = c
            .inputs
            .iter()
            .map(|&(p, n)| oracle::lit(&c.scene, p, n)[..3].iter().copied().fold(0.0, f64::max))
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let floor = if c.name == "hard cone edge" { 5e-4 } else { base };
        if c.name != "point on the surface" {
            let want = floor.max(1e-5 * peak);
            assert!((c.tolerance - want).abs() <= 1e-12 * want, "{}: {} vs {want}", c.name, c.tolerance);
        }
    }
    let positions = |c: &shading_study::stability::Extreme| -> Vec<(f64, f64, Option<f64>)> {
        c.scene
            .lights
            .iter()
            .map(|l| match l {
                Light::Point(p) => (p.position[2], p.intensity, p.range),
                other => panic!("{}: {other:?}", c.name),
            })
            .collect()
    };
    // On the surface (z = −3) and 1e-3 above it, each of intensity 1; the first point under both.
    let surface = case("point on the surface");
    assert_eq!(positions(surface), [(-3.0, 1.0, None), (-3.0 + 1e-3, 1.0, None)]);
    assert_eq!(surface.inputs[0].0.x, 0.0);
    // Each light floored at 1/1e-4: the two together give at most 2·1e4 of kd·material + ks.
    let m = &surface.scene.material;
    let most = 2e4 * m.color.0.iter().map(|c| m.kd * c + m.ks).fold(0.0, f64::max);
    assert!(surface.tolerance > base && surface.tolerance <= 1e-5 * most, "{}", surface.tolerance);
    assert_eq!(positions(case("point inside the object")), [(-3.5, 1.0, None)]);
    assert_eq!(
        positions(case("range tiny and huge")),
        [(-2.0, 1.0, Some(1e-30)), (-2.0, 1.0, Some(1e-6)), (-2.0, 1.0, Some(1e30))]
    );
    assert_eq!(positions(case("intensity 0")), [(-2.0, 0.0, None)]);
    assert_eq!(positions(case("intensity 1e6")), [(-2.0, 1e6, None)]);
    // Nothing lit where the description says so, by the oracle.
    for name in ["point inside the object", "intensity 0", "spot pointing away"] {
        for &(p, n) in &case(name).inputs {
            assert_eq!(oracle::lit(&case(name).scene, p, n)[..3], [0.0; 3], "{name} at {p}");
        }
    }
    let spot = |c: &shading_study::stability::Extreme| match &c.scene.lights[..] {
        [Light::Spot(s)] => s.clone(),
        other => panic!("{}: {other:?}", c.name),
    };
    let edge = case("hard cone edge");
    let s = spot(edge);
    assert_eq!(
        (s.position, s.direction, s.inner_cone_deg, s.outer_cone_deg),
        ([0.0, 0.0, -2.0], [0.0, 0.0, -1.0], 30.0, 30.000001)
    );
    // Each point at its angle from the spot's axis, across the edge.
    let off_axis: Vec<f64> = edge
        .inputs
        .iter()
        .map(|&(p, _)| {
            let (to, axis) = ((p - glam::DVec3::from(s.position)).normalize(), glam::DVec3::from(s.direction));
            to.cross(axis).length().atan2(to.dot(axis)).to_degrees()
        })
        .collect();
    close(&off_axis, &[29.9, 29.99, 30.0, 30.01, 30.1], 1e-9, "hard cone edge");
    let away = spot(case("spot pointing away"));
    assert_eq!((away.position, away.direction), ([0.0, 0.0, -2.0], [0.0, 0.0, 1.0]));
    let kinds = case("8 lights at once").scene.lights.iter().fold([0; 3], |mut k, l| {
        k[match l {
            Light::Directional(_) => 0,
            Light::Point(_) => 1,
            Light::Spot(_) => 2,
        }] += 1;
        k
    });
    assert_eq!(kinds, [2, 3, 3]);
}
