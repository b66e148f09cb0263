//! Grading a user's vertex shader: correct shaders written as a student would (GLSL ES
//! 1.00, 3.00, WGSL) grade as the equations and render as the built-in Gouraud; every
//! catalogued mistake planted in a correct shader, alone and in pairs, is named; errors
//! point at the user's line; an endless loop returns.

use std::path::Path;
use std::sync::OnceLock;

use shading_study::jobs::{grade, measured_tolerance, vertex_values, GradeSettings};
use shading_study::shading::Mistake::*;
use shading_study::study::user_pipelines;
use shading_study::{
    grade::diagnose, grade::probe_scenes, grade::Observed, grade::ProbeScene, shader::UserShader, shading::Mistake,
    shading::MistakeSet, Mesh, Scene,
};

use crate::common::{gpu, study};

fn examples(file: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/shaders").join(file)
}

/// The exercise's shader with `mistakes` planted, one step per line, as a student writes
/// it (GLSL ES 1.00 for a three.js ShaderMaterial).
fn planted(mistakes: MistakeSet) -> String {
    let has = |m: Mistake| mistakes.has(m);
    let transform = if has(NormalWithoutNormalMatrix) {
        "normal"
    } else if has(NormalAsPoint) {
        "(modelViewMatrix * vec4(normal, 1.0)).xyz"
    } else {
        "normalMatrix * normal"
    };
    let n = if has(NormalNotNormalized) { transform.to_owned() } else { format!("normalize({transform})") };
    let direction = if has(LightInWorldSpace) { "mat3(viewMatrix) * uLightDirection" } else { "uLightDirection" };
    let l = if has(LightNotNormalized) { format!("({direction})") } else { format!("normalize({direction})") };
    let l = if has(LightNegated) { format!("-{l}") } else { l };
    let toward = if has(ViewFromCamera) { "mvPosition.xyz" } else { "-mvPosition.xyz" };
    let v = if has(ViewConstant) {
        "vec3(0.0, 0.0, 1.0)".to_owned()
    } else if has(ViewNotNormalized) {
        toward.to_owned()
    } else {
        format!("normalize({toward})")
    };
    let reflected = if has(ReflectWrongSign) { "reflect(l, n)" } else { "reflect(-l, n)" };
    let r = if has(ReflectionNotNormalized) { reflected.to_owned() } else { format!("normalize({reflected})") };
    let n_dot_l = if has(DiffuseUnclamped) { "dot(n, l)" } else { "max(dot(n, l), 0.0)" };
    let r_dot_v = if has(SpecularUnclamped) { "dot(r, v)" } else { "max(dot(r, v), 0.0)" };
    let specular = if has(ShininessMultiplied) { "rDotV * uShininess" } else { "pow(rDotV, uShininess)" };
    let gate = if has(SpecularGated) { "if (dot(n, l) <= 0.0) { specular = 0.0; }" } else { "" };
    let ambient = if has(AmbientTinted) { "uLightAmbientColor * uMaterialColor" } else { "uLightAmbientColor" };
    let diffuse =
        if has(DiffuseUntinted) { "nDotL * uKd * uLightColor" } else { "nDotL * uKd * uLightColor * uMaterialColor" };
    let tint = if has(SpecularTinted) { " * uMaterialColor" } else { "" };
    format!(
        "precision mediump float;
uniform vec3 uMaterialColor;
uniform float uKd;
uniform float uKs;
uniform float uShininess;
uniform vec3 uLightAmbientColor;
uniform vec3 uLightDirection;
uniform vec3 uLightColor;
varying vec3 vColor;
void main() {{
    vec4 mvPosition = modelViewMatrix * vec4(position, 1.0);
    vec3 n = {n};
    vec3 l = {l};
    vec3 v = {v};
    vec3 r = {r};
    float nDotL = {n_dot_l};
    float rDotV = {r_dot_v};
    float specular = {specular};
    {gate}
    vColor = {ambient} + {diffuse} + specular * uKs * uLightColor{tint};
    gl_Position = projectionMatrix * mvPosition;
}}
"
    )
}

