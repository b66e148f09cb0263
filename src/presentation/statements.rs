//! The study's answers in words: what each sweep requires, and what a refinement did. The
//! study decides and records each question ([`DecidedQuestion`]); these functions only say
//! it.

use crate::metric::Metric;
use crate::presentation::words::{count, describe_all, model_name, ratio_text, show, time_text};
use crate::report::{
    DecidedBy, DecidedQuestion, RangeReport, Ranking, ReferencePer, RefineReport, ViewJudged, Weighed,
};
use crate::shading::ShadingModel;
use crate::study::RANKED_STATISTIC;

/// "2.31 ms (+0.12) and 40962 evaluations", or the evaluations alone when ranking by them.
fn cost(c: &Weighed, rank: Ranking) -> String {
    match (rank, c.gpu_time_ms, c.noise_ms) {
        (Ranking::GpuTime, Some(t), Some(noise)) => {
            format!("{} and {} evaluations", time_text(t, noise, RANKED_STATISTIC), c.choice.evaluations)
        }
        _ => format!("{} evaluations", c.choice.evaluations),
    }
}

/// How `a` compares with `b` in both costs: "1.38× the time and 184× the evaluations".
fn ratio(a: &Weighed, b: &Weighed, rank: Ranking) -> String {
    let evaluations = a.choice.evaluations as f64 / b.choice.evaluations.max(1) as f64;
    match (rank, a.gpu_time_ms, b.gpu_time_ms) {
        (Ranking::GpuTime, Some(x), Some(y)) if y > 0.0 => {
            format!("{}× the GPU time and {}× the evaluations", ratio_text(x / y), ratio_text(evaluations))
        }
        _ => format!("{}× the evaluations", ratio_text(evaluations)),
    }
}

/// "Gouraud at level 5, 3.20 ms (+0.40)".
fn at_time(parameter: &str, c: &Weighed) -> String {
    match (c.gpu_time_ms, c.noise_ms) {
        (Some(t), Some(noise)) => format!("{}, {}", at(parameter, c), time_text(t, noise, RANKED_STATISTIC)),
        _ => at(parameter, c),
    }
}

