//! Cost per light: both shipped pipelines' GPU time and lighting evaluations with 1, 2, 4
//! and 8 lights (the exercise's directional light and 0, 1, 3, 7 point lights), on the
//! exercise mesh (Suzanne, 507
//! vertices) and on a fine icosphere (level 7, 163 842 vertices). All ten passes of a mesh
//! are measured together, their repetitions interleaved, so drift hits them alike; the
//! minimum of 20 is reported, and the added time per light from a least-squares line.
//! The classic case for vertex lighting: its cost grows with vertices × lights, Phong's
//! with pixels × lights. Writes the curves to `cost-per-light-time.png` and
//! `cost-per-light-evaluations.png` in `$BENCH_OUT` (default `target/bench`). Needs a GPU
//! adapter (lavapipe counts). Run with `cargo bench --bench lights`.

use shading_study::{
    io::write_png, load_mesh, presentation::cost_per_light, presentation::CostCurve, scene::PointSpec, scene::Space,
    Context, Light, MeshSource, Renderer, Scene, ShadingModel,
};

/// Whole frames and maps in huge pages: far fewer page faults.
#[global_allocator]
static ALLOCATOR: shading_study::HugePages = shading_study::HugePages;

/// Lights in all, the exercise's directional one included.
const COUNTS: [usize; 4] = [1, 2, 4, 8];

/// The exercise's light and `n − 1` dim point lights around the object, in front of it.
fn with_lights(mut scene: Scene, n: usize) -> Scene {
    let points = n - 1;
    scene.lights = (0..points)
        .map(|k| {
            let angle = k as f64 / points as f64 * std::f64::consts::TAU;
            Light::Point(PointSpec {
                position: [1.2 * angle.cos(), 1.2 * angle.sin(), 1.5],
                intensity: 0.1,
                space: Space::World,
                ..PointSpec::default()
            })
        })
        .collect();
    scene
}

/// Slope of the least-squares line through the points.
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (mx, my) = (points.iter().map(|p| p.0).sum::<f64>() / n, points.iter().map(|p| p.1).sum::<f64>() / n);
    let cov: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    cov / points.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>()
}

fn main() {
    let _runtime = shading_study::gpu::private_runtime_dir();
    let ctx = Context::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
    let renderer = Renderer::new(&ctx).unwrap();
    println!("adapter: {} ({})", ctx.report.name, ctx.report.backend);
    let mut time_curves = Vec::new();
    let mut evaluation_curves = Vec::new();
    let mut icosphere = Scene::default();
    icosphere.object.mesh = MeshSource::Icosphere { level: 7 };
    for (name, base) in [("Suzanne (exercise)", Scene::default()), ("icosphere level 7", icosphere)] {
        let scenes: Vec<Scene> = COUNTS.iter().map(|&n| with_lights(base.clone(), n)).collect();
        let mesh = load_mesh(&base).unwrap();
        let prepared: Vec<_> = scenes.iter().map(|s| renderer.prepare(s, &mesh).unwrap()).collect();
        let passes: Vec<_> = prepared.iter().flat_map(|p| ShadingModel::ALL.map(|model| (p, model))).collect();
        let measured = renderer.measure_interleaved(&passes, 20).unwrap();
        println!("\n{name}: {} vertices, {} triangles", mesh.vertex_count(), mesh.triangle_count());
        println!("lights  Gouraud ms  Phong ms  Phong/Gouraud  vertex invocations  fragment invocations");
        let mut lines = [Vec::new(), Vec::new()];
        let mut evaluations = [Vec::new(), Vec::new()];
        for (k, &n) in COUNTS.iter().enumerate() {
            let (g, p) = (&measured.costs[2 * k], &measured.costs[2 * k + 1]);
            let ms = |c: &shading_study::gpu::PassCost| c.gpu_time_ms.as_ref().map_or(f64::NAN, |t| t.min);
            let stats = |c: &shading_study::gpu::PassCost, f: fn(&shading_study::gpu::PipelineStatistics) -> u64| {
                c.pipeline_statistics.as_ref().map_or("—".to_owned(), |s| f(s).to_string())
            };
            lines[0].push((n as f64, ms(g)));
            lines[1].push((n as f64, ms(p)));
            // One evaluation per light, the exercise's own included, per invocation.
            let invocations = |c: &shading_study::gpu::PassCost,
                               f: fn(&shading_study::gpu::PipelineStatistics) -> u64| {
                c.pipeline_statistics.as_ref().map_or(f64::NAN, |s| f(s) as f64 * n as f64)
            };
            evaluations[0].push((n as f64, invocations(g, |s| s.vertex_shader_invocations)));
            evaluations[1].push((n as f64, invocations(p, |s| s.fragment_shader_invocations)));
            println!(
                "{n:>6}  {:>10.3}  {:>8.3}  {:>13.2}  {:>18}  {:>20}",
                ms(g),
                ms(p),
                ms(p) / ms(g),
                stats(g, |s| s.vertex_shader_invocations),
                stats(p, |s| s.fragment_shader_invocations)
            );
        }
        let (g, p) = (slope(&lines[0]), slope(&lines[1]));
        println!(
            "added per light: Gouraud {g:.3} ms ({:.1} % of its pass with one light), Phong {p:.3} ms ({:.1} %)",
            100.0 * g / lines[0][0].1,
            100.0 * p / lines[1][0].1
        );
        for (k, gouraud) in [true, false].into_iter().enumerate() {
            time_curves.push(CostCurve { mesh: name.to_owned(), gouraud, points: lines[k].clone() });
            evaluation_curves.push(CostCurve { mesh: name.to_owned(), gouraud, points: evaluations[k].clone() });
        }
    }
    let out = std::path::PathBuf::from(std::env::var("BENCH_OUT").unwrap_or_else(|_| "target/bench".to_owned()));
    std::fs::create_dir_all(&out).unwrap();
    for (file, axis, curves) in [
        ("cost-per-light-time.png", "GPU time per pass, ms", &time_curves),
        ("cost-per-light-evaluations.png", "lighting evaluations (invocations × lights)", &evaluation_curves),
    ] {
        let image = cost_per_light(axis, curves).expect("the figure draws");
        write_png(&out.join(file), &image).unwrap();
        println!("wrote {}", out.join(file).display());
    }
}
