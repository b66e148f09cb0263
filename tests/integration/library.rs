//! A suite's library of glTF assets written by other tools (three.js's GLTFExporter and
//! obj2gltf: assets/library/make-library.mjs): each asset planned, one table of
//! them, bad assets refused together or left out and listed, and the library sharded.

use std::path::{Path, PathBuf};

use shading_study::jobs::{merge, run_suite_to, MergeSettings, Quiet, RunSettings};
use shading_study::report::{PlanShading, SummaryReport};
use shading_study::shard::{Shard, ShardRequest};

use crate::common::study;

/// The four assets, as the generator wrote them, and the objects each holds.
const ASSETS: [(&str, usize); 4] =
    [("glossy-sphere.glb", 1), ("knot-and-plate.gltf", 2), ("matte-box.glb", 1), ("octahedron.glb", 1)];

/// A suite whose library `props` is the folder `props/` beside it, holding the four assets
/// and the `extra` files given (name, bytes).
fn library_suite(dir: &Path, assets: &str, extra: &[(&str, &[u8])]) -> PathBuf {
    let props = dir.join("props");
    std::fs::create_dir_all(&props).unwrap();
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/library");
    for (name, _) in ASSETS {
        std::fs::copy(source.join(name), props.join(name)).unwrap();
    }
    for (name, bytes) in extra {
        std::fs::write(props.join(name), bytes).unwrap();
    }
    // A directional light and no ambient: the box's flat faces are lit evenly, exactly
    // what per-vertex lighting interpolates.
    let suite = dir.join("library.json");
    std::fs::write(
        &suite,
        format!(
            r##"{{ "sweeps": [], "libraries": [ {{ "name": "props", "assets": "{assets}", "levels": 1,
                 "scene": {{ "directional_light": {{ "direction": [0.3, 0.5, 1] }},
                             "ambient_light": {{ "color": "#000000" }},
                             "image": {{ "width": 64, "height": 64 }} }} }} ] }}"##
        ),
    )
    .unwrap();
    suite
}

fn settings(suite: &Path, shard: Option<Shard>) -> RunSettings {
    RunSettings {
        suite: suite.to_str().unwrap().into(),
        repetitions: 1,
        finalist_repetitions: 1,
        flip: false,
        shard: shard.map(ShardRequest::Given),
        ..RunSettings::default()
    }
}

#[test]
fn a_library_of_other_tools_assets_is_planned_asset_by_asset_and_shards_into_one_runs_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let suite = library_suite(dir.path(), "props", &[]);
    let whole = dir.path().join("whole");
    let outcome = run_suite_to(&settings(&suite, None), &whole, &Quiet).unwrap();
    let summary: &SummaryReport = &outcome.summary;
    assert_eq!(summary.libraries.len(), 1);
    let library = &summary.libraries[0];
    // Every asset, in path order, each with its objects as the generator made them.
    let rows: Vec<(&str, usize, &str)> =
        library.assets.iter().map(|a| (a.asset.as_str(), a.objects, a.plan.as_str())).collect();
    assert_eq!(
        rows,
        [
            ("props/glossy-sphere.glb", 1, "props-glossy-sphere"),
            ("props/knot-and-plate.gltf", 2, "props-knot-and-plate"),
            ("props/matte-box.glb", 1, "props-matte-box"),
            ("props/octahedron.glb", 1, "props-octahedron")
        ]
    );
    for row in &library.assets {
        let plan = summary.plans.iter().find(|p| p.name == row.plan).expect("each row's plan is in plans");
        assert_eq!((row.evaluations, row.all_phong_evaluations), (plan.plan.evaluations, plan.all_phong.evaluations));
        let ratio = plan.plan.evaluations as f64 / plan.all_phong.evaluations as f64;
        assert_eq!(row.cost_ratio, Some(ratio), "{}", row.asset);
        let s = row.shading;
        assert_eq!(s.gouraud + s.subdivided + s.refined + s.phong, row.objects, "{}", row.asset);
        assert!(whole.join("plan").join(&row.plan).join("plan.png").is_file(), "{}'s plan is drawn", row.asset);
    }
    let row = |stem: &str| library.assets.iter().find(|a| a.asset.contains(stem)).unwrap();
    // Flat faces under a directional light: every vertex of a face has its colour (up to
    // the faint specular of a rough dielectric), so the box holds per vertex as authored.
    assert_eq!((row("matte-box").shading.gouraud, row("matte-box").meets_budget), (1, true));
    // The glossy sphere's highlight (shininess 127.5: a few degrees wide) falls between
    // vertices 30° apart: as authored it cannot hold.
    assert_eq!(row("glossy-sphere").shading.gouraud, 0);
    // Of the glossy knot and the matte plate, the knot is what vertex lighting gets wrong.
    let worst = row("knot-and-plate").worst_object.as_ref().unwrap();
    assert_eq!(worst.name, "knot");
    let knot = &summary.plans.iter().find(|p| p.name == "props-knot-and-plate").unwrap().objects[0];
    assert_eq!(knot.options[0].shading, PlanShading::Gouraud { subdivide: 0 });
    assert_eq!(worst.highlight_max, knot.options[0].measured.highlight_max);
    // The table on the page and in the findings.
    let findings = std::fs::read_to_string(whole.join("FINDINGS.md")).unwrap();
    assert!(findings.contains("## Library `props`"), "{findings}");
    assert!(findings.contains("| props/matte-box.glb | 1 | 1 Gouraud as authored |"), "{findings}");
    let page = std::fs::read_to_string(whole.join("index.html")).unwrap();
    assert!(page.contains("<section id=\"library-props\">"));

    // Each asset is a unit the shards split by hash: two shards merge into one run's bytes.
    let shards: Vec<PathBuf> = (1..=2).map(|i| dir.path().join(format!("shard-{i}"))).collect();
    for (i, out) in shards.iter().enumerate() {
        run_suite_to(&settings(&suite, Some(Shard::new(i as u32 + 1, 2).unwrap())), out, &Quiet).unwrap();
    }
    let merged = dir.path().join("merged");
    merge(&MergeSettings { shards, out: merged.clone(), suite: None, measure: false }, &Quiet).unwrap();
    let bytes = |d: &Path| std::fs::read(d.join("summary.json")).unwrap();
    assert!(bytes(&merged) == bytes(&whole), "the merged summary.json differs from one run's");
}

