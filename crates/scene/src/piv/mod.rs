//! PIV scenes: velocity fields from a file or a synthetic generator, their G(q) (each frame
//! normalised by its rms), C_vv(r) and autocorrelation, and the paper's two-step fit (ξ_T at fixed
//! (B+μ)/μ, then τ at fixed ξ_T; physics §6).
//!
//! A scene reads a CSV file (`csv = "series.csv"`), a folder of per-frame exports
//! (`frames = "piv/"`, `format = "imagej" | "pivlab" | "openpiv"`, `pixel_size` for the pixel
//! formats), or generates its fields:
//!
//! ```toml
//! name = "piv-fit-synthetic"
//! seed = 7
//! [piv]
//! synthetic = { nx = 54, ny = 40, spacing = 16.0, frames = 288, xi_transverse = 40.0 }
//! frame_interval = 0.16667          # time between frames (h)
//! length_unit = "µm"
//! time_unit = "h"
//! [fit]
//! modulus_ratio = 4.3
//! ```

mod blocks;
mod calibration;
mod check;
mod fits;
mod input;
mod measure;
mod results;
mod run;
mod schema;
mod speed;
mod view;

pub use blocks::{BLOCK_SPAN, BlockChoice, MAX_BLOCKS, MIN_BLOCKS};
pub use calibration::{
    Calibration, CalibrationRound, FailedRound, SLOPE_BOUNDS, Windowed, calibrate, next_inputs,
    slopes,
};
pub use input::read_piv_source;
pub use results::{
    Estimate, PaperFits, PivFailure, PivResults, PivStep, TracerRelaxation, WindowedReport,
};
pub use run::{add_autocorrelation_model, analyse_piv_series, load_piv_series, run_piv_scene};
pub use schema::{
    DEFAULT_MODULUS_RATIO, DEFAULT_OVERLAP, PivFit, PivFormat, PivScene, PivSource, PivVelocity,
    Synthetic,
};
pub use view::{PivGrid, PivViewReport, write_piv_view};
