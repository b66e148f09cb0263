//! The lighting function at the extremes, on the GPU through the probe (the render
//! pipelines' own WGSL), against the f64 reference.

use crate::common;

use shading_study::{stability, unit, Probe, ProbeInput, Scene, SceneUniforms};

#[test]
fn every_extreme_case_is_finite_and_within_its_tolerance() {
    let (ctx, _) = common::gpu();
    let probe = Probe::new(ctx).unwrap();
    let report = stability(&probe, &ctx.report).unwrap();
    assert_eq!(report.schema, "shading-study/stability/1");
    assert!(report.cases.len() >= 16);
    for case in &report.cases {
        assert!(case.finite, "{}: a NaN or infinity came out", case.name);
        assert!(case.passed, "{case:?}");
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
