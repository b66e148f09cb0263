//! What a job says while it works: the cases of a suite done one by one, a line per mesh a
//! refinement judges, the notes on its input. The job says it to a [`Progress`]; the
//! binary shows it (a bar, lines on standard error), a test or a program may ignore it.

use crate::error::Error;
use crate::jobs::write::write_case;
use crate::layout::RunLayout;
use crate::presentation::views_verdict;
use crate::report::{BoundReport, Certificate, FinalistRound, Stages, ViewSearch};
use crate::study::{value_text as show, CaseArtifacts, JudgedStep, MeshJudgement, Observer};

/// Where a job's progress goes. Every method does nothing unless implemented.
pub trait Progress: Sync {
    /// A note on the input that the user should read even when asking for quiet (a mesh's
    /// degenerate triangles).
    fn note(&self, _line: &str) {}
    /// A line of progress (a mesh judged, a plan made, a shard started).
    fn say(&self, _line: &str) {}
    /// `count` cases start on the adapter named `adapter`.
    fn cases_started(&self, _count: usize, _adapter: &str) {}
    /// One case is done.
    fn case_done(&self) {}
    /// What the run is doing now, for a status line (the finalists measured again).
    fn status(&self, _message: &str) {}
    /// Every case is done.
    fn cases_finished(&self) {}
}

/// Progress that goes nowhere.
#[derive(Debug, Clone, Copy, Default)]
pub struct Quiet;

impl Progress for Quiet {}

/// A suite run's observer: writes each case's files where the layout says, advances the
/// bar, and names each case that fails.
pub(crate) struct RunObserver<'a> {
    pub layout: &'a RunLayout,
    pub heatmap_scale: f64,
    pub progress: &'a dyn Progress,
}

impl Observer for RunObserver<'_> {
    fn case_ran(&self, case: &CaseArtifacts, stages: &mut Stages) -> Result<(), Error> {
        write_case(self.layout, case, self.heatmap_scale, stages)
    }

    fn case_done(&self, id: &str, error: Option<&str>) {
        if error.is_some() {
            self.progress.say(&format!("case {id} failed (see summary.json)"));
        }
        self.progress.case_done();
    }

    fn finalists(&self, round: &FinalistRound) {
        let series = round.series_value.map_or(String::new(), |v| format!(", series {}", show(v)));
        let value = round.value.map_or(String::new(), |v| format!(", value {}", show(v)));
        self.progress.status(&format!(
            "measuring {} finalists of {}{series}{value} again, {} interleaved repetitions each",
            round.passes.len(),
            round.sweep,
            round.rounds
        ));
    }
}

/// A refinement's observer: a line per mesh judged, after `prefix`.
pub(crate) struct RefineLines<'a> {
    pub prefix: String,
    pub lines: &'a dyn Progress,
}

impl Observer for RefineLines<'_> {
    fn mesh_judged(&self, judged: &MeshJudgement) {
        let verdict = views_verdict(judged.views);
        let line = match judged.step {
            JudgedStep::Round(k) => {
                format!(
                    "iteration {k}: {} vertices, {} triangles: {verdict}",
                    judged.mesh.vertices, judged.mesh.triangles
                )
            }
            JudgedStep::Uniform(level) => {
                format!("uniform subdivide {level}: {} vertices: {verdict}", judged.mesh.vertices)
            }
        };
        self.lines.say(&format!("{}{line}", self.prefix));
    }

    fn view_searched(&self, search: &ViewSearch) {
        let found = &search.found;
        self.lines.say(&format!(
            "{}search of the range on {} vertices ({} views refined for, {} judged at full size): worst view {}, {} ({:.2} of the budget){}",
            self.prefix,
            search.mesh.vertices,
            search.refined_views,
            search.evaluated,
            found.judged.view,
            views_verdict(std::slice::from_ref(&found.judged)),
            found.load,
            match search.added {
                0 => String::new(),
                1 => "; refining for it".to_owned(),
                n => format!("; refining for it and {} more", n - 1),
            }
        ));
    }

    fn bound_round(&self, round: u32, vertices: usize, over: usize, worst: f64) {
        self.lines.say(&format!(
            "{}bound, round {round}: {vertices} vertices, worst error {:.1}/255, {over} triangles over the target to split",
            self.prefix,
            worst * 255.0
        ));
    }

    fn range_bounded(&self, bound: &BoundReport) {
        self.lines.say(&format!(
            "{}bound over {} views of the range: {} vertices after {}, worst error {:.1}/255 (target {:.1}/255){}",
            self.prefix,
            bound.views,
            bound.vertices,
            crate::presentation::count(bound.rounds as usize, "round"),
            bound.worst * 255.0,
            bound.target * 255.0,
            if bound.converged { "" } else { "; stopped at the vertex cap" }
        ));
    }

    fn range_certified(&self, certificate: &Certificate) {
        let failing = certificate.failing();
        let worst = certificate.views.iter().map(|v| v.load).fold(0.0, f64::max);
        self.lines.say(&format!(
            "{}certificate (seed {}): {} views drawn at random, {failing} break the budget, the worst at {worst:.2} of it",
            self.prefix,
            certificate.seed,
            certificate.views.len()
        ));
    }
}
