//! The lighting function at the extremes, on the GPU through the probe (the render
//! pipelines' own WGSL), against the f64 reference.

use crate::common;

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
