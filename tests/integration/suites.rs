//! A suite file is untrusted input: whatever it says, `run` exits 2 with one line naming the
//! field before anything renders, writes nothing anywhere (not beside the suite, not above
//! the output folder) and leaves an earlier run's folder as it was.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::common::study;

/// Every file under `root` with its bytes.
fn tree(root: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut files = BTreeMap::new();
    let mut stack = vec![root.to_owned()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                files.insert(path.clone(), Vec::new());
                stack.push(path);
            } else {
                files.insert(path.clone(), std::fs::read(&path).unwrap());
            }
        }
    }
    files
}

/// Runs `suite` from a folder tree deep enough that `../../` from the output folder stays
/// inside it, with an earlier run's file in the output folder, and expects exit 2, one line
/// holding each of `expected`, and the tree unchanged.
fn refused(suite: &str, expected: &[&str]) {
    let root = tempfile::tempdir().unwrap();
    let suites = root.path().join("a/b/suites");
    let out = root.path().join("a/b/runs/out");
    std::fs::create_dir_all(&suites).unwrap();
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("summary.json"), "an earlier run").unwrap();
    let file = suites.join("suite.json");
    std::fs::write(&file, suite).unwrap();
    let before = tree(root.path());
    let output = study().args(["run", "--quiet", "--suite"]).arg(&file).arg("--out").arg(&out).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(output.status.code(), Some(2), "{suite}: {lines:?}");
    assert_eq!(lines.len(), 1, "{suite}: one line, got {lines:?}");
    assert!(lines[0].starts_with("Error: ") && lines[0].contains("suite.json"), "{suite}: {}", lines[0]);
    for needle in expected {
        assert!(lines[0].contains(needle), "{suite}: {:?} lacks {needle:?}", lines[0]);
    }
    assert_eq!(tree(root.path()), before, "{suite}: files were written or changed");
}

/// A suite of one inline sweep named `name` over `values` of the shininess.
fn sweep(name: &str, values: &str) -> String {
    format!(
        r#"{{"sweeps": [{{"name": {name:?}, "scene": {{}}, "parameter": "material.shininess", "values": {values}}}]}}"#
    )
}

#[test]
fn names_that_are_not_one_plain_path_component_are_refused() {
    let long = "n".repeat(101);
    for (name, why) in [
        ("../../etc", "it holds '/'"),
        ("plots", "the output folder uses that name"),
        ("Summary.JSON", "the output folder uses that name"),
        ("refine", "the output folder uses that name"),
        ("", "it is empty"),
        ("a/b", "it holds '/'"),
        ("..", "it starts with `.`"),
        (".hidden", "it starts with `.`"),
        ("tab\there", "it holds '\\t'"),
        (long.as_str(), "it has 101 characters"),
    ] {
        // Long names are quoted by their first 40 characters; a tab is written `\t`, so the
        // error stays one line.
        let shown = name.replace('\t', "\\t");
        let quoted = if name.len() > 48 { format!("`{}…`", &shown[..40]) } else { format!("`{shown}`") };
        refused(&sweep(name, "[1, 2]"), &["sweeps[0].name", &quoted, why, "letters, digits"]);
    }
    let refine = r#"{"sweeps": [], "refine": [{"name": "../../x", "scene": {}}]}"#;
    refused(refine, &["refine[0].name", "`../../x`", "it holds '/'"]);
}

#[test]
fn ids_never_collide() {
    let twice = r#"{"sweeps": [{"name": "a", "scene": {}}, {"name": "a", "scene": {}}]}"#;
    refused(twice, &["sweeps[1].name", "also the name of sweeps[0]"]);
    refused(&sweep("s", "[1, 1]"), &["sweeps[0] (s)", "value 1.0 and value 1.0", "same case id `s/shininess-1`"]);
    // Distinct values that write the same: 0 and −0.
    refused(&sweep("s", "[0, -0.0]"), &["value 0.0 and value -0.0", "same case id `s/shininess-0`"]);
    let refinements = r#"{"sweeps": [], "refine": [{"name": "r", "scene": {}}, {"name": "r", "scene": {}}]}"#;
    refused(refinements, &["refine[1].name", "also the name of refine[0]"]);
}

#[test]
fn values_that_format_into_unusable_folder_names_are_refused() {
    // 1e300 writes out as 301 digits: the case folder `shininess-1000…` is too long.
    refused(&sweep("s", "[1e300]"), &["sweeps[0] (s)", "case s/shininess-1000", "characters"]);
}

