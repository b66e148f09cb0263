//! Report structs (schema-versioned) and the pure function that serializes them.

use serde::{Deserialize, Serialize};

use crate::diff::{Attribution, Coverage, Diff, DiffOptions, Highlights, Statistics, Totals};

/// Schema id of [`DiffReport`]; bump the number on any incompatible change.
pub const DIFF_SCHEMA: &str = "shading-study/diff/2";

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
    /// Which pixels are compared: `either` frame covers them, or `both` do.
    pub compared: String,
    /// Pixels each frame covers and pixels only one covers.
    pub coverage: Coverage,
    /// Colour error on displayed values (clamped to 0..1), over the compared pixels.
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
            compared: match options.compared {
                crate::diff::Compared::Either => "either",
                crate::diff::Compared::Both => "both",
            }
            .to_owned(),
            coverage: diff.coverage,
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
pub const METRICS: [&str; 13] = [
    "mean",
    "rmse",
    "max",
    "p50",
    "p90",
    "p99",
    "p999",
    "flip",
    "highlight_max",
    "missed",
    "attenuated",
    "distorted",
    "spurious",
];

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
            "highlight_max" => self.highlights.as_ref()?.max_error,
            "missed" => f64::from(totals?.missed),
            "attenuated" => f64::from(totals?.attenuated),
            "distorted" => f64::from(totals?.distorted),
            "spurious" => f64::from(totals?.spurious),
            _ => return None,
        })
    }
}

/// Schema id of [`SummaryReport`].
pub const SUMMARY_SCHEMA: &str = "shading-study/summary/2";
/// Schema id of [`TimingsReport`].
pub const TIMINGS_SCHEMA: &str = "shading-study/timings/2";

/// The error a configuration may have against its reference to count as good enough.
/// Every criterion must hold.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Budget {
    /// Largest accepted p99 of the max-channel colour error over the compared pixels
    /// (default 2/255).
    pub p99: f64,
    /// Largest accepted max-channel error at any pixel of any reference highlight region
    /// (default 8/255): p99 over the whole object cannot see a highlight that covers under
    /// 1 % of it.
    pub highlight_max: f64,
    /// Largest accepted number of missed highlights (default 0).
    pub missed: u32,
    /// Largest accepted number of attenuated highlights (default 0).
    pub attenuated: u32,
    /// Largest accepted number of distorted highlights (default 0).
    pub distorted: u32,
    /// Largest accepted number of spurious highlights (default 0).
    pub spurious: u32,
    /// Largest accepted fraction of the reference's covered pixels that only one of the
    /// two frames covers (default 0.005): a coarser mesh's silhouette.
    pub coverage_mismatch: f64,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            p99: 2.0 / 255.0,
            highlight_max: 8.0 / 255.0,
            missed: 0,
            attenuated: 0,
            distorted: 0,
            spurious: 0,
            coverage_mismatch: 0.005,
        }
    }
}

/// A configuration's error against its reference: what the budget reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Measured {
    /// p99 of the max-channel colour error over the pixels both cover.
    pub p99: f64,
    /// Its maximum.
    pub max: f64,
    /// Largest max-channel error inside any reference highlight region.
    pub highlight_max: f64,
    /// Pixels only one of the two covers, as a fraction of the reference's covered pixels.
    pub coverage_mismatch: f64,
    /// Highlight verdicts against the reference's highlights.
    pub highlights: Totals,
}

impl Measured {
    /// A configuration measured against itself.
    pub fn exact() -> Measured {
        Measured { p99: 0.0, max: 0.0, highlight_max: 0.0, coverage_mismatch: 0.0, highlights: Totals::default() }
    }

    /// The numbers of a diff against the reference (`test` being the configuration).
    pub fn of(diff: &Diff) -> Measured {
        let highlights = diff.highlights.as_ref().map(|h| &h.highlights);
        Measured {
            p99: diff.max_channel.p99,
            max: diff.max_channel.max,
            highlight_max: highlights.map_or(0.0, |h| h.max_error),
            coverage_mismatch: diff.coverage.mismatch_fraction(),
            highlights: highlights.map(|h| h.totals.clone()).unwrap_or_default(),
        }
    }
}

/// A criterion of the budget that a configuration breaks, and by how much.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Failure {
    /// The [`Budget`] field: `p99`, `highlight_max`, `missed`, `attenuated`, `distorted`,
    /// `spurious` or `coverage_mismatch`.
    pub criterion: String,
    /// The configuration's value.
    pub value: f64,
    /// The budget's limit.
    pub limit: f64,
    /// `value − limit`: by how much it fails.
    pub excess: f64,
}

