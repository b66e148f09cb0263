//! The study's answers in words: what each sweep requires, and what a refinement did. The
//! judging code decides; these functions only say it.

use crate::metric::Metric;
use crate::presentation::words::{count, describe, describe_all, model_name, ratio_text, show, time_text};
use crate::report::{Budget, DecidedBy, RangeReport, Ranking, ReferencePer, RefineReport, ViewJudged};
use crate::shading::ShadingModel;
use crate::study::{decide, failures, meets, Candidate, Decision, Question, RANKED_STATISTIC};

/// "2.31 ms (+0.12) and 40962 evaluations", or the evaluations alone when ranking by them.
fn cost(c: &Candidate, rank: Ranking) -> String {
    match (rank, &c.gpu_time) {
        (Ranking::GpuTime, Some(t)) => {
            format!("{} and {} evaluations", time_text(t, RANKED_STATISTIC), c.choice.evaluations)
        }
        _ => format!("{} evaluations", c.choice.evaluations),
    }
}

/// How `a` compares with `b` in both costs: "1.38× the time and 184× the evaluations".
fn ratio(a: &Candidate, b: &Candidate, rank: Ranking) -> String {
    let evaluations = a.choice.evaluations as f64 / b.choice.evaluations.max(1) as f64;
    match (rank, a.time(RANKED_STATISTIC), b.time(RANKED_STATISTIC)) {
        (Ranking::GpuTime, Some(x), Some(y)) if y > 0.0 => {
            format!("{}× the GPU time and {}× the evaluations", ratio_text(x / y), ratio_text(evaluations))
        }
        _ => format!("{}× the evaluations", ratio_text(evaluations)),
    }
}

/// "Gouraud at level 5, 3.20 ms (+0.40)".
fn at_time(parameter: &str, c: &Candidate) -> String {
    match &c.gpu_time {
        Some(t) => format!("{}, {}", at(parameter, c), time_text(t, RANKED_STATISTIC)),
        None => at(parameter, c),
    }
}

/// What decided a question, closing its statement: "(ranked by evaluations)" for the
/// deterministic ranking, otherwise the rule that decided with the costs that made it.
fn decided(parameter: &str, d: &Decision, rank: Ranking) -> String {
    if rank == Ranking::Evaluations {
        return " (ranked by evaluations)".to_owned();
    }
    match d.by {
        DecidedBy::Budget => " (decided by the budget: the only configuration that meets it)".to_owned(),
        DecidedBy::Evaluations => " (ranked by evaluations: a configuration has no GPU time)".to_owned(),
        DecidedBy::GpuTime => match d.runner_up {
            Some(r) => format!(" (decided by GPU time: beyond noise below {})", at_time(parameter, r)),
            None => " (decided by GPU time)".to_owned(),
        },
        DecidedBy::TieEvaluations | DecidedBy::TieVertices | DecidedBy::TieOrder => {
            let all: Vec<String> =
                std::iter::once(d.chosen).chain(d.tied.iter().copied()).map(|c| at_time(parameter, c)).collect();
            let next = d.tied[0];
            let rule = match d.by {
                DecidedBy::TieEvaluations => format!(
                    "fewer evaluations (decided by a tie rule: {} against {})",
                    d.chosen.choice.evaluations, next.choice.evaluations
                ),
                DecidedBy::TieVertices => format!(
                    "fewer vertices (decided by a tie rule: {} against {}, as many evaluations)",
                    d.chosen.vertices, next.vertices
                ),
                _ => "coming first in the suite (decided by a tie rule: as many evaluations and vertices)".to_owned(),
            };
            format!("; {}, cost the same within noise: {} for {rule}", list(&all), at(parameter, d.chosen))
        }
    }
}

/// "a, b and c", with a comma before "and" when items hold commas themselves.
fn list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [rest @ .., last] => {
            let joint = if items.iter().any(|i| i.contains(',')) { ", and " } else { " and " };
            format!("{}{joint}{last}", rest.join(", "))
        }
    }
}

