//! Both passes on the GPU (lavapipe or llvmpipe) against the equations in f64, as the
//! tests' own oracle (`oracle.rs`) writes them from the exercise's and KHR's texts.
//! Tolerances are f32 rounding budgets, each explained where it is used.

use crate::common;

use crate::common::{classify, gpu, project, Inside};
use glam::{DMat3, DVec2, DVec3};
use shading_study::{mesh::plane, shading::LightingParams, Frame, Mesh, MeshSource, Scene, ShadingModel};

/// A plane scene lit so a highlight falls on the quad (light toward the camera's upper
/// right; the exercise's default light is behind a camera-facing quad).
fn plane_scene(width: u32, height: u32) -> Scene {
    let mut scene = Scene::default();
    scene.object.mesh = MeshSource::Plane { quads: 1 };
    scene.directional_light.direction = [0.3, 0.4, 1.0];
    scene.image.width = width;
    scene.image.height = height;
    scene
}

/// Camera-space point where the ray through pixel (x, y)'s centre meets the plane of the
/// mesh's first triangle, and that plane's geometric normal (from the transformed corners,
/// independent of any normal matrix).
pub(crate) fn plane_point(scene: &Scene, mesh: &Mesh, x: u32, y: u32) -> (DVec3, DVec3) {
    let mv = scene.model_view_matrix();
    let corner = |k: usize| mv.transform_point3(DVec3::from(mesh.positions[mesh.indices[k] as usize].map(f64::from)));
    let (p0, p1, p2) = (corner(0), corner(1), corner(2));
    let normal = (p1 - p0).cross(p2 - p0).normalize();
    let (w, h) = (f64::from(scene.image.width), f64::from(scene.image.height));
    let half = (scene.camera.fov_y_deg.to_radians() / 2.0).tan();
    let ndc = DVec2::new((f64::from(x) + 0.5) / w * 2.0 - 1.0, 1.0 - (f64::from(y) + 0.5) / h * 2.0);
    let ray = DVec3::new(ndc.x * half * w / h, ndc.y * half, -1.0);
    (ray * (p0.dot(normal) / ray.dot(normal)), normal)
}

/// Largest difference between the frame and `expected` (colour rgb and the three terms)
/// over covered pixels, after checking coverage against the projected triangles.
pub(crate) fn max_error(frame: &Frame, scene: &Scene, mesh: &Mesh, expected: impl Fn(u32, u32) -> [f64; 6]) -> f64 {
    let mut worst: f64 = 0.0;
    for y in 0..frame.height {
        for x in 0..frame.width {
            let i = frame.index(x, y);
            // 1e-3 px: the rasterizer's fixed-point snapping may decide closer centres either way.
            match classify(scene, mesh, x, y, 1e-3) {
                Inside::Yes { .. } => assert!(frame.is_covered(i), "pixel ({x}, {y}) inside the mesh is not covered"),
                Inside::No => assert!(!frame.is_covered(i), "pixel ({x}, {y}) outside the mesh is covered"),
                Inside::Edge => {}
            }
            if frame.is_covered(i) {
                let (c, t) = (frame.color[i], frame.terms.as_ref().unwrap()[i]);
                let got = [c[0], c[1], c[2], t[0], t[1], t[2]];
                for (g, e) in got.iter().zip(expected(x, y)) {
                    worst = worst.max((f64::from(*g) - e).abs());
                }
            }
        }
    }
    worst
}

/// The colour and the exercise light's three terms at a camera-space point, from the
/// oracle.
pub(crate) fn reference(scene: &Scene, position: DVec3, normal: DVec3) -> [f64; 6] {
    crate::oracle::lit(scene, position, normal)
}

/// The Phong pass on a plane equals the f64 equations at the point the pixel centre sees.
pub(crate) fn assert_phong_plane(scene: &Scene, mesh: &Mesh, tolerance: f64) -> Frame {
    let (_, renderer) = gpu();
    let frame = renderer.render_scene(scene, mesh, ShadingModel::Phong).unwrap();
    let error = max_error(&frame, scene, mesh, |x, y| {
        let (p, n) = plane_point(scene, mesh, x, y);
        reference(scene, p, n)
    });
    assert!(error <= tolerance, "Phong plane: max error {error:e} > {tolerance:e}");
    frame
}

