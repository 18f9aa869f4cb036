//! What a run produces: typed results for programs, and the curves written as CSV and plotted.

use serde::{Deserialize, Serialize};

use crate::error::SceneError;
use crate::schema::Scene;

mod curves;
pub use curves::{Curve, CurveName, Observable, PredictedCurve, Prediction};

/// `B`, `μ` (force/length in 2-D, per cell) from `D(q)` with their fit standard errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FittedModuli {
    /// Bulk modulus `B`.
    #[serde(with = "crate::nonfinite::f64")]
    pub bulk: f64,
    /// Its standard error.
    #[serde(with = "crate::nonfinite::f64")]
    pub bulk_se: f64,
    /// Shear modulus `μ`.
    #[serde(with = "crate::nonfinite::f64")]
    pub shear: f64,
    /// Its standard error.
    #[serde(with = "crate::nonfinite::f64")]
    pub shear_se: f64,
}

impl From<swirl_modes::Moduli> for FittedModuli {
    fn from(m: swirl_modes::Moduli) -> Self {
        Self {
            bulk: m.bulk,
            bulk_se: m.bulk_se,
            shear: m.shear,
            shear_se: m.shear_se,
        }
    }
}

/// The continuum `⟨|v|²⟩` (length²/time²) with the two cut-offs of docs/physics.md.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContinuumMeanSquareVelocity {
    /// With `q_m = 2π/a` (the paper's).
    #[serde(with = "crate::nonfinite::f64")]
    pub paper_cutoff: f64,
    /// With `q_m = 2√π/a` (one mode per cell and component).
    #[serde(with = "crate::nonfinite::f64")]
    pub mode_count_cutoff: f64,
}

/// `τ_α` (time), the first lag at which `F_s(q, t)` falls below `0.5` (physics §6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AlphaRelaxation {
    /// `τ_α`, or the longest lag measured when `F_s` never fell that far.
    #[serde(with = "crate::nonfinite::f64")]
    pub value: f64,
    /// Whether `F_s` fell below `0.5` (`false`: `τ_α` is at least `value`).
    pub reached: bool,
    /// When reached, the lag before `value` (time units), where `F_s` was still at least ½:
    /// `τ_α` lies in `(last_above, value]`. `0` when the first lag measured already fell below
    /// ½, so that `value` is only an upper bound (measure shorter lags: `short_lags`). Absent
    /// when not reached, and from runs made before it was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub last_above: Option<f64>,
    /// The wave vectors `F_s` was averaged over.
    pub wave_vectors: WaveVectors,
    /// Whether the centre-of-mass drift was subtracted.
    pub drift_removed: bool,
}

impl AlphaRelaxation {
    /// From an `F_s` curve (lags `t`, values `f`, lag 0 first): `τ_α` is the first lag with
    /// `F_s < ½`, or at least the longest lag when none is.
    pub fn from_curve(
        t: &[f64],
        f: &[f64],
        wave_vectors: WaveVectors,
        drift_removed: bool,
    ) -> Self {
        let first = f.iter().position(|&v| v < 0.5);
        let value = first.map_or(t.last().copied().unwrap_or(0.0), |l| t[l]);
        Self {
            value,
            reached: first.is_some(),
            last_above: first.map(|l| if l == 0 { 0.0 } else { t[l - 1] }),
            wave_vectors,
            drift_removed,
        }
    }

    /// Whether `τ_α` was only bounded above: `F_s` had fallen below ½ at the first lag.
    pub fn upper_bound_only(&self) -> bool {
        self.reached && self.last_above == Some(0.0)
    }
}

