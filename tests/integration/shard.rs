//! Sharded runs: each case, refinement and plan in exactly one shard; shards merged into
//! the bytes of one run; the merge's refusals; `--shard auto` under each scheduler.

use std::path::{Path, PathBuf};

use shading_study::jobs::{merge, run_suite_to, MergeSettings, Quiet, RunSettings};
use shading_study::shard::{case_key, plan_key, refinement_key, Shard, ShardRequest};

use shading_study::ShadingModel::{Gouraud, Phong};

use crate::common::study;

/// Every key of a built-in suite: its cases', refinements' and plans'.
fn keys_of(suite: &str) -> Vec<String> {
    let loaded = shading_study::jobs::builtin_or_file_suite(suite).unwrap();
    let mut keys: Vec<String> = loaded.checked_cases().unwrap().iter().map(|c| case_key(&c.id)).collect();
    keys.extend(loaded.suite.refine.iter().map(|r| refinement_key(&r.name)));
    keys.extend(loaded.suite.plans.iter().map(|p| plan_key(&p.name)));
    keys
}

#[test]
fn every_case_refinement_and_plan_is_in_exactly_one_shard() {
    let keys = keys_of("default");
    assert!(keys.len() > 100, "{} keys", keys.len());
    for count in 1..=7 {
        let shards: Vec<Shard> = (1..=count).map(|i| Shard::new(i, count).unwrap()).collect();
        for key in &keys {
            let owners = shards.iter().filter(|s| s.owns(key)).count();
            assert_eq!(owners, 1, "{key} is in {owners} of {count} shards");
        }
        // No shard of the default suite is left empty up to 7: the hash spreads its ids.
        for s in &shards {
            assert!(keys.iter().any(|k| s.owns(k)), "shard {s} has nothing");
        }
    }
}

#[test]
fn adding_a_case_moves_no_other_case() {
    let dir = tempfile::tempdir().unwrap();
    let suite = |values: &str| {
        let path = dir.path().join(format!("suite-{}.json", values.len()));
        let text = format!(
            r#"{{ "sweeps": [{{ "name": "grid", "scene": {{ "object": {{ "mesh": {{ "plane": {{ "quads": 1 }} }} }} }},
                "parameter": "object.mesh.plane.quads", "values": [{values}] }}] }}"#
        );
        std::fs::write(&path, text).unwrap();
        let loaded = shading_study::jobs::builtin_or_file_suite(path.to_str().unwrap()).unwrap();
        loaded.checked_cases().unwrap().into_iter().map(|c| c.id).collect::<Vec<String>>()
    };
    let before = suite("1, 2, 4, 8, 16, 32, 64");
    let after = suite("1, 2, 3, 4, 8, 16, 32, 64");
    assert_eq!(after.len(), before.len() + 1);
    for count in 2..=7 {
        let assign = |ids: &[String]| -> std::collections::BTreeMap<String, u32> {
            let owner = |id: &str| (1..=count).find(|&i| Shard::new(i, count).unwrap().owns(&case_key(id))).unwrap();
            ids.iter().map(|id| (id.clone(), owner(id))).collect()
        };
        let (old, new) = (assign(&before), assign(&after));
        let moved: Vec<&String> = old.keys().filter(|id| new.get(*id) != old.get(*id)).collect();
        assert!(moved.is_empty(), "{count} shards: adding a case moved {moved:?}");
    }
}

fn settings(out: &Path, shard: Option<Shard>) -> RunSettings {
    RunSettings {
        suite: "quick".into(),
        out: out.to_owned(),
        repetitions: 1,
        finalist_repetitions: 2,
        flip: false,
        shard: shard.map(ShardRequest::Given),
        ..Default::default()
    }
}

/// `merge`'s refusal on these arguments: exit 2 and one line naming `expected`.
fn merge_refused(args: &[&Path], out: &Path, expected: &[&str]) {
    let mut command = study();
    command.arg("merge").args(args).arg("--out").arg(out);
    let output = command.output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    for e in expected {
        assert!(stderr.contains(e), "`{e}` not in: {stderr}");
    }
    assert!(!out.exists(), "a refused merge wrote {}", out.display());
}