#[test]
fn phong_on_a_camera_facing_quad_equals_the_f64_reference() {
    let scene = plane_scene(64, 64);
    let mesh = plane(1);
    // 1e-5: f32 interpolation of the camera-space position moves r·v by ~1e-7, which
    // pow(·, 60) amplifies 60-fold, plus f32 rounding of the colour sum.
    let frame = assert_phong_plane(&scene, &mesh, 1e-5);
    let covered = frame.covered_count();
    assert!(covered > 500, "the quad covers only {covered} pixels");
    let peak = frame.terms.as_ref().unwrap().iter().map(|t| t[1]).fold(0.0, f32::max);
    assert!(peak > 0.5, "no highlight on the quad (peak specular {peak})");
}

#[test]
fn readback_of_a_100_pixel_wide_image_is_correct() {
    // 100 px × 16 B = 1600 B per row, padded to 1792: every row after the first would be
    // shifted if padding were mishandled. The plane fills the whole frame.
    let mut scene = plane_scene(100, 37);
    scene.object.transform.scale = [10.0, 10.0, 1.0];
    let mesh = plane(1);
    let frame = assert_phong_plane(&scene, &mesh, 1e-5);
    assert_eq!(frame.covered_count(), 100 * 37);
}

#[test]
fn non_uniform_scale_is_lit_with_the_normal_matrix() {
    // A quad in the object-space plane z = −x/2, stretched 1.5× along x: its true normal
    // is the inverse transpose's image of (1/2, 0, 1), not the model-view's.
    let normal = DVec3::new(0.5, 0.0, 1.0).normalize().as_vec3().to_array();
    let mesh = Mesh {
        positions: vec![[-1.0, -1.0, 0.5], [1.0, -1.0, -0.5], [1.0, 1.0, -0.5], [-1.0, 1.0, 0.5]],
        normals: vec![normal; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
        ..Default::default()
    };
    let mut scene = plane_scene(64, 64);
    scene.object.transform.scale = [1.5, 1.0, 1.0];
    scene.directional_light.direction = [0.0, 0.3, 1.0];
    let frame = assert_phong_plane(&scene, &mesh, 1e-5);

    // The exercise's shortcut normalize(M · n) tilts the normal: its lighting differs.
    let shortcut = (DMat3::from_mat4(scene.model_view_matrix()) * DVec3::from(normal.map(f64::from))).normalize();
    let difference =
        max_error(&frame, &scene, &mesh, |x, y| reference(&scene, plane_point(&scene, &mesh, x, y).0, shortcut));
    assert!(difference > 0.05, "the shortcut normal should light visibly differently (max difference {difference})");
}

#[test]
fn gouraud_on_one_triangle_is_the_perspective_correct_interpolation_of_f64_vertex_colours() {
    let mut scene = plane_scene(96, 80);
    scene.material.shininess = 10.0;
    let colours = assert_gouraud_triangle(&scene, 1e-4);
    // A screen-space (affine) interpolation would be off by far more than the tolerance.
    let spread = colours.iter().map(|c| c[1]).fold(f64::NEG_INFINITY, f64::max)
        - colours.iter().map(|c| c[1]).fold(f64::INFINITY, f64::min);
    assert!(spread > 0.2, "vertex colours barely differ ({spread})");
}

/// Gouraud on one deep triangle (so perspective correction matters, normals fanned out so
/// colours vary) equals the perspective-correct interpolation of the f64 vertex colours
/// within `tolerance`; returns those colours (rgb and terms).
pub(crate) fn assert_gouraud_triangle(scene: &Scene, tolerance: f64) -> [[f64; 6]; 3] {
    let mesh = Mesh {
        positions: vec![[-1.2, -1.0, 0.8], [1.2, -0.8, -2.0], [0.0, 1.1, 0.0]],
        normals: [[-0.4, -0.3, 1.0], [0.6, -0.2, 0.8], [0.1, 0.7, 0.7]]
            .map(|n| DVec3::from_array(n).normalize().as_vec3().to_array())
            .to_vec(),
        indices: vec![0, 1, 2],
        ..Default::default()
    };
    let (_, renderer) = gpu();
    let frame = renderer.render_scene(scene, &mesh, ShadingModel::Gouraud).unwrap();

    let mv = scene.model_view_matrix();
    let nm = scene.normal_matrix();
    let vertex = |k: usize| {
        let p = mv.transform_point3(DVec3::from(mesh.positions[k].map(f64::from)));
        reference(scene, p, nm * DVec3::from(mesh.normals[k].map(f64::from)))
    };
    let colours = [vertex(0), vertex(1), vertex(2)];
    let ws = [0, 1, 2].map(|k| project(scene, mesh.positions[k]).w);
    let pixels = [0, 1, 2].map(|k| project(scene, mesh.positions[k]).pixel);
    let error = max_error(&frame, scene, &mesh, |x, y| {
        let centre = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
        let lambda = common::barycentric(pixels[0], pixels[1], pixels[2], centre);
        let weights = [0, 1, 2].map(|k| lambda[k] / ws[k]);
        let total: f64 = weights.iter().sum();
        let mut out = [0.0; 6];
        for (k, weight) in weights.iter().enumerate() {
            for (o, c) in out.iter_mut().zip(colours[k]) {
                *o += weight / total * c;
            }
        }
        out
    });
    // 1e-4: the rasterizer's f32 barycentrics, about 1e-6 relative, times colour spans ~1,
    // plus f32 vertex lighting, with margin for the driver's interpolation scheme.
    assert!(error <= tolerance, "Gouraud triangle: max error {error:e} > {tolerance:e}");
    colours
}

/// The exercise scene rendered both ways, once per test binary: (Gouraud, Phong).
fn exercise_frames() -> &'static (Frame, Frame) {
    static FRAMES: std::sync::OnceLock<(Frame, Frame)> = std::sync::OnceLock::new();
    FRAMES.get_or_init(|| {
        let scene = Scene::default();
        let mesh = shading_study::load_mesh(&scene).unwrap();
        let (_, renderer) = gpu();
        let prepared = renderer.prepare(&scene, &mesh).unwrap();
        (
            renderer.render(&prepared, ShadingModel::Gouraud).unwrap(),
            renderer.render(&prepared, ShadingModel::Phong).unwrap(),
        )
    })
}

