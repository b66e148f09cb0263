//! The trade, answered: every configuration of a sweep judged against its reference under
//! the error budget, and the cheapest one that meets it.

use crate::report::{Answer, Budget, Choice, Failure, Judged, Measured, ReferencePer, TimedAnswer, TimedChoice};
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
    let t = &measured.highlights;
    let counts = [
        ("missed", t.missed, budget.missed),
        ("attenuated", t.attenuated, budget.attenuated),
        ("distorted", t.distorted, budget.distorted),
        ("spurious", t.spurious, budget.spurious),
    ];
    let values = [("p99", measured.p99, budget.p99), ("highlight_max", measured.highlight_max, budget.highlight_max)]
        .into_iter()
        .chain(counts.map(|(name, value, limit)| (name, f64::from(value), f64::from(limit))))
        .chain([("coverage_mismatch", measured.coverage_mismatch, budget.coverage_mismatch)]);
    values
        .filter(|(_, value, limit)| value > limit)
        .map(|(name, value, limit)| Failure { criterion: name.to_owned(), value, limit, excess: value - limit })
        .collect()
}

/// A failure in words: errors in 8-bit levels, coverage in percent.
pub fn describe(failure: &Failure) -> String {
    let Failure { criterion, value, limit, .. } = failure;
    match criterion.as_str() {
        "p99" | "highlight_max" => {
            let name = if criterion == "p99" { "p99" } else { "highlight error" };
            format!("{name} {:.1}/255 > {}/255", value * 255.0, trim(limit * 255.0, 2))
        }
        "coverage_mismatch" => format!("coverage mismatch {:.3} % > {} %", value * 100.0, trim(limit * 100.0, 3)),
        _ => format!("{value} {criterion} > {limit}"),
    }
}

/// A number with at most `digits` decimals and no trailing zeros.
fn trim(value: f64, digits: usize) -> String {
    let text = format!("{value:.digits$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        text
    }
}

/// A parameter value as written in a suite.
pub fn show(value: f64) -> String {
    if value.fract() == 0.0 && value.abs() < 1e15 {
        format!("{}", value as i64)
    } else {
        format!("{value}")
    }
}

/// What configurations are ranked by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Rank {
    Evaluations,
    GpuTime,
}

impl Rank {
    fn name(self) -> &'static str {
        match self {
            Rank::Evaluations => "evaluations",
            Rank::GpuTime => "GPU time",
        }
    }
}

/// Cheapest first: by the ranked cost, then evaluations, then case id and model, so the
/// order is total and deterministic.
fn cheaper(a: &Candidate, b: &Candidate, rank: Rank) -> std::cmp::Ordering {
    let key = |c: &Candidate| match rank {
        Rank::GpuTime => c.gpu_time_ms.unwrap_or(f64::INFINITY),
        Rank::Evaluations => c.choice.evaluations as f64,
    };
    key(a)
        .total_cmp(&key(b))
        .then(a.choice.evaluations.cmp(&b.choice.evaluations))
        .then(a.choice.case.cmp(&b.choice.case))
        .then(a.choice.model.cmp(&b.choice.model))
}

/// One question of a sweep: the configurations judged against one reference.
struct Question<'a> {
    /// The parameter value the question is about (for a per-value reference), if any.
    value: Option<f64>,
    candidates: Vec<&'a Candidate>,
}

fn questions(per: ReferencePer, candidates: &[Candidate]) -> Vec<Question<'_>> {
    match per {
        ReferencePer::Sweep => vec![Question { value: None, candidates: candidates.iter().collect() }],
        ReferencePer::Value => {
            let mut out: Vec<Question> = Vec::new();
            for c in candidates {
                match out.iter_mut().find(|q| q.value == c.choice.value) {
                    Some(q) => q.candidates.push(c),
                    None => out.push(Question { value: c.choice.value, candidates: vec![c] }),
                }
            }
            out
        }
    }
}

/// The judged configurations and the cheapest passing one of each question.
fn judge<'a>(
    per: ReferencePer,
    candidates: &'a [Candidate],
    budget: &Budget,
    rank: Rank,
) -> (Vec<Judged>, Vec<Question<'a>>, Vec<Option<&'a Candidate>>) {
    let judged: Vec<Judged> = candidates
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
        .collect();
    let meets = |c: &Candidate| failures(&c.measured, budget).is_empty();
    let questions = questions(per, candidates);
    let chosen = questions
        .iter()
        .map(|q| q.candidates.iter().copied().filter(|c| meets(c)).min_by(|a, b| cheaper(a, b, rank)))
        .collect();
    (judged, questions, chosen)
}

