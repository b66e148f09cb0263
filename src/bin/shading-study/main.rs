//! The `shading-study` command line: arguments in, the library's job, what it found
//! printed, exit code out.

mod args;
mod cli;
mod commands;
mod progress;

use std::{path::PathBuf, process::ExitCode};

use clap::{Parser, Subcommand};
use commands::Outcome;
use shading_study::jobs::{CheckSettings, DiffCommand, GradeSettings, Pictures, RunSettings};
use shading_study::{fuzzy::Fuzzy, DiffOptions, Metric};

/// Measures what per-vertex (Gouraud) lighting costs in accuracy against per-fragment
/// (Phong) lighting of the same scene. Without a subcommand, runs the default study.
#[derive(Parser)]
#[command(version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// What do the two pipelines draw? Render one scene with one or both models into PNGs.
    #[command(
        after_help = "Examples:\n  shading-study render --scene assets/scenes/exercise.json --model both --out out/"
    )]
    Render {
        /// Scene file (JSON); `{}` is the exercise scene.
        #[arg(long)]
        scene: PathBuf,
        /// Which pipeline(s) to render.
        #[arg(long, default_value = "both", value_parser = clap::builder::PossibleValuesParser::new(args::MODEL_CHOICES))]
        model: String,
        /// Output folder; gets gouraud.png and/or phong.png.
        #[arg(long)]
        out: PathBuf,
    },
    /// What does vertex lighting cost in accuracy and save in work, sweep by sweep? Run a
    /// suite of sweeps (the default study): every case rendered both ways, measured and
    /// diffed into OUT/<case>/, then summary.json, timings.json, plots, FINDINGS.md and
    /// index.html.
    #[command(after_help = "Examples:\n  shading-study run --suite quick --out reports/latest\n  \
                            shading-study run --shard 1/3 --out shards/1")]
    Run(cli::RunArgs),
    /// What did a sharded run answer? Combine the shards of a suite run (`run --shard I/N`)
    /// into everything one run writes: summary.json (the same bytes as one run's on the
    /// same adapter), timings.json, the answers, plots, filmstrips, FINDINGS.md and
    /// index.html.
    #[command(after_help = "Examples:\n  shading-study merge shards/1 shards/2 shards/3 --out reports/latest")]
    Merge(cli::MergeArgs),
    /// Did a change make vertex lighting's error worse? Compare a suite's metrics with the
    /// committed baseline: exit 0 when all hold, 1 when an error metric got worse beyond its
    /// tolerance, a highlight verdict got worse or a case is missing, 2 on bad input.
    #[command(after_help = "Examples:\n  shading-study check            (runs the quick suite)\n  \
                            shading-study check --current reports/latest/summary.json\n  \
                            shading-study check --bless    (rewrites reports/baseline/summary.json)")]
    Check {
        /// The committed baseline.
        #[arg(long, default_value = "reports/baseline/summary.json")]
        baseline: PathBuf,
        /// A summary.json to check; without it the suite is run now.
        #[arg(long)]
        current: Option<PathBuf>,
        /// Tolerance policy (default: tolerances.json beside the baseline, else built in).
        #[arg(long)]
        tolerances: Option<PathBuf>,
        /// Suite to run when there is no --current.
        #[arg(long, default_value = "quick")]
        suite: String,
        /// Rewrite the baseline with the current summary (atomically) instead of checking.
        #[arg(long)]
        bless: bool,
        /// Print every compared row, not only the changed ones.
        #[arg(long)]
        all: bool,
    },
    /// How few vertices does vertex lighting need on this mesh? Refine it only where vertex
    /// lighting fails: split the triangles whose pixels break the budget (against Phong on
    /// the original mesh) until Gouraud meets it, in one view, a sweep's or every view of a
    /// range, and compare with uniform subdivision. Writes refined.obj, refined.glb,
    /// refine.json, timings.json, heatmaps before and after, and the refined wireframe;
    /// exits 1 when the budget is not met.
    #[command(after_help = "Examples:\n  shading-study refine --scene assets/scenes/exercise.json --out refined/\n  \
                            shading-study refine --scene assets/scenes/exercise.json --views rotation_y_deg=0:360 --out turning/\n  \
                            shading-study refine --suite lights.json --sweep light-around --out refined/")]
    Refine(cli::RefineArgs),
    /// Which objects of a scene can be lit per vertex? Plan a scene of several objects:
    /// each object's cheapest shading that meets the budget on its pixels (Gouraud, Gouraud
    /// subdivided or refined, Phong), then the plan as one image, judged against all-Phong
    /// and measured. Exits 1 when it breaks the budget.
    #[command(after_help = "Examples:\n  shading-study plan --scene assets/scenes/still-life.json --out plan/")]
    Plan(cli::PlanArgs),
    /// Does the lighting stay finite and exact at the extremes? Probe the lighting function
    /// on the GPU against the f64 reference; exit 1 when a case exceeds its tolerance or
    /// produces a non-finite value.
    #[command(after_help = "Examples:\n  shading-study stability --out reports/stability.json")]
    Stability {
        /// Output file.
        #[arg(long, default_value = "reports/stability.json")]
        out: PathBuf,
    },
    /// Is your vertex shader the exercise's equations? Grade the per-vertex lighting as you
    /// wrote it (three.js ShaderMaterial GLSL, or WGSL), judged per vertex against the exact
    /// equations on the scene and on probe scenes, your mistake named, and your render
    /// against per-fragment lighting beside the exercise's Gouraud. Writes grade.md,
    /// grade.json and the pictures; exits 0 when it equals the equations, 1 when it
    /// differs, 2 when it cannot be run (the message names your file:line:column).
    #[command(after_help = "Examples:\n  shading-study grade --vertex my-shader.vert --out grade/\n  \
                            shading-study grade --vertex my-shader.wgsl --scene assets/scenes/exercise.json --out grade/")]
    Grade {
        /// Your vertex shader: `.wgsl` is WGSL, any other file three.js GLSL.
        #[arg(long)]
        vertex: PathBuf,
        /// The scene (default: the exercise's).
        #[arg(long)]
        scene: Option<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = "grade")]
        out: PathBuf,
    },
    /// How far apart are two images? Compare two PNGs: error statistics (diff.json),
    /// heatmap.png, composite.png; a CI gate with --fail-above or --fuzzy.
    #[command(
        after_help = "Examples:\n  shading-study diff --reference phong.png --test gouraud.png --out d/ --fail-above p99=0.0078\n  \
                            shading-study diff --reference expected.png --test actual.png --out d/ --fuzzy 0-2,0-100"
    )]
    Diff {
        /// The reference image (e.g. the Phong render).
        #[arg(long)]
        reference: PathBuf,
        /// The image under test (e.g. the Gouraud render).
        #[arg(long)]
        test: PathBuf,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        diff: cli::DiffArgs,
        /// Also compute FLIP (NVIDIA's perceptual metric) into diff.json: about ten times the
        /// rest of the diff's time on large images. Implied by --fail-above flip=….
        #[arg(long)]
        flip: bool,
        /// Exit 1 when a metric exceeds a limit, e.g. p99=0.0078 (repeatable). Metrics:
        /// mean, rmse, max, p50, p90, p99, p999, flip.
        #[arg(long, value_name = "METRIC=VALUE", value_parser = args::parse_limit)]
        fail_above: Vec<(Metric, f64)>,
        /// Exit 1 unless the largest difference (levels) and differing pixels lie in these ranges: 0-2,0-100.
        #[arg(long, value_name = "MAXDIFF,PIXELS", allow_hyphen_values = true)]
        fuzzy: Option<Fuzzy>,
        /// When to draw heatmap.png and composite.png: always, on-failure (only when a gate
        /// fails: a CI gating many pairs) or never (diff.json alone).
        #[arg(long, value_enum, default_value_t = PicturesArg::Always)]
        pictures: PicturesArg,
    },
}

