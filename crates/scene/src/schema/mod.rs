//! The scene schema as types: a tagged model (soft disks | SPV, the SPV boundary periodic | an
//! open sheet), the dynamics, the observables and the predictions. Each section's defaults are
//! written once, in its `Default` (or, for a model whose size has no default, its `new`).
//!
//! The TOML keeps its flat `[model]` table (`kind = "soft_disks"` or `"spv"` beside the
//! parameters); [`crate::check`] turns it into these types, naming the key of anything wrong.

use serde::{Deserialize, Serialize};
use swirl_dynamics::SpvRecipe;
use swirl_models::PaperBoundary;

mod observables;
pub use observables::{
    CorrelationSettings, HistogramSettings, LagSettings, Observables, ShortLags, StructureSettings,
    TrajectoryFormat, TrajectorySettings,
};

/// A whole scene (see the crate docs of [`crate`] for the file).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scene {
    /// Name (used in outputs).
    pub name: String,
    /// Free text.
    pub description: String,
    /// Seed of every random stream.
    pub seed: u64,
    /// Model and packing.
    pub model: Model,
    /// Dynamics.
    pub dynamics: Dynamics,
    /// Measurements.
    pub observables: Observables,
    /// Predictions.
    pub predictions: Predictions,
    /// Division and extrusion of the cells (soft disks only; none when absent).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub population: Option<PopulationSettings>,
    /// Names of the scene's length and time units, for axis labels (none: the model's own,
    /// `σ̄` and `ζ/k` for soft disks, `r̄` and `ζ/(K r̄²)` for SPV).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub units: Option<UnitNames>,
}

/// `units = { length = "µm", time = "h" }`: what a scene's lengths and times are measured in.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct UnitNames {
    /// The length unit (e.g. `µm`).
    pub length: String,
    /// The time unit (e.g. `h`).
    pub time: String,
}

impl From<&swirl_analysis::Units> for UnitNames {
    /// The names of a PIV series' units.
    fn from(u: &swirl_analysis::Units) -> Self {
        Self {
            length: u.length.clone(),
            time: u.time.clone(),
        }
    }
}

/// `[population]`: SAMoS's division and extrusion at confluence (physics §1), every key but the
/// two rates defaulting to [`swirl_dynamics::DivisionRules::new`]'s.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PopulationSettings {
    /// Steps between attempts (100).
    #[serde(default = "defaults::population_every")]
    pub every: u64,
    /// Division rate `d` (1/time) of a cell without neighbours.
    pub division_rate: f64,
    /// Extrusion rate `a` (1/time).
    pub death_rate: f64,
    /// Coordination `z_max` at which division stops (8).
    #[serde(default = "defaults::max_coordination")]
    pub max_coordination: f64,
    /// Split distance `s` in mother's radii (0.5).
    #[serde(default = "defaults::half")]
    pub split_distance: f64,
    /// Split fraction `α` (0.5): daughter at `r + α s R n̂`, mother at `r − (1 − α) s R n̂`.
    #[serde(default = "defaults::half")]
    pub split_fraction: f64,
    /// A daughter's radius `r_new` (length; default the mother's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub new_radius: Option<f64>,
    /// Polydispersity of daughters: `r_new(1 + p(U − ½))` (0).
    #[serde(default)]
    pub polydispersity: f64,
    /// Steps over which a newborn's stiffness rises from half to full (1000).
    #[serde(default = "defaults::phase_in_steps")]
    pub phase_in_steps: u64,
    /// Fraction of the initial cells that never divide nor die (0.05); the time correlations
    /// (`⟨v(t)·v(0)⟩`, MSD, `F_s`) are measured on them.
    #[serde(default = "defaults::tracer_fraction")]
    pub tracer_fraction: f64,
}