/// The probes of the exercise's scene, its mesh and the tolerance this GPU gives them.
fn bench() -> &'static (Vec<ProbeScene>, Mesh, f64) {
    static BENCH: OnceLock<(Vec<ProbeScene>, Mesh, f64)> = OnceLock::new();
    BENCH.get_or_init(|| {
        let (ctx, _) = gpu();
        let scene = Scene::default();
        let mesh = shading_study::load_mesh(&scene).unwrap();
        let probes = probe_scenes(&scene);
        let builtin = user_pipelines(ctx, &shading_study::jobs::builtin_shader().compile_both().unwrap()).unwrap();
        let (tolerance, error) = measured_tolerance(&builtin, &probes, &mesh).unwrap();
        // f32 against f64 at m = 60: a few ulps of colours near 1, far under the cap.
        assert!(error > 0.0 && error < 2e-5, "the built-in Gouraud's own error {error}");
        assert!(tolerance <= shading_study::grade::TOLERANCE_CAP);
        (probes, mesh, tolerance)
    })
}

/// What the diagnosis names for a shader's text.
fn diagnosed(text: &str) -> Vec<MistakeSet> {
    let (ctx, _) = gpu();
    let (probes, mesh, tolerance) = bench();
    let shader = UserShader {
        file: "planted.vert".into(),
        language: shading_study::shader::ShaderLanguage::Glsl,
        text: text.into(),
    };
    let compiled = shader.compile_both().unwrap_or_else(|e| panic!("{e}\n{text}"));
    let built = user_pipelines(ctx, &compiled).unwrap();
    let values = vertex_values(&built, &shader.file, probes, mesh).unwrap();
    let observed: Vec<Observed> =
        probes.iter().zip(&values).map(|(probe, values)| Observed { probe, values }).collect();
    diagnose(&observed, mesh, *tolerance)
}

#[test]
fn correct_shaders_as_students_write_them_equal_the_equations_and_the_builtin_render() {
    let dir = tempfile::tempdir().unwrap();
    for file in ["exercise.vert", "exercise-es3.vert", "exercise.wgsl"] {
        let out = dir.path().join(file);
        let graded = grade(&GradeSettings { vertex: examples(file), scene: None, out: out.clone() }).unwrap();
        let r = &graded.report;
        assert!(r.equals_exercise, "{file}: {}", r.diagnosis);
        assert_eq!(r.explained_by, vec![Vec::<String>::new()], "{file}");
        assert!(r.tolerance.value <= 1e-4 && r.tolerance.value >= r.tolerance.builtin_error, "{file}");
        for p in &r.probes {
            assert!(p.max_error.is_some_and(|e| e <= r.tolerance.value), "{file}: {} {:?}", p.name, p.max_error);
        }
        assert_eq!(r.position.verdict, shading_study::grade::PositionVerdict::Correct, "{file}");
        // The same triangles and the same per-vertex colours: within 1/255 of the built-in
        // Gouraud's render, so the same metrics against Phong.
        assert!(
            r.against_phong.user_against_builtin_levels <= 1.0,
            "{file}: {}",
            r.against_phong.user_against_builtin_levels
        );
        let (user, builtin) = (&r.against_phong.user.measured, &r.against_phong.builtin.measured);
        assert!((user.p99 - builtin.p99).abs() <= 1.0 / 255.0, "{file}: p99 {} against {}", user.p99, builtin.p99);
        assert_eq!(user.highlights, builtin.highlights, "{file}");
        for name in ["grade.json", "grade.md", "vertex-error.png", "user.png", "against-phong/heatmap.png"] {
            assert!(out.join(name).is_file(), "{file}: {name}");
        }
        let md = std::fs::read_to_string(out.join("grade.md")).unwrap();
        assert!(md.contains("equals the exercise's equations"), "{md}");
    }
}

