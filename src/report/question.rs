//! One question of an answer as the study decided it: every configuration its sentence and
//! its row of the answers table speak of, each with its cost and how it fares, so that the
//! presentation only reads.

use serde::{Deserialize, Serialize};

use crate::metric::Metric;
use crate::report::{Choice, DecidedBy, Failure};

/// A criterion that holds, and how close it comes to its limit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Margin {
    /// The budget field ([`Metric::BUDGET`]).
    pub criterion: Metric,
    /// The configuration's value.
    pub value: f64,
    /// The budget's limit (above 0).
    pub limit: f64,
}

/// A configuration as an answer names it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Weighed {
    /// The configuration.
    #[serde(flatten)]
    pub choice: Choice,
    /// Vertices of its mesh.
    pub vertices: u32,
    /// Its GPU time under the answer's statistic, ms; absent when the answer ranks by
    /// evaluations or the adapter has no timestamps.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gpu_time_ms: Option<f64>,
    /// The interval its GPU time is compared with (the statistic's, widened to run-to-run
    /// noise), ms; absent with `gpu_time_ms`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_ms: Option<[f64; 2]>,
    /// Whether it is the question's reference itself (Phong on the reference's case).
    pub reference: bool,
    /// The budget criteria it breaks; empty when it meets the budget.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub failures: Vec<Failure>,
    /// Where it meets the budget: the criterion with a limit above 0 that comes closest to
    /// it (largest value over limit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tightest: Option<Margin>,
}

/// One question of a sweep (the whole sweep, or one value where each value is its own
/// reference), decided.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DecidedQuestion {
    /// The value the question is about where each value is its own reference; null where
    /// the sweep has one reference.
    pub value: Option<f64>,
    /// Its reference, where it ran.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<Weighed>,
    /// The cheapest configuration that meets the budget; null when none does.
    pub chosen: Option<Weighed>,
    /// What decided `chosen`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub decided_by: Option<DecidedBy>,
    /// Those that cost the same as `chosen` within noise, cheapest by the tie rule first.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tied_with: Vec<Weighed>,
    /// Where GPU time decided: the cheapest of the rest, beaten beyond noise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub runner_up: Option<Weighed>,
    /// The cheapest Gouraud and the cheapest Phong configuration, whether or not they meet
    /// the budget.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cheapest_gouraud: Option<Weighed>,
    /// See `cheapest_gouraud`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cheapest_phong: Option<Weighed>,
    /// The cheapest Gouraud configuration that meets the budget.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gouraud_meeting: Option<Weighed>,
    /// The cheapest Phong configuration that meets the budget.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phong_meeting: Option<Weighed>,
    /// Where nothing meets the budget: the configuration that breaks the fewest criteria.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub closest: Option<Weighed>,
    /// The Gouraud configuration at the largest value (the finest mesh of a tessellation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub finest_gouraud: Option<Weighed>,
}
