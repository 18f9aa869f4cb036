//! `[observables]`: what a scene measures and the settings of each observable.

use serde::{Deserialize, Serialize};

use super::Dynamics;

/// `G(q)` settings.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct StructureSettings {
    /// Largest `|q|` (π).
    pub q_max: f64,
    /// Blocks of snapshots for the standard errors (10).
    pub blocks: usize,
    /// Open sheets only: the Fourier window is the cells whose initial distance from the cells'
    /// centroid is at most `interior` × the ring's mean radius, in (0, 1] (every cell when
    /// absent). Measurement and mode prediction use the same cells (physics §4).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interior: Option<f64>,
}

impl Default for StructureSettings {
    fn default() -> Self {
        Self {
            q_max: std::f64::consts::PI,
            blocks: 10,
            interior: None,
        }
    }
}

/// `C_vv(r)` settings.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct CorrelationSettings {
    /// Largest `r` (10; at most half the box).
    pub r_max: f64,
    /// Bin width (0.5).
    pub bin_width: f64,
    /// Blocks of snapshots for the standard errors (10).
    pub blocks: usize,
}

impl Default for CorrelationSettings {
    fn default() -> Self {
        Self {
            r_max: 10.0,
            bin_width: 0.5,
            blocks: 10,
        }
    }
}

/// Settings of a time correlation.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LagSettings {
    /// Largest lag (time units; default a tenth of the duration).
    pub max_lag: Option<f64>,
    /// Blocks of consecutive time origins for the standard errors (default
    /// [`LagSettings::BLOCKS`]); the largest lag must leave two of them.
    pub blocks: Option<usize>,
    /// Subtract the centre-of-mass displacement before measuring (default `true`, as the paper's
    /// analysis does; only for `mean_square_displacement` and `self_intermediate_scattering`).
    pub remove_drift: Option<bool>,
    /// Wave number of `F_s(q, t)` (1/length; default `2π/σ̄` with `σ̄` the model's mean
    /// radius, the paper's Methods; only for `self_intermediate_scattering`).
    pub q: Option<f64>,
    /// Width of the lattice shell of `F_s`'s wave vectors (1/length; default `2π/L`, the
    /// spacing of the box's q-lattice; periodic boxes only).
    pub shell_width: Option<f64>,
    /// Most wave vectors of `F_s`, evenly spaced in angle over the shell (default
    /// [`LagSettings::MAX_VECTORS`]; each costs one transform per cell).
    pub max_vectors: Option<usize>,
    /// Log-spaced lags below the snapshot interval, measured while the run steps (only for
    /// `self_intermediate_scattering`, fixed cells): resolves a `τ_α` shorter than one interval.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub short_lags: Option<ShortLags>,
}

/// `F_s` at lags shorter than the snapshot interval: `first · 10^{k/per_decade}` (time units),
/// rounded to whole time steps, up to the snapshot interval; every snapshot but the last is an
/// origin ([`swirl_analysis::ShortLagScattering`]). The cost is one `cos` per cell, wave vector
/// and lag per snapshot.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ShortLags {
    /// The first lag (time units; at least one time step, below the snapshot interval).
    pub first: f64,
    /// Lags per decade (default [`ShortLags::PER_DECADE`]).
    #[serde(default = "ShortLags::per_decade_default")]
    pub per_decade: usize,
}

impl ShortLags {
    /// Default lags per decade.
    pub const PER_DECADE: usize = 5;

    fn per_decade_default() -> usize {
        Self::PER_DECADE
    }

    /// The lags in whole steps of `d.dt`, below the snapshot interval.
    pub fn steps(&self, d: &Dynamics) -> Vec<u64> {
        let every = (d.snapshot_interval / d.dt).round() as u64;
        swirl_analysis::log_lag_steps(self.first, self.per_decade, d.dt, every)
    }
}

impl LagSettings {
    /// Default blocks of time origins.
    pub const BLOCKS: usize = 10;
    /// Default most wave vectors of `F_s`.
    pub const MAX_VECTORS: usize = 32;

    /// The largest lag in snapshots: `max_lag` (default a tenth of the duration) over the
    /// snapshot interval, rounded.
    pub fn lag_snapshots(&self, d: &Dynamics) -> usize {
        (self.max_lag.unwrap_or(d.duration / 10.0) / d.snapshot_interval).round() as usize
    }
}

/// Speed histogram settings.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct HistogramSettings {
    /// Number of bins (50).
    pub bins: usize,
    /// Upper end of `|v|/√⟨|v|²⟩` (4).
    pub s_max: f64,
}

impl Default for HistogramSettings {
    fn default() -> Self {
        Self {
            bins: 50,
            s_max: 4.0,
        }
    }
}

/// Trajectory output settings.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrajectorySettings {
    /// Write every k-th snapshot (1).
    pub every: usize,
    /// The file format: extended XYZ (`trajectory.xyz`, the default), GSD (`trajectory.gsd`,
    /// HOOMD's schema, read by freud and OVITO) or VTK PolyData (`trajectory/`, ParaView).
    #[serde(skip_serializing_if = "TrajectoryFormat::is_xyz")]
    pub format: TrajectoryFormat,
}

/// A trajectory's file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TrajectoryFormat {
    /// Extended XYZ text.
    #[default]
    Xyz,
    /// GSD with the HOOMD schema.
    Gsd,
    /// VTK PolyData for ParaView: `trajectory/frame_NNNNNN.vtp` and `trajectory/trajectory.pvd`
    /// ([`swirl_io::vtk`]; disks as points, SPV cells as their tiles).
    Vtp,
}

impl TrajectoryFormat {
    fn is_xyz(&self) -> bool {
        *self == TrajectoryFormat::Xyz
    }
}

impl Default for TrajectorySettings {
    fn default() -> Self {
        Self {
            every: 1,
            format: TrajectoryFormat::Xyz,
        }
    }
}

/// What to measure. Nothing is computed that is not listed.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Observables {
    /// `G(q)`.
    pub velocity_structure: Option<StructureSettings>,
    /// `C_vv(r)`.
    pub velocity_correlation: Option<CorrelationSettings>,
    /// `⟨v(t)·v(0)⟩`.
    pub velocity_autocorrelation: Option<LagSettings>,
    /// `F_s(q, t)` and `τ_α`.
    pub self_intermediate_scattering: Option<LagSettings>,
    /// Mean square displacement.
    pub mean_square_displacement: Option<LagSettings>,
    /// Distribution of `|v|/√⟨|v|²⟩`.
    pub speed_distribution: Option<HistogramSettings>,
    /// Extended-XYZ trajectory (OVITO).
    pub trajectory: Option<TrajectorySettings>,
}
