//! `grade.json`: a user's vertex shader against the exercise's equations per vertex, and
//! its render against Phong beside the built-in Gouraud's.

use serde::{Deserialize, Serialize};

use crate::grade::PositionVerdict;
use crate::report::{Failure, Measured};
use crate::shader::ShaderLanguage;

/// Schema id of [`GradeReport`].
pub const GRADE_SCHEMA: &str = "shading-study/grade/1";

/// A graded shader.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GradeReport {
    /// Always [`GRADE_SCHEMA`].
    pub schema: String,
    /// The shader file as given.
    pub shader: String,
    /// Its language.
    pub language: ShaderLanguage,
    /// The adapter it ran on.
    pub adapter: crate::gpu::AdapterReport,
    /// Vertices of the mesh.
    pub vertices: u32,
    /// Whether its per-vertex colours are the exercise's equations within the tolerance on
    /// every probe of the verdict (the exit code also needs `position` correct).
    pub equals_exercise: bool,
    /// The verdict in words.
    pub verdict: String,
    /// How far a vertex colour may lie from the f64 equations.
    pub tolerance: GradeTolerance,
    /// Each probe scene: the shader against the exercise's equations there.
    pub probes: Vec<ProbeResult>,
    /// The smallest sets of catalogued mistakes that explain the colours on every probe of
    /// the verdict (mistake names); `[[]]` when it equals the equations, `[]` when nothing
    /// in the catalogue explains it, several where the probes cannot tell them apart.
    pub explained_by: Vec<Vec<String>>,
    /// What the diagnosis says, in words.
    pub diagnosis: String,
    /// The line of the user's file that most likely holds the mistake (the last that
    /// writes the colour); null when it equals the equations or no line is found.
    pub line: Option<usize>,
    /// `gl_Position` against the exercise's transform.
    pub position: PositionResult,
    /// Remarks that are not failures.
    pub notes: Vec<String>,
    /// The user's render and the built-in Gouraud's, each against Phong on the scene.
    pub against_phong: AgainstPhong,
}

/// The tolerance and where it comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GradeTolerance {
    /// The largest channel difference a vertex may have from the f64 equations.
    pub value: f64,
    /// The crate's own Gouraud vertex stage on this GPU against the f64 equations, on the
    /// same probes (largest channel difference).
    pub builtin_error: f64,
    /// `value` = clamp(margin × builtin_error, floor, cap).
    pub margin: f64,
    /// Its floor.
    pub floor: f64,
    /// Its cap, never passed.
    pub cap: f64,
}

/// A shader on one probe scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeResult {
    /// Its name.
    pub name: String,
    /// What it changes and what that shows.
    pub why: String,
    /// Whether the verdict is taken on it.
    pub in_verdict: bool,
    /// The largest channel difference from the f64 equations (null where a vertex is not
    /// finite and the equations' is).
    pub max_error: Option<f64>,
    /// The vertex where it is largest.
    pub worst_vertex: usize,
    /// Vertices off by more than the tolerance.
    pub vertices_over: usize,
}

/// `gl_Position`, judged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PositionResult {
    /// What it is.
    pub verdict: PositionVerdict,
    /// In words.
    pub statement: String,
    /// Largest difference from the exercise's transform, relative to each position's size
    /// (null where not finite).
    pub max_relative_error: Option<f64>,
}

/// Both renders against the per-fragment reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgainstPhong {
    /// The user's shader; its highlight verdicts use the factors of the equations that
    /// explain it (the exercise's at its vertices when nothing explains it).
    pub user: RenderJudged,
    /// The built-in Gouraud.
    pub builtin: RenderJudged,
    /// Whether the user's factors were known (the colours explained by the catalogue);
    /// otherwise its highlight verdicts are approximate, its colour errors exact.
    pub user_factors_known: bool,
    /// The largest difference between the user's render and the built-in Gouraud's, in
    /// levels of 255 over the pixels either covers.
    pub user_against_builtin_levels: f64,
}

/// One render against Phong under the budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderJudged {
    /// The numbers the budget reads.
    pub measured: Measured,
    /// Whether it meets the budget.
    pub meets_budget: bool,
    /// The criteria it breaks.
    pub failures: Vec<Failure>,
}
