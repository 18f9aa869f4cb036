//! Scenes: a TOML file that says what to simulate, what to measure and what to predict, and the
//! runner that does exactly that ([`run_scene`]).
//!
//! ```toml
//! name = "soft-disks-quick"
//! seed = 1
//!
//! [model]                      # soft disks: the paper's protocol (PHYSICS.md §8)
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

mod build;
mod frames;
mod observe;
mod output;
mod pause;
mod piv;
mod predict;
mod results;
mod runner;

pub use frames::FrameStore;
pub use piv::{PivFit, PivResults, PivScene, PivSource, Synthetic, run_piv_scene};
pub use results::{
    AlphaRelaxation, ContinuumMeanSquareVelocity, Curve, FittedModuli, MeshCounts, Observable,
    Prediction, RunResults,
};
pub use runner::run_scene;

use serde::{Deserialize, Serialize};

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
    /// The output directory's working files cannot continue this run (the message says which
    /// file and how to start over).
    #[error("{0}")]
    Resume(String),
}

/// The model and its initial packing.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Model {
    /// `"soft_disks"` or `"spv"`.
    pub kind: ModelKind,
    /// Soft disks: side `L` of the square periodic box (N = round(φL²/π)).
    pub box_side: Option<f64>,
    /// Soft disks: packing fraction φ (default 1, the paper's).
    pub packing_fraction: Option<f64>,
    /// Soft disks: radius polydispersity `p`, radii uniform in `[1 − p/2, 1 + p/2]` (default 0.3).
    pub polydispersity: Option<f64>,
    /// Soft disks: stiffness `k` (default 1).
    pub stiffness: Option<f64>,
    /// SPV: number of cells `N`.
    pub cells: Option<usize>,
    /// SPV: shape index `p0 = P0/√A0` (default 3.6, the paper's text; its scripts use ≈ 3.50).
    pub shape_index: Option<f64>,
    /// SPV: relative spread `s` of target areas `A0 = π·U[1 − s/2, 1 + s/2]` (default 0.3).
    pub area_spread: Option<f64>,
    /// SPV: area stiffness `K` (default 1).
    pub area_stiffness: Option<f64>,
    /// SPV: perimeter stiffness `Γ` (default 1).
    pub perimeter_stiffness: Option<f64>,
    /// SPV: `"periodic"` (default) or `"open"` (the paper's ring boundary).
    pub boundary: Option<Boundary>,
    /// SPV open: line tension λ of the ring (default 0.3).
    pub line_tension: Option<f64>,
    /// SPV open: bending stiffness κ of the ring (default 0.5).
    pub bending: Option<f64>,
    /// SPV open: number of boundary particles (default one per cell diameter of circumference).
    pub boundary_particles: Option<usize>,
    /// Force tolerance of the initial minimisation (default 1e-10 times the stiffness `k`, or the
    /// larger of `K` and `Γ`).
    pub relax_tolerance: Option<f64>,
}

/// Which model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// Soft harmonic disks.
    SoftDisks,
    /// The self-propelled Voronoi model.
    Spv,
}

/// SPV boundary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Boundary {
    /// Periodic square box of area Σ A0.
    Periodic,
    /// An open disk-shaped sheet ringed by the paper's boundary particles.
    Open,
}

/// The active dynamics.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Dynamics {
    /// Friction ζ (default 1).
    #[serde(default = "one")]
    pub friction: f64,
    /// Self-propulsion speed `v0` (give this or `effective_temperature`).
    pub speed: Option<f64>,
    /// Effective temperature `T_eff = ζ v0² τ/2` (give this or `speed`).
    pub effective_temperature: Option<f64>,
    /// Persistence time τ.
    pub persistence_time: f64,
    /// Time step (default 0.01, the paper's).
    #[serde(default = "default_dt")]
    pub dt: f64,
    /// Time discarded before measuring (default 0).
    #[serde(default)]
    pub transient: f64,
    /// Time measured.
    pub duration: f64,
    /// `"euler-maruyama"` (default, the paper's) or `"heun"`.
    #[serde(default)]
    pub integrator: IntegratorKind,
    /// Time between snapshots (default 1).
    #[serde(default = "one")]
    pub snapshot_interval: f64,
    /// Time between checkpoints (default: a tenth of the duration).
    pub checkpoint_interval: Option<f64>,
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
}

