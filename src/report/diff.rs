//! `diff.json`: the diff of a test image against a reference.

use serde::{Deserialize, Serialize};

use crate::diff::{Attribution, Compared, Coverage, Diff, DiffOptions, Highlights, Statistics};
use crate::metric::Metric;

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
    pub compared: Compared,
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
    /// The lit pools of the scene's other lights, compared as highlights are (threshold:
    /// the colour they add, [`LIGHT_POOL_THRESHOLD`](crate::diff::LIGHT_POOL_THRESHOLD));
    /// absent where the scene has none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub light_pools: Option<Highlights>,
    /// `diff --fuzzy`'s gate: the annotation, the largest difference and differing pixels
    /// measured, and the verdict; absent without `--fuzzy`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fuzzy: Option<crate::fuzzy::FuzzyResult>,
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
            compared: options.compared,
            coverage: diff.coverage,
            color: ColorError { max_channel: diff.max_channel.clone(), euclidean: diff.euclidean.clone() },
            flip: diff.flip.as_ref().map(|f| FlipSummary { mean: f.mean }),
            attribution: diff.attribution.clone(),
            highlights: diff.highlights.as_ref().map(|h| h.highlights.clone()),
            light_pools: diff.light_pools.as_ref().map(|h| h.highlights.clone()),
            fuzzy: None,
        }
    }
}

impl DiffReport {
    /// A metric's value: the max-channel colour statistics, FLIP's mean, or a highlight
    /// count, lit pools included (see [`Metric::REPORTED`]). `None` for a part the report
    /// lacks (FLIP turned off, no highlights) and for coverage mismatch, which a diff does
    /// not judge.
    pub fn metric(&self, metric: Metric) -> Option<f64> {
        let s = &self.color.max_channel;
        let combined = self.highlights.as_ref().map(|h| h.with_pools(self.light_pools.as_ref()));
        let totals = combined.as_ref().map(|c| &c.1);
        Some(match metric {
            Metric::Mean => s.mean,
            Metric::Rmse => s.rmse,
            Metric::Max => s.max,
            Metric::P50 => s.p50,
            Metric::P90 => s.p90,
            Metric::P99 => s.p99,
            Metric::P999 => s.p999,
            Metric::Flip => self.flip.as_ref()?.mean,
            Metric::HighlightMax => combined.as_ref()?.0,
            Metric::Missed => f64::from(totals?.missed),
            Metric::Attenuated => f64::from(totals?.attenuated),
            Metric::Distorted => f64::from(totals?.distorted),
            Metric::Spurious => f64::from(totals?.spurious),
            Metric::CoverageMismatch | Metric::FlipP99 => return None,
            Metric::FlipMean => self.flip.as_ref()?.mean,
        })
    }
}
