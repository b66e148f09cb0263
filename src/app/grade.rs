//! `grade`: a user's vertex shader judged per vertex against the exercise's equations on
//! the scene and its probes, its mistakes named from the catalogue, and its render judged
//! against Phong beside the built-in Gouraud's.

use std::path::{Path, PathBuf};

use glam::DVec3;

use crate::app::write::write_diff_outputs;
use crate::app::{within, Outcome};
use crate::diff::DiffOptions;
use crate::frame::Frame;
use crate::gpu::{Context, Renderer, UserPipelines, VertexValues};
use crate::grade::{
    diagnose, expected_colors, judge_positions, probe_scenes, set_names, vertex_differences, vertex_error, Observed,
    ProbeScene, TOLERANCE_CAP, TOLERANCE_FLOOR, TOLERANCE_MARGIN,
};
use crate::io::{create_dir, write_atomic, write_frame_png, write_png};
use crate::layout::GradeLayout;
use crate::mesh::Mesh;
use crate::presentation::{grade_markdown, images, vertex_error_image};
use crate::report::{
    to_json, AgainstPhong, Budget, DiffReport, GradeReport, GradeTolerance, Measured, PositionResult, ProbeResult,
    RenderJudged, GRADE_SCHEMA,
};
use crate::scene::Scene;
use crate::shader::{ShaderError, ShaderLanguage, ShaderUse, UserShader, LOOP_ITERATION_LIMIT};
use crate::shading::{MistakeSet, ShadingModel};
use crate::shown::diff_and_show;
use crate::study::failures;
use crate::Error;

/// The crate's own Gouraud vertex stage in the user-shader form: what the tolerance is
/// measured with, through the same per-vertex readback as the user's shader.
const BUILTIN_VERTEX: &str = "
fn vertex(input: VertexInput) -> VertexOutput {
    let position = scene.model_view * vec4(input.position, 1.0);
    let s = shade(position.xyz, scene.normal_matrix * input.normal);
    return VertexOutput(scene.projection * position, s.color);
}
";

/// The crate's own Gouraud vertex stage as a user's WGSL shader.
pub fn builtin_shader() -> UserShader {
    UserShader { file: "the crate's Gouraud".into(), language: ShaderLanguage::Wgsl, text: BUILTIN_VERTEX.into() }
}

/// The tolerance on these probes and the built-in Gouraud's own largest error it comes
/// from: clamp(margin × error, floor, cap).
pub fn measured_tolerance(builtin: &UserPipelines, probes: &[ProbeScene], mesh: &Mesh) -> Result<(f64, f64), Error> {
    let values = vertex_values(builtin, &builtin_shader(), probes, mesh)?;
    let error = probes
        .iter()
        .zip(&values)
        .map(|(p, v)| vertex_error(&vertex_differences(v, &expected_colors(&p.scene, mesh, MistakeSet::NONE)), 0.0).max)
        .fold(0.0, f64::max);
    Ok(((TOLERANCE_MARGIN * error).clamp(TOLERANCE_FLOOR, TOLERANCE_CAP), error))
}

/// What `grade` is asked.
#[derive(Debug, Clone, PartialEq)]
pub struct GradeSettings {
    /// The user's vertex shader (`.wgsl` for WGSL, anything else three.js GLSL).
    pub vertex: PathBuf,
    /// The scene (default: the exercise's).
    pub scene: Option<PathBuf>,
    /// The output folder.
    pub out: PathBuf,
}

/// A graded shader: the report and the frames its pictures come from.
pub struct Graded {
    /// grade.json's content.
    pub report: GradeReport,
    /// Exit 0 when it equals the equations, 1 when it differs.
    pub outcome: Outcome,
}

/// A shader built into its two pipelines.
pub fn pipelines(ctx: &Context, shader: &UserShader) -> Result<UserPipelines, Error> {
    crate::study::user_pipelines(ctx, shader)
}

