//! `plan`: a scene of several objects shaded per object — the cheapest shading of each
//! that meets the budget on its pixels — judged as one image and measured.

use std::path::PathBuf;

use crate::app::inputs::load_scene_and_mesh;
use crate::app::run::BudgetOverrides;
use crate::app::Outcome;
use crate::gpu::{Context, Renderer};
use crate::io::{create_dir, write_atomic, write_frame_png};
use crate::presentation::plan_statement;
use crate::report::{to_json, Budget};
use crate::study::plan;
use crate::Error;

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
    let timings = serde_json::json!({
        "schema": "shading-study/plan-timings/1",
        "adapter": ctx.report,
        "plan": planned.timing,
    });
    write_atomic(&settings.out.join("plan.json"), to_json(&planned.report).as_bytes())?;
    write_atomic(&settings.out.join("timings.json"), to_json(&timings).as_bytes())?;
    write_frame_png(&settings.out.join("plan.png"), &planned.frames.0)?;
    write_frame_png(&settings.out.join("phong.png"), &planned.frames.1)?;
    let (width, height) = (planned.frames.1.width, planned.frames.1.height);
    let map = crate::presentation::object_map(&loaded.scene.object_names(), &planned.object_ids, width, height);
    crate::io::write_png(&settings.out.join("objects.png"), &map)?;
    if !settings.quiet {
        eprintln!("{}", plan_statement(&planned.report, Some(&planned.timing)));
        eprintln!("wrote plan.json, timings.json, plan.png, phong.png and objects.png to {}", settings.out.display());
    }
    Ok(Outcome::from_ok(planned.report.plan.failures.is_empty()))
}