/// A copy of shard folder `from` at `to` with `edit` applied to its shard.json.
fn edited_copy(from: &Path, to: &Path, edit: impl Fn(&mut serde_json::Value)) {
    shading_study::io::copy_tree(from, to).unwrap();
    let path = to.join("shard.json");
    let mut value: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    edit(&mut value);
    std::fs::write(&path, serde_json::to_string_pretty(&value).unwrap()).unwrap();
}

/// A file's bytes, naming it when it cannot be read.
fn read_bytes(p: PathBuf) -> Vec<u8> {
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The merged run's summary, case files, figures and filmstrips are the whole run's bytes.
fn assert_same_run(whole: &Path, merged: &Path, outcome: &shading_study::study::SuiteOutcome) {
    let read = read_bytes;
    assert!(read(merged.join("summary.json")) == read(whole.join("summary.json")), "summary.json differs");
    // Every case's folder came along, byte for byte.
    let (one, both) = (shading_study::layout::RunLayout::new(whole), shading_study::layout::RunLayout::new(merged));
    for case in &outcome.summary.cases {
        assert!(case.ran(), "{}", case.id);
        let files = |l: &shading_study::layout::RunLayout| {
            let c = l.case(&case.id);
            [c.diff().report(), c.diff().heatmap(), c.render(Gouraud), c.render(Phong)]
        };
        for (a, b) in files(&one).into_iter().zip(files(&both)) {
            assert!(read(a.clone()) == read(b), "{}", a.display());
        }
    }
    // The same figures and filmstrips, drawn from the same numbers; the page and findings.
    let names = |d: &Path| {
        let mut n: Vec<String> = std::fs::read_dir(d.join("plots"))
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        n.sort();
        n
    };
    assert_eq!(names(merged), names(whole));
    let strips: Vec<String> = names(whole).into_iter().filter(|n| n.contains("filmstrip")).collect();
    assert!(!strips.is_empty(), "the quick suite's sweeps have filmstrips");
    for strip in &strips {
        assert!(read(merged.join("plots").join(strip)) == read(whole.join("plots").join(strip)), "{strip}");
    }
    for file in ["index.html", "FINDINGS.md", "timings.json"] {
        assert!(merged.join(file).is_file(), "{file}");
    }
    for refinement in &outcome.summary.refinements {
        assert!(both.refinement(&refinement.name).dir().join("refined.obj").is_file(), "{}", refinement.name);
    }
}

/// Every bad set of shards is refused, each before anything is written.
fn assert_bad_sets_refused(dir: &Path, shards: &[PathBuf], whole: &Path, outcome: &shading_study::study::SuiteOutcome) {
    let read = read_bytes;
    let refused = dir.join("refused");
    merge_refused(&[&shards[0], &shards[2]], &refused, &["shard 2/3 missing"]);
    merge_refused(&[&shards[0], &shards[1], &shards[0], &shards[2]], &refused, &["shard 1/3 given twice", "shard-1"]);
    merge_refused(&[&shards[0], &dir.join("nowhere")], &refused, &["nowhere", "no shard.json"]);
    let other_suite = dir.join("other-suite");
    edited_copy(&shards[1], &other_suite, |v| v["suite"]["sha256"] = "0".repeat(64).into());
    merge_refused(&[&shards[0], &other_suite, &shards[2]], &refused, &["different studies", "suite", "other-suite"]);
    let other_adapter = dir.join("other-adapter");
    edited_copy(&shards[1], &other_adapter, |v| v["summary"]["adapter"]["name"] = "Another GPU".into());
    merge_refused(&[&shards[0], &other_adapter, &shards[2]], &refused, &["adapter", "Another GPU", "other-adapter"]);
    let other_version = dir.join("other-version");
    edited_copy(&shards[1], &other_version, |v| v["version"] = "0.0.1".into());
    merge_refused(&[&shards[0], &other_version, &shards[2]], &refused, &["0.0.1", "other-version"]);
    let other_count = dir.join("other-count");
    edited_copy(&shards[1], &other_count, |v| v["shard"]["count"] = 4.into());
    merge_refused(&[&shards[0], &other_count, &shards[2]], &refused, &["shard count 3", "has 4", "other-count"]);
    let other_settings = dir.join("other-settings");
    edited_copy(&shards[1], &other_settings, |v| v["settings"]["repetitions"] = 7.into());
    merge_refused(&[&shards[0], &other_settings, &shards[2]], &refused, &["settings", "repetitions: 7"]);
    // A shard whose summary lacks a case its hash gives it (its case moved elsewhere, or
    // it ran another suite's assignment).
    let short = dir.join("short");
    let dropped = std::cell::RefCell::new(String::new());
    edited_copy(&shards[1], &short, |v| {
        let cases = v["summary"]["cases"].as_array_mut().unwrap();
        *dropped.borrow_mut() = cases.remove(0)["id"].as_str().unwrap().to_owned();
    });
    let dropped = dropped.into_inner();
    // Its thumbnails.bin lists one fewer case too, so only the assignment is wrong.
    let bytes = std::fs::read(short.join("thumbnails.bin")).unwrap();
    let report: serde_json::Value = serde_json::from_slice(&read(shards[1].join("shard.json"))).unwrap();
    let held = report["summary"]["cases"].as_array().unwrap().len();
    let mut thumbnails = shading_study::study::thumbnails_from_bytes(&bytes, held).unwrap();
    thumbnails.remove(0);
    std::fs::write(short.join("thumbnails.bin"), shading_study::study::thumbnails_to_bytes(&thumbnails)).unwrap();
    merge_refused(
        &[&shards[0], &short, &shards[2]],
        &refused,
        &["short", "shard 2/3 should hold case", &dropped, "run that shard again"],
    );
    let damaged = dir.join("damaged");
    edited_copy(&shards[1], &damaged, |_| {});
    let thumbs = std::fs::read(damaged.join("thumbnails.bin")).unwrap();
    std::fs::write(damaged.join("thumbnails.bin"), &thumbs[..thumbs.len() / 2]).unwrap();
    merge_refused(&[&shards[0], &damaged, &shards[2]], &refused, &["thumbnails.bin", "ends early"]);

    assert_bad_reports_and_folders_refused(dir, shards);

    let linked = dir.join("linked");
    edited_copy(&shards[1], &linked, |_| {});
    let case = outcome.summary.cases.iter().find(|c| linked.join(&c.id).is_dir()).expect("shard 2 holds a case");
    std::fs::remove_dir_all(linked.join(&case.id)).unwrap();
    std::os::unix::fs::symlink(whole.join(&case.id), linked.join(&case.id)).unwrap();
    merge_refused(&[&shards[0], &linked, &shards[2]], &refused, &["not a plain folder (a link?)", &case.id]);
}

/// Shards whose shard.json is of another schema or mistyped, or holds a case it should not;
/// an output folder that is a shard's own; a suite the shards did not run: each refused
/// before anything is written.
fn assert_bad_reports_and_folders_refused(dir: &Path, shards: &[PathBuf]) {
    let read = read_bytes;
    let refused = dir.join("refused");
    // shard.json of another schema, of none, or with a field of the wrong type.
    let old_schema = dir.join("old-schema");
    edited_copy(&shards[1], &old_schema, |v| v["schema"] = "shading-study/shard/0".into());
    merge_refused(
        &[&shards[0], &old_schema, &shards[2]],
        &refused,
        &["schema shading-study/shard/0 is not", "run the shard again"],
    );
    let no_schema = dir.join("no-schema");
    edited_copy(&shards[1], &no_schema, |v| drop(v.as_object_mut().unwrap().remove("schema")));
    merge_refused(&[&shards[0], &no_schema, &shards[2]], &refused, &["no-schema", "schema missing"]);
    let mistyped = dir.join("mistyped");
    edited_copy(&shards[1], &mistyped, |v| v["shard"]["index"] = "two".into());
    merge_refused(&[&shards[0], &mistyped, &shards[2]], &refused, &["mistyped", "shard.index"]);
    // A shard holding a case the hash gives another shard, or one the suite does not have.
    let report =
        |k: usize| -> serde_json::Value { serde_json::from_slice(&read(shards[k].join("shard.json"))).unwrap() };
    let foreign = report(0)["summary"]["cases"][0].clone();
    let foreign_id = foreign["id"].as_str().unwrap().to_owned();
    let holds_foreign = dir.join("holds-foreign");
    edited_copy(&shards[1], &holds_foreign, |v| v["summary"]["cases"].as_array_mut().unwrap().push(foreign.clone()));
    merge_refused(
        &[&shards[0], &holds_foreign, &shards[2]],
        &refused,
        &["holds-foreign", &format!("holds case {foreign_id}, which is not shard 2/3's")],
    );
    let holds_unknown = dir.join("holds-unknown");
    edited_copy(&shards[1], &holds_unknown, |v| v["summary"]["cases"][0]["id"] = "no-such-case".into());
    merge_refused(&[&shards[0], &holds_unknown, &shards[2]], &refused, &["holds case no-such-case"]);
    // The output folder is a shard's own, however spelled: refused, the shard left as it was.
    let before = read(shards[1].join("shard.json"));
    for out in [shards[1].clone(), shards[1].join("."), dir.join("shard-1/../shard-2")] {
        let output = study().arg("merge").args(shards).arg("--out").arg(&out).output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{}: {stderr}", out.display());
        assert!(stderr.contains("it is a shard's folder") && !shards[1].join("summary.json").exists(), "{stderr}");
        assert!(read(shards[1].join("shard.json")) == before);
    }
    // Another suite than the shards ran, or none where the shards say theirs is.
    let other = dir.join("other.json");
    std::fs::write(
        &other,
        r#"{ "sweeps": [{ "name": "grid", "scene": { "object": { "mesh": { "plane": { "quads": 1 } } } },
             "parameter": "object.mesh.plane.quads", "values": [1, 2] }] }"#,
    )
    .unwrap();
    for (suite, expected) in
        [(other.as_path(), "is not what the shards ran"), (&dir.join("absent.json"), "give it with --suite")]
    {
        let output =
            study().arg("merge").args(shards).arg("--out").arg(&refused).arg("--suite").arg(suite).output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(expected) && stderr.trim().lines().count() == 1, "{stderr}");
        assert!(!refused.exists());
    }
}

