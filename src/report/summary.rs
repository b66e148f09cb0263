//! `summary.json`: a suite's metrics and answers, deterministic.

use serde::{Deserialize, Serialize};

use crate::diff::Totals;
use crate::report::{Budget, Failure, Measured, RefineReport};

/// Schema id of [`SummaryReport`].
pub const SUMMARY_SCHEMA: &str = "shading-study/summary/2";

/// A suite's metrics and answers: `summary.json`. Deterministic: timings (and the answers
/// ranked by them) live in [`TimingsReport`](crate::report::TimingsReport).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SummaryReport {
    /// Always [`SUMMARY_SCHEMA`].
    pub schema: String,
    /// The suite's name (its file stem).
    pub suite: String,
    /// The adapter the suite ran on.
    pub adapter: crate::gpu::AdapterReport,
    /// The error budget the answers use.
    pub budget: Budget,
    /// Every case, in suite order.
    pub cases: Vec<CaseSummary>,
    /// Every sweep's answer.
    pub sweeps: Vec<SweepSummary>,
    /// The suite's refinements (its `refine` list), each as its `refine.json`.
    pub refinements: Vec<RefineReport>,
    /// Every plan of the suite, in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub plans: Vec<super::PlanReport>,
    /// Every library of the suite: one row per asset, from its plan in `plans`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub libraries: Vec<super::LibraryReport>,
}

/// One case: where it sits in its suite and what came of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "CaseFields", try_from = "CaseFields")]
pub struct CaseSummary {
    /// Case id, also its folder under the output folder.
    pub id: String,
    /// Its sweep.
    pub sweep: String,
    /// Dotted path of the swept parameter, if any.
    pub parameter: Option<String>,
    /// Its value.
    pub value: Option<f64>,
    /// Dotted path of the series parameter, if any.
    pub series_parameter: Option<String>,
    /// Its value.
    pub series_value: Option<f64>,
    /// Its numbers, or why it failed.
    pub outcome: CaseOutcome,
}

/// What came of a case.
#[derive(Debug, Clone, PartialEq)]
pub enum CaseOutcome {
    /// It ran: its numbers.
    Ran(Box<CaseMetrics>),
    /// It failed, for this reason.
    Failed(String),
}

impl CaseSummary {
    /// The case's numbers; `None` when it failed.
    pub fn result(&self) -> Option<&CaseMetrics> {
        match &self.outcome {
            CaseOutcome::Ran(metrics) => Some(metrics),
            CaseOutcome::Failed(_) => None,
        }
    }

    /// The case's numbers to change (a test planting a regression); `None` when it failed.
    pub fn result_mut(&mut self) -> Option<&mut CaseMetrics> {
        match &mut self.outcome {
            CaseOutcome::Ran(metrics) => Some(metrics),
            CaseOutcome::Failed(_) => None,
        }
    }

    /// Why the case failed; `None` when it ran.
    pub fn error(&self) -> Option<&str> {
        match &self.outcome {
            CaseOutcome::Ran(_) => None,
            CaseOutcome::Failed(error) => Some(error),
        }
    }

    /// Whether it ran.
    pub fn ran(&self) -> bool {
        matches!(self.outcome, CaseOutcome::Ran(_))
    }
}

impl CaseOutcome {
    /// `ok` or `failed`, as `summary.json` writes it.
    pub fn status(&self) -> &'static str {
        match self {
            CaseOutcome::Ran(_) => "ok",
            CaseOutcome::Failed(_) => "failed",
        }
    }
}

/// `ok` or `failed`, as `summary.json` writes a case's outcome.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
enum CaseStatus {
    Ok,
    Failed,
}

/// A case as `summary.json` spells it: the outcome as three fields (status, error,
/// result), one of the last two null.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CaseFields {
    id: String,
    sweep: String,
    parameter: Option<String>,
    value: Option<f64>,
    series_parameter: Option<String>,
    series_value: Option<f64>,
    status: CaseStatus,
    error: Option<String>,
    result: Option<CaseMetrics>,
}

impl From<CaseSummary> for CaseFields {
    fn from(c: CaseSummary) -> CaseFields {
        let (status, error, result) = match c.outcome {
            CaseOutcome::Ran(metrics) => (CaseStatus::Ok, None, Some(*metrics)),
            CaseOutcome::Failed(error) => (CaseStatus::Failed, Some(error), None),
        };
        CaseFields {
            id: c.id,
            sweep: c.sweep,
            parameter: c.parameter,
            value: c.value,
            series_parameter: c.series_parameter,
            series_value: c.series_value,
            status,
            error,
            result,
        }
    }
}

