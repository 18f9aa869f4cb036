//! What a PIV scene measured and fitted, as written to `results.json`.

use serde::Serialize;
use swirl_continuum::fits::jackknife;
use swirl_continuum::window::{Sampling, WindowedFit, WindowedSetup};

use super::measure::Measured;
use super::schema::PivScene;
use crate::results::{Curve, Observable};
use crate::schema::UnitNames;

/// `units` as `[length, time]` in `results.json`.
fn units_pair<S: serde::Serializer>(u: &UnitNames, s: S) -> Result<S::Ok, S::Error> {
    (&u.length, &u.time).serialize(s)
}

/// A fitted value with its standard error and its confidence interval (95 % unless the scene
/// says otherwise), in the value's units. Written in `results.json` as
/// `[value, standard_error, lo, hi]`.
///
/// ```
/// let tau = swirl_scene::Estimate::normal(20.0, 1.0);
/// assert_eq!(tau.interval, [18.04, 21.96]);
/// assert!(tau.covers(21.0) && !tau.covers(22.0));
/// assert_eq!(serde_json::to_string(&tau).unwrap(), "[20.0,1.0,18.04,21.96]");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The value.
    pub value: f64,
    /// Its standard error.
    pub standard_error: f64,
    /// The confidence interval `[lo, hi]`.
    pub interval: [f64; 2],
}

impl Estimate {
    /// `value ± 1.96 SE`: the normal 95 % interval.
    pub fn normal(value: f64, standard_error: f64) -> Self {
        Self {
            value,
            standard_error,
            interval: [value - 1.96 * standard_error, value + 1.96 * standard_error],
        }
    }

    /// Whether `x` lies in the interval (ends included).
    pub fn covers(&self, x: f64) -> bool {
        self.interval[0] <= x && x <= self.interval[1]
    }
}

impl From<&swirl_continuum::fits::Fit> for Estimate {
    fn from(f: &swirl_continuum::fits::Fit) -> Self {
        Self {
            value: f.value,
            standard_error: f.standard_error,
            interval: f.interval,
        }
    }
}

impl Serialize for Estimate {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        [
            self.value,
            self.standard_error,
            self.interval[0],
            self.interval[1],
        ]
        .serialize(s)
    }
}

/// What a PIV scene produced. A fit that failed leaves its fields `None` and says why in
/// `failures`; the measured curves are written all the same.
#[derive(Debug, Clone, Serialize)]
pub struct PivResults {
    /// The scene.
    pub scene: PivScene,
    /// Frames analysed.
    pub frames: usize,
    /// The blocks of frames behind every standard error and interval, and whether the series
    /// is long enough for them to be trusted.
    pub blocks: super::blocks::BlockChoice,
    /// Masked vectors over all frames.
    pub masked: usize,
    /// The units: the CSV header's, else the scene's, else µm and h (written as
    /// `[length, time]`).
    #[serde(serialize_with = "units_pair")]
    pub units: UnitNames,
    /// The grid spacing `[Δx, Δy]` (length unit).
    pub grid_spacing: [f64; 2],
    /// Grid points `[nx, ny]`: the field of view is `nx Δx × ny Δy`.
    pub grid_points: [usize; 2],
    /// The microscopic length `a` of the paper's method's cut-off (length unit; the grid
    /// spacing unless `fit.cell_size` is given), and which cut-off it sets.
    pub cell_size: (f64, &'static str),
    /// The paper's single-parameter `ξ_T` (amplitude tied to the continuum's `⟨|v|²⟩`, no
    /// window): value, standard error, 95 % interval.
    pub xi_transverse: Option<Estimate>,
    /// Reduced χ² of the paper's fit.
    pub xi_transverse_reduced_chi_squared: Option<f64>,
    /// Implied `v0/v̄` of the paper's fit.
    pub speed_ratio: Option<f64>,
    /// The windowed fit (free amplitude and floor; see [`WindowedReport`]).
    pub windowed: Option<WindowedReport>,
    /// Fitted `τ` at the paper's `ξ_T`, with its standard error and interval.
    pub persistence_time: Option<Estimate>,
    /// `μ/ζ = ξ_T²/τ`.
    pub shear_over_friction: Option<f64>,
    /// Each fit that failed, with its step and the reason (and the tracers', if they could not
    /// be followed).
    pub failures: Vec<PivFailure>,
    /// Why the units are only assumed (the series names none and the scene gives none), said on
    /// stderr and in the report; absent when they are known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units_assumed: Option<String>,
    /// `τ_α` of the tracers' `F_s` (panel F).
    pub tau_alpha: Option<TracerRelaxation>,
    /// Curves: G(q), C_vv(r), the autocorrelation, the mean speed over time and the speed
    /// distribution.
    pub curves: Vec<Curve>,
}

impl WindowedReport {
    pub(super) fn new(
        (w, setup, amplitudes): (&WindowedFit, &WindowedSetup, &[f64]),
        tau: Option<&swirl_continuum::fits::AutocorrelationFit>,
        (m, velocity): (&Measured, super::schema::PivVelocity),
        cell_area: Option<f64>,
    ) -> Self {
        let x = &w.xi_transverse;
        let t = tau.map(|t| &t.persistence_time);
        let v0 = cell_area.map(|ac| self_propulsion(w, (setup, amplitudes), m, ac));
        Self {
            grid_rms_speed: m.mean_square.sqrt(),
            self_propulsion_speed: v0,
            jackknife_blocks: m.jackknife.len(),
            persistence_time: t.map(Estimate::from),
            velocity,
            persistence_time_reduced_chi_squared: t.map(|t| t.reduced_chi_squared),
            shear_over_friction: tau.map(|t| t.shear_over_friction),
            xi_transverse: Estimate::from(x),
            reduced_chi_squared: x.reduced_chi_squared,
            shells: x.points,
            amplitude: [w.amplitude.value, w.amplitude.standard_error],
            floor: [w.floor.value, w.floor.standard_error],
            window: match setup.sampling {
                Sampling::Windows(w) => Some(w.side()),
                _ => None,
            },
            q_max: w.q_max,
        }
    }
}

/// The step of a PIV scene that failed. Only the windowed fits are what a run is for; the
/// paper's fits are its reference, and the rest leave a fit standing without a curve or with
/// its curvature's interval.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PivStep {
    /// The paper's single-parameter `ξ_T` from `G(q)` (the reference).
    PaperStructure,
    /// The paper's `τ` at its `ξ_T` (the reference).
    PaperAutocorrelation,
    /// The windowed `G(q)` fit: `ξ_T`, the amplitude and with it `v0`.
    WindowedStructure,
    /// The windowed `τ` fit.
    WindowedAutocorrelation,
    /// A jackknife over the blocks (the fit keeps its curvature's interval).
    Jackknife,
    /// A curve drawn from a fit (panel C's or D's).
    Curve,
    /// The tracers carried by the field (panel F).
    Tracers,
}

