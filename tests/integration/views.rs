//! Refinement over a declared range of views: the range read from a scene and the command
//! line, and a mesh refined for a sphere turning about y that holds at views the loop never
//! used, where a mesh refined for one view does not.

use crate::common::gpu;
use shading_study::{
    load_mesh, refine, report::RefineVerdict, scene::ViewRange, study::judge_range_views, study::random_views,
    study::DeclaredViews, study::RangeOptions, study::View, MeshSource, RefineOptions, RefineTarget, Scene,
};

/// An icosphere of level 1 (42 vertices) at 128²: its facets put the exercise's highlight
/// on a different triangle at each turn about y, so one view's refinement cannot serve all.
fn turning_sphere() -> Scene {
    let mut scene = Scene::default();
    scene.object.mesh = MeshSource::Icosphere { level: 1 };
    scene.image.width = 128;
    scene.image.height = 128;
    scene
}

fn small_search() -> RangeOptions {
    RangeOptions { start_views: 4, scan_views: 48, candidates: 3, certify_views: 16, ..RangeOptions::default() }
}

#[test]
fn a_mesh_refined_over_the_range_holds_at_views_it_never_saw_and_one_views_mesh_does_not() {
    let (ctx, renderer) = gpu();
    let scene = turning_sphere();
    let mesh = load_mesh(&scene).unwrap();
    let range = ViewRange::parse("rotation_y_deg=0:360").unwrap();
    let declared = DeclaredViews { base: scene.clone(), range: range.clone(), options: small_search() };
    let options = RefineOptions { max_uniform_level: 0, ..RefineOptions::default() };
    let target = RefineTarget {
        name: "range".into(),
        source: "a turning sphere".into(),
        views: Vec::new(),
        mesh: mesh.clone(),
        range: Some(declared.clone()),
    };
    let r = refine(ctx, renderer, &target, &options, &shading_study::study::Silent).unwrap();
    let report = r.report.range.as_ref().expect("a range report");
    assert_eq!(r.report.verdict, RefineVerdict::MeetsBudget, "{:?}", r.report.still_failing);
    assert!(r.report.meets_budget && report.certificate.holds);
    assert_eq!(report.certificate.views.len(), 16);
    assert!(report.worst.load <= 1.0, "the worst view found meets the budget: {:?}", report.worst);
    // The loop started from the CPU's bound: every triangle under 6/255 in 180 views.
    let bound = report.bound.expect("the bound ran");
    assert!(bound.converged && bound.worst <= bound.target && bound.views == 180, "{bound:?}");
    assert!(r.mesh.vertex_count() >= bound.vertices as usize);
    // The certificate's views are the seeded draw, none of them a view refined for.
    let drawn = random_views(&range, 16, report.certificate.seed);
    let certified: Vec<Vec<f64>> = report.certificate.views.iter().map(|v| v.point.clone()).collect();
    assert_eq!(certified, drawn);
    let refined_names: Vec<String> = r.report.views.clone();
    assert!(report.certificate.views.iter().all(|v| !refined_names.contains(&v.judged.view)));
    // Pictured: the worst view, then four of the starting grid (every view at fixed views).
    let pictured = r.report.pictured_views();
    assert_eq!(pictured.len(), 5, "{pictured:?}");
    assert_eq!(pictured[0], format!("worst view ({})", report.worst.judged.view));
    assert_eq!(&pictured[1..], ["rotation_y_deg=0", "rotation_y_deg=90", "rotation_y_deg=180", "rotation_y_deg=270"]);
    assert_eq!(r.pictures.len(), 5);
    // The refined views start on the 90° grid.
    assert_eq!(
        &refined_names[..4],
        ["rotation_y_deg=0", "rotation_y_deg=90", "rotation_y_deg=180", "rotation_y_deg=270"]
    );

    // Independently: a fresh draw the loop never saw, judged on the refined mesh...
    let fresh = random_views(&range, 12, 4242);
    let held = judge_range_views(renderer, &declared, &mesh, &r.mesh, &r.origin, &fresh, &options).unwrap();
    let failing: Vec<&str> =
        held.iter().filter(|v| !v.judged.failures.is_empty()).map(|v| v.judged.view.as_str()).collect();
    assert!(failing.is_empty(), "held-out views over budget on the range's mesh: {failing:?}");
    // The rendered error agrees with the bound: nowhere far above its target (the views
    // fall between the bound's, a pixel between its points).
    for v in &held {
        assert!(
            v.judged.measured.max <= bound.target + 2.0 / 255.0,
            "{}: {}",
            v.judged.view,
            v.judged.measured.max * 255.0
        );
    }

    // ...where the mesh refined for the view at 0° alone breaks the budget somewhere.
    let one = RefineTarget {
        name: "one".into(),
        source: "a turning sphere at 0°".into(),
        views: vec![View { name: "0".into(), scene: scene.clone() }],
        mesh: mesh.clone(),
        range: None,
    };
    let single = refine(ctx, renderer, &one, &options, &shading_study::study::Silent).unwrap();
    assert!(single.report.meets_budget, "the one view is met");
    let held = judge_range_views(renderer, &declared, &mesh, &single.mesh, &single.origin, &fresh, &options).unwrap();
    assert!(
        held.iter().any(|v| !v.judged.failures.is_empty()),
        "one view's mesh ({} vertices) should break the budget at some turn",
        single.mesh.vertex_count()
    );
    assert!(r.mesh.vertex_count() > single.mesh.vertex_count());
}