#[test]
fn three_shards_merge_into_the_bytes_of_one_run_and_bad_sets_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    run_suite_to(&settings(&whole, None), &whole, &Quiet).unwrap();
    let shards: Vec<PathBuf> = (1..=3).map(|i| dir.path().join(format!("shard-{i}"))).collect();
    for (i, out) in shards.iter().enumerate() {
        let shard = Shard::new(i as u32 + 1, 3).unwrap();
        let outcome = run_suite_to(&settings(out, Some(shard)), out, &Quiet).unwrap();
        assert!(outcome.summary.sweeps.is_empty(), "a shard answers nothing");
        assert!(out.join("shard.json").is_file() && !out.join("summary.json").exists());
    }
    let merged = dir.path().join("merged");
    let settings = MergeSettings { shards: shards.clone(), out: merged.clone(), suite: None, measure: false };
    let outcome = merge(&settings, &Quiet).unwrap();
    assert_same_run(&whole, &merged, &outcome);
    assert_eq!(outcome.failed, 0, "every case ran");
    // Without --measure the answers rank by evaluations, and say so.
    let timings = &outcome.timings;
    assert_eq!(timings.merged.as_ref().map(|m| (m.shards, m.finalists_measured)), Some((3, false)));
    assert!(!timings.answers.is_empty());
    for a in &timings.answers {
        assert_eq!(a.ranked_by, shading_study::report::Ranking::Evaluations, "{}", a.sweep);
        assert!(a.statement.contains("ranked by evaluations"), "{}", a.statement);
        assert!(a.statement.ends_with("(merge --measure measures the finalists together)"), "{}", a.statement);
    }

    assert_bad_sets_refused(dir.path(), &shards, &whole, &outcome);

    // --measure: the finalists measured again here, and the answers say so.
    // Into a folder that exists already (empty): it is no shard's, so the merge goes ahead.
    let measured = dir.path().join("measured");
    std::fs::create_dir(&measured).unwrap();
    let settings = MergeSettings { shards, out: measured.clone(), suite: None, measure: true };
    let outcome = merge(&settings, &Quiet).unwrap();
    assert!(read_bytes(measured.join("summary.json")) == read_bytes(whole.join("summary.json")));
    assert_eq!(outcome.timings.merged.as_ref().map(|m| m.finalists_measured), Some(true));
    let timings = &outcome.timings;
    for a in &timings.answers {
        let round = timings.finalists.iter().find(|f| f.sweep == a.sweep && f.series_value == a.series_value);
        match round {
            Some(_) => assert!(
                a.statement.contains(&format!("measured again together by merge on {}", timings.adapter.name)),
                "{}",
                a.statement
            ),
            None => assert!(a.statement.contains("nothing for merge to measure again"), "{}", a.statement),
        }
    }
}

