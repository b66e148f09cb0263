//! The `shading-study` command line: arguments in, library calls, exit code out.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context as _;
use clap::{Parser, Subcommand, ValueEnum};
use shading_study::{Context, DiffOptions, DiffReport, Frame, Mesh, Renderer, Scene, ShadingModel};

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
    /// Render one scene with one or both models into PNGs.
    ///
    /// Example: shading-study render --scene assets/scenes/exercise.json --model both --out out/
    Render {
        /// Scene file (JSON); `{}` is the exercise scene.
        #[arg(long)]
        scene: PathBuf,
        /// Which pipeline(s) to render.
        #[arg(long, value_enum, default_value_t = ModelChoice::Both)]
        model: ModelChoice,
        /// Output folder; gets gouraud.png and/or phong.png.
        #[arg(long)]
        out: PathBuf,
    },
    /// Run a suite of sweeps (the default study): every case rendered both ways, measured
    /// and diffed into OUT/<case>/, then summary.json, timings.json and plots.
    ///
    /// Example: shading-study run --suite quick --out reports/latest
    Run(RunArgs),
    /// Compare a suite's metrics with the committed baseline: exit 0 when all hold, 1 when
    /// an error metric got worse beyond its tolerance, a highlight verdict got worse or a
    /// case is missing, 2 on bad input.
    ///
    /// Example: shading-study check            (runs the quick suite)
    ///          shading-study check --current reports/latest/summary.json
    ///          shading-study check --bless    (rewrites reports/baseline/summary.json)
    Check(CheckArgs),
    /// Refine a mesh only where vertex lighting fails: split the triangles whose pixels
    /// break the budget (against Phong on the original mesh) until Gouraud meets it, and
    /// compare with uniform subdivision. Writes refined.obj, refine.json, timings.json,
    /// heatmaps before and after, and the refined wireframe; exits 1 when the budget is not
    /// met.
    ///
    /// Example: shading-study refine --scene assets/scenes/exercise.json --out refined/
    ///          shading-study refine --suite lights.json --sweep light-around --out refined/
    Refine(RefineArgs),
    /// Probe the lighting function at the extremes on the GPU against the f64 reference;
    /// exit 1 when a case exceeds its tolerance or produces a non-finite value.
    ///
    /// Example: shading-study stability --out reports/stability.json
    Stability {
        /// Output file.
        #[arg(long, default_value = "reports/stability.json")]
        out: PathBuf,
    },
    /// Compare two PNG images: error statistics (diff.json), heatmap.png, composite.png.
    ///
    /// Example: shading-study diff --reference phong.png --test gouraud.png --out d/ --fail-above p99=0.0078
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
        diff: DiffArgs,
        /// Also compute FLIP (NVIDIA's perceptual metric) into diff.json: about ten times the
        /// rest of the diff's time on large images. Implied by --fail-above flip=….
        #[arg(long)]
        flip: bool,
        /// Exit 1 when a metric exceeds a limit, e.g. p99=0.0078 (repeatable). Metrics:
        /// mean, rmse, max, p50, p90, p99, p999, flip.
        #[arg(long, value_name = "METRIC=VALUE", value_parser = parse_limit)]
        fail_above: Vec<(String, f64)>,
    },
}

#[derive(clap::Args)]
struct CheckArgs {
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
    /// The most vertices the refined mesh may have.
    #[arg(long, default_value_t = 1_000_000, value_parser = clap::value_parser!(u32).range(3..))]
    max_vertices: u32,
    /// The most levels of uniform subdivision to compare with.
    #[arg(long, default_value_t = 6, value_parser = clap::value_parser!(u32).range(0..=8))]
    max_uniform_level: u32,
    /// No progress lines.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    budget: BudgetArgs,
    #[command(flatten)]
    diff: DiffArgs,
}

#[derive(clap::Args)]
struct RunArgs {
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
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=1000))]
    repetitions: u32,
    #[command(flatten)]
    budget: BudgetArgs,
    #[command(flatten)]
    diff: DiffArgs,
    /// Skip FLIP (the perceptual metric), the slowest part of a diff on large images.
    #[arg(long)]
    no_flip: bool,
}

