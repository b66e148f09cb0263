//! The study: suites of sweeps declared in data, each case rendered both ways, measured
//! and diffed, and the trade between error and cost answered per sweep.

mod answer;
mod case;
mod finalists;
mod law;
mod library;
mod models;
mod observer;
mod options;
mod plan;
mod refine;
mod run;
mod suite;
mod summarize;
mod thumbnails;
mod validation;

pub use answer::{
    answer, cheaper, choose, decide, failures, finalists, meets, noise_interval, questions, tightest, timed_answer,
    timed_ranking, Candidate, Decision, Question, FINALIST_MARGIN, MAX_FINALISTS, RANKED_STATISTIC, RUN_TO_RUN_NOISE,
};
pub use case::Thumbnails;
pub use finalists::measure_finalists;
pub use law::{law_edge_angle_deg, power_law, required_edge_angles, required_spacings, vertex_rule_edge_angle_deg};
pub use library::{asset_plan, asset_plan_name, asset_row, library_tables, LibraryListing};
pub use models::{exercise_terms, judge_models, model_answers, user_pipelines};
pub use observer::{CaseArtifacts, JudgedStep, MeshJudgement, Observer, Silent};
pub use options::{StudyOptions, DEFAULT_FINALIST_REPETITIONS};
pub use plan::{object_ids, plan, Planned, DEFAULT_PLAN_LEVELS};
pub use refine::{
    judge_range_views, random_views, refine, BoundOptions, DeclaredViews, RangeOptions, RefineOptions, RefineTarget,
    Refinement, View, ViewPictures,
};
pub use run::{run_suite, SuiteOutcome};
pub use suite::{
    changes_mesh, parameter_name, value_text, CaseSpec, LibrarySpec, ModelSpec, PlanSpec, RefineSpec, SceneSource,
    Series, SuiteFile, Sweep,
};
pub use summarize::{answers, candidates};
pub use thumbnails::{thumbnails_from_bytes, thumbnails_to_bytes};
pub use validation::{check_name, name_rule};

use crate::diff::{diff, DiffOptions, TermWeights};
use crate::error::Error;
use crate::gpu::{Context, Renderer};
use crate::report::DiffReport;
use crate::scene::Scene;
use crate::shading::{LightingParams, ShadingModel};

/// A GPU ready to compare the two models on any scene: the entry point for users' own
/// regression tests (see the crate example).
pub struct Study {
    /// The device.
    pub context: Context,
    /// Its pipelines.
    pub renderer: Renderer,
}

impl Study {
    /// Opens the adapter wgpu's environment variables pick.
    pub fn new() -> Result<Study, Error> {
        let context = Context::new()?;
        let renderer = Renderer::new(&context)?;
        Ok(Study { context, renderer })
    }

    /// Renders `scene` both ways and diffs Gouraud against Phong (FLIP included).
    pub fn compare(&self, scene: &Scene) -> Result<DiffReport, Error> {
        scene.validate("<scene>")?;
        scene.check_image_limit("<scene>", self.context.max_image_dimension(), &self.context.report.name)?;
        let mesh = crate::load::load_mesh(scene)?;
        let prepared = self.renderer.prepare(scene, &mesh)?;
        let gouraud = self.renderer.render(&prepared, ShadingModel::Gouraud)?;
        let phong = self.renderer.render(&prepared, ShadingModel::Phong)?;
        let options = DiffOptions::default();
        let weights = TermWeights::from_params(&LightingParams::from_scene(scene));
        let d = diff(&phong, &gouraud, &options, Some(weights))?;
        Ok(DiffReport::new(&d, "phong", "gouraud", &options, crate::diff::DEFAULT_HEATMAP_SCALE))
    }
}