/// The wave vectors of `F_s(q, t)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WaveVectors {
    /// The wave number asked for (1/length): the shell's centre.
    #[serde(with = "crate::nonfinite::f64")]
    pub q: f64,
    /// Mean `|q|` of the vectors used (1/length).
    #[serde(with = "crate::nonfinite::f64")]
    pub mean_q: f64,
    /// Width of the lattice shell (1/length; `None` in the open plane, where the vectors are
    /// `vectors` directions at exactly `|q| = q`).
    pub shell_width: Option<f64>,
    /// Vectors used (of the half plane; `F_s` is even in q).
    pub vectors: usize,
    /// Lattice vectors in the shell, before thinning to `max_vectors`.
    pub in_shell: usize,
}

/// Whether a run can be stationary: its measured part (the duration after the transient) must
/// last at least [`Stationarity::PERSISTENCE_TIMES`] persistence times `τ`, so that the
/// orientations decorrelate many times over, and, once the relaxed packing's modes are known, at
/// least [`Stationarity::RELAXATION_TIMES`] times the slowest mode's relaxation time `ζ/λ_min`
/// (the lowest non-zero eigenvalue), so that every mode forgets where it started. A shorter run
/// (τ = 10⁸ over 50 time units, say) measures a transient, not a steady state: the CLI says so
/// before it starts (and again after the transient when the modes are what is too slow),
/// `results.json` marks it, and validation refuses it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stationarity {
    /// Whether the measured part lasts long enough.
    pub stationary: bool,
    /// Duration after the transient in units of `τ`.
    #[serde(with = "crate::nonfinite::f64")]
    pub persistence_times: f64,
    /// The slowest mode's relaxation time `ζ/λ_min` (time units), when the dense modes of the
    /// relaxed packing were computed.
    pub slowest_mode_time: Option<f64>,
    /// What is too short, and how to fix it (`None` when stationary).
    pub reason: Option<String>,
}

impl Stationarity {
    /// The fewest persistence times a stationary run lasts.
    pub const PERSISTENCE_TIMES: f64 = 10.0;
    /// The fewest relaxation times `ζ/λ_min` of the slowest mode a stationary run lasts.
    pub const RELAXATION_TIMES: f64 = 3.0;

    /// From the scene's `[dynamics]`.
    pub fn of(scene: &Scene) -> Self {
        let d = &scene.dynamics;
        if d.integrator.is_thermal() {
            // No orientations to decorrelate: only the slowest mode can make it not stationary.
            return Self {
                stationary: true,
                persistence_times: f64::INFINITY,
                slowest_mode_time: None,
                reason: None,
            };
        }
        let tau = d.persistence_time;
        let n = d.duration / tau;
        let stationary = n >= Self::PERSISTENCE_TIMES;
        Self {
            stationary,
            persistence_times: n,
            slowest_mode_time: None,
            reason: (!stationary).then(|| {
                format!(
                    "not stationary: dynamics.duration = {} lasts {n:.3e} persistence times τ = {tau} \
                     (at least {} needed for the orientations to decorrelate); raise \
                     dynamics.duration to at least {:e} or lower dynamics.persistence_time",
                    d.duration,
                    Self::PERSISTENCE_TIMES,
                    Self::PERSISTENCE_TIMES * tau
                )
            }),
        }
    }

    /// The same, with the slowest mode's relaxation time `ζ/λ_min` (time units) known.
    pub fn with_slowest_mode(mut self, scene: &Scene, relaxation_time: f64) -> Self {
        self.slowest_mode_time = Some(relaxation_time);
        let duration = scene.dynamics.duration;
        let needed = Self::RELAXATION_TIMES * relaxation_time;
        if duration < needed {
            let slow = format!(
                "not stationary: dynamics.duration = {duration} is shorter than {} relaxation \
                 times of the slowest mode, ζ/λ_min = {relaxation_time:.4e} (the relaxed \
                 packing's lowest non-zero eigenvalue); raise dynamics.duration to at least \
                 {needed:.3e}",
                Self::RELAXATION_TIMES
            );
            self.stationary = false;
            self.reason = Some(match self.reason {
                Some(r) => format!("{r}; {slow}"),
                None => slow,
            });
        }
        self
    }
}