#[test]
fn merge_measure_measures_the_finalists_again_on_its_own_adapter() {
    // A matte plane under the directional light is one colour: Gouraud on any grid meets the
    // budget exactly, as Phong does, so the fastest of each model are finalists whatever
    // the times.
    let dir = tempfile::tempdir().unwrap();
    let suite = dir.path().join("matte.json");
    std::fs::write(
        &suite,
        r#"{ "sweeps": [{ "name": "matte",
             "scene": { "object": { "mesh": { "plane": { "quads": 1 } } }, "material": { "ks": 0 },
                        "image": { "width": 32, "height": 32 } },
             "parameter": "object.mesh.plane.quads", "values": [1, 2, 4] }] }"#,
    )
    .unwrap();
    let shards: Vec<PathBuf> = (1..=2).map(|i| dir.path().join(format!("shard-{i}"))).collect();
    for (i, out) in shards.iter().enumerate() {
        let settings = RunSettings {
            suite: suite.to_str().unwrap().into(),
            ..settings(out, Some(Shard::new(i as u32 + 1, 2).unwrap()))
        };
        run_suite_to(&settings, out, &Quiet).unwrap();
    }
    let out = dir.path().join("merged");
    let outcome = merge(&MergeSettings { shards, out, suite: None, measure: true }, &Quiet).unwrap();
    let timings = &outcome.timings;
    let round = timings.finalists.iter().find(|f| f.sweep == "matte").expect("a finalist round for the matte sweep");
    assert!(round.error.is_none() && round.passes.iter().all(|p| p.gpu_time_ms.is_some()), "{round:?}");
    let models: std::collections::BTreeSet<String> = round.passes.iter().map(|p| format!("{:?}", p.model)).collect();
    assert_eq!(models.len(), 2, "{round:?}");
    let answer = timings.answers.iter().find(|a| a.sweep == "matte").unwrap();
    let on = format!("(finalists measured again together by merge on {})", timings.adapter.name);
    assert!(answer.statement.ends_with(&on), "{}", answer.statement);
}