/// A suite's metrics and answers: `summary.json`. Deterministic: timings (and the answers
/// ranked by them) live in [`TimingsReport`].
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
    /// Mean angle between the unit normals at the two ends of each edge, in degrees: how
    /// far apart per-vertex lighting samples the normal field.
    pub edge_angle_deg: f64,
    /// Pixels the object covers.
    pub covered_pixels: u64,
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
/// deterministic cost; [`TimedAnswer`] ranks the same configurations by GPU time).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Answer {
    /// Every configuration, Gouraud and Phong at every value, judged.
    pub configurations: Vec<Judged>,
    /// The smallest value at which Gouraud meets the budget (for a tessellation sweep, the
    /// coarsest mesh per-vertex lighting needs); null when it meets it nowhere.
    pub gouraud_required: Option<f64>,
    /// The cheapest configuration that meets the budget: one per sweep with one
    /// reference, one per value where each value is its own reference. Empty when nothing
    /// meets it.
    pub chosen: Vec<Choice>,
    /// The answer in words.
    pub statement: String,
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
    /// `gpu time` (median of the measured passes) or `evaluations`.
    pub ranked_by: String,
    /// The chosen configurations, as in [`Answer::chosen`], with their GPU time.
    pub chosen: Vec<TimedChoice>,
    /// The answer in words, with both costs.
    pub statement: String,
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

/// Schema id of [`RefineReport`].
pub const REFINE_SCHEMA: &str = "shading-study/refine/1";

/// An adaptive refinement: `refine.json`. Deterministic: its wall time is written apart.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefineReport {
    /// Always [`REFINE_SCHEMA`].
    pub schema: String,
    /// Its name: the folder under `refine/` of a suite run, `refine` for the command.
    pub name: String,
    /// What was refined: the scene file, or the suite and sweep.
    pub source: String,
    /// The adapter.
    pub adapter: crate::gpu::AdapterReport,
    /// The budget every view must meet.
    pub budget: Budget,
    /// The most vertices the refined mesh may have.
    pub max_vertices: u32,
    /// The views the mesh is refined for (case ids of a sweep, or `scene`); each is judged
    /// against Phong on the original mesh in that view.
    pub views: Vec<String>,
    /// The mesh as given.
    pub original: MeshSize,
    /// Every mesh judged, the original first.
    pub iterations: Vec<RefineIteration>,
    /// `meets the budget`, `vertex cap reached` (the next split would pass
    /// `max_vertices`), `nothing left to split` (what fails is not on any triangle, e.g.
    /// coverage) or `iteration limit`.
    pub verdict: String,
    /// Whether the refined mesh meets the budget in every view.
    pub meets_budget: bool,
    /// The refined mesh: the last one judged.
    pub refined: MeshSize,
    /// Uniform subdivision of the same mesh under the same budget, from 0 levels up to the
    /// first that meets it (or the most tried).
    pub uniform: Vec<UniformLevel>,
    /// The coarsest uniform subdivision that meets the budget; null when none tried does.
    pub uniform_meeting: Option<u32>,
    /// The refined mesh's vertices over those of the coarsest uniform subdivision that
    /// meets the budget (or of the finest tried).
    pub vertex_ratio: f64,
    /// The outcome in words.
    pub statement: String,
}

/// One mesh a refinement judged, adaptive or uniform: its label, size, whether it meets
/// the budget, and each view's verdict.
pub struct JudgedMesh<'a> {
    /// `adaptive, round k` or `uniform, subdivide k`.
    pub label: String,
    /// Its size.
    pub mesh: MeshSize,
    /// Whether every view meets the budget.
    pub meets_budget: bool,
    /// Each view's verdict.
    pub views: &'a [ViewJudged],
}

impl RefineReport {
    /// Every mesh judged: the adaptive rounds, then the uniform levels.
    pub fn meshes(&self) -> Vec<JudgedMesh<'_>> {
        let adaptive = self.iterations.iter().map(|i| JudgedMesh {
            label: format!("adaptive, round {}", i.iteration),
            mesh: i.mesh,
            meets_budget: i.meets_budget,
            views: &i.views,
        });
        let uniform = self.uniform.iter().map(|u| JudgedMesh {
            label: format!("uniform, subdivide {}", u.subdivide),
            mesh: u.mesh,
            meets_budget: u.meets_budget,
            views: &u.views,
        });
        adaptive.chain(uniform).collect()
    }
}

/// A mesh's size.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSize {
    /// Vertices.
    pub vertices: u32,
    /// Triangles.
    pub triangles: u32,
}

/// One mesh of a refinement, judged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefineIteration {
    /// 0 for the original mesh.
    pub iteration: u32,
    /// Its size.
    pub mesh: MeshSize,
    /// Gouraud on it in each view, against the view's reference.
    pub views: Vec<ViewJudged>,
    /// Whether every view meets the budget.
    pub meets_budget: bool,
    /// Triangles drawing a pixel that breaks the budget, marked for splitting (0 on the
    /// last iteration).
    pub marked: u32,
}

/// Gouraud in one view, judged against its reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewJudged {
    /// The view's name.
    pub view: String,
    /// The error against the reference.
    pub measured: Measured,
    /// The criteria it breaks; empty when it meets the budget.
    pub failures: Vec<Failure>,
}

/// One level of uniform subdivision, judged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UniformLevel {
    /// Subdivision levels.
    pub subdivide: u32,
    /// Its size.
    pub mesh: MeshSize,
    /// Gouraud on it in each view.
    pub views: Vec<ViewJudged>,
    /// Whether every view meets the budget.
    pub meets_budget: bool,
}
