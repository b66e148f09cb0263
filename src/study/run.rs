//! Running a suite: every case rendered both ways, measured and diffed; the diffs, images
//! and writes of one case overlap the rendering of the next.

use std::sync::Mutex;
use std::time::Instant;

use crate::diff::{diff, images, DiffImages, DiffOptions, TermWeights};
use crate::frame::Frame;
use crate::gpu::{Context, PassCost, Renderer};
use crate::report::{
    CaseMetrics, CaseSummary, CaseTimings, DiffReport, Evaluations, SeriesAnswer, Stages, SummaryReport, SweepSummary,
    TimingsReport, SUMMARY_SCHEMA, TIMINGS_SCHEMA,
};
use crate::shading::{LightingParams, ShadingModel};
use crate::study::suite::CaseSpec;
use crate::study::tradeoff::{answer, Budget, Point};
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
    /// Timings.
    pub timings: TimingsReport,
    /// Number of failed cases.
    pub failed: usize,
}

fn millis(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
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
    let results: Mutex<Vec<Option<(CaseSummary, CaseTimings)>>> = Mutex::new(vec![None; cases.len()]);
    let record = |index: usize, summary: CaseSummary, timings: CaseTimings| {
        progress(&summary.id, summary.status == "ok");
        results.lock().unwrap_or_else(|p| p.into_inner())[index] = Some((summary, timings));
    };
    rayon::scope(|scope| {
        for (index, case) in cases.iter().enumerate() {
            let case_started = Instant::now();
            let mut stages = Stages::default();
            let rendered = render_case(ctx, renderer, case, options, &mut stages);
            match rendered {
                Err(err) => {
                    let timings =
                        CaseTimings { id: case.id.clone(), wall_ms: millis(case_started), stages, passes: vec![] };
                    record(index, failed(case, &err), timings);
                }
                Ok(rendered) => {
                    let record = &record;
                    scope.spawn(move |_| {
                        let (summary, mut timings) = finish_case(case, rendered, options, write, stages);
                        timings.wall_ms = millis(case_started);
                        record(index, summary, timings);
                    });
                }
            }
        }
    });
    let (summaries, case_timings): (Vec<CaseSummary>, Vec<CaseTimings>) = results
        .into_inner()
        .unwrap_or_else(|p| p.into_inner())
        .into_iter()
        .map(|r| r.expect("every case recorded"))
        .unzip();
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
    let sweeps = answers(cases, &summaries, &options.budget);
    SuiteOutcome {
        summary: SummaryReport {
            schema: SUMMARY_SCHEMA.to_owned(),
            suite: suite.to_owned(),
            adapter: ctx.report.clone(),
            budget: options.budget,
            cases: summaries,
            sweeps,
        },
        timings: TimingsReport {
            schema: TIMINGS_SCHEMA.to_owned(),
            adapter: ctx.report.clone(),
            wall_ms: millis(started),
            stages,
            cases: case_timings,
        },
        failed,
    }
}

/// A case drawn and measured, waiting for its diff.
struct Rendered {
    gouraud: Frame,
    phong: Frame,
    costs: [PassCost; 2],
    weights: TermWeights,
    vertices: u32,
    triangles: u32,
    degenerate: u32,
    specialization: crate::shading::Specialization,
}

