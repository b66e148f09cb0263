//! The `shading-study` command line: arguments in, an application call, exit code out.

use std::{path::PathBuf, process::ExitCode};

use clap::{Parser, Subcommand};
use shading_study::app::{self, BudgetOverrides, Outcome, RefineInput, RunSettings};
use shading_study::{fuzzy::Fuzzy, DiffOptions, Metric, RefineOptions};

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
        #[arg(long, default_value = "both", value_parser = clap::builder::PossibleValuesParser::new(app::MODEL_CHOICES))]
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
    Run(app::RunArgs),
    /// What did a sharded run answer? Combine the shards of a suite run (`run --shard I/N`)
    /// into everything one run writes: summary.json (the same bytes as one run's on the
    /// same adapter), timings.json, the answers, plots, filmstrips, FINDINGS.md and
    /// index.html.
    #[command(after_help = "Examples:\n  shading-study merge shards/1 shards/2 shards/3 --out reports/latest")]
    Merge(app::MergeArgs),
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
    Refine(RefineArgs),
    /// Which objects of a scene can be lit per vertex? Plan a scene of several objects:
    /// each object's cheapest shading that meets the budget on its pixels (Gouraud, Gouraud
    /// subdivided or refined, Phong), then the plan as one image, judged against all-Phong
    /// and measured. Exits 1 when it breaks the budget.
    #[command(after_help = "Examples:\n  shading-study plan --scene assets/scenes/still-life.json --out plan/")]
    Plan(app::PlanSettings),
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
        diff: app::DiffArgs,
        /// Also compute FLIP (NVIDIA's perceptual metric) into diff.json: about ten times the
        /// rest of the diff's time on large images. Implied by --fail-above flip=….
        #[arg(long)]
        flip: bool,
        /// Exit 1 when a metric exceeds a limit, e.g. p99=0.0078 (repeatable). Metrics:
        /// mean, rmse, max, p50, p90, p99, p999, flip.
        #[arg(long, value_name = "METRIC=VALUE", value_parser = app::parse_limit)]
        fail_above: Vec<(Metric, f64)>,
        /// Exit 1 unless the largest difference (levels) and differing pixels lie in these ranges: 0-2,0-100.
        #[arg(long, value_name = "MAXDIFF,PIXELS")]
        fuzzy: Option<Fuzzy>,
    },
}

#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["scene", "suite"])))]
struct RefineArgs {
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
    #[arg(long, value_name = "NAME=FROM:TO,…", value_parser = |s: &str| shading_study::scene::ViewRange::parse(s), requires = "scene")]
    views: Option<shading_study::scene::ViewRange>,
    /// The most vertices the refined mesh may have.
    #[arg(long, default_value_t = RefineOptions::default().max_vertices, allow_negative_numbers = true, value_parser = |s: &str| app::parse_count_in(s, 3, u32::MAX))]
    max_vertices: u32,
    /// The most levels of uniform subdivision to compare with.
    #[arg(long, default_value_t = RefineOptions::default().max_uniform_level, allow_negative_numbers = true, value_parser = |s: &str| app::parse_count_in(s, 0, 8))]
    max_uniform_level: u32,
    /// No progress lines.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    budget: BudgetOverrides,
    #[command(flatten)]
    diff: app::DiffArgs,
}

/// Whole frames and maps in huge pages: far fewer page faults.
#[global_allocator]
static ALLOCATOR: shading_study::HugePages = shading_study::HugePages;

fn refine_settings(args: RefineArgs) -> app::RefineSettings {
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
    app::RefineSettings { input, out: args.out, budget: args.budget, options, quiet: args.quiet, views: args.views }
}

fn dispatch(command: Option<Command>) -> Result<Outcome, shading_study::Error> {
    match command {
        Some(Command::Render { scene, model, out }) => app::render_command(&scene, app::models_named(&model), &out),
        Some(Command::Run(args)) => app::run_command(&args.into()),
        Some(Command::Merge(args)) => app::merge_command(&args.into()),
        Some(Command::Check { baseline, current, tolerances, suite, bless, all }) => {
            app::check_command(&app::CheckSettings { baseline, current, tolerances, suite, bless, all })
        }
        Some(Command::Refine(args)) => app::refine_command(&refine_settings(args)),
        Some(Command::Plan(settings)) => app::plan_command(&settings),
        Some(Command::Stability { out }) => app::stability_command(&out),
        Some(Command::Grade { vertex, scene, out }) => app::grade_command(&app::GradeSettings { vertex, scene, out }),
        Some(Command::Diff { reference, test, out, diff, flip, fail_above, fuzzy }) => {
            let options = DiffOptions { threshold: diff.threshold, flip, ..DiffOptions::default() };
            app::diff_command(&app::DiffCommand {
                reference,
                test,
                out,
                options,
                heatmap_scale: diff.scale,
                fail_above,
                fuzzy,
            })
        }
        None => app::run_command(&RunSettings::default()),
    }
}

fn main() -> ExitCode {
    let _runtime = shading_study::gpu::private_runtime_dir();
    match dispatch(Cli::parse().command) {
        Ok(Outcome::Success) => ExitCode::SUCCESS,
        Ok(Outcome::CheckFailed) => ExitCode::from(1),
        Err(err) => {
            eprintln!("Error: {}", app::one_line(&err.to_string()));
            ExitCode::from(2)
        }
    }
}