#[test]
fn the_planted_shader_without_mistakes_is_the_equations() {
    assert_eq!(diagnosed(&planted(MistakeSet::NONE)), vec![MistakeSet::NONE]);
}

/// Mistakes that give the same colours as another in every scene: r·(−v) = (−r)·v, so
/// either alone is the other, and both together cancel.
fn equivalent(a: MistakeSet, b: MistakeSet) -> bool {
    let both = MistakeSet::of(&[ReflectWrongSign, ViewFromCamera]).unwrap();
    if a == both {
        return b == MistakeSet::NONE;
    }
    let swap = |m: Mistake| match m {
        ReflectWrongSign => ViewFromCamera,
        ViewFromCamera => ReflectWrongSign,
        other => other,
    };
    MistakeSet::of(&a.iter().map(swap).collect::<Vec<_>>()) == Some(b)
}

/// Whether `planted` is named: alone, or among sets equivalent to it (and nothing else),
/// or, for a mistake harmless in that company, as the rest of the set.
fn named(planted: MistakeSet, found: &[MistakeSet]) -> bool {
    !found.is_empty()
        && found.iter().all(|f| *f == planted || equivalent(planted, *f))
        && (found.contains(&planted) || found.iter().any(|f| equivalent(planted, *f)))
}

#[test]
fn every_catalogued_mistake_alone_is_named() {
    for m in Mistake::ALL {
        let set = MistakeSet::of(&[m]).unwrap();
        let found = diagnosed(&planted(set));
        if m == ReflectionNotNormalized {
            // |2(n·l)n − l| = 1 for unit n and l: the same colours as the equations.
            assert_eq!(found, vec![MistakeSet::NONE], "{m:?}");
            continue;
        }
        assert!(
            named(set, &found),
            "{m:?}: found {:?}",
            found.iter().map(|s| s.iter().collect::<Vec<_>>()).collect::<Vec<_>>()
        );
    }
}

#[test]
fn every_pair_of_catalogued_mistakes_is_named_together() {
    let mut checked = 0;
    let mut unnamed = Vec::new();
    for (i, &a) in Mistake::ALL.iter().enumerate() {
        for &b in &Mistake::ALL[i + 1..] {
            let Some(set) = MistakeSet::of(&[a, b]) else { continue };
            let found = diagnosed(&planted(set));
            // A mistake harmless beside the other (r not normalized with unit n and l; a
            // view constant that needs no normalizing) leaves the other alone.
            let harmless = [a, b].into_iter().any(|m| {
                let rest: Vec<Mistake> = [a, b].into_iter().filter(|&x| x != m).collect();
                found.contains(&MistakeSet::of(&rest).unwrap())
            });
            match harmless {
                true => assert!(found.iter().all(|f| f.len() == 1), "{a:?} + {b:?}: {found:?}"),
                false => {
                    if !named(set, &found) {
                        let found: Vec<Vec<Mistake>> = found.iter().map(|s| s.iter().collect()).collect();
                        unnamed.push(format!("{a:?} + {b:?}: found {found:?}"));
                    }
                }
            }
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked} pairs");
    assert!(unnamed.is_empty(), "{} of {checked} pairs not named:\n{}", unnamed.len(), unnamed.join("\n"));
}

#[test]
fn an_uncatalogued_change_is_unexplained_not_misnamed() {
    // A specular exponent of twice uShininess: no mistake of the catalogue.
    let text = planted(MistakeSet::NONE).replace("pow(rDotV, uShininess)", "pow(rDotV, 2.0 * uShininess)");
    assert_eq!(diagnosed(&text), Vec::<MistakeSet>::new());
    // A colour off by 1e-3 everywhere: far under a level, far over the tolerance.
    let text = planted(MistakeSet::NONE).replace("gl_Position =", "vColor += vec3(0.001);\n    gl_Position =");
    assert_eq!(diagnosed(&text), Vec::<MistakeSet>::new());
}

#[test]
fn a_wrong_gl_position_is_named() {
    let (_, _) = gpu();
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("projectionMatrix * mvPosition", "mvPosition", shading_study::grade::PositionVerdict::ProjectionLeftOut),
        (
            "projectionMatrix * mvPosition",
            "projectionMatrix * vec4(position, 1.0)",
            shading_study::grade::PositionVerdict::ModelViewLeftOut,
        ),
        ("projectionMatrix * mvPosition", "vec4(position, 0.0)", shading_study::grade::PositionVerdict::WIsZero),
    ];
    for (k, (old, new, expected)) in cases.into_iter().enumerate() {
        let file = dir.path().join(format!("position-{k}.vert"));
        std::fs::write(&file, planted(MistakeSet::NONE).replace(old, new)).unwrap();
        let graded =
            grade(&GradeSettings { vertex: file, scene: None, out: dir.path().join(format!("out-{k}")) }).unwrap();
        assert_eq!(graded.report.position.verdict, expected, "{new}");
        // The colours are still the exercise's: the position is judged apart, and fails.
        assert!(graded.report.equals_exercise, "{new}");
        assert!(!graded.passed, "{new}");
        assert!(graded.report.verdict.contains("gl_Position does not"), "{}", graded.report.verdict);
    }
}

