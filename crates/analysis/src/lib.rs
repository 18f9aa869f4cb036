//! Correlation analysis of trajectories and PIV fields (physics §4, §6), in the style of
//! freud: an observable is configured once, fed [`Snapshot`] after snapshot
//! ([`TrajectoryObservable::accumulate`]), and read
//! at the end with standard errors from block averaging. Snapshots come in as plain slices, so
//! the same code serves any simulation's output; gridded fields ([`VelocityField`], read from
//! PIV files by [`read_piv_csv`] and [`read_imagej_piv`]) get the FFT versions.
//!
//! "physics §N" cites the sections of swirl's physics notes: `docs/physics.md` in the repository,
//! [`swirl::physics`](https://docs.rs/swirl-active/latest/swirl/physics/index.html) on docs.rs.
//!
//! ```
//! use swirl_analysis::{Snapshot, TrajectoryObservable, VelocityStructure};
//! use swirl_geometry::{PeriodicBox, Vec2};
//!
//! // One cell moving with v = (1, 0): |v(q)|² = |v|²/N = 1 at every q.
//! let b = PeriodicBox::square(10.0)?;
//! let mut g = VelocityStructure::new(b, 2.0)?;
//! g.accumulate(&Snapshot::new(&[Vec2::new(3.0, 4.0)], &[Vec2::new(1.0, 0.0)]))?;
//! g.accumulate(&Snapshot::new(&[Vec2::new(5.0, 1.0)], &[Vec2::new(0.0, 1.0)]).at(1.0))?;
//! let r = g.result(2)?;
//! assert!(r.mean.iter().all(|&m| (m - 1.0).abs() < 1e-12));
//! # Ok::<(), swirl_analysis::Error>(())
//! ```

#![warn(missing_docs)]

mod blocks;
mod correlation_time;
mod error;
mod field;
mod pairs;
mod piv;
mod piv_sample;
mod piv_tools;
mod short_lags;
mod snapshot;
mod structure;
mod time;
mod tracers;

pub use correlation_time::IntegratedTime;
pub use error::Error;
pub use field::{
    FieldSeries, GridCorrelation, GridStructure, SLOWEST_MODES, VelocityField, synthetic_field,
};
pub use pairs::{Distribution, RadialResult, SpeedDistribution, VelocityCorrelation};
pub use piv::{
    PIV_MIN_FILL, PivData, Units, parse_imagej_piv, parse_piv_csv, parse_piv_csv_or,
    read_imagej_piv, read_piv_csv, read_piv_csv_or,
};
pub use piv_sample::PivView;
pub use piv_tools::{parse_openpiv, parse_pivlab, read_openpiv, read_pivlab};
pub use short_lags::{ShortLagScattering, log_lag_steps};
pub use snapshot::{Snapshot, TrajectoryObservable};
pub use structure::{ShellResult, VelocityStructure, block_mean_se, leave_one_block_out_means};
pub use time::{
    CellCorrelation, Displacements, Drift, Lags, Relaxation, TimeCorrelation,
    VelocityAutocorrelation, WaveShell, cell_path, isotropic_wave_vectors, relaxation_time,
    wave_shell,
};
pub use tracers::{TracerSettings, tracer_self_intermediate};
