//! The trade, answered: under an error budget, the cheapest configuration of a sweep.

use serde::{Deserialize, Serialize};

/// The error a configuration may have to count as good enough.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Budget {
    /// Largest accepted p99 of the max-channel colour error (default 2/255).
    pub p99: f64,
    /// Largest accepted number of missed highlights (default 0).
    pub missed: u32,
}

impl Default for Budget {
    fn default() -> Self {
        Budget { p99: 2.0 / 255.0, missed: 0 }
    }
}

/// One case of a sweep, as the answer sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Case id.
    pub case: String,
    /// Value of the swept parameter.
    pub value: f64,
    /// Gouraud's p99 error against Phong.
    pub p99: f64,
    /// Highlights Gouraud missed.
    pub missed: u32,
    /// Gouraud's lighting evaluations.
    pub gouraud_evaluations: u64,
    /// Phong's lighting evaluations.
    pub phong_evaluations: u64,
}

/// A configuration: a model at a case.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Choice {
    /// Case id.
    pub case: String,
    /// `gouraud` or `phong`.
    pub model: String,
    /// Its lighting evaluations.
    pub evaluations: u64,
}

/// What a sweep (or one series of it) requires.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Answer {
    /// Cases where Gouraud meets the budget.
    pub gouraud_meets_budget: Vec<String>,
    /// The cheapest configuration that meets the budget (Phong always does: it is the
    /// reference). Null for an empty sweep.
    pub cheapest: Option<Choice>,
    /// The answer in words.
    pub statement: String,
}

fn meets(point: &Point, budget: &Budget) -> bool {
    point.p99 <= budget.p99 && point.missed <= budget.missed
}

fn show(value: f64) -> String {
    if value.fract() == 0.0 {
        format!("{}", value as i64)
    } else {
        format!("{value}")
    }
}

/// Answers "what does this scene require" for the points of one sweep (or series), whose
/// swept parameter is called `parameter` in the statement.
pub fn answer(parameter: &str, points: &[Point], budget: &Budget) -> Answer {
    let good: Vec<&Point> = points.iter().filter(|p| meets(p, budget)).collect();
    let gouraud_meets_budget = good.iter().map(|p| p.case.clone()).collect();
    let cheapest_gouraud = good.iter().min_by_key(|p| (p.gouraud_evaluations, p.case.clone()));
    let cheapest_phong = points.iter().min_by_key(|p| (p.phong_evaluations, p.case.clone()));
    let cheapest = match (cheapest_gouraud, cheapest_phong) {
        (Some(g), Some(p)) if g.gouraud_evaluations <= p.phong_evaluations => {
            Some(Choice { case: g.case.clone(), model: "gouraud".into(), evaluations: g.gouraud_evaluations })
        }
        (_, Some(p)) => Some(Choice { case: p.case.clone(), model: "phong".into(), evaluations: p.phong_evaluations }),
        (_, None) => None,
    };
    let cost_varies = points.windows(2).any(|w| w[0].gouraud_evaluations != w[1].gouraud_evaluations);
    let statement = if points.is_empty() {
        "the sweep has no cases".to_owned()
    } else if let [only] = points {
        if meets(only, budget) {
            format!(
                "Gouraud is enough, with {} evaluations vs {} for Phong",
                only.gouraud_evaluations, only.phong_evaluations
            )
        } else {
            format!(
                "Gouraud is not enough (p99 {:.4} against a budget of {:.4}, {} missed highlights against {}): per-fragment lighting is required",
                only.p99, budget.p99, only.missed, budget.missed
            )
        }
    } else if cost_varies {
        match (cheapest_gouraud, cheapest_phong) {
            (Some(g), Some(p)) => {
                let mut s = format!(
                    "Gouraud at {parameter} {} is enough, with {} evaluations vs {} for Phong",
                    show(g.value),
                    g.gouraud_evaluations,
                    g.phong_evaluations
                );
                if p.phong_evaluations < g.gouraud_evaluations {
                    s += &format!(
                        "; Phong at {parameter} {} is cheaper still, with {}",
                        show(p.value),
                        p.phong_evaluations
                    );
                }
                s
            }
            (None, Some(p)) => format!(
                "no {parameter} in the sweep is enough: per-fragment lighting is required ({} evaluations at {parameter} {})",
                p.phong_evaluations,
                show(p.value)
            ),
            _ => unreachable!("points is not empty"),
        }
    } else {
        let (yes, no): (Vec<&Point>, Vec<&Point>) = points.iter().partition(|p| meets(p, budget));
        let list = |ps: &[&Point]| ps.iter().map(|p| show(p.value)).collect::<Vec<_>>().join(", ");
        match (yes.is_empty(), no.is_empty()) {
            (true, _) => format!("at no {parameter} in the sweep is Gouraud enough: per-fragment lighting is required"),
            (false, true) => format!(
                "Gouraud is enough at every {parameter} in the sweep, with {} evaluations vs {} for Phong",
                yes[0].gouraud_evaluations, yes[0].phong_evaluations
            ),
            (false, false) => format!(
                "Gouraud is enough at {parameter} {}; per-fragment lighting is required at {parameter} {}",
                list(&yes),
                list(&no)
            ),
        }
    };
    Answer { gouraud_meets_budget, cheapest, statement }
}
