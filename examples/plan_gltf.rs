//! Loads a glTF scene of several objects and plans its shading per object: which objects
//! can be lit per vertex, on how many vertices, and which need per-fragment lighting.
//! `cargo run --release --example plan_gltf [scene.json]` (the still life by default).

use std::path::PathBuf;

use shading_study::{load_scene, plan, Budget, Context, Renderer};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Mesa's CPU drivers print a harmless window-system warning without XDG_RUNTIME_DIR.
    let _runtime = shading_study::gpu::private_runtime_dir();
    let path = std::env::args()
        .nth(1)
        .map_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/still-life.json"), PathBuf::from);
    let scene = load_scene(&path)?; // reads the .glb it names: meshes, materials, lights, camera
    let ctx = Context::new()?;
    let renderer = Renderer::new(&ctx)?;
    let planned = plan(&ctx, &renderer, "plan", &scene, &Budget::default(), 3, 20)?;
    for object in &planned.report.objects {
        println!("{}: {:?}", object.name, object.chosen);
    }
    let (plan, phong) = (planned.report.plan.evaluations, planned.report.all_phong.evaluations);
    println!("{plan} lighting evaluations against all-Phong's {phong}");
    Ok(())
}