#[test]
fn bad_assets_are_refused_together_before_any_work_or_left_out_and_listed() {
    let dir = tempfile::tempdir().unwrap();
    let sphere = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/library/glossy-sphere.glb")).unwrap();
    let suite = library_suite(dir.path(), "props", &[("cut-short.glb", &sphere[..200]), ("not-json.gltf", b"{ no")]);
    let out = dir.path().join("out");
    let output = study().args(["run", "--quiet", "--suite"]).arg(&suite).arg("--out").arg(&out).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    // One line, each asset named once with what is wrong in it.
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.contains(": 2 of the libraries' assets cannot be studied: props/cut-short.glb: file: "), "{stderr}");
    assert!(stderr.contains("; props/not-json.gltf: file: is not valid glTF 2.0"), "{stderr}");
    assert_eq!(stderr.matches("props/").count(), 2, "{stderr}");
    assert!(stderr.contains("--skip-bad"), "{stderr}");
    assert!(!out.exists(), "nothing is written before every asset is checked");

    // Run from the suite's own folder, the suite named by a bare file name.
    let output = study()
        .current_dir(dir.path())
        .args(["run", "--quiet", "--skip-bad", "--repetitions", "1", "--finalist-repetitions", "1", "--no-flip"])
        .args(["--suite", "library.json", "--out", "out"])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(0), "{}", String::from_utf8_lossy(&output.stderr));
    let summary: SummaryReport = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let library = &summary.libraries[0];
    assert_eq!(library.assets.len(), 4);
    let skipped: Vec<&str> = library.skipped.iter().map(|s| s.asset.as_str()).collect();
    assert_eq!(skipped, ["props/cut-short.glb", "props/not-json.gltf"]);
    // The reasons name each file from the suite's folder, whole.
    for s in &library.skipped {
        assert!(
            s.reason.starts_with(&format!("{}: file: is not valid glTF 2.0", s.asset)),
            "{}: {}",
            s.asset,
            s.reason
        );
    }
    let findings = std::fs::read_to_string(out.join("FINDINGS.md")).unwrap();
    assert!(findings.contains("2 left out as bad: props/cut-short.glb, props/not-json.gltf."), "{findings}");
}

