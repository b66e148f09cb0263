//! The study: the answer logic on synthetic sweeps (CPU), sweeps and costs on the GPU, and
//! the quick suite end to end.

mod common;

use std::path::Path;

use assert_cmd::Command;
use common::gpu;
use shading_study::{
    answer, diff, Budget, DiffOptions, MeshSource, Point, Scene, ShadingModel, Specialization, SuiteFile,
};

fn point(case: &str, value: f64, p99: f64, missed: u32, gouraud: u64, phong: u64) -> Point {
    Point { case: case.into(), value, p99, missed, gouraud_evaluations: gouraud, phong_evaluations: phong }
}

#[test]
fn the_cheapest_gouraud_level_within_budget_is_the_answer() {
    let budget = Budget { p99: 0.01, missed: 0 };
    let points = [
        point("l1", 1.0, 0.2, 1, 12, 9000),
        point("l2", 2.0, 0.009, 1, 42, 9500),  // within p99 but misses a highlight
        point("l3", 3.0, 0.008, 0, 162, 9800), // the first that meets both
        point("l4", 4.0, 0.002, 0, 642, 9900),
    ];
    let a = answer("level", &points, &budget);
    assert_eq!(a.gouraud_meets_budget, ["l3", "l4"]);
    let cheapest = a.cheapest.unwrap();
    assert_eq!((cheapest.case.as_str(), cheapest.model.as_str(), cheapest.evaluations), ("l3", "gouraud", 162));
    assert_eq!(a.statement, "Gouraud at level 3 is enough, with 162 evaluations vs 9800 for Phong");
}

#[test]
fn a_sweep_where_gouraud_never_meets_the_budget_requires_per_fragment_lighting() {
    let points = [point("q1", 1.0, 0.6, 1, 4, 8000), point("q4", 4.0, 0.3, 1, 25, 8100)];
    let a = answer("quads", &points, &Budget::default());
    assert!(a.gouraud_meets_budget.is_empty());
    let cheapest = a.cheapest.unwrap();
    assert_eq!((cheapest.case.as_str(), cheapest.model.as_str()), ("q1", "phong"));
    assert_eq!(
        a.statement,
        "no quads in the sweep is enough: per-fragment lighting is required (8000 evaluations at quads 1)"
    );
}

#[test]
fn when_phong_is_cheaper_than_the_good_gouraud_level_the_answer_says_so() {
    let points = [point("a", 1.0, 0.5, 1, 100, 5000), point("b", 2.0, 0.001, 0, 20000, 5200)];
    let a = answer("subdivide", &points, &Budget::default());
    assert_eq!(a.cheapest.unwrap().model, "phong");
    assert!(a.statement.ends_with("; Phong at subdivide 1 is cheaper still, with 5000"), "{}", a.statement);
}

#[test]
fn a_sweep_at_constant_cost_lists_where_gouraud_is_enough() {
    let points = [point("s1", 1.0, 0.001, 0, 500, 9000), point("s60", 60.0, 0.2, 2, 500, 9000)];
    let a = answer("shininess", &points, &Budget::default());
    assert_eq!(a.statement, "Gouraud is enough at shininess 1; per-fragment lighting is required at shininess 60");
}

#[test]
fn suites_expand_sweeps_and_series_into_cases() {
    let text = r#"{"sweeps": [
        {"name": "one", "scene": {"image": {"width": 8, "height": 8}}},
        {"name": "grid", "scene": {"object": {"mesh": {"plane": {"quads": 1}}}},
         "parameter": "object.mesh.plane.quads", "values": [1, 4],
         "series": {"parameter": "material.shininess", "values": [10, 60.5]}},
        {"name": "bad", "scene": {}, "parameter": "material.kd", "values": [-1]}
    ]}"#;
    let suite = SuiteFile::from_json(text, Path::new("suites/s.json")).unwrap();
    let cases = suite.cases(Path::new("suites/s.json"), |_| unreachable!("inline scenes only"));
    let ids: Vec<&str> = cases.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(
        ids,
        [
            "one",
            "grid/quads-1_shininess-10",
            "grid/quads-4_shininess-10",
            "grid/quads-1_shininess-60.5",
            "grid/quads-4_shininess-60.5",
            "bad/kd--1"
        ]
    );
    let scene = cases[4].scene.as_ref().unwrap();
    assert_eq!((scene.object.mesh.clone(), scene.material.shininess), (MeshSource::Plane { quads: 4 }, 60.5));
    let error = cases[5].scene.as_ref().unwrap_err().to_string();
    assert!(error.contains("material.kd"), "{error}");
    assert!(SuiteFile::from_json(r#"{"sweeps": [{"name": "x", "scene": {}, "values": [1]}]}"#, Path::new("s.json"))
        .is_err());
}

