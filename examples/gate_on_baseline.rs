//! A regression gate in a test of your own: render a scene both ways, and fail when
//! per-vertex lighting's error grew beyond its tolerance against the last blessed run.
//! `cargo run --release --example gate_on_baseline [baseline.json]` writes the baseline
//! when there is none and compares with it otherwise (exit 1 when worse).

use shading_study::{to_json, DiffReport, MeshSource, Metric, Scene, Study, Tolerances};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Mesa's CPU drivers print a harmless window-system warning without XDG_RUNTIME_DIR.
    let _runtime = shading_study::gpu::private_runtime_dir();
    let study = Study::new()?;
    let mut scene = Scene::default();
    scene.object.mesh = MeshSource::Icosphere { level: 4 };
    let current = study.compare(&scene)?;
    let path = std::env::args().nth(1).unwrap_or_else(|| "baseline.json".to_owned());
    let Ok(text) = std::fs::read_to_string(&path) else {
        std::fs::write(&path, to_json(&current))?;
        println!("no baseline: wrote {path} (p99 {:.2}/255)", current.color.max_channel.p99 * 255.0);
        return Ok(());
    };
    let baseline: DiffReport = serde_json::from_str(&text)?;
    let (now, then) = (current.color.max_channel.p99, baseline.color.max_channel.p99);
    let allowed = Tolerances::default().metrics[&Metric::P99].allowance(then);
    println!("p99 {:.3}/255 against {:.3}/255 (allowed +{:.3})", now * 255.0, then * 255.0, allowed * 255.0);
    if now > then + allowed {
        eprintln!("per-vertex lighting got worse than {path} allows");
        std::process::exit(1);
    }
    Ok(())
}
