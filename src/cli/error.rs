//! What stops a command: the typed errors of the crates it calls, a file it cannot write, a
//! drawing that fails, or a result that lacks what the command needs. Each prints the message
//! the command has always printed.

/// What stops a command.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A scene could not be read, checked or run.
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
    /// A sweep could not be planned, run or merged.
    #[error(transparent)]
    Sweep(#[from] crate::sweep::SweepError),
    /// The continuum theory refused its parameters.
    #[error(transparent)]
    Continuum(#[from] swirl_continuum::Error),
    /// The modes could not be computed.
    #[error(transparent)]
    Modes(#[from] swirl_modes::Error),
    /// A box, a neighbour list or a q-lattice could not be made.
    #[error(transparent)]
    Geometry(#[from] swirl_geometry::Error),
    /// A model refused its parameters.
    #[error(transparent)]
    Models(#[from] swirl_models::Error),
    /// The dynamics refused its parameters or could not go on.
    #[error(transparent)]
    Dynamics(#[from] swirl_dynamics::Error),
    /// An observable could not be measured.
    #[error(transparent)]
    Analysis(#[from] swirl_analysis::Error),
    /// A configuration or trajectory file could not be read.
    #[error(transparent)]
    Config(#[from] swirl_io::ConfigError),
    /// Two routes to the same number could not be compared.
    #[error(transparent)]
    Compare(#[from] crate::compare::CompareError),
    /// A JSON document could not be written or read.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// A file or folder could not be read or written.
    #[error("{path}: {message}")]
    File {
        /// The file or folder.
        path: String,
        /// The system's message.
        message: String,
    },
    /// The system refused a read or a write (its message).
    #[error(transparent)]
    System(#[from] std::io::Error),
    /// A plot could not be drawn (the plotting library's message).
    #[error("{0}")]
    Drawing(String),
    /// A result lacks what the command needs, or holds what it cannot use (the message says
    /// which and why).
    #[error("{0}")]
    Result(String),
}

impl CliError {
    /// A file error at `path`.
    pub fn file(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        Self::File {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }

    /// A drawing error.
    pub fn drawing(e: impl std::fmt::Display) -> Self {
        Self::Drawing(e.to_string())
    }
}

impl From<plotters::drawing::DrawingAreaErrorKind<std::io::Error>> for CliError {
    fn from(e: plotters::drawing::DrawingAreaErrorKind<std::io::Error>) -> Self {
        Self::drawing(e)
    }
}

impl From<String> for CliError {
    /// A message from a command that has no typed error of its own yet.
    fn from(message: String) -> Self {
        Self::Result(message)
    }
}

impl From<&str> for CliError {
    fn from(message: &str) -> Self {
        Self::Result(message.to_string())
    }
}
