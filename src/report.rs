//! Report structs (schema-versioned) and the pure function that serializes them.

use serde::{Deserialize, Serialize};

use crate::diff::{Attribution, Diff, DiffOptions, Highlights, Statistics};

/// Schema id of [`DiffReport`]; bump the number on any incompatible change.
pub const DIFF_SCHEMA: &str = "shading-study/diff/1";

/// The diff of a test image against a reference: `diff.json`. Every field is documented
/// in `docs/report-format.md`; colours and errors are in 0..1 of full scale.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiffReport {
    /// Always [`DIFF_SCHEMA`].
    pub schema: String,
    /// What the reference is: a model name (`phong`) or a file path.
    pub reference: String,
    /// What the test is: a model name (`gouraud`) or a file path.
    pub test: String,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// The settings the numbers depend on.
    pub settings: DiffSettings,
    /// Colour error on displayed values (clamped to 0..1).
    pub color: ColorError,
    /// FLIP, the perceptual companion metric; null when not computed (`run --no-flip`, or
    /// `diff` without `--flip`).
    pub flip: Option<FlipSummary>,
    /// Error per lighting term; null when the inputs have no terms (plain images).
    pub attribution: Option<Attribution>,
    /// Highlight comparison; null when the inputs have no terms (plain images).
    pub highlights: Option<Highlights>,
}

/// Settings of a diff.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiffSettings {
    /// τ, the specular factor at and above which a pixel is highlighted.
    pub threshold: f64,
    /// FLIP's viewing condition in pixels per degree of visual angle (recorded even when
    /// FLIP is off).
    pub pixels_per_degree: f64,
    /// Top of the heatmap's colour scale (errors at or above it show as the top colour).
    pub heatmap_scale: f64,
}

/// Statistics of the per-pixel colour error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ColorError {
    /// e = max over R, G, B of |test − reference|: the headline error.
    pub max_channel: Statistics,
    /// ‖test − reference‖ over R, G, B (0..√3).
    pub euclidean: Statistics,
}

/// FLIP summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlipSummary {
    /// Mean FLIP error (0..1) over the compared pixels, LDR FLIP on the 8-bit images.
    pub mean: f64,
}

impl DiffReport {
    /// The report of a diff; `reference` and `test` say what was compared.
    pub fn new(diff: &Diff, reference: &str, test: &str, options: &DiffOptions, heatmap_scale: f64) -> DiffReport {
        DiffReport {
            schema: DIFF_SCHEMA.to_owned(),
            reference: reference.to_owned(),
            test: test.to_owned(),
            width: diff.error.width,
            height: diff.error.height,
            settings: DiffSettings {
                threshold: options.threshold,
                pixels_per_degree: options.pixels_per_degree,
                heatmap_scale,
            },
            color: ColorError { max_channel: diff.max_channel.clone(), euclidean: diff.euclidean.clone() },
            flip: diff.flip.as_ref().map(|f| FlipSummary { mean: f.mean }),
            attribution: diff.attribution.clone(),
            highlights: diff.highlights.as_ref().map(|h| h.highlights.clone()),
        }
    }
}

/// Pretty JSON with a trailing newline: the same report always gives the same bytes.
pub fn to_json<T: Serialize>(report: &T) -> String {
    let mut text = serde_json::to_string_pretty(report).expect("reports contain only finite numbers and strings");
    text.push('\n');
    text
}

/// The metrics `--fail-above` and regression checks read off a [`DiffReport`], by name.
pub const METRICS: [&str; 11] =
    ["mean", "rmse", "max", "p50", "p90", "p99", "p999", "flip", "missed", "attenuated", "spurious"];

impl DiffReport {
    /// A metric by name (see [`METRICS`]): the max-channel colour statistics, FLIP's mean,
    /// or a highlight count. `None` for an unknown name, or for a part the report lacks
    /// (FLIP turned off, no highlights).
    pub fn metric(&self, name: &str) -> Option<f64> {
        let s = &self.color.max_channel;
        let totals = self.highlights.as_ref().map(|h| &h.totals);
        Some(match name {
            "mean" => s.mean,
            "rmse" => s.rmse,
            "max" => s.max,
            "p50" => s.p50,
            "p90" => s.p90,
            "p99" => s.p99,
            "p999" => s.p999,
            "flip" => self.flip.as_ref()?.mean,
            "missed" => f64::from(totals?.missed),
            "attenuated" => f64::from(totals?.attenuated),
            "spurious" => f64::from(totals?.spurious),
            _ => return None,
        })
    }
}

/// Schema id of [`SummaryReport`].
pub const SUMMARY_SCHEMA: &str = "shading-study/summary/1";
/// Schema id of [`TimingsReport`].
pub const TIMINGS_SCHEMA: &str = "shading-study/timings/1";

/// A suite's metrics and answers: `summary.json`. Deterministic: timings live in
/// [`TimingsReport`].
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
    pub budget: crate::study::Budget,
    /// Every case, in suite order.
    pub cases: Vec<CaseSummary>,
    /// Every sweep's answer.
    pub sweeps: Vec<SweepSummary>,
}

/// One case's metrics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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
    /// `ok` or `failed`.
    pub status: String,
    /// Why the case failed.
    pub error: Option<String>,
    /// The case's numbers; null when it failed.
    pub result: Option<CaseMetrics>,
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
    /// Pixels the object covers.
    pub covered_pixels: u64,
    /// The terms the pipelines evaluate.
    pub specialization: crate::shading::Specialization,
    /// Gouraud's max-channel error against Phong: p99.
    pub p99: f64,
    /// RMSE.
    pub rmse: f64,
    /// Mean.
    pub mean: f64,
    /// Maximum.
    pub max: f64,
    /// Mean FLIP; null with FLIP off.
    pub flip: Option<f64>,
    /// Highlight verdict totals.
    pub highlights: crate::diff::Totals,
    /// Fraction of the squared error the specular term explains.
    pub specular_share: Option<f64>,
    /// Lighting evaluations per model.
    pub evaluations: Evaluations,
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
    pub source: String,
}

/// One sweep's answer, per series value when it has a series.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSummary {
    /// Sweep name.
    pub name: String,
    /// Dotted path of the swept parameter.
    pub parameter: Option<String>,
    /// The answers: one, or one per series value.
    pub answers: Vec<SeriesAnswer>,
}

/// An answer for one series of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeriesAnswer {
    /// The series value (null without a series).
    pub series_value: Option<f64>,
    /// The answer.
    #[serde(flatten)]
    pub answer: crate::study::Answer,
}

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
