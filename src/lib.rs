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
//! and [`check()`] compares a suite's [`SummaryReport`] with a baseline; [`app`] holds
//! what each command of the `shading-study` binary does.
#![warn(missing_docs)]

// In the order data flows: scene → mesh → gpu → diff → report → study → presentation →
// application. A module uses only those above it (io, the filesystem edge, and the
// vocabulary modules frame, metric and layout sit beside the flow).
mod allocator;
pub mod app;
mod asset;
mod check;
mod diff;
mod frame;
mod fuzzy;
mod gpu;
mod grade;
mod io;
mod layout;
mod mesh;
mod metric;
mod presentation;
mod report;
mod scene;
mod shader;
mod shading;
pub mod shard;
mod shown;
mod stability;
mod study;
mod uniforms;

pub use allocator::HugePages;
pub use asset::{glb_container, gltf_material, import as import_gltf, GltfFile, Imported, MAX_SHININESS};
pub use check::{check, check_schema, Check, Row, SchemaMismatch, Tolerance, Tolerances, Verdict as CheckVerdict};
pub use diff::{
    analyze, diff, frame_from_rgb8, max_reduce, reduce_to_height, statistics, Attribution, BandedDiff, Compared,
    Coverage, Diff, DiffError, DiffOptions, DisplayedColours, ErrorMap, FractionAbove, HighlightAnalysis, Highlights,
    InLevels, Region, Statistics, TermWeights, Totals, Verdict, ATTENUATED_BELOW, DEFAULT_HEATMAP_SCALE,
    DEFAULT_PIXELS_PER_DEGREE, LEVEL_THRESHOLDS, LIGHT_POOL_THRESHOLD, MISSED_BELOW, OVERLAP_AT_LEAST, OVERSHOOT_ABOVE,
    PERCENTILES,
};
pub use frame::{to_level, Frame};
pub use fuzzy::{measure as fuzzy_measure, Fuzzy, FuzzyResult, Range};
pub use gpu::{
    generated_source, ids_source, median_interval_rank, minimum_interval_rank, padded_bytes_per_row, probe_source,
    shader_source, user_fragment_source, AdapterReport, Context, GpuError, Interleaved, PassCost, PipelineKind,
    PipelineStatistics, PreparedScene, Probe, ProbeInput, ProbeOutput, Renderer, SpecializeBy, Statistic, Timing,
    UserModule, UserPassCost, UserPipelines, UserUniforms, VertexValues, SHADER_FILES,
};
pub use grade::{
    diagnose, expected_colors, judge_positions, probe_scenes, vertex_differences, vertex_error, Observed,
    PositionVerdict, ProbeScene, VertexError, TOLERANCE_CAP, TOLERANCE_FLOOR, TOLERANCE_MARGIN,
};
pub use io::{
    available_memory, builtin_scene, builtin_suite, builtin_suite_names, check_plain_tree, copy_atomic, copy_tree,
    create_dir, load_mesh, load_png_frame, load_scene, read_text, write_atomic, write_frame_png, write_png, IoError,
};
pub use layout::{is_inside, render_file, CaseLayout, DiffLayout, GradeLayout, RefineLayout, RunLayout, RESERVED};
pub use mesh::{
    angle_weighted_normals, icosphere, parse_obj, plane, split_to_edge_angle, subdivide, subdivided_origins, to_obj,
    uv_sphere, Conforming, Mesh, MeshError, Refiner,
};
pub use metric::Metric;
pub use presentation::{
    answer_statement, budget_text, composite, cost_per_light, count, describe, error_color, filmstrip_scale,
    filmstrips, findings, grade_markdown, heatmap_image, highlight_overlay, images, index, place_labels, plain_heatmap,
    plots, refine_pictures, refine_statement, state_answers, state_refinement, verdict_color, vertex_error_image,
    wireframe, CostCurve, DiffImages, Filmstrip, Plot, RefinePictures, BACKGROUND_CHECKER,
};
pub use report::{
    limit_out_of_range, to_json, AgainstPhong, AgainstReference, Answer, Budget, CaseMetrics, CaseOutcome, CaseSummary,
    CaseTimings, Certificate, Choice, ColorError, DecidedBy, DiffReport, DiffSettings, EvaluationSource, Evaluations,
    Failure, FinalistPass, FinalistRound, FlipSummary, GradeReport, GradeTolerance, Judged, JudgedMesh, Measured,
    MeshSize, ModelAgainst, ModelRequired, ModelTiming, ObjectPlan, PlanOption, PlanReport, PlanShading, PlanTiming,
    PositionResult, ProbeResult, RangeReport, RangeView, Ranking, ReferencePer, RefineIteration, RefineReport,
    RefineTiming, RefineVerdict, RenderJudged, ScanSettings, SeriesAnswer, StabilityCase, StabilityReport, Stages,
    StillFailing, SummaryReport, SweepSummary, TiedChoice, TimedAnswer, TimedChoice, TimingsReport, UniformLevel,
    ViewJudged, ViewSearch, WholeImage, DIFF_SCHEMA, GRADE_SCHEMA, PLAN_SCHEMA, REFINE_SCHEMA, STABILITY_SCHEMA,
    SUMMARY_SCHEMA, TIMINGS_SCHEMA,
};
pub use report::{MergedShards, ShardReport, ShardSettings, SuiteIdentity, SHARD_SCHEMA};
pub use scene::{
    AmbientLight, Camera, DirectionalLight, DirectionalSpec, Image, Light, Material, MaterialOverride, MeshSource,
    NamedObject, Object, PointSpec, Rgb, Scene, SceneError, Space, SpotSpec, Transform, ViewParameter, ViewPoint,
    ViewRange, MAX_LIGHTS,
};
pub use shader::{
    Compiled as CompiledShader, ShaderError, ShaderLanguage, ShaderUse, UserShader, LOOP_ITERATION_LIMIT,
    MAX_SHADER_BYTES, PROVIDED_ATTRIBUTES, PROVIDED_UNIFORMS,
};
pub use shading::{
    cone_factor, displayed, lighting, punctual, range_window, shade, unit, vertex_color, LightKind, LightingParams,
    Mistake, MistakeSet, PunctualLight, Shading, ShadingModel, Specialization, VertexInputs,
};
pub use shown::{ReducedPanel, Shown, COMPOSITE_MAX_HEIGHT};
pub use stability::{extremes, probed_params, stability, Extreme};
pub use study::{
    answer, answers, candidates, changes_mesh, cheaper, check_name, choose, decide, exercise_terms, failures,
    finalists, judge_models, judge_range_views, law_edge_angle_deg, meets, model_answers, name_rule, noise_interval,
    object_ids, parameter_name, plan, power_law, questions, random_views, refine, required_edge_angles,
    required_spacings, run_suite, thumbnails_from_bytes, thumbnails_to_bytes, timed_answer, timed_ranking,
    user_pipelines, value_text, vertex_rule_edge_angle_deg, BoundOptions, Candidate, CaseArtifacts, CaseSpec, Decision,
    DeclaredViews, JudgedStep, MeshJudgement, ModelSpec, Observer, Planned, Question, RangeOptions, RefineOptions,
    RefineSpec, RefineTarget, Refinement, SceneSource, Series, Silent, Study, StudyOptions, SuiteFile, SuiteOutcome,
    Sweep, Thumbnails, View, ViewPictures, DEFAULT_PLAN_LEVELS, FINALIST_MARGIN, MAX_FINALISTS, RANKED_STATISTIC,
    RUN_TO_RUN_NOISE,
};
pub use uniforms::{SceneUniforms, ThreeUniforms};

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
    /// A user's shader that cannot be run, at its line and column.
    #[error(transparent)]
    Shader(#[from] ShaderError),
    /// Input a command cannot use (a suite's views, a summary file), with the fix.
    #[error("{0}")]
    Input(String),
    /// An error and where it happened: the file or the step.
    #[error("{context}: {source}")]
    Context {
        /// Where: a file, a case, a step.
        context: String,
        /// What went wrong there.
        source: Box<Error>,
    },
}
