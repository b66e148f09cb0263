//! Helpers every test shares: one GPU for the whole test binary, the command line, the
//! exercise mesh, coverage masks, JSON keys, and the f64 screen-space geometry the oracles
//! need.

use std::sync::OnceLock;

use assert_cmd::Command;
use glam::{DVec2, DVec3, DVec4};
use shading_study::{Context, Frame, Mesh, Renderer, Scene};

/// The `shading-study` binary, run from the crate's folder (where its default paths
/// point).
pub fn study() -> Command {
    let mut command = Command::cargo_bin("shading-study").unwrap();
    command.current_dir(env!("CARGO_MANIFEST_DIR"));
    command
}

/// The exercise's mesh, Suzanne, as the default scene builds it.
pub fn suzanne() -> Mesh {
    shading_study::load_mesh(&Scene::default()).unwrap()
}

/// A mesh position in f64.
pub fn v(p: [f32; 3]) -> DVec3 {
    DVec3::from(p.map(f64::from))
}

/// Which pixels a frame covers.
pub fn coverage(frame: &Frame) -> Vec<bool> {
    (0..frame.color.len()).map(|i| frame.is_covered(i)).collect()
}

/// Every object key in a JSON value, depth first.
pub fn collect_keys(value: &serde_json::Value, visit: &mut impl FnMut(&str)) {
    match value {
        serde_json::Value::Object(map) => {
            for (key, inner) in map {
                visit(key);
                collect_keys(inner, visit);
            }
        }
        serde_json::Value::Array(items) => items.iter().for_each(|v| collect_keys(v, visit)),
        _ => {}
    }
}

/// The device every GPU test in a binary shares. Panics (never skips) without an adapter.
pub fn gpu() -> &'static (Context, Renderer) {
    static GPU: OnceLock<(Context, Renderer)> = OnceLock::new();
    GPU.get_or_init(|| {
        let ctx = Context::new().unwrap_or_else(|e| {
            panic!("GPU tests need an adapter ({e}); install mesa-vulkan-drivers or run with WGPU_BACKEND=gl")
        });
        let renderer = Renderer::new(&ctx).expect("pipelines compile");
        eprintln!("GPU tests on {} ({})", ctx.report.name, ctx.report.backend);
        (ctx, renderer)
    })
}

/// An object-space point projected the way the GPU does: pixel coordinates (top-left
/// origin) and the clip-space w used for perspective-correct interpolation.
pub struct Projected {
    pub pixel: DVec2,
    pub w: f64,
}

pub fn project(scene: &Scene, object_point: [f32; 3]) -> Projected {
    let p = DVec3::from(object_point.map(f64::from));
    let clip = scene.projection_matrix() * scene.model_view_matrix() * DVec4::from((p, 1.0));
    let ndc = clip.truncate() / clip.w;
    let (w, h) = (f64::from(scene.image.width), f64::from(scene.image.height));
    Projected { pixel: DVec2::new((ndc.x + 1.0) * 0.5 * w, (1.0 - ndc.y) * 0.5 * h), w: clip.w }
}

/// Screen-space barycentric coordinates of `point` in triangle (a, b, c).
pub fn barycentric(a: DVec2, b: DVec2, c: DVec2, point: DVec2) -> [f64; 3] {
    let area = (b - a).perp_dot(c - a);
    let l0 = (b - point).perp_dot(c - point) / area;
    let l1 = (c - point).perp_dot(a - point) / area;
    [l0, l1, 1.0 - l0 - l1]
}

/// Where a pixel centre lies relative to a mesh's triangles on screen.
#[derive(Debug, PartialEq)]
pub enum Inside {
    /// Inside triangle `t` by at least the margin, with these barycentrics.
    Yes { triangle: usize, barycentric: [f64; 3] },
    /// Outside every triangle by at least the margin.
    No,
    /// Within the margin of an edge: the rasterizer's f32 arithmetic may go either way.
    Edge,
}

/// Classifies pixel (x, y)'s centre. `margin` is in pixels.
pub fn classify(scene: &Scene, mesh: &Mesh, x: u32, y: u32, margin: f64) -> Inside {
    let centre = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
    let mut near_edge = false;
    for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
        let [a, b, c] = [0, 1, 2].map(|k| project(scene, mesh.positions[tri[k] as usize]).pixel);
        let lambda = barycentric(a, b, c, centre);
        // Signed distance in pixels from the centre to each edge: λ_k · 2A / |opposite edge|.
        let double_area = (b - a).perp_dot(c - a).abs();
        let distances = [(b, c), (c, a), (a, b)].map(|(p, q)| (q - p).length());
        let distances: Vec<f64> = distances.iter().zip(lambda).map(|(len, l)| l * double_area / len).collect();
        let min = distances.iter().cloned().fold(f64::INFINITY, f64::min);
        if min >= margin {
            return Inside::Yes { triangle: t, barycentric: lambda };
        }
        if min > -margin {
            near_edge = true;
        }
    }
    if near_edge {
        Inside::Edge
    } else {
        Inside::No
    }
}

/// A PNG the study wrote, decoded: it exists, decodes, has `size` when one is given, and is
/// not one flat colour (an empty picture).
pub fn png(path: &std::path::Path, size: Option<(u32, u32)>) -> image::RgbImage {
    let image = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgb8();
    if let Some(size) = size {
        assert_eq!(image.dimensions(), size, "{}", path.display());
    }
    let first = image.get_pixel(0, 0);
    assert!(image.pixels().any(|p| p != first), "{}: one flat colour", path.display());
    image
}

/// A suite file run as `run` does, quietly, with one repetition and without FLIP: what
/// tests that read a run's answers need, fast.
pub fn run_quick(
    suite: &std::path::Path,
    out: &std::path::Path,
) -> Result<shading_study::study::SuiteOutcome, shading_study::Error> {
    let settings = shading_study::jobs::RunSettings {
        suite: suite.to_str().unwrap().into(),
        repetitions: 1,
        finalist_repetitions: 1,
        flip: false,
        ..Default::default()
    };
    shading_study::jobs::run_suite_to(&settings, out, &shading_study::jobs::Quiet)
}
