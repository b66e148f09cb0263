//! Each command as the binary runs it: the library's job, then what it found printed, and
//! the [`Outcome`] the exit code comes from.

use std::path::Path;

use shading_study::jobs::{self, Checked, DiffCommand, GradeSettings, Progress, RunSettings};
use shading_study::presentation::plan_statement;
use shading_study::regression::Verdict;
use shading_study::report::{SummaryReport, TimingsReport};
use shading_study::shading::ShadingModel;
use shading_study::Error;

use crate::cli::{MergeArgs, PlanArgs, RefineArgs};
use crate::progress::Terminal;

/// How a command ended, beyond errors (which are bad input: exit 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Everything held: exit 0.
    Success,
    /// A check failed (a gate, the budget, a case, the baseline): exit 1.
    CheckFailed,
}

impl Outcome {
    fn from_ok(ok: bool) -> Outcome {
        if ok {
            Outcome::Success
        } else {
            Outcome::CheckFailed
        }
    }
}

/// Renders each model into a PNG.
pub fn render(scene: &Path, models: &[ShadingModel], out: &Path) -> Result<Outcome, Error> {
    jobs::render_scene(scene, models, out, &Terminal::new(false))?;
    Ok(Outcome::Success)
}

/// Runs the suite and prints its answers (unless quiet): exit 1 when a case failed.
pub fn run(settings: &RunSettings, quiet: bool) -> Result<Outcome, Error> {
    let outcome = jobs::run_suite_to(settings, &settings.out, &Terminal::new(quiet))?;
    say_failed_cases(&outcome.summary);
    if settings.shard.is_some() {
        if !quiet {
            let (n, out) = (outcome.summary.cases.len(), settings.out.display());
            eprintln!("wrote this shard's {n} cases and shard.json to {out}; `shading-study merge` answers the sweeps");
        }
        return Ok(Outcome::from_ok(outcome.failed == 0));
    }
    if !quiet {
        say_answers(&outcome.timings);
        for r in &outcome.summary.refinements {
            eprintln!("refine {}: {}", r.name, r.statement);
        }
        let n = outcome.summary.cases.len();
        eprintln!("wrote {n} cases, summary.json and timings.json to {}", settings.out.display());
    }
    Ok(Outcome::from_ok(outcome.failed == 0))
}

fn say_failed_cases(summary: &SummaryReport) {
    for case in summary.cases.iter().filter(|c| !c.ran()) {
        eprintln!("case {} failed: {}", case.id, case.error().unwrap_or("unknown error"));
    }
}

fn say_answers(timings: &TimingsReport) {
    for a in &timings.answers {
        let series = a.series_value.map_or(String::new(), |v| format!(" (series {v})"));
        eprintln!("{}{series}: {}", a.sweep, a.statement);
    }
}

/// Merges the shards and prints the answers (unless quiet): exit 1 when a case failed.
pub fn merge(args: MergeArgs) -> Result<Outcome, Error> {
    let (settings, quiet) = args.settings();
    let outcome = jobs::merge(&settings, &Terminal::new(quiet))?;
    if !quiet {
        say_answers(&outcome.timings);
        let (n, shards) = (outcome.summary.cases.len(), settings.shards.len());
        eprintln!("merged {shards} shards ({n} cases) into {}", settings.out.display());
    }
    Ok(Outcome::from_ok(outcome.failed == 0))
}

/// Checks (exit 1 when a metric got worse beyond its tolerance, a verdict got worse or a
/// case is missing) or blesses (exit 1, baseline unchanged, when a case failed).
pub fn check(settings: &jobs::CheckSettings, all: bool) -> Result<Outcome, Error> {
    match jobs::check_against_baseline(settings)? {
        Checked::Compared { result, current, baseline } => {
            if settings.current.is_none() {
                say_failed_cases(&current);
            }
            print!("{}", result.table(all));
            let worse = result.rows.iter().filter(|r| matches!(r.verdict, Verdict::Worse | Verdict::Missing)).count();
            let improved = result.rows.iter().filter(|r| r.verdict == Verdict::Improved).count();
            println!(
                "{} rows compared: {worse} worse or missing, {improved} improved ({} on {} vs baseline on {})",
                result.rows.len(),
                current.adapter.name,
                current.adapter.backend,
                baseline.adapter.backend
            );
            Ok(Outcome::from_ok(!result.failed()))
        }
        Checked::Blessed { cases } => {
            eprintln!("blessed {} with {cases} cases", settings.baseline.display());
            Ok(Outcome::Success)
        }
        Checked::NotBlessed { failed } => {
            eprintln!(
                "not blessing: {} case(s) failed ({}); the baseline is unchanged",
                failed.len(),
                failed.join(", ")
            );
            Ok(Outcome::CheckFailed)
        }
    }
}

