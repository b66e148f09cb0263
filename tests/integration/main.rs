//! Every integration test in one binary: one link instead of fourteen, and one GPU for all
//! of them (`common::gpu`). Each module tests one part; `common` holds what they share.

mod architecture;
mod banded;
mod browser;
mod check;
mod cli;
mod common;
mod diff;
mod docs;
mod extremes;
mod gpu;
mod grade;
mod library;
mod lights;
mod mesh;
mod objects;
mod oracle;
mod refine;
mod scene;
mod setup;
mod shaders;
mod shading;
mod shard;
mod stability;
mod study;
mod suites;
mod thresholds;
mod views;
