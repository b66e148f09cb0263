//! The command line end to end: bad input exits 2 with one line naming the input and the
//! fix; good input writes the promised files.

use std::path::Path;

use crate::common::study;
use assert_cmd::Command;

/// stderr's lines.
fn messages(stderr: &[u8]) -> Vec<String> {
    String::from_utf8_lossy(stderr).lines().map(str::to_owned).collect()
}

/// Runs `render` on a scene and expects exit 2 with exactly one error line containing
/// every one of `expected`.
fn assert_bad_input(dir: &Path, scene_json: &str, expected: &[&str]) {
    let scene = dir.join("scene.json");
    std::fs::write(&scene, scene_json).unwrap();
    let out = dir.join("out");
    let output = study().args(["render", "--scene"]).arg(&scene).arg("--out").arg(&out).output().unwrap();
    let lines = messages(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{scene_json}: {lines:?}");
    assert_eq!(lines.len(), 1, "{scene_json}: expected one line, got {lines:?}");
    assert!(lines[0].starts_with("Error: "), "{lines:?}");
    for needle in expected {
        assert!(lines[0].contains(needle), "{scene_json}: {:?} lacks {needle:?}", lines[0]);
    }
    assert!(!out.join("gouraud.png").exists(), "output written despite the error");
}

#[test]
fn bad_scenes_exit_2_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases: &[(&str, &[&str])] = &[
        ("{\"material\": {\"kd\": 0.5,,}}", &["scene.json", "line 1 column", "malformed JSON"]),
        (r#"{"materia": {}}"#, &["scene.json", "unknown field `materia`", "`material`"]),
        (r#"{"material": {"kd": "x"}}"#, &["material.kd", "invalid type"]),
        (r#"{"directional_light": {"direction": [0, 0, 0]}}"#, &["directional_light.direction", "zero-length"]),
        (r#"{"material": {"shininess": -1}}"#, &["material.shininess", "negative"]),
        (r#"{"image": {"width": 0}}"#, &["image.width", "at least 1"]),
        (r#"{"camera": {"near": -1}}"#, &["camera.near", "> 0"]),
        (r#"{"camera": {"far": 0.05}}"#, &["camera.far", "camera.near"]),
        (r#"{"camera": {"target": [0, 0, 3.5]}}"#, &["camera.target", "equals camera.eye"]),
        (r#"{"camera": {"far": 1e400}}"#, &["camera.far", "number out of range"]),
        (r#"{"objects": []}"#, &["objects", "is an empty list, so the scene would draw nothing"]),
    ];
    for (json, expected) in cases {
        assert_bad_input(d, json, expected);
    }
    // A name with a newline and a tab in it stays on the one line, escaped.
    let named = r#"{"objects": [{"name": "a\nb\tc"}, {"name": "a\nb\tc"}]}"#;
    assert_bad_input(d, named, &["objects[1].name", r"`a\nb\tc`", "its own name"]);
}

#[test]
fn bad_meshes_exit_2_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let write = |name: &str, text: &str| std::fs::write(d.join(name), text).unwrap();
    write("malformed.obj", "v 0 0 0\nv 1 0\n");
    write("nan.obj", "v 0 0 0\nv 1 0 0\nv 0 NaN 0\nf 1 2 3\n");
    write("empty.obj", "");
    write("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    write("zero-normal.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nf 1//1 2//1 3//1\n");
    let scene = |obj: &str| format!(r#"{{"object": {{"mesh": {{"obj": "{obj}"}}}}}}"#);
    assert_bad_input(d, &scene("missing.obj"), &["missing.obj", "cannot read", "check the path"]);
    assert_bad_input(d, &scene("malformed.obj"), &["malformed.obj", "line 2"]);
    assert_bad_input(d, &scene("nan.obj"), &["nan.obj", "line 3", "not finite"]);
    assert_bad_input(d, &scene("empty.obj"), &["empty.obj", "no triangles"]);
    assert_bad_input(d, &scene("range.obj"), &["range.obj", "line 4", "vertex index 9"]);
    assert_bad_input(d, &scene("zero-normal.obj"), &["zero-normal.obj", "line 4", "zero-length"]);
    assert_bad_input(d, &scene("."), &["cannot read", "folder"]);
}

#[test]
fn missing_or_folder_scene_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    for scene in [dir.path().join("nope.json"), dir.path().to_owned()] {
        let output = study().args(["render", "--scene"]).arg(&scene).args(["--out", "unused"]).output().unwrap();
        let lines = messages(&output.stderr);
        assert_eq!(output.status.code(), Some(2));
        assert_eq!(lines.len(), 1, "{lines:?}");
        assert!(lines[0].contains(&scene.display().to_string()) && lines[0].contains("cannot read"), "{lines:?}");
    }
}

#[test]
fn no_adapter_exits_2_and_names_the_driver_to_install() {
    // Vulkan only, with the Vulkan loader pointed at no driver: no adapter.
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.json");
    std::fs::write(&scene, "{}").unwrap();
    let output = study()
        .env("WGPU_BACKEND", "vulkan")
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .args(["render", "--scene"])
        .arg(&scene)
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    let lines = messages(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{lines:?}");
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(lines[0].contains("no GPU adapter") && lines[0].contains("mesa-vulkan-drivers"), "{lines:?}");
}

#[test]
fn image_beyond_the_device_limit_exits_2_and_says_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("huge.json");
    std::fs::write(&scene, r#"{"image": {"width": 1000000, "height": 8}}"#).unwrap();
    let output = study().args(["render", "--scene"]).arg(&scene).arg("--out").arg(dir.path()).output().unwrap();
    let lines = messages(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{lines:?}");
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(lines[0].contains("huge.json: image.width: 1000000 exceeds"), "{lines:?}");
    assert!(lines[0].contains("pixels; use ≤"), "{lines:?}");
}

#[test]
fn unwritable_output_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.json");
    std::fs::write(&scene, r#"{"image": {"width": 16, "height": 16}}"#).unwrap();
    // A file where the output folder should be.
    let blocker = dir.path().join("blocker");
    std::fs::write(&blocker, "").unwrap();
    let output =
        study().args(["render", "--scene"]).arg(&scene).arg("--out").arg(blocker.join("out")).output().unwrap();
    let lines = messages(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{lines:?}");
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(lines[0].contains("blocker") && lines[0].contains("cannot write"), "{lines:?}");
}

fn png_size(path: &Path) -> (u32, u32, image::ColorType) {
    let image = image::open(path).unwrap();
    (image.width(), image.height(), image.color())
}

#[test]
fn render_writes_the_chosen_models() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.json");
    std::fs::write(&scene, r#"{"image": {"width": 40, "height": 30}}"#).unwrap();
    let out = dir.path().join("out");
    study().args(["render", "--model", "gouraud", "--scene"]).arg(&scene).arg("--out").arg(&out).assert().success();
    assert_eq!(png_size(&out.join("gouraud.png")), (40, 30, image::ColorType::Rgb8));
    assert!(!out.join("phong.png").exists());
}

#[test]
fn run_writes_every_case_of_a_suite_file_and_reports_failed_cases() {
    let dir = tempfile::tempdir().unwrap();
    // A mesh whose every triangle is degenerate: it loads, and draws nothing.
    std::fs::write(
        dir.path().join("flat.obj"),
        "v 0 0 0\nv 1 0 0\nv 2 0 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1//1 3//1 2//1\n",
    )
    .unwrap();
    let suite = dir.path().join("mine.json");
    std::fs::write(
        &suite,
        r#"{"sweeps": [
            {"name": "small", "scene": {"image": {"width": 24, "height": 24}}},
            {"name": "sphere", "scene": {"object": {"mesh": {"icosphere": {"level": 2}}}, "image": {"width": 20, "height": 20}},
             "parameter": "material.shininess", "values": [10]},
            {"name": "flat", "scene": {"object": {"mesh": {"obj": "flat.obj"}}, "image": {"width": 20, "height": 20}}}
        ]}"#,
    )
    .unwrap();
    let out = dir.path().join("latest");
    let output = study()
        .args(["run", "--quiet", "--repetitions", "1", "--suite"])
        .arg(&suite)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    // One case's mesh draws nothing: it fails with that reason, the others complete, the
    // run exits 1.
    assert_eq!(output.status.code(), Some(1), "{:?}", messages(&output.stderr));
    let lines = messages(&output.stderr);
    assert!(
        lines.iter().any(|l| l.contains("case flat failed") && l.contains("draws nothing") && l.contains("degenerate")),
        "{lines:?}"
    );
    for (case, width) in [("small", 24), ("sphere/shininess-10", 20)] {
        for model in ["gouraud", "phong"] {
            assert_eq!(png_size(&out.join(case).join(format!("{model}.png"))).0, width);
        }
        let report: shading_study::DiffReport =
            serde_json::from_str(&std::fs::read_to_string(out.join(case).join("diff.json")).unwrap()).unwrap();
        assert_eq!((report.reference.as_str(), report.test.as_str(), report.width), ("phong", "gouraud", width));
    }
    let summary: shading_study::SummaryReport =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let statuses: Vec<&str> = summary.cases.iter().map(|c| c.outcome.status()).collect();
    assert_eq!(statuses, ["ok", "ok", "failed"]);
    let error = summary.cases[2].error().unwrap();
    assert!(error.contains("all 2 of its triangles are degenerate"), "{error}");
}

#[test]
fn a_clean_render_writes_nothing_to_stderr() {
    // Mesa's window-system probe complains when XDG_RUNTIME_DIR is unset; the tool gives
    // it a private runtime folder, so a user reads nothing that looks like an error.
    let dir = tempfile::tempdir().unwrap();
    let output = study()
        .env_remove("XDG_RUNTIME_DIR")
        .args(["render", "--scene", concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/exercise.json"), "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(output.status.success());
    assert_eq!(String::from_utf8_lossy(&output.stderr), "", "stderr of a clean render");
    crate::common::png(&dir.path().join("phong.png"), Some((512, 512)));
}

#[test]
fn a_bad_suite_exits_2_before_anything_renders_or_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            r#"{"name": "typo", "scene": {}, "parameter": "material.shinyness", "values": [10]}"#,
            vec!["sweep `typo`", "material.shinyness", "`color`, `kd`, `ks`, `shininess`"],
        ),
        (
            r#"{"name": "negative", "scene": {}, "parameter": "material.shininess", "values": [10, -5]}"#,
            vec!["sweep `negative`", "negative/shininess--5", "material.shininess", "-5 is negative"],
        ),
        (
            r#"{"name": "fraction", "scene": {}, "parameter": "object.subdivide", "values": [0, 1.5]}"#,
            vec!["sweep `fraction`", "object.subdivide", "1.5"],
        ),
        (
            r#"{"name": "series", "scene": {}, "parameter": "material.kd", "values": [0.5],
                "series": {"parameter": "camera.fov", "values": [30]}}"#,
            vec!["sweep `series`", "camera.fov", "`fov_y_deg`"],
        ),
        (
            r#"{"name": "index", "scene": {}, "parameter": "directional_light.direction.3", "values": [1]}"#,
            vec!["sweep `index`", "directional_light.direction", "3 elements"],
        ),
    ];
    for (sweep, expected) in cases {
        let suite = dir.path().join("bad-suite.json");
        std::fs::write(&suite, format!(r#"{{"sweeps": [{{"name": "fine", "scene": {{}}}}, {sweep}]}}"#)).unwrap();
        let out = dir.path().join("never");
        // An adapter name that matches nothing: the suite must be rejected before the GPU
        // is even opened.
        let output = study()
            .env("WGPU_ADAPTER_NAME", "no such adapter")
            .args(["run", "--suite"])
            .arg(&suite)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let lines = messages(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{lines:?}");
        assert_eq!(lines.len(), 1, "{lines:?}");
        for part in &expected {
            assert!(lines[0].contains(part), "{part:?} missing from {lines:?}");
        }
        assert!(!out.exists(), "the output folder was created");
    }
}

#[test]
fn the_built_in_suites_run_from_any_folder() {
    let elsewhere = tempfile::tempdir().unwrap();
    study()
        .current_dir(elsewhere.path())
        .args(["run", "--suite", "quick", "--quiet", "--no-flip", "--repetitions", "1", "--out", "latest"])
        .assert()
        .success();
    let summary: shading_study::SummaryReport =
        serde_json::from_str(&std::fs::read_to_string(elsewhere.path().join("latest/summary.json")).unwrap()).unwrap();
    assert_eq!((summary.suite.as_str(), summary.cases.len()), ("quick", 6));
    assert!(summary.cases.iter().all(|c| c.ran()));
    // A name that is neither built in nor a file: exit 2, naming the built-in ones.
    let output = study().current_dir(elsewhere.path()).args(["run", "--suite", "defualt"]).output().unwrap();
    let lines = messages(&output.stderr);
    assert_eq!(output.status.code(), Some(2));
    assert!(lines.len() == 1 && lines[0].contains("defualt") && lines[0].contains("default, quick"), "{lines:?}");
}

#[test]
fn wgpu_variables_that_name_nothing_here_exit_2_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let render = |variable: &str, value: &str| {
        study()
            .env(variable, value)
            .args(["render", "--scene", concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/exercise.json"), "--out"])
            .arg(dir.path())
            .output()
            .unwrap()
    };
    for (variable, value, expected) in [
        (
            "WGPU_ADAPTER_NAME",
            "nvidia",
            vec!["WGPU_ADAPTER_NAME=nvidia", "matches none of the adapters here", "llvmpipe"],
        ),
        (
            "WGPU_BACKEND",
            "bogus",
            vec!["WGPU_BACKEND=bogus", "`bogus` is not a backend", "use vulkan or gl", "llvmpipe"],
        ),
        ("WGPU_BACKEND", "metal", vec!["WGPU_BACKEND=metal", "not built into shading-study"]),
        ("WGPU_POWER_PREF", "turbo", vec!["WGPU_POWER_PREF=turbo", "low, high or none"]),
    ] {
        let output = render(variable, value);
        let lines = messages(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{variable}: {lines:?}");
        assert_eq!(lines.len(), 1, "{lines:?}");
        for part in &expected {
            assert!(lines[0].contains(part), "{part:?} missing from {lines:?}");
        }
    }
    // A name that matches picks that adapter.
    assert!(render("WGPU_ADAPTER_NAME", "LLVMPIPE").status.success());
}

#[test]
fn run_with_an_unknown_suite_exits_2() {
    let output = study().args(["run", "--suite", "no-such-suite"]).output().unwrap();
    let lines = messages(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{lines:?}");
    assert!(lines.len() == 1 && lines[0].contains("no-such-suite"), "{lines:?}");
}

fn write_png(path: &Path, width: u32, height: u32, pixel: impl Fn(u32, u32) -> [u8; 3]) {
    image::RgbImage::from_fn(width, height, |x, y| image::Rgb(pixel(x, y))).save(path).unwrap();
}

fn diff_command(reference: &Path, test: &Path, out: &Path) -> Command {
    let mut command = study();
    command.arg("diff").arg("--reference").arg(reference).arg("--test").arg(test).arg("--out").arg(out);
    command
}

#[test]
fn diff_of_two_pngs_writes_report_and_images() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, out) = (dir.path().join("a.png"), dir.path().join("b.png"), dir.path().join("out"));
    // One pixel in 100 differs by 64 levels.
    write_png(&a, 10, 10, |_, _| [100, 100, 100]);
    write_png(&b, 10, 10, |x, y| if (x, y) == (4, 2) { [164, 100, 100] } else { [100, 100, 100] });
    diff_command(&a, &b, &out).assert().success();
    let report: shading_study::DiffReport =
        serde_json::from_str(&std::fs::read_to_string(out.join("diff.json")).unwrap()).unwrap();
    let s = &report.color.max_channel;
    assert_eq!((s.count, s.max_at), (100, Some([4, 2])));
    assert!((s.max - 64.0 / 255.0).abs() < 1e-6);
    assert!(report.highlights.is_none() && report.attribution.is_none());
    assert_eq!(png_size(&out.join("heatmap.png")).0, 10 + 84);
    crate::common::png(&out.join("composite.png"), None);
    assert!(!out.join("highlights.png").exists(), "plain images have no highlights");
}

#[test]
fn diff_fail_above_exits_1_when_exceeded() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, out) = (dir.path().join("a.png"), dir.path().join("b.png"), dir.path().join("out"));
    write_png(&a, 8, 8, |_, _| [0, 0, 0]);
    write_png(&b, 8, 8, |_, _| [0, 4, 0]);
    // Every pixel is off by 4/255 ≈ 0.0157 > 0.0078.
    let output = diff_command(&a, &b, &out).args(["--fail-above", "p99=0.0078"]).output().unwrap();
    assert_eq!(output.status.code(), Some(1));
    let lines = messages(&output.stderr);
    assert!(lines.iter().any(|l| l.contains("p99") && l.contains("0.0078")), "{lines:?}");
    assert!(out.join("diff.json").exists(), "outputs are written before the verdict");
    diff_command(&a, &b, &out).args(["--fail-above", "p99=0.02", "--fail-above", "max=0.05"]).assert().success();
    let output = diff_command(&a, &b, &out).args(["--fail-above", "p98=0.1"]).output().unwrap();
    assert_eq!(output.status.code(), Some(2), "unknown metric is bad input");
}

#[test]
fn diff_computes_flip_on_request_or_for_a_flip_gate() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, out) = (dir.path().join("a.png"), dir.path().join("b.png"), dir.path().join("out"));
    write_png(&a, 16, 16, |_, _| [90, 90, 90]);
    write_png(&b, 16, 16, |x, _| if x < 8 { [90, 90, 90] } else { [200, 90, 90] });
    let flip = |out: &Path| -> serde_json::Value {
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("diff.json")).unwrap()).unwrap();
        report["flip"].clone()
    };
    diff_command(&a, &b, &out).assert().success();
    assert!(flip(&out).is_null(), "FLIP is off by default");
    // FLIP of an image against itself is 0 everywhere.
    diff_command(&a, &a, &out).arg("--flip").assert().success();
    assert_eq!(flip(&out)["mean"].as_f64(), Some(0.0));
    diff_command(&a, &b, &out).arg("--flip").assert().success();
    let mean = flip(&out)["mean"].as_f64().unwrap();
    assert!(mean > 0.0 && mean < 1.0, "{mean}");
    // A FLIP gate turns FLIP on by itself and fails on the differing half.
    let output = diff_command(&a, &b, &out).args(["--fail-above", "flip=0.001"]).output().unwrap();
    assert_eq!(output.status.code(), Some(1), "{:?}", messages(&output.stderr));
    assert_eq!(flip(&out)["mean"].as_f64(), Some(mean));
}

#[test]
fn diff_bad_inputs_exit_2_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (small, large, text) = (d.join("small.png"), d.join("large.png"), d.join("notes.png"));
    write_png(&small, 4, 4, |_, _| [0, 0, 0]);
    write_png(&large, 5, 4, |_, _| [0, 0, 0]);
    std::fs::write(&text, "not an image").unwrap();
    let cases: [(&Path, &Path, &[&str]); 4] = [
        (&small, &large, &["4×4", "5×4", "same size"]),
        (&small, &d.join("missing.png"), &["missing.png", "cannot read"]),
        (&text, &small, &["notes.png", "not a PNG image"]),
        (&small, d, &["cannot read", "folder"]),
    ];
    for (reference, test, expected) in cases {
        let output = diff_command(reference, test, &d.join("out")).output().unwrap();
        let lines = messages(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{lines:?}");
        assert_eq!(lines.len(), 1, "{lines:?}");
        for needle in expected {
            assert!(lines[0].contains(needle), "{:?} lacks {needle:?}", lines[0]);
        }
    }
}

#[test]
fn every_bad_fuzzy_form_exits_2_with_one_line_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let image = dir.path().join("a.png");
    write_png(&image, 4, 4, |_, _| [0, 0, 0]);
    let cases: [(&str, &str); 6] = [
        ("-1-2,0-100", "starts at -1, a negative bound"),
        ("0-2,-5", "starts at -5, a negative bound"),
        ("2-1,0", "smaller bound first"),
        ("0-256,0", "exceeds 255"),
        ("0-2", "is not MAXDIFF,PIXELS"),
        ("maxDiff=0-2;totalPixels=0", "`maxDiff` is not `maxDifference`"),
    ];
    for (annotation, expected) in cases {
        let out = dir.path().join("out");
        let output = diff_command(&image, &image, &out).args(["--fuzzy", annotation]).output().unwrap();
        let lines = messages(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "--fuzzy {annotation}: {lines:?}");
        assert_eq!(lines.len(), 1, "--fuzzy {annotation}: {lines:?}");
        assert!(lines[0].contains(expected), "--fuzzy {annotation}: {:?} lacks {expected:?}", lines[0]);
        assert!(!out.exists(), "--fuzzy {annotation} wrote {}", out.display());
    }
}

#[test]
fn run_takes_the_budget_from_flags_over_the_suite_over_the_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let suite = dir.path().join("budget.json");
    std::fs::write(
        &suite,
        r#"{"budget": {"p99": 0.02, "missed": 3, "coverage_mismatch": 0.01},
            "sweeps": [{"name": "small", "scene": {"image": {"width": 16, "height": 16}}}]}"#,
    )
    .unwrap();
    let out = dir.path().join("latest");
    study()
        .args([
            "run",
            "--quiet",
            "--no-flip",
            "--repetitions",
            "1",
            "--budget-missed",
            "1",
            "--budget-highlight-max",
            "0.1",
        ])
        .arg("--suite")
        .arg(&suite)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let summary: shading_study::SummaryReport =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let expected = shading_study::Budget {
        p99: 0.02,               // the suite's
        highlight_max: 0.1,      // the flag's
        missed: 1,               // the flag's over the suite's 3
        coverage_mismatch: 0.01, // the suite's
        ..shading_study::Budget::default()
    };
    assert_eq!(summary.budget, expected);
    assert_eq!((expected.attenuated, expected.spurious), (0, 0), "the defaults fill the rest");
}

#[test]
fn refine_writes_a_loadable_mesh_and_a_documented_deterministic_report() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("small.json");
    std::fs::write(&scene, r#"{"image": {"width": 96, "height": 96}}"#).unwrap();
    let out = dir.path().join("refined");
    let run = |out: &Path, extra: &[&str]| {
        study()
            .args(["refine", "--quiet", "--max-uniform-level", "2", "--scene"])
            .arg(&scene)
            .arg("--out")
            .arg(out)
            .args(extra)
            .output()
            .unwrap()
    };
    let output = run(&out, &[]);
    assert_eq!(output.status.code(), Some(0), "{:?}", messages(&output.stderr));
    for file in ["refined.obj", "refine.json", "timings.json"] {
        assert!(out.join(file).is_file(), "{file} missing");
    }
    // The wireframe is the 96 × 96 render; the heatmaps add their colour bar and reach the
    // bar's least height, 160 rows.
    crate::common::png(&out.join("wireframe.png"), Some((96, 96)));
    for file in ["heatmap-before.png", "heatmap-after.png"] {
        crate::common::png(&out.join(file), Some((96 + 84, 160)));
    }
    let text = std::fs::read_to_string(out.join("refine.json")).unwrap();
    // Every struct denies unknown fields: this fails on any field the docs do not know.
    let report: shading_study::RefineReport = serde_json::from_str(&text).unwrap();
    assert_eq!((report.schema.as_str(), report.verdict.name()), ("shading-study/refine/1", "meets the budget"));
    assert!(report.meets_budget && report.refined.vertices > report.original.vertices);
    let docs = include_str!("../../docs/report-format.md");
    let section = &docs[docs.find("## `refine.json`").unwrap()..];
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut keys = Vec::new();
    crate::common::collect_keys(&value, &mut |k| keys.push(k.to_owned()));
    let missing: Vec<&String> =
        keys.iter().filter(|k| !section.contains(&format!("`{k}`")) && !docs.contains(&format!("`{k}`"))).collect();
    assert!(missing.is_empty(), "docs/report-format.md does not describe {missing:?}");

    // The same run again writes the same mesh and report, byte for byte.
    let again = dir.path().join("again");
    assert_eq!(run(&again, &[]).status.code(), Some(0));
    for file in ["refined.obj", "refine.json"] {
        assert_eq!(std::fs::read(out.join(file)).unwrap(), std::fs::read(again.join(file)).unwrap(), "{file}");
    }

    // `render` loads the refined mesh.
    let refined_scene = dir.path().join("refined.json");
    std::fs::write(
        &refined_scene,
        r#"{"object": {"mesh": {"obj": "refined/refined.obj"}}, "image": {"width": 96, "height": 96}}"#,
    )
    .unwrap();
    study()
        .args(["render", "--model", "gouraud", "--scene"])
        .arg(&refined_scene)
        .arg("--out")
        .arg(dir.path().join("r"))
        .assert()
        .success();

    // A cap below what the budget needs: the budget is not met, exit 1.
    let capped = run(&dir.path().join("capped"), &["--max-vertices", "600"]);
    assert_eq!(capped.status.code(), Some(1));
    let report: shading_study::RefineReport =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("capped/refine.json")).unwrap()).unwrap();
    assert_eq!(report.verdict, shading_study::report::RefineVerdict::VertexCap);
}

#[test]
fn refine_over_a_sweep_of_lights_meets_the_budget_in_every_view() {
    let dir = tempfile::tempdir().unwrap();
    let suite = dir.path().join("lights.json");
    std::fs::write(
        &suite,
        r#"{"sweeps": [{"name": "light-around",
            "scene": {"object": {"mesh": {"icosphere": {"level": 1}}}, "image": {"width": 64, "height": 64},
                      "directional_light": {"direction": [0, 0.5, 1]}},
            "parameter": "directional_light.direction.0", "values": [-1, 0, 1]},
           {"name": "meshes", "scene": {}, "parameter": "object.subdivide", "values": [0, 1]}]}"#,
    )
    .unwrap();
    let out = dir.path().join("refined");
    let output = study()
        .args(["refine", "--quiet", "--max-uniform-level", "1", "--sweep", "light-around", "--suite"])
        .arg(&suite)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(0), "{:?}", messages(&output.stderr));
    let report: shading_study::RefineReport =
        serde_json::from_str(&std::fs::read_to_string(out.join("refine.json")).unwrap()).unwrap();
    assert_eq!(report.views.len(), 3);
    let last = report.iterations.last().unwrap();
    assert!(last.views.iter().all(|v| v.failures.is_empty()), "{:?}", last.views);
    // The first mesh failed in at least one view: there was something to refine.
    assert!(!report.iterations[0].meets_budget);
    for k in 0..3 {
        crate::common::png(&out.join(format!("wireframe-{k}.png")), Some((64, 64)));
    }
    // A sweep that changes the mesh has no one mesh to refine: exit 2, one line.
    let bad = study()
        .args(["refine", "--sweep", "meshes", "--suite"])
        .arg(&suite)
        .arg("--out")
        .arg(dir.path().join("bad"))
        .output()
        .unwrap();
    let lines = messages(&bad.stderr);
    assert_eq!(bad.status.code(), Some(2), "{lines:?}");
    assert!(
        lines.len() == 1 && lines[0].contains("meshes/subdivide-1") && lines[0].contains("not object.mesh"),
        "{lines:?}"
    );
}