#[test]
fn the_mistaken_shader_exits_1_naming_the_mistake_and_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let output = study()
        .args(["grade", "--vertex"])
        .arg(examples("mistake-light-world-space.vert"))
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert_eq!(output.status.code(), Some(1), "{stdout}{}", String::from_utf8_lossy(&output.stderr));
    assert!(stdout.contains("world space"), "{stdout}");
    // Line 18 of the example is `vec3 l = normalize(mat3(viewMatrix) * uLightDirection);`.
    let text = std::fs::read_to_string(examples("mistake-light-world-space.vert")).unwrap();
    assert!(text.lines().nth(17).unwrap().contains("viewMatrix"));
    assert!(stdout.contains("line 18 of"), "{stdout}");
    let report: shading_study::report::GradeReport =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("grade.json")).unwrap()).unwrap();
    assert_eq!(report.explained_by, vec![vec!["light-in-world-space".to_owned()]]);
}

/// `grade`'s refusal of a shader: exit 2 and one line on stderr.
fn refused(text: &str, name: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join(name);
    std::fs::write(&file, text).unwrap();
    let start = std::time::Instant::now();
    let output =
        study().args(["grade", "--vertex"]).arg(&file).arg("--out").arg(dir.path().join("out")).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(start.elapsed().as_secs() < 60, "returned within a bound");
    assert!(!dir.path().join("out/grade.json").exists(), "nothing written for a refused shader");
    stderr
}

#[test]
fn errors_point_at_the_users_line_and_name_what_is_missing() {
    let mut lines: Vec<String> = planted(MistakeSet::NONE).lines().map(str::to_owned).collect();
    lines[6] = "uniform vec3 uLightDirection +;".into();
    let stderr = refused(&lines.join("\n"), "broken.vert");
    assert!(stderr.contains("broken.vert:7:"), "{stderr}");
    let mut lines: Vec<String> = planted(MistakeSet::NONE).lines().map(str::to_owned).collect();
    lines[12] = "    vec3 l = normalize(uLightDirection) +;".into();
    let stderr = refused(&lines.join("\n"), "broken.vert");
    assert!(stderr.contains("broken.vert:13:"), "{stderr}");
    let stderr = refused(
        &planted(MistakeSet::NONE).replace("uniform float uKs;", "uniform float uKs;\nuniform float uRoughness;"),
        "unknown.vert",
    );
    assert!(stderr.contains("unknown.vert:5:") && stderr.contains("`uRoughness`"), "{stderr}");
    let stderr = refused(&planted(MistakeSet::NONE).replace("uKs", "uSpecular"), "undeclared.vert");
    assert!(stderr.contains("uSpecular") && stderr.contains("undeclared.vert:"), "{stderr}");
    let stderr = refused(
        &planted(MistakeSet::NONE)
            .replace("varying vec3 vColor;", "varying vec3 vColour;")
            .replace("vColor =", "vColour ="),
        "no-vcolor.vert",
    );
    assert!(stderr.contains("vColor"), "{stderr}");
    let stderr = refused(
        "fn vertex(input: VertexInput) -> VertexOutput {\n    return VertexOutput(vec4(0.0), 1.0);\n}\n",
        "wrong.wgsl",
    );
    assert!(stderr.contains("wrong.wgsl:2:"), "{stderr}");
}