#[test]
fn a_library_is_listed_by_folder_or_glob_and_bad_lists_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let listed = |assets: &str| {
        let suite = library_suite(dir.path(), assets, &[("notes.txt", b"not an asset")]);
        shading_study::jobs::builtin_or_file_suite(suite.to_str().unwrap()).and_then(|l| l.with_libraries(false))
    };
    let names = |assets: &str| -> Vec<String> {
        listed(assets).unwrap().libraries[0].assets.iter().map(|(a, _)| a.clone()).collect()
    };
    assert_eq!(names("props/*.glb"), ["props/glossy-sphere.glb", "props/matte-box.glb", "props/octahedron.glb"]);
    assert_eq!(names("props/*-*.gl*"), ["props/glossy-sphere.glb", "props/knot-and-plate.gltf", "props/matte-box.glb"]);
    assert_eq!(names("props").len(), 4, "a folder's .gltf and .glb files, not its other files");
    // Two files of one stem would be one plan: the second is refused naming why.
    let twin = library_suite(dir.path(), "props", &[("matte-box.gltf", b"{}")]);
    let error = shading_study::jobs::builtin_or_file_suite(twin.to_str().unwrap())
        .and_then(|l| l.with_libraries(false))
        .err()
        .unwrap()
        .to_string();
    assert!(error.contains("props/matte-box.gltf: its plan's name `props-matte-box` is taken"), "{error}");
    std::fs::remove_file(dir.path().join("props/matte-box.gltf")).unwrap();
    let refused = |assets: &str| listed(assets).err().map(|e| e.to_string()).unwrap_or_default();
    assert!(refused("props/*.obj").contains("libraries[0].assets: `props/*.obj` names no .gltf or .glb file"));
    assert!(refused("props/[").contains("is not a glob"), "{}", refused("props/["));
    // The suite's own rules: a library's scene may not name its gltf, levels at most 4.
    let suite = dir.path().join("bad.json");
    for (library, field) in [
        (r#"{ "name": "a", "assets": "props", "scene": { "gltf": "x.glb" } }"#, "libraries[0].scene.gltf"),
        (r#"{ "name": "a", "assets": "props", "levels": 5 }"#, "libraries[0].levels"),
        (r#"{ "name": "a/b", "assets": "props" }"#, "libraries[0].name"),
    ] {
        std::fs::write(&suite, format!(r#"{{ "sweeps": [], "libraries": [{library}] }}"#)).unwrap();
        let error = shading_study::jobs::builtin_or_file_suite(suite.to_str().unwrap()).err().unwrap().to_string();
        assert!(error.contains(field), "{error}");
    }
}

#[test]
fn the_report_format_describes_every_key_of_a_librarys_table() {
    let row = shading_study::report::AssetRow {
        asset: "props/a.glb".into(),
        plan: "props-a".into(),
        objects: 1,
        shading: shading_study::report::ShadingCounts { gouraud: 1, ..Default::default() },
        evaluations: 10,
        all_phong_evaluations: 20,
        cost_ratio: Some(0.5),
        meets_budget: true,
        worst_object: Some(shading_study::report::WorstObject {
            name: "a".into(),
            highlight_max: 0.0,
            chosen: PlanShading::Gouraud { subdivide: 0 },
        }),
    };
    let library = shading_study::report::LibraryReport {
        name: "props".into(),
        assets: vec![row],
        skipped: vec![shading_study::report::SkippedAsset { asset: "props/b.glb".into(), reason: "bad".into() }],
    };
    let value = serde_json::json!({ "libraries": [library] });
    let docs = include_str!("../../docs/report-format.md");
    let mut keys = Vec::new();
    crate::common::collect_keys(&value, &mut |k| keys.push(k.to_owned()));
    let missing: Vec<&String> = keys.iter().filter(|k| !docs.contains(&format!("`{k}`"))).collect();
    assert!(missing.is_empty(), "docs/report-format.md does not describe {missing:?}");
}

#[test]
fn plan_given_a_folder_or_glob_gives_the_suite_that_plans_it_as_a_library() {
    let dir = tempfile::tempdir().unwrap();
    let props = dir.path().join("props");
    std::fs::create_dir(&props).unwrap();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/library/matte-box.glb"),
        props.join("matte-box.glb"),
    )
    .unwrap();
    for given in ["props", "props/*.glb"] {
        let output = study().current_dir(dir.path()).args(["plan", "--scene", given, "--out", "out"]).output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{stderr}");
        assert!(!dir.path().join("out").exists(), "a refused plan wrote its folder");
        // The suite the message gives, written where it says, plans the folder's asset.
        let suite = stderr.split("write ").nth(1).and_then(|s| s.split(" to a file in the current folder").next());
        let suite = suite.unwrap_or_else(|| panic!("no suite in: {stderr}"));
        std::fs::write(dir.path().join("suite.json"), suite).unwrap();
        let listed = shading_study::jobs::builtin_or_file_suite(dir.path().join("suite.json").to_str().unwrap())
            .and_then(|l| l.with_libraries(false))
            .unwrap_or_else(|e| panic!("{given}: the suggested suite {suite}: {e}"));
        let assets: Vec<_> = listed.libraries[0].assets.iter().map(|(a, _)| a.as_str()).collect();
        assert_eq!(assets, ["props/matte-box.glb"], "{given}");
    }
    // A file whose name looks like a glob is a scene, read as one.
    std::fs::write(dir.path().join("scene[1].json"), "not json").unwrap();
    let output =
        study().current_dir(dir.path()).args(["plan", "--scene", "scene[1].json", "--out", "o"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("scene[1].json") && !stderr.contains("libraries"), "{stderr}");
}
