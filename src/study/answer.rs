//! The trade, answered: every configuration of a sweep judged against its reference under
//! the error budget, and the cheapest one that meets it. Data only: the presentation puts
//! it in words.

use crate::metric::Metric;
use crate::report::{
    Answer, Budget, Choice, Failure, Judged, Measured, Ranking, ReferencePer, TimedAnswer, TimedChoice,
};
use crate::shading::ShadingModel;

/// One configuration of a sweep, as the answer sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// The configuration.
    pub choice: Choice,
    /// Id of the case whose Phong frame is its reference.
    pub reference: String,
    /// Its error against that reference.
    pub measured: Measured,
    /// Median GPU time of its shipped pass, ms, where the adapter has timestamps.
    pub gpu_time_ms: Option<f64>,
}

/// The criteria of `budget` that `measured` breaks, in the budget's field order.
pub fn failures(measured: &Measured, budget: &Budget) -> Vec<Failure> {
    Metric::BUDGET
        .into_iter()
        .filter_map(|criterion| {
            let value = measured.value(criterion)?;
            let limit = budget.limit(criterion)?;
            (value > limit).then_some(Failure { criterion, value, limit, excess: value - limit })
        })
        .collect()
}

/// Whether `candidate` meets every criterion of `budget`.
pub fn meets(candidate: &Candidate, budget: &Budget) -> bool {
    failures(&candidate.measured, budget).is_empty()
}

/// Cheapest first: by the ranked cost, then evaluations, then case id and model, so the
/// order is total and deterministic.
pub fn cheaper(a: &Candidate, b: &Candidate, rank: Ranking) -> std::cmp::Ordering {
    let key = |c: &Candidate| match rank {
        Ranking::GpuTime => c.gpu_time_ms.unwrap_or(f64::INFINITY),
        Ranking::Evaluations => c.choice.evaluations as f64,
    };
    key(a)
        .total_cmp(&key(b))
        .then(a.choice.evaluations.cmp(&b.choice.evaluations))
        .then(a.choice.case.cmp(&b.choice.case))
        .then(a.choice.model.cmp(&b.choice.model))
}

/// One question of a sweep: the configurations judged against one reference, and the
/// cheapest of them that meets the budget.
#[derive(Debug, Clone, PartialEq)]
pub struct Question<'a> {
    /// The parameter value the question is about (for a per-value reference), if any.
    pub value: Option<f64>,
    /// Its configurations.
    pub candidates: Vec<&'a Candidate>,
    /// The cheapest that meets the budget, if any does.
    pub chosen: Option<&'a Candidate>,
}

impl<'a> Question<'a> {
    /// Its configurations of one model, cheapest first.
    pub fn of_model(&self, model: ShadingModel, rank: Ranking) -> Vec<&'a Candidate> {
        let mut v: Vec<&Candidate> = self.candidates.iter().copied().filter(|c| c.choice.model == model).collect();
        v.sort_by(|a, b| cheaper(a, b, rank));
        v
    }
}

fn questions(per: ReferencePer, candidates: &[Candidate]) -> Vec<Question<'_>> {
    match per {
        ReferencePer::Sweep => vec![Question { value: None, candidates: candidates.iter().collect(), chosen: None }],
        ReferencePer::Value => {
            let mut out: Vec<Question> = Vec::new();
            for c in candidates {
                match out.iter_mut().find(|q| q.value == c.choice.value) {
                    Some(q) => q.candidates.push(c),
                    None => out.push(Question { value: c.choice.value, candidates: vec![c], chosen: None }),
                }
            }
            out
        }
    }
}

/// The questions of a sweep's configurations, each with its cheapest configuration that
/// meets `budget` by `rank`.
pub fn decide<'a>(per: ReferencePer, candidates: &'a [Candidate], budget: &Budget, rank: Ranking) -> Vec<Question<'a>> {
    let mut questions = questions(per, candidates);
    for q in &mut questions {
        q.chosen = q.candidates.iter().copied().filter(|c| meets(c, budget)).min_by(|a, b| cheaper(a, b, rank));
    }
    questions
}

/// Every configuration judged under `budget`.
fn judged(candidates: &[Candidate], budget: &Budget) -> Vec<Judged> {
    candidates
        .iter()
        .map(|c| {
            let failures = failures(&c.measured, budget);
            Judged {
                choice: c.choice.clone(),
                reference: c.reference.clone(),
                meets_budget: failures.is_empty(),
                failures,
            }
        })
        .collect()
}

/// Answers "what does this scene require" for the configurations of one sweep (or
/// series), ranked by lighting evaluations: the deterministic answer of `summary.json`.
/// Its `statement` is left empty for the presentation to write (`state_answer`).
pub fn answer(per: ReferencePer, candidates: &[Candidate], budget: &Budget) -> Answer {
    let configurations = judged(candidates, budget);
    let gouraud_required = configurations
        .iter()
        .filter(|j| j.choice.model == ShadingModel::Gouraud && j.meets_budget)
        .filter_map(|j| j.choice.value)
        .min_by(f64::total_cmp);
    let chosen = decide(per, candidates, budget, Ranking::Evaluations);
    Answer {
        configurations,
        gouraud_required,
        chosen: chosen.iter().filter_map(|q| q.chosen).map(|c| c.choice.clone()).collect(),
        statement: String::new(),
    }
}

/// How the timed answer ranks `candidates`: by measured GPU time where every one has it,
/// by evaluations otherwise.
pub fn timed_ranking(candidates: &[Candidate]) -> Ranking {
    if !candidates.is_empty() && candidates.iter().all(|c| c.gpu_time_ms.is_some()) {
        Ranking::GpuTime
    } else {
        Ranking::Evaluations
    }
}

/// The same answer ranked by measured GPU time where every configuration has one (by
/// evaluations otherwise): what the study states, in `timings.json`. Its `statement` is
/// left empty for the presentation to write.
pub fn timed_answer(
    sweep: &str,
    series_value: Option<f64>,
    per: ReferencePer,
    candidates: &[Candidate],
    budget: &Budget,
) -> TimedAnswer {
    let rank = timed_ranking(candidates);
    TimedAnswer {
        sweep: sweep.to_owned(),
        series_value,
        ranked_by: rank,
        chosen: decide(per, candidates, budget, rank)
            .iter()
            .filter_map(|q| q.chosen)
            .map(|c| TimedChoice { choice: c.choice.clone(), gpu_time_ms: c.gpu_time_ms })
            .collect(),
        statement: String::new(),
    }
}
