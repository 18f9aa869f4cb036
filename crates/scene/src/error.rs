//! The one error of a scene: reading it, checking it, or running it.

/// What went wrong with a scene: reading it, checking it, or running it.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The system's message.
        message: String,
    },
    /// Malformed TOML, or an unknown key (the message names it and its line).
    #[error("{file}: {message}")]
    Syntax {
        /// The scene file.
        file: String,
        /// What the TOML parser said, with the line and the key.
        message: String,
    },
    /// A value outside its allowed range.
    #[error("{file}: `{key}` = {value}: {allowed}")]
    Value {
        /// The scene file.
        file: String,
        /// Dotted key, e.g. `dynamics.dt`.
        key: String,
        /// The value given.
        value: String,
        /// The allowed range.
        allowed: String,
    },
    /// From the geometry crate (the message is the source's).
    #[error("{0}")]
    Geometry(#[from] swirl_geometry::Error),
    /// From the models crate.
    #[error("{0}")]
    Models(#[from] swirl_models::Error),
    /// From the dynamics crate.
    #[error("{0}")]
    Dynamics(#[from] swirl_dynamics::Error),
    /// From the modes crate.
    #[error("{0}")]
    Modes(#[from] swirl_modes::Error),
    /// From the analysis crate.
    #[error("{0}")]
    Analysis(#[from] swirl_analysis::Error),
    /// From the continuum crate.
    #[error("{0}")]
    Continuum(#[from] swirl_continuum::Error),
    /// Writing JSON.
    #[error("{0}")]
    Json(#[from] serde_json::Error),
    /// A relaxation failed: which one, the minimiser's error, and a hint of the likely cause.
    #[error("relaxing {what}: {source}{hint}")]
    Relax {
        /// Which configuration (`the initial packing`, `the snapshot for the normal modes`).
        what: &'static str,
        /// Why it failed.
        #[source]
        source: swirl_dynamics::Error,
        /// A hint (empty, or ` (p0 > 3.81: …)`).
        hint: &'static str,
    },
    /// A trajectory given to [`analyse_trajectory`](crate::analyse_trajectory) cannot be measured: which file, which frame
    /// (0-based, of the file), what is wrong and what to change.
    #[error("{file}, frame {frame}: {what}")]
    Trajectory {
        /// The file (or files) analysed.
        file: String,
        /// The frame.
        frame: usize,
        /// What is wrong.
        what: String,
    },
    /// The output directory's working files cannot continue this run (the message says which
    /// file and how to start over).
    #[error("{0}")]
    Resume(String),
}
