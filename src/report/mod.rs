//! The reports, one module per schema (each field documented in `docs/report-format.md`),
//! and the pure function that serializes them.

mod budget;
mod diff;
mod grade;
mod library;
mod plan;
mod question;
mod refine;
mod shard;
mod stability;
mod summary;
mod timings;

pub use budget::{limit_out_of_range, Budget, Failure, Measured};
pub use diff::{ColorError, DiffReport, DiffSettings, FlipSummary, DIFF_SCHEMA};
pub use grade::{AgainstPhong, GradeReport, GradeTolerance, PositionResult, ProbeResult, RenderJudged, GRADE_SCHEMA};
pub use library::{AssetRow, LibraryReport, ShadingCounts, SkippedAsset, WorstObject};
pub use plan::{
    ObjectPlan, PlanOption, PlanReport, PlanShading, PlanTiming, PlanTimingsReport, WholeImage, PLAN_SCHEMA,
    PLAN_TIMINGS_SCHEMA,
};
pub use question::{DecidedQuestion, Margin, Weighed};
pub use refine::{
    BoundReport, Certificate, JudgedMesh, MeshSize, RangeReport, RangeView, RefineIteration, RefineReport,
    RefineVerdict, ScanSettings, StillFailing, UniformLevel, ViewJudged, ViewSearch, REFINE_SCHEMA,
};
pub use shard::{ShardReport, ShardSettings, SuiteIdentity, SHARD_SCHEMA};
pub use stability::{StabilityCase, StabilityReport, STABILITY_SCHEMA};
pub use summary::{
    AgainstReference, Answer, CaseMetrics, CaseOutcome, CaseSummary, Choice, EvaluationSource, Evaluations, Judged,
    ModelAgainst, ModelRequired, ObjectAgainst, ObjectMetrics, ReferencePer, SeriesAnswer, SummaryReport, SweepSummary,
    SUMMARY_SCHEMA,
};
pub use timings::{
    CaseTimings, DecidedBy, FinalistPass, FinalistRound, MergedShards, ModelTiming, Ranking, RefineTiming, Stages,
    TiedChoice, TimedAnswer, TimedChoice, TimingsReport, TIMINGS_SCHEMA,
};

use serde::Serialize;

/// Pretty JSON with a trailing newline: the same report always gives the same bytes.
pub fn to_json<T: Serialize>(report: &T) -> String {
    let mut text = serde_json::to_string_pretty(report).expect("reports contain only finite numbers and strings");
    text.push('\n');
    text
}