/// `G(q)` settings.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StructureSettings {
    /// Largest `|q|` (default π).
    #[serde(default = "pi")]
    pub q_max: f64,
    /// Blocks of snapshots for the standard errors (default 10).
    #[serde(default = "ten")]
    pub blocks: usize,
}

/// `C_vv(r)` settings.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CorrelationSettings {
    /// Largest `r` (default 10; at most half the box).
    #[serde(default = "ten_f")]
    pub r_max: f64,
    /// Bin width (default 0.5).
    #[serde(default = "half")]
    pub bin_width: f64,
    /// Blocks of snapshots for the standard errors (default 10).
    #[serde(default = "ten")]
    pub blocks: usize,
}

/// Settings of a time correlation.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LagSettings {
    /// Largest lag (time units; default a tenth of the duration).
    pub max_lag: Option<f64>,
    /// Wave number of `F_s(q, t)` (default 2π, one mean cell radius; only for
    /// `self_intermediate_scattering`).
    pub q: Option<f64>,
}

/// Speed histogram settings.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct HistogramSettings {
    /// Number of bins (default 50).
    #[serde(default = "fifty")]
    pub bins: usize,
    /// Upper end of `|v|/√⟨|v|²⟩` (default 4).
    #[serde(default = "four")]
    pub s_max: f64,
}

/// Trajectory output settings.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySettings {
    /// Write every k-th snapshot (default 1).
    #[serde(default = "one_u")]
    pub every: usize,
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

/// Which predictions to compute beside the measurements.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Predictions {
    /// Mode-predicted `G(q)` from the Hessian of the initial minimum (periodic only).
    #[serde(default)]
    pub modes: bool,
    /// `B` and `μ` from `D(q)` (periodic only).
    #[serde(default)]
    pub moduli: bool,
    /// Continuum `G(q)`, `C_vv(r)` and `⟨v(t)·v(0)⟩` with the measured `B`, `μ` (implies `moduli`).
    #[serde(default)]
    pub continuum: bool,
    /// Largest `|q|` of the moduli fit (default 1.5, the paper's).
    #[serde(default = "q_fit")]
    pub q_fit: f64,
}

impl Default for Predictions {
    fn default() -> Self {
        Self {
            modes: false,
            moduli: false,
            continuum: false,
            q_fit: q_fit(),
        }
    }
}

/// A whole scene.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Name (used in outputs).
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Seed of every random stream.
    pub seed: u64,
    /// Model and packing.
    pub model: Model,
    /// Dynamics.
    pub dynamics: Dynamics,
    /// Measurements.
    #[serde(default)]
    pub observables: Observables,
    /// Predictions.
    #[serde(default)]
    pub predictions: Predictions,
}

fn one() -> f64 {
    1.0
}
fn one_u() -> usize {
    1
}
fn half() -> f64 {
    0.5
}
fn four() -> f64 {
    4.0
}
fn ten() -> usize {
    10
}
fn ten_f() -> f64 {
    10.0
}
fn fifty() -> usize {
    50
}
fn pi() -> f64 {
    std::f64::consts::PI
}
fn default_dt() -> f64 {
    0.01
}
fn q_fit() -> f64 {
    1.5
}

/// Range checks, each naming its key.
struct Checker<'a> {
    file: &'a str,
}