/// What the SPV model's kept Delaunay mesh did during the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct MeshCounts {
    /// Repairs (calls that found the mesh no longer Delaunay).
    pub repairs: u64,
    /// Edge flips.
    pub flips: u64,
    /// Full rebuilds.
    pub rebuilds: u64,
}

/// What the cells' division and extrusion did over the whole run (transient included), with
/// the measured rates beside the rule's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PopulationReport {
    /// Cells at the start and at the end.
    pub initial_cells: usize,
    /// Cells at the end.
    pub final_cells: usize,
    /// Mean number of cells over the first and the second half of the snapshots: equal within
    /// their fluctuations when the density is steady.
    #[serde(with = "crate::nonfinite::pair")]
    pub mean_cells_halves: [f64; 2],
    /// Tracers (never divide nor die; the time correlations are theirs).
    pub tracers: usize,
    /// Division attempts made.
    pub attempts: u64,
    /// Divisions and extrusions that happened.
    pub divisions: u64,
    /// Extrusions that happened.
    pub deaths: u64,
    /// Mean coordination `⟨z⟩` of the cells given a chance to divide.
    #[serde(with = "crate::nonfinite::f64")]
    pub mean_coordination: f64,
    /// Measured division rate per cell (1/time): divisions over cell-time at risk.
    #[serde(with = "crate::nonfinite::f64")]
    pub division_rate: f64,
    /// The rule's expectation `⟨d(1 − z_i/z_max)⟩` over the same chances (1/time), and the
    /// binomial standard error of the measured rate.
    #[serde(with = "crate::nonfinite::pair")]
    pub division_rate_rule: [f64; 2],
    /// Measured extrusion rate per cell (1/time), and the binomial standard error about the set
    /// rate `a`.
    #[serde(with = "crate::nonfinite::pair")]
    pub death_rate: [f64; 2],
}

impl PopulationReport {
    /// The report of a population with ledger `l` whose attempts each cover `window` time
    /// (`every · dt`), with the set death rate `a`.
    pub fn new(
        (initial_cells, population): (usize, &swirl_dynamics::Population),
        mean_cells_halves: [f64; 2],
        window: f64,
    ) -> Self {
        let l = population.ledger();
        let exposure = (l.division_trials as f64 * window).max(f64::MIN_POSITIVE);
        let death_exposure = (l.death_trials as f64 * window).max(f64::MIN_POSITIVE);
        let p = population.rules().death_rate * window;
        Self {
            initial_cells,
            final_cells: population.len(),
            mean_cells_halves,
            tracers: population.tracer_count(),
            attempts: l.attempts,
            divisions: l.divisions,
            deaths: l.deaths,
            mean_coordination: l.coordination_sum / (l.division_trials as f64).max(1.0),
            division_rate: l.divisions as f64 / exposure,
            division_rate_rule: [
                l.expected_divisions / exposure,
                l.division_variance.sqrt() / exposure,
            ],
            death_rate: [
                l.deaths as f64 / death_exposure,
                (l.death_trials as f64 * p * (1.0 - p)).sqrt() / death_exposure,
            ],
        }
    }
}

