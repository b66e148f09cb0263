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
//! The pieces compose too. Render a scene both ways on a device and diff the frames:
//!
//! ```
//! use shading_study::{diff, heatmap_image, load_mesh, Context, DiffOptions, Renderer, Scene, ShadingModel};
//!
//! let ctx = Context::new()?; // or Context::from_device(device, queue) on your own device
//! let renderer = Renderer::new(&ctx)?;
//! let scene = Scene::default(); // the exercise: Suzanne, one directional light, shininess 60
//! let prepared = renderer.prepare(&scene, &load_mesh(&scene)?)?;
//! let gouraud = renderer.render(&prepared, ShadingModel::Gouraud)?;
//! let phong = renderer.render(&prepared, ShadingModel::Phong)?;
//! let d = diff(&phong, &gouraud, &DiffOptions::default(), None)?;
//! // Per-vertex lighting misses most of Suzanne's small highlights.
//! let missed = d.highlights.as_ref().map_or(0, |h| h.highlights.totals.missed);
//! assert!(d.max_channel.p99 > 20.0 / 255.0 && missed > 0, "p99 {}, {missed} missed", d.max_channel.p99);
//! let heatmap = heatmap_image(&d.error, 0.25); // an RGB image: save it, or show it
//! assert_eq!(heatmap.height(), scene.image.height);
//! # Ok::<(), shading_study::Error>(())
//! ```
//!
//! The root holds those, and by concept: a scene and a suite ([`Scene`], [`load_scene`],
//! [`SuiteFile`]), a render of both models ([`Context`], [`Renderer`], [`Frame`]), a diff with
//! its metrics and pictures ([`diff()`], [`DiffReport`], [`heatmap_image`]), a study run
//! ([`Study`], [`run_suite`], [`refine()`], [`plan()`], [`SummaryReport`]) and a regression check
//! ([`check()`], [`Tolerances`]). Each module holds the rest of its concept: [`scene`],
//! [`mesh`], [`asset`] (glTF), [`gpu`], [`shader`] (users' shaders), [`grade`], [`diff`](mod@diff),
//! [`report`] (every JSON schema), [`study`], [`presentation`] (pictures and words),
//! [`regression`], [`stability`], [`shard`]. [`jobs`] holds each command of the
//! `shading-study` binary as a function: run a suite into a folder, merge shards, grade a
//! shader, refine, plan, check against a baseline.
#![warn(missing_docs)]
#![warn(clippy::too_many_lines)]

// In the order data flows: scene → mesh → gpu → diff → report → study → presentation →
// jobs (each command's work). A module uses only those above it (io, the filesystem edge, and the
// vocabulary modules frame, metric and layout sit beside the flow).
mod allocator;
pub mod asset;
pub mod diff;
mod error;
pub mod frame;
pub mod fuzzy;
pub mod gpu;
pub mod grade;
pub mod io;
pub mod jobs;
pub mod layout;
mod load;
pub mod mesh;
mod metric;
mod names;
pub mod pictured;
pub mod presentation;
pub mod regression;
pub mod report;
pub mod scene;
pub mod shader;
pub mod shading;
pub mod shard;
pub mod stability;
pub mod study;
pub mod uniforms;

pub use allocator::HugePages;
pub use diff::{diff, Diff, DiffOptions};
pub use error::Error;
pub use frame::Frame;
pub use gpu::{Context, Renderer};
pub use load::{load_mesh, load_scene};
pub use mesh::Mesh;
pub use metric::Metric;
pub use presentation::heatmap_image;
pub use regression::{check, Tolerances};
pub use report::{to_json, Budget, DiffReport, Measured, RefineReport, SummaryReport, TimingsReport};
pub use scene::{Light, MeshSource, Scene};
pub use shading::ShadingModel;
pub use study::{plan, refine, run_suite, RefineOptions, RefineTarget, Study, StudyOptions, SuiteFile};
