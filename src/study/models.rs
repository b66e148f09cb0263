//! A suite's own models: users' vertex shaders judged in every case as Gouraud is, against
//! the case's reference under the budget, and answered per sweep as `gouraud_required`
//! is. Run after the cases, so suites without models run exactly as before.

use std::collections::HashMap;
use std::sync::Arc;

use glam::DVec3;

use crate::diff::{diff, Compared, DiffOptions};
use crate::error::Error;
use crate::frame::Frame;
use crate::gpu::{Context, Renderer, UserModule, UserPipelines, UserUniforms};
use crate::mesh::Mesh;
use crate::report::{Budget, CaseSummary, Measured, ModelAgainst, ModelRequired, ModelTiming, SweepSummary};
use crate::scene::Scene;
use crate::shader::{Compiled, ShaderLanguage, ShaderUse};
use crate::shading::{vertex_color, MistakeSet, ShadingModel, VertexInputs};
use crate::study::case::load_case;
use crate::study::suite::CaseSpec;

/// A user's compiled shader built into its pipelines.
pub fn user_pipelines(ctx: &Context, shader: &Compiled) -> Result<UserPipelines, Error> {
    let module = |module: &naga::Module, purpose: ShaderUse| UserModule {
        module: module.clone(),
        entry_point: purpose.entry_point(shader.language),
    };
    let (points, triangles) =
        (module(&shader.points, ShaderUse::Points), module(&shader.triangles, ShaderUse::Triangles));
    let uniforms = match shader.language {
        ShaderLanguage::Glsl => UserUniforms::ThreeJs,
        ShaderLanguage::Wgsl => UserUniforms::Scene,
    };
    UserPipelines::new(ctx, uniforms, points, triangles)
        .map_err(|e| Error::Context { context: shader.file.clone(), source: Box::new(e.into()) })
}

/// The exercise's factors (diffuse, specular, n·l, 0) at each vertex: what a user's render
/// interpolates for the highlight verdicts, its own being unknown.
pub fn exercise_terms(scene: &Scene, mesh: &Mesh, mistakes: MistakeSet) -> Vec<[f32; 4]> {
    let inputs = VertexInputs::of(scene);
    mesh.positions
        .iter()
        .zip(&mesh.normals)
        .map(|(p, n)| {
            let position = DVec3::from_array(p.map(f64::from));
            let (_, [d, s, ndl]) = vertex_color(&inputs, position, DVec3::from_array(n.map(f64::from)), mistakes);
            [d as f32, s as f32, ndl as f32, 0.0]
        })
        .collect()
}

/// Each model against each case of one object that ran: its render against the case's
/// reference (the case's own Phong frame, or its sweep's reference case's on the pixels
/// both cover), added to the case's `against_reference.models`, and its shipped pass
/// measured `repetitions` times (the timings returned).
pub fn judge_models(
    ctx: &Context,
    renderer: &Renderer,
    models: &[(String, UserPipelines)],
    cases: &[CaseSpec],
    summaries: &mut [CaseSummary],
    options: &DiffOptions,
    repetitions: u32,
) -> Result<Vec<ModelTiming>, Error> {
    let mut timings = Vec::new();
    if models.is_empty() {
        return Ok(timings);
    }
    let mut references: HashMap<String, Arc<Frame>> = HashMap::new();
    let mut phong_of = |case: &CaseSpec| -> Result<Arc<Frame>, Error> {
        if let Some(frame) = references.get(&case.id) {
            return Ok(Arc::clone(frame));
        }
        let (scene, mesh) = load_case(ctx, case, true)?;
        let frame = Arc::new(renderer.render(&renderer.prepare(&scene, &mesh)?, ShadingModel::Phong)?);
        references.insert(case.id.clone(), Arc::clone(&frame));
        Ok(frame)
    };
    for summary in summaries.iter_mut().filter(|s| s.ran()) {
        let Some(case) = cases.iter().find(|c| c.id == summary.id) else { continue };
        let (scene, mesh) = load_case(ctx, case, true)?;
        if scene.object_count() > 1 {
            continue;
        }
        let reference_case = cases.iter().find(|c| c.id == case.reference).unwrap_or(case);
        let reference = phong_of(reference_case)?;
        let compared = if reference_case.id == case.id { Compared::Either } else { Compared::Both };
        let diff_options = DiffOptions { compared, ..*options };
        let terms = exercise_terms(&scene, &mesh, MistakeSet::NONE);
        let mut judged = Vec::with_capacity(models.len());
        for (name, pipelines) in models {
            let frame = pipelines.render(&scene, &mesh, &terms).map_err(|e| Error::Context {
                context: format!("{}: model {name}", case.id),
                source: Box::new(e.into()),
            })?;
            let measured = Measured::of(&diff(&reference, &frame, &diff_options, None)?);
            let cost = pipelines.measure(&scene, &mesh, repetitions)?;
            let evaluations = cost.vertex_invocations.unwrap_or(mesh.vertex_count() as u64);
            judged.push(ModelAgainst { name: name.clone(), measured, evaluations });
            timings.push(ModelTiming { case: case.id.clone(), model: name.clone(), gpu_time_ms: cost.gpu_time_ms });
        }
        if let Some(metrics) = summary.result_mut() {
            metrics.against_reference.models = judged;
        }
    }
    Ok(timings)
}

/// Each sweep's answers get, per model, the smallest value at which it meets `budget`.
pub fn model_answers(sweeps: &mut [SweepSummary], summaries: &[CaseSummary], budget: &Budget) {
    for sweep in sweeps {
        let members: Vec<&CaseSummary> = summaries.iter().filter(|c| c.sweep == sweep.name).collect();
        let names: Vec<String> = members
            .iter()
            .filter_map(|c| c.result())
            .flat_map(|m| m.against_reference.models.iter().map(|a| a.name.clone()))
            .collect::<std::collections::BTreeSet<_>>()
            .into_iter()
            .collect();
        for series in &mut sweep.answers {
            series.answer.models_required = names
                .iter()
                .map(|name| {
                    let meeting: Vec<&CaseSummary> = members
                        .iter()
                        .copied()
                        .filter(|c| c.series_value == series.series_value)
                        .filter(|c| {
                            c.result()
                                .and_then(|m| m.against_reference.models.iter().find(|a| &a.name == name))
                                .is_some_and(|a| crate::study::failures(&a.measured, budget).is_empty())
                        })
                        .collect();
                    ModelRequired {
                        name: name.clone(),
                        required: meeting.iter().filter_map(|c| c.value).min_by(f64::total_cmp),
                        meets_budget: meeting.iter().map(|c| c.id.clone()).collect(),
                    }
                })
                .collect();
        }
    }
}
