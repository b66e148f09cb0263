//! The application layer: what each command does — load and check its input, open the
//! GPU, run the study, write the files — as library functions a test can call in-process.
//! The binary only parses arguments and maps the [`Outcome`] to an exit code.

mod args;
mod check;
mod cli;
mod diff;
mod grade;
mod inputs;
mod merge;
mod plan;
mod progress;
mod refine;
mod render;
mod run;
mod stability;
mod write;

pub use args::{
    models_named, parse_count, parse_count_in, parse_limit, parse_limit_value, parse_positive, MODEL_CHOICES,
};
pub use check::{check_command, load_summary, CheckSettings};
pub use cli::{DiffArgs, MergeArgs, RunArgs};
pub use diff::{diff_command, DiffCommand};
pub use grade::{builtin_shader, grade, grade_command, measured_tolerance, vertex_values, GradeSettings, Graded};
pub use inputs::{builtin_or_file_suite, load_scene_and_mesh, CheckedRefinement, LoadedScene, LoadedSuite};
pub use merge::{merge, merge_command, MergeSettings};
pub use plan::{plan_command, PlanSettings};
pub use refine::{refine_command, RefineInput, RefineSettings};
pub use render::render_command;
pub use run::{
    run_command, run_suite_to, BudgetOverrides, RunSettings, DEFAULT_FINALIST_REPETITIONS, DEFAULT_REPETITIONS,
};
pub use stability::stability_command;

use crate::error::Error;

/// How a command ended, beyond errors (which are bad input: exit 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Everything held: exit 0.
    Success,
    /// A check failed (a gate, the budget, a case, the baseline): exit 1.
    CheckFailed,
}

impl Outcome {
    /// Success when `ok`, else a failed check.
    pub fn from_ok(ok: bool) -> Outcome {
        if ok {
            Outcome::Success
        } else {
            Outcome::CheckFailed
        }
    }
}

/// `message` on one line: control characters a user's name or path may carry (a newline,
/// a tab, an escape) written as escapes (`a\nb`), so an error is always one line.
pub fn one_line(message: &str) -> String {
    message.chars().map(|c| if c.is_control() { c.escape_default().to_string() } else { c.to_string() }).collect()
}

/// `result`'s error prefixed with `context` (what was being done, which file).
pub(crate) fn within<T, E: Into<Error>>(result: Result<T, E>, context: impl FnOnce() -> String) -> Result<T, Error> {
    result.map_err(|e| Error::Context { context: context(), source: Box::new(e.into()) })
}

#[cfg(test)]
mod tests {
    #[test]
    fn control_characters_are_escaped_and_the_rest_is_kept() {
        assert_eq!(super::one_line("objects[1].name: `a\nb\tc\u{1b}` ≥ é"), "objects[1].name: `a\\nb\\tc\\u{1b}` ≥ é");
    }
}
