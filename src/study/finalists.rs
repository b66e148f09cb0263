//! Measuring again, together, the configurations that could each answer a question: the
//! first measurement times every case at its own moment, so drift of the machine between
//! cases can rank them; a round of interleaved repetitions exposes the finalists to the
//! same drift.

use crate::gpu::{Context, PreparedScene, Renderer};
use crate::report::{CaseSummary, CaseTimings, FinalistPass, FinalistRound};
use crate::study::answer::{finalists, meets, questions, Candidate};
use crate::study::case::load_case;
use crate::study::observer::Observer;
use crate::study::options::StudyOptions;
use crate::study::suite::CaseSpec;
use crate::study::summarize::{candidates, series_values, sweeps_of};

/// For every question where more than one configuration meets the budget, its finalists
/// measured in one round of `options.finalist_repetitions` interleaved repetitions each. A round that cannot be
/// measured records why; its question is then decided by the first measurement.
pub fn measure_finalists(
    ctx: &Context,
    renderer: &Renderer,
    cases: &[CaseSpec],
    summaries: &[CaseSummary],
    timings: &[CaseTimings],
    options: &StudyOptions,
    observer: &dyn Observer,
) -> Vec<FinalistRound> {
    let (budget, rounds) = (&options.budget, options.finalist_repetitions);
    let mut out = Vec::new();
    for sweep in sweeps_of(cases) {
        for series_value in series_values(summaries, &sweep.name) {
            let all = candidates(summaries, timings, &[], &sweep.name, series_value);
            for q in questions(sweep.reference_per, &all) {
                let chosen = finalists(&q, budget);
                if chosen.len() < 2 {
                    continue;
                }
                debug_assert!(chosen.iter().all(|c| meets(c, budget)));
                let mut round = FinalistRound {
                    sweep: sweep.name.clone(),
                    series_value,
                    value: q.value.filter(|_| sweep.reference_per == crate::report::ReferencePer::Value),
                    rounds,
                    passes: chosen
                        .iter()
                        .map(|c| FinalistPass { case: c.choice.case.clone(), model: c.choice.model, gpu_time_ms: None })
                        .collect(),
                    order: vec![],
                    error: None,
                };
                observer.finalists(&round);
                if let Err(e) = measure_round(ctx, renderer, cases, &chosen, &mut round) {
                    round.error = Some(e);
                }
                out.push(round);
            }
        }
    }
    out
}

/// Loads the finalists' cases (each once), then measures their passes interleaved.
fn measure_round(
    ctx: &Context,
    renderer: &Renderer,
    cases: &[CaseSpec],
    chosen: &[&Candidate],
    round: &mut FinalistRound,
) -> Result<(), String> {
    let mut prepared: Vec<(String, PreparedScene)> = Vec::new();
    for c in chosen {
        if prepared.iter().any(|(id, _)| *id == c.choice.case) {
            continue;
        }
        let case = cases
            .iter()
            .find(|k| k.id == c.choice.case)
            .ok_or_else(|| format!("case {} is not in the suite", c.choice.case))?;
        let (scene, mesh) = load_case(ctx, case, false).map_err(|e| e.to_string())?;
        prepared.push((case.id.clone(), renderer.prepare(&scene, &mesh).map_err(|e| e.to_string())?));
    }
    let passes: Vec<(&PreparedScene, crate::shading::ShadingModel)> = chosen
        .iter()
        .map(|c| {
            let scene = &prepared.iter().find(|(id, _)| *id == c.choice.case).expect("loaded above").1;
            (scene, c.choice.model)
        })
        .collect();
    let measured = renderer.measure_interleaved(&passes, round.rounds).map_err(|e| e.to_string())?;
    for (pass, cost) in round.passes.iter_mut().zip(measured.costs) {
        pass.gpu_time_ms = cost.gpu_time_ms;
    }
    round.order = measured.order.into_iter().map(|k| k as u32).collect();
    Ok(())
}