/// What decided a question, closing its statement: "(ranked by evaluations)" for the
/// deterministic ranking, otherwise the rule that decided with the costs that made it.
fn decided(parameter: &str, q: &DecidedQuestion, chosen: &Weighed, by: DecidedBy, rank: Ranking) -> String {
    if rank == Ranking::Evaluations {
        return " (ranked by evaluations)".to_owned();
    }
    match by {
        DecidedBy::Budget => " (decided by the budget: the only configuration that meets it)".to_owned(),
        DecidedBy::Evaluations => " (ranked by evaluations: a configuration has no GPU time)".to_owned(),
        DecidedBy::GpuTime => match &q.runner_up {
            Some(r) => format!(" (decided by GPU time: beyond noise below {})", at_time(parameter, r)),
            None => " (decided by GPU time)".to_owned(),
        },
        DecidedBy::TieEvaluations | DecidedBy::TieVertices | DecidedBy::TieOrder => {
            let all: Vec<String> =
                std::iter::once(chosen).chain(q.tied_with.iter()).map(|c| at_time(parameter, c)).collect();
            let Some(next) = q.tied_with.first() else { return " (decided by a tie rule)".to_owned() };
            let rule = match by {
                DecidedBy::TieEvaluations => format!(
                    "fewer evaluations (decided by a tie rule: {} against {})",
                    chosen.choice.evaluations, next.choice.evaluations
                ),
                DecidedBy::TieVertices => format!(
                    "fewer vertices (decided by a tie rule: {} against {}, as many evaluations)",
                    chosen.vertices, next.vertices
                ),
                _ => "coming first in the suite (decided by a tie rule: as many evaluations and vertices)".to_owned(),
            };
            format!("; {}, cost the same within noise: {} for {rule}", list(&all), at(parameter, chosen))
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
pub(crate) fn at(parameter: &str, c: &Weighed) -> String {
    match c.choice.value {
        Some(v) => format!("{} at {parameter} {}", model_name(c.choice.model), show(v)),
        None => model_name(c.choice.model).to_owned(),
    }
}

/// The answer for the decided questions of one sweep (or series), whose swept parameter is
/// called `parameter`, ranked by `rank`.
pub fn answer_statement(parameter: &str, per: ReferencePer, questions: &[DecidedQuestion], rank: Ranking) -> String {
    if questions.iter().all(|q| q.cheapest_gouraud.is_none() && q.cheapest_phong.is_none()) {
        return "the sweep has no configurations that ran".to_owned();
    }
    match per {
        ReferencePer::Sweep => one_reference(parameter, &questions[0], rank),
        ReferencePer::Value => match questions {
            [q] if q.value.is_none() => single_case(q, rank),
            _ => per_value(parameter, questions, rank),
        },
    }
}

/// A sweep with one reference: the cheapest configuration that meets the budget, and what
/// the other model would take.
fn one_reference(parameter: &str, q: &DecidedQuestion, rank: Ranking) -> String {
    let reference = q.reference.as_ref().map_or_else(|| "the reference".to_owned(), |c| at(parameter, c));
    let (Some(best), Some(by)) = (&q.chosen, q.decided_by) else {
        return match &q.closest {
            Some(c) => format!(
                "nothing in the sweep meets the budget against {reference}; closest: {} ({})",
                at(parameter, c),
                describe_all(&c.failures)
            ),
            None => "the sweep has no configurations that ran".to_owned(),
        };
    };
    // In a tie the costs come with the tie's list.
    let lowest = if by.is_tie() && rank == Ranking::GpuTime {
        "at the lowest cost within noise".to_owned()
    } else {
        format!("at the lowest cost: {}", cost(best, rank))
    };
    let how = decided(parameter, q, best, by, rank);
    let head = if best.reference {
        format!("the reference itself, {reference}, meets the budget {lowest}{how}")
    } else {
        format!("{} meets the budget against {reference} {lowest}{how}", at(parameter, best))
    };
    let value = |c: &Weighed| c.choice.value.map_or(String::new(), |v| format!(", at {parameter} {},", show(v)));
    let other = match best.choice.model {
        ShadingModel::Gouraud => q
            .phong_meeting
            .as_ref()
            .map(|p| format!("; the cheapest Phong that meets it{} takes {}", value(p), ratio(p, best, rank))),
        ShadingModel::Phong => Some(match (&q.gouraud_meeting, &q.finest_gouraud) {
            (Some(g), _) => {
                format!("; the cheapest Gouraud that meets it{} takes {}", value(g), ratio(g, best, rank))
            }
            (None, Some(g)) => format!(
                "; Gouraud meets it at no {parameter} in the sweep ({}: {})",
                at(parameter, g),
                describe_all(&g.failures)
            ),
            (None, None) => String::new(),
        }),
    };
    head + &other.unwrap_or_default()
}

/// A single case: is Gouraud enough, and what Phong takes.
fn single_case(q: &DecidedQuestion, rank: Ranking) -> String {
    let (Some(g), Some(p)) = (&q.cheapest_gouraud, &q.cheapest_phong) else {
        return "the case has no configurations that ran".to_owned();
    };
    let closing = match (&q.chosen, q.decided_by) {
        (Some(c), Some(by)) => decided("configuration", q, c, by, rank),
        _ => format!(" (ranked by {})", rank.name()),
    };
    if g.failures.is_empty() {
        let chosen = match &q.chosen {
            Some(c) if c.choice.model == ShadingModel::Phong && rank == Ranking::GpuTime => "; Phong is chosen",
            _ => "",
        };
        format!("Gouraud is enough: {}; Phong would take {}{chosen}{closing}", cost(g, rank), ratio(p, g, rank))
    } else {
        format!(
            "Gouraud is not enough ({}): per-fragment lighting is required, taking {} of Gouraud{closing}",
            describe_all(&g.failures),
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
fn per_value(parameter: &str, questions: &[DecidedQuestion], rank: Ranking) -> String {
    let ranked = format!("ranked by {}", rank.name());
    let (mut enough, mut required, mut phong_cheaper) = (Vec::new(), Vec::new(), Vec::new());
    let mut ratios: Vec<(f64, Option<f64>)> = Vec::new();
    let mut first_failures: Vec<Metric> = Vec::new();
    for q in questions {
        let (Some(g), Some(p)) = (&q.cheapest_gouraud, &q.cheapest_phong) else { continue };
        let value = show(q.value.unwrap_or(0.0));
        ratios.push((
            p.choice.evaluations as f64 / g.choice.evaluations.max(1) as f64,
            p.gpu_time_ms.zip(g.gpu_time_ms).map(|(a, b)| a / b),
        ));
        if let Some(f) = g.failures.first() {
            required.push(value);
            if !first_failures.contains(&f.criterion) {
                first_failures.push(f.criterion);
            }
        } else if q.chosen.as_ref().is_some_and(|c| c.choice.model == ShadingModel::Phong) {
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
fn decided_per_value(parameter: &str, questions: &[DecidedQuestion]) -> String {
    let mut groups: Vec<(DecidedBy, Vec<String>)> = Vec::new();
    for q in questions {
        let Some(by) = q.decided_by else { continue };
        let value = show(q.value.unwrap_or(0.0));
        match groups.iter_mut().find(|(b, _)| *b == by) {
            Some((_, values)) => values.push(value),
            None => groups.push((by, vec![value])),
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
    let failing: Vec<&ViewJudged> = views.iter().filter(|v| !v.failures.is_empty()).collect();
    match failing.as_slice() {
        [] => "meets the budget".to_owned(),
        [one] if views.len() == 1 => describe_all(&one.failures),
        _ => {
            // Many views: how many fail, and each broken criterion at its worst, so the
            // line stays one a person reads.
            let mut worst: Vec<&crate::report::Failure> = Vec::new();
            for f in failing.iter().flat_map(|v| &v.failures) {
                match worst.iter_mut().find(|w| w.criterion == f.criterion) {
                    Some(w) if f.value > w.value => *w = f,
                    Some(_) => {}
                    None => worst.push(f),
                }
            }
            worst.sort_by_key(|f| Metric::BUDGET.iter().position(|m| *m == f.criterion));
            let verb = if failing.len() == 1 { "breaks" } else { "break" };
            format!("{} of {} views {verb} it; at worst {}", failing.len(), views.len(), describe_all(worst))
        }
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

#[cfg(test)]
mod tests {
    use super::views_verdict;
    use crate::metric::Metric;
    use crate::report::{Failure, Measured, ViewJudged};

    fn view(name: &str, failures: &[(Metric, f64, f64)]) -> ViewJudged {
        let failures = failures
            .iter()
            .map(|&(criterion, value, limit)| Failure { criterion, value, limit, excess: value - limit })
            .collect();
        ViewJudged { view: name.to_owned(), measured: Measured::exact(), failures }
    }

    #[test]
    fn many_views_read_as_a_count_and_each_criterion_at_its_worst() {
        let (p99, highlight) = (Metric::P99, Metric::HighlightMax);
        let one = [view("scene", &[(p99, 3.0 / 255.0, 2.0 / 255.0)])];
        assert_eq!(views_verdict(&one), "p99 3.0/255 > 2/255");
        let three = [
            view("a", &[(highlight, 10.0 / 255.0, 8.0 / 255.0), (p99, 3.0 / 255.0, 2.0 / 255.0)]),
            view("b", &[]),
            view("c", &[(p99, 5.0 / 255.0, 2.0 / 255.0)]),
        ];
        assert_eq!(
            views_verdict(&three),
            "2 of 3 views break it; at worst p99 5.0/255 > 2/255, highlight error 10.0/255 > 8/255"
        );
        assert_eq!(views_verdict(&three[1..2]), "meets the budget");
        // In the budget's order, whatever order the views broke them in.
        assert_eq!(
            views_verdict(&three[..2]),
            "1 of 2 views breaks it; at worst p99 3.0/255 > 2/255, highlight error 10.0/255 > 8/255"
        );
    }
}
