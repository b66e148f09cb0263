//! Running a suite: every case rendered both ways, measured and diffed, against Phong on
//! its own mesh and against its sweep's reference; the diffs of one case overlap the
//! rendering of the next.

use std::collections::{HashMap, HashSet};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use crate::gpu::{Context, Renderer};
use crate::report::{CaseTimings, Stages, SummaryReport, TimingsReport, SUMMARY_SCHEMA, TIMINGS_SCHEMA};
use crate::shading::ShadingModel;
use crate::study::case::{
    draw_case, draw_reference, failed, finish_case, millis, Finished, ReferenceFrame, Rendered, Thumbnails,
};
use crate::study::finalists::measure_finalists;
use crate::study::observer::Observer;
use crate::study::options::StudyOptions;
use crate::study::suite::CaseSpec;
use crate::study::summarize::answers;

/// A suite's results.
pub struct SuiteOutcome {
    /// Metrics and answers (deterministic); the statements are the presentation's to write.
    pub summary: SummaryReport,
    /// Timings, and the answers ranked by them.
    pub timings: TimingsReport,
    /// Per case of `summary.cases`, both models' error against its reference at thumbnail
    /// size (none for a failed case): the filmstrips' data.
    pub thumbnails: Vec<Option<Thumbnails>>,
    /// Number of failed cases.
    pub failed: usize,
}

/// A case drawn and measured, waiting for its diffs.
struct Waiting {
    index: usize,
    rendered: Rendered,
    reference: Option<ReferenceFrame>,
    stages: Stages,
    started: Instant,
}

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

/// Runs the cases and answers each sweep. The observer keeps each case's files and hears
/// each case end; a failing case is recorded as failed and the others still run. With
/// `options.shard`, only that shard's cases run (in the outcome, in suite order), and no
/// sweep is answered or finalist measured: that waits for the merge.
pub fn run_suite(
    ctx: &Context,
    renderer: &Renderer,
    suite: &str,
    cases: &[CaseSpec],
    options: &StudyOptions,
    observer: &dyn Observer,
) -> SuiteOutcome {
    let started = Instant::now();
    let owned: Vec<bool> =
        cases.iter().map(|c| options.shard.is_none_or(|s| s.owns(&crate::shard::case_key(&c.id)))).collect();
    let finished = run_cases(ctx, renderer, cases, &owned, options, observer);
    let mut summaries = Vec::with_capacity(finished.len());
    let mut case_timings = Vec::with_capacity(finished.len());
    let mut thumbnails = Vec::with_capacity(finished.len());
    for (summary, timings, thumbs) in finished {
        summaries.push(summary);
        case_timings.push(timings);
        thumbnails.push(thumbs);
    }
    let failed = summaries.iter().filter(|s| !s.ran()).count();
    let stages = Stages::total(&case_timings);
    // A shard holds part of each sweep: the merge answers them.
    let (finalists, (sweeps, timed)) = if options.shard.is_some() {
        (Vec::new(), (Vec::new(), Vec::new()))
    } else {
        let finalists = measure_finalists(ctx, renderer, cases, &summaries, &case_timings, options, observer);
        let answered = answers(cases, &summaries, &case_timings, &finalists, &options.budget);
        (finalists, answered)
    };
    let summary = SummaryReport {
        schema: SUMMARY_SCHEMA.to_owned(),
        suite: suite.to_owned(),
        adapter: ctx.report.clone(),
        budget: options.budget,
        cases: summaries,
        sweeps,
        refinements: Vec::new(),
        plans: Vec::new(),
        libraries: Vec::new(),
    };
    let timings = TimingsReport {
        schema: TIMINGS_SCHEMA.to_owned(),
        adapter: ctx.report.clone(),
        wall_ms: millis(started),
        stages,
        cases: case_timings,
        finalists,
        answers: timed,
        refinements: Vec::new(),
        plans: Vec::new(),
        models: Vec::new(),
        merged: None,
    };
    SuiteOutcome { summary, timings, thumbnails, failed }
}