impl PopulationSettings {
    /// The rules the dynamics takes.
    pub fn rules(&self) -> swirl_dynamics::DivisionRules {
        swirl_dynamics::DivisionRules {
            every: self.every,
            division_rate: self.division_rate,
            death_rate: self.death_rate,
            max_coordination: self.max_coordination,
            split_distance: self.split_distance,
            split_fraction: self.split_fraction,
            new_radius: self.new_radius,
            polydispersity: self.polydispersity,
            phase_in_steps: self.phase_in_steps,
            tracer_fraction: self.tracer_fraction,
        }
    }
}

/// The model and its initial packing (physics §2, §8). Serialised flat, as in the scene
/// file, every value filled in.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Model {
    /// Soft harmonic disks in a square periodic box.
    SoftDisks(SoftDiskModel),
    /// The self-propelled Voronoi model.
    Spv(SpvModel),
}

impl Model {
    /// Force tolerance of the relaxations (force): the scene's `relax_tolerance`, else 1e-10 of
    /// the force scale (`k`, or the larger of `K` and `Γ`), above the rounding floor of the
    /// forces however stiff the model.
    pub fn relax_tolerance(&self) -> f64 {
        let (given, scale) = match self {
            Model::SoftDisks(m) => (m.relax_tolerance, m.stiffness),
            Model::Spv(m) => (
                m.relax_tolerance,
                m.area_stiffness.max(m.perimeter_stiffness).max(1e-300),
            ),
        };
        given.unwrap_or(1e-10 * scale)
    }

    /// The mean cell radius `σ̄` (length): the model's `radius` (default 1; for SPV the mean
    /// target area is `π r̄²`). `F_s`'s default wave number is `2π/σ̄`.
    pub fn mean_radius(&self) -> f64 {
        match self {
            Model::SoftDisks(m) => m.mean_radius(),
            Model::Spv(m) => m.radius.unwrap_or(1.0),
        }
    }

    /// Whether the model lives in a periodic box (soft disks, periodic SPV).
    pub fn is_periodic(&self) -> bool {
        !matches!(
            self,
            Model::Spv(SpvModel {
                boundary: SpvBoundary::Open(_),
                ..
            })
        )
    }
}

/// Soft disks: `N = round(φ Lx Ly/(π σ̄²))` disks of radii uniform in `σ̄[1 − p/2, 1 + p/2]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SoftDiskModel {
    /// Side `L` of the square periodic box, or its width `Lx` (length).
    pub box_side: f64,
    /// Height `Ly` of a rectangular box (length; default `box_side`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub box_height: Option<f64>,
    /// Mean radius `σ̄` (length; default 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// The matched runs' attraction `ε` ([`swirl_models::PairLaw::Attractive`]; none when
    /// absent: harmonic disks).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub attraction: Option<f64>,
    /// Packing fraction φ (the paper's 1).
    pub packing_fraction: f64,
    /// Radius polydispersity `p` (0.3).
    pub polydispersity: f64,
    /// Stiffness `k` (force/length; 1).
    pub stiffness: f64,
    /// Force tolerance of the initial minimisation (default: see [`Model::relax_tolerance`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relax_tolerance: Option<f64>,
}

impl SoftDiskModel {
    /// The box sides `[Lx, Ly]`.
    pub fn sides(&self) -> [f64; 2] {
        [self.box_side, self.box_height.unwrap_or(self.box_side)]
    }

    /// The mean radius `σ̄`.
    pub fn mean_radius(&self) -> f64 {
        self.radius.unwrap_or(1.0)
    }

    /// The pair law.
    pub fn law(&self) -> swirl_models::PairLaw {
        match self.attraction {
            None => swirl_models::PairLaw::Harmonic,
            Some(epsilon) => swirl_models::PairLaw::Attractive { epsilon },
        }
    }

    /// The paper's disks in a box of side `box_side`: φ = 1, p = 0.3, k = 1.
    pub fn new(box_side: f64) -> Self {
        Self {
            box_side,
            box_height: None,
            radius: None,
            attraction: None,
            packing_fraction: 1.0,
            polydispersity: 0.3,
            stiffness: 1.0,
            relax_tolerance: None,
        }
    }
}