#[test]
fn numbers_out_of_range_are_refused_before_work() {
    let budget = |field: &str, v: &str| {
        format!(r#"{{"budget": {{"{field}": {v}}}, "sweeps": [{{"name": "a", "scene": {{}}}}]}}"#)
    };
    refused(&budget("p99", "-3"), &["budget.p99", "-3 is negative"]);
    refused(&budget("highlight_max", "1.5"), &["budget.highlight_max", "1.5 is above 1"]);
    refused(&budget("coverage_mismatch", "2"), &["budget.coverage_mismatch", "2 is above 1"]);
    refused(&budget("missed", "-1"), &["budget", "-1"]);
    let refine = |field: &str, v: u32| {
        format!(r#"{{"sweeps": [], "refine": [{{"name": "r", "scene": {{}}, "{field}": {v}}}]}}"#)
    };
    refused(&refine("max_vertices", 2), &["refine[0].max_vertices", "at least 3"]);
    refused(&refine("max_uniform_level", 9), &["refine[0].max_uniform_level", "0..=8"]);
}

#[test]
fn a_refinement_and_a_suite_with_nothing_to_do_are_checked_before_work() {
    // A refinement over a sweep that changes the mesh has no one mesh: refused before its
    // sweep renders or the output folder is touched.
    let changing = r#"{"sweeps": [{"name": "s", "scene": {"image": {"width": 16, "height": 16}},
        "parameter": "object.subdivide", "values": [0, 1]}], "refine": [{"name": "r", "sweep": "s"}]}"#;
    refused(changing, &["refine[0] (r)", "its mesh differs"]);
    refused(r#"{"sweeps": []}"#, &["sweeps", "nothing to do"]);
}

/// A command that must exit 2 with a message about `value`, not about an unknown flag.
fn refused_value(args: &[&str], expected: &[&str]) {
    let output = study().args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(!stderr.contains("unexpected argument"), "{args:?}: {stderr}");
    for needle in expected {
        assert!(stderr.contains(needle), "{args:?}: {stderr:?} lacks {needle:?}");
    }
}

#[test]
fn negative_numbers_on_the_command_line_get_a_message_about_the_value() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    refused_value(&["run", "--out", out, "--budget-p99", "-1"], &["-1 is negative"]);
    refused_value(&["run", "--out", out, "--budget-missed", "-1"], &["-1 is negative"]);
    refused_value(&["run", "--out", out, "--budget-coverage-mismatch", "1.5"], &["1.5 is above 1"]);
    refused_value(&["run", "--out", out, "--repetitions", "-1"], &["-1 is negative"]);
    refused_value(&["run", "--out", out, "--scale", "-0.5"], &["-0.5 is negative"]);
    refused_value(&["refine", "--scene", "x.json", "--out", out, "--max-vertices", "-5"], &["-5 is negative"]);
    let png = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/heatmap-small.png");
    let diff = ["diff", "--reference", png, "--test", png, "--out", out, "--fail-above", "p99=-1"];
    refused_value(&diff, &["p99=-1", "negative"]);
    assert!(!Path::new(out).exists(), "nothing was written");
    // A tolerance file with a negative tolerance.
    let tolerances = dir.path().join("tolerances.json");
    std::fs::write(&tolerances, r#"{"metrics": {"p99": {"absolute": -0.1, "relative": 0}}}"#).unwrap();
    let baseline = concat!(env!("CARGO_MANIFEST_DIR"), "/reports/baseline/summary.json");
    let check = ["check", "--baseline", baseline, "--current", baseline, "--tolerances", tolerances.to_str().unwrap()];
    refused_value(&check, &["metrics.p99.absolute", "-0.1 is negative"]);
}

#[test]
fn a_limit_may_be_anything_from_0_to_1_inclusive() {
    use shading_study::report::limit_out_of_range;
    for v in [0.0, 1e-9, 0.5, 1.0] {
        assert_eq!(limit_out_of_range(v), None, "{v}");
    }
    for (v, why) in [(-1e-9, "is negative"), (1.0 + 1e-9, "is above 1"), (f64::NAN, "is not a number")] {
        assert!(limit_out_of_range(v).is_some_and(|m| m.contains(why)), "{v}: {:?}", limit_out_of_range(v));
    }
    // A budget of zero tolerance is a valid budget.
    let strict = shading_study::Budget { p99: 0.0, highlight_max: 0.0, coverage_mismatch: 0.0, ..Default::default() };
    assert_eq!(strict.out_of_range(), None);
    let bad = shading_study::Budget { highlight_max: 1.5, ..Default::default() };
    assert_eq!(bad.out_of_range().map(|(m, _)| m), Some(shading_study::Metric::HighlightMax));
}

