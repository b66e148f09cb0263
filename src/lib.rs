//! shading-study renders one scene twice with wgpu — per vertex (Gouraud, the exercise's
//! pipeline) and per fragment (Phong shading, the reference) on the very same uniforms —
//! so the error of interpolated lighting can be measured against per-pixel lighting.
//!
//! In your own test, render your scene both ways and hold Gouraud's error under a bound:
//!
//! ```
//! use shading_study::{MeshSource, Scene, Study};
//!
//! let study = Study::new()?; // the GPU wgpu picks (lavapipe or llvmpipe on a CPU)
//! let mut scene = Scene::default(); // the exercise's uniforms, camera and image
//! scene.object.mesh = MeshSource::Icosphere { level: 5 }; // 20 480 triangles
//! scene.directional_light.direction = [-0.4, 0.5, 0.8];
//! scene.material.shininess = 10.0;
//! let report = study.compare(&scene)?;
//! // Per-vertex lighting is within 2 levels of 255 here, and keeps every highlight.
//! assert!(report.color.max_channel.p99 <= 2.0 / 255.0, "p99 {}", report.color.max_channel.p99);
//! assert_eq!(report.highlights.as_ref().map(|h| h.totals.missed), Some(0));
//! # Ok::<(), shading_study::Error>(())
//! ```
//!
//! The pieces compose too: [`Context`] and [`Renderer`] render a [`Scene`] and [`Mesh`]
//! into [`Frame`]s, [`diff()`] compares two frames, [`run_suite`] runs a suite of sweeps
//! and [`check()`] compares a suite's [`SummaryReport`] with a baseline.
#![warn(missing_docs)]

mod allocator;
mod check;
mod diff;
mod findings;
mod frame;
mod gpu;
mod html;
mod io;
mod mesh;
mod report;
mod scene;
mod shading;
mod stability;
mod study;
mod uniforms;

pub use allocator::HugePages;
pub use check::{
    check, check_schema, Check, Row, SchemaMismatch, Tolerance, Tolerances, Verdict as CheckVerdict, CHECKED_METRICS,
};
pub use diff::{
    analyze, composite, diff, error_color, frame_from_rgb8, heatmap_image, heatmap_thumbnail, highlight_overlay,
    images, place_labels, statistics, verdict_color, Attribution, Compared, Coverage, Diff, DiffError, DiffImages,
    DiffOptions, ErrorMap, FractionAbove, HighlightAnalysis, Highlights, InLevels, Region, Statistics, TermWeights,
    Totals, Verdict, ATTENUATED_BELOW, BACKGROUND_CHECKER, COMPOSITE_MAX_HEIGHT, DEFAULT_PIXELS_PER_DEGREE,
    LEVEL_THRESHOLDS, MISSED_BELOW, OVERLAP_AT_LEAST, OVERSHOOT_ABOVE, PERCENTILES,
};
pub use findings::findings;
pub use frame::{to_level, Frame};
pub use gpu::{
    ids_source, padded_bytes_per_row, probe_source, shader_source, unpad_rows, AdapterReport, Context, GpuError,
    PassCost, PipelineKind, PipelineStatistics, PreparedScene, Probe, ProbeInput, ProbeOutput, Renderer, Timing,
    SHADER_FILES,
};
pub use html::index;
pub use io::{
    available_memory, builtin_scene, builtin_suite, builtin_suite_names, copy_atomic, create_dir, load_mesh,
    load_png_frame, load_scene, read_text, write_atomic, write_diff_outputs, write_frame_png, write_png, IoError,
};
pub use mesh::{
    angle_weighted_normals, icosphere, parse_obj, plane, subdivide, to_obj, uv_sphere, Conforming, Mesh, MeshError,
    Refiner,
};
pub use report::{
    to_json, AgainstReference, Answer, Budget, CaseMetrics, CaseSummary, CaseTimings, Choice, ColorError, DiffReport,
    DiffSettings, Evaluations, Failure, FlipSummary, Judged, JudgedMesh, Measured, MeshSize, ReferencePer,
    RefineIteration, RefineReport, RefineTiming, SeriesAnswer, Stages, SummaryReport, SweepSummary, TimedAnswer,
    TimedChoice, TimingsReport, UniformLevel, ViewJudged, DIFF_SCHEMA, METRICS, REFINE_SCHEMA, SUMMARY_SCHEMA,
    TIMINGS_SCHEMA,
};
pub use scene::{
    AmbientLight, Camera, DirectionalLight, Image, Material, MeshSource, Object, Rgb, Scene, SceneError, Transform,
};
pub use shading::{displayed, lighting, shade, unit, LightingParams, Shading, ShadingModel, Specialization};
pub use stability::{stability, StabilityCase, StabilityReport, STABILITY_SCHEMA};
pub use study::{
    answer, changes_mesh, describe, failures, parameter_name, plots, power_law, refine, required_edge_angles,
    run_suite, timed_answer, Candidate, CaseArtifacts, CaseSpec, Filmstrip, Plot, RefineOptions, RefineSpec,
    RefineTarget, Refinement, SceneSource, Series, Study, StudyOptions, SuiteFile, SuiteOutcome, Sweep, View,
    ViewPictures,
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
    /// A summary of another schema version.
    #[error(transparent)]
    Schema(#[from] SchemaMismatch),
    /// Two images that cannot be compared.
    #[error(transparent)]
    Diff(#[from] DiffError),
}
