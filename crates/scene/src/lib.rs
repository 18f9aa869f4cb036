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
//! names the key and the allowed range. For example, a negative time step:
//!
//! ```
//! use swirl_scene::{Scene, SceneError};
//! let text = r#"
//! name = "tiny"
//! seed = 1
//! [model]
//! kind = "soft_disks"
//! box_side = 12.0
//! [dynamics]
//! effective_temperature = 5e-4
//! persistence_time = 20.0
//! dt = -0.01
//! duration = 100.0
//! snapshot_interval = 1.0
//! "#;
//! match Scene::from_toml(text, "tiny.toml") {
//!     Err(SceneError::Value { key, .. }) => assert_eq!(key, "dynamics.dt"),
//!     other => panic!("expected a refusal of dynamics.dt, got {other:?}"),
//! }
//! let ok = Scene::from_toml(&text.replace("dt = -0.01", "dt = 0.01"), "tiny.toml")?;
//! assert_eq!(ok.dynamics.dt, 0.01);
//! # Ok::<(), SceneError>(())
//! ```
//!
//! Units are the simulation's (mean cell radius 1, ζ = 1 unless set, time in units of the
//! scene's `dt`-free time).

mod analyse;
mod error;
pub use error::SceneError;
mod build;
mod check;
pub use check::SceneFile;
mod check_model;
pub use check_model::{BoundaryKind, ModelFile, ModelKind};
mod check_observables;
mod checker;
mod memory_check;
pub use checker::syntax_message;
pub use memory_check::lattice_bytes;
mod frames;
mod matched;
pub mod memory;
mod nonfinite;
mod observe;
mod output;
mod pause;
mod piv;
mod predict;
mod results;
mod runner;
mod schema;
mod short_lags;
mod timecorr;
mod timestep;

pub use analyse::{Analysis, AnalysisResults, analyse_trajectory};
pub use frames::{CellSeries, FrameStore};
pub use matched::{MatchedKind, MatchedScene, Matching, matched_scene};
pub use output::write_curves;
pub use piv::{
    BLOCK_SPAN, BlockChoice, Calibration, CalibrationRound, DEFAULT_MODULUS_RATIO, DEFAULT_OVERLAP,
    Estimate, FailedRound, MAX_BLOCKS, MIN_BLOCKS, PaperFits, PivFailure, PivFit, PivFormat,
    PivGrid, PivResults, PivScene, PivSource, PivStep, PivVelocity, PivViewReport, SLOPE_BOUNDS,
    Synthetic, TracerRelaxation, Windowed, WindowedReport, add_autocorrelation_model,
    analyse_piv_series, calibrate, load_piv_series, next_inputs, read_piv_source, run_piv_scene,
    slopes, write_piv_view,
};
pub use predict::packing_moduli;
pub use results::{
    AlphaRelaxation, ContinuumMeanSquareVelocity, Curve, CurveName, FittedModuli, MeshCounts,
    Observable, PopulationReport, PredictedCurve, Prediction, RunResults, Stationarity,
    WaveVectors,
};
pub use runner::{RunMonitor, StepCost, run_scene, run_scene_with, step_cost};
pub use schema::{
    CorrelationSettings, Dynamics, HistogramSettings, IntegratorKind, LagSettings, Model,
    Observables, OpenSheet, PopulationSettings, Predictions, Scene, ShortLags, SoftDiskModel,
    SpvBoundary, SpvModel, StructureSettings, TrajectoryFormat, TrajectorySettings, UnitNames,
};
pub use timecorr::{CHUNK_BYTES, TimeCurves, stream_time_correlations};
pub use timestep::{BiasEstimate, TimeStepCost};

/// Whether a scene file's text is a PIV scene (it has a `[piv]` table) rather than a simulation.
pub fn is_piv_scene(text: &str) -> bool {
    toml::from_str::<toml::Table>(text).is_ok_and(|t| t.contains_key("piv"))
}