/// The error budget a configuration must meet against its reference. Each flag overrides
/// the suite's `budget` field, which overrides the default.
#[derive(clap::Args, Clone, Copy, Default)]
struct BudgetArgs {
    /// Largest acceptable p99 of the max-channel error [default: 2/255 = 0.0078].
    #[arg(long, value_name = "ERROR", value_parser = parse_positive)]
    budget_p99: Option<f64>,
    /// Largest acceptable max-channel error inside any reference highlight [default: 8/255 = 0.031].
    #[arg(long, value_name = "ERROR", value_parser = parse_positive)]
    budget_highlight_max: Option<f64>,
    /// Largest acceptable number of missed highlights [default: 0].
    #[arg(long, value_name = "COUNT")]
    budget_missed: Option<u32>,
    /// Largest acceptable number of attenuated highlights [default: 0].
    #[arg(long, value_name = "COUNT")]
    budget_attenuated: Option<u32>,
    /// Largest acceptable number of distorted highlights [default: 0].
    #[arg(long, value_name = "COUNT")]
    budget_distorted: Option<u32>,
    /// Largest acceptable number of spurious highlights [default: 0].
    #[arg(long, value_name = "COUNT")]
    budget_spurious: Option<u32>,
    /// Largest acceptable fraction of the reference's covered pixels that only one frame
    /// covers [default: 0.005].
    #[arg(long, value_name = "FRACTION", value_parser = parse_positive)]
    budget_coverage_mismatch: Option<f64>,
}

impl BudgetArgs {
    /// `base` with every flag given replacing its field.
    fn over(self, base: shading_study::Budget) -> shading_study::Budget {
        shading_study::Budget {
            p99: self.budget_p99.unwrap_or(base.p99),
            highlight_max: self.budget_highlight_max.unwrap_or(base.highlight_max),
            missed: self.budget_missed.unwrap_or(base.missed),
            attenuated: self.budget_attenuated.unwrap_or(base.attenuated),
            distorted: self.budget_distorted.unwrap_or(base.distorted),
            spurious: self.budget_spurious.unwrap_or(base.spurious),
            coverage_mismatch: self.budget_coverage_mismatch.unwrap_or(base.coverage_mismatch),
        }
    }
}

#[derive(clap::Args, Clone, Copy)]
struct DiffArgs {
    /// Top of the heatmap's colour scale (max-channel error; higher errors show as its top).
    #[arg(long, default_value_t = 0.25, value_parser = parse_positive)]
    scale: f64,
    /// Specular factor at and above which a pixel counts as highlighted.
    #[arg(long, default_value_t = 0.1, value_parser = parse_positive)]
    threshold: f64,
}

impl DiffArgs {
    fn options(self, flip: bool) -> DiffOptions {
        DiffOptions { threshold: self.threshold, flip, ..DiffOptions::default() }
    }
}

fn parse_positive(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("`{text}` is not a positive number")),
    }
}

fn parse_limit(text: &str) -> Result<(String, f64), String> {
    const ALLOWED: [&str; 8] = ["mean", "rmse", "max", "p50", "p90", "p99", "p999", "flip"];
    let (name, value) = text.split_once('=').ok_or_else(|| format!("`{text}` is not METRIC=VALUE, e.g. p99=0.0078"))?;
    if !ALLOWED.contains(&name) {
        return Err(format!("unknown metric `{name}`; use one of {}", ALLOWED.join(", ")));
    }
    let value: f64 =
        value.parse().ok().filter(|v: &f64| v.is_finite()).ok_or_else(|| format!("`{value}` is not a number"))?;
    Ok((name.to_owned(), value))
}

#[derive(Clone, Copy, ValueEnum)]
enum ModelChoice {
    Gouraud,
    Phong,
    Both,
}

impl ModelChoice {
    fn models(self) -> &'static [ShadingModel] {
        match self {
            ModelChoice::Gouraud => &[ShadingModel::Gouraud],
            ModelChoice::Phong => &[ShadingModel::Phong],
            ModelChoice::Both => &ShadingModel::ALL,
        }
    }
}