/// Draws and measures every `owned` case in render order; each case's diffs run while the
/// next one is drawn. A case not owned is only drawn, where an owned case needs its Phong
/// frame as reference. Returns the owned cases finished, in suite order.
fn run_cases(
    ctx: &Context,
    renderer: &Renderer,
    cases: &[CaseSpec],
    owned: &[bool],
    options: &StudyOptions,
    observer: &dyn Observer,
) -> Vec<Finished> {
    let results: Mutex<Vec<Option<Finished>>> = Mutex::new(vec![None; cases.len()]);
    let record = |index: usize, finished: Finished| {
        observer.case_done(&finished.0.id, finished.0.error());
        results.lock().unwrap_or_else(|p| p.into_inner())[index] = Some(finished);
    };
    let finish = |p: Waiting| {
        let (summary, mut timings, thumbnails) =
            finish_case(&cases[p.index], p.rendered, p.reference, options, observer, p.stages);
        timings.wall_ms = millis(p.started);
        record(p.index, (summary, timings, thumbnails));
    };
    let referenced: HashSet<&str> = cases
        .iter()
        .zip(owned)
        .filter(|(c, &own)| own && c.reference != c.id)
        .map(|(c, _)| c.reference.as_str())
        .collect();
    // The current sweep's reference frames, by case id; a failed reference is absent.
    let mut references: HashMap<String, ReferenceFrame> = HashMap::new();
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
        if !owned[index] {
            if referenced.contains(case.id.as_str()) {
                // Another shard's case: only its Phong frame is needed here.
                if let Ok(reference) = draw_reference(ctx, renderer, case) {
                    references.insert(case.id.clone(), reference);
                }
            }
            continue;
        }
        let started = Instant::now();
        let mut stages = Stages::default();
        let reference = if case.reference == case.id { None } else { references.get(&case.reference).cloned() };
        let previous = pending.take();
        let drawn = rayon::scope(|scope| {
            if let Some(previous) = previous {
                scope.spawn(|_| finish(previous));
            }
            let is_referenced = referenced.contains(case.id.as_str());
            draw_and_measure(ctx, renderer, case, reference.is_some(), is_referenced, options, &mut stages)
        });
        match drawn {
            Err(err) => {
                let timings = CaseTimings { id: case.id.clone(), wall_ms: millis(started), stages, passes: vec![] };
                record(index, (failed(case, err), timings, None));
            }
            Ok(rendered) => {
                if let Some(phong) = rendered.phong().filter(|_| referenced.contains(case.id.as_str())) {
                    let objects = rendered.objects.as_ref().map(|(_, ids)| Arc::clone(ids));
                    references.insert(case.id.clone(), ReferenceFrame { frame: Arc::clone(phong), objects });
                }
                pending = Some(Waiting { index, rendered, reference, stages, started });
            }
        }
    }
    if let Some(last) = pending {
        finish(last);
    }
    let results = results.into_inner().unwrap_or_else(|p| p.into_inner());
    results.into_iter().zip(owned).filter(|(_, &own)| own).map(|(r, _)| r.expect("every case recorded")).collect()
}

/// Draws a case both ways and measures both shipped pipelines. `has_reference` says
/// whether a case judged against another's Phong frame has that frame; `is_referenced`,
/// whether other cases will be judged against this one's.
fn draw_and_measure(
    ctx: &Context,
    renderer: &Renderer,
    case: &CaseSpec,
    has_reference: bool,
    is_referenced: bool,
    options: &StudyOptions,
    stages: &mut Stages,
) -> Result<Rendered, String> {
    if case.reference != case.id && !has_reference {
        return Err(format!("its reference case {} did not render", case.reference));
    }
    let (mut rendered, prepared) =
        draw_case(ctx, renderer, case, options, is_referenced, stages).map_err(|e| e.to_string())?;
    let start = Instant::now();
    rendered.costs = ShadingModel::ALL
        .iter()
        .map(|&model| renderer.measure(&prepared, model, options.repetitions))
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    stages.measure_ms = millis(start);
    Ok(rendered)
}
