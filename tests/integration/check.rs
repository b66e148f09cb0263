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
    for (part, text) in [
        ("absolute", r#"{"metrics": {"p99": {"absolute": -0.001, "relative": 0}}}"#),
        ("relative", r#"{"metrics": {"p99": {"absolute": 0, "relative": -1}}}"#),
    ] {
        let error = Tolerances::from_json(text, "t.json").unwrap_err().to_string();
        assert!(
            error.starts_with(&format!("t.json: metrics.p99.{part}")) && error.contains("a tolerance is 0 or more"),
            "{error}"
        );
    }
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
    // A failing row's tolerance is the annotation alone; the note of tightening is for passes.
    assert_eq!(over[0].tolerance, "0-2,0-100");
    assert!(over[1..].iter().all(|r| r.verdict == shading_study::regression::Verdict::Same));
    // Above the cases' differences on the low side: they pass and say so.
    let loose = rows("1-9,1-100");
    assert!(loose.iter().skip(1).all(|r| r.verdict == shading_study::regression::Verdict::Improved));
    assert!(loose[1].tolerance.contains("can be tightened, e.g. to 0,0"), "{:?}", loose[1]);
    let error = Tolerances::from_json(r#"{"fuzzy": "0-2"}"#, "t.json").unwrap_err().to_string();
    assert!(error.contains("t.json: fuzzy:") && error.contains("MAXDIFF,PIXELS"), "{error}");
}

/// A case's value at `path` in a summary read as plain JSON, not through the crate's types.
fn field(summary: &serde_json::Value, case: usize, path: &[&str]) -> serde_json::Value {
    path.iter().fold(summary["cases"][case]["result"].clone(), |v, k| v[*k].clone())
}

/// `check` with a tolerance policy written to a file; its exit code and table.
fn check_with(dir: &Path, baseline: &serde_json::Value, current: &Path, policy: &str) -> (i32, String) {
    let baseline_path = dir.join("baseline.json");
    std::fs::write(&baseline_path, serde_json::to_string(baseline).unwrap()).unwrap();
    let policy_path = dir.join("policy.json");
    std::fs::write(&policy_path, policy).unwrap();
    let output = study()
        .args(["check", "--all", "--baseline"])
        .arg(&baseline_path)
        .arg("--current")
        .arg(current)
        .arg("--tolerances")
        .arg(&policy_path)
        .output()
        .unwrap();
    (output.status.code().unwrap(), String::from_utf8_lossy(&output.stdout).into_owned())
}

/// The verdict of the table's row for a case and metric.
fn verdict<'a>(table: &'a str, case: &str, metric: &str) -> Option<&'a str> {
    table
        .lines()
        .find(|l| l.split_whitespace().next() == Some(case) && l.split("  ").any(|cell| cell.trim() == metric))
        .and_then(|l| l.split_whitespace().last())
}