/// A suite with every kind of unit a study has: sweeps under point and spot lights (one
/// with a range), a glTF asset's objects, a refinement and a plan of that asset, FLIP on.
const EVERYTHING: &str = r##"{
  "budget": { "flip_p99": 0.6 },
  "sweeps": [
    { "name": "pool", "scene": "pool.json", "parameter": "object.mesh.plane.quads", "values": [1, 4, 16] },
    { "name": "asset", "scene": "asset.json", "parameter": "material.shininess", "values": [20, 80] }
  ],
  "refine": [ { "name": "pool", "scene": "pool.json", "max_vertices": 600, "max_uniform_level": 2 } ],
  "plans": [ { "name": "asset", "scene": "asset.json", "levels": 1 } ]
}"##;

const POOL: &str = r##"{
  "object": { "mesh": { "plane": { "quads": 1 } } },
  "ambient_light": { "color": "#000000" }, "directional_light": { "color": "#000000" },
  "lights": [
    { "point": { "position": [0.1, 0, 0.35], "intensity": 0.06, "range": 1.5, "space": "world" } },
    { "spot": { "position": [-0.3, 0.2, 1], "direction": [0.2, -0.1, -1], "intensity": 0.4,
                "inner_cone_deg": 10, "outer_cone_deg": 25, "space": "world" } }
  ],
  "image": { "width": 48, "height": 48 }
}"##;

const ASSET: &str = r##"{
  "gltf": "still-life.glb", "directional_light": { "color": "#000000" },
  "materials": { "floor": { "ks": 0 } }, "image": { "width": 64, "height": 64 }
}"##;

