//! The answers table: one row per question the study answered (each sweep's questions,
//! each plan's objects and whole image, each refinement), in a few words a person scans,
//! read from the decisions the reports hold.

use crate::presentation::plan::shading_text;
use crate::presentation::statements::at;
use crate::presentation::words::{
    cost_ratios, count, describe, margin_text, model_name, ratio_text, series_name, show,
};
use crate::report::{
    DecidedBy, DecidedQuestion, PlanReport, PlanShading, PlanTiming, RefineReport, SummaryReport, TimedAnswer,
    TimingsReport, Weighed,
};
use crate::shading::ShadingModel;
use crate::study::{parameter_name, RANKED_STATISTIC};

/// One answer in a few words.
#[derive(Debug, Clone, PartialEq)]
pub struct AnswerRow {
    /// What was asked: "icosphere-level, shininess 60", "still-life: pebble".
    pub question: String,
    /// The id of the page section that holds its sentences and figures.
    pub section: String,
    /// The answer: "Gouraud, level 5", "per-fragment (the reference)".
    pub answer: String,
    /// The number that decided it against its limit: "highlight error 6.1/255 ≤ 8/255".
    pub deciding: String,
    /// Its cost against shading per fragment: "0.41× GPU time, 0.08× evaluations".
    pub cost: String,
    /// What decided among those that meet the budget, with a tie's members.
    pub decided_by: String,
}

/// Every row of a run, in the order of the page: sweeps, refinements, plans.
pub fn answer_rows(summary: &SummaryReport, timings: &TimingsReport) -> Vec<AnswerRow> {
    let mut rows = Vec::new();
    for answer in &timings.answers {
        rows.extend(sweep_rows(summary, answer));
    }
    for r in &summary.refinements {
        rows.push(refinement_row(r));
    }
    for p in &summary.plans {
        rows.extend(plan_rows(p, timings.plans.iter().find(|t| t.name == p.name)));
    }
    rows
}

/// The section id of a sweep, a refinement or a plan on the page.
pub fn section_id(kind: &str, name: &str) -> String {
    format!("{kind}-{name}")
}

fn sweep_rows(summary: &SummaryReport, answer: &TimedAnswer) -> Vec<AnswerRow> {
    let sweep = summary.sweeps.iter().find(|s| s.name == answer.sweep);
    let parameter = sweep.and_then(|s| s.parameter.as_deref()).map_or("configuration", parameter_name);
    let series = series_name(summary, &answer.sweep);
    let mut base = answer.sweep.clone();
    if let (Some(name), Some(v)) = (series, answer.series_value) {
        base.push_str(&format!(", {name} {}", show(v)));
    }
    answer
        .questions
        .iter()
        .map(|q| {
            let question = match q.value {
                Some(v) => format!("{base}, {parameter} {}", show(v)),
                None => base.clone(),
            };
            question_row(question, section_id("sweep", &answer.sweep), parameter, q)
        })
        .collect()
}

/// The row of one decided question of a sweep whose swept parameter is `parameter`.
pub fn question_row(question: String, section: String, parameter: &str, q: &DecidedQuestion) -> AnswerRow {
    AnswerRow {
        question,
        section,
        answer: q.chosen.as_ref().map_or("nothing meets the budget".to_owned(), |c| choice(parameter, c)),
        deciding: deciding(parameter, q),
        cost: q.chosen.as_ref().map_or("—".to_owned(), |c| against_per_fragment(c, q.phong_meeting.as_ref())),
        decided_by: decided_by(parameter, q),
    }
}

/// "Gouraud, level 5", "per-fragment, level 4", "per-fragment (the reference)".
fn choice(parameter: &str, c: &Weighed) -> String {
    let model = match c.choice.model {
        ShadingModel::Gouraud => model_name(ShadingModel::Gouraud),
        ShadingModel::Phong => "per-fragment",
    };
    match c.choice.value {
        _ if c.reference => format!("{model} (the reference)"),
        Some(v) => format!("{model}, {parameter} {}", show(v)),
        None => model.to_owned(),
    }
}

/// A Gouraud answer: how close it comes to the budget. A per-fragment answer: why
/// Gouraud is not it (what the best Gouraud breaks, or that it costs more).
fn deciding(parameter: &str, q: &DecidedQuestion) -> String {
    let Some(chosen) = &q.chosen else {
        return q.closest.as_ref().map_or("—".to_owned(), |c| breaks(parameter, c));
    };
    if chosen.choice.model == ShadingModel::Gouraud {
        return chosen.tightest.as_ref().map_or("meets every criterion".to_owned(), margin_text);
    }
    match (&q.gouraud_meeting, q.finest_gouraud.as_ref().or(q.cheapest_gouraud.as_ref())) {
        (Some(g), _) => {
            // Tied with that Gouraud, the time is no reason: the tie rule decided.
            let tied = q.tied_with.iter().any(|t| t.choice.case == g.choice.case && t.choice.model == g.choice.model);
            match (chosen.gpu_time_ms, g.gpu_time_ms) {
                (Some(p), Some(t)) if tied => format!("GPU time {p:.2} ms ≈ {t:.2} ms of {}", at(parameter, g)),
                (Some(p), Some(t)) => format!("GPU time {p:.2} ms < {t:.2} ms of {}", at(parameter, g)),
                _ => format!(
                    "{} evaluations ≤ {} of {}",
                    chosen.choice.evaluations,
                    g.choice.evaluations,
                    at(parameter, g)
                ),
            }
        }
        (None, Some(g)) => breaks(parameter, g),
        (None, None) => "—".to_owned(),
    }
}

