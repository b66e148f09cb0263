//! `grade`: a user's vertex shader judged per vertex against the exercise's equations on
//! the scene and its probes, its mistakes named from the catalogue, and its render judged
//! against Phong beside the built-in Gouraud's.

use std::path::PathBuf;

use crate::diff::DiffOptions;
use crate::error::Error;
use crate::frame::Frame;
use crate::gpu::{Context, Renderer, UserPipelines, VertexValues};
use crate::grade::{
    diagnose, expected_colors, judge_positions, probe_scenes, set_names, vertex_differences, vertex_error, Observed,
    ProbeScene, TOLERANCE_CAP, TOLERANCE_FLOOR, TOLERANCE_MARGIN,
};
use crate::io::{create_dir, write_atomic, write_frame_png, write_png};
use crate::jobs::within;
use crate::jobs::write::write_diff_outputs;
use crate::layout::GradeLayout;
use crate::mesh::Mesh;
use crate::pictured::diff_and_show;
use crate::presentation::{grade_markdown, images, vertex_error_image};
use crate::report::{
    to_json, AgainstPhong, Budget, DiffReport, GradeReport, GradeTolerance, Measured, PositionResult, ProbeResult,
    RenderJudged, GRADE_SCHEMA,
};
use crate::scene::Scene;
use crate::shader::{Compiled, ShaderError, ShaderLanguage, UserShader, LOOP_ITERATION_LIMIT};
use crate::shading::{MistakeSet, ShadingModel};
use crate::study::failures;
use crate::study::user_pipelines;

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
    let values = vertex_values(builtin, &builtin_shader().file, probes, mesh)?;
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

/// A graded shader: its report and whether it passed.
pub struct Graded {
    /// grade.json's content.
    pub report: GradeReport,
    /// Whether it equals the equations and places the vertices where the exercise does.
    pub passed: bool,
}

