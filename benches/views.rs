//! Meshes for a whole range of views, five ways, on the exercise's Suzanne turning a full
//! circle about y under the exercise's light, and on the Stanford bunny turning the same
//! way: refinement over the range (searched and certified), the mesh the fitted highlight
//! law asks for (edges under 6.5° · m^−0.46 of normal angle), the classic vertex rule (two
//! vertices across the highlight's half-peak width), refinement for the one view at 0°, and
//! uniform subdivision. For each: vertices, rounds, wall time, and the worst of 24 views
//! drawn at random from the range (seed 1001, a draw none of them used). Targets for
//! Suzanne's refinement over the range: every held-out view meets the default budget, with
//! at most 10 % of the uniform mesh's vertices (≤ 198 000) in under 2 minutes. Needs a GPU
//! adapter. Run with `cargo bench --bench views [-- suzanne|bunny]`.

use std::time::Instant;

use shading_study::{
    load_mesh, mesh::split_to_edge_angle, mesh::subdivide, mesh::subdivided_origins, presentation::count, refine,
    report::RangeView, scene::ViewRange, study::judge_range_views, study::law_edge_angle_deg, study::random_views,
    study::vertex_rule_edge_angle_deg, study::DeclaredViews, study::View, Context, MeshSource, RefineOptions,
    RefineTarget, Renderer, Scene,
};

#[global_allocator]
static ALLOCATOR: shading_study::HugePages = shading_study::HugePages;

const HELD_OUT_VIEWS: usize = 24;
const HELD_OUT_SEED: u64 = 1001;
/// The largest mesh a rule may ask for here before it is stopped.
const RULE_CAP: usize = 4_000_000;

struct Row {
    name: String,
    vertices: usize,
    rounds: String,
    seconds: f64,
    held_out: Vec<RangeView>,
}

fn worst(views: &[RangeView]) -> (&RangeView, usize) {
    let failing = views.iter().filter(|v| !v.judged.failures.is_empty()).count();
    (views.iter().max_by(|a, b| a.load.total_cmp(&b.load)).expect("views"), failing)
}

fn bench(ctx: &Context, renderer: &Renderer, name: &str, scene: Scene) {
    let mesh = load_mesh(&scene).expect("the mesh loads");
    let range = ViewRange::parse("rotation_y_deg=0:360").expect("a range");
    let declared = DeclaredViews::new(scene.clone(), range.clone());
    let options = RefineOptions { max_uniform_level: 0, ..RefineOptions::default() };
    let held_out = random_views(&range, HELD_OUT_VIEWS, HELD_OUT_SEED);
    let judge = |candidate: &shading_study::Mesh, origin: &[u32]| {
        judge_range_views(renderer, &declared, &mesh, candidate, origin, &held_out, &options).expect("judged")
    };
    let mut rows = Vec::new();

    let started = Instant::now();
    let target = RefineTarget {
        name: "range".into(),
        source: name.into(),
        views: Vec::new(),
        mesh: mesh.clone(),
        range: Some(declared.clone()),
    };
    let r = refine(ctx, renderer, &target, &options, &shading_study::study::Silent).expect("refined");
    let seconds = started.elapsed().as_secs_f64();
    let range = r.report.range.as_ref().expect("a range report");
    let bound = range.bound.map_or(String::new(), |b| {
        format!("bound ({}, {} vertices) + ", count(b.rounds as usize, "CPU round"), b.vertices)
    });
    rows.push(Row {
        name: format!("refined over the range ({})", r.report.verdict.name()),
        vertices: r.mesh.vertex_count(),
        rounds: format!(
            "{bound}{}, {}",
            count(r.report.iterations.len() - 1, "round"),
            count(range.searches.len(), "search")
        ),
        seconds,
        held_out: judge(&r.mesh, &r.origin),
    });

    let m = scene.material.shininess;
    for (label, angle) in
        [("the highlight law's mesh", law_edge_angle_deg(m)), ("the vertex rule's mesh", vertex_rule_edge_angle_deg(m))]
    {
        let started = Instant::now();
        let (conforming, rounds) = split_to_edge_angle(&mesh, angle, RULE_CAP);
        let seconds = started.elapsed().as_secs_f64();
        rows.push(Row {
            name: format!("{label} (edges ≤ {angle:.2}°)"),
            vertices: conforming.mesh.vertex_count(),
            rounds: count(rounds as usize, "round"),
            seconds,
            held_out: judge(&conforming.mesh, &conforming.origin),
        });
    }

    let started = Instant::now();
    let single = RefineTarget {
        name: "one view".into(),
        source: name.into(),
        views: vec![View { name: "0°".into(), scene: scene.clone() }],
        mesh: mesh.clone(),
        range: None,
    };
    let one = refine(ctx, renderer, &single, &options, &shading_study::study::Silent).expect("refined");
    rows.push(Row {
        name: "refined for the view at 0°".into(),
        vertices: one.mesh.vertex_count(),
        rounds: count(one.report.iterations.len() - 1, "round"),
        seconds: started.elapsed().as_secs_f64(),
        held_out: judge(&one.mesh, &one.origin),
    });

    rows.extend(uniform_rows(&mesh, &judge));
    print_table(ctx, name, &rows);
}

