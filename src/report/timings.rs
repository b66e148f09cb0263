//! `timings.json`: what a run measured, apart from the deterministic metrics.

use serde::{Deserialize, Serialize};

use crate::gpu::{Statistic, Timing};
use crate::report::Choice;
use crate::shading::ShadingModel;

/// Schema id of [`TimingsReport`].
pub const TIMINGS_SCHEMA: &str = "shading-study/timings/4";

/// A suite's timings: `timings.json`, apart from the deterministic metrics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimingsReport {
    /// Always [`TIMINGS_SCHEMA`].
    pub schema: String,
    /// The adapter.
    pub adapter: crate::gpu::AdapterReport,
    /// Wall time of the whole suite, ms.
    pub wall_ms: f64,
    /// Stage totals over all cases, ms (stages of different cases overlap in time).
    pub stages: Stages,
    /// Per case.
    pub cases: Vec<CaseTimings>,
    /// The configurations measured again, their repetitions interleaved, because more than
    /// one meets the budget: per question, in summary order.
    pub finalists: Vec<FinalistRound>,
    /// Every sweep's answers ranked by measured GPU time (by evaluations where the adapter
    /// has no timestamps), one per series value, in summary order.
    pub answers: Vec<TimedAnswer>,
    /// Each refinement's wall time.
    pub refinements: Vec<RefineTiming>,
    /// Every plan's GPU times.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub plans: Vec<super::PlanTiming>,
    /// The suite's own models' shipped passes, per case and model.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub models: Vec<ModelTiming>,
    /// Where `merge` combined shards: how many, and how the answers were ranked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub merged: Option<MergedShards>,
}

/// What `merge` combined, and why its answers rank as they do.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MergedShards {
    /// The number of shards.
    pub shards: u32,
    /// Whether `merge --measure` measured the finalists again on its own machine (the
    /// answers then rank by GPU time); otherwise the answers rank by evaluations, as GPU
    /// times measured on different machines do not compare.
    pub finalists_measured: bool,
}

/// A suite's own model's shipped pass (colour into one 8-bit target, as Gouraud's) on one
/// case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelTiming {
    /// Case id.
    pub case: String,
    /// The model's name in the suite.
    pub model: String,
    /// GPU time over the repetitions; null without timestamps.
    pub gpu_time_ms: Option<Timing>,
}

/// How long a refinement took.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefineTiming {
    /// The refinement's name (or `refine` for the command).
    pub name: String,
    /// The adaptive loop, from the first render to the refined mesh's pictures, ms.
    pub refine_ms: f64,
    /// The uniform subdivisions it is compared with, ms.
    pub uniform_ms: f64,
    /// Meshes judged, the original included.
    pub iterations: u32,
}

/// A sweep's (or series') answer ranked by what the shipped pipelines cost: the answer the
/// study states.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimedAnswer {
    /// Sweep name.
    pub sweep: String,
    /// The series value (null without a series).
    pub series_value: Option<f64>,
    /// `GPU time` or `evaluations` (where a configuration has no GPU time).
    pub ranked_by: Ranking,
    /// The statistic of the repetitions GPU time is ranked by.
    pub statistic: Statistic,
    /// The chosen configurations, as in [`Answer::chosen`](crate::report::Answer::chosen), with their GPU time
    /// and what decided them.
    pub chosen: Vec<TimedChoice>,
    /// Every question decided, with the configurations its words and its row of the
    /// answers table speak of.
    pub questions: Vec<super::DecidedQuestion>,
    /// The answer in words, with both costs.
    pub statement: String,
}

/// The configurations of one question that meet the budget and that the first
/// measurement does not already show to be far slower, measured again together.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FinalistRound {
    /// Sweep name.
    pub sweep: String,
    /// The series value (null without a series).
    pub series_value: Option<f64>,
    /// The question's parameter value where each value is its own reference; null where the
    /// sweep has one reference.
    pub value: Option<f64>,
    /// Interleaved repetitions of each finalist.
    pub rounds: u32,
    /// The finalists.
    pub passes: Vec<FinalistPass>,
    /// Which finalist (index into `passes`) ran at each measured position, in the order of
    /// the GPU's begin timestamps: 0 1 2 0 1 2 … when interleaved as intended.
    pub order: Vec<u32>,
    /// Why the round has no measurement (the first measurement then decides); null when
    /// it has one.
    pub error: Option<String>,
}

