//! `plan`: a scene of several objects shaded per object — the cheapest shading of each
//! that meets the budget on its pixels — judged as one image and measured.

use std::path::PathBuf;

use crate::error::Error;
use crate::gpu::{Context, Renderer};
use crate::io::{create_dir, write_atomic};
use crate::jobs::inputs::load_scene_and_mesh;
use crate::jobs::progress::Progress;
use crate::jobs::run::BudgetOverrides;
use crate::jobs::write::write_plan_images;
use crate::layout::PlanLayout;
use crate::presentation::plan_statement;
use crate::report::{to_json, Budget, PlanTimingsReport, PLAN_TIMINGS_SCHEMA};
use crate::study::{plan, Planned};

/// What `plan` is asked to do.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanSettings {
    /// The scene (JSON; objects of its own or from a glTF file).
    pub scene: PathBuf,
    /// Output folder.
    pub out: PathBuf,
    /// Budget criteria over the default.
    pub budget: BudgetOverrides,
    /// Extra subdivision levels Gouraud may use on an object.
    pub levels: u32,
    /// Interleaved repetitions of the three measured images.
    pub repetitions: u32,
}

/// Where `scene` names a folder or a glob of assets: how to plan them, as a suite's library
/// (one plan each, one table, shardable), which is where many assets are planned.
fn library_hint(scene: &std::path::Path) -> Option<String> {
    let text = scene.display().to_string();
    // A file is planned whatever its name holds (`scene[1].json`).
    if scene.is_file() || (!scene.is_dir() && !text.contains(['*', '?', '['])) {
        return None;
    }
    Some(format!(
        "{text}: `plan` takes one scene; a folder or glob of assets is planned as a suite's library: write \
         {{\"sweeps\": [], \"libraries\": [{{\"name\": \"assets\", \"assets\": {text:?}}}]}} to a file in the \
         current folder and run `shading-study run --suite FILE` (docs/gltf.md, \"A library of assets\")"
    ))
}

/// Plans and writes plan.json, timings.json, plan.png, phong.png and objects.png into
/// `settings.out`. The plan fails the budget as one image where `report.plan.failures`
/// is not empty.
pub fn plan_scene(settings: &PlanSettings, progress: &dyn Progress) -> Result<Planned, Error> {
    if let Some(why) = library_hint(&settings.scene) {
        return Err(Error::Input(why));
    }
    let loaded = load_scene_and_mesh(&settings.scene, progress)?;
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
    Ok(planned)
}