impl Checker<'_> {
    fn fail(&self, key: &str, value: impl std::fmt::Display, allowed: &str) -> SceneError {
        SceneError::Value {
            file: self.file.to_string(),
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }

    fn positive(&self, key: &str, x: f64) -> Result<(), SceneError> {
        if x.is_finite() && x > 0.0 {
            Ok(())
        } else {
            Err(self.fail(key, x, "must be finite and > 0"))
        }
    }

    fn non_negative(&self, key: &str, x: f64) -> Result<(), SceneError> {
        if x.is_finite() && x >= 0.0 {
            Ok(())
        } else {
            Err(self.fail(key, x, "must be finite and ≥ 0"))
        }
    }

    fn range(&self, key: &str, x: f64, lo: f64, hi: f64, allowed: &str) -> Result<(), SceneError> {
        if x.is_finite() && x >= lo && x <= hi {
            Ok(())
        } else {
            Err(self.fail(key, x, allowed))
        }
    }

    fn forbid<T>(&self, key: &str, x: &Option<T>, why: &str) -> Result<(), SceneError> {
        match x {
            Some(_) => Err(self.fail(key, "(set)", why)),
            None => Ok(()),
        }
    }
}

impl Scene {
    /// Parses and checks a scene; `file` names it in errors.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, SceneError> {
        let scene: Scene = toml::from_str(text).map_err(|e| SceneError::Syntax {
            file: file.to_string(),
            message: e.to_string(),
        })?;
        scene.check(file)?;
        Ok(scene)
    }

    /// Reads and checks a scene file.
    pub fn read(path: &std::path::Path) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// The range checks (also run by [`Scene::from_toml`]).
    pub fn check(&self, file: &str) -> Result<(), SceneError> {
        let c = Checker { file };
        let m = &self.model;
        match m.kind {
            ModelKind::SoftDisks => {
                let why = "applies to `kind = \"spv\"` only";
                c.forbid("model.cells", &m.cells, why)?;
                c.forbid("model.shape_index", &m.shape_index, why)?;
                c.forbid("model.area_spread", &m.area_spread, why)?;
                c.forbid("model.area_stiffness", &m.area_stiffness, why)?;
                c.forbid("model.perimeter_stiffness", &m.perimeter_stiffness, why)?;
                c.forbid("model.boundary", &m.boundary, why)?;
                c.forbid("model.line_tension", &m.line_tension, why)?;
                c.forbid("model.bending", &m.bending, why)?;
                c.forbid("model.boundary_particles", &m.boundary_particles, why)?;
                let Some(l) = m.box_side else {
                    return Err(c.fail(
                        "model.box_side",
                        "(missing)",
                        "soft disks need the box side",
                    ));
                };
                c.range("model.box_side", l, 1.0, 1e5, "must be in [1, 1e5]")?;
                let phi = m.packing_fraction.unwrap_or(1.0);
                c.range(
                    "model.packing_fraction",
                    phi,
                    1e-3,
                    3.0,
                    "must be in [0.001, 3]",
                )?;
                let n = (phi * l * l / std::f64::consts::PI).round();
                if n < 1.0 {
                    return Err(c.fail(
                        "model.box_side",
                        l,
                        "too small to hold one disk at this packing fraction",
                    ));
                }
                let p = m.polydispersity.unwrap_or(0.3);
                c.range("model.polydispersity", p, 0.0, 1.9, "must be in [0, 1.9]")?;
                // The neighbour list's range (contact distance plus skin) must fit in half the box.
                let range = 2.0 * (1.0 + p / 2.0) + 0.3;
                if l <= 2.0 * range {
                    return Err(c.fail(
                        "model.box_side",
                        l,
                        &format!(
                            "must exceed {:.2} (twice the largest contact distance plus skin) so \
                             that no disk meets two images of another; at this packing fraction \
                             that means N ≥ {}",
                            2.0 * range,
                            (phi * 4.0 * range * range / std::f64::consts::PI).ceil()
                        ),
                    ));
                }
                c.range(
                    "model.stiffness",
                    m.stiffness.unwrap_or(1.0),
                    1e-6,
                    1e6,
                    "must be in [1e-6, 1e6]",
                )?;
            }
            ModelKind::Spv => {
                let why = "applies to `kind = \"soft_disks\"` only";
                c.forbid("model.box_side", &m.box_side, why)?;
                c.forbid("model.packing_fraction", &m.packing_fraction, why)?;
                c.forbid("model.polydispersity", &m.polydispersity, why)?;
                c.forbid("model.stiffness", &m.stiffness, why)?;
                let Some(n) = m.cells else {
                    return Err(c.fail(
                        "model.cells",
                        "(missing)",
                        "SPV needs the number of cells",
                    ));
                };
                if !(4..=2_000_000).contains(&n) {
                    return Err(c.fail("model.cells", n, "must be in [4, 2000000]"));
                }
                c.range(
                    "model.shape_index",
                    m.shape_index.unwrap_or(3.6),
                    0.0,
                    10.0,
                    "must be in [0, 10]",
                )?;
                c.range(
                    "model.area_spread",
                    m.area_spread.unwrap_or(0.3),
                    0.0,
                    1.9,
                    "must be in [0, 1.9]",
                )?;
                c.non_negative("model.area_stiffness", m.area_stiffness.unwrap_or(1.0))?;
                c.non_negative(
                    "model.perimeter_stiffness",
                    m.perimeter_stiffness.unwrap_or(1.0),
                )?;
                if m.boundary != Some(Boundary::Open) {
                    let why = "applies to `boundary = \"open\"` only";
                    c.forbid("model.line_tension", &m.line_tension, why)?;
                    c.forbid("model.bending", &m.bending, why)?;
                    c.forbid("model.boundary_particles", &m.boundary_particles, why)?;
                }
                c.non_negative("model.line_tension", m.line_tension.unwrap_or(0.3))?;
                c.non_negative("model.bending", m.bending.unwrap_or(0.5))?;
                if let Some(k) = m.boundary_particles
                    && k < 3
                {
                    return Err(c.fail("model.boundary_particles", k, "must be at least 3"));
                }
            }
        }
        if let Some(t) = m.relax_tolerance {
            c.range(
                "model.relax_tolerance",
                t,
                1e-14,
                1.0,
                "must be in [1e-14, 1]",
            )?;
        }
        let d = &self.dynamics;
        c.positive("dynamics.friction", d.friction)?;
        match (d.speed, d.effective_temperature) {
            (Some(v), None) => c.non_negative("dynamics.speed", v)?,
            (None, Some(t)) => c.non_negative("dynamics.effective_temperature", t)?,
            _ => {
                return Err(c.fail(
                    "dynamics.speed",
                    "(both or neither)",
                    "give exactly one of `speed` and `effective_temperature`",
                ));
            }
        }
        c.range(
            "dynamics.persistence_time",
            d.persistence_time,
            1e-9,
            1e9,
            "must be in [1e-9, 1e9]",
        )?;
        c.positive("dynamics.dt", d.dt)?;
        c.non_negative("dynamics.transient", d.transient)?;
        c.positive("dynamics.duration", d.duration)?;
        c.positive("dynamics.snapshot_interval", d.snapshot_interval)?;
        let every = (d.snapshot_interval / d.dt).round();
        if every < 1.0 || ((every * d.dt) - d.snapshot_interval).abs() > 1e-9 * d.snapshot_interval
        {
            return Err(c.fail(
                "dynamics.snapshot_interval",
                d.snapshot_interval,
                "must be a whole number of time steps dt",
            ));
        }
        let steps = (d.duration + d.transient) / d.dt;
        if steps > 1e12 {
            return Err(c.fail(
                "dynamics.duration",
                d.duration,
                "needs more than 10^12 steps: raise dt or shorten the run",
            ));
        }
        let snapshots = (d.duration / d.snapshot_interval).floor();
        if snapshots < 2.0 {
            return Err(c.fail(
                "dynamics.duration",
                d.duration,
                "must hold at least two snapshot intervals",
            ));
        }
        if let Some(ci) = d.checkpoint_interval {
            c.positive("dynamics.checkpoint_interval", ci)?;
        }
        let o = &self.observables;
        let need_blocks = |key: &str, blocks: usize| {
            if blocks < 2 || blocks as f64 > snapshots {
                Err(c.fail(
                    key,
                    blocks,
                    &format!("must be in [2, number of snapshots = {snapshots}]"),
                ))
            } else {
                Ok(())
            }
        };
        if let Some(s) = &o.velocity_structure {
            c.range(
                "observables.velocity_structure.q_max",
                s.q_max,
                1e-6,
                100.0,
                "must be in (0, 100]",
            )?;
            need_blocks("observables.velocity_structure.blocks", s.blocks)?;
        }
        if let Some(s) = &o.velocity_correlation {
            c.positive("observables.velocity_correlation.r_max", s.r_max)?;
            c.positive("observables.velocity_correlation.bin_width", s.bin_width)?;
            if s.r_max / s.bin_width > 1e5 {
                return Err(c.fail(
                    "observables.velocity_correlation.bin_width",
                    s.bin_width,
                    "gives more than 10^5 bins",
                ));
            }
            need_blocks("observables.velocity_correlation.blocks", s.blocks)?;
        }
        for (key, s) in [
            ("velocity_autocorrelation", &o.velocity_autocorrelation),
            (
                "self_intermediate_scattering",
                &o.self_intermediate_scattering,
            ),
            ("mean_square_displacement", &o.mean_square_displacement),
        ] {
            if let Some(s) = s {
                if let Some(l) = s.max_lag {
                    c.range(
                        &format!("observables.{key}.max_lag"),
                        l,
                        d.snapshot_interval,
                        d.duration - d.snapshot_interval,
                        "must be between one snapshot interval and the duration less one interval",
                    )?;
                }
                if let Some(q) = s.q {
                    if key != "self_intermediate_scattering" {
                        return Err(c.fail(
                            &format!("observables.{key}.q"),
                            q,
                            "applies to self_intermediate_scattering only",
                        ));
                    }
                    c.range(
                        &format!("observables.{key}.q"),
                        q,
                        1e-6,
                        1e3,
                        "must be in (0, 1000]",
                    )?;
                }
            }
        }
        if let Some(h) = &o.speed_distribution {
            if !(1..=100_000).contains(&h.bins) {
                return Err(c.fail(
                    "observables.speed_distribution.bins",
                    h.bins,
                    "must be in [1, 100000]",
                ));
            }
            c.range(
                "observables.speed_distribution.s_max",
                h.s_max,
                1e-3,
                1e3,
                "must be in [0.001, 1000]",
            )?;
        }
        if let Some(t) = &o.trajectory
            && t.every == 0
        {
            return Err(c.fail("observables.trajectory.every", 0, "must be at least 1"));
        }
        let p = &self.predictions;
        c.range(
            "predictions.q_fit",
            p.q_fit,
            1e-3,
            100.0,
            "must be in (0, 100]",
        )?;
        let open = m.kind == ModelKind::Spv && m.boundary == Some(Boundary::Open);
        if open && (p.modes || p.moduli || p.continuum) {
            return Err(c.fail(
                "predictions",
                "modes/moduli/continuum",
                "need a periodic box (the q-lattice): not available for the open sheet",
            ));
        }
        if open && o.velocity_structure.is_some() {
            return Err(c.fail(
                "observables.velocity_structure",
                "(set)",
                "needs a periodic box: use velocity_correlation for the open sheet",
            ));
        }
        if p.modes && o.velocity_structure.is_none() {
            return Err(c.fail(
                "predictions.modes",
                true,
                "predicts G(q): ask for observables.velocity_structure too",
            ));
        }
        Ok(())
    }
}