fn small(mut scene: Scene) -> Scene {
    scene.image.width = 128;
    scene.image.height = 128;
    scene
}

fn sphere(level: u32) -> Scene {
    let mut scene = small(Scene::default());
    scene.object.mesh = MeshSource::Icosphere { level };
    scene.directional_light.direction = [-0.4, 0.5, 0.8];
    scene
}

fn plane(quads: u32) -> Scene {
    let mut scene = small(Scene::default());
    scene.object.mesh = MeshSource::Plane { quads };
    scene.directional_light.direction = [0.0, 0.0, 1.0];
    scene
}

/// Gouraud's and Phong's frames of a scene, and the diff of Gouraud against Phong.
fn study(scene: &Scene) -> (shading_study::Frame, shading_study::Frame, shading_study::Diff) {
    let (_, renderer) = gpu();
    let mesh = shading_study::load_mesh(scene).unwrap();
    let prepared = renderer.prepare(scene, &mesh).unwrap();
    let g = renderer.render(&prepared, ShadingModel::Gouraud).unwrap();
    let p = renderer.render(&prepared, ShadingModel::Phong).unwrap();
    let d = diff(&p, &g, &DiffOptions { flip: false, ..Default::default() }, None).unwrap();
    (g, p, d)
}

#[test]
fn on_the_sphere_gouraud_error_falls_with_tessellation_and_phong_converges() {
    let finest = study(&sphere(6)).1;
    let mut previous = f64::INFINITY;
    for level in 1..=5 {
        let (_, phong, d) = study(&sphere(level));
        let rmse = d.max_channel.rmse;
        assert!(rmse < previous, "Gouraud RMSE {rmse} at level {level} did not fall below {previous}");
        previous = rmse;
        // Phong against the finest sphere where both cover the pixel: the coarse silhouette
        // is geometry, not shading, so only the interpolated normals remain, and they err
        // less than Gouraud at every level.
        let (mut reference, mut test) = (finest.clone(), phong.clone());
        for i in 0..reference.color.len() {
            if !(reference.is_covered(i) && test.is_covered(i)) {
                reference.color[i][3] = 0.0;
                test.color[i][3] = 0.0;
            }
        }
        let phong_error = diff(&reference, &test, &DiffOptions { flip: false, ..Default::default() }, None).unwrap();
        assert!(
            phong_error.max_channel.rmse < rmse,
            "level {level}: Phong {} vs Gouraud {rmse}",
            phong_error.max_channel.rmse
        );
        if level >= 3 {
            assert!(phong_error.max_channel.rmse < 0.005, "level {level}: Phong RMSE {}", phong_error.max_channel.rmse);
        }
    }
}

#[test]
fn on_the_plane_a_coarse_grid_misses_the_highlight_and_a_fine_one_captures_it() {
    let verdicts = |quads| {
        let (_, _, d) = study(&plane(quads));
        let h = d.highlights.unwrap().highlights;
        (h.regions.len(), h.totals)
    };
    let (regions, coarse) = verdicts(1);
    assert_eq!(regions, 1, "one highlight in the middle of the plane");
    assert_eq!(coarse.missed, 1, "{coarse:?}");
    let (_, fine) = verdicts(32);
    assert_eq!((fine.captured, fine.missed), (1, 0), "{fine:?}");
}

