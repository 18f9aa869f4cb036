//! The one error of a sweep: its spec, a run of it, or the files around them.

use std::path::Path;

use swirl_scene::SceneError;

/// What went wrong with a sweep: its spec, one of its runs, or a file.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The spec is malformed: the file, the key and what is wrong.
    #[error("{file}: `{key}`: {what}")]
    Spec {
        /// The spec file.
        file: String,
        /// The key.
        key: String,
        /// What is wrong and how to fix it.
        what: String,
    },
    /// A run's scene is refused (a swept value out of range, an unknown key).
    #[error("{file}, run {index} ({axes}): {source}")]
    Scene {
        /// The spec file.
        file: String,
        /// The run.
        index: usize,
        /// Its axis values.
        axes: String,
        /// The scene's error (naming the key).
        #[source]
        source: Box<SceneError>,
    },
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The system's message.
        message: String,
    },
    /// Slurm refused or is missing (the command and its message).
    #[error("slurm: {0}")]
    Slurm(String),
}

impl SweepError {
    /// An I/O error at `path`, with the system's message.
    pub fn io(path: &Path, e: impl std::fmt::Display) -> Self {
        Self::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}

/// Writes `bytes` to `path` through a temporary name and a rename.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    swirl_io::atomic::write(path, bytes).map_err(|e| SweepError::io(path, e))
}
