//! shading-study renders one scene twice with wgpu — per vertex (Gouraud, the exercise's
//! pipeline) and per fragment (Phong shading, the reference) on the very same uniforms —
//! so the error of interpolated lighting can be measured against per-pixel lighting.
//!
//! ```no_run
//! use shading_study::{load_mesh, Context, Renderer, Scene, ShadingModel};
//!
//! let scene = Scene::default(); // the exercise: green Suzanne, light from above and behind
//! let mesh = load_mesh(&scene)?;
//! let ctx = Context::new()?;
//! let renderer = Renderer::new(&ctx)?;
//! let prepared = renderer.prepare(&scene, &mesh)?;
//! let gouraud = renderer.render(&prepared, ShadingModel::Gouraud)?;
//! let phong = renderer.render(&prepared, ShadingModel::Phong)?;
//! assert_eq!(gouraud.covered_count(), phong.covered_count());
//! # Ok::<(), shading_study::Error>(())
//! ```
#![warn(missing_docs)]

mod diff;
mod frame;
mod gpu;
mod io;
mod mesh;
mod report;
mod scene;
mod shading;
mod study;
mod uniforms;

pub use diff::{
    analyze, composite, diff, error_color, frame_from_rgb8, heatmap_image, highlight_overlay, images, statistics,
    verdict_color, Attribution, Diff, DiffError, DiffImages, DiffOptions, ErrorMap, FractionAbove, HighlightAnalysis,
    Highlights, InLevels, Region, Statistics, TermWeights, Totals, Verdict, ATTENUATED_BELOW, BACKGROUND_CHECKER,
    COMPOSITE_MAX_HEIGHT, DEFAULT_PIXELS_PER_DEGREE, LEVEL_THRESHOLDS, MISSED_BELOW, PERCENTILES,
};
pub use frame::{to_level, Frame};
pub use gpu::{
    padded_bytes_per_row, shader_source, unpad_rows, AdapterReport, Context, GpuError, PassCost, PipelineStatistics,
    PreparedScene, Renderer, Timing, SHADER_FILES,
};
pub use io::{
    create_dir, load_mesh, load_png_frame, load_scene, read_text, write_atomic, write_diff_outputs, write_frame_png,
    write_png, IoError,
};
pub use mesh::{angle_weighted_normals, icosphere, parse_obj, plane, subdivide, uv_sphere, Mesh, MeshError};
pub use report::{
    to_json, CaseMetrics, CaseSummary, CaseTimings, ColorError, DiffReport, DiffSettings, Evaluations, FlipSummary,
    SeriesAnswer, Stages, SummaryReport, SweepSummary, TimingsReport, DIFF_SCHEMA, METRICS, SUMMARY_SCHEMA,
    TIMINGS_SCHEMA,
};
pub use scene::{
    AmbientLight, Camera, DirectionalLight, Image, Material, MeshSource, Object, Rgb, Scene, SceneError, Transform,
};
pub use shading::{displayed, lighting, shade, LightingParams, Shading, ShadingModel, Specialization};
pub use study::{
    answer, plots, run_suite, Answer, Budget, CaseArtifacts, CaseSpec, Choice, Plot, Point, SceneSource, Series,
    StudyOptions, SuiteFile, SuiteOutcome, Sweep,
};
pub use uniforms::SceneUniforms;

/// Any failure of the library, each naming its input and a fix.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A scene file that cannot be used.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A mesh that cannot be used.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// A GPU failure, including a missing adapter.
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// A file that cannot be read or written.
    #[error(transparent)]
    Io(#[from] IoError),
    /// Two images that cannot be compared.
    #[error(transparent)]
    Diff(#[from] DiffError),
}
