//! Renders the exercise scene per vertex and per fragment, diffs the two frames and writes
//! the error heatmap: `cargo run --release --example render_and_diff [heatmap.png]`.

use shading_study::{diff, heatmap_image, load_mesh, Context, DiffOptions, Renderer, Scene, ShadingModel};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Mesa's CPU drivers print a harmless window-system warning without XDG_RUNTIME_DIR.
    let _runtime = shading_study::gpu::private_runtime_dir();
    // The GPU wgpu's environment picks; a wgpu application passes its own device to
    // `Context::from_device(device, queue)` instead.
    let ctx = Context::new()?;
    let renderer = Renderer::new(&ctx)?;
    let scene = Scene::default(); // the exercise: Suzanne, one directional light, shininess 60
    let prepared = renderer.prepare(&scene, &load_mesh(&scene)?)?;
    let gouraud = renderer.render(&prepared, ShadingModel::Gouraud)?;
    let phong = renderer.render(&prepared, ShadingModel::Phong)?;
    let d = diff(&phong, &gouraud, &DiffOptions::default(), None)?;
    let missed = d.highlights.as_ref().map_or(0, |h| h.highlights.totals.missed);
    println!(
        "p99 {:.1}/255, largest {:.1}/255, {missed} highlights missed",
        d.max_channel.p99 * 255.0,
        d.max_channel.max * 255.0
    );
    let out = std::env::args().nth(1).unwrap_or_else(|| "heatmap.png".to_owned());
    heatmap_image(&d.error, 0.25).save(&out)?;
    println!("wrote {out}");
    Ok(())
}
