//! Whole images at the extremes, rendered both ways and diffed: finite, sensible results
//! and identical coverage.

use crate::common::coverage;

use crate::common::gpu;
use glam::{DMat3, DVec3};
use shading_study::{
    diff, mesh::parse_obj, shading::shade, shading::LightingParams, DiffOptions, Frame, Mesh, Scene, ShadingModel,
};

fn both(scene: &Scene, mesh: &Mesh) -> (Frame, Frame) {
    let (_, renderer) = gpu();
    let prepared = renderer.prepare(scene, mesh).unwrap();
    (
        renderer.render(&prepared, ShadingModel::Gouraud).unwrap(),
        renderer.render(&prepared, ShadingModel::Phong).unwrap(),
    )
}

/// Renders both ways, checks identical coverage and finite values, and returns the diff.
fn sane(scene: &Scene, mesh: &Mesh) -> (Frame, Frame, shading_study::Diff) {
    let (g, p) = both(scene, mesh);
    assert_eq!(coverage(&g), coverage(&p), "coverage differs");
    for f in [&g, &p] {
        assert!(f.color.iter().flatten().all(|v| v.is_finite()), "non-finite colour");
        assert!(f.terms.as_ref().unwrap().iter().flatten().all(|v| v.is_finite()), "non-finite terms");
    }
    let d = diff(&p, &g, &DiffOptions { flip: false, ..Default::default() }, None).unwrap();
    assert!(d.max_channel.mean.is_finite() && d.max_channel.p99.is_finite());
    (g, p, d)
}

fn small() -> Scene {
    let mut scene = Scene::default();
    scene.image.width = 96;
    scene.image.height = 96;
    scene
}

#[test]
fn scaling_object_and_camera_together_gives_the_same_image() {
    let mesh = shading_study::load_mesh(&Scene::default()).unwrap();
    let (_, reference, _) = sane(&small(), &mesh);
    for factor in [1e-3, 1e3] {
        let mut scene = small();
        scene.object.transform.scale = [factor; 3];
        scene.camera.eye = [0.0, 0.0, 3.5 * factor];
        scene.camera.near = 0.1 * factor;
        scene.camera.far = 100.0 * factor;
        let (_, phong, d) = sane(&scene, &mesh);
        // Every direction is scale-free, so only f32 rounding separates the images.
        let same = diff(&reference, &phong, &DiffOptions { flip: false, ..Default::default() }, None).unwrap();
        assert!(same.max_channel.p99 < 1e-3, "scale {factor}: p99 {} against unit scale", same.max_channel.p99);
        assert!(d.max_channel.max > 0.1, "scale {factor}: the highlights still differ");
    }
}

#[test]
fn a_huge_depth_range_keeps_coverage_identical() {
    let mut scene = small();
    scene.camera.near = 1e-4;
    scene.camera.far = 1e6;
    let mesh = shading_study::load_mesh(&scene).unwrap();
    let (g, p, _) = sane(&scene, &mesh);
    assert!(g.covered_count() > 96 * 96 / 5);
    // A depth-precision failure shows in colour (the wrong surface wins the depth test),
    // not in coverage: compare each model with itself at the default depth range.
    let (g0, p0) = both(&small(), &mesh);
    for (model, huge, default) in [("gouraud", &g, &g0), ("phong", &p, &p0)] {
        let d = shading_study::diff(default, huge, &DiffOptions { flip: false, ..Default::default() }, None).unwrap();
        assert!(d.max_channel.p99 < 1e-3, "{model}: p99 {} against the default depth range", d.max_channel.p99);
    }
}

#[test]
fn non_uniform_scale_differs_from_the_exercises_normal_shortcut() {
    // Per vertex in f64: the normal matrix against normalize(M · n), on Suzanne stretched
    // 1.5× along x.
    let mut scene = small();
    scene.object.transform.scale = [1.5, 1.0, 1.0];
    let mesh = shading_study::load_mesh(&scene).unwrap();
    let params = LightingParams::from_scene(&scene);
    let (mv, nm) = (scene.model_view_matrix(), scene.normal_matrix());
    let shortcut = DMat3::from_mat4(mv);
    let mut largest: f64 = 0.0;
    for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
        let (p, n) = (mv.transform_point3(DVec3::from(p.map(f64::from))), DVec3::from(n.map(f64::from)));
        let right = shade(&params, p, nm * n).color;
        let wrong = shade(&params, p, shortcut * n).color;
        largest = largest.max((right - wrong).abs().max_element());
    }
    assert!(largest > 0.05, "the shortcut differs by at most {largest}");
    sane(&scene, &mesh);
}

#[test]
fn one_pixel_and_the_widest_image_the_device_allows_render() {
    let mut scene = small();
    scene.image.width = 1;
    scene.image.height = 1;
    let mesh = shading_study::load_mesh(&scene).unwrap();
    let (g, _, d) = sane(&scene, &mesh);
    assert_eq!((g.width, g.height), (1, 1));
    // The centre pixel sees Suzanne's nose.
    assert_eq!(d.max_channel.count, 1);

    let (ctx, _) = gpu();
    scene.image.width = ctx.max_image_dimension();
    scene.image.height = 2;
    let (g, _, _) = sane(&scene, &mesh);
    assert_eq!(g.width, ctx.max_image_dimension());
    scene.image.width += 1;
    let error = scene.check_image_limit("wide.json", ctx.max_image_dimension(), &ctx.report.name).unwrap_err();
    assert!(error.to_string().contains(&ctx.max_image_dimension().to_string()), "{error}");
}

#[test]
fn degenerate_triangles_and_duplicate_vertices_render() {
    // A quad of two triangles, a repeated-index triangle, a zero-area one and duplicated
    // vertices at the same positions.
    let text = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nv 1 -1 0\nv 1 1 0\nvn 0 0 1\n\
                f 1//1 2//1 3//1\nf 1//1 5//1 6//1\nf 1//1 3//1 4//1\nf 1//1 1//1 2//1\nf 2//1 5//1 2//1\n";
    let mesh = parse_obj(text, "degenerate.obj").unwrap();
    assert_eq!(mesh.degenerate_triangle_count(), 2);
    let mut scene = small();
    scene.directional_light.direction = [0.3, 0.4, 1.0];
    let (g, _, _) = sane(&scene, &mesh);
    assert!(g.covered_count() > 500);
}

#[test]
fn the_largest_square_image_renders_or_fails_with_one_clear_line() {
    let (ctx, _) = gpu();
    let side = ctx.max_image_dimension();
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("largest.json");
    std::fs::write(&scene, format!(r#"{{"image": {{"width": {side}, "height": {side}}}}}"#)).unwrap();
    let output = crate::common::study()
        .args(["render", "--model", "phong", "--scene"])
        .arg(&scene)
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    let lines: Vec<&str> = stderr.lines().collect();
    match output.status.code() {
        // It fit: the PNG has the full size.
        Some(0) => assert_eq!(image::image_dimensions(dir.path().join("phong.png")).unwrap(), (side, side)),
        // It did not: one line that names the scene and says why (memory or the driver).
        Some(2) => {
            assert_eq!(lines.len(), 1, "{lines:?}");
            assert!(lines[0].starts_with("Error: ") && lines[0].contains("largest.json"), "{lines:?}");
            assert!(lines[0].contains("needs about") || lines[0].contains("GPU rejected"), "{lines:?}");
        }
        other => panic!("exit {other:?}: {lines:?}"),
    }
}