/// `run`'s arguments with every default clap gives them, plus `extra` flags.
fn run_args<I: IntoIterator<Item = std::ffi::OsString>>(extra: I) -> RunArgs {
    let argv = ["shading-study".into(), "run".into()].into_iter().chain(extra);
    match Cli::parse_from(argv).command {
        Some(Command::Run(args)) => args,
        _ => unreachable!("parsed a run command"),
    }
}

/// How a command ended, beyond errors.
enum Outcome {
    Success,
    CheckFailed,
}

/// Whole frames and maps in huge pages: far fewer page faults.
#[global_allocator]
static ALLOCATOR: shading_study::HugePages = shading_study::HugePages;

/// Mesa's drivers probe for a Wayland display and, where `XDG_RUNTIME_DIR` is unset or not
/// an absolute path, print "error: XDG_RUNTIME_DIR is invalid…" — harmless for a headless
/// tool, and the first thing a user would read. A private runtime folder for this process
/// (owner-only, removed on exit) gives the probe what it looks for.
fn private_runtime_dir() -> Option<tempfile::TempDir> {
    let usable = std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| Path::new(&d).is_absolute());
    if usable {
        return None;
    }
    let dir = tempfile::Builder::new().prefix("shading-study-runtime-").tempdir().ok()?;
    // Set before any thread starts: nothing else reads the environment concurrently.
    std::env::set_var("XDG_RUNTIME_DIR", dir.path());
    Some(dir)
}

fn main() -> ExitCode {
    let _runtime = private_runtime_dir();
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Render { scene, model, out }) => render(&scene, model.models(), &out).map(|()| Outcome::Success),
        Some(Command::Run(args)) => run(&args),
        Some(Command::Check(args)) => check(&args),
        Some(Command::Refine(args)) => refine(&args),
        Some(Command::Stability { out }) => stability(&out),
        Some(Command::Diff { reference, test, out, diff, flip, fail_above }) => {
            let flip = flip || fail_above.iter().any(|(metric, _)| metric == "flip");
            diff_files(&reference, &test, &out, diff.options(flip), diff.scale, &fail_above)
        }
        None => run(&run_args(Vec::<std::ffi::OsString>::new())),
    };
    match result {
        Ok(Outcome::Success) => ExitCode::SUCCESS,
        Ok(Outcome::CheckFailed) => ExitCode::from(1),
        Err(err) => {
            eprintln!("Error: {err:#}");
            ExitCode::from(2)
        }
    }
}

fn open_gpu() -> anyhow::Result<(Context, Renderer)> {
    let ctx = Context::new()?;
    let renderer = Renderer::new(&ctx)?;
    Ok((ctx, renderer))
}

/// A scene file with its mesh, both validated.
struct Loaded {
    path: PathBuf,
    scene: Scene,
    mesh: Mesh,
}

fn load(scene_path: &Path) -> anyhow::Result<Loaded> {
    let scene = shading_study::load_scene(scene_path)?;
    let mesh = shading_study::load_mesh(&scene).with_context(|| format!("{}: object.mesh", scene_path.display()))?;
    let degenerate = mesh.degenerate_triangle_count();
    if degenerate > 0 {
        eprintln!(
            "note: {}: {degenerate} of {} triangles are degenerate (zero area) and draw nothing",
            scene_path.display(),
            mesh.triangle_count()
        );
    }
    Ok(Loaded { path: scene_path.to_owned(), scene, mesh })
}

/// Renders a loaded scene with each model.
fn render_loaded(
    ctx: &Context,
    renderer: &Renderer,
    loaded: &Loaded,
    models: &[ShadingModel],
) -> anyhow::Result<Vec<(ShadingModel, Frame)>> {
    let Loaded { path, scene, mesh } = loaded;
    let file = path.display().to_string();
    scene.check_image_limit(&file, ctx.max_image_dimension(), &ctx.report.name)?;
    if let Some(available) = shading_study::available_memory() {
        scene.check_memory(&file, available, ctx.is_cpu())?;
    }
    let prepared = renderer.prepare(scene, mesh).with_context(|| format!("{}", path.display()))?;
    models
        .iter()
        .map(|&model| {
            let frame = renderer.render(&prepared, model).with_context(|| format!("{}: {model}", path.display()))?;
            Ok((model, frame))
        })
        .collect()
}

