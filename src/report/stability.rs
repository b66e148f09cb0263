//! `stability.json`: the lighting function probed at the extremes against f64.

use serde::{Deserialize, Serialize};

use crate::gpu::AdapterReport;

/// Schema id of [`StabilityReport`].
pub const STABILITY_SCHEMA: &str = "shading-study/stability/1";

/// `reports/stability.json`: the measured error of each extreme case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StabilityReport {
    /// Always [`STABILITY_SCHEMA`].
    pub schema: String,
    /// The adapter the probe ran on.
    pub adapter: AdapterReport,
    /// Every case.
    pub cases: Vec<StabilityCase>,
}

/// One case of the extremes matrix.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StabilityCase {
    /// Short name.
    pub name: String,
    /// What it exercises.
    pub what: String,
    /// Number of probed inputs.
    pub inputs: u32,
    /// Largest |GPU − f64| over the inputs, of the colour channels.
    pub color_error: f64,
    /// Of the diffuse factor.
    pub diffuse_error: f64,
    /// Of the specular factor.
    pub specular_error: f64,
    /// Of n·l.
    pub n_dot_l_error: f64,
    /// The bound the test holds every error of this case to.
    pub tolerance: f64,
    /// Whether every GPU output was finite.
    pub finite: bool,
    /// finite and every error within the tolerance.
    pub passed: bool,
}
