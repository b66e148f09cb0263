//! The flags of the commands that have many, parsed by clap and turned into the settings
//! the commands take, so the binary stays a dispatcher.

use std::path::PathBuf;

use crate::app::args::{parse_count_in, parse_positive};
use crate::app::merge::MergeSettings;
use crate::app::run::{BudgetOverrides, RunSettings, DEFAULT_FINALIST_REPETITIONS, DEFAULT_REPETITIONS};
use crate::diff::{DiffOptions, DEFAULT_HEATMAP_SCALE};
use crate::shard::{ShardRequest, MAX_SHARDS};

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
    budget: BudgetOverrides,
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
    /// The number of shards, for `--shard auto` in a Kubernetes Indexed Job (its
    /// spec.completions, which the pod is not told).
    #[arg(long, value_name = "N", requires = "shard", allow_negative_numbers = true, value_parser = |s: &str| parse_count_in(s, 1, MAX_SHARDS))]
    shard_count: Option<u32>,
}

impl From<RunArgs> for RunSettings {
    fn from(args: RunArgs) -> RunSettings {
        RunSettings {
            suite: args.suite,
            out: args.out,
            quiet: args.quiet,
            repetitions: args.repetitions,
            finalist_repetitions: args.finalist_repetitions,
            budget: args.budget,
            heatmap_scale: args.diff.scale,
            threshold: args.diff.threshold,
            flip: !args.no_flip,
            shard: args.shard,
            shard_count: args.shard_count,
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

impl From<MergeArgs> for MergeSettings {
    fn from(args: MergeArgs) -> MergeSettings {
        MergeSettings {
            shards: args.shards,
            out: args.out,
            suite: args.suite,
            measure: args.measure,
            quiet: args.quiet,
        }
    }
}