fn write_renders(out: &Path, frames: &[(ShadingModel, Frame)]) -> anyhow::Result<Vec<PathBuf>> {
    shading_study::create_dir(out)?;
    let mut written = Vec::new();
    for (model, frame) in frames {
        let path = out.join(format!("{model}.png"));
        shading_study::write_frame_png(&path, frame)?;
        written.push(path);
    }
    Ok(written)
}

fn render(scene: &Path, models: &[ShadingModel], out: &Path) -> anyhow::Result<()> {
    // Bad input is reported before the GPU is opened: it needs no driver to diagnose.
    let loaded = load(scene)?;
    let (ctx, renderer) = open_gpu()?;
    let frames = render_loaded(&ctx, &renderer, &loaded, models)?;
    write_renders(out, &frames)?;
    Ok(())
}

/// A parsed suite, where it is, and how to read the scene files it names: built-in suites
/// read built-in scenes, suite files read files relative to themselves.
struct LoadedSuite {
    path: PathBuf,
    suite: shading_study::SuiteFile,
    builtin: bool,
}

impl LoadedSuite {
    fn read(&self, path: &Path) -> Result<String, String> {
        if self.builtin {
            shading_study::builtin_scene(path)
                .map(str::to_owned)
                .ok_or_else(|| format!("{} is not a built-in scene", path.display()))
        } else {
            shading_study::read_text(path).map_err(|e| e.to_string())
        }
    }
}

/// A suite by name (built in: `default`, `quick`) or by path to a suite file.
fn load_suite(suite: &str) -> anyhow::Result<LoadedSuite> {
    let file = Path::new(suite);
    let (path, text, builtin) = match shading_study::builtin_suite(suite) {
        Some((path, text)) if !file.is_file() => (path, text.to_owned(), true),
        _ => {
            let text = shading_study::read_text(file).with_context(|| {
                format!(
                    "suite `{suite}`: not a built-in suite ({}) nor a suite file",
                    shading_study::builtin_suite_names().join(", ")
                )
            })?;
            (file.to_owned(), text, false)
        }
    };
    let parsed = shading_study::SuiteFile::from_json(&text, &path)?;
    Ok(LoadedSuite { path, suite: parsed, builtin })
}

/// A suite is input: every case's scene must build before anything renders.
fn check_cases(path: &Path, cases: &[shading_study::CaseSpec]) -> anyhow::Result<()> {
    for case in cases {
        if let Err(e) = &case.scene {
            let scene =
                if e.file == path.display().to_string() { String::new() } else { format!(" (scene {})", e.file) };
            anyhow::bail!(
                "{}: sweep `{}`, case {}{scene}: {}: {}",
                path.display(),
                case.sweep,
                case.id,
                e.field,
                e.message
            );
        }
    }
    Ok(())
}

