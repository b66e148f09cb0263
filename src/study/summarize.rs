//! From the cases that ran to each sweep's answers: pure functions of the case reports, so
//! anything holding a suite's summary and timings can answer again.

use crate::report::{
    Budget, CaseSummary, CaseTimings, Choice, FinalistRound, ReferencePer, SeriesAnswer, SweepSummary, TimedAnswer,
};
use crate::shading::ShadingModel;
use crate::study::answer::{answer, timed_answer, Candidate};
use crate::study::suite::CaseSpec;

/// Every configuration of one sweep's series (`series_value`; `None` without series) as
/// the answer judges it: both models of every case that ran, with their GPU times from
/// `finalists` where a round measured them and from `timings` otherwise (matched by case
/// id and model).
pub fn candidates(
    cases: &[CaseSummary],
    timings: &[CaseTimings],
    finalists: &[FinalistRound],
    sweep: &str,
    series_value: Option<f64>,
) -> Vec<Candidate> {
    let mut out = Vec::new();
    for m in cases.iter().filter(|m| m.sweep == sweep && m.series_value == series_value) {
        let Some(r) = m.result() else { continue };
        let passes = timings.iter().find(|t| t.id == m.id).map_or(&[][..], |t| &t.passes[..]);
        let against = &r.against_reference;
        for (k, (model, evaluations, measured)) in [
            (ShadingModel::Gouraud, r.evaluations.gouraud, &against.gouraud),
            (ShadingModel::Phong, r.evaluations.phong, &against.phong),
        ]
        .into_iter()
        .enumerate()
        {
            let remeasured = finalists
                .iter()
                .filter(|f| f.error.is_none())
                .flat_map(|f| &f.passes)
                .find(|p| p.case == m.id && p.model == model)
                .and_then(|p| p.gpu_time_ms.clone());
            out.push(Candidate {
                choice: Choice { case: m.id.clone(), value: m.value, model, evaluations },
                reference: against.reference.clone(),
                measured: measured.clone(),
                vertices: r.vertices,
                remeasured: remeasured.is_some(),
                gpu_time: remeasured.or_else(|| passes.get(k).and_then(|p| p.gpu_time_ms.clone())),
            });
        }
    }
    out
}

/// The sweeps of `cases`, in suite order, without answers yet.
pub(crate) fn sweeps_of(cases: &[CaseSpec]) -> Vec<SweepSummary> {
    let mut sweeps: Vec<SweepSummary> = Vec::new();
    for case in cases {
        if sweeps.iter().any(|s| s.name == case.sweep) {
            continue;
        }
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
            parameter: case.parameter.as_ref().map(|p| p.0.clone()),
            reference_per: per,
            reference_value,
            answers: vec![],
        });
    }
    sweeps
}

/// The series values of a sweep's cases, in order of first appearance.
pub(crate) fn series_values(summaries: &[CaseSummary], sweep: &str) -> Vec<Option<f64>> {
    let mut series: Vec<Option<f64>> = Vec::new();
    for m in summaries.iter().filter(|m| m.sweep == sweep) {
        if !series.contains(&m.series_value) {
            series.push(m.series_value);
        }
    }
    series
}

/// Each sweep's answers, per series value, from the cases that ran: ranked by evaluations
/// for the summary and by GPU time (the finalists' rounds where they ran) for the timings. Statements are left for the
/// presentation to write.
pub fn answers(
    cases: &[CaseSpec],
    summaries: &[CaseSummary],
    timings: &[CaseTimings],
    finalists: &[FinalistRound],
    budget: &Budget,
) -> (Vec<SweepSummary>, Vec<TimedAnswer>) {
    let mut sweeps = sweeps_of(cases);
    let mut timed = Vec::new();
    for sweep in &mut sweeps {
        for value in series_values(summaries, &sweep.name) {
            let candidates = candidates(summaries, timings, finalists, &sweep.name, value);
            let per = sweep.reference_per;
            sweep.answers.push(SeriesAnswer { series_value: value, answer: answer(per, &candidates, budget) });
            timed.push(timed_answer(&sweep.name, value, per, &candidates, budget));
        }
    }
    (sweeps, timed)
}
