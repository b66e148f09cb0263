//! What a reader sees: a diff's pictures, the filmstrips and plots, FINDINGS.md, the page
//! and the words that describe numbers (the statements in the reports included). Pure
//! functions of the reports and the study's data; writing files is the application's.

mod answers;
mod draw;
mod filmstrip;
mod findings;
mod grade;
mod heatmap;
mod library;
mod objects;
mod page;
mod plan;
mod plots;
mod refinement;
mod statements;
mod words;

pub use answers::{answer_rows, question_row, AnswerRow};
pub use filmstrip::{filmstrip_scale, filmstrips, Filmstrip};
pub use findings::findings;
pub use grade::{grade_markdown, vertex_error_image};
pub use heatmap::{
    composite, error_color, heatmap_image, highlight_overlay, images, place_labels, plain_heatmap, verdict_color,
    DiffImages, BACKGROUND_CHECKER,
};
pub use library::{asset_cells, library_statement, shading_counts, LIBRARY_COLUMNS};
pub use objects::object_map;
pub use page::index;
pub use plan::{object_cells, plan_statement};
pub use plots::{cost_per_light, plots, CostCurve, Plot};
pub use refinement::{refine_pictures, wireframe, RefinePictures};
pub use statements::{answer_statement, refine_statement, views_verdict};
pub use words::{budget_text, count, describe};

use crate::report::{Ranking, RefineReport, SummaryReport, TimingsReport};
use crate::study::parameter_name;

/// Writes every answer's statement in `summary` (ranked by evaluations) and in `timings`
/// (ranked as each says), from the questions the study decided.
pub fn state_answers(summary: &mut SummaryReport, timings: &mut TimingsReport) {
    for sweep in &mut summary.sweeps {
        let name = sweep.parameter.as_deref().map_or("configuration", parameter_name);
        for series in &mut sweep.answers {
            series.answer.statement =
                answer_statement(name, sweep.reference_per, &series.answer.questions, Ranking::Evaluations);
        }
    }
    for timed in &mut timings.answers {
        let Some(sweep) = summary.sweeps.iter().find(|s| s.name == timed.sweep) else { continue };
        let name = sweep.parameter.as_deref().map_or("configuration", parameter_name);
        timed.statement = answer_statement(name, sweep.reference_per, &timed.questions, timed.ranked_by);
    }
}

/// Writes a refinement's statement.
pub fn state_refinement(report: &mut RefineReport) {
    report.statement = refine_statement(report);
}