/// Runs a suite into `out` and writes summary.json, timings.json and the plots there.
fn run_to(args: &RunArgs, out: &Path) -> anyhow::Result<shading_study::SuiteOutcome> {
    let loaded = load_suite(&args.suite)?;
    let (path, suite) = (&loaded.path, &loaded.suite);
    let refinements: Vec<(&shading_study::RefineSpec, Vec<(String, Scene)>)> = suite
        .refine
        .iter()
        .map(|spec| Ok((spec, suite.refine_views(spec, path, |p| loaded.read(p))?)))
        .collect::<anyhow::Result<_>>()?;
    let cases = suite.cases(path, |p| loaded.read(p));
    check_cases(path, &cases)?;
    let name = path.file_stem().map_or("suite".to_owned(), |s| s.to_string_lossy().into_owned());
    let (ctx, renderer) = open_gpu()?;
    shading_study::create_dir(out)?;

    let bar = if args.quiet || !std::io::stderr().is_terminal() {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(cases.len() as u64)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} cases, {elapsed} {msg}")
            .expect("a valid template"),
    );
    bar.set_message(format!("on {}", ctx.report.name));
    let options = shading_study::StudyOptions {
        diff: args.diff.options(!args.no_flip),
        heatmap_scale: args.diff.scale,
        repetitions: args.repetitions,
        budget: args.budget.over(suite.budget),
        gouraud_specialization: None,
    };
    let write = |case: &shading_study::CaseArtifacts| -> Result<(), shading_study::Error> {
        let dir = out.join(case.id);
        shading_study::create_dir(&dir)?;
        shading_study::write_frame_png(&dir.join("gouraud.png"), case.gouraud)?;
        shading_study::write_frame_png(&dir.join("phong.png"), case.phong)?;
        shading_study::write_diff_outputs(&dir, case.report, case.images)?;
        Ok(())
    };
    let progress = |id: &str, ok: bool| {
        if !ok {
            bar.println(format!("case {id} failed (see summary.json)"));
        }
        bar.inc(1);
    };
    let mut outcome = shading_study::run_suite(&ctx, &renderer, &name, &cases, &options, &write, &progress);
    bar.finish_and_clear();
    for (spec, views) in refinements {
        let refine_name = &spec.name;
        let target = shading_study::RefineTarget {
            name: refine_name.clone(),
            source: format!("{} refine {refine_name}", path.display()),
            mesh: shared_mesh(&views)?,
            views: views.into_iter().map(|(name, scene)| shading_study::View { name, scene }).collect(),
        };
        let defaults = shading_study::RefineOptions::default();
        let refine_options = shading_study::RefineOptions {
            budget: options.budget,
            max_vertices: spec.max_vertices.unwrap_or(defaults.max_vertices),
            max_uniform_level: spec.max_uniform_level.unwrap_or(defaults.max_uniform_level),
            threshold: options.diff.threshold,
            heatmap_scale: options.heatmap_scale,
            ..defaults
        };
        let refinement = shading_study::refine(&ctx, &renderer, &target, &refine_options, &|line: &str| {
            if !args.quiet {
                bar.println(format!("refine {refine_name}: {line}"));
            }
        })?;
        write_refinement(&out.join("refine").join(refine_name), &refinement)?;
        outcome.timings.refinements.push(refine_timing(refine_name, &refinement));
        outcome.summary.refinements.push(refinement.report);
    }
    shading_study::write_atomic(&out.join("summary.json"), shading_study::to_json(&outcome.summary).as_bytes())?;
    shading_study::write_atomic(&out.join("timings.json"), shading_study::to_json(&outcome.timings).as_bytes())?;
    let mut plot_files = Vec::new();
    let figures = shading_study::plots(&outcome.summary).into_iter().map(|p| (p.file, p.image));
    for (file, image) in figures.chain(outcome.filmstrips.iter().map(|f| (f.file.clone(), f.image.clone()))) {
        shading_study::create_dir(&out.join("plots"))?;
        shading_study::write_png(&out.join("plots").join(&file), &image)?;
        plot_files.push(file);
    }
    let page = shading_study::index(&outcome.summary, &outcome.timings, &plot_files);
    shading_study::write_atomic(&out.join("index.html"), page.as_bytes())?;
    // The probe takes milliseconds: the findings always carry a fresh stability summary.
    let probe = shading_study::Probe::new(&ctx)?;
    let stability = shading_study::stability(&probe, &ctx.report)?;
    // FINDINGS.md links figures/…, beside it here and in reports/ where its copy is kept.
    if let Some(exercise) = outcome.summary.cases.iter().find(|c| c.sweep == "exercise" && c.result.is_some()) {
        shading_study::create_dir(&out.join("figures"))?;
        let figure = out.join("figures").join("exercise-composite.png");
        shading_study::copy_atomic(&out.join(&exercise.id).join("composite.png"), &figure)?;
    }
    for r in &outcome.summary.refinements {
        let several = if r.views.len() > 1 { "-0" } else { "" };
        let wireframe = out.join("refine").join(&r.name).join(format!("wireframe{several}.png"));
        shading_study::create_dir(&out.join("figures"))?;
        shading_study::copy_atomic(&wireframe, &out.join("figures").join(format!("{}-refined-wireframe.png", r.name)))?;
    }
    let findings = shading_study::findings(&outcome.summary, &outcome.timings, &stability, "figures");
    shading_study::write_atomic(&out.join("FINDINGS.md"), findings.as_bytes())?;
    for case in outcome.summary.cases.iter().filter(|c| c.status != "ok") {
        eprintln!("case {} failed: {}", case.id, case.error.as_deref().unwrap_or("unknown error"));
    }
    Ok(outcome)
}

