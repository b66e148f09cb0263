//! `run`: a suite checked, every case rendered, measured and diffed, its refinements
//! refined, and its reports, figures, page and findings written.

use std::path::{Path, PathBuf};

use crate::diff::{DiffOptions, DEFAULT_HEATMAP_SCALE};
use crate::error::Error;
use crate::gpu::{Context, Probe, Renderer};
use crate::io::{create_dir, remove_if_present};
use crate::jobs::inputs::{builtin_or_file_suite, CheckedRefinement};
use crate::jobs::progress::{Progress, RefineLines, RunObserver};
use crate::jobs::write::{inside, write_plan_images, write_refinement, write_run, write_shard};
use crate::layout::RunLayout;
use crate::presentation::{state_answers, state_refinement};
use crate::report::{Budget, RefineTiming, ShardReport, ShardSettings, SuiteIdentity, SHARD_SCHEMA};
use crate::shard::{case_key, plan_key, refinement_key, Shard, ShardRequest};
use crate::stability::stability;
use crate::study::{
    refine, run_suite, CaseSpec, DeclaredViews, RefineOptions, RefineTarget, Refinement, StudyOptions, SuiteOutcome,
    View,
};

/// Measured repetitions per pass unless told otherwise: 6, the fewest whose extremes bound
/// the median with 95 % confidence. Where time decides, the finalists' interleaved
/// repetitions do; this first measurement picks the finalists (within 3× of the fastest)
/// and gives each case's costs, and at 10 it took over half of the default suite's time.
pub const DEFAULT_REPETITIONS: u32 = 6;
pub use crate::study::DEFAULT_FINALIST_REPETITIONS;

/// Budget criteria that replace a suite's (or the default budget's): `None` keeps its
/// value. The command line's `--budget-*` flags.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BudgetOverrides {
    /// The largest p99 of the max-channel error.
    pub p99: Option<f64>,
    /// The largest max-channel error inside a reference highlight.
    pub highlight_max: Option<f64>,
    /// The most missed highlights.
    pub missed: Option<u32>,
    /// The most attenuated highlights.
    pub attenuated: Option<u32>,
    /// The most distorted highlights.
    pub distorted: Option<u32>,
    /// The most spurious highlights.
    pub spurious: Option<u32>,
    /// The largest fraction of covered pixels that only one frame covers.
    pub coverage_mismatch: Option<f64>,
    /// The largest mean FLIP.
    pub flip_mean: Option<f64>,
    /// The largest 99th percentile of FLIP.
    pub flip_p99: Option<f64>,
}

impl BudgetOverrides {
    /// `base` with every override given replacing its field.
    pub fn over(self, base: Budget) -> Budget {
        Budget {
            p99: self.p99.unwrap_or(base.p99),
            highlight_max: self.highlight_max.unwrap_or(base.highlight_max),
            missed: self.missed.unwrap_or(base.missed),
            attenuated: self.attenuated.unwrap_or(base.attenuated),
            distorted: self.distorted.unwrap_or(base.distorted),
            spurious: self.spurious.unwrap_or(base.spurious),
            coverage_mismatch: self.coverage_mismatch.unwrap_or(base.coverage_mismatch),
            flip_mean: self.flip_mean.or(base.flip_mean),
            flip_p99: self.flip_p99.or(base.flip_p99),
        }
    }
}

/// What `run` is asked to do.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSettings {
    /// A built-in suite's name or a suite file.
    pub suite: String,
    /// The output folder.
    pub out: PathBuf,
    /// Measured repetitions per pass.
    pub repetitions: u32,
    /// Interleaved repetitions of each finalist.
    pub finalist_repetitions: u32,
    /// Budget criteria over the suite's.
    pub budget: BudgetOverrides,
    /// Top of the heatmaps' colour scale.
    pub heatmap_scale: f64,
    /// τ of the highlight regions.
    pub threshold: f64,
    /// Whether to compute FLIP.
    pub flip: bool,
    /// Run one shard of the suite (`--shard`); its answers wait for `merge`.
    pub shard: Option<ShardRequest>,
    /// The shard count `--shard auto` needs where the scheduler does not give it.
    pub shard_count: Option<u32>,
    /// Study a library's good assets and list its bad ones, instead of refusing them all.
    pub skip_bad: bool,
}

impl Default for RunSettings {
    fn default() -> Self {
        RunSettings {
            suite: "default".to_owned(),
            out: PathBuf::from("reports/latest"),
            repetitions: DEFAULT_REPETITIONS,
            finalist_repetitions: DEFAULT_FINALIST_REPETITIONS,
            budget: BudgetOverrides::default(),
            heatmap_scale: DEFAULT_HEATMAP_SCALE,
            threshold: DiffOptions::default().threshold,
            flip: true,
            shard: None,
            shard_count: None,
            skip_bad: false,
        }
    }
}