#[test]
fn an_endless_loop_is_stopped_and_refused() {
    let text = planted(MistakeSet::NONE).replace("gl_Position =", "float x = 0.0;\n    while (true) { for (int i = 0; i >= 0; i++) { x += 1.0; } }\n    vColor += vec3(x);\n    gl_Position =");
    let stderr = refused(&text, "endless.vert");
    assert!(stderr.contains("endless.vert") && stderr.contains("loops ran past 4096"), "{stderr}");
    // A loop that ends is graded like any code.
    let text = planted(MistakeSet::NONE)
        .replace("gl_Position =", "for (int i = 0; i < 8; i++) { vColor += vec3(0.0); }\n    gl_Position =");
    assert_eq!(diagnosed(&text), vec![MistakeSet::NONE]);
}

#[test]
fn a_suite_with_a_user_model_judges_it_like_gouraud_and_check_catches_a_changed_shader() {
    use shading_study::jobs::{run_suite_to, Quiet, RunSettings};
    let dir = tempfile::tempdir().unwrap();
    let shader = dir.path().join("mine.vert");
    std::fs::copy(examples("exercise.vert"), &shader).unwrap();
    let suite = dir.path().join("models.json");
    std::fs::write(
        &suite,
        r#"{ "sweeps": [{ "name": "suzanne", "scene": { "image": { "width": 64, "height": 64 } },
              "parameter": "object.subdivide", "values": [0, 1] }],
            "models": { "mine": { "vertex": "mine.vert" } } }"#,
    )
    .unwrap();
    let run = |out: &Path| {
        let settings = RunSettings {
            suite: suite.to_str().unwrap().into(),
            out: out.to_owned(),
            repetitions: 1,
            finalist_repetitions: 2,
            flip: false,
            ..Default::default()
        };
        let outcome = run_suite_to(&settings, out, &Quiet).unwrap();
        // The model's shipped pass is timed apart from the metrics, once per case.
        assert_eq!(outcome.timings.models.len(), outcome.summary.cases.len());
        let page = std::fs::read_to_string(out.join("index.html")).unwrap();
        let required = outcome.summary.sweeps[0].answers[0].answer.models_required[0].required;
        let expected = match required {
            Some(v) => format!("model <code>mine</code> meets the budget from subdivide {v}"),
            None => "model <code>mine</code> meets the budget nowhere in this sweep".to_owned(),
        };
        assert!(page.contains(&expected), "the page states the model's answer: {expected}");
        outcome.summary
    };
    let baseline = run(&dir.path().join("first"));
    for case in &baseline.cases {
        let against = &case.result().unwrap().against_reference;
        let [mine] = &against.models[..] else { panic!("{}: {:?}", case.id, against.models) };
        assert_eq!(mine.name, "mine");
        // The exercise's shader as a student writes it renders as the built-in Gouraud.
        assert!((mine.measured.p99 - against.gouraud.p99).abs() <= 1.0 / 255.0, "{}", case.id);
        assert!((mine.measured.max - against.gouraud.max).abs() <= 1.0 / 255.0, "{}", case.id);
        // One lighting evaluation per vertex, as Gouraud's: counted, or the vertex count.
        let gouraud = case.result().unwrap().evaluations.gouraud;
        assert_eq!(mine.evaluations, gouraud, "{}", case.id);
    }
    let answer = &baseline.sweeps[0].answers[0].answer;
    assert_eq!(answer.models_required.len(), 1);
    assert_eq!(answer.models_required[0].required, answer.gouraud_required, "the same shader, the same answer");
    let same = shading_study::check(&baseline, &run(&dir.path().join("second")), &shading_study::Tolerances::default());
    assert!(!same.failed(), "{}", same.table(false));
    assert!(same.rows.iter().any(|r| r.metric == "mine: p99"), "the model's metrics are checked");
    // The reflection's sign flipped: the highlights move, and the check says so.
    let mistaken = std::fs::read_to_string(examples("mistake-reflect-sign.vert")).unwrap();
    std::fs::write(&shader, mistaken).unwrap();
    let changed =
        shading_study::check(&baseline, &run(&dir.path().join("third")), &shading_study::Tolerances::default());
    assert!(changed.failed());
    let worse: Vec<&str> = changed
        .rows
        .iter()
        .filter(|r| r.verdict == shading_study::regression::Verdict::Worse)
        .map(|r| r.metric.as_str())
        .collect();
    assert!(!worse.is_empty() && worse.iter().all(|m| m.starts_with("mine: ")), "{worse:?}");
}

