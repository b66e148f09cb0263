//! The scene's other lights: point, spot and directional, against the f64 equations on the
//! GPU, their attenuation factors at closed-form points, and their validation.

use std::path::Path;

use crate::gpu::{assert_gouraud_triangle, assert_phong_plane};
use shading_study::{
    mesh::plane, scene::DirectionalSpec, scene::PointSpec, scene::Rgb, scene::Space, scene::SpotSpec,
    shading::cone_factor, shading::range_window, shading::LightingParams, shading::Specialization, Light, MeshSource,
    Scene,
};

/// A camera-facing quad lit only by `lights`, seen from off-axis so world and camera
/// space differ.
fn lit_quad(lights: Vec<Light>) -> Scene {
    let mut scene = Scene::default();
    scene.object.mesh = MeshSource::Plane { quads: 1 };
    scene.ambient_light.color = Rgb([0.0; 3]);
    scene.directional_light.color = Rgb([0.0; 3]);
    scene.camera.eye = [0.4, 0.3, 3.0];
    scene.image.width = 64;
    scene.image.height = 64;
    scene.lights = lights;
    scene
}

fn point(position: [f64; 3], intensity: f64, range: Option<f64>) -> Light {
    Light::Point(PointSpec { position, intensity, range, space: Space::World, ..PointSpec::default() })
}

fn spot(inner: f64, outer: f64) -> Light {
    Light::Spot(SpotSpec {
        position: [0.1, 0.0, 1.0],
        direction: [0.0, 0.0, -1.0],
        inner_cone_deg: inner,
        outer_cone_deg: outer,
        space: Space::World,
        ..SpotSpec::default()
    })
}

#[test]
fn the_range_window_and_the_cone_factor_at_closed_form_points() {
    assert_eq!(range_window(2.0, Some(2.0)), 0.0, "nothing at the range");
    assert_eq!(range_window(3.0, Some(2.0)), 0.0, "nor beyond");
    // KHR_lights_punctual's text: max(min(1 − (d / range)⁴, 1), 0), unsquared.
    assert_eq!(range_window(1.0, Some(2.0)), 15.0 / 16.0, "1 − (1/2)⁴ at half the range");
    assert_eq!(range_window(0.0, Some(2.0)), 1.0);
    assert_eq!(range_window(1e9, None), 1.0, "no range: no window");
    let (inner, outer) = (20f64.to_radians().cos(), 30f64.to_radians().cos());
    assert_eq!(cone_factor(inner, inner, outer), 1.0, "full at the inner cone");
    assert_eq!(cone_factor(1.0, inner, outer), 1.0, "and inside it");
    assert_eq!(cone_factor(outer, inner, outer), 0.0, "dark at the outer cone");
    assert_eq!(cone_factor(0.0, inner, outer), 0.0, "and outside it");
    let halfway = 0.5 * (inner + outer);
    assert!((cone_factor(halfway, inner, outer) - 0.25).abs() < 1e-12, "t = ½ halfway in cos θ: t² = ¼");
    // A hard edge (inner = outer) divides by 1e-3, not 0.
    assert!((cone_factor(outer + 1e-4, outer, outer) - 0.01).abs() < 1e-9);
}

#[test]
fn phong_under_point_and_spot_lights_equals_the_f64_equations() {
    // The issue's pool: intensity 0.1 at 0.3 above the quad's centre; then one with a range
    // that cuts it, a spot whose cone edge crosses the quad, and all of them with a
    // directional light of the list at once.
    let directional = Light::Directional(DirectionalSpec {
        direction: [-0.3, -0.2, -1.0],
        intensity: 0.5,
        ..DirectionalSpec::default()
    });
    let scenes = [
        vec![point([0.0, 0.0, 0.3], 0.1, None)],
        vec![point([0.2, -0.1, 0.5], 0.3, Some(0.9))],
        vec![spot(20.0, 30.0)],
        vec![
            directional.clone(),
            point([0.0, 0.0, 0.3], 0.1, None),
            spot(20.0, 30.0),
            point([-0.5, 0.5, 0.4], 0.2, None),
        ],
    ];
    for lights in scenes {
        let scene = lit_quad(lights.clone());
        // One light is held to the directional light's 1e-5 (f32 interpolation of the
        // position, rounding of the sum); four at once sum four roundings, and llvmpipe's
        // GL measured 1.06e-5 on them: 2e-5.
        let tolerance = if lights.len() == 1 { 1e-5 } else { 2e-5 };
        let frame = assert_phong_plane(&scene, &plane(1), tolerance);
        let brightest = frame.color.iter().map(|c| c[1]).fold(0.0, f32::max);
        assert!(brightest > 0.3, "{lights:?}: the lights light nothing ({brightest})");
    }
}

