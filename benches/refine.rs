//! Refinement against uniform subdivision, on the exercise scene at 512² under the default
//! budget: the adaptive mesh's vertices against the coarsest uniform subdivision meeting
//! the same budget (the peer, measured in the same run), the rounds it took, and the wall
//! time of the refinement against that of judging the uniform levels. Targets: at most a
//! quarter of the uniform mesh's vertices, at most ten rounds, under 30 s. Needs a GPU
//! adapter. Run with `cargo bench --bench refine`.

use shading_study::{load_mesh, refine, study::View, Context, RefineOptions, RefineTarget, Renderer, Scene};

#[global_allocator]
static ALLOCATOR: shading_study::HugePages = shading_study::HugePages;

const RUNS: usize = 5;

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

fn main() {
    let ctx = Context::new().expect("a GPU adapter (install mesa-vulkan-drivers)");
    let renderer = Renderer::new(&ctx).expect("pipelines compile");
    let scene = Scene::default();
    let target = RefineTarget {
        name: "bench".into(),
        source: "the exercise scene".into(),
        mesh: load_mesh(&scene).unwrap(),
        views: vec![View { name: "scene".into(), scene }],
        range: None,
    };
    let options = RefineOptions::default();
    let mut refine_ms = Vec::new();
    let mut uniform_ms = Vec::new();
    let mut last = None;
    for _ in 0..RUNS {
        let r = refine(&ctx, &renderer, &target, &options, &shading_study::study::Silent).unwrap();
        refine_ms.push(r.refine_ms);
        uniform_ms.push(r.uniform_ms);
        last = Some(r.report);
    }
    let report = last.expect("at least one run");
    let uniform = report.uniform.iter().find(|u| u.meets_budget).or(report.uniform.last()).expect("level 0");
    let rounds = report.iterations.len() - 1;
    let (refine_ms, uniform_ms) = (median(refine_ms), median(uniform_ms));
    println!(
        "refine on {} ({}), exercise scene 512², default budget, median of {RUNS} runs",
        ctx.report.name, ctx.report.backend
    );
    println!("  adaptive: {} vertices after {rounds} rounds, {}", report.refined.vertices, report.verdict.name());
    println!(
        "  uniform:  {} vertices at subdivide {} ({})",
        uniform.mesh.vertices,
        uniform.subdivide,
        if uniform.meets_budget {
            "the coarsest meeting the budget"
        } else {
            "the finest tried; it does not meet the budget"
        }
    );
    println!(
        "  vertices: {:.4} of uniform's (target ≤ 0.25) — {:.0}× fewer",
        report.vertex_ratio,
        1.0 / report.vertex_ratio
    );
    println!("  rounds:   {rounds} (target ≤ 10)");
    println!(
        "  time:     refinement {:.2} s (target < 30 s), judging the uniform levels {:.2} s: {:.2}× of it",
        refine_ms / 1e3,
        uniform_ms / 1e3,
        refine_ms / uniform_ms
    );
}
