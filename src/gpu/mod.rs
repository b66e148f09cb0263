//! The GPU edge: a headless wgpu device, the two render pipelines over one uniform
//! layout, render targets and their readback.

mod context;
mod cost;
mod pipeline;
mod probe;
mod readback;
mod render;
mod user;

pub use context::{private_runtime_dir, AdapterReport, Context};
pub use cost::{median_interval_rank, minimum_interval_rank, PassCost, PipelineStatistics, Statistic, Timing};
pub use pipeline::{
    generated_source, ids_source, lighting_source, probe_source, shader_source, user_fragment_source, PipelineKind,
    SpecializeBy, SHADER_FILES,
};
pub use probe::{Probe, ProbeInput, ProbeOutput};
pub use readback::padded_bytes_per_row;
pub use render::{Interleaved, PreparedScene, Renderer};
pub use user::{UserModule, UserPassCost, UserPipelines, UserUniforms, VertexValues};

/// What went wrong on the GPU side.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter could be found.
    #[error(
        "no GPU adapter found ({0}); install a Vulkan or OpenGL driver, e.g. `apt-get install mesa-vulkan-drivers` \
         for lavapipe, or pick another backend with WGPU_BACKEND=vulkan|gl"
    )]
    NoAdapter(String),
    /// A wgpu environment variable names no backend or adapter that exists here.
    #[error("{variable}={value}: {message}")]
    BadEnvironment {
        /// The variable.
        variable: &'static str,
        /// Its value.
        value: String,
        /// What exists here instead, and the fix.
        message: String,
    },
    /// The adapter refused to create a device.
    #[error("the adapter {adapter} could not create a device: {message}")]
    RequestDevice {
        /// Adapter name.
        adapter: String,
        /// wgpu's message.
        message: String,
    },
    /// A buffer or texture does not fit this device.
    #[error("{what} needs {needed} bytes but {adapter} allows at most {limit}; use a smaller image")]
    TooLarge {
        /// What was being allocated.
        what: String,
        /// Bytes needed.
        needed: u64,
        /// Device limit in bytes.
        limit: u64,
        /// Adapter name.
        adapter: String,
    },
    /// wgpu reported a validation or out-of-memory error.
    #[error("the GPU rejected {what}: {message}")]
    Device {
        /// The operation.
        what: &'static str,
        /// wgpu's message.
        message: String,
    },
}