#[test]
fn default_scene_passes_share_coverage_and_differ_at_highlights() {
    let (gouraud, phong) = exercise_frames();
    assert_eq!((gouraud.width, gouraud.height), (512, 512));
    let coverage = crate::common::coverage;
    // The exercise has no other lights: what they add (the terms' fourth value) is 0.
    for f in [gouraud, phong] {
        assert!(f.terms.as_ref().unwrap().iter().all(|t| t[3] == 0.0));
    }
    assert_eq!(coverage(gouraud), coverage(phong), "the passes cover different pixels");
    // Suzanne fills a good part of the frame: a 2-unit-wide head at 3.5 units, 45° fov.
    let covered = phong.covered_count();
    assert!(covered > 512 * 512 / 5, "only {covered} pixels covered");

    let mut worst_at_highlight: f32 = 0.0;
    let phong_terms = phong.terms.as_ref().unwrap();
    for (i, terms) in phong_terms.iter().enumerate() {
        if phong.is_covered(i) && terms[1] > 0.3 {
            let diff = (0..3).map(|c| (gouraud.color[i][c].clamp(0.0, 1.0) - phong.color[i][c].clamp(0.0, 1.0)).abs());
            worst_at_highlight = worst_at_highlight.max(diff.fold(0.0, f32::max));
        }
    }
    assert!(worst_at_highlight > 0.1, "Gouraud matches Phong at highlights to {worst_at_highlight}");
    // Background pixels hold the scene's background (black) and zero terms.
    let corner = phong.index(0, 0);
    assert_eq!(phong.color[corner], [0.0, 0.0, 0.0, 0.0]);
    assert_eq!(phong_terms[corner], [0.0; 4]);
}

#[test]
fn default_scene_study_finds_missed_highlights_and_a_specular_dominated_error() {
    let (gouraud, phong) = exercise_frames();
    let weights = shading_study::diff::TermWeights::from_params(&LightingParams::from_scene(&Scene::default()));
    let d = shading_study::diff(phong, gouraud, &Default::default(), Some(weights)).unwrap();
    let totals = &d.highlights.as_ref().unwrap().highlights.totals;
    assert!(totals.missed + totals.attenuated >= 1, "{totals:?}");
    let attribution = d.attribution.as_ref().unwrap();
    // Specular errors are fewer but larger: they dominate the squared error.
    let share = attribution.specular_share.unwrap();
    assert!(share > 0.5, "specular share of the squared error {share}");
    assert!((attribution.diffuse_share.unwrap() + share - 1.0).abs() < 1e-12);
    // Gouraud's error is large somewhere (a missed highlight) and FLIP sees it.
    assert!(d.max_channel.max > 0.5 && d.flip.as_ref().unwrap().mean > 0.0);
}