#[test]
fn a_real_run_meets_fuzzy_and_flip_bounds_placed_at_its_own_values_and_fails_one_step_inside() {
    let dir = tempfile::tempdir().unwrap();
    let run = quick_suite(&StudyOptions { repetitions: 1, ..Default::default() });
    let current_path = save(dir.path(), "current.json", &run);
    let current: serde_json::Value = serde_json::from_str(&to_json(&run)).unwrap();
    let baseline: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(BASELINE).unwrap()).unwrap();
    let cases = current["cases"].as_array().unwrap().len();
    let id = |k: usize| current["cases"][k]["id"].as_str().unwrap().to_owned();

    // Fuzzy: each case's largest difference in levels (round(max · 255)) and differing pixels.
    let levels: Vec<u64> =
        (0..cases).map(|k| (field(&current, k, &["max"]).as_f64().unwrap() * 255.0).round() as u64).collect();
    let pixels: Vec<u64> = (0..cases).map(|k| field(&current, k, &["differing_pixels"]).as_u64().unwrap()).collect();
    let (most_levels, most_pixels) = (*levels.iter().max().unwrap(), *pixels.iter().max().unwrap());
    assert!(most_levels > 1 && most_pixels > 1, "{levels:?} {pixels:?}");
    let fuzzy = |annotation: String| {
        check_with(dir.path(), &baseline, &current_path, &format!(r#"{{"fuzzy": "{annotation}"}}"#))
    };
    let (code, table) = fuzzy(format!("0-{most_levels},0-{most_pixels}"));
    assert_eq!(code, 0, "{table}");
    for k in 0..cases {
        assert_eq!(verdict(&table, &id(k), "fuzzy"), Some("same"), "{table}");
    }
    // One level or one pixel fewer: exactly the cases at the bound fail.
    for (annotation, at_bound) in [
        (
            format!("0-{},0-{most_pixels}", most_levels - 1),
            (0..cases).filter(|&k| levels[k] == most_levels).collect::<Vec<_>>(),
        ),
        (format!("0-{most_levels},0-{}", most_pixels - 1), (0..cases).filter(|&k| pixels[k] == most_pixels).collect()),
    ] {
        let (code, table) = fuzzy(annotation.clone());
        assert_eq!(code, 1, "{annotation}: {table}");
        for k in 0..cases {
            let want = if at_bound.contains(&k) { "worse" } else { "same" };
            assert_eq!(verdict(&table, &id(k), "fuzzy"), Some(want), "{annotation}, {}: {table}", id(k));
        }
    }
    // A lower bound one above a case's levels: it passes, reported as better than annotated.
    let least = *levels.iter().min().unwrap();
    let (code, table) = fuzzy(format!("{}-255,0-{most_pixels}", least + 1));
    assert_eq!(code, 0, "{table}");
    let k = levels.iter().position(|&l| l == least).unwrap();
    assert_eq!(verdict(&table, &id(k), "fuzzy"), Some("improved"), "{table}");

    // FLIP: the baseline's mean FLIP of one case set below the real run's by 0.01; an
    // absolute tolerance just over 0.01 holds, just under it fails; the same distance above
    // is an improvement. Relative: a baseline b with the real value at 1.1 · b fails with a
    // relative tolerance under 0.1 and holds over it.
    let k = (0..cases).find(|&k| field(&current, k, &["flip"]).as_f64().is_some_and(|f| f > 0.05)).unwrap();
    let flip = field(&current, k, &["flip"]).as_f64().unwrap();
    let with_flip = |value: Option<f64>| {
        let mut b = baseline.clone();
        let at = b["cases"].as_array_mut().unwrap().iter_mut().find(|c| c["id"] == current["cases"][k]["id"]).unwrap();
        match value {
            Some(v) => at["result"]["flip"] = serde_json::json!(v),
            None => drop(at["result"].as_object_mut().unwrap().remove("flip")),
        }
        b
    };
    let flip_policy = |absolute: f64, relative: f64| {
        format!(r#"{{"metrics": {{"flip": {{"absolute": {absolute}, "relative": {relative}}}}}}}"#)
    };
    for (baseline_flip, absolute, relative, code_wanted, wanted) in [
        (flip - 0.01, 0.01 * (1.0 + 1e-6), 0.0, 0, "same"),
        (flip - 0.01, 0.01 * (1.0 - 1e-6), 0.0, 1, "worse"),
        (flip + 0.01, 0.01 * (1.0 - 1e-6), 0.0, 0, "improved"),
        (flip + 0.01, 0.01 * (1.0 + 1e-6), 0.0, 0, "same"),
        (flip / 1.1, 0.0, 0.1 * (1.0 + 1e-6), 0, "same"),
        (flip / 1.1, 0.0, 0.1 * (1.0 - 1e-6), 1, "worse"),
        // The larger of the two allowances holds: here the relative one.
        (flip / 1.1, 1e-9, 0.1 * (1.0 + 1e-6), 0, "same"),
        (flip - 0.01, 0.01 * (1.0 + 1e-6), 1e-9, 0, "same"),
    ] {
        let (code, table) =
            check_with(dir.path(), &with_flip(Some(baseline_flip)), &current_path, &flip_policy(absolute, relative));
        let what = format!("baseline {baseline_flip}, run {flip}, tolerance {absolute} + {relative}·|b|");
        assert_eq!(code, code_wanted, "{what}: {table}");
        assert_eq!(verdict(&table, &id(k), "flip"), Some(wanted), "{what}: {table}");
    }
    // FLIP on one side only is a missing value, a failure that says so.
    let (code, table) = check_with(dir.path(), &with_flip(None), &current_path, &flip_policy(0.01, 0.0));
    assert_eq!((code, verdict(&table, &id(k), "flip")), (1, Some("missing")), "{table}");
}

/// The committed baseline with one case's p99 set, under a policy of p99 alone.
fn with_p99(value: f64) -> SummaryReport {
    let mut s = baseline();
    s.cases[1].result_mut().unwrap().p99 = value;
    s
}

fn p99_alone(absolute: f64, relative: f64) -> Tolerances {
    Tolerances {
        metrics: [(Metric::P99, shading_study::regression::Tolerance { absolute, relative })].into(),
        fuzzy: None,
    }
}

fn row<'a>(
    check: &'a shading_study::regression::Check,
    case: &str,
    metric: &str,
) -> &'a shading_study::regression::Row {
    check
        .rows
        .iter()
        .find(|r| r.case == case && r.metric == metric)
        .unwrap_or_else(|| panic!("{case} {metric}: {check:?}"))
}

