//! Each command's work as a function a program or a test calls in-process: read and check
//! its input, open the GPU, run, write the files into the folder it was given, and return
//! what it found. What a job says while it works goes to a [`Progress`] ([`Quiet`] says
//! nothing). The `shading-study` binary parses its arguments into these settings, shows
//! the progress, prints the results and maps them to an exit code.
//!
//! ```no_run
//! use shading_study::jobs::{run_suite_to, Quiet, RunSettings};
//!
//! // The quick suite, as `shading-study run --suite quick --out out/quick` runs it.
//! let settings = RunSettings { suite: "quick".into(), ..RunSettings::default() };
//! let outcome = run_suite_to(&settings, "out/quick".as_ref(), &Quiet)?;
//! for sweep in &outcome.summary.sweeps {
//!     for series in &sweep.answers {
//!         println!("{}: {}", sweep.name, series.answer.statement);
//!     }
//! }
//! # Ok::<(), shading_study::Error>(())
//! ```

mod check;
mod diff;
mod grade;
mod inputs;
mod library;
mod merge;
mod plan;
mod progress;
mod refine;
mod render;
mod run;
mod stability;
mod write;

pub use check::{check_against_baseline, load_summary, CheckSettings, Checked};
pub use diff::{diff_files, DiffCommand, Diffed, Pictures};
pub use grade::{builtin_shader, grade, measured_tolerance, vertex_values, GradeSettings, Graded};
pub use inputs::{builtin_or_file_suite, load_scene_and_mesh, CheckedRefinement, LoadedScene, LoadedSuite};
pub use merge::{merge, MergeSettings};
pub use plan::{plan_scene, PlanSettings};
pub use progress::{Progress, Quiet};
pub use refine::{refine_mesh, RefineInput, RefineSettings};
pub use render::render_scene;
pub use run::{run_suite_to, BudgetOverrides, RunSettings, DEFAULT_FINALIST_REPETITIONS, DEFAULT_REPETITIONS};
pub use stability::probe_stability;

use crate::error::Error;

/// `result`'s error prefixed with `context` (what was being done, which file).
pub(crate) fn within<T, E: Into<Error>>(result: Result<T, E>, context: impl FnOnce() -> String) -> Result<T, Error> {
    result.map_err(|e| Error::Context { context: context(), source: Box::new(e.into()) })
}