impl PivStep {
    /// The curve whose fit or panel the step makes: `G(q)` for the structure fits (and their
    /// jackknife), the autocorrelation for the τ fits, the tracers' `F_s`; none for a curve
    /// drawn from a fit.
    pub fn curve(self) -> Option<Observable> {
        match self {
            Self::PaperStructure | Self::WindowedStructure | Self::Jackknife => {
                Some(Observable::VelocityStructure)
            }
            Self::PaperAutocorrelation | Self::WindowedAutocorrelation => {
                Some(Observable::VelocityAutocorrelation)
            }
            Self::Tracers => Some(Observable::SelfIntermediateScattering),
            Self::Curve => None,
        }
    }

    /// What the step is, in a few words for a plot's title.
    pub fn name(self) -> &'static str {
        match self {
            Self::PaperStructure => "the paper's G(q) fit",
            Self::PaperAutocorrelation => "the paper's τ fit",
            Self::WindowedStructure => "the windowed G(q) fit",
            Self::WindowedAutocorrelation => "the windowed τ fit",
            Self::Jackknife => "a jackknife",
            Self::Curve => "a fitted curve",
            Self::Tracers => "the tracers",
        }
    }

    /// Whether the step is one a run is asked for, so that its failure fails the run: the
    /// windowed fits. The paper's reference fit failing is reported, never an error.
    pub fn requested(self) -> bool {
        matches!(
            self,
            Self::WindowedStructure | Self::WindowedAutocorrelation
        )
    }
}

/// A failed step of a PIV scene and why (with the data's units named).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PivFailure {
    /// The step.
    pub step: PivStep,
    /// Why it failed.
    pub message: String,
}

impl std::fmt::Display for PivFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let what = if self.step.requested() {
            ""
        } else {
            " (not fatal)"
        };
        write!(f, "{}{what}", self.message)
    }
}

impl PivResults {
    /// Whether every requested fit was made (the paper's reference and the curves aside).
    pub fn requested_fits_made(&self) -> bool {
        self.failures.iter().all(|f| !f.step.requested())
    }
}

/// `v0 = √(A Δx Δy/a_c · ⟨|v|²⟩)` with its jackknife interval over `amplitudes` (one refit per
/// block left out, with the other blocks' mean square speed); without them, the error of `A` at
/// fixed `ξ_T` and the interval `v0 ± 1.96 SE`.
pub(super) fn self_propulsion(
    w: &WindowedFit,
    (setup, amplitudes): (&WindowedSetup, &[f64]),
    m: &Measured,
    cell_area: f64,
) -> Estimate {
    let [dx, dy] = setup.spacing;
    let v0_of = |a: f64, ms: f64| (a * dx * dy / cell_area * ms).sqrt();
    let v0 = v0_of(w.amplitude.value, m.mean_square);
    let se = 0.5 * v0 * w.amplitude.standard_error / w.amplitude.value.abs();
    let fallback = Estimate::normal(v0, se);
    // The other blocks' ⟨|v|²⟩, over the jackknife's blocks of frames.
    let rows: Vec<Vec<f64>> = m.frame_mean_square.iter().map(|&x| vec![x]).collect();
    let Ok(others) = swirl_analysis::leave_one_block_out_means(&rows, amplitudes.len()) else {
        return fallback;
    };
    let samples: Vec<f64> = amplitudes
        .iter()
        .zip(&others)
        .map(|(&a, ms)| v0_of(a, ms[0]))
        .collect();
    let fit = swirl_continuum::fits::Fit {
        value: v0,
        standard_error: se,
        interval: fallback.interval,
        reduced_chi_squared: w.xi_transverse.reduced_chi_squared,
        points: w.xi_transverse.points,
    };
    match jackknife(&fit, &samples, setup.confidence) {
        Ok(j) => Estimate::from(&j),
        Err(_) => fallback,
    }
}

