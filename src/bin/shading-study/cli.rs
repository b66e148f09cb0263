//! The flags of the commands that have many, parsed by clap and turned into the settings
//! the library's jobs take.

use std::path::PathBuf;

use shading_study::diff::{DiffOptions, DEFAULT_HEATMAP_SCALE};
use shading_study::jobs::{
    BudgetOverrides, MergeSettings, PlanSettings, RefineInput, RefineSettings, RunSettings,
    DEFAULT_FINALIST_REPETITIONS, DEFAULT_REPETITIONS,
};
use shading_study::scene::ViewRange;
use shading_study::shard::{ShardRequest, MAX_SHARDS};
use shading_study::RefineOptions;

use crate::args::{parse_count, parse_count_in, parse_limit_value, parse_positive};

/// The diff settings shared by `run`, `refine` and `diff`.
#[derive(Debug, clap::Args, Clone, Copy)]
pub struct DiffArgs {
    /// Top of the heatmap's colour scale (max-channel error; higher errors show as its top).
    #[arg(long, default_value_t = DEFAULT_HEATMAP_SCALE, value_parser = parse_positive, allow_negative_numbers = true)]
    pub scale: f64,
    /// Specular factor at and above which a pixel counts as highlighted.
    #[arg(long, default_value_t = DiffOptions::default().threshold, value_parser = parse_positive, allow_negative_numbers = true)]
    pub threshold: f64,
}

/// `run`'s flags.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Suite to run: a name in assets/suites (`default`, `quick`) or a suite file.
    #[arg(long, default_value = "default")]
    suite: String,
    /// Output folder.
    #[arg(long, default_value = "reports/latest")]
    out: PathBuf,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Measured repetitions per pass, after two warm-up passes.
    #[arg(long, default_value_t = DEFAULT_REPETITIONS, allow_negative_numbers = true, value_parser = |s: &str| parse_count_in(s, 1, 1000))]
    repetitions: u32,
    /// Interleaved repetitions of each finalist: the configurations meeting the budget that
    /// are measured again together.
    #[arg(long, default_value_t = DEFAULT_FINALIST_REPETITIONS, allow_negative_numbers = true, value_parser = |s: &str| parse_count_in(s, 1, 1000))]
    finalist_repetitions: u32,
    #[command(flatten)]
    budget: BudgetArgs,
    #[command(flatten)]
    diff: DiffArgs,
    /// Skip FLIP (the perceptual metric), the slowest part of a diff on large images.
    #[arg(long)]
    no_flip: bool,
    /// Run shard I of N (1-based) of the suite's cases, refinements and plans, into OUT with
    /// shard.json; `merge` combines the shards. `auto` reads a Slurm array task's or a
    /// Kubernetes Indexed Job's variables.
    #[arg(long, value_name = "I/N|auto", value_parser = ShardRequest::parse)]
    shard: Option<ShardRequest>,
    /// The number of shards, for `--shard auto`: a Kubernetes Indexed Job's
    /// spec.completions, which the pod is not told; in a Slurm array of tasks 1-N, N, so
    /// that task K is shard K also when it is submitted again alone (--array=K).
    #[arg(long, value_name = "N", requires = "shard", allow_negative_numbers = true, value_parser = |s: &str| parse_count_in(s, 1, MAX_SHARDS))]
    shard_count: Option<u32>,
    /// Study the good assets of the suite's libraries and list the bad ones in their
    /// tables, instead of refusing the suite.
    #[arg(long)]
    skip_bad: bool,
}

impl RunArgs {
    /// The settings, and whether to be quiet.
    pub fn settings(self) -> (RunSettings, bool) {
        let quiet = self.quiet;
        (self.into(), quiet)
    }
}