/// Runs `settings.suite` into `out` and writes everything there. The suite is checked
/// before the GPU opens or the folder is made. A case that fails is recorded in the
/// summary (`failed` counts them); bad input is an error.
pub fn run_suite_to(settings: &RunSettings, out: &Path, progress: &dyn Progress) -> Result<SuiteOutcome, Error> {
    let loaded = builtin_or_file_suite(&settings.suite)?.with_libraries(settings.skip_bad)?;
    let found = match settings.shard {
        Some(request) => Some(request.resolve(settings.shard_count, |n| std::env::var(n).ok()).map_err(Error::Input)?),
        None => None,
    };
    let owns = |key: String| found.as_ref().is_none_or(|f| f.shard.owns(&key));
    let mut refinements = loaded.checked_refinements()?;
    refinements.retain(|r| owns(refinement_key(&r.spec.name)));
    let mut plans = loaded.checked_plans()?;
    plans.retain(|(spec, _)| owns(plan_key(&spec.name)));
    let cases = loaded.checked_cases()?;
    let models = loaded.checked_models()?;
    let budget = settings.budget.over(loaded.suite.budget);
    if budget.needs_flip() && !settings.flip {
        return Err(Error::Input(
            "--no-flip: the budget's flip_mean or flip_p99 needs FLIP; drop --no-flip or those criteria".into(),
        ));
    }
    let ctx = Context::new()?;
    let renderer = Renderer::new(&ctx)?;
    if let Some(found) = &found {
        progress.say(&format!("shard {} (from {})", found.shard, found.source));
    }
    let layout = RunLayout::new(out);
    create_dir(layout.root())?;
    if found.is_some() {
        // A shard run again: until it finishes, its folder must not pass for a finished shard.
        remove_if_present(&layout.shard_report())?;
    }
    let options = study_options(&shard_settings(settings), budget, found.as_ref().map(|f| f.shard));
    let owned = cases.iter().filter(|c| owns(case_key(&c.id))).count();
    progress.cases_started(owned, &ctx.report.name);
    let observer = RunObserver { layout: &layout, heatmap_scale: settings.heatmap_scale, progress };
    let mut outcome = run_suite(&ctx, &renderer, &loaded.name(), &cases, &options, &observer);
    progress.cases_finished();
    if !models.is_empty() {
        run_models(&ctx, &renderer, &models, &cases, &options, &mut outcome)?;
    }
    let steps = Steps { ctx: &ctx, renderer: &renderer, options: &options, layout: &layout };
    for refinement in refinements {
        steps.refine(refinement, &loaded.path, progress, &mut outcome)?;
    }
    for (spec, scene) in plans {
        steps.plan(spec, &scene, settings.finalist_repetitions, progress, &mut outcome)?;
    }
    outcome.summary.libraries = crate::study::library_tables(&loaded.libraries, &outcome.summary.plans);
    state_answers(&mut outcome.summary, &mut outcome.timings);
    // The probe takes milliseconds: the findings always carry a fresh stability summary.
    let stability = stability(&Probe::new(&ctx)?, &ctx.report)?;
    match found {
        Some(found) => {
            let report = ShardReport {
                schema: SHARD_SCHEMA.to_owned(),
                version: env!("CARGO_PKG_VERSION").to_owned(),
                suite: SuiteIdentity { source: settings.suite.clone(), sha256: loaded.content_hash(&cases) },
                shard: found.shard,
                shard_from: found.source,
                settings: shard_settings(settings),
                summary: outcome.summary.clone(),
                timings: outcome.timings.clone(),
                stability,
            };
            write_shard(&layout, &report, &outcome.thumbnails)?;
        }
        None => write_run(&layout, &outcome, &stability)?,
    }
    Ok(outcome)
}

/// The users' vertex shaders judged on every case, and the answers for them.
fn run_models(
    ctx: &Context,
    renderer: &Renderer,
    models: &[(String, crate::shader::Compiled)],
    cases: &[CaseSpec],
    options: &StudyOptions,
    outcome: &mut SuiteOutcome,
) -> Result<(), Error> {
    let built = models
        .iter()
        .map(|(name, compiled)| Ok((name.clone(), crate::study::user_pipelines(ctx, compiled)?)))
        .collect::<Result<Vec<_>, Error>>()?;
    let diff = crate::diff::DiffOptions { flip: options.budget.needs_flip(), ..options.diff };
    let cases_run = &mut outcome.summary.cases;
    outcome.timings.models =
        crate::study::judge_models(ctx, renderer, &built, cases, cases_run, &diff, options.repetitions)?;
    crate::study::model_answers(&mut outcome.summary.sweeps, &outcome.summary.cases, &options.budget);
    Ok(())
}

/// What a suite's refinements and plans share: the device, the options and the folder.
struct Steps<'a> {
    ctx: &'a Context,
    renderer: &'a Renderer,
    options: &'a StudyOptions,
    layout: &'a RunLayout,
}