#[test]
fn each_commands_help_starts_with_its_question_and_ends_with_examples() {
    for command in ["render", "run", "merge", "check", "refine", "plan", "stability", "grade", "diff"] {
        let output = study().args([command, "--help"]).output().unwrap();
        assert_eq!(output.status.code(), Some(0), "{command}");
        let text = String::from_utf8_lossy(&output.stdout).into_owned();
        let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
        let first_sentence = lines[0].split(". ").next().unwrap_or_default();
        assert!(first_sentence.contains('?'), "{command}: {:?}", lines[0]);
        let options = lines.iter().position(|l| l.starts_with("Options:")).expect("options");
        let examples = lines.iter().position(|l| *l == "Examples:").unwrap_or_else(|| panic!("{command}: {text}"));
        assert!(examples > options, "{command}: examples come last");
        let example = format!("  shading-study {command}");
        assert!(lines[examples + 1..].iter().all(|l| l.starts_with(&example)), "{command}: {:?}", &lines[examples..]);
    }
}

#[test]
fn diff_draws_its_pictures_always_on_a_failed_gate_or_never() {
    // Two 8 × 8 images, one pixel 10 levels apart: --fuzzy 0-10,0-1 passes, 0-9,0-1 fails.
    let dir = tempfile::tempdir().unwrap();
    let (reference, test) = (dir.path().join("reference.png"), dir.path().join("test.png"));
    image::RgbImage::from_pixel(8, 8, image::Rgb([100, 100, 100])).save(&reference).unwrap();
    let mut changed = image::RgbImage::from_pixel(8, 8, image::Rgb([100, 100, 100]));
    changed.put_pixel(3, 5, image::Rgb([100, 110, 100]));
    changed.save(&test).unwrap();
    let out = dir.path().join("out");
    let files = || {
        let mut names: Vec<String> =
            std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
        names.sort();
        names
    };
    let run = |args: &[&str]| diff_command(&reference, &test, &out).args(args).output().unwrap();
    let all = ["composite.png", "diff.json", "heatmap.png"];
    assert_eq!(run(&[]).status.code(), Some(0));
    assert_eq!(files(), all, "pictures by default");
    let report = std::fs::read(out.join("diff.json")).unwrap();
    // Without pictures, those of the diff before are removed: they would not show this one.
    assert_eq!(run(&["--pictures", "never"]).status.code(), Some(0));
    assert_eq!(files(), ["diff.json"]);
    assert_eq!(std::fs::read(out.join("diff.json")).unwrap(), report, "the same report");
    let passed = run(&["--pictures", "on-failure", "--fuzzy", "0-10,0-1"]);
    assert_eq!((passed.status.code(), files()), (Some(0), vec!["diff.json".to_owned()]), "a gate that passes");
    let failed = run(&["--pictures", "on-failure", "--fuzzy", "0-9,0-1"]);
    assert_eq!((failed.status.code(), files()), (Some(1), all.map(String::from).to_vec()), "a gate that fails");
    let refused = run(&["--pictures", "sometimes"]);
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2));
    assert!(stderr.contains("sometimes") && stderr.contains("on-failure"), "names the values: {stderr}");
}