/// `diff --pictures`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum PicturesArg {
    Always,
    OnFailure,
    Never,
}

/// Whole frames and maps in huge pages: far fewer page faults.
#[global_allocator]
static ALLOCATOR: shading_study::HugePages = shading_study::HugePages;

fn dispatch(command: Option<Command>) -> Result<Outcome, shading_study::Error> {
    match command {
        Some(Command::Render { scene, model, out }) => commands::render(&scene, args::models_named(&model), &out),
        Some(Command::Run(args)) => {
            let (settings, quiet) = args.settings();
            commands::run(&settings, quiet)
        }
        Some(Command::Merge(args)) => commands::merge(args),
        Some(Command::Check { baseline, current, tolerances, suite, bless, all }) => {
            commands::check(&CheckSettings { baseline, current, tolerances, suite, bless }, all)
        }
        Some(Command::Refine(args)) => commands::refine(args),
        Some(Command::Plan(args)) => commands::plan(args),
        Some(Command::Stability { out }) => commands::stability(&out),
        Some(Command::Grade { vertex, scene, out }) => commands::grade(&GradeSettings { vertex, scene, out }),
        Some(Command::Diff { reference, test, out, diff, flip, fail_above, fuzzy, pictures }) => {
            let options = DiffOptions { threshold: diff.threshold, flip, ..DiffOptions::default() };
            let pictures = match pictures {
                PicturesArg::Always => Pictures::Always,
                PicturesArg::OnFailure => Pictures::OnFailure,
                PicturesArg::Never => Pictures::Never,
            };
            let heatmap_scale = diff.scale;
            commands::diff(&DiffCommand { reference, test, out, options, heatmap_scale, fail_above, fuzzy, pictures })
        }
        None => commands::run(&RunSettings::default(), false),
    }
}