/// The SPV model: `N` cells of target areas `A0 = π r̄²·U[1 − s/2, 1 + s/2]` and shape index
/// `p0`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpvModel {
    /// Number of cells `N`.
    pub cells: usize,
    /// Mean cell radius `r̄` (length; default 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// `Ly/Lx` of the periodic box (default 1: square; periodic only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub box_aspect: Option<f64>,
    /// Shape index `p0 = P0/√A0` (3.6, the paper's text; its scripts use ≈ 3.50).
    pub shape_index: f64,
    /// Relative spread `s` of the target areas (0.3).
    pub area_spread: f64,
    /// Area stiffness `K` (1).
    pub area_stiffness: f64,
    /// Perimeter stiffness `Γ` (1).
    pub perimeter_stiffness: f64,
    /// Periodic square box of area Σ A0, or the paper's open sheet.
    #[serde(flatten)]
    pub boundary: SpvBoundary,
    /// Force tolerance of the initial minimisation (default: see [`Model::relax_tolerance`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relax_tolerance: Option<f64>,
}

impl SpvModel {
    /// `cells` cells with the paper's parameters (those of [`SpvRecipe::paper`]) in a periodic
    /// box.
    pub fn new(cells: usize) -> Self {
        let paper = SpvRecipe::paper(cells);
        Self {
            cells,
            radius: None,
            box_aspect: None,
            shape_index: paper.shape_index,
            area_spread: paper.area_spread,
            area_stiffness: paper.area_stiffness,
            perimeter_stiffness: paper.perimeter_stiffness,
            boundary: SpvBoundary::Periodic,
            relax_tolerance: None,
        }
    }
}

/// The SPV sheet's boundary.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "boundary", rename_all = "snake_case")]
pub enum SpvBoundary {
    /// A periodic square box of area Σ A0.
    Periodic,
    /// A disk-shaped sheet ringed by the paper's boundary particles.
    Open(OpenSheet),
}

/// The open sheet's ring (physics §2).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OpenSheet {
    /// Line tension λ of the ring (the paper's 0.3).
    pub line_tension: f64,
    /// Bending stiffness κ of the ring (the paper's 0.5).
    pub bending: f64,
    /// Number of boundary particles (default: one per cell diameter of circumference).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub boundary_particles: Option<usize>,
}

impl Default for OpenSheet {
    fn default() -> Self {
        let b = PaperBoundary::default();
        Self {
            line_tension: b.line_tension,
            bending: b.bending,
            boundary_particles: None,
        }
    }
}

/// The active dynamics (physics §1).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Dynamics {
    /// Friction ζ (1).
    #[serde(default = "defaults::friction")]
    pub friction: f64,
    /// Self-propulsion speed `v0` (give this or `effective_temperature`).
    pub speed: Option<f64>,
    /// Effective temperature `T_eff = ζ v0² τ/2` (give this or `speed`).
    pub effective_temperature: Option<f64>,
    /// Persistence time τ.
    pub persistence_time: f64,
    /// Time step (the paper's 0.01).
    #[serde(default = "defaults::dt")]
    pub dt: f64,
    /// Time discarded before measuring (0).
    #[serde(default)]
    pub transient: f64,
    /// Time measured.
    pub duration: f64,
    /// `"euler-maruyama"` (the paper's) or `"heun"`.
    #[serde(default)]
    pub integrator: IntegratorKind,
    /// Time between snapshots (1).
    #[serde(default = "defaults::snapshot_interval")]
    pub snapshot_interval: f64,
    /// Time between checkpoints (default: a tenth of the duration).
    pub checkpoint_interval: Option<f64>,
    /// Alignment time `τ_v` of each cell's polarity to its own velocity (time; none when
    /// absent): `dθ/dt += (1/τ_v) sin(θ_v − θ)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_alignment_time: Option<f64>,
    /// Polar alignment `J` to the contacts' polarities (1/time; none when absent):
    /// `dθ_i/dt += J Σ_j sin(θ_j − θ_i)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neighbour_alignment: Option<f64>,
}