fn run(args: &RunArgs) -> anyhow::Result<Outcome> {
    let outcome = run_to(args, &args.out)?;
    if !args.quiet {
        for a in &outcome.timings.answers {
            let series = a.series_value.map_or(String::new(), |v| format!(" (series {v})"));
            eprintln!("{}{series}: {}", a.sweep, a.statement);
        }
        for r in &outcome.summary.refinements {
            eprintln!("refine {}: {}", r.name, r.statement);
        }
        let n = outcome.summary.cases.len();
        eprintln!("wrote {n} cases, summary.json and timings.json to {}", args.out.display());
    }
    Ok(if outcome.failed > 0 { Outcome::CheckFailed } else { Outcome::Success })
}

/// The mesh every view shares: views may differ in light, camera, material or placement,
/// not in the mesh itself.
fn shared_mesh(views: &[(String, Scene)]) -> anyhow::Result<Mesh> {
    let (first_name, first) = views.first().ok_or_else(|| anyhow::anyhow!("no views to refine for"))?;
    for (name, scene) in &views[1..] {
        if scene.object.mesh != first.object.mesh || scene.object.subdivide != first.object.subdivide {
            anyhow::bail!(
                "{name}: its mesh differs from {first_name}'s; refine one mesh seen in several views (sweep the \
                 light, the camera or the material, not object.mesh or object.subdivide)"
            );
        }
    }
    shading_study::load_mesh(first).with_context(|| format!("{first_name}: object.mesh"))
}

/// Writes a refinement's files into `dir`: refined.obj, refine.json and, per view,
/// heatmap-before.png, heatmap-after.png and wireframe.png (suffixed -k for view k when
/// there are several).
fn write_refinement(dir: &Path, refinement: &shading_study::Refinement) -> anyhow::Result<()> {
    shading_study::create_dir(dir)?;
    let comment = format!(
        "shading-study refine: {}\n{} vertices, {} triangles",
        refinement.report.source, refinement.report.refined.vertices, refinement.report.refined.triangles
    );
    shading_study::write_atomic(
        &dir.join("refined.obj"),
        shading_study::to_obj(&refinement.mesh, &comment).as_bytes(),
    )?;
    shading_study::write_atomic(&dir.join("refine.json"), shading_study::to_json(&refinement.report).as_bytes())?;
    let several = refinement.pictures.len() > 1;
    for (k, view) in refinement.pictures.iter().enumerate() {
        let suffix = if several { format!("-{k}") } else { String::new() };
        shading_study::write_png(&dir.join(format!("heatmap-before{suffix}.png")), &view.before)?;
        shading_study::write_png(&dir.join(format!("heatmap-after{suffix}.png")), &view.after)?;
        shading_study::write_png(&dir.join(format!("wireframe{suffix}.png")), &view.wireframe)?;
    }
    Ok(())
}

fn refine_timing(name: &str, refinement: &shading_study::Refinement) -> shading_study::RefineTiming {
    shading_study::RefineTiming {
        name: name.to_owned(),
        refine_ms: refinement.refine_ms,
        uniform_ms: refinement.uniform_ms,
        iterations: refinement.report.iterations.len() as u32,
    }
}