#[test]
fn four_shards_of_a_suite_with_lights_gltf_a_refinement_a_plan_and_flip_merge_into_one_runs_bytes() {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in [("everything.json", EVERYTHING), ("pool.json", POOL), ("asset.json", ASSET)] {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let asset = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/gltf/still-life.glb");
    std::fs::copy(asset, dir.path().join("still-life.glb")).unwrap();
    let suite = dir.path().join("everything.json");
    let settings = |out: &Path, shard: Option<Shard>| RunSettings {
        suite: suite.to_str().unwrap().into(),
        out: out.to_owned(),
        repetitions: 1,
        finalist_repetitions: 2,
        flip: true,
        shard: shard.map(ShardRequest::Given),
        ..Default::default()
    };
    let whole = dir.path().join("whole");
    let outcome = run_suite_to(&settings(&whole, None), &whole, &Quiet).unwrap();
    let summary = &outcome.summary;
    assert_eq!(outcome.failed, 0, "every case ran");
    assert_eq!((summary.sweeps.len(), summary.refinements.len(), summary.plans.len()), (2, 1, 1));
    let ran: Vec<_> = summary.cases.iter().filter_map(|c| c.result()).collect();
    assert!(ran.len() >= 5 && ran.iter().all(|r| r.flip.is_some()), "every case has its FLIP");
    let shards: Vec<PathBuf> = (1..=4).map(|i| dir.path().join(format!("shard-{i}"))).collect();
    for (i, out) in shards.iter().enumerate() {
        run_suite_to(&settings(out, Some(Shard::new(i as u32 + 1, 4).unwrap())), out, &Quiet).unwrap();
    }
    let merged = dir.path().join("merged");
    let outcome = merge(&MergeSettings { shards, out: merged.clone(), suite: None, measure: false }, &Quiet).unwrap();
    assert_same_run(&whole, &merged, &outcome);
    // The refinement's and the plan's own files, byte for byte.
    for folder in ["refine/pool", "plan/asset"] {
        let files: Vec<PathBuf> = std::fs::read_dir(whole.join(folder)).unwrap().map(|e| e.unwrap().path()).collect();
        assert!(files.len() >= 3, "{folder}: {files:?}");
        for file in files {
            let name = file.file_name().unwrap();
            assert!(read_bytes(merged.join(folder).join(name)) == read_bytes(file.clone()), "{}", file.display());
        }
    }
}

#[test]
fn a_merge_draws_the_filmstrip_of_one_run_where_gpu_times_tie() {
    // Without specular light a flat plane is lit exactly per vertex: every grid meets the
    // budget and the Gouraud passes cost the same GPU time within noise, so a ranking by
    // measured time may pick any of them. The filmstrip frames the summary's choice, the
    // fewest evaluations: 1 quad (4 vertices, against 9 and 16).
    let dir = tempfile::tempdir().unwrap();
    let suite = dir.path().join("tie.json");
    std::fs::write(
        &suite,
        r#"{ "sweeps": [{ "name": "grid", "scene": { "object": { "mesh": { "plane": { "quads": 1 } } },
            "material": { "ks": 0 }, "directional_light": { "direction": [0.2, 0.3, 1] },
            "image": { "width": 48, "height": 48 } },
            "parameter": "object.mesh.plane.quads", "values": [1, 2, 3] }] }"#,
    )
    .unwrap();
    let settings = |out: &Path, shard: Option<Shard>| RunSettings {
        suite: suite.to_str().unwrap().into(),
        out: out.to_owned(),
        repetitions: 2,
        finalist_repetitions: 3,
        flip: false,
        shard: shard.map(ShardRequest::Given),
        ..Default::default()
    };
    let whole = dir.path().join("whole");
    let outcome = run_suite_to(&settings(&whole, None), &whole, &Quiet).unwrap();
    let answer = &outcome.summary.sweeps[0].answers[0].answer;
    let within: Vec<&str> =
        answer.configurations.iter().filter(|j| j.meets_budget).map(|j| j.choice.case.as_str()).collect();
    assert!(within.len() >= 3, "every grid meets the budget: {within:?}");
    let chosen: Vec<(&str, shading_study::ShadingModel)> =
        answer.chosen.iter().map(|c| (c.case.as_str(), c.model)).collect();
    assert_eq!(chosen, [("grid/quads-1", Gouraud)]);
    let shards: Vec<PathBuf> = (1..=2).map(|i| dir.path().join(format!("shard-{i}"))).collect();
    for (i, out) in shards.iter().enumerate() {
        run_suite_to(&settings(out, Some(Shard::new(i as u32 + 1, 2).unwrap())), out, &Quiet).unwrap();
    }
    let merged = dir.path().join("merged");
    merge(&MergeSettings { shards, out: merged.clone(), suite: None, measure: false }, &Quiet).unwrap();
    let strip = |d: &Path| std::fs::read(d.join("plots/grid-filmstrip.png")).unwrap();
    assert!(strip(&merged) == strip(&whole), "the merged filmstrip differs from one run's");
}