#[test]
fn diff_gates_on_real_renders_pass_at_their_bounds_and_fail_one_step_inside() {
    // The exercise rendered both ways by `render`; the bounds come from the two PNGs,
    // counted here pixel by pixel, not from the tool's report.
    let dir = tempfile::tempdir().unwrap();
    let (scene, renders) = (dir.path().join("scene.json"), dir.path().join("renders"));
    std::fs::write(&scene, r#"{ "image": { "width": 96, "height": 96 } }"#).unwrap();
    study().args(["render", "--scene"]).arg(&scene).arg("--out").arg(&renders).assert().success();
    let (phong, gouraud) = (renders.join("phong.png"), renders.join("gouraud.png"));
    let (a, b) = (crate::common::png(&phong, Some((96, 96))), crate::common::png(&gouraud, Some((96, 96))));
    let mut largest = 0u32;
    let mut differing = 0u32;
    for (p, q) in a.pixels().zip(b.pixels()) {
        let most = (0..3).map(|c| p.0[c].abs_diff(q.0[c]) as u32).max().unwrap();
        largest = largest.max(most);
        differing += u32::from(most > 0);
    }
    assert!(largest > 20 && differing > 200, "Suzanne's highlights differ: {largest} levels on {differing} pixels");
    let out = dir.path().join("out");
    let gate = |args: &[String]| diff_command(&phong, &gouraud, &out).args(args).output().unwrap().status.code();
    let fuzzy = |max: u32, pixels: u32| gate(&["--fuzzy".into(), format!("0-{max},0-{pixels}")]);
    assert_eq!(fuzzy(largest, differing), Some(0), "at both bounds");
    assert_eq!(fuzzy(largest - 1, differing), Some(1), "a level under the largest difference");
    assert_eq!(fuzzy(largest, differing - 1), Some(1), "a pixel under the differing count");
    // Differences below a lower bound pass, with a note that the annotation can be tightened.
    let loose = diff_command(&phong, &gouraud, &out)
        .args(["--fuzzy", &format!("{}-255,0-{differing}", largest + 1)])
        .output()
        .unwrap();
    assert_eq!(loose.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&loose.stderr).contains("note: --fuzzy"), "{:?}", loose);
    // FLIP's gate at the mean the report gives, and just under it.
    assert_eq!(gate(&["--flip".into()]), Some(0));
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("diff.json")).unwrap()).unwrap();
    let mean = report["flip"]["mean"].as_f64().unwrap();
    assert!(mean > 0.01 && mean < 0.5, "{mean}");
    assert_eq!(gate(&["--fail-above".into(), format!("flip={mean}")]), Some(0), "a mean equal to its limit passes");
    assert_eq!(gate(&["--fail-above".into(), format!("flip={}", mean * 0.999)]), Some(1));
}
