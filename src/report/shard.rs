//! `shard.json`: what one shard of a study ran and found, for `merge` to combine.

use serde::{Deserialize, Serialize};

use crate::report::{StabilityReport, SummaryReport, TimingsReport};
use crate::shard::Shard;

/// `shard.json`'s schema.
pub const SHARD_SCHEMA: &str = "shading-study/shard/1";

/// One shard's results: its part of the summary and the timings (no answers: a shard
/// holds part of each sweep), and what must agree across the shards it is merged with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardReport {
    /// Always [`SHARD_SCHEMA`].
    pub schema: String,
    /// The crate version that ran it.
    pub version: String,
    /// The suite it ran.
    pub suite: SuiteIdentity,
    /// Which shard.
    pub shard: Shard,
    /// Where the shard came from: `--shard`, or the scheduler's variables.
    pub shard_from: String,
    /// The settings every shard of one study must share.
    pub settings: ShardSettings,
    /// This shard's cases, refinements and plans (no sweep answers), in suite order.
    pub summary: SummaryReport,
    /// Their timings (no finalists, no answers).
    pub timings: TimingsReport,
    /// The stability probe of the adapter it ran on.
    pub stability: StabilityReport,
}

/// A suite, by name and content.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteIdentity {
    /// As `run --suite` was given it: a built-in suite's name or a suite file.
    pub source: String,
    /// SHA-256 of the suite's text and of every scene file it reads, in hex.
    pub sha256: String,
}

/// A run's settings that change its results.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardSettings {
    /// Measured repetitions per pass.
    pub repetitions: u32,
    /// Interleaved repetitions of each finalist.
    pub finalist_repetitions: u32,
    /// τ of the highlight regions.
    pub threshold: f64,
    /// Top of the heatmaps' colour scale.
    pub heatmap_scale: f64,
    /// Whether FLIP was computed.
    pub flip: bool,
    /// Whether a library's bad assets were left out (`--skip-bad`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub skip_bad: bool,
}