/// `τ_α` of tracers carried by a PIV field: the first lag with `F_s(q, t) < 0.5`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TracerRelaxation {
    /// The wave number (1/length).
    pub q: f64,
    /// `τ_α` (time unit), or the longest lag when `F_s` never fell below 0.5.
    pub value: f64,
    /// Whether `F_s` fell below 0.5 (`false`: `τ_α` is at least `value`).
    pub reached: bool,
}

impl TracerRelaxation {
    pub(super) fn new(q: f64, r: swirl_analysis::Relaxation) -> Self {
        let (value, reached) = match r {
            swirl_analysis::Relaxation::Reached(t) => (t, true),
            swirl_analysis::Relaxation::AtLeast(t) => (t, false),
        };
        Self { q, value, reached }
    }
}

/// The paper's method's numbers, when its two fits held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperFits {
    /// `ξ_T`: value, standard error, 95 % interval (length unit).
    pub xi_transverse: Estimate,
    /// Implied `v0/v̄`.
    pub speed_ratio: f64,
    /// `τ`: value, standard error, 95 % interval (time unit).
    pub persistence_time: Estimate,
    /// `μ/ζ = ξ_T²/τ` (length²/time).
    pub shear_over_friction: f64,
}

impl PivResults {
    /// The paper's two fits, or the failures that stopped them.
    pub fn paper_fits(&self) -> Result<PaperFits, String> {
        match (
            self.xi_transverse,
            self.speed_ratio,
            self.persistence_time,
            self.shear_over_friction,
        ) {
            (Some(xi_transverse), Some(speed_ratio), Some(persistence_time), Some(mz)) => {
                Ok(PaperFits {
                    xi_transverse,
                    speed_ratio,
                    persistence_time,
                    shear_over_friction: mz,
                })
            }
            _ => Err(self
                .failures
                .iter()
                .map(|f| f.message.as_str())
                .collect::<Vec<_>>()
                .join("; ")),
        }
    }
}

/// The windowed `G(q)` fit of [`swirl_continuum::window`]: `ξ_T` with the window's transfer
/// function, the grid's aliases and a white floor in the model.
#[derive(Debug, Clone, Serialize)]
pub struct WindowedReport {
    /// `ξ_T` (length unit): value, standard error, 95 % interval.
    pub xi_transverse: Estimate,
    /// Reduced χ² (n − 3 degrees of freedom).
    pub reduced_chi_squared: f64,
    /// Shells fitted.
    pub shells: usize,
    /// The amplitude `A` and its standard error (units of G/⟨|v|²⟩).
    pub amplitude: [f64; 2],
    /// The white floor `N` and its standard error (units of G/⟨|v|²⟩).
    pub floor: [f64; 2],
    /// The window's sides (length unit), or `None` for a synthetic field (its spectrum on the
    /// grid's lattice: no window, no aliases).
    pub window: Option<[f64; 2]>,
    /// The largest |q| fitted (1/length).
    pub q_max: f64,
    /// `τ` at this `ξ_T`, the model's modes seen through the same window and sampled as
    /// [`Self::velocity`] says (time unit): value, standard error, 95 % interval.
    pub persistence_time: Option<Estimate>,
    /// What the `τ` model took the vectors to be: displacements over one frame interval (each
    /// mode's autocorrelation averaged over it) or instantaneous velocities.
    pub velocity: super::schema::PivVelocity,
    /// Reduced χ² of the `τ` fit.
    pub persistence_time_reduced_chi_squared: Option<f64>,
    /// `μ/ζ = ξ_T²/τ` (length²/time).
    pub shear_over_friction: Option<f64>,
    /// Blocks of the jackknife that gives the standard errors and intervals (unless
    /// `failures` says it failed; then they are the fits' curvature's).
    pub jackknife_blocks: usize,
    /// The field's rms speed `√⟨|v|²⟩` over frames and unmasked vectors (length/time): what the
    /// windows leave of the cells' speeds.
    pub grid_rms_speed: f64,
    /// `v0 = √(A Δx Δy / a_c · ⟨|v|²⟩)` with the area per cell `a_c` = `fit.cell_area`
    /// (length/time): the
    /// continuum's `G = v0² S` per cell seen through the windows on the grid. Value, standard
    /// error, 95 % interval, from the jackknife over the same blocks (each refit's `A`, which
    /// moves with its `ξ_T`, and the other blocks' `⟨|v|²⟩`); from `A`'s error at fixed `ξ_T`
    /// when the jackknife failed.
    pub self_propulsion_speed: Option<Estimate>,
}