#[test]
fn a_suite_model_that_cannot_run_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.vert"), "varying vec3 vColor;\nvoid main() { vColor = uNope; }\n").unwrap();
    let suite = dir.path().join("bad.json");
    std::fs::write(
        &suite,
        r#"{ "sweeps": [{ "name": "one", "scene": {} }], "models": { "mine": { "vertex": "bad.vert" } } }"#,
    )
    .unwrap();
    let out = dir.path().join("out");
    let output = study().args(["run", "--quiet", "--suite"]).arg(&suite).arg("--out").arg(&out).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("models.mine") && stderr.contains("bad.vert:2:") && stderr.contains("uNope"), "{stderr}");
    assert!(!out.join("summary.json").exists());
    let suite_named = dir.path().join("named.json");
    std::fs::write(
        &suite_named,
        r#"{ "sweeps": [{ "name": "one", "scene": {} }], "models": { "phong": { "vertex": "bad.vert" } } }"#,
    )
    .unwrap();
    let output = study().args(["run", "--quiet", "--suite"]).arg(&suite_named).arg("--out").arg(&out).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("models.phong"), "{stderr}");
}

#[test]
fn the_exercises_own_normal_advice_is_right_with_a_note_under_a_non_uniform_scale() {
    // normalize(vec3(modelViewMatrix * vec4(normal, 0.0))): the normal matrix for the
    // exercise's rotations and uniform scales, not for (1, 1.6, 0.7).
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("advice.vert");
    let text = planted(MistakeSet::NONE).replace(
        "vec3 n = normalize(normalMatrix * normal);",
        "vec3 n = normalize(vec3(modelViewMatrix * vec4(normal, 0.0)));",
    );
    assert!(text.contains("vec4(normal, 0.0)"));
    std::fs::write(&file, text).unwrap();
    let graded = grade(&GradeSettings { vertex: file, scene: None, out: dir.path().join("out") }).unwrap();
    let r = &graded.report;
    assert!(r.equals_exercise, "{}", r.diagnosis);
    assert!(graded.passed);
    let probe = r.probes.iter().find(|p| p.name == "non-uniform").unwrap();
    assert!(!probe.in_verdict && probe.vertices_over > 0, "{probe:?}");
    assert_eq!(r.notes.len(), 1);
    assert!(r.notes[0].contains("non-uniform") && r.notes[0].contains("normalMatrix"), "{}", r.notes[0]);
    // The correct shader gets no note.
    let plain = dir.path().join("plain.vert");
    std::fs::write(&plain, planted(MistakeSet::NONE)).unwrap();
    let graded = grade(&GradeSettings { vertex: plain, scene: None, out: dir.path().join("plain-out") }).unwrap();
    assert!(graded.report.notes.is_empty(), "{:?}", graded.report.notes);
}
