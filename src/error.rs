//! The library's one error type: every module's own error, and where it happened.

use crate::diff::DiffError;
use crate::gpu::GpuError;
use crate::io::IoError;
use crate::mesh::MeshError;
use crate::regression::SchemaMismatch;
use crate::scene::SceneError;
use crate::shader::ShaderError;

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