#[test]
fn lighting_evaluations_are_at_least_the_vertices_and_the_covered_pixels() {
    let (ctx, renderer) = gpu();
    for n in [1u32, 4, 16] {
        let scene = plane(n);
        let mesh = shading_study::load_mesh(&scene).unwrap();
        let prepared = renderer.prepare(&scene, &mesh).unwrap();
        let covered = renderer.render(&prepared, ShadingModel::Phong).unwrap().covered_count() as u64;
        let gouraud = renderer.measure(&prepared, ShadingModel::Gouraud, 3).unwrap();
        let phong = renderer.measure(&prepared, ShadingModel::Phong, 3).unwrap();
        assert_eq!((gouraud.vertices, gouraud.triangles), ((n + 1) * (n + 1), 2 * n * n));
        if ctx.device.features().contains(wgpu::Features::PIPELINE_STATISTICS_QUERY) {
            assert!(gouraud.lighting_evaluations().unwrap() >= u64::from((n + 1) * (n + 1)));
            assert!(phong.lighting_evaluations().unwrap() >= covered);
            let statistics = gouraud.pipeline_statistics.unwrap();
            assert_eq!(statistics.clipper_primitives_out, u64::from(2 * n * n), "every triangle is in view");
        } else {
            assert!(gouraud.pipeline_statistics.is_none() && gouraud.pipeline_statistics_unavailable.is_some());
        }
        if let Some(time) = &phong.gpu_time_ms {
            assert_eq!(time.repetitions, 3);
            assert!(time.min <= time.median && time.median <= time.max && time.min >= 0.0);
        }
    }
}

#[test]
fn a_specialized_pipeline_gives_the_general_pipelines_image() {
    let (_, renderer) = gpu();
    let mut no_specular = small(Scene::default());
    no_specular.material.ks = 0.0;
    let mut no_ambient = small(Scene::default());
    no_ambient.ambient_light.color = shading_study::Rgb([0.0; 3]);
    for (scene, expected) in [
        (no_specular, Specialization { ambient: true, diffuse: true, specular: false }),
        (no_ambient, Specialization { ambient: false, diffuse: true, specular: true }),
    ] {
        let mesh = shading_study::load_mesh(&scene).unwrap();
        let prepared = renderer.prepare(&scene, &mesh).unwrap();
        assert_eq!(prepared.specialization, expected);
        for model in ShadingModel::ALL {
            let specialized = renderer.render(&prepared, model).unwrap();
            let general = renderer.render_specialized(&prepared, model, Specialization::GENERAL).unwrap();
            assert_eq!(specialized.color, general.color, "{model} {expected:?}");
        }
    }
    assert_eq!(Specialization::for_scene(&Scene::default()), Specialization::GENERAL);
}

#[test]
fn the_quick_suite_runs_end_to_end_and_writes_every_file() {
    let out = tempfile::tempdir().unwrap();
    Command::cargo_bin("shading-study")
        .unwrap()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["run", "--suite", "quick", "--quiet", "--repetitions", "2", "--out"])
        .arg(out.path())
        .assert()
        .success();
    let summary: shading_study::SummaryReport =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("summary.json")).unwrap()).unwrap();
    let timings: shading_study::TimingsReport =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("timings.json")).unwrap()).unwrap();
    assert_eq!(summary.schema, "shading-study/summary/1");
    assert_eq!(summary.cases.len(), 6);
    assert_eq!(timings.cases.len(), 6);
    for case in &summary.cases {
        assert_eq!(case.status, "ok", "{case:?}");
        for file in ["gouraud.png", "phong.png", "diff.json", "heatmap.png", "highlights.png", "composite.png"] {
            assert!(out.path().join(&case.id).join(file).exists(), "{}/{file} missing", case.id);
        }
    }
    for plot in ["icosphere-level-error-vs-vertices.png", "icosphere-level-pareto.png", "plane-grid-pareto.png"] {
        assert!(out.path().join("plots").join(plot).exists(), "plots/{plot} missing");
    }
    let plane = summary.sweeps.iter().find(|s| s.name == "plane-grid").unwrap();
    assert_eq!(plane.answers.len(), 1);
    assert!(timings.wall_ms > 0.0 && timings.stages.render_ms > 0.0);
}
