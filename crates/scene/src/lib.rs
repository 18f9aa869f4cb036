//! Scenes: a TOML file that says what to simulate, what to measure and what to predict, and the
//! runner that does exactly that ([`run_scene`]).
//!
//! ```toml
//! name = "soft-disks-quick"
//! seed = 1
//!
//! [model]                      # soft disks: the paper's protocol (physics §8)
//! kind = "soft_disks"
//! box_side = 30.0              # N = round(φ L²/π)
//! packing_fraction = 1.0
//!
//! [dynamics]
//! effective_temperature = 0.005   # or `speed` (v0); T_eff = ζ v0² τ / 2
//! persistence_time = 20.0
//! dt = 0.01
//! transient = 100.0            # time units, discarded
//! duration = 1000.0            # time units measured
//! snapshot_interval = 5.0
//!
//! [observables]
//! velocity_structure = { q_max = 1.5 }
//!
//! [predictions]
//! modes = true                 # mode-predicted G(q): needs the Hessian
//! continuum = true             # continuum G(q) with the measured B, μ
//! ```
//!
//! Every key is checked: an unknown key, or a value outside its range, is a [`SceneError`] that
//! names the key and the allowed range. Units are the simulation's (mean cell radius 1, ζ = 1
//! unless set, time in units of the scene's `dt`-free time).

mod analyse;
mod build;
mod check;
mod memory_check;
pub use check::syntax_message;
pub(crate) use memory_check::lattice_bytes;
mod frames;
mod matched;
mod observe;
mod output;
mod pause;
mod piv;
mod piv_input;
mod piv_speed;
mod piv_view;
mod predict;
mod results;
mod runner;
mod schema;
mod timecorr;
mod timestep;

pub use analyse::{Analysis, AnalysisResults, analyse_trajectory};
pub use frames::{CellSeries, FrameStore};
pub use matched::{MatchedKind, MatchedScene, Matching, matched_scene};
#[cfg(feature = "cli")]
pub(crate) use output::write_curves;
pub use piv::{
    PaperFits, PivFit, PivResults, PivScene, PivSource, Synthetic, WindowedReport, load_piv_series,
    run_piv_scene,
};
pub use piv_input::{PivFormat, read_piv_source};
pub use piv_view::{PivViewReport, write_piv_view};
pub use predict::packing_moduli;
pub use results::{
    AlphaRelaxation, ContinuumMeanSquareVelocity, Curve, FittedModuli, MeshCounts, Observable,
    PopulationReport, Prediction, RunResults, Stationarity, WaveVectors,
};
pub use runner::{RunMonitor, StepCost, run_scene, run_scene_with, step_cost};
pub use schema::{
    CorrelationSettings, Dynamics, HistogramSettings, IntegratorKind, LagSettings, Model,
    Observables, OpenSheet, PopulationSettings, Predictions, Scene, SoftDiskModel, SpvBoundary,
    SpvModel, StructureSettings, TrajectoryFormat, TrajectorySettings, UnitNames,
};
pub use timecorr::{CHUNK_BYTES, TimeCurves, stream_time_correlations};
pub use timestep::{BiasEstimate, TimeStepCost};

/// Whether a scene file's text is a PIV scene (it has a `[piv]` table) rather than a simulation.
pub fn is_piv_scene(text: &str) -> bool {
    toml::from_str::<toml::Table>(text).is_ok_and(|t| t.contains_key("piv"))
}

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
    /// A trajectory given to [`analyse_trajectory`] cannot be measured: which file, which frame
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

impl Scene {
    /// Parses and checks a scene; `file` names it in errors.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, SceneError> {
        check::scene(text, file)
    }

    /// Reads and checks a scene file.
    pub fn read(path: &std::path::Path) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// Whether the measured part of the run is long enough to be stationary
    /// ([`Stationarity`]): known before the run starts.
    pub fn stationarity(&self) -> Stationarity {
        Stationarity::of(self)
    }
}
