//! The `shading-study` command line: arguments in, library calls, exit code out.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context as _;
use clap::{Parser, Subcommand, ValueEnum};
use shading_study::{Context, Renderer, ShadingModel};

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
    /// Render every scene in a folder into OUT/<scene>/ (the default study).
    ///
    /// Example: shading-study run --scenes assets/scenes --out reports/latest
    Run(RunArgs),
}

#[derive(clap::Args)]
struct RunArgs {
    /// Folder of scene files (*.json).
    #[arg(long, default_value = "assets/scenes")]
    scenes: PathBuf,
    /// Output folder.
    #[arg(long, default_value = "reports/latest")]
    out: PathBuf,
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Render { scene, model, out }) => {
            // Bad input is reported before the GPU is opened: it needs no driver to diagnose.
            load(&scene).and_then(|loaded| {
                let (ctx, renderer) = open_gpu()?;
                render_loaded(&ctx, &renderer, &loaded, model.models(), &out).map(|_| ())
            })
        }
        Some(Command::Run(args)) => run(&args),
        None => run(&RunArgs { scenes: "assets/scenes".into(), out: "reports/latest".into() }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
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
    scene: shading_study::Scene,
    mesh: shading_study::Mesh,
}

fn load(scene_path: &Path) -> anyhow::Result<Loaded> {
    let scene = shading_study::load_scene(scene_path)?;
    let mesh = shading_study::load_mesh(&scene)?;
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

/// Renders a loaded scene into `out`, returning the written paths.
fn render_loaded(
    ctx: &Context,
    renderer: &Renderer,
    loaded: &Loaded,
    models: &[ShadingModel],
    out: &Path,
) -> anyhow::Result<Vec<PathBuf>> {
    let Loaded { path: scene_path, scene, mesh } = loaded;
    scene.check_image_limit(&scene_path.display().to_string(), ctx.max_image_dimension(), &ctx.report.name)?;
    shading_study::create_dir(out)?;
    let prepared = renderer.prepare(scene, mesh).with_context(|| format!("{}", scene_path.display()))?;
    let mut written = Vec::new();
    for &model in models {
        let frame = renderer.render(&prepared, model).with_context(|| format!("{}: {model}", scene_path.display()))?;
        let path = out.join(format!("{model}.png"));
        shading_study::write_frame_png(&path, &frame)?;
        written.push(path);
    }
    Ok(written)
}

fn run(args: &RunArgs) -> anyhow::Result<()> {
    let entries = std::fs::read_dir(&args.scenes).with_context(|| {
        format!("{}: cannot list scenes; run from the repository root or pass --scenes DIR", args.scenes.display())
    })?;
    let mut scenes: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    scenes.sort();
    if scenes.is_empty() {
        anyhow::bail!(
            "{}: no *.json scene files; add one (e.g. `{{}}` for the exercise) or pass --scenes DIR",
            args.scenes.display()
        );
    }
    let (ctx, renderer) = open_gpu()?;
    eprintln!("adapter: {} ({}, {})", ctx.report.name, ctx.report.backend, ctx.report.driver);
    for scene_path in &scenes {
        let stem = scene_path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let loaded = load(scene_path)?;
        let written = render_loaded(&ctx, &renderer, &loaded, &ShadingModel::ALL, &args.out.join(&stem))?;
        for path in written {
            eprintln!("wrote {}", path.display());
        }
    }
    Ok(())
}
