//! `check`: a suite's metrics against the committed baseline, or blessing a new baseline.

use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::io::{create_dir, read_text, write_atomic, IoError};
use crate::jobs::progress::Quiet;
use crate::jobs::run::{run_suite_to, RunSettings};
use crate::regression::{check, check_schema, Check, Tolerances};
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
}

/// What `check` found.
#[derive(Debug, Clone, PartialEq)]
pub enum Checked {
    /// The current summary compared with the baseline, row by row.
    Compared {
        /// The rows and their verdicts; [`Check::failed`] says whether the gate fails.
        result: Check,
        /// The summary checked.
        current: Box<SummaryReport>,
        /// The baseline it was checked against.
        baseline: Box<SummaryReport>,
    },
    /// The baseline rewritten with the current summary, of this many cases.
    Blessed {
        /// The cases of the new baseline.
        cases: usize,
    },
    /// Not blessed, the baseline unchanged: these cases of the current summary failed.
    NotBlessed {
        /// The ids of the failed cases.
        failed: Vec<String>,
    },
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
                repetitions: 2,
                finalist_repetitions: 2,
                ..RunSettings::default()
            };
            Ok(run_suite_to(&run, scratch.path(), &Quiet)?.summary)
        }
    }
}

/// Checks the current summary against the baseline, or blesses it (rewrites the baseline
/// atomically, unless a case failed).
pub fn check_against_baseline(settings: &CheckSettings) -> Result<Checked, Error> {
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
    Ok(Checked::Compared { result, current: Box::new(current), baseline: Box::new(baseline) })
}

fn bless(baseline: &Path, current: &SummaryReport) -> Result<Checked, Error> {
    let failed: Vec<String> = current.cases.iter().filter(|c| !c.ran()).map(|c| c.id.clone()).collect();
    if !failed.is_empty() {
        return Ok(Checked::NotBlessed { failed });
    }
    if let Some(folder) = baseline.parent().filter(|p| !p.as_os_str().is_empty()) {
        create_dir(folder)?;
    }
    write_atomic(baseline, to_json(current).as_bytes())?;
    Ok(Checked::Blessed { cases: current.cases.len() })
}