/// Answers "what does this scene require" for the configurations of one sweep (or
/// series), whose swept parameter is called `parameter` in the statement, ranked by
/// lighting evaluations: the deterministic answer of `summary.json`.
pub fn answer(parameter: &str, per: ReferencePer, candidates: &[Candidate], budget: &Budget) -> Answer {
    let (configurations, questions, chosen) = judge(per, candidates, budget, Rank::Evaluations);
    let gouraud_required = configurations
        .iter()
        .filter(|j| j.choice.model == ShadingModel::Gouraud && j.meets_budget)
        .filter_map(|j| j.choice.value)
        .min_by(f64::total_cmp);
    let statement = statement(parameter, per, &questions, &chosen, budget, Rank::Evaluations);
    Answer {
        configurations,
        gouraud_required,
        chosen: chosen.iter().flatten().map(|c| c.choice.clone()).collect(),
        statement,
    }
}

/// The same answer ranked by measured GPU time where every configuration has one (by
/// evaluations otherwise): what the study states, in `timings.json`.
pub fn timed_answer(
    sweep: &str,
    series_value: Option<f64>,
    parameter: &str,
    per: ReferencePer,
    candidates: &[Candidate],
    budget: &Budget,
) -> TimedAnswer {
    let timed = !candidates.is_empty() && candidates.iter().all(|c| c.gpu_time_ms.is_some());
    let rank = if timed { Rank::GpuTime } else { Rank::Evaluations };
    let (_, questions, chosen) = judge(per, candidates, budget, rank);
    TimedAnswer {
        sweep: sweep.to_owned(),
        series_value,
        ranked_by: rank.name().to_owned(),
        chosen: chosen
            .iter()
            .flatten()
            .map(|c| TimedChoice { choice: c.choice.clone(), gpu_time_ms: c.gpu_time_ms })
            .collect(),
        statement: statement(parameter, per, &questions, &chosen, budget, rank),
    }
}

/// "2.31 ms and 40962 evaluations", or the evaluations alone when ranking by them.
fn cost(c: &Candidate, rank: Rank) -> String {
    match (rank, c.gpu_time_ms) {
        (Rank::GpuTime, Some(ms)) => format!("{ms:.2} ms and {} evaluations", c.choice.evaluations),
        _ => format!("{} evaluations", c.choice.evaluations),
    }
}

/// How `a` compares with `b` in both costs: "1.38× the time and 184× the evaluations".
fn ratio(a: &Candidate, b: &Candidate, rank: Rank) -> String {
    let evaluations = a.choice.evaluations as f64 / b.choice.evaluations.max(1) as f64;
    match (rank, a.gpu_time_ms, b.gpu_time_ms) {
        (Rank::GpuTime, Some(x), Some(y)) if y > 0.0 => {
            format!("{}× the GPU time and {}× the evaluations", ratio_text(x / y), ratio_text(evaluations))
        }
        _ => format!("{}× the evaluations", ratio_text(evaluations)),
    }
}

fn ratio_text(r: f64) -> String {
    if r >= 10.0 {
        format!("{r:.0}")
    } else {
        format!("{r:.2}")
    }
}

fn at(parameter: &str, c: &Candidate) -> String {
    match c.choice.value {
        Some(v) => format!("{} at {parameter} {}", model_name(c.choice.model), show(v)),
        None => model_name(c.choice.model).to_owned(),
    }
}

fn model_name(model: ShadingModel) -> &'static str {
    match model {
        ShadingModel::Gouraud => "Gouraud",
        ShadingModel::Phong => "Phong",
    }
}

fn failure_list(c: &Candidate, budget: &Budget) -> String {
    failures(&c.measured, budget).iter().map(describe).collect::<Vec<_>>().join(", ")
}