#[test]
fn a_spot_lights_its_cone_and_nothing_outside() {
    let scene = lit_quad(vec![spot(20.0, 30.0)]);
    let (_, renderer) = crate::common::gpu();
    let frame = renderer.render_scene(&scene, &plane(1), shading_study::ShadingModel::Phong).unwrap();
    // The cone of half-angle 30° from 1 above the quad meets it in a disc of radius
    // tan 30° around (0.1, 0); the edge's pixels are where the f64 colour drops to 0.
    let (mut inside, mut outside) = (0, 0);
    for y in 0..frame.height {
        for x in 0..frame.width {
            let i = frame.index(x, y);
            if !frame.is_covered(i) {
                continue;
            }
            let (p, n) = crate::gpu::plane_point(&scene, &plane(1), x, y);
            let world = scene.view_matrix().inverse().transform_point3(p);
            let radius = (world.x - 0.1).hypot(world.y);
            let lit = crate::oracle::lit(&scene, p, n)[..3].iter().any(|&c| c > 0.0);
            if radius < 30f64.to_radians().tan() - 0.02 {
                inside += 1;
                assert!(lit && frame.color[i][1] > 0.0, "pixel ({x}, {y}) inside the cone is dark");
            } else if radius > 30f64.to_radians().tan() + 0.02 {
                outside += 1;
                assert!(!lit && frame.color[i] == [0.0, 0.0, 0.0, 1.0], "pixel ({x}, {y}) outside the cone is lit");
            }
        }
    }
    assert!(inside > 100 && outside > 100, "{inside} pixels inside, {outside} outside");
}

#[test]
fn the_phong_pool_of_a_point_light_has_the_closed_form_peak_and_half_width() {
    // Intensity I at height h over a matte white plane seen straight down: the irradiance is
    // I·h/(h² + r²)^{3/2}, I/h² at the foot and half that at r = h·√(2^{2/3} − 1) ≈ 0.766 h.
    let (h, intensity) = (0.3, 0.05);
    let mut scene = lit_quad(vec![point([0.0, 0.0, h], intensity, None)]);
    scene.camera.eye = [0.0, 0.0, 3.0];
    scene.image.width = 128;
    scene.image.height = 128;
    scene.material = shading_study::scene::Material { color: Rgb([1.0; 3]), kd: 1.0, ks: 0.0, shininess: 60.0 };
    let (_, renderer) = crate::common::gpu();
    let frame = renderer.render_scene(&scene, &plane(1), shading_study::ShadingModel::Phong).unwrap();
    let (peak, half) = (intensity / (h * h), h * (2f64.powf(2.0 / 3.0) - 1.0).sqrt());
    let brightest = frame.color.iter().map(|c| f64::from(c[0])).fold(0.0, f64::max);
    // The pixel centres nearest the foot lie half a pixel off each axis: r ≈ 0.014, where
    // the pool is 0.3 % below its peak.
    assert!(brightest <= peak && brightest > 0.99 * peak, "peak {brightest}, closed form {peak}");
    let to_world = scene.view_matrix().inverse();
    let (mut inside, mut outside) = (0, 0);
    for y in 0..frame.height {
        for x in 0..frame.width {
            let i = frame.index(x, y);
            let (p, _) = crate::gpu::plane_point(&scene, &plane(1), x, y);
            let world = to_world.transform_point3(p);
            let (r, value) = (world.x.hypot(world.y), f64::from(frame.color[i][0]));
            if r < half - 0.005 {
                inside += 1;
                assert!(value > peak / 2.0, "({x}, {y}) at r = {r:.4} inside the half width {half:.4}: {value}");
            } else if r > half + 0.005 && frame.is_covered(i) {
                outside += 1;
                assert!(value < peak / 2.0, "({x}, {y}) at r = {r:.4} outside the half width {half:.4}: {value}");
            }
        }
    }
    assert!(inside > 300 && outside > 3000, "{inside} pixels inside the half width, {outside} outside");
}

