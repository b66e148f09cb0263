//! From the cases that ran to each sweep's answers: pure functions of the case reports, so
//! anything holding a suite's summary and timings can answer again.

use crate::report::{Budget, CaseSummary, CaseTimings, Choice, ReferencePer, SeriesAnswer, SweepSummary, TimedAnswer};
use crate::shading::ShadingModel;
use crate::study::answer::{answer, timed_answer, Candidate};
use crate::study::suite::CaseSpec;

/// Every configuration of one sweep's series (`series_value`; `None` without series) as
/// the answer judges it: both models of every case that ran, with their GPU times from
/// `timings` (matched by case id).
pub fn candidates(
    cases: &[CaseSummary],
    timings: &[CaseTimings],
    sweep: &str,
    series_value: Option<f64>,
) -> Vec<Candidate> {
    let mut out = Vec::new();
    for m in cases.iter().filter(|m| m.sweep == sweep && m.series_value == series_value) {
        let Some(r) = m.result() else { continue };
        let passes = timings.iter().find(|t| t.id == m.id).map_or(&[][..], |t| &t.passes[..]);
        let gpu = |model: usize| passes.get(model).and_then(|p| p.gpu_time_ms.as_ref()).map(|t| t.median);
        let against = &r.against_reference;
        for (model, evaluations, measured, time) in [
            (ShadingModel::Gouraud, r.evaluations.gouraud, &against.gouraud, gpu(0)),
            (ShadingModel::Phong, r.evaluations.phong, &against.phong, gpu(1)),
        ] {
            out.push(Candidate {
                choice: Choice { case: m.id.clone(), value: m.value, model, evaluations },
                reference: against.reference.clone(),
                measured: measured.clone(),
                gpu_time_ms: time,
            });
        }
    }
    out
}

/// The sweeps of `cases`, in suite order, without answers yet.
fn sweeps_of(cases: &[CaseSpec]) -> Vec<SweepSummary> {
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
fn series_values(summaries: &[CaseSummary], sweep: &str) -> Vec<Option<f64>> {
    let mut series: Vec<Option<f64>> = Vec::new();
    for m in summaries.iter().filter(|m| m.sweep == sweep) {
        if !series.contains(&m.series_value) {
            series.push(m.series_value);
        }
    }
    series
}

/// Each sweep's answers, per series value, from the cases that ran: ranked by evaluations
/// for the summary and by GPU time for the timings. Statements are left for the
/// presentation to write.
pub fn answers(
    cases: &[CaseSpec],
    summaries: &[CaseSummary],
    timings: &[CaseTimings],
    budget: &Budget,
) -> (Vec<SweepSummary>, Vec<TimedAnswer>) {
    let mut sweeps = sweeps_of(cases);
    let mut timed = Vec::new();
    for sweep in &mut sweeps {
        for value in series_values(summaries, &sweep.name) {
            let candidates = candidates(summaries, timings, &sweep.name, value);
            let per = sweep.reference_per;
            sweep.answers.push(SeriesAnswer { series_value: value, answer: answer(per, &candidates, budget) });
            timed.push(timed_answer(&sweep.name, value, per, &candidates, budget));
        }
    }
    (sweeps, timed)
}
