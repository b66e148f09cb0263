//! A library's table in `summary.json`: one row per glTF asset of a suite's library,
//! built from the asset's plan, and the assets left out as bad.

use serde::{Deserialize, Serialize};

use super::plan::PlanShading;

/// One library of a suite: its assets' rows, in the order they were listed (by path).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LibraryReport {
    /// The library's name in the suite.
    pub name: String,
    /// Every asset studied.
    pub assets: Vec<AssetRow>,
    /// The assets left out (the suite's `skip_bad`, or `run --skip-bad`), and why.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub skipped: Vec<SkippedAsset>,
}

/// One asset's plan, in a line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AssetRow {
    /// The file, as found from the suite's folder.
    pub asset: String,
    /// Its plan's name: the folder `plan/<plan>` and its entry in `plans`.
    pub plan: String,
    /// Objects in the asset.
    pub objects: usize,
    /// How many are lit per vertex as authored, on a subdivided mesh, on a refined mesh,
    /// and per fragment.
    pub shading: ShadingCounts,
    /// Lighting evaluations of the plan.
    pub evaluations: u64,
    /// Lighting evaluations of every object per fragment.
    pub all_phong_evaluations: u64,
    /// `evaluations / all_phong_evaluations` (absent when the asset covers no pixel).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost_ratio: Option<f64>,
    /// Whether the plan, as one image, meets the budget.
    pub meets_budget: bool,
    /// The object vertex lighting gets most wrong as authored.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub worst_object: Option<WorstObject>,
}

/// Objects of an asset by the shading its plan chose.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShadingCounts {
    /// Per vertex on the mesh as authored.
    pub gouraud: usize,
    /// Per vertex on a subdivided mesh.
    pub subdivided: usize,
    /// Per vertex on a refined mesh.
    pub refined: usize,
    /// Per fragment.
    pub phong: usize,
}

/// The object with the largest error inside highlights under per-vertex lighting as
/// authored (the first such in scene order on a tie).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorstObject {
    /// Its name in the asset.
    pub name: String,
    /// Its largest max-channel error inside a highlight, Gouraud as authored.
    pub highlight_max: f64,
    /// The shading its plan chose.
    pub chosen: PlanShading,
}

/// An asset left out of the study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkippedAsset {
    /// The file, as found from the suite's folder.
    pub asset: String,
    /// What is wrong with it, as the refusal says it.
    pub reason: String,
}
