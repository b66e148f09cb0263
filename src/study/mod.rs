//! The study: suites of sweeps declared in data, each case rendered both ways, measured
//! and diffed, and the trade between error and cost answered per sweep.

mod plots;
mod run;
mod suite;
mod tradeoff;

pub use plots::{plots, Plot};
pub use run::{run_suite, CaseArtifacts, StudyOptions, SuiteOutcome};
pub use suite::{CaseSpec, SceneSource, Series, SuiteFile, Sweep};
pub use tradeoff::{answer, Answer, Budget, Choice, Point};