impl From<RunArgs> for RunSettings {
    fn from(args: RunArgs) -> RunSettings {
        RunSettings {
            suite: args.suite,
            out: args.out,
            repetitions: args.repetitions,
            finalist_repetitions: args.finalist_repetitions,
            budget: args.budget.into(),
            heatmap_scale: args.diff.scale,
            threshold: args.diff.threshold,
            flip: !args.no_flip,
            shard: args.shard,
            shard_count: args.shard_count,
            skip_bad: args.skip_bad,
        }
    }
}

/// `merge`'s flags.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The shards' output folders (each with its shard.json).
    #[arg(required = true, value_name = "SHARD_DIR")]
    shards: Vec<PathBuf>,
    /// Output folder: everything one unsharded run writes.
    #[arg(long)]
    out: PathBuf,
    /// The suite the shards ran, where it is not where they found it (the path or built-in
    /// name in their shard.json); its content must match theirs.
    #[arg(long)]
    suite: Option<String>,
    /// Measure the finalists again on this machine, so the answers rank by GPU time
    /// (without it they rank by evaluations: GPU times from different machines do not
    /// compare).
    #[arg(long)]
    measure: bool,
    /// No progress lines.
    #[arg(long)]
    quiet: bool,
}

impl MergeArgs {
    /// The settings, and whether to be quiet.
    pub fn settings(self) -> (MergeSettings, bool) {
        let MergeArgs { shards, out, suite, measure, quiet } = self;
        (MergeSettings { shards, out, suite, measure }, quiet)
    }
}

/// `refine`'s flags.
#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["scene", "suite"])))]
pub struct RefineArgs {
    /// The scene whose mesh is refined (one view).
    #[arg(long)]
    scene: Option<PathBuf>,
    /// A suite (a name in assets/suites or a file) whose sweep gives the views.
    #[arg(long, requires = "sweep")]
    suite: Option<String>,
    /// The sweep of --suite: every case (the light or camera moved around one mesh) must
    /// meet the budget.
    #[arg(long, requires = "suite")]
    sweep: Option<String>,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// What moves and over which range, in degrees (replaces the scene's `views`): the
    /// mesh is refined until no view of the range breaks the budget, and certified by views
    /// drawn at random from it. Parameters: rotation_x_deg, rotation_y_deg, rotation_z_deg
    /// (every object turned about its origin), camera_azimuth_deg, camera_elevation_deg
    /// (orbiting the target), light_azimuth_deg, light_elevation_deg (the directional light).
    #[arg(long, value_name = "NAME=FROM:TO,…", value_parser = |s: &str| ViewRange::parse(s), requires = "scene")]
    views: Option<ViewRange>,
    /// The most vertices the refined mesh may have.
    #[arg(long, default_value_t = RefineOptions::default().max_vertices, allow_negative_numbers = true, value_parser = |s: &str| parse_count_in(s, 3, u32::MAX))]
    max_vertices: u32,
    /// The most levels of uniform subdivision to compare with.
    #[arg(long, default_value_t = RefineOptions::default().max_uniform_level, allow_negative_numbers = true, value_parser = |s: &str| parse_count_in(s, 0, 8))]
    max_uniform_level: u32,
    /// No progress lines.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    budget: BudgetArgs,
    #[command(flatten)]
    diff: DiffArgs,
}

impl RefineArgs {
    /// The settings, and whether to be quiet.
    pub fn settings(self) -> (RefineSettings, bool) {
        let args = self;
        let input = match (args.scene, args.suite, args.sweep) {
            (Some(scene), _, _) => RefineInput::Scene(scene),
            (None, Some(suite), Some(sweep)) => RefineInput::Sweep { suite, sweep },
            _ => unreachable!("clap requires --scene, or --suite with --sweep"),
        };
        let options = RefineOptions {
            max_vertices: args.max_vertices,
            max_uniform_level: args.max_uniform_level,
            threshold: args.diff.threshold,
            heatmap_scale: args.diff.scale,
            ..RefineOptions::default()
        };
        let quiet = args.quiet;
        (RefineSettings { input, out: args.out, budget: args.budget.into(), options, views: args.views }, quiet)
    }
}