#[test]
fn a_metric_is_the_same_at_exactly_its_allowance_and_worse_or_better_one_ulp_past_it() {
    use shading_study::regression::Verdict::{Improved, Same, Worse};
    let id = baseline().cases[1].id.clone();
    // Powers of two: 0.5 ± 0.25 is exact, so the comparison at the bound is tested, not rounding.
    let policy = p99_alone(0.25, 0.0);
    let verdict = |now: f64| row(&check(&with_p99(0.5), &with_p99(now), &policy), &id, "p99").verdict;
    assert_eq!(verdict(0.75), Same);
    assert_eq!(verdict(0.25), Same);
    assert_eq!(verdict(f64::from_bits(0.75f64.to_bits() + 1)), Worse);
    assert_eq!(verdict(f64::from_bits(0.25f64.to_bits() - 1)), Improved);
    let at_bound = check(&with_p99(0.5), &with_p99(0.75), &policy);
    let r = row(&at_bound, &id, "p99");
    assert_eq!((r.baseline.as_str(), r.current.as_str(), r.tolerance.as_str()), ("0.500000", "0.750000", "±0.250000"));
    // The default policy compares every checked metric of a case, each from its own field.
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(BASELINE).unwrap()).unwrap();
    let every = check(&baseline(), &baseline(), &Tolerances::default());
    for metric in ["p99", "rmse", "mean", "max", "highlight_max", "flip"] {
        let value = json["cases"][1]["result"][metric].as_f64().unwrap();
        assert_eq!(row(&every, &id, metric).current, format!("{value:.6}"), "{metric}");
    }
    // A metric neither side has (FLIP off in both runs) is no row and no failure.
    let mut without_flip = baseline();
    without_flip.cases.iter_mut().for_each(|c| c.result_mut().unwrap().flip = None);
    let gate = check(&without_flip, &without_flip, &Tolerances::default());
    assert!(!gate.failed() && gate.rows.iter().all(|r| r.metric != "flip"), "{}", gate.table(true));
    // Only p99 is in the policy: no other metric has a row, nor a fuzzy row.
    assert!(at_bound.rows.iter().all(|r| r.metric != "rmse" && r.metric != "flip" && r.metric != "fuzzy"));
    // The larger allowance holds: relative 0.5 of 0.5 is 0.25, over an absolute 0.125.
    let relative = |now: f64, absolute: f64| {
        row(&check(&with_p99(0.5), &with_p99(now), &p99_alone(absolute, 0.5)), &id, "p99").verdict
    };
    assert_eq!(relative(0.75, 0.125), Same);
    assert_eq!(relative(f64::from_bits(0.75f64.to_bits() + 1), 0.125), Worse);
    assert_eq!(relative(0.875, 0.375), Same);
    // Of a negative baseline's magnitude.
    assert_eq!(shading_study::regression::Tolerance { absolute: 0.0, relative: 0.5 }.allowance(-0.5), 0.25);
    // Improved alone is no failure; worse is, and the short table lists only what moved.
    assert!(!check(&with_p99(0.5), &with_p99(0.125), &policy).failed());
    let worse = check(&with_p99(0.5), &with_p99(0.875), &policy);
    assert!(worse.failed());
    let table = worse.table(false);
    assert_eq!(table.lines().count(), 2, "{table}");
    assert!(
        table.lines().next().unwrap().starts_with("case") && table.lines().nth(1).unwrap().ends_with("worse"),
        "{table}"
    );
    assert!(check(&baseline(), &baseline(), &policy).table(false).is_empty());
    let all = check(&baseline(), &baseline(), &policy).table(true);
    assert_eq!(all.lines().count(), 1 + worse.rows.len(), "{all}");
}

