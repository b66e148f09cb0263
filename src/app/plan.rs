//! `plan`: a scene of several objects shaded per object — the cheapest shading of each
//! that meets the budget on its pixels — judged as one image and measured.

use std::path::PathBuf;

use crate::app::inputs::load_scene_and_mesh;
use crate::app::run::BudgetOverrides;
use crate::app::write::write_plan_images;
use crate::app::Outcome;
use crate::error::Error;
use crate::gpu::{Context, Renderer};
use crate::io::{create_dir, write_atomic};
use crate::layout::PlanLayout;
use crate::presentation::plan_statement;
use crate::report::{to_json, Budget, PlanTimingsReport, PLAN_TIMINGS_SCHEMA};
use crate::study::plan;

/// What `plan` is asked to do: its command line.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct PlanSettings {
    /// The scene (JSON; objects of its own or from a glTF file).
    #[arg(long)]
    pub scene: PathBuf,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Budget criteria over the default.
    #[command(flatten)]
    pub budget: BudgetOverrides,
    /// Extra subdivision levels Gouraud may use on an object.
    #[arg(long, default_value_t = crate::study::DEFAULT_PLAN_LEVELS, value_parser = |s: &str| crate::app::parse_count_in(s, 0, 4))]
    pub levels: u32,
    /// Interleaved repetitions of the three measured images.
    #[arg(long, default_value_t = 20, value_parser = |s: &str| crate::app::parse_count_in(s, 1, 1000))]
    pub repetitions: u32,
    /// No progress lines.
    #[arg(long)]
    pub quiet: bool,
}

/// Plans and writes plan.json, timings.json, plan.png and phong.png into `settings.out`:
/// exit 1 when the plan does not meet the budget as one image.
pub fn plan_command(settings: &PlanSettings) -> Result<Outcome, Error> {
    let loaded = load_scene_and_mesh(&settings.scene)?;
    let budget = settings.budget.over(Budget::default());
    let ctx = Context::new()?;
    let renderer = Renderer::new(&ctx)?;
    loaded.scene.check_image_limit(
        &settings.scene.display().to_string(),
        ctx.max_image_dimension(),
        &ctx.report.name,
    )?;
    create_dir(&settings.out)?;
    let mut planned = plan(&ctx, &renderer, "plan", &loaded.scene, &budget, settings.levels, settings.repetitions)?;
    // plan.json stays deterministic: the statement there leaves the GPU times out.
    planned.report.statement = plan_statement(&planned.report, None);
    let timings = PlanTimingsReport {
        schema: PLAN_TIMINGS_SCHEMA.to_owned(),
        adapter: ctx.report.clone(),
        plan: planned.timing.clone(),
    };
    let files = PlanLayout::at(&settings.out);
    write_atomic(&files.report(), to_json(&planned.report).as_bytes())?;
    write_atomic(&files.timings(), to_json(&timings).as_bytes())?;
    write_plan_images(&files, &planned, &loaded.scene)?;
    if !settings.quiet {
        eprintln!("{}", plan_statement(&planned.report, Some(&planned.timing)));
        eprintln!("wrote plan.json, timings.json, plan.png, phong.png and objects.png to {}", settings.out.display());
    }
    Ok(Outcome::from_ok(planned.report.plan.failures.is_empty()))
}
