//! Scale: pass costs against image size (Suzanne at 512² … 4096²) and against triangle
//! count (Suzanne subdivided 2 … 6 times, up to 4 M triangles), with the exponents of a
//! log-log fit (1 = linear) and the peak resident memory. Needs a GPU adapter (lavapipe
//! counts). Run with `cargo bench --bench scale`.

use std::time::Instant;

use shading_study::{diff, load_mesh, Context, DiffOptions, Renderer, Scene, ShadingModel};

/// Whole frames and maps in huge pages: far fewer page faults.
#[global_allocator]
static ALLOCATOR: shading_study::HugePages = shading_study::HugePages;

/// Peak resident set size of this process so far, MiB (Linux).
fn peak_rss_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let kib = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok());
    kib.unwrap_or(0.0) / 1024.0
}

/// Slope of the least-squares line through (ln x, ln y).
fn exponent(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|(x, y)| (x.ln(), y.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let cov: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let var: f64 = lx.iter().map(|x| (x - mx).powi(2)).sum();
    cov / var
}

struct Row {
    label: String,
    pixels: f64,
    triangles: f64,
    gouraud_ms: f64,
    phong_ms: f64,
    wall_ms: f64,
    rss_mib: f64,
}

fn case(ctx: &Context, renderer: &Renderer, label: &str, size: u32, subdivide: u32) -> Row {
    let start = Instant::now();
    let mut scene = Scene::default();
    scene.image.width = size;
    scene.image.height = size;
    scene.object.subdivide = subdivide;
    let mesh = load_mesh(&scene).unwrap();
    let prepared = renderer.prepare(&scene, &mesh).unwrap();
    let gpu_ms = |model| {
        let cost = renderer.measure(&prepared, model, 10).unwrap();
        cost.gpu_time_ms.map_or(f64::NAN, |t| t.median)
    };
    let (gouraud_ms, phong_ms) = (gpu_ms(ShadingModel::Gouraud), gpu_ms(ShadingModel::Phong));
    let g = renderer.render(&prepared, ShadingModel::Gouraud).unwrap();
    let p = renderer.render(&prepared, ShadingModel::Phong).unwrap();
    let d = diff(&p, &g, &DiffOptions { flip: false, ..Default::default() }, None).unwrap();
    std::hint::black_box(d.max_channel.p99);
    let _ = ctx;
    Row {
        label: label.to_owned(),
        pixels: f64::from(size) * f64::from(size),
        triangles: mesh.triangle_count() as f64,
        gouraud_ms,
        phong_ms,
        wall_ms: start.elapsed().as_secs_f64() * 1e3,
        rss_mib: peak_rss_mib(),
    }
}

fn print(rows: &[Row]) {
    println!(
        "  {:<26} {:>10} {:>10} {:>12} {:>12} {:>10} {:>10}",
        "case", "pixels", "triangles", "Gouraud GPU", "Phong GPU", "wall", "peak RSS"
    );
    for r in rows {
        println!(
            "  {:<26} {:>10.0} {:>10.0} {:>9.2} ms {:>9.2} ms {:>7.0} ms {:>6.0} MiB",
            r.label, r.pixels, r.triangles, r.gouraud_ms, r.phong_ms, r.wall_ms, r.rss_mib
        );
    }
}

fn main() {
    let ctx = Context::new().expect("the scale benchmark needs a GPU adapter (install mesa-vulkan-drivers)");
    let renderer = Renderer::new(&ctx).unwrap();
    println!("adapter: {} ({})", ctx.report.name, ctx.report.backend);

    let by_pixels: Vec<Row> =
        [512, 1024, 2048, 4096].iter().map(|&s| case(&ctx, &renderer, &format!("suzanne {s}²"), s, 0)).collect();
    println!("cost against image size (967 triangles):");
    print(&by_pixels);
    let fit = |rows: &[Row], x: fn(&Row) -> f64, y: fn(&Row) -> f64| {
        exponent(&rows.iter().map(|r| (x(r), y(r))).collect::<Vec<_>>())
    };
    println!(
        "  exponents against pixels: Gouraud GPU {:.2}, Phong GPU {:.2}, wall {:.2}",
        fit(&by_pixels, |r| r.pixels, |r| r.gouraud_ms),
        fit(&by_pixels, |r| r.pixels, |r| r.phong_ms),
        fit(&by_pixels, |r| r.pixels, |r| r.wall_ms)
    );

    let by_triangles: Vec<Row> = [2, 3, 4, 5, 6]
        .iter()
        .map(|&k| case(&ctx, &renderer, &format!("suzanne subdivided {k}×, 512²"), 512, k))
        .collect();
    println!("cost against triangles (512 × 512):");
    print(&by_triangles);
    println!(
        "  exponents against triangles: Gouraud GPU {:.2}, Phong GPU {:.2}, wall {:.2}",
        fit(&by_triangles, |r| r.triangles, |r| r.gouraud_ms),
        fit(&by_triangles, |r| r.triangles, |r| r.phong_ms),
        fit(&by_triangles, |r| r.triangles, |r| r.wall_ms)
    );
    println!("peak resident memory: {:.0} MiB", peak_rss_mib());
}
