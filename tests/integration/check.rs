//! Regression checks against the committed baseline: determinism, a shader mutation that
//! must fail, tampered baselines, schema versions and atomic blessing.

use crate::common::{self, study};

use std::path::{Path, PathBuf};

use shading_study::{
    check, shading::Specialization, study::Silent, to_json, Metric, StudyOptions, SummaryReport, Tolerances,
};

const BASELINE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/reports/baseline/summary.json");

fn baseline() -> SummaryReport {
    serde_json::from_str(&std::fs::read_to_string(BASELINE).unwrap()).unwrap()
}

fn save(dir: &Path, name: &str, summary: &SummaryReport) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, to_json(summary)).unwrap();
    path
}

/// The quick suite run through the library, writing no files.
fn quick_suite(options: &StudyOptions) -> SummaryReport {
    let cases = shading_study::jobs::builtin_or_file_suite("quick").unwrap().checked_cases().unwrap();
    let (ctx, renderer) = common::gpu();
    shading_study::run_suite(ctx, renderer, "quick", &cases, options, &Silent).summary
}

fn check_files(baseline: &Path, current: &Path) -> std::process::Output {
    study().args(["check", "--baseline"]).arg(baseline).arg("--current").arg(current).output().unwrap()
}

#[test]
fn two_runs_of_the_quick_suite_give_byte_identical_summaries() {
    let options = StudyOptions { repetitions: 1, ..Default::default() };
    assert_eq!(to_json(&quick_suite(&options)), to_json(&quick_suite(&options)));
}

#[test]
fn the_unmodified_pipelines_pass_and_a_gouraud_without_specular_fails() {
    let dir = tempfile::tempdir().unwrap();
    let good = quick_suite(&StudyOptions { repetitions: 1, ..Default::default() });
    let output = check_files(Path::new(BASELINE), &save(dir.path(), "good.json", &good));
    assert_eq!(output.status.code(), Some(0), "{}", String::from_utf8_lossy(&output.stdout));

    // The mutation: Gouraud's specular term compiled out.
    let no_specular = Specialization { specular: false, ..Specialization::GENERAL };
    let options = StudyOptions { repetitions: 1, gouraud_specialization: Some(no_specular), ..Default::default() };
    let mutated = quick_suite(&options);
    let output = check_files(Path::new(BASELINE), &save(dir.path(), "mutated.json", &mutated));
    let table = String::from_utf8_lossy(&output.stdout);
    assert_eq!(output.status.code(), Some(1), "{table}");
    for metric in ["p99", "rmse", "max"] {
        assert!(
            table.lines().any(|l| l.contains(&format!(" {metric} ")) && l.ends_with("worse")),
            "{metric} not named:\n{table}"
        );
    }
}

#[test]
fn tampered_baselines_fail_beyond_the_tolerance_and_pass_within_it() {
    let dir = tempfile::tempdir().unwrap();
    let current = save(dir.path(), "current.json", &baseline());
    let tolerance = Tolerances::default().metrics[&Metric::P99];
    let with_p99 = |delta: f64| {
        let mut b = baseline();
        let r = b.cases[1].result_mut().unwrap();
        // A lower baseline p99 makes the current one worse by `delta`.
        r.p99 -= delta;
        b
    };
    let allowance = tolerance.allowance(baseline().cases[1].result().unwrap().p99);
    let worse = check_files(&save(dir.path(), "worse.json", &with_p99(allowance * 1.5)), &current);
    assert_eq!(worse.status.code(), Some(1));
    let table = String::from_utf8_lossy(&worse.stdout);
    assert!(table.contains(&baseline().cases[1].id) && table.contains("worse"), "{table}");
    let within = check_files(&save(dir.path(), "within.json", &with_p99(allowance * 0.5)), &current);
    assert_eq!(within.status.code(), Some(0), "{}", String::from_utf8_lossy(&within.stdout));
    // Better than the baseline is reported, not a failure.
    let improved = check_files(&save(dir.path(), "better.json", &with_p99(-allowance * 3.0)), &current);
    assert_eq!(improved.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&improved.stdout).contains("improved"));
}

#[test]
fn a_missing_case_fails_and_a_worse_highlight_verdict_fails() {
    let mut short = baseline();
    let removed = short.cases.pop().unwrap();
    let result = check(&short, &baseline(), &Tolerances::default());
    assert!(result.failed());
    assert!(result.rows.iter().any(|r| r.case == removed.id && r.metric == "case"));
    let result = check(&baseline(), &short, &Tolerances::default());
    assert!(result.failed(), "a case missing from the current run fails too");

    let mut more_missed = baseline();
    let totals = &mut more_missed.cases[0].result_mut().unwrap().highlights;
    totals.missed += 1;
    totals.captured = totals.captured.saturating_sub(1);
    let result = check(&baseline(), &more_missed, &Tolerances::default());
    assert!(result.failed());
    assert!(result
        .rows
        .iter()
        .any(|r| r.metric == "highlights" && r.verdict == shading_study::regression::Verdict::Worse));
    assert!(!check(&baseline(), &baseline(), &Tolerances::default()).failed());
}