fn main() -> ExitCode {
    let _runtime = shading_study::gpu::private_runtime_dir();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(err) => return refused_arguments(&err),
    };
    match dispatch(cli.command) {
        Ok(Outcome::Success) => ExitCode::SUCCESS,
        Ok(Outcome::CheckFailed) => ExitCode::from(1),
        Err(err) => {
            eprintln!("Error: {}", one_line(&err.to_string()));
            ExitCode::from(2)
        }
    }
}

/// Help and version as clap prints them; any other refusal of the arguments as one line,
/// like every other error: clap's first line, its tips, and where the flags are listed.
fn refused_arguments(err: &clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(
        err.kind(),
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        let _ = err.print();
        return ExitCode::from(u8::try_from(err.exit_code()).unwrap_or(2));
    }
    eprintln!("Error: {}", one_line(&clap_line(&err.to_string())));
    ExitCode::from(2)
}

/// clap's rendered error (`error: …`, tips, `Usage: shading-study diff …`) in one line.
fn clap_line(rendered: &str) -> String {
    let mut lines = rendered.lines().map(str::trim).filter(|l| !l.is_empty());
    let first = lines.next().unwrap_or("the arguments are not understood");
    let mut line = first.strip_prefix("error: ").unwrap_or(first).to_owned();
    let (mut tips, mut command) = (Vec::new(), "shading-study".to_owned());
    for l in lines {
        if let Some(tip) = l.strip_prefix("tip: ") {
            tips.push(tip.to_owned());
        } else if let Some(values) = l.strip_prefix("[possible values: ").and_then(|v| v.strip_suffix(']')) {
            tips.push(format!("possible values: {values}"));
        } else if let Some(usage) = l.strip_prefix("Usage: ") {
            let words: Vec<&str> = usage.split_whitespace().take_while(|w| !w.starts_with(['-', '[', '<'])).collect();
            command = words.join(" ");
        }
    }
    if !tips.is_empty() {
        line.push_str(&format!(" ({})", tips.join("; ")));
    }
    line.push_str(&format!("; `{command} --help` lists the flags"));
    line
}

/// `message` on one line: control characters a user's name or path may carry (a newline,
/// a tab, an escape) written as escapes (`a\nb`), so an error is always one line.
fn one_line(message: &str) -> String {
    message.chars().map(|c| if c.is_control() { c.escape_default().to_string() } else { c.to_string() }).collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_clap_error_reads_as_one_line_with_its_tip_and_command() {
        let rendered = "error: unexpected argument '-1' found\n\n  tip: to pass '-1' as a value, use '-- -1'\n\n\
                        Usage: shading-study diff --reference <REFERENCE> --test <TEST>\n\n\
                        For more information, try '--help'.\n";
        assert_eq!(
            super::clap_line(rendered),
            "unexpected argument '-1' found (to pass '-1' as a value, use '-- -1'); `shading-study diff --help` \
             lists the flags"
        );
        let rendered = "error: invalid value '-1' for '--repetitions <REPETITIONS>': -1 is negative\n\n\
                        For more information, try '--help'.\n";
        assert_eq!(
            super::clap_line(rendered),
            "invalid value '-1' for '--repetitions <REPETITIONS>': -1 is negative; `shading-study --help` lists the flags"
        );
        let rendered = "error: invalid value 'sometimes' for '--pictures <PICTURES>'\n  \
                        [possible values: always, on-failure, never]\n\nFor more information, try '--help'.\n";
        assert_eq!(
            super::clap_line(rendered),
            "invalid value 'sometimes' for '--pictures <PICTURES>' (possible values: always, on-failure, never); \
             `shading-study --help` lists the flags"
        );
    }

    #[test]
    fn control_characters_are_escaped_and_the_rest_is_kept() {
        assert_eq!(super::one_line("objects[1].name: `a\nb\tc\u{1b}` ≥ é"), "objects[1].name: `a\\nb\\tc\\u{1b}` ≥ é");
    }
}