#[test]
fn the_crates_f64_lighting_equals_the_oracle_everywhere() {
    // The crate's f64 reference (what the grade, the refinement's bound and the stability
    // probe judge with) and the oracle, written apart, agree at points all over a scene
    // with every kind of light in both spaces.
    let directional = Light::Directional(DirectionalSpec {
        direction: [-0.3, -0.2, -1.0],
        intensity: 0.5,
        space: Space::Camera,
        ..DirectionalSpec::default()
    });
    let mut scene = lit_quad(vec![
        directional,
        point([0.2, -0.1, 0.5], 0.3, Some(0.9)),
        spot(20.0, 30.0),
        Light::Spot(SpotSpec { range: Some(1.5), ..SpotSpec::default() }),
    ]);
    scene.directional_light.color = Rgb([1.0, 0.8, 0.6]);
    scene.ambient_light.color = Rgb([0.1, 0.1, 0.1]);
    let params = LightingParams::from_scene(&scene);
    let mut checked = 0;
    for k in 0..2000u32 {
        // A low-discrepancy walk over positions in front of the camera and normals.
        let f = |a: f64| (f64::from(k) * a).fract();
        let p = glam::DVec3::new(2.0 * f(0.754_877_7) - 1.0, 2.0 * f(0.569_840_3) - 1.0, -1.0 - 3.0 * f(0.618_034));
        let n = glam::DVec3::new(2.0 * f(0.414_213_6) - 1.0, 2.0 * f(0.732_050_8) - 1.0, f(0.236_068) + 0.05);
        let crate_says = shading_study::shading::shade(&params, p, n).color;
        let oracle = crate::oracle::lit(&scene, p, n);
        let gap = (crate_says - glam::DVec3::new(oracle[0], oracle[1], oracle[2])).abs().max_element();
        assert!(gap < 1e-12, "at {p:?}, n {n:?}: the crate gives {crate_says:?}, the oracle {oracle:?}");
        checked += usize::from(oracle[..3].iter().any(|&c| c > 0.2));
    }
    assert!(checked > 500, "only {checked} of the points are lit");
}

#[test]
fn gouraud_under_a_point_light_interpolates_the_f64_vertex_colours() {
    let mut scene = lit_quad(vec![point([0.2, 0.1, 1.2], 0.8, None), spot(10.0, 40.0)]);
    scene.image.width = 96;
    scene.image.height = 80;
    scene.material.shininess = 10.0;
    assert_gouraud_triangle(&scene, 1e-4);
}

#[test]
fn lights_in_world_space_are_moved_into_camera_space() {
    let world = lit_quad(vec![point([0.3, 0.2, 0.5], 1.0, None)]);
    let camera_position = world.view_matrix().transform_point3(glam::DVec3::new(0.3, 0.2, 0.5));
    let mut camera = world.clone();
    camera.lights = vec![Light::Point(PointSpec {
        position: camera_position.to_array(),
        space: Space::Camera,
        ..PointSpec::default()
    })];
    let (a, b) = (LightingParams::from_scene(&world), LightingParams::from_scene(&camera));
    assert!((a.lights[0].position - b.lights[0].position).length() < 1e-12);
    assert!((a.lights[0].position - glam::DVec3::new(0.3, 0.2, 0.5)).length() > 0.1, "the camera is off-axis");
}

#[test]
fn a_pipeline_compiles_only_the_lights_the_scene_has() {
    let scene = lit_quad(vec![spot(20.0, 30.0), point([0.0; 3], 1.0, None), point([0.0; 3], 1.0, None)]);
    let s = Specialization::for_scene(&scene);
    assert_eq!((s.directional_lights, s.point_lights, s.spot_lights), (0, 2, 1));
    // The exercise light is black, but the others light diffuse and specular terms.
    assert!(s.diffuse && s.specular && !s.ambient);
    // The exercise needs no loop: its specialization (and its JSON) is what it was.
    assert_eq!(Specialization::for_scene(&Scene::default()), Specialization::GENERAL);
    assert_eq!(
        serde_json::to_string(&Specialization::GENERAL).unwrap(),
        r#"{"ambient":true,"diffuse":true,"specular":true}"#
    );
    // The uniforms hold them directional, point, spot.
    let kinds: Vec<_> = LightingParams::from_scene(&scene).lights.iter().map(|l| l.kind).collect();
    use shading_study::shading::LightKind::{Point, Spot};
    assert_eq!(kinds, [Point, Point, Spot]);
}

