//! Running a suite: every case rendered both ways, measured and diffed, against Phong on
//! its own mesh and against its sweep's reference; the diffs, images and writes of one case
//! overlap the rendering of the next.

use std::collections::{HashMap, HashSet};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use image::RgbImage;

use crate::diff::{diff, heatmap_thumbnail, images, Compared, DiffImages, DiffOptions, TermWeights};
use crate::frame::Frame;
use crate::gpu::{Context, PassCost, PreparedScene, Renderer};
use crate::report::ReferencePer;
use crate::report::{
    AgainstReference, Budget, CaseMetrics, CaseSummary, CaseTimings, Choice, DiffReport, Evaluations, Measured,
    SeriesAnswer, Stages, SummaryReport, SweepSummary, TimedAnswer, TimingsReport, SUMMARY_SCHEMA, TIMINGS_SCHEMA,
};
use crate::shading::{LightingParams, ShadingModel};
use crate::study::filmstrip::{filmstrips, Filmstrip};
use crate::study::suite::CaseSpec;
use crate::study::tradeoff::{answer, timed_answer, Candidate};
use crate::Error;

/// Settings of a study run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyOptions {
    /// Diff settings.
    pub diff: DiffOptions,
    /// Top of the heatmap scale.
    pub heatmap_scale: f64,
    /// Measured repetitions per pass (after two warm-up passes).
    pub repetitions: u32,
    /// The error budget of the answers.
    pub budget: Budget,
    /// Forces the Gouraud pipeline's specialization instead of the scene's: a mutation
    /// hook, so tests can show that a changed shader fails the regression check.
    pub gouraud_specialization: Option<crate::shading::Specialization>,
}

impl Default for StudyOptions {
    fn default() -> Self {
        StudyOptions {
            diff: DiffOptions::default(),
            heatmap_scale: 0.25,
            repetitions: 10,
            budget: Budget::default(),
            gouraud_specialization: None,
        }
    }
}

/// What a finished case hands to the writer.
pub struct CaseArtifacts<'a> {
    /// Case id: the folder to write into, relative to the output folder.
    pub id: &'a str,
    /// The Gouraud frame.
    pub gouraud: &'a Frame,
    /// The Phong frame.
    pub phong: &'a Frame,
    /// The diff report.
    pub report: &'a DiffReport,
    /// The diff's pictures.
    pub images: &'a DiffImages,
}

/// A suite's results.
pub struct SuiteOutcome {
    /// Metrics and answers (deterministic).
    pub summary: SummaryReport,
    /// Timings, and the answers ranked by them.
    pub timings: TimingsReport,
    /// Each sweep's heatmaps against its reference across the swept values.
    pub filmstrips: Vec<Filmstrip>,
    /// Number of failed cases.
    pub failed: usize,
}