/// "Gouraud at level 5", or the model alone for a single case.
fn at(parameter: &str, c: &Candidate) -> String {
    match c.choice.value {
        Some(v) => format!("{} at {parameter} {}", model_name(c.choice.model), show(v)),
        None => model_name(c.choice.model).to_owned(),
    }
}

fn failure_list(c: &Candidate, budget: &Budget) -> String {
    describe_all(&failures(&c.measured, budget))
}

/// The answer for the configurations of one sweep (or series), whose swept parameter is
/// called `parameter`, judged under `budget` and ranked by `rank`.
pub fn answer_statement(
    parameter: &str,
    per: ReferencePer,
    candidates: &[Candidate],
    budget: &Budget,
    rank: Ranking,
) -> String {
    let questions = decide(per, candidates, budget, rank);
    if questions.iter().all(|q| q.candidates.is_empty()) {
        return "the sweep has no configurations that ran".to_owned();
    }
    match per {
        ReferencePer::Sweep => one_reference(parameter, &questions[0], budget, rank),
        ReferencePer::Value => match questions.as_slice() {
            [q] if q.value.is_none() => single_case(q, budget, rank),
            _ => per_value(parameter, &questions, budget, rank),
        },
    }
}

/// A sweep with one reference: the cheapest configuration that meets the budget, and what
/// the other model would take.
fn one_reference(parameter: &str, q: &Question, budget: &Budget, rank: Ranking) -> String {
    let reference = q
        .candidates
        .iter()
        .find(|c| c.choice.model == ShadingModel::Phong && c.reference == c.choice.case)
        .map_or_else(|| "the reference".to_owned(), |c| at(parameter, c));
    let cheapest_passing = |model| q.of_model(model, rank).into_iter().find(|c| meets(c, budget));
    let (gouraud, phong) = (cheapest_passing(ShadingModel::Gouraud), cheapest_passing(ShadingModel::Phong));
    let Some(decision) = &q.decision else {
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
    let best = decision.chosen;
    let itself = if best.reference == best.choice.case && best.choice.model == ShadingModel::Phong {
        " (the reference itself)"
    } else {
        ""
    };
    // In a tie the costs come with the tie's list.
    let lowest = if decision.by.is_tie() && rank == Ranking::GpuTime {
        "at the lowest cost within noise".to_owned()
    } else {
        format!("at the lowest cost: {}", cost(best, rank))
    };
    let head = format!(
        "{}{itself} meets the budget against {reference} {lowest}{}",
        at(parameter, best),
        decided(parameter, decision, rank)
    );
    let value = |c: &Candidate| c.choice.value.map_or(String::new(), |v| format!(", at {parameter} {},", show(v)));
    let other = match best.choice.model {
        ShadingModel::Gouraud => {
            phong.map(|p| format!("; the cheapest Phong that meets it{} takes {}", value(p), ratio(p, best, rank)))
        }
        ShadingModel::Phong => Some(match gouraud {
            Some(g) => format!("; the cheapest Gouraud that meets it{} takes {}", value(g), ratio(g, best, rank)),
            None => {
                let finest = q
                    .of_model(ShadingModel::Gouraud, rank)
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

/// The cheapest Gouraud and the cheapest Phong of a question.
fn pair<'a>(q: &Question<'a>, rank: Ranking) -> (Option<&'a Candidate>, Option<&'a Candidate>) {
    let g = q.of_model(ShadingModel::Gouraud, rank).into_iter().next();
    let p = q.of_model(ShadingModel::Phong, rank).into_iter().next();
    (g, p)
}

/// A single case: is Gouraud enough, and what Phong takes.
fn single_case(q: &Question, budget: &Budget, rank: Ranking) -> String {
    let (Some(g), Some(p)) = pair(q, rank) else {
        return "the case has no configurations that ran".to_owned();
    };
    let closing = match &q.decision {
        Some(d) => decided("configuration", d, rank),
        None => format!(" (ranked by {})", rank.name()),
    };
    if meets(g, budget) {
        let chosen = match q.chosen() {
            Some(c) if c.choice.model == ShadingModel::Phong && rank == Ranking::GpuTime => "; Phong is chosen",
            _ => "",
        };
        format!("Gouraud is enough: {}; Phong would take {}{chosen}{closing}", cost(g, rank), ratio(p, g, rank))
    } else {
        format!(
            "Gouraud is not enough ({}): per-fragment lighting is required, taking {} of Gouraud{closing}",
            failure_list(g, budget),
            ratio(p, g, rank)
        )
    }
}

/// "3×", or "2.10–3.40×" over a set of ratios.
fn span(values: &mut [f64]) -> String {
    values.sort_by(f64::total_cmp);
    match (values.first(), values.last()) {
        (Some(a), Some(b)) if ratio_text(*a) == ratio_text(*b) => format!("{}×", ratio_text(*a)),
        (Some(a), Some(b)) => format!("{}–{}×", ratio_text(*a), ratio_text(*b)),
        _ => String::new(),
    }
}

/// A sweep where each value is its own reference: at which values Gouraud is enough, and
/// the span of Phong's cost over Gouraud's.
fn per_value(parameter: &str, questions: &[Question], budget: &Budget, rank: Ranking) -> String {
    let ranked = format!("ranked by {}", rank.name());
    let (mut enough, mut required, mut phong_cheaper) = (Vec::new(), Vec::new(), Vec::new());
    let mut ratios: Vec<(f64, Option<f64>)> = Vec::new();
    let mut first_failures: Vec<Metric> = Vec::new();
    for q in questions {
        let (Some(g), Some(p)) = pair(q, rank) else { continue };
        let value = show(q.value.unwrap_or(0.0));
        ratios.push((
            p.choice.evaluations as f64 / g.choice.evaluations.max(1) as f64,
            p.time(RANKED_STATISTIC).zip(g.time(RANKED_STATISTIC)).map(|(a, b)| a / b),
        ));
        if !meets(g, budget) {
            required.push(value);
            if let Some(f) = failures(&g.measured, budget).first() {
                if !first_failures.contains(&f.criterion) {
                    first_failures.push(f.criterion);
                }
            }
        } else if q.chosen().is_some_and(|c| c.choice.model == ShadingModel::Phong) {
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
        parts.push(format!("Gouraud is enough but Phong measured cheaper at {parameter} {}", phong_cheaper.join(", ")));
    }
    if !required.is_empty() {
        parts.push(format!(
            "per-fragment lighting is required at {parameter} {} (Gouraud's first failing criterion: {})",
            required.join(", "),
            Metric::list(&first_failures)
        ));
    }
    let mut evaluations: Vec<f64> = ratios.iter().map(|r| r.0).collect();
    let mut times: Vec<f64> = ratios.iter().filter_map(|r| r.1).collect();
    let costs = if rank == Ranking::GpuTime && !times.is_empty() {
        format!(
            "; Phong takes {} Gouraud's GPU time and {} its evaluations ({ranked})",
            span(&mut times),
            span(&mut evaluations)
        )
    } else {
        format!("; Phong takes {} Gouraud's evaluations", span(&mut evaluations))
    };
    let decisions = if rank == Ranking::GpuTime { decided_per_value(parameter, questions) } else { String::new() };
    parts.join("; ") + &costs + &decisions
}

/// Which rule decided at which values: "; decided by the budget at shininess 1, 10, by GPU
/// time at 60".
fn decided_per_value(parameter: &str, questions: &[Question]) -> String {
    let mut groups: Vec<(DecidedBy, Vec<String>)> = Vec::new();
    for q in questions {
        let Some(d) = &q.decision else { continue };
        let value = show(q.value.unwrap_or(0.0));
        match groups.iter_mut().find(|(by, _)| *by == d.by) {
            Some((_, values)) => values.push(value),
            None => groups.push((d.by, vec![value])),
        }
    }
    let phrases: Vec<String> = groups
        .iter()
        .map(|(by, values)| {
            let rule = match by {
                DecidedBy::Budget => "the budget (only one configuration meets it)",
                DecidedBy::GpuTime => "GPU time",
                DecidedBy::TieEvaluations => "a tie rule, fewer evaluations",
                DecidedBy::TieVertices => "a tie rule, fewer vertices",
                DecidedBy::TieOrder => "a tie rule, suite order",
                DecidedBy::Evaluations => "evaluations (a configuration has no GPU time)",
            };
            format!("by {rule} at {parameter} {}", values.join(", "))
        })
        .collect();
    if phrases.is_empty() {
        String::new()
    } else {
        format!("; decided {}", phrases.join(", "))
    }
}

/// What fails in a set of views, or "meets the budget".
pub fn views_verdict(views: &[ViewJudged]) -> String {
    let failing: Vec<String> = views.iter().flat_map(|v| v.failures.iter().map(describe)).collect();
    if failing.is_empty() {
        "meets the budget".to_owned()
    } else {
        failing.join(", ")
    }
}

/// A refinement's outcome in words, from its report.
pub fn refine_statement(r: &RefineReport) -> String {
    let base = refine_outcome(r);
    match &r.range {
        Some(range) => format!("{base}. {}", range_statement(range)),
        None => base,
    }
}

/// Over a range: where the loop started, the worst view found and the certificate.
fn range_statement(range: &RangeReport) -> String {
    let bound = range.bound.map_or(String::new(), |b| {
        format!(
            "The loop started from the CPU's bound over {} views of the range ({} vertices, every triangle under \
             {:.1}/255{}). ",
            b.views,
            b.vertices,
            b.target * 255.0,
            if b.converged { "" } else { " except where the vertex cap stopped it" }
        )
    });
    let c = &range.certificate;
    let failing = c.failing();
    format!(
        "{bound}Over {}, the worst view found is {} at {:.2} of the budget; of {} views drawn at random \
         (seed {}) that the loop never used, {}",
        range.range,
        range.worst.judged.view,
        range.worst.load,
        c.views.len(),
        c.seed,
        if failing == 0 { "none breaks it".to_owned() } else { format!("{failing} break it") }
    )
}

fn refine_outcome(r: &RefineReport) -> String {
    let rounds = count(r.iterations.len().saturating_sub(1), "round");
    let compared = r.uniform.iter().find(|u| u.meets_budget).or(r.uniform.last());
    let (compared_vertices, compared_level) = compared.map_or((0, 0), |u| (u.mesh.vertices, u.subdivide));
    let refined = r.refined.vertices;
    match (r.meets_budget, r.uniform_meeting) {
        (true, Some(level)) => format!(
            "Gouraud meets the budget on the refined mesh after {rounds} of splitting: {refined} vertices, \
             {:.1} % of the {compared_vertices} of the coarsest uniform subdivision that meets it (subdivide {level})",
            100.0 * r.vertex_ratio,
        ),
        (true, None) => format!(
            "Gouraud meets the budget on the refined mesh after {rounds} of splitting: {refined} vertices; no \
             uniform subdivision up to {compared_level} levels ({compared_vertices} vertices) does",
        ),
        (false, _) => format!(
            "Gouraud does not meet the budget on the refined mesh ({} after {rounds}, {refined} vertices: {}); \
             uniform subdivision {}",
            r.verdict.name(),
            views_verdict(r.iterations.last().map_or(&[][..], |i| &i.views)),
            match r.uniform_meeting {
                Some(level) => format!("meets it at subdivide {level} ({compared_vertices} vertices)"),
                None => format!("meets it at no level up to {compared_level}"),
            }
        ),
    }
}