#[test]
fn a_parameter_whose_last_part_holds_a_slash_cannot_add_folders() {
    // Its short name (after the last `.`) becomes part of the case folder's.
    let nested = r#"{"sweeps": [{"name": "s", "scene": {}, "parameter": "material.x/y", "values": [1]}]}"#;
    refused(nested, &["sweeps[0] (s)", "case s/x/y-1", "`x/y-1`", "it holds '/'"]);
    let climbing =
        r#"{"sweeps": [{"name": "s", "scene": {}, "parameter": "material.x/../../../escape", "values": [1]}]}"#;
    refused(climbing, &["sweeps[0] (s)", "case s//escape-1", "it holds '/'"]);
    // What the suite fuzz target found (kept as it came, tests/suites/).
    let found = include_str!("../suites/fuzz-slash-in-parameter.json");
    refused(
        found,
        &["sweeps[1] (icosphere-level)", "case icosphere-level/quadsicos@here-level/level-3-2", "it holds '@'"],
    );
}

#[test]
fn flip_criteria_in_the_budget_are_off_by_default_and_judge_when_set() {
    let dir = tempfile::tempdir().unwrap();
    let suite = |budget: serde_json::Value| {
        let path = dir.path().join(format!("suite-{}.json", budget.to_string().len()));
        let text = serde_json::json!({ "budget": budget, "sweeps": [{ "name": "grid", "scene": {
            "object": { "mesh": { "plane": { "quads": 1 } } }, "directional_light": { "direction": [0.2, 0.3, 1] },
            "image": { "width": 64, "height": 64 } },
            "parameter": "object.mesh.plane.quads", "values": [1, 4] }] });
        std::fs::write(&path, text.to_string()).unwrap();
        path
    };
    let run = |path: &std::path::Path, flip: bool| {
        let settings = shading_study::jobs::RunSettings {
            suite: path.to_str().unwrap().into(),
            repetitions: 1,
            finalist_repetitions: 1,
            flip,
            ..Default::default()
        };
        shading_study::jobs::run_suite_to(&settings, &dir.path().join("out"), &shading_study::jobs::Quiet)
    };
    let failed_on = |summary: &shading_study::SummaryReport, criterion: &str| {
        summary.sweeps[0].answers[0]
            .answer
            .configurations
            .iter()
            .filter(|c| c.failures.iter().any(|f| f.criterion.name() == criterion))
            .count()
    };
    // Off by default: nothing fails on FLIP, and the budget does not write the fields.
    let plain = run(&suite(serde_json::json!({})), true).unwrap().summary;
    assert_eq!(failed_on(&plain, "flip_mean"), 0);
    assert!(!serde_json::to_string(&plain.budget).unwrap().contains("flip"));
    // A limit of 0: every configuration that differs from the reference at all fails it,
    // with FLIP computed against the sweep's reference; Phong at the reference does not.
    let strict = run(&suite(serde_json::json!({ "flip_mean": 0.0 })), true).unwrap().summary;
    let configurations = &strict.sweeps[0].answers[0].answer.configurations;
    let gouraud_coarse = configurations
        .iter()
        .find(|c| c.choice.value == Some(1.0) && c.choice.model == shading_study::ShadingModel::Gouraud);
    let f =
        gouraud_coarse.unwrap().failures.iter().find(|f| f.criterion.name() == "flip_mean").expect("flip_mean fails");
    assert!(f.value > 0.0 && f.limit == 0.0 && (f.excess - f.value).abs() < 1e-15);
    let reference = configurations
        .iter()
        .find(|c| c.choice.value == Some(4.0) && c.choice.model == shading_study::ShadingModel::Phong);
    assert!(reference.unwrap().failures.is_empty(), "{:?}", reference.unwrap().failures);
    // FLIP criteria with FLIP switched off is bad input.
    let error = run(&suite(serde_json::json!({ "flip_p99": 0.1 })), false).err().expect("refused").to_string();
    assert!(error.contains("--no-flip") && error.contains("flip_p99"), "{error}");
}