fn millis(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

/// A case drawn and measured, waiting for its diffs.
struct Waiting {
    index: usize,
    rendered: Rendered,
    reference: Option<Arc<Frame>>,
    stages: Stages,
    started: Instant,
}

/// A finished case: its summary, timings and the filmstrip's thumbnails.
type Finished = (CaseSummary, CaseTimings, Option<Thumbnails>);

/// Heatmap thumbnails of both models against the case's reference.
#[derive(Clone)]
pub(crate) struct Thumbnails {
    pub gouraud: RgbImage,
    pub phong: RgbImage,
}

/// The filmstrip's colour scale: twice the budget's highlight limit, so the scale's
/// middle is the limit and brighter pixels break it.
pub(crate) fn filmstrip_scale(budget: &Budget) -> f32 {
    (2.0 * budget.highlight_max) as f32
}

/// Tallest filmstrip thumbnail.
const THUMBNAIL_SIDE: u32 = 128;

/// The order cases are rendered in: sweep by sweep, each sweep's references first, so
/// their Phong frames are at hand for the other cases and can go once the sweep is done.
fn render_order(cases: &[CaseSpec]) -> Vec<usize> {
    let mut order: Vec<usize> = Vec::with_capacity(cases.len());
    let mut sweeps: Vec<&str> = Vec::new();
    for case in cases {
        if !sweeps.contains(&case.sweep.as_str()) {
            sweeps.push(&case.sweep);
        }
    }
    for sweep in sweeps {
        let members = || (0..cases.len()).filter(|&i| cases[i].sweep == sweep);
        order.extend(members().filter(|&i| cases[i].reference == cases[i].id));
        order.extend(members().filter(|&i| cases[i].reference != cases[i].id));
    }
    order
}

/// Runs the cases. `write` stores a finished case's files; `progress` hears each case id
/// as it finishes, with whether it succeeded. A failing case is recorded as failed and the
/// others still run.
pub fn run_suite(
    ctx: &Context,
    renderer: &Renderer,
    suite: &str,
    cases: &[CaseSpec],
    options: &StudyOptions,
    write: &(dyn Fn(&CaseArtifacts) -> Result<(), Error> + Sync),
    progress: &(dyn Fn(&str, bool) + Sync),
) -> SuiteOutcome {
    let started = Instant::now();
    let results: Mutex<Vec<Option<Finished>>> = Mutex::new(vec![None; cases.len()]);
    let record = |index: usize, finished: Finished| {
        progress(&finished.0.id, finished.0.status == "ok");
        results.lock().unwrap_or_else(|p| p.into_inner())[index] = Some(finished);
    };
    let finish = |p: Waiting| {
        let (summary, mut timings, thumbnails) =
            finish_case(&cases[p.index], p.rendered, p.reference, options, write, p.stages);
        timings.wall_ms = millis(p.started);
        record(p.index, (summary, timings, thumbnails));
    };
    let referenced: HashSet<&str> =
        cases.iter().filter(|c| c.reference != c.id).map(|c| c.reference.as_str()).collect();
    // The current sweep's reference frames, by case id; a failed reference is absent.
    let mut references: HashMap<String, Arc<Frame>> = HashMap::new();
    let mut sweep = "";
    // A case's diffs run while the next case is drawn, never while a case is measured: on
    // a CPU adapter they would share its cores and inflate the measured GPU times.
    let mut pending: Option<Waiting> = None;
    for index in render_order(cases) {
        let case = &cases[index];
        if case.sweep != sweep {
            references.clear();
            sweep = &case.sweep;
        }
        let case_started = Instant::now();
        let mut stages = Stages::default();
        let own_reference = case.reference == case.id;
        let reference = if own_reference { None } else { references.get(&case.reference).cloned() };
        let previous = pending.take();
        let drawn = rayon::scope(|scope| {
            if let Some(previous) = previous {
                scope.spawn(|_| finish(previous));
            }
            if !own_reference && reference.is_none() {
                Err(format!("its reference case {} did not render", case.reference))
            } else {
                draw_case(ctx, renderer, case, options, &mut stages).map_err(|e| e.to_string())
            }
        });
        let measured = drawn.and_then(|(mut rendered, prepared)| {
            let start = Instant::now();
            rendered.costs = ShadingModel::ALL
                .iter()
                .map(|&model| renderer.measure(&prepared, model, options.repetitions))
                .collect::<Result<_, _>>()
                .map_err(|e| e.to_string())?;
            stages.measure_ms = millis(start);
            Ok(rendered)
        });
        match measured {
            Err(err) => {
                let timings =
                    CaseTimings { id: case.id.clone(), wall_ms: millis(case_started), stages, passes: vec![] };
                record(index, (failed(case, err), timings, None));
            }
            Ok(rendered) => {
                if referenced.contains(case.id.as_str()) {
                    references.insert(case.id.clone(), Arc::clone(&rendered.phong));
                }
                pending = Some(Waiting { index, rendered, reference, stages, started: case_started });
            }
        }
    }
    if let Some(last) = pending {
        finish(last);
    }
    let finished: Vec<Finished> = results
        .into_inner()
        .unwrap_or_else(|p| p.into_inner())
        .into_iter()
        .map(|r| r.expect("every case recorded"))
        .collect();
    let mut summaries = Vec::with_capacity(finished.len());
    let mut case_timings = Vec::with_capacity(finished.len());
    let mut thumbnails = Vec::with_capacity(finished.len());
    for (summary, timings, thumbs) in finished {
        summaries.push(summary);
        case_timings.push(timings);
        thumbnails.push(thumbs);
    }
    let failed = summaries.iter().filter(|s| s.status != "ok").count();
    let mut stages = Stages::default();
    for t in &case_timings {
        stages.load_ms += t.stages.load_ms;
        stages.render_ms += t.stages.render_ms;
        stages.readback_ms += t.stages.readback_ms;
        stages.measure_ms += t.stages.measure_ms;
        stages.diff_ms += t.stages.diff_ms;
        stages.images_ms += t.stages.images_ms;
        stages.write_ms += t.stages.write_ms;
    }
    let (sweeps, timed) = answers(cases, &summaries, &case_timings, &options.budget);
    let summary = SummaryReport {
        schema: SUMMARY_SCHEMA.to_owned(),
        suite: suite.to_owned(),
        adapter: ctx.report.clone(),
        budget: options.budget,
        cases: summaries,
        sweeps,
        refinements: Vec::new(),
    };
    let strips = filmstrips(&summary, &timed, &thumbnails, filmstrip_scale(&options.budget));
    SuiteOutcome {
        timings: TimingsReport {
            schema: TIMINGS_SCHEMA.to_owned(),
            adapter: ctx.report.clone(),
            wall_ms: millis(started),
            stages,
            cases: case_timings,
            answers: timed,
            refinements: Vec::new(),
        },
        summary,
        filmstrips: strips,
        failed,
    }
}

/// A case drawn (and, once `costs` is filled, measured), waiting for its diffs.
struct Rendered {
    gouraud: Frame,
    phong: Arc<Frame>,
    /// Gouraud's and Phong's pass costs; empty until measured.
    costs: Vec<PassCost>,
    weights: TermWeights,
    vertices: u32,
    triangles: u32,
    degenerate: u32,
    edge_angle_deg: f64,
    specialization: crate::shading::Specialization,
}

/// Loads a case's mesh and draws it both ways; the prepared scene is for measuring.
fn draw_case(
    ctx: &Context,
    renderer: &Renderer,
    case: &CaseSpec,
    options: &StudyOptions,
    stages: &mut Stages,
) -> Result<(Rendered, PreparedScene), Error> {
    let start = Instant::now();
    let scene = case.scene.clone()?;
    scene.check_image_limit(&case.id, ctx.max_image_dimension(), &ctx.report.name)?;
    if let Some(available) = crate::io::available_memory() {
        scene.check_memory(&case.id, available, ctx.is_cpu())?;
    }
    let mesh = crate::io::load_mesh(&scene)?;
    let degenerate = mesh.degenerate_triangle_count();
    if degenerate == mesh.triangle_count() {
        return Err(crate::mesh::MeshError::new(
            &case.id,
            String::new(),
            format!(
                "draws nothing: all {degenerate} of its triangles are degenerate (zero area); give a mesh with area"
            ),
        )
        .into());
    }
    stages.load_ms = millis(start);
    let start = Instant::now();
    let prepared = renderer.prepare(&scene, &mesh)?;
    let gouraud_specialization = options.gouraud_specialization.unwrap_or(prepared.specialization);
    let (gouraud, gouraud_readback) =
        renderer.render_timed(&prepared, ShadingModel::Gouraud, gouraud_specialization)?;
    let (phong, phong_readback) = renderer.render_timed(&prepared, ShadingModel::Phong, prepared.specialization)?;
    if phong.covered_count() == 0 {
        return Err(crate::scene::SceneError {
            file: case.id.clone(),
            field: "camera".into(),
            message: "draws nothing: the object covers no pixel; aim the camera at it or move it into view".into(),
        }
        .into());
    }
    stages.readback_ms = (gouraud_readback + phong_readback).as_secs_f64() * 1e3;
    stages.render_ms = millis(start) - stages.readback_ms;
    let rendered = Rendered {
        gouraud,
        phong: Arc::new(phong),
        costs: Vec::new(),
        weights: TermWeights::from_params(&LightingParams::from_scene(&scene)),
        vertices: mesh.vertex_count() as u32,
        triangles: mesh.triangle_count() as u32,
        degenerate: mesh.degenerate_triangle_count() as u32,
        edge_angle_deg: mesh.mean_edge_angle_deg(),
        specialization: prepared.specialization,
    };
    Ok((rendered, prepared))
}

fn base_summary(case: &CaseSpec) -> CaseSummary {
    CaseSummary {
        id: case.id.clone(),
        sweep: case.sweep.clone(),
        parameter: case.parameter.as_ref().map(|p| p.0.clone()),
        value: case.parameter.as_ref().map(|p| p.1),
        series_parameter: case.series.as_ref().map(|s| s.0.clone()),
        series_value: case.series.as_ref().map(|s| s.1),
        status: "ok".to_owned(),
        error: None,
        result: None,
    }
}

fn failed(case: &CaseSpec, error: String) -> CaseSummary {
    CaseSummary { status: "failed".to_owned(), error: Some(error), ..base_summary(case) }
}

/// Diffs a case against Phong on its own mesh (the shading-only error, written with its
/// pictures) and, where the sweep has one reference, both models against it on the pixels
/// both cover.
fn finish_case(
    case: &CaseSpec,
    r: Rendered,
    reference: Option<Arc<Frame>>,
    options: &StudyOptions,
    write: &(dyn Fn(&CaseArtifacts) -> Result<(), Error> + Sync),
    mut stages: Stages,
) -> Finished {
    let timings =
        |stages: Stages, passes: Vec<PassCost>| CaseTimings { id: case.id.clone(), wall_ms: 0.0, stages, passes };
    let start = Instant::now();
    let d = match diff(&r.phong, &r.gouraud, &options.diff, Some(r.weights)) {
        Ok(d) => d,
        Err(e) => return (failed(case, e.to_string()), timings(stages, r.costs.to_vec()), None),
    };
    let report = DiffReport::new(&d, "phong", "gouraud", &options.diff, options.heatmap_scale);
    let scale = filmstrip_scale(&options.budget);
    let against = match &reference {
        None => Ok((
            AgainstReference { reference: case.id.clone(), gouraud: Measured::of(&d), phong: Measured::exact() },
            Thumbnails {
                gouraud: heatmap_thumbnail(&d.error, scale, THUMBNAIL_SIDE),
                phong: heatmap_thumbnail(&zero_map(&d.error), scale, THUMBNAIL_SIDE),
            },
        )),
        Some(reference) => {
            let options = DiffOptions { flip: false, compared: Compared::Both, ..options.diff };
            diff(reference, &r.gouraud, &options, None).and_then(|g| {
                let p = diff(reference, &r.phong, &options, None)?;
                Ok((
                    AgainstReference {
                        reference: case.reference.clone(),
                        gouraud: Measured::of(&g),
                        phong: Measured::of(&p),
                    },
                    Thumbnails {
                        gouraud: heatmap_thumbnail(&g.error, scale, THUMBNAIL_SIDE),
                        phong: heatmap_thumbnail(&p.error, scale, THUMBNAIL_SIDE),
                    },
                ))
            })
        }
    };
    let (against_reference, thumbnails) = match against {
        Ok(a) => a,
        Err(e) => {
            let message = format!("against its reference {}: {e}", case.reference);
            return (failed(case, message), timings(stages, r.costs.to_vec()), None);
        }
    };
    stages.diff_ms = millis(start);
    let start = Instant::now();
    let pictures = images(&d, &r.phong, &r.gouraud, options.heatmap_scale, ["gouraud", "phong"]);
    stages.images_ms = millis(start);
    let start = Instant::now();
    let artifacts =
        CaseArtifacts { id: &case.id, gouraud: &r.gouraud, phong: &r.phong, report: &report, images: &pictures };
    if let Err(e) = write(&artifacts) {
        return (failed(case, e.to_string()), timings(stages, r.costs.to_vec()), None);
    }
    stages.write_ms = millis(start);

    let covered = r.phong.covered_count() as u64;
    let counted = r.costs[0].lighting_evaluations().zip(r.costs[1].lighting_evaluations());
    let evaluations = match counted {
        Some((gouraud, phong)) => Evaluations { gouraud, phong, source: "pipeline statistics".into() },
        None => Evaluations { gouraud: u64::from(r.vertices), phong: covered, source: "lower bound".into() },
    };
    let s = &report.color.max_channel;
    let highlights = report.highlights.as_ref().expect("rendered frames have terms");
    let metrics = CaseMetrics {
        vertices: r.vertices,
        triangles: r.triangles,
        degenerate_triangles: r.degenerate,
        edge_angle_deg: r.edge_angle_deg,
        covered_pixels: covered,
        specialization: r.specialization,
        p99: s.p99,
        rmse: s.rmse,
        mean: s.mean,
        max: s.max,
        highlight_max: highlights.max_error,
        flip: report.flip.as_ref().map(|f| f.mean),
        highlights: highlights.totals.clone(),
        specular_share: report.attribution.as_ref().and_then(|a| a.specular_share),
        evaluations,
        against_reference,
    };
    (CaseSummary { result: Some(metrics), ..base_summary(case) }, timings(stages, r.costs.to_vec()), Some(thumbnails))
}

/// An error map of the same size and mask with no error: a reference against itself.
fn zero_map(map: &crate::diff::ErrorMap) -> crate::diff::ErrorMap {
    crate::diff::ErrorMap {
        max_channel: vec![0.0; map.max_channel.len()],
        euclidean: vec![0.0; map.euclidean.len()],
        ..map.clone()
    }
}

/// Each sweep's answers, per series value, from the cases that ran: ranked by evaluations
/// for the summary and by GPU time for the timings.
fn answers(
    cases: &[CaseSpec],
    summaries: &[CaseSummary],
    timings: &[CaseTimings],
    budget: &Budget,
) -> (Vec<SweepSummary>, Vec<TimedAnswer>) {
    let mut sweeps: Vec<SweepSummary> = Vec::new();
    let mut timed = Vec::new();
    for (case, summary) in cases.iter().zip(summaries) {
        if !sweeps.iter().any(|s| s.name == case.sweep) {
            let per = case.reference_per;
            let reference_value = match per {
                ReferencePer::Sweep => cases
                    .iter()
                    .find(|c| c.sweep == case.sweep && c.id == c.reference)
                    .and_then(|c| c.parameter.as_ref().map(|p| p.1)),
                ReferencePer::Value => None,
            };
            sweeps.push(SweepSummary {
                name: case.sweep.clone(),
                parameter: summary.parameter.clone(),
                reference_per: per,
                reference_value,
                answers: vec![],
            });
        }
    }
    for sweep in &mut sweeps {
        let per = sweep.reference_per;
        let members: Vec<(usize, &CaseSummary)> =
            summaries.iter().enumerate().filter(|(_, s)| s.sweep == sweep.name).collect();
        let mut series: Vec<Option<f64>> = Vec::new();
        for (_, m) in &members {
            if !series.contains(&m.series_value) {
                series.push(m.series_value);
            }
        }
        let name = sweep.parameter.as_deref().map_or("configuration", crate::study::parameter_name);
        for value in series {
            let mut candidates: Vec<Candidate> = Vec::new();
            for &(k, m) in members.iter().filter(|(_, m)| m.series_value == value) {
                let Some(r) = &m.result else { continue };
                let gpu =
                    |model: usize| timings[k].passes.get(model).and_then(|p| p.gpu_time_ms.as_ref()).map(|t| t.median);
                let against = &r.against_reference;
                for (model, evaluations, measured, time) in [
                    (ShadingModel::Gouraud, r.evaluations.gouraud, &against.gouraud, gpu(0)),
                    (ShadingModel::Phong, r.evaluations.phong, &against.phong, gpu(1)),
                ] {
                    candidates.push(Candidate {
                        choice: Choice { case: m.id.clone(), value: m.value, model, evaluations },
                        reference: against.reference.clone(),
                        measured: measured.clone(),
                        gpu_time_ms: time,
                    });
                }
            }
            sweep.answers.push(SeriesAnswer { series_value: value, answer: answer(name, per, &candidates, budget) });
            timed.push(timed_answer(&sweep.name, value, name, per, &candidates, budget));
        }
    }
    (sweeps, timed)
}