/// Every probe's per-vertex values, refused where a vertex ran past the loop bound.
pub fn vertex_values(
    pipelines: &UserPipelines,
    file: &str,
    probes: &[ProbeScene],
    mesh: &Mesh,
) -> Result<Vec<Vec<VertexValues>>, Error> {
    probes
        .iter()
        .map(|probe| {
            let values = within(pipelines.vertices(&probe.scene, mesh), || file.to_owned())?;
            if let Some((k, v)) = values.iter().enumerate().find(|(_, v)| v.loops > LOOP_ITERATION_LIMIT) {
                return Err(Error::Shader(ShaderError {
                    file: file.to_owned(),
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

/// The shader, scene and mesh, checked without a GPU.
fn checked_inputs(settings: &GradeSettings) -> Result<(UserShader, Compiled, String, Scene, Mesh), Error> {
    let shader = UserShader::read(&settings.vertex)?;
    let compiled = shader.compile_both()?;
    let (scene_file, scene) = match &settings.scene {
        Some(path) => (path.display().to_string(), crate::load::load_scene(path)?),
        None => ("the exercise's scene".to_owned(), Scene::default()),
    };
    if !scene.objects.is_empty() || scene.gltf.is_some() {
        return Err(Error::Input(format!(
            "{scene_file}: a scene of several objects; grade a shader on a scene of one `object`"
        )));
    }
    let mesh = within(crate::load::load_mesh(&scene), || format!("{scene_file}: object.mesh"))?;
    Ok((shader, compiled, scene_file, scene, mesh))
}

/// The shader per vertex on every probe: against the equations, explained, placed.
struct PerVertex {
    probes: Vec<ProbeScene>,
    tolerance: f64,
    builtin_error: f64,
    /// Per probe, each vertex's difference from the equations.
    differences: Vec<Vec<f64>>,
    explained: Vec<MistakeSet>,
    position: (crate::grade::PositionVerdict, f64),
}

impl PerVertex {
    fn equals_exercise(&self) -> bool {
        self.explained == [MistakeSet::NONE]
    }

    fn placed(&self) -> bool {
        self.position.0 == crate::grade::PositionVerdict::Correct
    }

    fn probe_results(&self) -> Vec<ProbeResult> {
        self.probes
            .iter()
            .zip(&self.differences)
            .map(|(p, d)| {
                let e = vertex_error(d, self.tolerance);
                ProbeResult {
                    name: p.name.into(),
                    why: p.why.into(),
                    in_verdict: p.in_verdict,
                    max_error: finite(e.max),
                    worst_vertex: e.worst_vertex,
                    vertices_over: e.over,
                }
            })
            .collect()
    }

    /// The non-uniform scale's remark, where the colours are right elsewhere but not there.
    fn notes(&self) -> Vec<String> {
        let results = self.probe_results();
        let Some(p) = results.iter().find(|p| !p.in_verdict).filter(|p| self.equals_exercise() && p.vertices_over > 0)
        else {
            return Vec::new();
        };
        vec![format!(
            "under a non-uniform scale (probe `{}`) your normals differ from normalMatrix's (largest error {}): \
             modelViewMatrix * vec4(normal, 0.0) is the normal matrix only for rotations and uniform scales, \
             as the exercise's scenes are",
            p.name,
            p.max_error.map_or("not finite".to_owned(), |e| format!("{e:.2e}"))
        )]
    }

    fn verdict(&self) -> &'static str {
        match (self.equals_exercise(), self.placed()) {
            (true, true) => "Your shader equals the exercise's equations per vertex.",
            (true, false) => "Your shader's colours equal the exercise's equations, but its gl_Position does not.",
            (false, _) => "Your shader differs from the exercise's equations.",
        }
    }

    /// The verdict probe where the shader is furthest from the equations: where a mistake
    /// shows.
    fn worst_probe(&self) -> usize {
        let worst = |k: usize| self.differences[k].iter().copied().fold(0.0, f64::max);
        (0..self.probes.len())
            .filter(|&k| self.probes[k].in_verdict)
            .max_by(|&a, &b| worst(a).total_cmp(&worst(b)).then(b.cmp(&a)))
            .unwrap_or(0)
    }
}

fn per_vertex(
    builtin: &UserPipelines,
    user: &UserPipelines,
    shader: &UserShader,
    scene: &Scene,
    mesh: &Mesh,
) -> Result<PerVertex, Error> {
    let probes = probe_scenes(scene);
    let (tolerance, builtin_error) = measured_tolerance(builtin, &probes, mesh)?;
    let values = vertex_values(user, &shader.file, &probes, mesh)?;
    let differences = probes
        .iter()
        .zip(&values)
        .map(|(p, v)| vertex_differences(v, &expected_colors(&p.scene, mesh, MistakeSet::NONE)))
        .collect();
    let observed: Vec<Observed> =
        probes.iter().zip(&values).map(|(probe, values)| Observed { probe, values }).collect();
    let explained = diagnose(&observed, mesh, tolerance);
    let position = judge_positions(scene, mesh, &values[0]);
    Ok(PerVertex { probes, tolerance, builtin_error, differences, explained, position })
}

/// The three diffs of a grade: the user's render and the built-in Gouraud's against Phong,
/// and the user's against the built-in Gouraud's, with the frames as shown.
struct Renders {
    mine: Frame,
    against_phong: (crate::diff::Diff, crate::pictured::Shown, crate::pictured::Shown),
    builtin_against_phong: (crate::diff::Diff, crate::pictured::Shown),
    against_gouraud: crate::diff::Diff,
}

const GRADE_DIFF: DiffOptions = DiffOptions {
    threshold: 0.1,
    pixels_per_degree: crate::diff::DEFAULT_PIXELS_PER_DEGREE,
    flip: false,
    compared: crate::diff::Compared::Either,
};

fn renders(
    ctx: &Context,
    user: &UserPipelines,
    scene: &Scene,
    mesh: &Mesh,
    factors: MistakeSet,
) -> Result<Renders, Error> {
    let renderer = Renderer::new(ctx)?;
    let prepared = renderer.prepare(scene, mesh)?;
    let phong = renderer.render(&prepared, ShadingModel::Phong)?;
    let gouraud = renderer.render(&prepared, ShadingModel::Gouraud)?;
    // The factors of the equations that explain the colours; without an explanation, the
    // exercise's at the same vertices (the highlight regions are the reference's either way).
    let mine = user.render(scene, mesh, &crate::study::exercise_terms(scene, mesh, factors))?;
    let against_phong = diff_and_show(&phong, &mine, &GRADE_DIFF, None)?;
    let (builtin_diff, _, gouraud_shown) = diff_and_show(&phong, &gouraud, &GRADE_DIFF, None)?;
    let (against_gouraud, _, _) = diff_and_show(&gouraud, &mine, &GRADE_DIFF, None)?;
    Ok(Renders { mine, against_phong, builtin_against_phong: (builtin_diff, gouraud_shown), against_gouraud })
}

/// Grades the shader and writes grade.json, grade.md and the pictures into `settings.out`.
pub fn grade(settings: &GradeSettings) -> Result<Graded, Error> {
    // Everything that can be checked without a GPU is checked first.
    let (shader, compiled, scene_file, scene, mesh) = checked_inputs(settings)?;
    let ctx = Context::new()?;
    scene.check_image_limit(&scene_file, ctx.max_image_dimension(), &ctx.report.name)?;
    if let Some(available) = crate::io::available_memory() {
        scene.check_memory(&scene_file, available, true)?;
    }
    let builtin = user_pipelines(&ctx, &builtin_shader().compile_both()?)?;
    let user = user_pipelines(&ctx, &compiled)?;
    let judged_vertices = per_vertex(&builtin, &user, &shader, &scene, &mesh)?;
    let PerVertex { explained, position: (position, relative), .. } = &judged_vertices;
    let factors = explained.first().copied().unwrap_or(MistakeSet::NONE);
    let drawn = within(renders(&ctx, &user, &scene, &mesh, factors), || format!("{scene_file}: {}", shader.file))?;
    let budget = Budget::default();
    let report = GradeReport {
        schema: GRADE_SCHEMA.into(),
        shader: shader.file.clone(),
        language: shader.language,
        adapter: ctx.report.clone(),
        vertices: mesh.vertex_count() as u32,
        equals_exercise: judged_vertices.equals_exercise(),
        verdict: judged_vertices.verdict().to_owned(),
        tolerance: GradeTolerance {
            value: judged_vertices.tolerance,
            builtin_error: judged_vertices.builtin_error,
            margin: TOLERANCE_MARGIN,
            floor: TOLERANCE_FLOOR,
            cap: TOLERANCE_CAP,
        },
        probes: judged_vertices.probe_results(),
        explained_by: explained.iter().map(|s| set_names(*s)).collect(),
        diagnosis: diagnosis_text(explained),
        line: mistake_line(&shader, explained, judged_vertices.equals_exercise()),
        position: PositionResult {
            verdict: *position,
            statement: position.describe().to_owned(),
            max_relative_error: finite(*relative),
        },
        notes: judged_vertices.notes(),
        against_phong: AgainstPhong {
            user: judged(Measured::of(&drawn.against_phong.0), &budget),
            builtin: judged(Measured::of(&drawn.builtin_against_phong.0), &budget),
            user_factors_known: !explained.is_empty(),
            user_against_builtin_levels: (drawn.against_gouraud.max_channel.max * 255.0).round(),
        },
    };
    write_grade(&GradeLayout::new(&settings.out), &report, &drawn, &judged_vertices, &builtin, &mesh)?;
    let passed = judged_vertices.equals_exercise() && judged_vertices.placed();
    Ok(Graded { report, passed })
}

/// The grade's files, each written whole, grade.json last.
fn write_grade(
    layout: &GradeLayout,
    report: &GradeReport,
    drawn: &Renders,
    judged: &PerVertex,
    builtin: &UserPipelines,
    mesh: &Mesh,
) -> Result<(), Error> {
    create_dir(layout.dir())?;
    let scale = crate::diff::DEFAULT_HEATMAP_SCALE;
    let (user_diff, phong_shown, mine_shown) = &drawn.against_phong;
    let (builtin_diff, gouraud_shown) = &drawn.builtin_against_phong;
    for (dir, diff, reference, test, names) in [
        (layout.against_phong(), user_diff, phong_shown, mine_shown, ["your shader", "Phong"]),
        (layout.builtin_against_phong(), builtin_diff, phong_shown, gouraud_shown, ["Gouraud", "Phong"]),
        (layout.against_gouraud(), &drawn.against_gouraud, gouraud_shown, mine_shown, ["your shader", "Gouraud"]),
    ] {
        create_dir(dir.dir())?;
        let diff_report = DiffReport::new(diff, names[1], names[0], &GRADE_DIFF, scale);
        write_diff_outputs(&dir, &diff_report, Some(&images(diff, reference, test, scale, names)))?;
    }
    write_frame_png(&layout.render(), &drawn.mine)?;
    let k = judged.worst_probe();
    let probe = &judged.probes[k];
    let errors = per_pixel_vertex_error(builtin, &probe.scene, mesh, &judged.differences[k])?;
    let (width, height) = (probe.scene.image.width, probe.scene.image.height);
    write_png(&layout.vertex_error(), &vertex_error_image(width, height, &errors, judged.tolerance, probe.name))?;
    write_atomic(&layout.summary(), grade_markdown(report).as_bytes())?;
    write_atomic(&layout.report(), to_json(report).as_bytes())?;
    Ok(())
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
