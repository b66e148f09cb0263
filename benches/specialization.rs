//! Override constants against generated shader variants: what each costs to build and to
//! run. The study specializes its pipelines (which terms, how many lights of each kind) by
//! WGSL override constants on one module per model; the alternative is a module per
//! specialization with the values written in as constants. Build: a fresh device per
//! round (drivers cache pipelines in memory), Mesa's disk cache off, every specialization
//! of eight scenes built for both models, the minimum of 5 rounds. Run: the same scenes
//! rendered by both renderers give the same bytes, then their shipped passes are measured
//! in alternating submissions, the minimum of 6 × 10. Needs a GPU adapter (lavapipe
//! counts). Run with `cargo bench --bench specialization`.

use std::time::Instant;

use shading_study::{
    gpu::SpecializeBy, load_mesh, load_scene, scene::DirectionalSpec, scene::PointSpec, scene::Rgb, scene::Space,
    scene::SpotSpec, shading::Specialization, Context, Light, MeshSource, Renderer, Scene, ShadingModel,
};

const MODES: [(SpecializeBy, &str); 2] =
    [(SpecializeBy::OverrideConstants, "override constants"), (SpecializeBy::GeneratedSource, "generated variants")];

fn point(k: usize) -> Light {
    let angle = k as f64 * 0.8;
    Light::Point(PointSpec {
        position: [1.2 * angle.cos(), 1.2 * angle.sin(), 1.5],
        intensity: 0.1,
        space: Space::World,
        ..PointSpec::default()
    })
}

/// Scenes whose specializations differ: the built-in ones, a term switched off, and
/// lists of up to 8 lights of every kind.
fn scenes() -> Vec<(String, Scene)> {
    let mut out: Vec<(String, Scene)> = ["exercise", "exercise-point-lights", "point-light", "spot-light"]
        .iter()
        .map(|name| {
            let path = format!("{}/assets/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
            (name.to_string(), load_scene(std::path::Path::new(&path)).expect("a shipped scene"))
        })
        .collect();
    let mut no_specular = Scene::default();
    no_specular.material.ks = 0.0;
    out.push(("exercise, ks = 0".into(), no_specular));
    let eight = Scene { lights: (0..8).map(point).collect(), ..Scene::default() };
    out.push(("exercise + 8 point".into(), eight));
    let mixed = Scene {
        lights: vec![
            Light::Directional(DirectionalSpec { direction: [0.3, -0.2, -1.0], intensity: 0.3, ..Default::default() }),
            point(0),
            point(1),
            Light::Spot(SpotSpec { position: [0.0, 0.0, 2.0], direction: [0.0, 0.0, -1.0], ..Default::default() }),
        ],
        ..Scene::default()
    };
    out.push(("exercise + 1 dir, 2 point, 1 spot".into(), mixed));
    let mut sphere = Scene::default();
    sphere.object.mesh = MeshSource::Icosphere { level: 7 };
    sphere.ambient_light.color = Rgb([0.0; 3]);
    sphere.lights = (0..8).map(point).collect();
    out.push(("icosphere 7, no ambient + 8 point".into(), sphere));
    out
}

fn main() {
    // Mesa's shader cache on disk would make every build after the first a lookup.
    std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true");
    let _runtime = shading_study::gpu::private_runtime_dir();
    let scenes = scenes();
    let specializations: Vec<Specialization> = scenes.iter().map(|(_, s)| Specialization::for_scene(s)).collect();

    let mut build_ms = [f64::INFINITY; 2];
    let mut adapter = String::new();
    for _ in 0..5 {
        for (m, &(by, _)) in MODES.iter().enumerate() {
            let ctx = Context::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
            adapter = format!("{} ({})", ctx.report.name, ctx.report.backend);
            let start = Instant::now();
            let renderer = Renderer::specializing_by(&ctx, by).unwrap();
            for &s in &specializations {
                renderer.build_pipelines(s).unwrap();
            }
            build_ms[m] = build_ms[m].min(start.elapsed().as_secs_f64() * 1e3);
        }
    }
    println!("adapter: {adapter}");
    println!("\nbuild: {} specializations × 2 models × (instrumented, shipped)", specializations.len());
    for (m, (_, name)) in MODES.iter().enumerate() {
        println!("  {name:<20} {:>8.1} ms", build_ms[m]);
    }
    println!("  generated / override: {:.2}", build_ms[1] / build_ms[0]);

    let ctx = Context::new().unwrap();
    let renderers = MODES.map(|(by, _)| Renderer::specializing_by(&ctx, by).unwrap());
    let prepared: Vec<Vec<_>> = renderers
        .iter()
        .map(|r| scenes.iter().map(|(_, s)| r.prepare(s, &load_mesh(s).unwrap()).unwrap()).collect())
        .collect();
    for (k, (name, _)) in scenes.iter().enumerate() {
        for model in ShadingModel::ALL {
            let [a, b] = [0, 1].map(|m| renderers[m].render_shipped(&prepared[m][k], model).unwrap());
            assert!(a == b, "{name}, {}: the two specializations render different pixels", model.name());
        }
    }
    println!("\nrun: both give the same bytes for every scene and model; shipped pass, minimum of 60");
    let mut best = [vec![f64::INFINITY; scenes.len() * 2], vec![f64::INFINITY; scenes.len() * 2]];
    for round in 0..6 {
        // Each renderer goes first in half the rounds.
        for m in [round % 2, 1 - round % 2] {
            let passes: Vec<_> = prepared[m].iter().flat_map(|p| ShadingModel::ALL.map(|model| (p, model))).collect();
            let measured = renderers[m].measure_interleaved(&passes, 10).unwrap();
            for (slot, cost) in best[m].iter_mut().zip(&measured.costs) {
                *slot = slot.min(cost.gpu_time_ms.as_ref().map_or(f64::NAN, |t| t.min));
            }
        }
    }
    println!("{:<36} {:>7}  {:>10}  {:>10}  {:>6}", "scene", "model", "override", "generated", "ratio");
    let mut ratios = Vec::new();
    for (k, (name, _)) in scenes.iter().enumerate() {
        for (j, model) in ShadingModel::ALL.iter().enumerate() {
            let (o, g) = (best[0][2 * k + j], best[1][2 * k + j]);
            ratios.push(g / o);
            println!("{name:<36} {:>7}  {o:>7.3} ms  {g:>7.3} ms  {:>6.3}", model.name(), g / o);
        }
    }
    let geometric = (ratios.iter().map(|r| r.ln()).sum::<f64>() / ratios.len() as f64).exp();
    println!("geometric mean of generated / override: {geometric:.3}");
}