impl TryFrom<CaseFields> for CaseSummary {
    type Error = String;

    fn try_from(c: CaseFields) -> Result<CaseSummary, String> {
        let outcome = match (c.status, c.error, c.result) {
            (CaseStatus::Ok, None, Some(metrics)) => CaseOutcome::Ran(Box::new(metrics)),
            (CaseStatus::Failed, Some(error), None) => CaseOutcome::Failed(error),
            (CaseStatus::Ok, ..) => return Err(format!("case {}: status `ok` needs a result and no error", c.id)),
            (CaseStatus::Failed, ..) => {
                return Err(format!("case {}: status `failed` needs an error and no result", c.id))
            }
        };
        Ok(CaseSummary {
            id: c.id,
            sweep: c.sweep,
            parameter: c.parameter,
            value: c.value,
            series_parameter: c.series_parameter,
            series_value: c.series_value,
            outcome,
        })
    }
}

/// The numbers of a case that ran.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseMetrics {
    /// Vertices of the mesh.
    pub vertices: u32,
    /// Triangles of the mesh.
    pub triangles: u32,
    /// Triangles with zero area.
    pub degenerate_triangles: u32,
    /// Mean angle between the unit normals at the two ends of each edge, in degrees: how
    /// far apart per-vertex lighting samples the normal field.
    pub edge_angle_deg: f64,
    /// Pixels the object covers.
    pub covered_pixels: u64,
    /// Pixels where Gouraud and Phong differ by at least one level of 255 in some channel
    /// (rounded): what a reftest's fuzzy pixel count reads. Absent in older summaries.
    #[serde(default)]
    pub differing_pixels: u64,
    /// The terms the pipelines evaluate.
    pub specialization: crate::shading::Specialization,
    /// Gouraud's max-channel error against Phong on the same mesh (the shading-only
    /// error, what the case's heatmap shows): p99.
    pub p99: f64,
    /// RMSE.
    pub rmse: f64,
    /// Mean.
    pub mean: f64,
    /// Maximum.
    pub max: f64,
    /// Largest error inside any of Phong's highlight regions.
    pub highlight_max: f64,
    /// Mean FLIP; null with FLIP off.
    pub flip: Option<f64>,
    /// Highlight verdict totals.
    pub highlights: Totals,
    /// Fraction of the squared error the specular term explains.
    pub specular_share: Option<f64>,
    /// Lighting evaluations per model.
    pub evaluations: Evaluations,
    /// Both models against the sweep's reference: what the answer is judged on.
    pub against_reference: AgainstReference,
    /// A scene of several objects: Gouraud against Phong on each object's own pixels.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub objects: Vec<ObjectMetrics>,
}

/// One object of a case, judged on the pixels it covers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectMetrics {
    /// Its name in the scene.
    pub name: String,
    /// What importing it changed or left out (flat shading, textures not sampled).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// Pixels it covers.
    pub pixels: u64,
    /// RMSE of the max-channel error on those pixels.
    pub rmse: f64,
    /// Mean of the max-channel error on those pixels.
    pub mean: f64,
    /// Gouraud against Phong on those pixels.
    pub gouraud: Measured,
    /// The budget criteria Gouraud breaks there.
    pub failures: Vec<Failure>,
}

/// Both models of a case measured against the reference of its sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgainstReference {
    /// Id of the case whose Phong frame is the reference (this case itself where every
    /// value of the sweep is its own reference).
    pub reference: String,
    /// Gouraud on this case's mesh.
    pub gouraud: Measured,
    /// Phong on this case's mesh.
    pub phong: Measured,
    /// A scene of several objects against another case's reference: both models on each
    /// object's pixels (each frame's own object ids; a pixel another object takes is
    /// coverage mismatch).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub objects: Vec<ObjectAgainst>,
    /// The suite's own models (users' vertex shaders), each judged as Gouraud is, in name
    /// order; a case of several objects has none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub models: Vec<ModelAgainst>,
}

