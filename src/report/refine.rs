//! `refine.json`: an adaptive refinement, judged mesh by mesh.

use serde::{Deserialize, Serialize};

use crate::report::{Budget, Failure, Measured};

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
    /// Why the loop stopped.
    pub verdict: RefineVerdict,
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
    /// The range of views the mesh was refined over, the searches for its worst view and
    /// the certificate; null for a refinement at fixed views.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<RangeReport>,
    /// The criteria and views still failing when the loop stopped short of the budget.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub still_failing: Vec<StillFailing>,
    /// Over a range, the views pictured, in the pictures' order: the worst view, then
    /// views of the starting grid (at fixed views every view is pictured, as `views`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pictured: Vec<String>,
    /// The outcome in words.
    pub statement: String,
}

impl RefineReport {
    /// The views pictured, in the pictures' order.
    pub fn pictured_views(&self) -> &[String] {
        if self.pictured.is_empty() {
            &self.views
        } else {
            &self.pictured
        }
    }
}

/// A criterion some views still break when a refinement stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StillFailing {
    /// The budget's criterion.
    pub criterion: crate::metric::Metric,
    /// The views that break it.
    pub views: Vec<String>,
}

/// A refinement over a declared range of views.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeReport {
    /// The range, as `--views` writes it (`rotation_y_deg=0:360`).
    pub range: String,
    /// The bound computed on the CPU over a dense sample of the range before the loop;
    /// absent when skipped.
    pub bound: Option<BoundReport>,
    /// Views of the dense scan for the worst view, and their image size.
    pub scan: ScanSettings,
    /// Each search for the worst view the refined views had not seen, in order.
    pub searches: Vec<ViewSearch>,
    /// The worst view found in the range, by the search or the certificate, on the refined
    /// mesh.
    pub worst: RangeView,
    /// Views drawn at random from the range, never used by the loop, judged on the refined
    /// mesh.
    pub certificate: Certificate,
}

/// The mesh split on the CPU until every triangle's error, evaluated at points of it in
/// each view of a dense sample of the range, is under a target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundReport {
    /// Views of the range's grid sampled.
    pub views: u32,
    /// Steps per edge of each triangle's barycentric grid of points.
    pub steps: u32,
    /// The target error, 0..1 (a fraction of the budget's highlight error).
    pub target: f64,
    /// Splitting rounds.
    pub rounds: u32,
    /// Vertices of the mesh the loop starts from.
    pub vertices: u32,
    /// The largest error left over the sample, 0..1.
    pub worst: f64,
    /// Whether every triangle came under the target (false: the vertex cap stopped it).
    pub converged: bool,
}

/// How the range is scanned.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScanSettings {
    /// Views on the scan's grid.
    pub views: u32,
    /// The scan's image size: the scene's divided.
    pub width: u32,
    /// The scan's image height.
    pub height: u32,
    /// The finest step of the local search at full resolution, degrees.
    pub finest_step_deg: f64,
}

/// One view of a range, judged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeView {
    /// The value of each parameter, in the range's order, degrees.
    pub point: Vec<f64>,
    /// Gouraud on the mesh there against Phong on the original mesh.
    pub judged: ViewJudged,
    /// The largest criterion's value over its limit (≤ 1 meets the budget, a count over
    /// its allowance is 1 + the excess).
    pub load: f64,
    /// The criterion of `load`.
    pub criterion: crate::metric::Metric,
}

/// A search of the range for its worst view, on the mesh refined so far.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewSearch {
    /// The mesh searched.
    pub mesh: MeshSize,
    /// Views the mesh was refined for so far.
    pub refined_views: u32,
    /// The scan's worst view, at the scan's resolution.
    pub scanned_worst: Vec<f64>,
    /// Its load at the scan's resolution.
    pub scanned_load: f64,
    /// The worst view the local searches found at full resolution.
    pub found: RangeView,
    /// Views judged at full resolution by the local search.
    pub evaluated: u32,
    /// Views found breaking the budget (the worst among them `found`), added to the
    /// refined views.
    pub added: u32,
}

/// Views drawn at random from the range (seeded), that the loop never used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Certificate {
    /// The seed of the draw (ChaCha8).
    pub seed: u64,
    /// Each view drawn, judged on the refined mesh.
    pub views: Vec<RangeView>,
    /// Whether every one meets the budget.
    pub holds: bool,
    /// Draws that failed before this one, their failing views added to the refined ones.
    pub failed_draws: u32,
}

impl Certificate {
    /// How many of its views break the budget.
    pub fn failing(&self) -> usize {
        self.views.iter().filter(|v| !v.judged.failures.is_empty()).count()
    }
}

crate::names::spelled! {
    /// Why a refinement stopped.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum RefineVerdict {
        /// `meets the budget`: every view does.
        MeetsBudget = "meets the budget",
        /// `vertex cap reached`: the next split would pass `max_vertices`.
        VertexCap = "vertex cap reached",
        /// `nothing left to split`: what fails is not on any triangle (e.g. coverage).
        NothingToSplit = "nothing left to split",
        /// `iteration limit`: the most splitting rounds were taken.
        IterationLimit = "iteration limit",
        /// `search limit`: the most searches for a worst view were made and the last still
        /// found one breaking the budget.
        SearchLimit = "search limit",
        /// `certificate failed`: views drawn at random broke the budget on every draw allowed.
        CertificateFailed = "certificate failed",
    }
}

impl RefineVerdict {}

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