/// Uniform subdivision from level 3 up to the first that holds in every held-out view.
fn uniform_rows(
    mesh: &shading_study::Mesh,
    judge: &dyn Fn(&shading_study::Mesh, &[u32]) -> Vec<RangeView>,
) -> Vec<Row> {
    let mut rows = Vec::new();
    for level in 3..=6 {
        let started = Instant::now();
        let subdivided = subdivide(mesh, level);
        let origin = subdivided_origins(mesh, level);
        let held = judge(&subdivided, &origin);
        let meets = held.iter().all(|v| v.judged.failures.is_empty());
        rows.push(Row {
            name: format!("uniform subdivide {level}"),
            vertices: subdivided.vertex_count(),
            rounds: "—".into(),
            seconds: started.elapsed().as_secs_f64(),
            held_out: held,
        });
        if meets {
            break;
        }
    }
    rows
}

/// The rows as a Markdown table, under a line naming the adapter and the held-out draw.
fn print_table(ctx: &Context, name: &str, rows: &[Row]) {
    println!(
        "{name}, turning 0–360° about y, on {} ({}); held out: {HELD_OUT_VIEWS} views, seed {HELD_OUT_SEED}",
        ctx.report.name, ctx.report.backend
    );
    println!("| mesh | vertices | rounds | time | worst held-out view | highlight error there | held-out views over budget |");
    println!("|---|---|---|---|---|---|---|");
    for row in rows {
        let (w, failing) = worst(&row.held_out);
        println!(
            "| {} | {} | {} | {:.1} s | {} ({:.2} of the budget, {}) | {:.1}/255 | {failing} of {} |",
            row.name,
            row.vertices,
            row.rounds,
            row.seconds,
            w.judged.view,
            w.load,
            w.criterion.name(),
            w.judged.measured.highlight_max * 255.0,
            row.held_out.len()
        );
    }
    let uniform = rows.iter().rev().find(|r| r.name.starts_with("uniform")).expect("uniform rows");
    println!(
        "refined over the range: {:.1} % of {}'s vertices",
        100.0 * rows[0].vertices as f64 / uniform.vertices as f64,
        uniform.name
    );
}

fn main() {
    let _runtime = shading_study::gpu::private_runtime_dir();
    let which: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with('-')).collect();
    let ctx = Context::new().expect("a GPU adapter (install mesa-vulkan-drivers)");
    let renderer = Renderer::new(&ctx).expect("pipelines compile");
    let wants = |name: &str| which.is_empty() || which.iter().any(|w| w == name);
    if wants("suzanne") {
        bench(&ctx, &renderer, "Suzanne", Scene::default());
    }
    if wants("bunny") {
        let mut scene = Scene::default();
        scene.object.mesh = MeshSource::Obj(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/bunny.obj").into());
        bench(&ctx, &renderer, "the bunny", scene);
    }
}
