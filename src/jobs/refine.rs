//! `refine`: one scene's mesh, or one mesh seen in every case of a suite's sweep, refined
//! until Gouraud meets the budget, compared with uniform subdivision, and written out.

use std::path::PathBuf;

use crate::error::Error;
use crate::gpu::{Context, Renderer};
use crate::io::{create_dir, write_atomic};
use crate::jobs::inputs::{builtin_or_file_suite, load_scene_and_mesh, shared_mesh};
use crate::jobs::progress::Progress;
use crate::jobs::run::{refine_timing, run_refinement, BudgetOverrides};
use crate::jobs::write::write_refinement;
use crate::layout::RefineLayout;
use crate::report::{to_json, Budget, TimingsReport, TIMINGS_SCHEMA};
use crate::scene::{Scene, ViewRange};
use crate::study::{DeclaredViews, RefineOptions, RefineTarget, Refinement, View};

/// What is refined.
#[derive(Debug, Clone, PartialEq)]
pub enum RefineInput {
    /// A scene file: one view.
    Scene(PathBuf),
    /// A suite (built in or a file) and one of its sweeps, whose cases are the views.
    Sweep {
        /// The suite.
        suite: String,
        /// The sweep.
        sweep: String,
    },
}

/// What `refine` is asked to do.
#[derive(Debug, Clone, PartialEq)]
pub struct RefineSettings {
    /// What is refined.
    pub input: RefineInput,
    /// The output folder.
    pub out: PathBuf,
    /// Budget criteria over the suite's (or the default).
    pub budget: BudgetOverrides,
    /// The refinement's limits and diff settings; its budget is replaced by `budget`'s.
    pub options: RefineOptions,
    /// The range of views to refine over, replacing the scene's `views`.
    pub views: Option<ViewRange>,
}

/// The views of a refinement, where they come from, and the budget they start from.
struct Views {
    source: String,
    views: Vec<(String, Scene)>,
    budget: Budget,
    /// The range, for a scene that declares one or `--views`.
    range: Option<ViewRange>,
}

/// The views, each scene checked.
fn views(input: &RefineInput, range: Option<&ViewRange>, progress: &dyn Progress) -> Result<Views, Error> {
    match input {
        RefineInput::Scene(scene) => {
            let loaded = load_scene_and_mesh(scene, progress)?;
            let range = range.cloned().or_else(|| loaded.scene.views.clone());
            let views = vec![("scene".to_owned(), loaded.scene)];
            Ok(Views { source: scene.display().to_string(), views, budget: Budget::default(), range })
        }
        RefineInput::Sweep { suite, sweep } => {
            if range.is_some() {
                return Err(Error::Input(format!(
                    "--views: the views of --sweep {sweep} are its cases; give --views with --scene instead"
                )));
            }
            let loaded = builtin_or_file_suite(suite)?;
            let views = loaded.suite.sweep_views(sweep, &loaded.path, |p| loaded.read(p))?;
            let source = format!("{} sweep {sweep}", loaded.path.display());
            Ok(Views { source, views, budget: loaded.suite.budget, range: None })
        }
    }
}

/// Refines and writes refined.obj, refined.glb, refine.json, timings.json and the pictures
/// into `settings.out`. `report.meets_budget` says whether the refined mesh meets the budget.
pub fn refine_mesh(settings: &RefineSettings, progress: &dyn Progress) -> Result<Refinement, Error> {
    // Bad input is reported before the GPU is opened.
    let Views { source, views, budget: base_budget, range } =
        views(&settings.input, settings.views.as_ref(), progress)?;
    let mesh = shared_mesh(&views)?;
    let options = RefineOptions { budget: settings.budget.over(base_budget), ..settings.options };
    let ctx = Context::new()?;
    let renderer = Renderer::new(&ctx)?;
    for (name, scene) in &views {
        scene.check_image_limit(name, ctx.max_image_dimension(), &ctx.report.name)?;
    }
    create_dir(&settings.out)?;
    let target = RefineTarget {
        name: "refine".to_owned(),
        source,
        range: range.map(|range| DeclaredViews::new(views[0].1.clone(), range)),
        views: views.into_iter().map(|(name, scene)| View { name, scene }).collect(),
        mesh,
    };
    let refinement = run_refinement(&ctx, &renderer, &target, &options, progress, "")?;
    let layout = RefineLayout::new(&settings.out);
    write_refinement(&layout, &refinement, &target.views[0].scene, options.heatmap_scale)?;
    write_timings(&layout, &ctx, &refinement)?;
    Ok(refinement)
}

fn write_timings(layout: &RefineLayout, ctx: &Context, refinement: &Refinement) -> Result<(), Error> {
    let timings = TimingsReport {
        schema: TIMINGS_SCHEMA.to_owned(),
        adapter: ctx.report.clone(),
        wall_ms: refinement.refine_ms + refinement.uniform_ms,
        stages: Default::default(),
        cases: Vec::new(),
        finalists: Vec::new(),
        answers: Vec::new(),
        refinements: vec![refine_timing("refine", refinement)],
        plans: Vec::new(),
        models: Vec::new(),
        merged: None,
    };
    Ok(write_atomic(&layout.timings(), to_json(&timings).as_bytes())?)
}