fn refine(args: &RefineArgs) -> anyhow::Result<Outcome> {
    // Bad input is reported before the GPU is opened.
    let (source, views, base_budget) = match (&args.scene, &args.suite, &args.sweep) {
        (Some(scene), _, _) => {
            let loaded = load(scene)?;
            (scene.display().to_string(), vec![("scene".to_owned(), loaded.scene)], shading_study::Budget::default())
        }
        (None, Some(suite), Some(sweep)) => {
            let loaded = load_suite(suite)?;
            let views = loaded.suite.sweep_views(sweep, &loaded.path, |p| loaded.read(p))?;
            (format!("{} sweep {sweep}", loaded.path.display()), views, loaded.suite.budget)
        }
        _ => unreachable!("clap requires --scene, or --suite with --sweep"),
    };
    let mesh = shared_mesh(&views)?;
    let options = shading_study::RefineOptions {
        budget: args.budget.over(base_budget),
        max_vertices: args.max_vertices,
        max_uniform_level: args.max_uniform_level,
        threshold: args.diff.threshold,
        heatmap_scale: args.diff.scale,
        ..Default::default()
    };
    let (ctx, renderer) = open_gpu()?;
    for (name, scene) in &views {
        scene.check_image_limit(name, ctx.max_image_dimension(), &ctx.report.name)?;
    }
    shading_study::create_dir(&args.out)?;
    let target = shading_study::RefineTarget {
        name: "refine".to_owned(),
        source,
        views: views.into_iter().map(|(name, scene)| shading_study::View { name, scene }).collect(),
        mesh,
    };
    let quiet = args.quiet;
    let progress = |line: &str| {
        if !quiet {
            eprintln!("{line}");
        }
    };
    let refinement = shading_study::refine(&ctx, &renderer, &target, &options, &progress)?;
    write_refinement(&args.out, &refinement)?;
    let timings = shading_study::TimingsReport {
        schema: shading_study::TIMINGS_SCHEMA.to_owned(),
        adapter: ctx.report.clone(),
        wall_ms: refinement.refine_ms + refinement.uniform_ms,
        stages: Default::default(),
        cases: Vec::new(),
        answers: Vec::new(),
        refinements: vec![refine_timing("refine", &refinement)],
    };
    shading_study::write_atomic(&args.out.join("timings.json"), shading_study::to_json(&timings).as_bytes())?;
    if !quiet {
        eprintln!(
            "refinement {:.1} s, uniform comparison {:.1} s; wrote refined.obj and refine.json to {}",
            refinement.refine_ms / 1e3,
            refinement.uniform_ms / 1e3,
            args.out.display()
        );
    }
    Ok(if refinement.report.meets_budget { Outcome::Success } else { Outcome::CheckFailed })
}

fn stability(out: &Path) -> anyhow::Result<Outcome> {
    let ctx = Context::new()?;
    let probe = shading_study::Probe::new(&ctx)?;
    let report = shading_study::stability(&probe, &ctx.report)?;
    if let Some(folder) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        shading_study::create_dir(folder)?;
    }
    shading_study::write_atomic(out, shading_study::to_json(&report).as_bytes())?;
    println!(
        "{:<24} {:>11} {:>11} {:>11} {:>11} {:>11}  verdict",
        "case", "colour", "diffuse", "specular", "n·l", "tolerance"
    );
    for c in &report.cases {
        let verdict = if c.passed {
            "ok"
        } else if c.finite {
            "over tolerance"
        } else {
            "NOT FINITE"
        };
        println!(
            "{:<24} {:>11.3e} {:>11.3e} {:>11.3e} {:>11.3e} {:>11.3e}  {verdict}",
            c.name, c.color_error, c.diffuse_error, c.specular_error, c.n_dot_l_error, c.tolerance
        );
    }
    Ok(if report.cases.iter().all(|c| c.passed) { Outcome::Success } else { Outcome::CheckFailed })
}

fn load_summary(path: &Path) -> anyhow::Result<shading_study::SummaryReport> {
    let text = shading_study::read_text(path)?;
    let summary: shading_study::SummaryReport = serde_json::from_str(&text).map_err(|e| {
        anyhow::anyhow!(
            "{}: line {} column {}: {e}; give a summary.json written by `shading-study run`",
            path.display(),
            e.line(),
            e.column()
        )
    })?;
    shading_study::check_schema(&summary, &path.display().to_string())?;
    Ok(summary)
}