#[test]
fn a_scene_declares_its_views_and_bad_ranges_name_their_field() {
    let scene = Scene::from_json(r#"{"views": {"rotation_y_deg": [0, 360]}}"#, "s.json".as_ref()).unwrap();
    assert_eq!(scene.views, Some(ViewRange::parse("rotation_y_deg=0:360").unwrap()));
    let bad = Scene::from_json(r#"{"views": {"camera_elevation_deg": [-90, 10]}}"#, "s.json".as_ref()).unwrap_err();
    assert_eq!(bad.field, "views.camera_elevation_deg");
    assert!(bad.message.contains("(-90, 90)"), "{}", bad.message);
    let bad = Scene::from_json(r#"{"views": {"spin": [0, 1]}}"#, "s.json".as_ref()).unwrap_err();
    assert!(bad.to_string().contains("views"), "{bad}");
    // A scene without views writes none, so its bytes are unchanged.
    assert!(!serde_json::to_string(&Scene::default()).unwrap().contains("views"));
}

#[test]
fn refine_refuses_a_bad_views_flag_before_the_gpu_opens() {
    let out = tempfile::tempdir().unwrap();
    let run = |views: &str| {
        assert_cmd::Command::cargo_bin("shading-study")
            .unwrap()
            .args(["refine", "--scene", "assets/scenes/exercise.json", "--views", views, "--out"])
            .arg(out.path())
            .output()
            .unwrap()
    };
    let o = run("rotation_y_deg=360:0");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("give [0, 360]"), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run("turn=0:1");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("rotation_y_deg"));
    assert!(!out.path().join("refine.json").exists());
}

#[test]
fn a_suites_refinement_of_a_turning_scene_is_refined_over_its_views_and_pictured_at_the_worst() {
    // A suite's refinement whose scene declares its views goes through the range, and the
    // page shows the pictures written: the worst view, then four of the starting grid.
    let dir = tempfile::tempdir().unwrap();
    let suite = dir.path().join("turning.json");
    std::fs::write(
        &suite,
        r#"{ "sweeps": [], "refine": [{ "name": "turning", "max_uniform_level": 0, "scene": {
              "object": { "mesh": { "icosphere": { "level": 1 } } },
              "image": { "width": 96, "height": 96 },
              "views": { "rotation_y_deg": [0, 360] } } }] }"#,
    )
    .unwrap();
    let out = dir.path().join("out");
    let outcome = crate::common::run_quick(&suite, &out).unwrap();
    let r = &outcome.summary.refinements[0];
    let range = r.range.as_ref().expect("refined over the scene's views");
    assert_eq!(range.range, "rotation_y_deg=0:360");
    assert_eq!(r.pictured.len(), 5);
    assert!(r.pictured[0].starts_with("worst view (rotation_y_deg="), "{:?}", r.pictured);
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    for k in 0..5 {
        let file = format!("refine/turning/heatmap-after-{k}.png");
        assert!(out.join(&file).is_file(), "{file}");
        assert!(page.contains(&file), "the page shows {file}");
    }
    assert!(!out.join("refine/turning/heatmap-after-5.png").exists());
    assert!(!page.contains("heatmap-after-5.png"));
}