impl Steps<'_> {
    /// One refinement of the suite, written into its folder and added to `outcome`.
    fn refine(
        &self,
        CheckedRefinement { spec, views, mesh }: CheckedRefinement,
        suite: &Path,
        lines: &dyn Progress,
        outcome: &mut SuiteOutcome,
    ) -> Result<(), Error> {
        let (options, defaults) = (self.options, RefineOptions::default());
        let refine_options = RefineOptions {
            budget: options.budget,
            max_vertices: spec.max_vertices.unwrap_or(defaults.max_vertices),
            max_uniform_level: spec.max_uniform_level.unwrap_or(defaults.max_uniform_level),
            threshold: options.diff.threshold,
            heatmap_scale: options.heatmap_scale,
            ..defaults
        };
        let target = RefineTarget {
            name: spec.name.clone(),
            source: format!("{} refine {}", suite.display(), spec.name),
            mesh,
            // A scene (not a sweep's cases) that declares its views is refined over them.
            range: match (&spec.sweep, views.first()) {
                (None, Some((_, scene))) => DeclaredViews::of_scene(scene),
                _ => None,
            },
            views: views.into_iter().map(|(name, scene)| View { name, scene }).collect(),
        };
        let prefix = format!("refine {}: ", spec.name);
        let refinement = run_refinement(self.ctx, self.renderer, &target, &refine_options, lines, &prefix)?;
        let files = self.layout.refinement(&spec.name);
        inside(self.layout, files.dir())?;
        write_refinement(&files, &refinement, &target.views[0].scene, refine_options.heatmap_scale)?;
        outcome.timings.refinements.push(refine_timing(&spec.name, &refinement));
        outcome.summary.refinements.push(refinement.report);
        Ok(())
    }

    /// One plan of the suite, its images written into its folder and its reports added to
    /// `outcome`.
    fn plan(
        &self,
        spec: &crate::study::PlanSpec,
        scene: &crate::scene::Scene,
        rounds: u32,
        lines: &dyn Progress,
        outcome: &mut SuiteOutcome,
    ) -> Result<(), Error> {
        lines.say(&format!("plan {}: shading each object", spec.name));
        let levels = spec.levels.unwrap_or(crate::study::DEFAULT_PLAN_LEVELS);
        let budget = &self.options.budget;
        let mut planned = crate::study::plan(self.ctx, self.renderer, &spec.name, scene, budget, levels, rounds)?;
        planned.report.statement = crate::presentation::plan_statement(&planned.report, None);
        lines.say(&format!(
            "plan {}: {}",
            spec.name,
            crate::presentation::plan_statement(&planned.report, Some(&planned.timing))
        ));
        let files = self.layout.plan(&spec.name);
        inside(self.layout, files.dir())?;
        create_dir(files.dir())?;
        write_plan_images(&files, &planned, scene)?;
        outcome.timings.plans.push(planned.timing);
        outcome.summary.plans.push(planned.report);
        Ok(())
    }
}

/// The study's options from the settings that change a run's results.
pub(crate) fn study_options(settings: &ShardSettings, budget: Budget, shard: Option<Shard>) -> StudyOptions {
    StudyOptions {
        diff: DiffOptions { threshold: settings.threshold, flip: settings.flip, ..DiffOptions::default() },
        heatmap_scale: settings.heatmap_scale,
        repetitions: settings.repetitions,
        finalist_repetitions: settings.finalist_repetitions,
        budget,
        gouraud_specialization: None,
        shard,
    }
}

/// The settings that change a run's results, which every shard of a study must share.
fn shard_settings(settings: &RunSettings) -> ShardSettings {
    ShardSettings {
        repetitions: settings.repetitions,
        finalist_repetitions: settings.finalist_repetitions,
        threshold: settings.threshold,
        heatmap_scale: settings.heatmap_scale,
        flip: settings.flip,
        skip_bad: settings.skip_bad,
    }
}

/// Refines `target`, saying each mesh judged and the outcome after `prefix` on `lines`,
/// and writes the refinement's statement.
pub(crate) fn run_refinement(
    ctx: &Context,
    renderer: &Renderer,
    target: &RefineTarget,
    options: &RefineOptions,
    lines: &dyn Progress,
    prefix: &str,
) -> Result<Refinement, Error> {
    let observer = RefineLines { prefix: prefix.to_owned(), lines };
    let mut refinement = refine(ctx, renderer, target, options, &observer)?;
    state_refinement(&mut refinement.report);
    lines.say(&format!("{prefix}{}", refinement.report.statement));
    Ok(refinement)
}

/// How long a refinement took, for timings.json.
pub(crate) fn refine_timing(name: &str, refinement: &Refinement) -> RefineTiming {
    RefineTiming {
        name: name.to_owned(),
        refine_ms: refinement.refine_ms,
        uniform_ms: refinement.uniform_ms,
        iterations: refinement.report.iterations.len() as u32,
    }
}