/// Every probe's per-vertex values, refused where a vertex ran past the loop bound.
pub fn vertex_values(
    pipelines: &UserPipelines,
    shader: &UserShader,
    probes: &[ProbeScene],
    mesh: &Mesh,
) -> Result<Vec<Vec<VertexValues>>, Error> {
    probes
        .iter()
        .map(|probe| {
            let values = within(pipelines.vertices(&probe.scene, mesh), || shader.file.clone())?;
            if let Some((k, v)) = values.iter().enumerate().find(|(_, v)| v.loops > LOOP_ITERATION_LIMIT) {
                return Err(Error::Shader(ShaderError {
                    file: shader.file.clone(),
                    at: None,
                    message: format!(
                        "its loops ran past {LOOP_ITERATION_LIMIT} iterations at vertex {k} ({} so far) and were stopped: \
                         a loop without an end? A vertex shader needs far fewer",
                        v.loops
                    ),
                }));
            }
            Ok(values)
        })
        .collect()
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

fn judged(measured: Measured, budget: &Budget) -> RenderJudged {
    let failures = failures(&measured, budget);
    RenderJudged { meets_budget: failures.is_empty(), measured, failures }
}

/// The diagnosis in words.
fn diagnosis_text(explained: &[MistakeSet]) -> String {
    match explained {
        [] => "Nothing in the catalogue of mistakes (alone or in pairs) explains these colours: see where the \
               per-vertex error is largest (vertex-error.png) and the probes where it shows."
            .to_owned(),
        [only] if only.is_empty() => "It equals the exercise's equations on every probe.".to_owned(),
        [only] => {
            let parts: Vec<&str> = only.iter().map(|m| m.describe()).collect();
            format!("Explained by: {}.", parts.join("; and "))
        }
        several => {
            let options: Vec<String> =
                several.iter().map(|s| s.iter().map(|m| m.describe()).collect::<Vec<_>>().join(" and ")).collect();
            format!(
                "Explained equally by any of these (they give the same colours on every probe): {}.",
                options.join(" | ")
            )
        }
    }
}

/// The line a single explaining mistake most likely lives on, else the colour's line.
fn mistake_line(shader: &UserShader, explained: &[MistakeSet], equals_exercise: bool) -> Option<usize> {
    if equals_exercise {
        return None;
    }
    let hinted = match explained {
        [only] => only.iter().next().and_then(|m| shader.line_with(m.hints())),
        _ => None,
    };
    hinted.or_else(|| shader.color_line())
}

/// Grades the shader and writes grade.json, grade.md and the pictures into `settings.out`.
pub fn grade(settings: &GradeSettings) -> Result<Graded, Error> {
    // Everything that can be checked without a GPU is checked first.
    let shader = UserShader::read(&settings.vertex)?;
    for purpose in [ShaderUse::Points, ShaderUse::Triangles] {
        shader.compile(purpose)?;
    }
    let (scene_file, scene) = match &settings.scene {
        Some(path) => (path.display().to_string(), crate::io::load_scene(path)?),
        None => ("the exercise's scene".to_owned(), Scene::default()),
    };
    if !scene.objects.is_empty() || scene.gltf.is_some() {
        return Err(Error::Input(format!(
            "{scene_file}: a scene of several objects; grade a shader on a scene of one `object`"
        )));
    }
    let mesh = within(crate::io::load_mesh(&scene), || format!("{scene_file}: object.mesh"))?;
    let ctx = Context::new()?;
    let file = scene_file.clone();
    scene.check_image_limit(&file, ctx.max_image_dimension(), &ctx.report.name)?;
    if let Some(available) = crate::io::available_memory() {
        scene.check_memory(&file, available, true)?;
    }

    let probes = probe_scenes(&scene);
    let builtin = pipelines(&ctx, &builtin_shader())?;
    let (tolerance, builtin_error) = measured_tolerance(&builtin, &probes, &mesh)?;
    let user = pipelines(&ctx, &shader)?;
    let user_values = vertex_values(&user, &shader, &probes, &mesh)?;
    let correct: Vec<Vec<DVec3>> = probes.iter().map(|p| expected_colors(&p.scene, &mesh, MistakeSet::NONE)).collect();
    let differences: Vec<Vec<f64>> = user_values.iter().zip(&correct).map(|(v, e)| vertex_differences(v, e)).collect();
    let probe_results: Vec<ProbeResult> = probes
        .iter()
        .zip(&differences)
        .map(|(p, d)| {
            let e = vertex_error(d, tolerance);
            ProbeResult {
                name: p.name.into(),
                why: p.why.into(),
                in_verdict: p.in_verdict,
                max_error: finite(e.max),
                worst_vertex: e.worst_vertex,
                vertices_over: e.over,
            }
        })
        .collect();
    let observed: Vec<Observed> =
        probes.iter().zip(&user_values).map(|(probe, values)| Observed { probe, values }).collect();
    let explained = diagnose(&observed, &mesh, tolerance);
    let equals_exercise = explained == [MistakeSet::NONE];
    let mut notes = Vec::new();
    let non_uniform = probe_results.iter().find(|p| !p.in_verdict);
    if let (true, Some(p)) = (equals_exercise, non_uniform) {
        if p.vertices_over > 0 {
            notes.push(format!(
                "under a non-uniform scale (probe `{}`) your normals differ from normalMatrix's (largest error {}): \
                 modelViewMatrix * vec4(normal, 0.0) is the normal matrix only for rotations and uniform scales, \
                 as the exercise's scenes are",
                p.name,
                p.max_error.map_or("not finite".to_owned(), |e| format!("{e:.2e}"))
            ));
        }
    }
    let (position, relative) = judge_positions(&scene, &mesh, &user_values[0]);
    let placed = position == crate::grade::PositionVerdict::Correct;
    let verdict = match (equals_exercise, placed) {
        (true, true) => "Your shader equals the exercise's equations per vertex.",
        (true, false) => "Your shader's colours equal the exercise's equations, but its gl_Position does not.",
        (false, _) => "Your shader differs from the exercise's equations.",
    }
    .to_owned();

    // The renders: the user's, the built-in Gouraud's and Phong's, on the scene.
    let renderer = Renderer::new(&ctx)?;
    let prepared = within(renderer.prepare(&scene, &mesh), || file.clone())?;
    let phong = within(renderer.render(&prepared, ShadingModel::Phong), || file.clone())?;
    let gouraud = within(renderer.render(&prepared, ShadingModel::Gouraud), || file.clone())?;
    // The factors of the equations that explain the colours; without an explanation, the
    // exercise's at the same vertices (the highlight regions are the reference's either way).
    let factors = explained.first().copied().unwrap_or(MistakeSet::NONE);
    let terms = crate::study::exercise_terms(&scene, &mesh, factors);
    let mine = within(user.render(&scene, &mesh, &terms), || shader.file.clone())?;
    let options = DiffOptions { flip: false, ..DiffOptions::default() };
    let budget = Budget::default();
    let (user_diff, phong_shown, mine_shown) = diff_and_show(&phong, &mine, &options, None)?;
    let (builtin_diff, _, gouraud_shown) = diff_and_show(&phong, &gouraud, &options, None)?;
    let (against_gouraud, _, _) = diff_and_show(&gouraud, &mine, &options, None)?;
    let report = GradeReport {
        schema: GRADE_SCHEMA.into(),
        shader: shader.file.clone(),
        language: shader.language,
        adapter: ctx.report.clone(),
        vertices: mesh.vertex_count() as u32,
        equals_exercise,
        verdict,
        tolerance: GradeTolerance {
            value: tolerance,
            builtin_error,
            margin: TOLERANCE_MARGIN,
            floor: TOLERANCE_FLOOR,
            cap: TOLERANCE_CAP,
        },
        probes: probe_results,
        explained_by: explained.iter().map(|s| set_names(*s)).collect(),
        diagnosis: diagnosis_text(&explained),
        line: mistake_line(&shader, &explained, equals_exercise),
        position: PositionResult {
            verdict: position,
            statement: position.describe().to_owned(),
            max_relative_error: finite(relative),
        },
        notes,
        against_phong: AgainstPhong {
            user: judged(Measured::of(&user_diff), &budget),
            builtin: judged(Measured::of(&builtin_diff), &budget),
            user_factors_known: !explained.is_empty(),
            user_against_builtin_levels: (against_gouraud.max_channel.max * 255.0).round(),
        },
    };

    // The files, each written whole.
    let layout = GradeLayout::new(&settings.out);
    create_dir(layout.dir())?;
    let scale = crate::diff::DEFAULT_HEATMAP_SCALE;
    for (dir, diff, reference, test, names) in [
        (layout.against_phong(), &user_diff, &phong_shown, &mine_shown, ["your shader", "Phong"]),
        (layout.builtin_against_phong(), &builtin_diff, &phong_shown, &gouraud_shown, ["Gouraud", "Phong"]),
        (layout.against_gouraud(), &against_gouraud, &gouraud_shown, &mine_shown, ["your shader", "Gouraud"]),
    ] {
        create_dir(dir.dir())?;
        let report = DiffReport::new(diff, names[1], names[0], &options, scale);
        write_diff_outputs(&dir, &report, &images(diff, reference, test, scale, names))?;
    }
    write_frame_png(&layout.render(), &mine)?;
    // The probe where the shader is furthest from the equations: where a mistake shows.
    let shown = (0..probes.len())
        .filter(|&k| probes[k].in_verdict)
        .max_by(|&a, &b| {
            let worst = |k: usize| differences[k].iter().copied().fold(0.0, f64::max);
            worst(a).total_cmp(&worst(b)).then(b.cmp(&a))
        })
        .unwrap_or(0);
    let errors = per_pixel_vertex_error(&builtin, &probes[shown].scene, &mesh, &differences[shown])?;
    let picture = vertex_error_image(scene.image.width, scene.image.height, &errors, tolerance, probes[shown].name);
    write_png(&layout.vertex_error(), &picture)?;
    write_atomic(&layout.report(), to_json(&report).as_bytes())?;
    write_atomic(&layout.summary(), grade_markdown(&report).as_bytes())?;
    let outcome = Outcome::from_ok(equals_exercise && placed);
    Ok(Graded { report, outcome })
}

/// Each pixel's interpolated per-vertex error, drawn with the exercise's transform (not
/// the user's, which may be wrong) so the picture shows the mesh as the scene places it.
fn per_pixel_vertex_error(
    builtin: &UserPipelines,
    scene: &Scene,
    mesh: &Mesh,
    differences: &[f64],
) -> Result<Vec<Option<f32>>, Error> {
    let terms: Vec<[f32; 4]> = differences.iter().map(|&d| [d.min(1e30) as f32, 0.0, 0.0, 0.0]).collect();
    let frame: Frame = builtin.render(scene, mesh, &terms)?;
    let terms = frame.terms.unwrap_or_default();
    Ok(frame.color.iter().zip(&terms).map(|(c, t)| (c[3] > 0.5).then_some(t[0])).collect())
}

/// `grade` as the binary runs it: the report's verdict line on stdout.
pub fn grade_command(settings: &GradeSettings) -> Result<Outcome, Error> {
    let graded = grade(settings)?;
    let r = &graded.report;
    println!("{}", r.verdict);
    if !r.equals_exercise {
        println!("{}", r.diagnosis);
        if let Some(line) = r.line {
            println!("most likely on line {line} of {}", r.shader);
        }
    }
    if r.position.verdict != crate::grade::PositionVerdict::Correct {
        println!("{}", r.position.statement);
    }
    for note in &r.notes {
        println!("note: {note}");
    }
    println!("grade.md, grade.json and the pictures are in {}", display(&settings.out));
    Ok(graded.outcome)
}

fn display(path: &Path) -> String {
    path.display().to_string()
}