#[test]
fn a_failed_or_lost_case_and_a_lost_model_are_missing_rows_that_fail() {
    use shading_study::regression::Verdict::{Improved, Missing, Same, Worse};
    use shading_study::report::CaseOutcome;
    let policy = Tolerances::default();
    let id = baseline().cases[2].id.clone();
    let mut failed = baseline();
    failed.cases[2].outcome = CaseOutcome::Failed("device lost".into());
    for (b, c, want) in [(&baseline(), &failed, ("ok", "failed")), (&failed, &baseline(), ("failed", "ok"))] {
        let gate = check(b, c, &policy);
        let r = row(&gate, &id, "case");
        assert_eq!((r.baseline.as_str(), r.current.as_str(), r.verdict), (want.0, want.1, Missing));
        assert!(gate.failed());
        // No metric rows for it: nothing to compare.
        assert!(gate.rows.iter().filter(|r| r.case == id).count() == 1, "{gate:?}");
    }
    let mut extra = baseline();
    extra.cases.remove(2);
    let gate = check(&extra, &baseline(), &policy);
    let r = row(&gate, &id, "case");
    assert_eq!((r.baseline.as_str(), r.current.as_str(), r.verdict), ("absent", "ok", Missing));
    // Highlight totals: one fewer missed is better, one fewer captured alone is worse.
    let with_totals = |missed: u32, captured: u32| {
        let mut s = baseline();
        let t = &mut s.cases[0].result_mut().unwrap().highlights;
        (t.missed, t.captured) = (missed, captured);
        s
    };
    let first = baseline().cases[0].id.clone();
    let highlights = |b: &SummaryReport, c: &SummaryReport| row(&check(b, c, &policy), &first, "highlights").verdict;
    assert_eq!(highlights(&with_totals(3, 2), &with_totals(3, 2)), Same);
    assert_eq!(highlights(&with_totals(3, 2), &with_totals(2, 2)), Improved);
    assert_eq!(highlights(&with_totals(3, 2), &with_totals(3, 3)), Improved);
    assert_eq!(highlights(&with_totals(3, 2), &with_totals(3, 1)), Worse);
    assert_eq!(highlights(&with_totals(3, 2), &with_totals(4, 2)), Worse);
    assert_eq!(
        row(&check(&with_totals(3, 2), &with_totals(3, 2), &policy), &first, "highlights").current,
        "3m 1a 0d 2c 0s"
    );
    // A suite's own model: its p99 held like Gouraud's, its disappearance a missing row.
    let with_model = |p99: Option<f64>| {
        let mut s = baseline();
        let r = s.cases[0].result_mut().unwrap();
        if let Some(p99) = p99 {
            let measured = shading_study::report::Measured { p99, ..r.against_reference.gouraud.clone() };
            r.against_reference.models.push(shading_study::report::ModelAgainst {
                name: "mine".into(),
                measured,
                evaluations: 1,
            });
        }
        s
    };
    let policy = p99_alone(0.25, 0.0);
    let model = |b: &SummaryReport, c: &SummaryReport| check(b, c, &policy);
    assert_eq!(row(&model(&with_model(Some(0.5)), &with_model(Some(0.75))), &first, "mine: p99").verdict, Same);
    assert_eq!(row(&model(&with_model(Some(0.5)), &with_model(Some(0.875))), &first, "mine: p99").verdict, Worse);
    let lost = model(&with_model(Some(0.5)), &with_model(None));
    let r = row(&lost, &first, "model mine");
    assert_eq!((r.baseline.as_str(), r.current.as_str(), r.verdict), ("present", "absent", Missing));
    assert!(lost.failed());
    // Max and highlight error only where the policy names them.
    assert!(model(&with_model(Some(0.5)), &with_model(Some(0.5))).rows.iter().all(|r| r.metric != "mine: max"));
}