#[test]
fn shard_auto_reads_slurm_and_kubernetes_and_refuses_without_them() {
    let dir = tempfile::tempdir().unwrap();
    let suite = dir.path().join("tiny.json");
    std::fs::write(
        &suite,
        r#"{ "sweeps": [{ "name": "grid", "scene": { "object": { "mesh": { "plane": { "quads": 1 } } },
            "directional_light": { "direction": [0.2, 0.3, 1] }, "image": { "width": 32, "height": 32 } },
            "parameter": "object.mesh.plane.quads", "values": [1, 2] }] }"#,
    )
    .unwrap();
    let vars = [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_MIN",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_STEP",
        "JOB_COMPLETION_INDEX",
    ];
    let run = |env: &[(&str, &str)], extra: &[&str], out: &Path| {
        let mut command = study();
        for v in vars {
            command.env_remove(v);
        }
        command.envs(env.iter().copied());
        command.args(["run", "--suite", suite.to_str().unwrap(), "--repetitions", "1", "--no-flip", "--shard", "auto"]);
        command.args(extra).arg("--out").arg(out);
        command.output().unwrap()
    };
    let shard_of = |out: &Path| {
        let report: shading_study::report::ShardReport =
            serde_json::from_slice(&std::fs::read(out.join("shard.json")).unwrap()).unwrap();
        (report.shard, report.shard_from)
    };
    // Slurm: task 5 of the array 4..=5 is the second of two.
    let out = dir.path().join("slurm");
    let slurm = [("SLURM_ARRAY_TASK_ID", "5"), ("SLURM_ARRAY_TASK_MIN", "4"), ("SLURM_ARRAY_TASK_COUNT", "2")];
    let output = run(&slurm, &[], &out);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("shard 2/2 (from Slurm array task SLURM_ARRAY_TASK_ID=5"), "{stderr}");
    let (shard, from) = shard_of(&out);
    assert_eq!(shard, Shard::new(2, 2).unwrap());
    assert!(from.starts_with("Slurm"), "{from}");
    // Kubernetes: index 0 of an Indexed Job of 2 completions is the first shard.
    let out = dir.path().join("kubernetes");
    let output = run(&[("JOB_COMPLETION_INDEX", "0")], &["--shard-count", "2"], &out);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("shard 1/2 (from Kubernetes Indexed Job JOB_COMPLETION_INDEX=0"), "{stderr}");
    assert_eq!(shard_of(&out).0, Shard::new(1, 2).unwrap());
    // The two are the whole suite: they merge.
    let merged = dir.path().join("merged");
    let settings = MergeSettings {
        shards: vec![dir.path().join("slurm"), out.clone()],
        out: merged.clone(),
        suite: None,
        measure: false,
    };
    assert_eq!(merge(&settings, &Quiet).unwrap().summary.cases.len(), 2);
    // Kubernetes without the count, and no scheduler at all: exit 2, one line, nothing run.
    for (env, expected) in
        [(&[("JOB_COMPLETION_INDEX", "1")][..], "--shard-count"), (&[][..], "no scheduler's variables are set")]
    {
        let out = dir.path().join("refused");
        let output = run(env, &[], &out);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
        assert!(stderr.contains(expected), "{stderr}");
        assert!(!out.exists());
    }
}
