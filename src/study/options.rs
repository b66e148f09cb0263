//! The settings of a study run.

use crate::diff::DiffOptions;
use crate::report::Budget;

/// Settings of a study run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyOptions {
    /// Diff settings.
    pub diff: DiffOptions,
    /// Top of the heatmap scale.
    pub heatmap_scale: f64,
    /// Measured repetitions per pass (after two warm-up passes).
    pub repetitions: u32,
    /// The error budget of the answers.
    pub budget: Budget,
    /// Forces the Gouraud pipeline's specialization instead of the scene's: a mutation
    /// hook, so tests can show that a changed shader fails the regression check.
    pub gouraud_specialization: Option<crate::shading::Specialization>,
}

impl Default for StudyOptions {
    fn default() -> Self {
        StudyOptions {
            diff: DiffOptions::default(),
            heatmap_scale: crate::diff::DEFAULT_HEATMAP_SCALE,
            repetitions: 10,
            budget: Budget::default(),
            gouraud_specialization: None,
        }
    }
}