fn render_case(
    ctx: &Context,
    renderer: &Renderer,
    case: &CaseSpec,
    options: &StudyOptions,
    stages: &mut Stages,
) -> Result<Rendered, Error> {
    let start = Instant::now();
    let scene = case.scene.clone()?;
    scene.check_image_limit(&case.id, ctx.max_image_dimension(), &ctx.report.name)?;
    if let Some(available) = crate::io::available_memory() {
        scene.check_memory(&case.id, available, ctx.is_cpu())?;
    }
    let mesh = crate::io::load_mesh(&scene)?;
    stages.load_ms = millis(start);
    let start = Instant::now();
    let prepared = renderer.prepare(&scene, &mesh)?;
    let gouraud_specialization = options.gouraud_specialization.unwrap_or(prepared.specialization);
    let (gouraud, gouraud_readback) =
        renderer.render_timed(&prepared, ShadingModel::Gouraud, gouraud_specialization)?;
    let (phong, phong_readback) = renderer.render_timed(&prepared, ShadingModel::Phong, prepared.specialization)?;
    stages.readback_ms = (gouraud_readback + phong_readback).as_secs_f64() * 1e3;
    stages.render_ms = millis(start) - stages.readback_ms;
    let start = Instant::now();
    let costs = [
        renderer.measure(&prepared, ShadingModel::Gouraud, options.repetitions)?,
        renderer.measure(&prepared, ShadingModel::Phong, options.repetitions)?,
    ];
    stages.measure_ms = millis(start);
    Ok(Rendered {
        gouraud,
        phong,
        costs,
        weights: TermWeights::from_params(&LightingParams::from_scene(&scene)),
        vertices: mesh.vertex_count() as u32,
        triangles: mesh.triangle_count() as u32,
        degenerate: mesh.degenerate_triangle_count() as u32,
        specialization: prepared.specialization,
    })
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

fn failed(case: &CaseSpec, err: &Error) -> CaseSummary {
    CaseSummary { status: "failed".to_owned(), error: Some(err.to_string()), ..base_summary(case) }
}

fn finish_case(
    case: &CaseSpec,
    r: Rendered,
    options: &StudyOptions,
    write: &(dyn Fn(&CaseArtifacts) -> Result<(), Error> + Sync),
    mut stages: Stages,
) -> (CaseSummary, CaseTimings) {
    let timings =
        |stages: Stages, passes: Vec<PassCost>| CaseTimings { id: case.id.clone(), wall_ms: 0.0, stages, passes };
    let start = Instant::now();
    let d = match diff(&r.phong, &r.gouraud, &options.diff, Some(r.weights)) {
        Ok(d) => d,
        Err(e) => return (failed(case, &e.into()), timings(stages, r.costs.to_vec())),
    };
    let report = DiffReport::new(&d, "phong", "gouraud", &options.diff, options.heatmap_scale);
    stages.diff_ms = millis(start);
    let start = Instant::now();
    let pictures = images(&d, &r.phong, &r.gouraud, options.heatmap_scale, ["gouraud", "phong"]);
    stages.images_ms = millis(start);
    let start = Instant::now();
    let artifacts =
        CaseArtifacts { id: &case.id, gouraud: &r.gouraud, phong: &r.phong, report: &report, images: &pictures };
    if let Err(e) = write(&artifacts) {
        return (failed(case, &e), timings(stages, r.costs.to_vec()));
    }
    stages.write_ms = millis(start);

    let covered = r.phong.covered_count() as u64;
    let counted = r.costs[0].lighting_evaluations().zip(r.costs[1].lighting_evaluations());
    let evaluations = match counted {
        Some((gouraud, phong)) => Evaluations { gouraud, phong, source: "pipeline statistics".into() },
        None => Evaluations { gouraud: u64::from(r.vertices), phong: covered, source: "lower bound".into() },
    };
    let s = &report.color.max_channel;
    let highlights = report.highlights.as_ref().map(|h| h.totals.clone()).expect("rendered frames have terms");
    let metrics = CaseMetrics {
        vertices: r.vertices,
        triangles: r.triangles,
        degenerate_triangles: r.degenerate,
        covered_pixels: covered,
        specialization: r.specialization,
        p99: s.p99,
        rmse: s.rmse,
        mean: s.mean,
        max: s.max,
        flip: report.flip.as_ref().map(|f| f.mean),
        highlights,
        specular_share: report.attribution.as_ref().and_then(|a| a.specular_share),
        evaluations,
    };
    (CaseSummary { result: Some(metrics), ..base_summary(case) }, timings(stages, r.costs.to_vec()))
}

/// Each sweep's answer, per series value, from the cases that ran.
fn answers(cases: &[CaseSpec], summaries: &[CaseSummary], budget: &Budget) -> Vec<SweepSummary> {
    let mut sweeps: Vec<SweepSummary> = Vec::new();
    for (case, summary) in cases.iter().zip(summaries) {
        if !sweeps.iter().any(|s| s.name == case.sweep) {
            sweeps.push(SweepSummary {
                name: case.sweep.clone(),
                parameter: summary.parameter.clone(),
                answers: vec![],
            });
        }
    }
    for sweep in &mut sweeps {
        let members: Vec<&CaseSummary> = summaries.iter().filter(|s| s.sweep == sweep.name).collect();
        let mut series: Vec<Option<f64>> = Vec::new();
        for m in &members {
            if !series.contains(&m.series_value) {
                series.push(m.series_value);
            }
        }
        let name = sweep.parameter.as_deref().map_or("configuration", |p| p.rsplit('.').next().unwrap_or(p));
        for value in series {
            let points: Vec<Point> = members
                .iter()
                .filter(|m| m.series_value == value)
                .filter_map(|m| {
                    m.result.as_ref().map(|r| Point {
                        case: m.id.clone(),
                        value: m.value.unwrap_or(0.0),
                        p99: r.p99,
                        missed: r.highlights.missed,
                        gouraud_evaluations: r.evaluations.gouraud,
                        phong_evaluations: r.evaluations.phong,
                    })
                })
                .collect();
            sweep.answers.push(SeriesAnswer { series_value: value, answer: answer(name, &points, budget) });
        }
    }
    sweeps
}
