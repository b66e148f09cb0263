//! The settings of a study run.

use crate::diff::DiffOptions;
use crate::report::Budget;

/// Interleaved repetitions of each finalist unless told otherwise: with 20, the median's
/// 95 % interval runs from the 6th to the 15th fastest (10 gives the 2nd to the 9th).
pub const DEFAULT_FINALIST_REPETITIONS: u32 = 20;

/// Settings of a study run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyOptions {
    /// Diff settings.
    pub diff: DiffOptions,
    /// Top of the heatmap scale.
    pub heatmap_scale: f64,
    /// Measured repetitions per pass (after two warm-up passes).
    pub repetitions: u32,
    /// Interleaved repetitions of each finalist when more than one configuration meets
    /// the budget.
    pub finalist_repetitions: u32,
    /// The error budget of the answers.
    pub budget: Budget,
    /// Forces the Gouraud pipeline's specialization instead of the scene's: a mutation
    /// hook, so tests can show that a changed shader fails the regression check.
    pub gouraud_specialization: Option<crate::shading::Specialization>,
    /// Runs only this shard's cases (and renders the references they need); the sweeps
    /// are answered when the shards are merged.
    pub shard: Option<crate::shard::Shard>,
}

impl Default for StudyOptions {
    fn default() -> Self {
        StudyOptions {
            diff: DiffOptions::default(),
            heatmap_scale: crate::diff::DEFAULT_HEATMAP_SCALE,
            repetitions: 6,
            finalist_repetitions: DEFAULT_FINALIST_REPETITIONS,
            budget: Budget::default(),
            gouraud_specialization: None,
            shard: None,
        }
    }
}
