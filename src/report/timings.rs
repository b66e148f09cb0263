//! `timings.json`: what a run measured, apart from the deterministic metrics.

use serde::{Deserialize, Serialize};

use crate::report::Choice;

/// Schema id of [`TimingsReport`].
pub const TIMINGS_SCHEMA: &str = "shading-study/timings/2";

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
    /// Every sweep's answers ranked by measured GPU time (by evaluations where the adapter
    /// has no timestamps), one per series value, in summary order.
    pub answers: Vec<TimedAnswer>,
    /// Each refinement's wall time.
    pub refinements: Vec<RefineTiming>,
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
    /// `GPU time` (median of the measured passes) or `evaluations`.
    pub ranked_by: Ranking,
    /// The chosen configurations, as in [`Answer::chosen`](crate::report::Answer::chosen), with their GPU time.
    pub chosen: Vec<TimedChoice>,
    /// The answer in words, with both costs.
    pub statement: String,
}

/// What configurations are ranked by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Ranking {
    /// Lighting evaluations: deterministic.
    #[serde(rename = "evaluations")]
    Evaluations,
    /// Measured GPU time of the shipped pipelines.
    #[serde(rename = "GPU time")]
    GpuTime,
}

impl Ranking {
    /// As the reports and statements write it.
    pub fn name(self) -> &'static str {
        match self {
            Ranking::Evaluations => "evaluations",
            Ranking::GpuTime => "GPU time",
        }
    }
}

/// A configuration with both its costs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimedChoice {
    /// The configuration.
    #[serde(flatten)]
    pub choice: Choice,
    /// Median GPU time of its shipped pipeline's pass, ms; null without timestamps.
    pub gpu_time_ms: Option<f64>,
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