#[test]
fn a_schema_mismatch_exits_2_and_names_both_versions() {
    let dir = tempfile::tempdir().unwrap();
    let mut old = baseline();
    old.schema = "shading-study/summary/0".into();
    let output = check_files(&save(dir.path(), "old.json", &old), Path::new(BASELINE));
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("shading-study/summary/0") && stderr.contains("shading-study/summary/2"), "{stderr}");
    let output = check_files(&dir.path().join("absent.json"), Path::new(BASELINE));
    assert_eq!(output.status.code(), Some(2));
}

#[test]
fn tolerance_files_tighten_single_metrics() {
    let text = r#"{"metrics": {"p99": {"absolute": 0.0, "relative": 0.0}}}"#;
    let policy = Tolerances::from_json(text, "t.json").unwrap();
    assert_eq!(policy.metrics[&Metric::P99].allowance(0.5), 0.0);
    assert_eq!(
        policy.metrics[&Metric::Rmse],
        Tolerances::default().metrics[&Metric::Rmse],
        "others keep their defaults"
    );
    let error = Tolerances::from_json(r#"{"metrics": {"p98": {"absolute": 0, "relative": 0}}}"#, "t.json").unwrap_err();
    assert!(error.to_string().contains("metrics.p98"), "{error}");
}

#[test]
fn blessing_writes_the_whole_new_file_or_leaves_the_old_one() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("baseline").join("summary.json");
    std::fs::create_dir_all(target.parent().unwrap()).unwrap();
    std::fs::write(&target, "old baseline").unwrap();

    // A run that fails midway (its second case has a bad scene) must not bless.
    let suite = dir.path().join("failing.json");
    std::fs::write(
        &suite,
        r#"{"sweeps": [{"name": "ok", "scene": {"image": {"width": 16, "height": 16}}},
                      {"name": "broken", "scene": {"object": {"mesh": {"obj": "missing.obj"}}}}]}"#,
    )
    .unwrap();
    let output =
        study().args(["check", "--bless", "--suite"]).arg(&suite).arg("--baseline").arg(&target).output().unwrap();
    assert_eq!(output.status.code(), Some(1));
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "old baseline");

    // A good summary replaces it whole, and no temporary file is left behind.
    let current = save(dir.path(), "current.json", &baseline());
    study().args(["check", "--bless", "--current"]).arg(&current).arg("--baseline").arg(&target).assert().success();
    assert_eq!(std::fs::read_to_string(&target).unwrap(), to_json(&baseline()));
    let names: Vec<String> = std::fs::read_dir(target.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["summary.json"]);
}

#[test]
fn an_atomic_write_that_cannot_complete_leaves_the_target_and_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    // The rename onto a non-empty folder fails after the temporary file is written.
    let target = dir.path().join("summary.json");
    std::fs::create_dir(&target).unwrap();
    std::fs::write(target.join("keep"), "kept").unwrap();
    let error = shading_study::io::write_atomic(&target, b"new").unwrap_err();
    assert!(error.to_string().contains("cannot write"), "{error}");
    assert_eq!(std::fs::read_to_string(target.join("keep")).unwrap(), "kept");
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, ["summary.json"]);
}

#[test]
fn a_fuzzy_tolerance_holds_every_case_to_a_reftest_annotation() {
    let mut current = baseline();
    // One case 3 levels off at most on 12 pixels, the rest exact.
    for (k, case) in current.cases.iter_mut().enumerate() {
        let shading_study::report::CaseOutcome::Ran(r) = &mut case.outcome else { continue };
        r.max = if k == 0 { 3.0 / 255.0 } else { 0.0 };
        r.differing_pixels = if k == 0 { 12 } else { 0 };
    }
    let rows = |annotation: &str| {
        let policy = Tolerances::from_json(&format!(r#"{{"fuzzy": "{annotation}"}}"#), "t.json").unwrap();
        check(&baseline(), &current, &policy).rows.into_iter().filter(|r| r.metric == "fuzzy").collect::<Vec<_>>()
    };
    let within = rows("0-3,0-12");
    assert_eq!(within.len(), current.cases.len());
    assert!(within.iter().all(|r| r.verdict == shading_study::regression::Verdict::Same), "{within:?}");
    assert_eq!(within[0].current, "3,12");
    let over = rows("0-2,0-100");
    assert_eq!(over[0].verdict, shading_study::regression::Verdict::Worse);
    assert!(over[1..].iter().all(|r| r.verdict == shading_study::regression::Verdict::Same));
    // Above the cases' differences on the low side: they pass and say so.
    let loose = rows("1-9,1-100");
    assert!(loose.iter().skip(1).all(|r| r.verdict == shading_study::regression::Verdict::Improved));
    assert!(loose[1].tolerance.contains("can be tightened, e.g. to 0,0"), "{:?}", loose[1]);
    let error = Tolerances::from_json(r#"{"fuzzy": "0-2"}"#, "t.json").unwrap_err().to_string();
    assert!(error.contains("t.json: fuzzy:") && error.contains("MAXDIFF,PIXELS"), "{error}");
}