fn error_of(json: &str) -> String {
    Scene::from_json(json, Path::new("scenes/test.json")).expect_err(json).to_string()
}

#[test]
fn bad_lights_name_the_field_and_the_fix() {
    let nine = format!(r#"{{"lights": [{}]}}"#, [r#"{"point": {}}"#; 9].join(", "));
    let cases = [
        (r#"{"lights": [{"point": {"intensity": -1}}]}"#, "lights[0].point.intensity", "negative"),
        (r#"{"lights": [{"point": {"range": -2}}]}"#, "lights[0].point.range", "> 0"),
        (r#"{"lights": [{"point": {"range": 0}}]}"#, "lights[0].point.range", "> 0"),
        (
            r#"{"lights": [{"point": {}}, {"spot": {"inner_cone_deg": 30, "outer_cone_deg": 20}}]}"#,
            "lights[1].spot.outer_cone_deg",
            "above inner_cone_deg",
        ),
        (
            r#"{"lights": [{"spot": {"inner_cone_deg": 20, "outer_cone_deg": 20}}]}"#,
            "lights[0].spot.outer_cone_deg",
            "above",
        ),
        (r#"{"lights": [{"spot": {"outer_cone_deg": 91}}]}"#, "lights[0].spot.outer_cone_deg", "at most 90"),
        (r#"{"lights": [{"spot": {"inner_cone_deg": -1}}]}"#, "lights[0].spot.inner_cone_deg", "0..90"),
        (
            r#"{"lights": [{"spot": {"inner_cone_deg": 90, "outer_cone_deg": 90}}]}"#,
            "lights[0].spot.inner_cone_deg",
            "0..90",
        ),
        (r#"{"lights": [{"spot": {"range": 1e999}}]}"#, "lights[0].spot.range", "out of range"),
        (r#"{"lights": [{"spot": {"direction": [0, 1e999, -1]}}]}"#, "lights[0].spot.direction", "out of range"),
        (r#"{"lights": [{"directional": {"intensity": -0.5}}]}"#, "lights[0].directional.intensity", "negative"),
        (r#"{"lights": [{"spot": {"direction": [0, 0, 0]}}]}"#, "lights[0].spot.direction", "zero-length"),
        (
            r#"{"lights": [{"directional": {"direction": [0, 0, 0]}}]}"#,
            "lights[0].directional.direction",
            "zero-length",
        ),
        (r#"{"lights": [{"point": {"color": [2, 0, 0]}}]}"#, "lights[0].point.color", "0..1"),
        (r#"{"lights": [{"point": {"position": [0, 0, 1e999]}}]}"#, "lights[0].point.position", "out of range"),
        (nine.as_str(), "lights", "at most 8"),
    ];
    for (json, field, fix) in cases {
        let message = error_of(json);
        assert!(message.starts_with(&format!("scenes/test.json: {field}")), "{json} gave: {message}");
        assert!(message.contains(fix), "{json} gave: {message}");
        assert!(!message.contains('\n'), "multi-line message: {message}");
    }
    for (json, unknown) in [
        (r#"{"lights": [{"point": {"positon": [0, 0, 1]}}]}"#, "positon"),
        (r#"{"lights": [{"area": {}}]}"#, "area"),
        (r#"{"lights": [{"point": {"space": "object"}}]}"#, "object"),
    ] {
        let message = error_of(json);
        assert!(message.contains(unknown) && message.contains("lights"), "{json} gave: {message}");
    }
    // Eight, the most, are accepted.
    let eight = format!(r#"{{"lights": [{}]}}"#, [r#"{"point": {}}"#; 8].join(", "));
    assert_eq!(Scene::from_json(&eight, Path::new("s.json")).unwrap().lights.len(), 8);
    // A valid list round-trips, and an absent one is not written.
    let scene = Scene::from_json(r#"{"lights": [{"spot": {"range": 4}}]}"#, Path::new("s.json")).unwrap();
    let text = serde_json::to_string(&scene).unwrap();
    assert_eq!(Scene::from_json(&text, Path::new("s.json")).unwrap(), scene);
    assert!(!serde_json::to_string(&Scene::default()).unwrap().contains("lights"));
}

#[test]
fn non_finite_light_values_of_a_code_built_scene_are_refused_by_field() {
    use shading_study::scene::{DirectionalSpec, Light, PointSpec, Rgb, SpotSpec};
    let refused = |light: Light, field: &str| {
        let scene = Scene { lights: vec![light], ..Default::default() };
        let message = scene.validate("<scene>").unwrap_err().to_string();
        assert!(message.starts_with(&format!("<scene>: lights[0].{field}: ")), "{message}");
    };
    let (nan, inf) = (f64::NAN, f64::INFINITY);
    refused(Light::Point(PointSpec { range: Some(inf), ..Default::default() }), "point.range");
    refused(Light::Point(PointSpec { range: Some(nan), ..Default::default() }), "point.range");
    refused(Light::Point(PointSpec { position: [nan, 0.0, 0.0], ..Default::default() }), "point.position");
    refused(Light::Point(PointSpec { intensity: nan, ..Default::default() }), "point.intensity");
    refused(Light::Spot(SpotSpec { direction: [0.0, inf, -1.0], ..Default::default() }), "spot.direction");
    refused(Light::Spot(SpotSpec { inner_cone_deg: nan, ..Default::default() }), "spot.inner_cone_deg");
    refused(Light::Spot(SpotSpec { outer_cone_deg: nan, ..Default::default() }), "spot.outer_cone_deg");
    refused(Light::Spot(SpotSpec { outer_cone_deg: inf, ..Default::default() }), "spot.outer_cone_deg");
    refused(Light::Directional(DirectionalSpec { intensity: inf, ..Default::default() }), "directional.intensity");
    refused(
        Light::Directional(DirectionalSpec { color: Rgb([nan, 0.0, 0.0]), ..Default::default() }),
        "directional.color",
    );
}

#[test]
fn gouraud_on_one_quad_loses_a_close_point_lights_pool_and_the_budget_sees_it() {
    // The issue's case: intensity 0.1 at 0.3 above the quad's centre, seen head-on from 3.
    let mut scene = lit_quad(vec![point([0.0, 0.0, 0.3], 0.1, None)]);
    scene.camera.eye = [0.0, 0.0, 3.0];
    scene.image.width = 128;
    scene.image.height = 128;
    let (_, renderer) = crate::common::gpu();
    let judge = |quads: u32| {
        let mesh = plane(quads);
        let prepared = renderer.prepare(&scene, &mesh).unwrap();
        let g = renderer.render(&prepared, shading_study::ShadingModel::Gouraud).unwrap();
        let p = renderer.render(&prepared, shading_study::ShadingModel::Phong).unwrap();
        let options = shading_study::DiffOptions { flip: false, ..Default::default() };
        let d = shading_study::diff(&p, &g, &options, None).unwrap();
        let measured = shading_study::Measured::of(&d);
        let failed: Vec<&str> = shading_study::study::failures(&measured, &shading_study::Budget::default())
            .iter()
            .map(|f| f.criterion.name())
            .collect();
        (d.light_pools.expect("the point light lights a pool").highlights, failed)
    };
    // One quad: the four corners are 1.4 units from the light, the centre 0.3; the pool
    // (diffuse 0.7·0.1/0.09 = 0.78 at its centre) is lost.
    let (pools, failed) = judge(1);
    assert_eq!(pools.regions.len(), 1);
    assert_eq!(pools.regions[0].verdict, Some(shading_study::diff::Verdict::Missed));
    assert!(pools.max_error > 0.7, "{}", pools.max_error);
    assert!(failed.contains(&"missed") && failed.contains(&"highlight_max"), "{failed:?}");
    // 256 quads per side sample it finely enough to meet the budget.
    let (pools, failed) = judge(256);
    assert_eq!(pools.regions[0].verdict, Some(shading_study::diff::Verdict::Captured));
    assert!(failed.is_empty(), "{failed:?}, pool error {}", pools.max_error);
}

const LIGHT_SWEEPS: [&str; 3] = ["point-light-height", "spot-cone-edge", "spot-cone-sphere"];

/// The default suite's light sweeps alone, run through the application as `run` does
/// (once for every test that reads them).
fn light_sweeps() -> &'static shading_study::study::SuiteOutcome {
    static OUTCOME: std::sync::OnceLock<shading_study::study::SuiteOutcome> = std::sync::OnceLock::new();
    OUTCOME.get_or_init(run_light_sweeps)
}

fn run_light_sweeps() -> shading_study::study::SuiteOutcome {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let default: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("assets/suites/default.json")).unwrap()).unwrap();
    let mut sweeps: Vec<serde_json::Value> = default["sweeps"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| LIGHT_SWEEPS.contains(&s["name"].as_str().unwrap()))
        .cloned()
        .collect();
    assert_eq!(sweeps.len(), LIGHT_SWEEPS.len(), "the default suite has every light sweep");
    for sweep in &mut sweeps {
        let scene = root.join("assets/suites").join(sweep["scene"].as_str().unwrap());
        sweep["scene"] = serde_json::Value::from(scene.to_str().unwrap());
    }
    let dir = tempfile::tempdir().unwrap();
    let suite = dir.path().join("lights.json");
    std::fs::write(&suite, serde_json::json!({ "sweeps": sweeps }).to_string()).unwrap();
    crate::common::run_quick(&suite, &dir.path().join("out")).unwrap()
}

#[test]
fn the_required_tessellation_follows_the_light_the_height_law_and_the_cone_edge() {
    let summary = &light_sweeps().summary;
    let required = |sweep: &str| -> Vec<(f64, Option<f64>)> {
        let s = summary.sweeps.iter().find(|s| s.name == sweep).unwrap();
        s.answers.iter().map(|a| (a.series_value.unwrap(), a.answer.gouraud_required)).collect()
    };
    // A closer light (the intensity scaled as h², so the pool's peak stays 0.7 and nothing
    // clamps) needs a finer plane; the spacing 2 / quads fits h^k with k within 1 ± 0.3.
    let point = required("point-light-height");
    let quads: Vec<f64> = point.iter().map(|p| p.1.expect("Gouraud meets the budget at some tessellation")).collect();
    assert_eq!(point.iter().map(|p| p.0).collect::<Vec<_>>(), [0.1, 0.3, 1.0]);
    assert!(quads.windows(2).all(|w| w[0] >= w[1]) && quads[0] > quads[2], "required quads {quads:?}");
    let sweep = summary.sweeps.iter().find(|s| s.name == "point-light-height").unwrap();
    let spacings = shading_study::study::required_spacings(summary, sweep);
    assert_eq!(spacings.len(), 3);
    assert!(spacings.iter().zip(&quads).all(|(s, q)| (s.1 - 2.0 / q).abs() < 1e-12));
    let (k, _) = shading_study::study::power_law(&spacings).unwrap();
    assert!((k - 1.0).abs() <= 0.3, "spacing ∝ h^{k}");
    // A sharper cone edge (inner → outer = 30°) never needs a coarser plane, and the
    // sharpest needs a finer one than a soft cone.
    // So on the sphere (inner → outer = 12°), whose curvature the cone's edge crosses.
    for (sweep, inner) in [("spot-cone-edge", [0.0, 20.0, 28.0]), ("spot-cone-sphere", [0.0, 8.0, 11.0])] {
        let spot = required(sweep);
        let levels: Vec<f64> = spot.iter().map(|s| s.1.unwrap_or(f64::INFINITY)).collect();
        assert_eq!(spot.iter().map(|s| s.0).collect::<Vec<_>>(), inner);
        assert!(levels.windows(2).all(|w| w[0] <= w[1]) && levels[2] > levels[0], "{sweep}: required {levels:?}");
    }
}

#[test]
fn the_findings_time_ratio_is_the_measurement_the_statement_quotes() {
    // Where both models of the chosen configuration were re-measured as finalists, the
    // FINDINGS column is their ratio in that round, as the statement's own ratios are. Which
    // answers have such a round depends on the machine's timings, so one is given here.
    use shading_study::{gpu::Timing, report::FinalistPass, report::FinalistRound, ShadingModel};
    let outcome = light_sweeps();
    let stability = shading_study::report::StabilityReport {
        schema: shading_study::report::STABILITY_SCHEMA.into(),
        adapter: outcome.summary.adapter.clone(),
        cases: Vec::new(),
    };
    let one_reference = |a: &&shading_study::report::TimedAnswer| {
        outcome
            .summary
            .sweeps
            .iter()
            .any(|s| s.name == a.sweep && s.reference_per == shading_study::report::ReferencePer::Sweep)
    };
    let answer = outcome.timings.answers.iter().filter(one_reference).find(|a| !a.chosen.is_empty()).unwrap();
    let case = answer.chosen[0].choice.case.clone();
    let cell = |timings: &shading_study::TimingsReport| {
        let findings = shading_study::presentation::findings(&outcome.summary, timings, &stability);
        let row = findings.lines().find(|l| l.contains(&answer.statement)).expect("the answer's row").to_owned();
        row.rsplit('|').nth(2).unwrap().trim().to_owned()
    };
    let mut timings = outcome.timings.clone();
    timings.finalists.retain(|r| !(r.sweep == answer.sweep && r.series_value == answer.series_value));
    let without_round = cell(&timings);
    let phong = if without_round == "3.50×" { 9.0 } else { 7.0 };
    let timing = |min: f64| Timing {
        median: min,
        median_low: min,
        median_high: min,
        min,
        min_high: min,
        max: min,
        repetitions: 1,
    };
    let pass = |model, ms| FinalistPass { case: case.clone(), model, gpu_time_ms: Some(timing(ms)) };
    timings.finalists.push(FinalistRound {
        sweep: answer.sweep.clone(),
        series_value: answer.series_value,
        value: None,
        rounds: 1,
        passes: vec![pass(ShadingModel::Gouraud, 2.0), pass(ShadingModel::Phong, phong)],
        order: vec![0, 1],
        error: None,
    });
    assert_eq!(cell(&timings), format!("{:.2}×", phong / 2.0), "{}", answer.statement);
    // A round holding only one of the two models leaves the first measurement's ratio.
    timings.finalists.last_mut().unwrap().passes.pop();
    assert_eq!(cell(&timings), without_round);
}

#[test]
fn refine_works_under_point_lights() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("lit.json");
    let lit = r#"{"image": {"width": 96, "height": 96},
        "lights": [{"point": {"position": [0.9, 0.7, 1.2], "intensity": 0.35, "space": "world"}}]}"#;
    std::fs::write(&scene, lit).unwrap();
    let out = dir.path().join("refined");
    let output = crate::common::study()
        .args(["refine", "--quiet", "--max-uniform-level", "2", "--scene"])
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    // 0: the budget is met; 1: it is not, said in refine.json. Either way the loop ran.
    assert!(matches!(output.status.code(), Some(0 | 1)), "{}", String::from_utf8_lossy(&output.stderr));
    let report: shading_study::RefineReport =
        serde_json::from_str(&std::fs::read_to_string(out.join("refine.json")).unwrap()).unwrap();
    assert!(report.iterations.len() >= 2, "{}", report.statement);
    assert!(report.refined.vertices > report.iterations[0].mesh.vertices, "{}", report.statement);
    assert!(out.join("refined.obj").is_file());
}

#[test]
fn refinement_splits_where_a_lit_pool_breaks_the_budget() {
    // The exercise with three point lights at 512 × 512: its pools' pixels are marked for
    // splitting as highlights' are, so refinement meets the budget (it stopped with 5 pools
    // distorted when only highlights were marked).
    let dir = tempfile::tempdir().unwrap();
    let output = crate::common::study()
        .args(["refine", "--quiet", "--max-uniform-level", "0", "--scene", "assets/scenes/exercise-point-lights.json"])
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(0), "{}", String::from_utf8_lossy(&output.stderr));
    let report: shading_study::RefineReport =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("refine.json")).unwrap()).unwrap();
    assert!(report.meets_budget, "{}", report.statement);
    assert!(report.refined.vertices < 40_000, "{}", report.statement);
}