fn statement<'a>(
    parameter: &str,
    per: ReferencePer,
    questions: &[Question<'a>],
    chosen: &[Option<&'a Candidate>],
    budget: &Budget,
    rank: Rank,
) -> String {
    let ranked = format!("ranked by {}", rank.name());
    let meets = |c: &Candidate| failures(&c.measured, budget).is_empty();
    fn of_model<'a>(q: &Question<'a>, model: ShadingModel, rank: Rank) -> Vec<&'a Candidate> {
        let mut v: Vec<&Candidate> = q.candidates.iter().copied().filter(|c| c.choice.model == model).collect();
        v.sort_by(|a, b| cheaper(a, b, rank));
        v
    }
    if questions.iter().all(|q| q.candidates.is_empty()) {
        return "the sweep has no configurations that ran".to_owned();
    }
    match per {
        ReferencePer::Sweep => {
            let q = &questions[0];
            let reference = q
                .candidates
                .iter()
                .find(|c| c.choice.model == ShadingModel::Phong && c.reference == c.choice.case)
                .map_or_else(|| "the reference".to_owned(), |c| at(parameter, c));
            let cheapest_passing = |model| of_model(q, model, rank).into_iter().find(|c| meets(c));
            let (gouraud, phong) = (cheapest_passing(ShadingModel::Gouraud), cheapest_passing(ShadingModel::Phong));
            let Some(best) = chosen[0] else {
                let closest = q.candidates.iter().min_by_key(|c| failures(&c.measured, budget).len());
                return match closest {
                    Some(c) => format!(
                        "nothing in the sweep meets the budget against {reference}; closest: {} ({})",
                        at(parameter, c),
                        failure_list(c, budget)
                    ),
                    None => "the sweep has no configurations that ran".to_owned(),
                };
            };
            let itself = if best.reference == best.choice.case && best.choice.model == ShadingModel::Phong {
                " (the reference itself)"
            } else {
                ""
            };
            let head = format!(
                "{}{itself} meets the budget against {reference} at the lowest cost: {} ({ranked})",
                at(parameter, best),
                cost(best, rank)
            );
            let value =
                |c: &Candidate| c.choice.value.map_or(String::new(), |v| format!(", at {parameter} {},", show(v)));
            let other = match best.choice.model {
                ShadingModel::Gouraud => phong
                    .map(|p| format!("; the cheapest Phong that meets it{} takes {}", value(p), ratio(p, best, rank))),
                ShadingModel::Phong => Some(match gouraud {
                    Some(g) => {
                        format!("; the cheapest Gouraud that meets it{} takes {}", value(g), ratio(g, best, rank))
                    }
                    None => {
                        let finest = of_model(q, ShadingModel::Gouraud, rank)
                            .into_iter()
                            .max_by(|a, b| a.choice.value.unwrap_or(0.0).total_cmp(&b.choice.value.unwrap_or(0.0)));
                        match finest {
                            Some(g) => format!(
                                "; Gouraud meets it at no {parameter} in the sweep ({}: {})",
                                at(parameter, g),
                                failure_list(g, budget)
                            ),
                            None => String::new(),
                        }
                    }
                }),
            };
            head + &other.unwrap_or_default()
        }
        ReferencePer::Value => {
            let pair = |q: &Question<'a>| {
                let g = of_model(q, ShadingModel::Gouraud, rank).into_iter().next();
                let p = of_model(q, ShadingModel::Phong, rank).into_iter().next();
                (g, p)
            };
            if let [q] = questions {
                if q.value.is_none() {
                    let (Some(g), Some(p)) = pair(q) else {
                        return "the case has no configurations that ran".to_owned();
                    };
                    return if meets(g) {
                        format!(
                            "Gouraud is enough: {}; Phong would take {} ({ranked})",
                            cost(g, rank),
                            ratio(p, g, rank)
                        )
                    } else {
                        format!(
                            "Gouraud is not enough ({}): per-fragment lighting is required, taking {} of Gouraud ({ranked})",
                            failure_list(g, budget),
                            ratio(p, g, rank)
                        )
                    };
                }
            }
            let (mut enough, mut required, mut phong_cheaper) = (Vec::new(), Vec::new(), Vec::new());
            let mut ratios: Vec<(f64, Option<f64>)> = Vec::new();
            let mut first_failures: Vec<String> = Vec::new();
            for (q, chosen) in questions.iter().zip(chosen) {
                let (Some(g), Some(p)) = pair(q) else { continue };
                let value = show(q.value.unwrap_or(0.0));
                ratios.push((
                    p.choice.evaluations as f64 / g.choice.evaluations.max(1) as f64,
                    p.gpu_time_ms.zip(g.gpu_time_ms).map(|(a, b)| a / b),
                ));
                if !meets(g) {
                    required.push(value);
                    if let Some(f) = failures(&g.measured, budget).first() {
                        if !first_failures.contains(&f.criterion) {
                            first_failures.push(f.criterion.clone());
                        }
                    }
                } else if chosen.is_some_and(|c| c.choice.model == ShadingModel::Phong) {
                    phong_cheaper.push(value);
                } else {
                    enough.push(value);
                }
            }
            let mut parts = Vec::new();
            if !enough.is_empty() {
                parts.push(format!("Gouraud is enough at {parameter} {}", enough.join(", ")));
            }
            if !phong_cheaper.is_empty() {
                parts.push(format!(
                    "Gouraud is enough but Phong measured cheaper at {parameter} {}",
                    phong_cheaper.join(", ")
                ));
            }
            if !required.is_empty() {
                parts.push(format!(
                    "per-fragment lighting is required at {parameter} {} (Gouraud's first failing criterion: {})",
                    required.join(", "),
                    first_failures.join(", ")
                ));
            }
            let span = |values: &mut Vec<f64>| {
                values.sort_by(f64::total_cmp);
                match (values.first(), values.last()) {
                    (Some(a), Some(b)) if ratio_text(*a) == ratio_text(*b) => format!("{}×", ratio_text(*a)),
                    (Some(a), Some(b)) => format!("{}–{}×", ratio_text(*a), ratio_text(*b)),
                    _ => String::new(),
                }
            };
            let mut evaluations: Vec<f64> = ratios.iter().map(|r| r.0).collect();
            let mut times: Vec<f64> = ratios.iter().filter_map(|r| r.1).collect();
            let costs = if rank == Rank::GpuTime && !times.is_empty() {
                format!(
                    "; Phong takes {} Gouraud's GPU time and {} its evaluations ({ranked})",
                    span(&mut times),
                    span(&mut evaluations)
                )
            } else {
                format!("; Phong takes {} Gouraud's evaluations", span(&mut evaluations))
            };
            parts.join("; ") + &costs
        }
    }
}
