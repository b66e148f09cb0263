//! `plan.json` (and each suite plan in `summary.json`): a scene of several objects
//! shaded per object, the cheapest shading that meets the budget on each object's own
//! pixels, and the plan judged as one image against all-Phong. GPU times live in
//! `timings.json` (`PlanTiming`).

use serde::{Deserialize, Serialize};

use super::budget::{Failure, Measured};
use crate::gpu::Timing;

/// The schema of `plan.json`.
pub const PLAN_SCHEMA: &str = "shading-study/plan/1";

/// Schema id of [`PlanTimingsReport`].
pub const PLAN_TIMINGS_SCHEMA: &str = "shading-study/plan-timings/1";

/// One way to shade an object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum PlanShading {
    /// Per vertex, on the mesh subdivided `subdivide` more levels than authored.
    Gouraud {
        /// Extra levels of midpoint subdivision (0: the mesh as authored).
        subdivide: u32,
    },
    /// Per vertex, on the mesh `shading-study refine` split where Gouraud failed.
    GouraudRefined,
    /// Per fragment, on the mesh as authored.
    Phong,
}

/// One option for one object, judged on that object's pixels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanOption {
    /// The shading.
    pub shading: PlanShading,
    /// Lighting evaluations: the object's vertices (Gouraud) or its covered pixels (Phong).
    pub evaluations: u64,
    /// Errors against all-Phong on the object's pixels.
    pub measured: Measured,
    /// The budget criteria it breaks.
    pub failures: Vec<Failure>,
    /// Where it meets the budget: the criterion that comes closest to its limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tightest: Option<super::Margin>,
}

/// One object's plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectPlan {
    /// Its name in the scene.
    pub name: String,
    /// What importing it changed or left out.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// Vertices as authored.
    pub vertices: u64,
    /// Pixels it covers in the reference.
    pub pixels: u64,
    /// Every option: Gouraud by level, Gouraud refined, then Phong.
    pub options: Vec<PlanOption>,
    /// The cheapest option (fewest evaluations) that meets the budget.
    pub chosen: PlanShading,
}

/// A whole image judged against all-Phong.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WholeImage {
    /// Lighting evaluations of every object, as counted for the options.
    pub evaluations: u64,
    /// Errors against all-Phong over the whole image.
    pub measured: Measured,
    /// The budget criteria it breaks.
    pub failures: Vec<Failure>,
}

/// A scene's shading plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanReport {
    /// Always [`PLAN_SCHEMA`].
    pub schema: String,
    /// The plan's name (the suite entry's, or `plan`).
    pub name: String,
    /// Every object, in scene order.
    pub objects: Vec<ObjectPlan>,
    /// The plan rendered as one image, each object with its chosen shading.
    pub plan: WholeImage,
    /// Every object Gouraud as authored.
    pub all_gouraud: WholeImage,
    /// Every object Phong: the reference, so its errors are 0.
    pub all_phong: WholeImage,
    /// With declared views, the grid of them every option was judged in (its worst view
    /// deciding); absent for a scene judged in its own view alone.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub views: Vec<String>,
    /// The sentence that answers (filled by the presentation).
    #[serde(default)]
    pub statement: String,
}

/// GPU times of a plan's three images, measured together with their repetitions
/// interleaved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanTiming {
    /// The plan's name.
    pub name: String,
    /// The plan, ms.
    pub plan_ms: Option<Timing>,
    /// All-Gouraud as authored, ms.
    pub all_gouraud_ms: Option<Timing>,
    /// All-Phong, ms.
    pub all_phong_ms: Option<Timing>,
}

/// The `plan` command's `timings.json`: what varies from run to run, apart from
/// `plan.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanTimingsReport {
    /// Always [`PLAN_TIMINGS_SCHEMA`].
    pub schema: String,
    /// The adapter the plan was timed on.
    pub adapter: crate::gpu::AdapterReport,
    /// The three images' GPU times.
    pub plan: PlanTiming,
}