impl Dynamics {
    /// Dynamics of persistence time `τ` measured for `duration` (time units), every other key
    /// at its scene-file default: ζ = 1, dt = 0.01, no transient, Euler–Maruyama, a snapshot
    /// every time unit, no checkpoints, no alignment; give `speed` or
    /// `effective_temperature` before the scene is checked.
    pub fn new(persistence_time: f64, duration: f64) -> Self {
        Self {
            friction: defaults::friction(),
            speed: None,
            effective_temperature: None,
            persistence_time,
            dt: defaults::dt(),
            transient: 0.0,
            duration,
            integrator: IntegratorKind::default(),
            snapshot_interval: defaults::snapshot_interval(),
            checkpoint_interval: None,
            velocity_alignment_time: None,
            neighbour_alignment: None,
        }
    }

    /// The polar alignment of the orientations (none unless asked).
    pub fn alignment(&self) -> swirl_dynamics::Alignment {
        swirl_dynamics::Alignment {
            velocity_time: self.velocity_alignment_time.unwrap_or(f64::INFINITY),
            neighbour: self.neighbour_alignment.unwrap_or(0.0),
        }
    }
}

/// The defaults of [`Dynamics`] whose section has required keys (so no `Default`).
mod defaults {
    pub(super) fn friction() -> f64 {
        1.0
    }
    pub(super) fn dt() -> f64 {
        0.01
    }
    pub(super) fn snapshot_interval() -> f64 {
        1.0
    }
    pub(super) fn population_every() -> u64 {
        100
    }
    pub(super) fn max_coordination() -> f64 {
        8.0
    }
    pub(super) fn half() -> f64 {
        0.5
    }
    pub(super) fn phase_in_steps() -> u64 {
        1000
    }
    pub(super) fn tracer_fraction() -> f64 {
        0.05
    }
}

impl Dynamics {
    /// The drive: `v0` given, or from `T_eff` (the checker makes sure exactly one is given).
    pub fn drive(&self) -> Result<swirl_models::Drive, swirl_models::Error> {
        use swirl_models::Drive;
        let (zeta, tau) = (self.friction, self.persistence_time);
        match (self.speed, self.effective_temperature) {
            (Some(v), None) => Drive::new(zeta, v, tau),
            (None, Some(t)) => Drive::from_effective_temperature(zeta, t, tau),
            _ => Err(swirl_models::Error::InvalidParameter {
                name: "dynamics.speed / dynamics.effective_temperature",
                value: f64::NAN,
                expected: "exactly one of the two given",
            }),
        }
    }
}

/// Integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum IntegratorKind {
    /// Euler–Maruyama.
    #[default]
    EulerMaruyama,
    /// Stochastic Heun.
    Heun,
    /// Passive overdamped Brownian motion `ζ ṙ = F + √(2ζT) ξ` at `T = effective_temperature`
    /// (Euler–Maruyama; no self-propulsion, `persistence_time` unused): the paper's thermal
    /// column of Fig. 2. Velocities are the drift `F/ζ`; no mode predictions.
    Thermal,
}

impl IntegratorKind {
    /// Whether this is passive Brownian motion rather than active dynamics.
    pub fn is_thermal(self) -> bool {
        self == IntegratorKind::Thermal
    }
}

/// Which predictions to compute beside the measurements.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Predictions {
    /// Mode-predicted `G(q)` from the Hessian of the relaxed snapshot (periodic only).
    pub modes: bool,
    /// `B` and `μ` from `D(q)` (periodic only).
    pub moduli: bool,
    /// Continuum `G(q)`, `C_vv(r)` and `⟨v(t)·v(0)⟩` with the measured `B`, `μ` (implies `moduli`).
    pub continuum: bool,
    /// Largest `|q|` of the moduli fit (the paper's 1.5).
    pub q_fit: f64,
}

impl Default for Predictions {
    fn default() -> Self {
        Self {
            modes: false,
            moduli: false,
            continuum: false,
            q_fit: 1.5,
        }
    }
}
