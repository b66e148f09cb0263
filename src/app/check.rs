//! `check`: a suite's metrics against the committed baseline, or blessing a new baseline.

use std::path::{Path, PathBuf};

use crate::app::run::{run_suite_to, RunSettings};
use crate::app::Outcome;
use crate::error::Error;
use crate::io::{create_dir, read_text, write_atomic, IoError};
use crate::regression::{check, check_schema, Tolerances, Verdict};
use crate::report::{to_json, SummaryReport};

/// What `check` is asked to do.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckSettings {
    /// The committed baseline.
    pub baseline: PathBuf,
    /// A summary to check; without it `suite` is run now.
    pub current: Option<PathBuf>,
    /// The tolerance policy; default: tolerances.json beside the baseline, else built in.
    pub tolerances: Option<PathBuf>,
    /// The suite to run without `current`.
    pub suite: String,
    /// Rewrite the baseline with the current summary instead of checking.
    pub bless: bool,
    /// Print every compared row, not only the changed ones.
    pub all: bool,
}

/// Reads a `summary.json` of this schema.
pub fn load_summary(path: &Path) -> Result<SummaryReport, Error> {
    let text = read_text(path)?;
    let summary: SummaryReport = serde_json::from_str(&text).map_err(|e| {
        Error::Input(format!(
            "{}: line {} column {}: {e}; give a summary.json written by `shading-study run`",
            path.display(),
            e.line(),
            e.column()
        ))
    })?;
    check_schema(&summary, &path.display().to_string())?;
    Ok(summary)
}

/// The summary to check: the given file, or the suite run now into a scratch folder.
fn current(settings: &CheckSettings) -> Result<SummaryReport, Error> {
    match &settings.current {
        Some(path) => load_summary(path),
        None => {
            let scratch = tempfile::tempdir().map_err(|cause| IoError::Write { path: std::env::temp_dir(), cause })?;
            let run = RunSettings {
                suite: settings.suite.clone(),
                quiet: true,
                repetitions: 2,
                finalist_repetitions: 2,
                ..RunSettings::default()
            };
            Ok(run_suite_to(&run, scratch.path())?.summary)
        }
    }
}

/// Checks (exit 1 when a metric got worse beyond its tolerance, a verdict got worse or a
/// case is missing) or blesses (exit 1, baseline unchanged, when a case failed).
pub fn check_command(settings: &CheckSettings) -> Result<Outcome, Error> {
    let current = current(settings)?;
    if settings.bless {
        return bless(&settings.baseline, &current);
    }
    let baseline = load_summary(&settings.baseline)?;
    let tolerances_path =
        settings.tolerances.clone().unwrap_or_else(|| crate::layout::tolerances_beside(&settings.baseline));
    let tolerances = if tolerances_path.exists() || settings.tolerances.is_some() {
        Tolerances::from_json(&read_text(&tolerances_path)?, &tolerances_path.display().to_string())?
    } else {
        Tolerances::default()
    };
    let result = check(&baseline, &current, &tolerances);
    print!("{}", result.table(settings.all));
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

fn bless(baseline: &Path, current: &SummaryReport) -> Result<Outcome, Error> {
    let failed: Vec<&str> = current.cases.iter().filter(|c| !c.ran()).map(|c| c.id.as_str()).collect();
    if !failed.is_empty() {
        eprintln!("not blessing: {} case(s) failed ({}); the baseline is unchanged", failed.len(), failed.join(", "));
        return Ok(Outcome::CheckFailed);
    }
    if let Some(folder) = baseline.parent().filter(|p| !p.as_os_str().is_empty()) {
        create_dir(folder)?;
    }
    write_atomic(baseline, to_json(current).as_bytes())?;
    eprintln!("blessed {} with {} cases", baseline.display(), current.cases.len());
    Ok(Outcome::Success)
}