/// A suite's own model (a user's vertex shader) on one case against its reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelAgainst {
    /// The model's name in the suite.
    pub name: String,
    /// Its render against the reference; its highlight verdicts use the exercise's
    /// factors at its vertices (the shader's own are not known; `grade` judges those).
    pub measured: Measured,
    /// Its lighting evaluations: vertex shader invocations of its pass where the adapter
    /// counts them, else the mesh's vertices (as Gouraud's lower bound).
    pub evaluations: u64,
}

/// Where a suite's own model first meets the budget in a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelRequired {
    /// The model's name in the suite.
    pub name: String,
    /// The smallest value at which it meets the budget; null when it meets it nowhere.
    pub required: Option<f64>,
    /// Every case where it meets the budget.
    pub meets_budget: Vec<String>,
}

/// One object of a case against the sweep's reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectAgainst {
    /// Its name in the scene.
    pub name: String,
    /// Gouraud on this case's mesh, on the object's pixels.
    pub gouraud: Measured,
    /// Phong on this case's mesh, on the object's pixels.
    pub phong: Measured,
}

/// Lighting evaluations of both models.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Evaluations {
    /// Gouraud: vertex shader invocations.
    pub gouraud: u64,
    /// Phong: fragment shader invocations.
    pub phong: u64,
    /// `pipeline statistics`, or `lower bound` (vertices and covered pixels) where the
    /// adapter cannot count invocations.
    pub source: EvaluationSource,
}

crate::names::spelled! {
    /// Where a count of lighting evaluations comes from.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum EvaluationSource {
        /// The adapter counted shader invocations.
        PipelineStatistics = "pipeline statistics",
        /// Vertices and covered pixels, where the adapter cannot count: helper lanes and
        /// overdraw make the real counts higher.
        LowerBound = "lower bound",
    }
}

/// One sweep's answer, per series value when it has a series.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSummary {
    /// Sweep name.
    pub name: String,
    /// Dotted path of the swept parameter.
    pub parameter: Option<String>,
    /// Whether each series has one reference or each value is its own.
    pub reference_per: ReferencePer,
    /// The reference value of a `sweep` reference; null for `value`.
    pub reference_value: Option<f64>,
    /// The answers: one, or one per series value.
    pub answers: Vec<SeriesAnswer>,
}

/// Where a sweep's references come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReferencePer {
    /// `sweep`: the parameter changes the mesh, not what the scene looks like, and each
    /// series has one reference, Phong at the reference value.
    Sweep,
    /// `value`: the parameter changes what the scene looks like, and Phong at each value is
    /// that value's reference.
    Value,
}

/// An answer for one series of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeriesAnswer {
    /// The series value (null without a series).
    pub series_value: Option<f64>,
    /// The answer.
    #[serde(flatten)]
    pub answer: Answer,
}

/// A configuration: a model at a case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Choice {
    /// Case id.
    pub case: String,
    /// The swept parameter's value there (null for a single case).
    pub value: Option<f64>,
    /// `gouraud` or `phong`.
    pub model: crate::shading::ShadingModel,
    /// Its lighting evaluations.
    pub evaluations: u64,
}

/// A configuration judged against its reference under the budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Judged {
    /// The configuration.
    #[serde(flatten)]
    pub choice: Choice,
    /// Id of the case whose Phong frame it is measured against.
    pub reference: String,
    /// Whether every criterion of the budget holds.
    pub meets_budget: bool,
    /// The criteria it breaks, and by how much; empty when it meets the budget.
    pub failures: Vec<Failure>,
}

/// What a sweep (or one series of it) requires, ranked by lighting evaluations (the
/// deterministic cost; [`TimedAnswer`](crate::report::TimedAnswer) ranks the same configurations by GPU time).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Answer {
    /// Every configuration, Gouraud and Phong at every value, judged.
    pub configurations: Vec<Judged>,
    /// The smallest value at which Gouraud meets the budget (for a tessellation sweep, the
    /// coarsest mesh per-vertex lighting needs); null when it meets it nowhere.
    pub gouraud_required: Option<f64>,
    /// The suite's own models, as `gouraud_required` (empty without models).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub models_required: Vec<ModelRequired>,
    /// The cheapest configuration that meets the budget: one per sweep with one
    /// reference, one per value where each value is its own reference. Empty when nothing
    /// meets it.
    pub chosen: Vec<Choice>,
    /// Every question decided, with the configurations its words speak of (ranked by
    /// evaluations); absent in summaries written before it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub questions: Vec<super::DecidedQuestion>,
    /// The answer in words.
    pub statement: String,
}