/// `plan`'s flags.
#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// The scene (JSON; objects of its own or from a glTF file).
    #[arg(long)]
    scene: PathBuf,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Budget criteria over the default.
    #[command(flatten)]
    budget: BudgetArgs,
    /// Extra subdivision levels Gouraud may use on an object.
    #[arg(long, default_value_t = shading_study::study::DEFAULT_PLAN_LEVELS, value_parser = |s: &str| parse_count_in(s, 0, 4))]
    levels: u32,
    /// Interleaved repetitions of the three measured images.
    #[arg(long, default_value_t = 20, value_parser = |s: &str| parse_count_in(s, 1, 1000))]
    repetitions: u32,
    /// No progress lines.
    #[arg(long)]
    quiet: bool,
}

impl PlanArgs {
    /// The settings, and whether to be quiet.
    pub fn settings(self) -> (PlanSettings, bool) {
        let PlanArgs { scene, out, budget, levels, repetitions, quiet } = self;
        (PlanSettings { scene, out, budget: budget.into(), levels, repetitions }, quiet)
    }
}

/// The budget flags of `run`, `refine` and `plan`: each replaces the suite's `budget`
/// field, which replaces the default.
#[derive(Debug, Clone, Copy, Default, clap::Args)]
pub struct BudgetArgs {
    /// Largest acceptable p99 of the max-channel error [default: 2/255 = 0.0078].
    #[arg(long = "budget-p99", value_name = "ERROR", value_parser = parse_limit_value, allow_negative_numbers = true)]
    p99: Option<f64>,
    /// Largest acceptable max-channel error inside any reference highlight [default: 8/255 = 0.031].
    #[arg(long = "budget-highlight-max", value_name = "ERROR", value_parser = parse_limit_value, allow_negative_numbers = true)]
    highlight_max: Option<f64>,
    /// Largest acceptable number of missed highlights [default: 0].
    #[arg(long = "budget-missed", value_name = "COUNT", value_parser = parse_count, allow_negative_numbers = true)]
    missed: Option<u32>,
    /// Largest acceptable number of attenuated highlights [default: 0].
    #[arg(long = "budget-attenuated", value_name = "COUNT", value_parser = parse_count, allow_negative_numbers = true)]
    attenuated: Option<u32>,
    /// Largest acceptable number of distorted highlights [default: 0].
    #[arg(long = "budget-distorted", value_name = "COUNT", value_parser = parse_count, allow_negative_numbers = true)]
    distorted: Option<u32>,
    /// Largest acceptable number of spurious highlights [default: 0].
    #[arg(long = "budget-spurious", value_name = "COUNT", value_parser = parse_count, allow_negative_numbers = true)]
    spurious: Option<u32>,
    /// Largest acceptable fraction of the reference's covered pixels that only one frame
    /// covers [default: 0.005].
    #[arg(long = "budget-coverage-mismatch", value_name = "FRACTION", value_parser = parse_limit_value, allow_negative_numbers = true)]
    coverage_mismatch: Option<f64>,
    /// Largest acceptable mean FLIP [default: off].
    #[arg(long = "budget-flip-mean", value_name = "FLIP", value_parser = parse_limit_value, allow_negative_numbers = true)]
    flip_mean: Option<f64>,
    /// Largest acceptable 99th percentile of FLIP [default: off].
    #[arg(long = "budget-flip-p99", value_name = "FLIP", value_parser = parse_limit_value, allow_negative_numbers = true)]
    flip_p99: Option<f64>,
}

impl From<BudgetArgs> for BudgetOverrides {
    fn from(args: BudgetArgs) -> BudgetOverrides {
        BudgetOverrides {
            p99: args.p99,
            highlight_max: args.highlight_max,
            missed: args.missed,
            attenuated: args.attenuated,
            distorted: args.distorted,
            spurious: args.spurious,
            coverage_mismatch: args.coverage_mismatch,
            flip_mean: args.flip_mean,
            flip_p99: args.flip_p99,
        }
    }
}