fn check(args: &CheckArgs) -> anyhow::Result<Outcome> {
    let current = match &args.current {
        Some(path) => load_summary(path)?,
        None => {
            let scratch = tempfile::tempdir().context("a scratch folder for the check's run")?;
            let suite = std::ffi::OsString::from(&args.suite);
            let extra = ["--quiet".into(), "--repetitions".into(), "2".into(), "--suite".into(), suite];
            run_to(&run_args(extra), scratch.path())?.summary
        }
    };
    if args.bless {
        let failed: Vec<&str> = current.cases.iter().filter(|c| c.status != "ok").map(|c| c.id.as_str()).collect();
        if !failed.is_empty() {
            eprintln!(
                "not blessing: {} case(s) failed ({}); the baseline is unchanged",
                failed.len(),
                failed.join(", ")
            );
            return Ok(Outcome::CheckFailed);
        }
        if let Some(folder) = args.baseline.parent().filter(|p| !p.as_os_str().is_empty()) {
            shading_study::create_dir(folder)?;
        }
        shading_study::write_atomic(&args.baseline, shading_study::to_json(&current).as_bytes())?;
        eprintln!("blessed {} with {} cases", args.baseline.display(), current.cases.len());
        return Ok(Outcome::Success);
    }
    let baseline = load_summary(&args.baseline)?;
    let tolerances_path = args.tolerances.clone().unwrap_or_else(|| args.baseline.with_file_name("tolerances.json"));
    let tolerances = if tolerances_path.exists() || args.tolerances.is_some() {
        let text = shading_study::read_text(&tolerances_path)?;
        shading_study::Tolerances::from_json(&text, &tolerances_path.display().to_string())?
    } else {
        shading_study::Tolerances::default()
    };
    let result = shading_study::check(&baseline, &current, &tolerances);
    print!("{}", result.table(args.all));
    let worse = result
        .rows
        .iter()
        .filter(|r| matches!(r.verdict, shading_study::CheckVerdict::Worse | shading_study::CheckVerdict::Missing))
        .count();
    let improved = result.rows.iter().filter(|r| r.verdict == shading_study::CheckVerdict::Improved).count();
    println!(
        "{} rows compared: {worse} worse or missing, {improved} improved ({} on {} vs baseline on {})",
        result.rows.len(),
        current.adapter.name,
        current.adapter.backend,
        baseline.adapter.backend
    );
    Ok(if result.failed() { Outcome::CheckFailed } else { Outcome::Success })
}

fn diff_files(
    reference: &Path,
    test: &Path,
    out: &Path,
    options: DiffOptions,
    scale: f64,
    fail_above: &[(String, f64)],
) -> anyhow::Result<Outcome> {
    let (reference_frame, test_frame) =
        rayon::join(|| shading_study::load_png_frame(reference), || shading_study::load_png_frame(test));
    let (reference_frame, test_frame) = (reference_frame?, test_frame?);
    let diff = shading_study::diff(&reference_frame, &test_frame, &options, None)
        .with_context(|| format!("{} vs {}", reference.display(), test.display()))?;
    let names = [test.display().to_string(), reference.display().to_string()];
    let report = DiffReport::new(&diff, &names[1], &names[0], &options, scale);
    let images = shading_study::images(&diff, &reference_frame, &test_frame, scale, [&names[0], &names[1]]);
    shading_study::write_diff_outputs(out, &report, &images)?;
    let mut failed = false;
    for (metric, limit) in fail_above {
        let Some(value) = report.metric(metric) else {
            anyhow::bail!("--fail-above {metric}: the report has no {metric}");
        };
        if value > *limit {
            eprintln!("check failed: {metric} = {value} exceeds {limit}");
            failed = true;
        }
    }
    Ok(if failed { Outcome::CheckFailed } else { Outcome::Success })
}
