//! What a user sees while a command works: a progress bar over a suite's cases, a line per
//! mesh a refinement judges, and quiet drivers.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressStyle};

use crate::app::write::write_case;
use crate::error::Error;
use crate::layout::RunLayout;
use crate::presentation::views_verdict;
use crate::report::{BoundReport, Certificate, FinalistRound, Stages, ViewSearch};
use crate::study::{value_text as show, CaseArtifacts, JudgedStep, MeshJudgement, Observer};

/// Where progress lines go.
#[derive(Clone, Copy)]
pub(crate) enum Lines<'a> {
    /// Nowhere.
    Quiet,
    /// Standard error.
    Stderr,
    /// Above a progress bar (nowhere when the bar is hidden).
    Bar(&'a ProgressBar),
}

impl Lines<'_> {
    pub(crate) fn say(&self, line: &str) {
        match self {
            Lines::Quiet => {}
            Lines::Stderr => eprintln!("{line}"),
            Lines::Bar(bar) => bar.println(line),
        }
    }
}

/// A bar over `len` cases, hidden when quiet or when standard error is not a terminal.
pub(crate) fn case_bar(len: usize, quiet: bool, adapter: &str) -> ProgressBar {
    let bar =
        if quiet || !std::io::stderr().is_terminal() { ProgressBar::hidden() } else { ProgressBar::new(len as u64) };
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} cases, {elapsed} {msg}").expect("a valid template"),
    );
    bar.set_message(format!("on {adapter}"));
    bar
}

/// A suite run's observer: writes each case's files where the layout says, advances the
/// bar, and names each case that fails.
pub(crate) struct RunObserver<'a> {
    pub layout: &'a RunLayout,
    pub heatmap_scale: f64,
    pub bar: &'a ProgressBar,
}

impl Observer for RunObserver<'_> {
    fn case_ran(&self, case: &CaseArtifacts, stages: &mut Stages) -> Result<(), Error> {
        write_case(self.layout, case, self.heatmap_scale, stages)
    }

    fn case_done(&self, id: &str, error: Option<&str>) {
        if error.is_some() {
            self.bar.println(format!("case {id} failed (see summary.json)"));
        }
        self.bar.inc(1);
    }

    fn finalists(&self, round: &FinalistRound) {
        let series = round.series_value.map_or(String::new(), |v| format!(", series {}", show(v)));
        let value = round.value.map_or(String::new(), |v| format!(", value {}", show(v)));
        self.bar.set_message(format!(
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
    pub lines: Lines<'a>,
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