/// Refines and says how long it took: exit 1 when the refined mesh does not meet the budget.
pub fn refine(args: RefineArgs) -> Result<Outcome, Error> {
    let (settings, quiet) = args.settings();
    let progress = Terminal::new(quiet);
    let refinement = jobs::refine_mesh(&settings, &progress)?;
    progress.say(&format!(
        "refinement {:.1} s, uniform comparison {:.1} s; wrote refined.obj, refined.glb and refine.json to {}",
        refinement.refine_ms / 1e3,
        refinement.uniform_ms / 1e3,
        settings.out.display()
    ));
    Ok(Outcome::from_ok(refinement.report.meets_budget))
}

/// Plans and says the plan: exit 1 when it does not meet the budget as one image.
pub fn plan(args: PlanArgs) -> Result<Outcome, Error> {
    let (settings, quiet) = args.settings();
    let planned = jobs::plan_scene(&settings, &Terminal::new(quiet))?;
    if !quiet {
        eprintln!("{}", plan_statement(&planned.report, Some(&planned.timing)));
        eprintln!("wrote plan.json, timings.json, plan.png, phong.png and objects.png to {}", settings.out.display());
    }
    Ok(Outcome::from_ok(planned.report.plan.failures.is_empty()))
}

/// Probes and prints the table: exit 1 when a case exceeds its tolerance or gives a
/// non-finite value.
pub fn stability(out: &Path) -> Result<Outcome, Error> {
    let report = jobs::probe_stability(out)?;
    println!(
        "{:<24} {:>11} {:>11} {:>11} {:>11} {:>11}  verdict",
        "case", "colour", "diffuse", "specular", "n·l", "tolerance"
    );
    for c in &report.cases {
        let verdict = match (c.passed, c.finite) {
            (true, _) => "ok",
            (false, true) => "over tolerance",
            (false, false) => "NOT FINITE",
        };
        println!(
            "{:<24} {:>11.3e} {:>11.3e} {:>11.3e} {:>11.3e} {:>11.3e}  {verdict}",
            c.name, c.color_error, c.diffuse_error, c.specular_error, c.n_dot_l_error, c.tolerance
        );
    }
    Ok(Outcome::from_ok(report.cases.iter().all(|c| c.passed)))
}

/// Grades and prints the verdict on stdout: exit 1 when the shader differs.
pub fn grade(settings: &GradeSettings) -> Result<Outcome, Error> {
    let graded = jobs::grade(settings)?;
    let r = &graded.report;
    println!("{}", r.verdict);
    if !r.equals_exercise {
        println!("{}", r.diagnosis);
        if let Some(line) = r.line {
            println!("most likely on line {line} of {}", r.shader);
        }
    }
    if r.position.verdict != shading_study::grade::PositionVerdict::Correct {
        println!("{}", r.position.statement);
    }
    for note in &r.notes {
        println!("note: {note}");
    }
    println!("grade.md, grade.json and the pictures are in {}", settings.out.display());
    Ok(Outcome::from_ok(graded.passed))
}

/// Diffs and says each gate that failed: exit 1 when one did.
pub fn diff(command: &DiffCommand) -> Result<Outcome, Error> {
    let diffed = jobs::diff_files(command)?;
    for note in &diffed.notes {
        eprintln!("note: {note}");
    }
    for failure in &diffed.failures {
        eprintln!("check failed: {failure}");
    }
    Ok(Outcome::from_ok(diffed.failures.is_empty()))
}