#[test]
fn the_shipped_pipelines_output_the_instrumented_colour_rounded_to_8_bits() {
    // Costs are measured on the shipped pipelines, which write colour only, into one
    // Rgba8Unorm target; the study reads the exact f32 colour of the instrumented ones.
    // The shipped output must be that colour clamped and rounded: within one level (unorm
    // conversion may round either way near a half level, and the pipelines are compiled
    // separately).
    let (_, renderer) = gpu();
    let mut sphere = Scene::default();
    sphere.object.mesh = MeshSource::Icosphere { level: 3 };
    sphere.image.background = shading_study::scene::Rgb([0.2, 0.4, 0.6]);
    for scene in [Scene::default(), sphere] {
        let mesh = shading_study::load_mesh(&scene).unwrap();
        let prepared = renderer.prepare(&scene, &mesh).unwrap();
        for model in ShadingModel::ALL {
            let exact = renderer.render(&prepared, model).unwrap();
            let shipped = renderer.render_shipped(&prepared, model).unwrap();
            assert_eq!(shipped.len(), exact.color.len());
            let mut worst = 0;
            let mut differing = 0usize;
            for (s, e) in shipped.iter().zip(&exact.color) {
                let expected = [0, 1, 2].map(|c| shading_study::frame::to_level(e[c]));
                let off = (0..3).map(|c| s[c].abs_diff(expected[c])).max().unwrap_or(0);
                worst = worst.max(off);
                differing += usize::from(off > 0);
                assert_eq!(s[3], 255, "the shipped output is opaque");
            }
            assert!(worst <= 1, "{model}: {worst} levels off");
            // Off by one only at the rare half-level ties, not systematically.
            assert!(differing * 100 < shipped.len(), "{model}: {differing} pixels differ");
        }
    }
}

#[test]
fn highlight_labels_on_the_exercise_overlay_never_overlap() {
    let (gouraud, phong) = exercise_frames();
    let d = shading_study::diff(phong, gouraud, &Default::default(), None).unwrap();
    let h = &d.highlights.as_ref().unwrap().highlights;
    let regions: Vec<&shading_study::diff::Region> = h.regions.iter().chain(&h.spurious).collect();
    assert!(regions.len() >= 10, "the exercise has many small highlights close together");
    let boxes: Vec<[u32; 4]> = regions.iter().map(|r| r.bbox).collect();
    // The labels' sizes: ids of one or two digits in the overlay's 13-pixel font.
    let sizes: Vec<(u32, u32)> = regions.iter().map(|r| (if r.id < 10 { 8 } else { 16 }, 10)).collect();
    let placed = shading_study::presentation::place_labels(&boxes, &sizes, 512, 512);
    let rects: Vec<_> = placed.iter().map(|p| p.expect("room for every label on a 512² image")).collect();
    for (i, a) in rects.iter().enumerate() {
        assert!(a.left() >= 0 && a.top() >= 0 && a.right() < 512 && a.bottom() < 512);
        for b in &rects[i + 1..] {
            let overlap =
                a.left() <= b.right() && b.left() <= a.right() && a.top() <= b.bottom() && b.top() <= a.bottom();
            assert!(!overlap, "labels {a:?} and {b:?} overlap");
        }
    }
}

#[test]
fn a_device_the_caller_owns_renders_what_the_studys_own_renders() {
    // A wgpu application's own device, made as wgpu's examples make one (no optional
    // features, default limits), on the adapter the environment picks.
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
        .expect("an adapter: install mesa-vulkan-drivers or run with WGPU_BACKEND=gl");
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor::default())).unwrap();
    let own = shading_study::Context::from_device(device, queue);
    let renderer = shading_study::Renderer::new(&own).unwrap();
    let (ctx, study) = gpu();
    assert_eq!(own.report, ctx.report, "the same adapter as Context::new, described the same");
    let scene = plane_scene(64, 64);
    for model in [ShadingModel::Gouraud, ShadingModel::Phong] {
        let mine = renderer.render_scene(&scene, &plane(4), model).unwrap();
        let theirs = study.render_scene(&scene, &plane(4), model).unwrap();
        assert_eq!(mine.color, theirs.color, "{model:?}");
        assert!(mine.covered_count() > 500);
    }
}