/// A finalist's pass, measured in its round.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FinalistPass {
    /// Case id.
    pub case: String,
    /// The model.
    pub model: ShadingModel,
    /// GPU time over the round's repetitions, ms; null without timestamps or a measurement.
    pub gpu_time_ms: Option<Timing>,
}

crate::names::spelled! {
    /// What decided an answer's chosen configuration.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum DecidedBy {
        /// It is the only configuration that meets the budget.
        Budget = "budget",
        /// Its GPU time is below every other's beyond their noise.
        GpuTime = "GPU time",
        /// Others cost the same within noise; it has the fewest lighting evaluations.
        TieEvaluations = "tie: fewer evaluations",
        /// Others cost the same within noise and as many evaluations; it has the fewest vertices.
        TieVertices = "tie: fewer vertices",
        /// Others cost the same in time, evaluations and vertices; it comes first in the suite.
        TieOrder = "tie: suite order",
        /// Ranked by lighting evaluations (a configuration has no GPU time).
        Evaluations = "evaluations",
    }
}

impl DecidedBy {
    /// Whether a tie rule decided.
    pub fn is_tie(self) -> bool {
        matches!(self, DecidedBy::TieEvaluations | DecidedBy::TieVertices | DecidedBy::TieOrder)
    }
}

crate::names::spelled! {
    /// What configurations are ranked by.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Ranking {
        /// Lighting evaluations: deterministic.
        Evaluations = "evaluations",
        /// Measured GPU time of the shipped pipelines.
        GpuTime = "GPU time",
    }
}

impl Ranking {}

/// A chosen configuration with both its costs and what decided it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimedChoice {
    /// The configuration.
    #[serde(flatten)]
    pub choice: Choice,
    /// GPU time of its shipped pipeline's pass, ms (from its finalists' round where it had
    /// one); null without timestamps.
    pub gpu_time_ms: Option<Timing>,
    /// What decided it.
    pub decided_by: DecidedBy,
    /// The configurations that cost the same within noise (empty unless a tie rule decided).
    pub tied_with: Vec<TiedChoice>,
}

/// A configuration tied with the chosen one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TiedChoice {
    /// Case id.
    pub case: String,
    /// The model.
    pub model: ShadingModel,
    /// Its GPU time, ms.
    pub gpu_time_ms: Option<Timing>,
}

/// Time per stage, ms.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stages {
    /// Loading the scene and building the mesh.
    pub load_ms: f64,
    /// Uploading the scene and drawing both models, up to the draws' completion.
    pub render_ms: f64,
    /// Reading both models' targets back into frames.
    pub readback_ms: f64,
    /// The measured repetitions (timestamps and statistics).
    pub measure_ms: f64,
    /// The diff.
    pub diff_ms: f64,
    /// Drawing the heatmap, overlay and composite.
    pub images_ms: f64,
    /// Encoding and writing the files.
    pub write_ms: f64,
}

impl Stages {
    /// Stage totals over `cases`.
    pub fn total<'a>(cases: impl IntoIterator<Item = &'a CaseTimings>) -> Stages {
        let mut stages = Stages::default();
        for t in cases {
            stages.load_ms += t.stages.load_ms;
            stages.render_ms += t.stages.render_ms;
            stages.readback_ms += t.stages.readback_ms;
            stages.measure_ms += t.stages.measure_ms;
            stages.diff_ms += t.stages.diff_ms;
            stages.images_ms += t.stages.images_ms;
            stages.write_ms += t.stages.write_ms;
        }
        stages
    }
}

/// One case's timings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseTimings {
    /// Case id.
    pub id: String,
    /// CPU wall time of the case, from loading to its last file, ms.
    pub wall_ms: f64,
    /// Its stages.
    pub stages: Stages,
    /// Measured cost of each model's pass (Gouraud, Phong); empty when the case failed.
    pub passes: Vec<crate::gpu::PassCost>,
}