/// "Gouraud at level 8: highlight error 10.5/255 > 8/255" (its first broken criterion).
fn breaks(parameter: &str, c: &Weighed) -> String {
    match c.failures.first() {
        Some(f) => format!("{}: {}", at(parameter, c), describe(f)),
        None => at(parameter, c),
    }
}

/// The chosen configuration's cost over the cheapest per-fragment one that meets the
/// budget.
fn against_per_fragment(chosen: &Weighed, phong: Option<&Weighed>) -> String {
    let Some(p) = phong else { return "—".to_owned() };
    if chosen.choice.model == ShadingModel::Phong {
        return "1× (per-fragment)".to_owned();
    }
    let evaluations = chosen.choice.evaluations as f64 / p.choice.evaluations.max(1) as f64;
    cost_ratios(chosen.gpu_time_ms.zip(p.gpu_time_ms), evaluations)
}

/// "GPU time", "the budget alone", "a tie within noise with Phong at level 4: fewer
/// evaluations".
fn decided_by(parameter: &str, q: &DecidedQuestion) -> String {
    let Some(by) = q.decided_by else { return "—".to_owned() };
    let rule = match by {
        DecidedBy::Budget => return "the budget: the only one that meets it".to_owned(),
        DecidedBy::GpuTime => return "GPU time, beyond noise".to_owned(),
        DecidedBy::Evaluations => return "evaluations".to_owned(),
        DecidedBy::TieEvaluations => "fewer evaluations",
        DecidedBy::TieVertices => "fewer vertices",
        DecidedBy::TieOrder => "suite order",
    };
    let tied: Vec<String> = q.tied_with.iter().map(|c| at(parameter, c)).collect();
    format!("tie within noise with {}: {rule}", tied.join(", "))
}

fn refinement_row(r: &RefineReport) -> AnswerRow {
    let uniform = match r.uniform_meeting {
        Some(level) => format!("uniform subdivide {level}"),
        None => "the finest uniform subdivision tried".to_owned(),
    };
    let views = match (&r.range, r.views.len()) {
        (Some(range), _) => {
            format!("{} over its range of views", count(range.certificate.views.len(), "certified view"))
        }
        (None, 0 | 1) => "its view".to_owned(),
        (None, n) => count(n, "view"),
    };
    AnswerRow {
        question: format!("{}: refine", r.name),
        section: section_id("refine", &r.name),
        answer: format!("Gouraud refined: {} vertices", r.refined.vertices),
        deciding: if r.meets_budget { format!("meets the budget in {views}") } else { "breaks the budget".to_owned() },
        cost: format!("{}× the vertices of {uniform}", ratio_text(r.vertex_ratio)),
        decided_by: "split only where Gouraud fails".to_owned(),
    }
}

fn plan_rows(p: &PlanReport, timing: Option<&PlanTiming>) -> Vec<AnswerRow> {
    let mut rows: Vec<AnswerRow> = p
        .objects
        .iter()
        .map(|o| {
            let chosen = o.options.iter().find(|x| x.shading == o.chosen);
            let phong = o.options.iter().find(|x| x.shading == PlanShading::Phong);
            let deciding = match chosen {
                Some(c) if o.chosen != PlanShading::Phong => {
                    c.tightest.as_ref().map_or("meets every criterion".to_owned(), margin_text)
                }
                _ => o
                    .options
                    .iter()
                    .rev()
                    .find(|x| x.shading != PlanShading::Phong)
                    .and_then(|g| Some(format!("{}: {}", shading_text(g.shading), describe(g.failures.first()?))))
                    .unwrap_or_else(|| "—".to_owned()),
            };
            let cost = match (chosen, phong) {
                (Some(c), Some(f)) if o.chosen != PlanShading::Phong => {
                    cost_ratios(None, c.evaluations as f64 / f.evaluations.max(1) as f64)
                }
                _ => "1× (per-fragment)".to_owned(),
            };
            let answer = match (o.chosen, chosen) {
                (PlanShading::Phong, _) => "per-fragment".to_owned(),
                (shading, Some(c)) => format!("{}: {} vertices", shading_text(shading), c.evaluations),
                (shading, None) => shading_text(shading),
            };
            AnswerRow {
                question: format!("{}: {}", p.name, o.name),
                section: section_id("plan", &p.name),
                answer,
                deciding,
                cost,
                decided_by: "fewest evaluations that meet the budget".to_owned(),
            }
        })
        .collect();
    let ms = |t: &Option<crate::gpu::Timing>| t.as_ref().map(|t| RANKED_STATISTIC.value(t));
    let evaluations = p.plan.evaluations as f64 / p.all_phong.evaluations.max(1) as f64;
    let cost = cost_ratios(timing.and_then(|t| Some((ms(&t.plan_ms)?, ms(&t.all_phong_ms)?))), evaluations);
    rows.push(AnswerRow {
        question: format!("{}: the whole image", p.name),
        section: section_id("plan", &p.name),
        answer: "the plan, each object as planned".to_owned(),
        deciding: match p.plan.failures.first() {
            None => "meets the budget as one image".to_owned(),
            Some(f) => describe(f),
        },
        cost,
        decided_by: "—".to_owned(),
    });
    rows
}
