//! The sentence that answers a shading plan: which objects can be lit per vertex (and on
//! how many vertices), which need per-fragment lighting, and what the plan costs against
//! shading everything per fragment.

use crate::report::{ObjectPlan, PlanReport, PlanShading, PlanTiming};
use crate::study::RANKED_STATISTIC;

/// One object's row of a plan's table: name, vertices as authored, covered pixels, the
/// chosen shading with its evaluations, and what each cheaper Gouraud option breaks.
pub fn object_cells(o: &ObjectPlan) -> [String; 5] {
    let chosen = o.options.iter().find(|p| p.shading == o.chosen).map_or(0, |c| c.evaluations);
    let rejected: Vec<String> = o
        .options
        .iter()
        .filter(|p| !p.failures.is_empty())
        .map(|p| {
            let broken: Vec<&str> = p.failures.iter().map(|f| f.criterion.name()).collect();
            format!("{} ({})", shading_text(p.shading), broken.join(", "))
        })
        .collect();
    let mut name = o.name.clone();
    for note in &o.notes {
        name.push_str(&format!(" ({note})"));
    }
    [
        name,
        o.vertices.to_string(),
        o.pixels.to_string(),
        format!("{}, {chosen} evaluations", shading_text(o.chosen)),
        if rejected.is_empty() { "—".to_owned() } else { rejected.join("; ") },
    ]
}

pub(crate) fn shading_text(shading: PlanShading) -> String {
    match shading {
        PlanShading::Gouraud { subdivide: 0 } => "Gouraud as authored".to_owned(),
        PlanShading::Gouraud { subdivide } => format!("Gouraud subdivided {subdivide}×"),
        PlanShading::GouraudRefined => "Gouraud refined".to_owned(),
        PlanShading::Phong => "Phong".to_owned(),
    }
}

/// One paragraph: each object's choice with its evaluations, the plan's verdict against
/// all-Phong, and its costs against all-Phong and all-Gouraud.
pub fn plan_statement(report: &PlanReport, timing: Option<&PlanTiming>) -> String {
    let objects: Vec<String> = report
        .objects
        .iter()
        .map(|o| {
            let chosen = o.options.iter().find(|p| p.shading == o.chosen);
            let evaluations = chosen.map_or(0, |c| c.evaluations);
            let unit = if o.chosen == PlanShading::Phong { "pixels" } else { "vertices" };
            format!("{}: {} ({evaluations} {unit})", o.name, shading_text(o.chosen))
        })
        .collect();
    let verdict = if report.plan.failures.is_empty() {
        "meets the budget against all-Phong as one image".to_owned()
    } else {
        let broken: Vec<&str> = report.plan.failures.iter().map(|f| f.criterion.name()).collect();
        format!("breaks the budget against all-Phong as one image ({})", broken.join(", "))
    };
    let ratio = |a: u64, b: u64| a as f64 / b.max(1) as f64;
    let mut text = format!(
        "{}. The plan {verdict}, with {} lighting evaluations: {:.2}× all-Phong's {} and {:.2}× all-Gouraud's {}",
        objects.join("; "),
        report.plan.evaluations,
        ratio(report.plan.evaluations, report.all_phong.evaluations),
        report.all_phong.evaluations,
        ratio(report.plan.evaluations, report.all_gouraud.evaluations),
        report.all_gouraud.evaluations,
    );
    let ms = |t: &Option<crate::gpu::Timing>| t.as_ref().map(|t| RANKED_STATISTIC.value(t));
    if let Some((p, g, f)) = timing.and_then(|t| Some((ms(&t.plan_ms)?, ms(&t.all_gouraud_ms)?, ms(&t.all_phong_ms)?)))
    {
        text.push_str(&format!(
            "; GPU time {p:.2} ms against {f:.2} ms all-Phong ({:.2}×) and {g:.2} ms all-Gouraud",
            p / f.max(1e-9)
        ));
    }
    text.push('.');
    if !report.all_gouraud.failures.is_empty() {
        text.push_str(" All-Gouraud as authored breaks the budget.");
    }
    text
}