/// Everything a run produced (also written as `results.json`; run times go to `timing.json` so
/// that two runs of one scene give byte-identical result files).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunResults {
    /// The scene as run.
    pub scene: Scene,
    /// Number of particles (cells, plus boundary particles of an open sheet).
    pub particles: usize,
    /// Self-propulsion speed `v0` used.
    #[serde(with = "crate::nonfinite::f64")]
    pub speed: f64,
    /// Effective temperature `ζ v0² τ/2`.
    #[serde(with = "crate::nonfinite::f64")]
    pub effective_temperature: f64,
    /// Max |F| and energy of the initial minimum.
    #[serde(with = "crate::nonfinite::f64")]
    pub initial_max_force: f64,
    /// Energy of the initial minimum.
    #[serde(with = "crate::nonfinite::f64")]
    pub initial_energy: f64,
    /// `B`, `μ` and their standard errors, when asked for.
    pub moduli: Option<FittedModuli>,
    /// Measured `⟨|v|²⟩` over all snapshots.
    #[serde(with = "crate::nonfinite::f64")]
    pub mean_square_velocity: f64,
    /// Its standard error (block averaging in 20 blocks of snapshots, or fewer if short).
    #[serde(with = "crate::nonfinite::f64")]
    pub mean_square_velocity_se: f64,
    /// The mode sum `⟨|v|²⟩` of the chain the run integrates (exact Euler–Maruyama, Heun up to
    /// 2500 cells, else continuous time), when the modes were asked for (up to 20 000 cells:
    /// the sparse trace costs ~N²).
    pub modes_mean_square_velocity: Option<f64>,
    /// Continuum `⟨|v|²⟩` with the two cut-offs, when asked for.
    pub continuum_mean_square_velocity: Option<ContinuumMeanSquareVelocity>,
    /// `τ_α`, when `F_s` was asked for.
    pub tau_alpha: Option<AlphaRelaxation>,
    /// Snapshots analysed.
    pub snapshots: u64,
    /// Time of the first snapshot analysed (time units from step 0, so the transient included;
    /// the trajectory's `Time` has the same origin).
    #[serde(with = "crate::nonfinite::f64")]
    pub first_snapshot_time: f64,
    /// Time between snapshots (time units): the unit step of every lag.
    #[serde(with = "crate::nonfinite::f64")]
    pub snapshot_interval: f64,
    /// Whether the measured part was long enough to be stationary.
    pub stationarity: Stationarity,
    /// What the time step costs: the bias of `⟨|v|²⟩` against continuous time.
    pub time_step: crate::timestep::TimeStepCost,
    /// Whether a Hessian was assembled (only when modes or moduli were asked for).
    pub built_hessian: bool,
    /// Repair/flip/rebuild counts of an SPV triangulation.
    pub mesh: Option<MeshCounts>,
    /// Whether the run resumed from a checkpoint.
    pub resumed_from_step: Option<u64>,
    /// What division and extrusion did, for a scene with a `[population]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub population: Option<PopulationReport>,
    /// The curves.
    pub curves: Vec<Curve>,
    /// Wall-clock seconds of the stages (kept out of `results.json`).
    #[serde(skip)]
    pub seconds: Vec<(String, f64)>,
}

impl RunResults {
    /// A finished run read back from its `results.json` at `path`: the scene in it is checked
    /// again ([`SceneFile::check`](crate::SceneFile::check)), every finite number comes back to
    /// the bit, NaN (written `null`) as NaN and an infinity (written `"inf"`) as itself, and the
    /// stage times (kept out of the file) are empty. The file is read whole: at most
    /// [`Self::MAX_FILE_BYTES`].
    pub fn read(path: &std::path::Path) -> Result<Self, SceneError> {
        let io = |message: String| SceneError::Io {
            path: path.display().to_string(),
            message,
        };
        let len = std::fs::metadata(path)
            .map_err(|e| io(e.to_string()))?
            .len();
        if len > Self::MAX_FILE_BYTES {
            return Err(io(format!(
                "{len} bytes is more than a results.json holds (at most {})",
                Self::MAX_FILE_BYTES
            )));
        }
        let text = std::fs::read_to_string(path).map_err(|e| io(e.to_string()))?;
        serde_json::from_str(&text).map_err(|e| SceneError::Syntax {
            file: path.display().to_string(),
            message: e.to_string(),
        })
    }

    /// The largest `results.json` [`RunResults::read`] reads (bytes): its curves are at most
    /// a few thousand points each.
    pub const MAX_FILE_BYTES: u64 = 256 << 20;

    /// The curve of `observable`, if the scene asked for it.
    pub fn curve(&self, observable: Observable) -> Option<&Curve> {
        self.curves
            .iter()
            .find(|c| c.name == CurveName::Observable(observable))
    }
}
