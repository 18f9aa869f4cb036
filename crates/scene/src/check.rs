//! From the scene file to the typed [`Scene`]: the TOML is parsed into a raw form (the flat
//! `[model]` table as written), then each section is checked by its own function, which names
//! the key, the value and the allowed range of anything wrong and applies the section's
//! defaults. Limits that belong to a crate (the smallest box soft disks accept) are asked of it.

use serde::{Deserialize, Deserializer, Serialize};

use crate::check_model::{ModelFile, model};
use crate::check_observables::observables;
use crate::checker::{Checker, syntax_message};
use crate::error::SceneError;
use crate::schema::{
    Dynamics, Model, Observables, PopulationSettings, Predictions, Scene, UnitNames,
};

/// A scene as its file is written: the flat `[model]` table ([`ModelFile`]) and the other
/// sections as they are. It is the one way to a [`Scene`]: a TOML file
/// ([`Scene::from_toml`]), or a program (sweeps, reproduce, matched scenes) that fills or edits
/// one and then calls [`SceneFile::check`], which applies the defaults and checks every value
/// against its range, naming its key.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// The scene's name, which names its output folder `runs/NAME`.
    pub name: String,
    /// One line saying what the scene is.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// The seed of every random stream of the run.
    pub seed: u64,
    /// `[model]`.
    pub model: ModelFile,
    /// `[dynamics]`.
    pub dynamics: Dynamics,
    /// `[observables]`: what to measure (nothing not listed).
    #[serde(default)]
    pub observables: Observables,
    /// `[predictions]`.
    #[serde(default)]
    pub predictions: Predictions,
    /// `[population]`: cells that divide and are extruded.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub population: Option<PopulationSettings>,
    /// `[units]`: the names of the length and time units in the outputs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub units: Option<UnitNames>,
}

/// A scene is read back (from a run's `scene.json` or `results.json`) the one checked way: as
/// a [`SceneFile`], then [`SceneFile::check`]ed, so no unchecked scene can be made.
impl<'de> Deserialize<'de> for Scene {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        SceneFile::deserialize(d)?
            .check("scene")
            .map_err(serde::de::Error::custom)
    }
}

impl SceneFile {
    /// The scene file `name` with `seed`, `model` and `dynamics`, measuring nothing and
    /// predicting nothing until its `observables` and `predictions` are set.
    pub fn new(name: &str, seed: u64, model: ModelFile, dynamics: Dynamics) -> Self {
        Self {
            name: name.to_string(),
            description: String::new(),
            seed,
            model,
            dynamics,
            observables: Observables::default(),
            predictions: Predictions::default(),
            population: None,
            units: None,
        }
    }

    /// The file's TOML text, as a scene file would be written.
    pub fn to_toml(&self) -> Result<String, SceneError> {
        toml::to_string(self).map_err(|e| SceneError::Syntax {
            file: self.name.clone(),
            message: e.to_string(),
        })
    }

    /// Parses a scene file's TOML (no value is checked yet); `file` names it in errors.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, SceneError> {
        toml::from_str(text).map_err(|e| SceneError::Syntax {
            file: file.to_string(),
            message: syntax_message(&e),
        })
    }

    /// The checked scene: every section's defaults applied and every value in its range (an
    /// error names the key, the value and the range); `file` names the scene in errors.
    pub fn check(self, file: &str) -> Result<Scene, SceneError> {
        let raw = self;
        let c = Checker { file };
        c.file_name("name", &raw.name)?;
        let model = model(&c, &raw.model)?;
        dynamics(&c, &raw.dynamics)?;
        observables(&c, &raw.observables, &raw.dynamics)?;
        predictions(&c, &raw.predictions, &raw.observables, &model)?;
        let p = &raw.predictions;
        if raw.dynamics.integrator.is_thermal() && (p.modes || p.moduli || p.continuum) {
            return Err(c.fail(
                "predictions",
                "(modes, moduli or continuum)",
                "predict active velocities: a thermal scene has none, leave them out",
            ));
        }
        crate::memory_check::memory(&c, &model, &raw.observables, &raw.dynamics)?;
        if let Some(pop) = &raw.population {
            population(&c, pop, &model, &raw.dynamics)?;
            population_observables(&c, pop, &raw.observables)?;
            if p.modes || p.moduli || p.continuum {
                return Err(c.fail(
                    "predictions",
                    "(modes, moduli or continuum)",
                    "need one fixed configuration: cells that divide have none; leave out the \
                     predictions or the [population] section",
                ));
            }
        }
        Ok(Scene {
            name: raw.name,
            description: raw.description,
            seed: raw.seed,
            model,
            dynamics: raw.dynamics,
            observables: raw.observables,
            predictions: raw.predictions,
            population: raw.population,
            units: raw.units,
        })
    }
}

/// `[population]`: soft disks under active dynamics; every rule within range, each attempt's
/// probabilities at most 1 at this `dt` (the dynamics' own check, its key named here).
fn population(
    c: &Checker,
    p: &PopulationSettings,
    model: &Model,
    d: &Dynamics,
) -> Result<(), SceneError> {
    if !matches!(model, Model::SoftDisks(_)) {
        return Err(c.fail(
            "population",
            "(set)",
            "applies to `kind = \"soft_disks\"` only: an SPV tessellation keeps its cells",
        ));
    }
    if d.integrator.is_thermal() {
        return Err(c.fail(
            "population",
            "(set)",
            "needs active dynamics: a daughter is placed along its mother's polarity",
        ));
    }
    if let Model::SoftDisks(m) = model {
        // A newborn overlaps its sister by (2 − s)R: at full stiffness from birth it is pushed
        // out within ζ/k, far faster than the active motion.
        let relax = d.friction / m.stiffness;
        if (p.phase_in_steps as f64) * d.dt < relax {
            return Err(c.fail(
                "population.phase_in_steps",
                p.phase_in_steps,
                &format!(
                    "must be at least {} steps (the overlap's relaxation time ζ/k = {relax} over \
                     dt = {}): newborns at full stiffness at once kick their sisters apart",
                    (relax / d.dt).ceil(),
                    d.dt
                ),
            ));
        }
    }
    match p.rules().check(d.dt) {
        Err(swirl_dynamics::Error::InvalidParameter {
            name,
            value,
            expected,
        }) => Err(c.fail(&format!("population.{name}"), value, expected)),
        Err(e) => Err(c.fail("population", "(set)", &e.to_string())),
        Ok(()) => Ok(()),
    }
}

/// What cells that divide can measure: the time correlations follow the tracers (there must
/// be some).
fn population_observables(
    c: &Checker,
    p: &PopulationSettings,
    o: &Observables,
) -> Result<(), SceneError> {
    let timed = o.velocity_autocorrelation.is_some()
        || o.mean_square_displacement.is_some()
        || o.self_intermediate_scattering.is_some();
    if o.self_intermediate_scattering
        .as_ref()
        .is_some_and(|s| s.short_lags.is_some())
    {
        return Err(c.fail(
            "observables.self_intermediate_scattering.short_lags",
            "(set)",
            "needs a fixed set of cells: leave it out for cells that divide",
        ));
    }
    if timed && p.tracer_fraction == 0.0 {
        return Err(c.fail(
            "population.tracer_fraction",
            0.0,
            "must be > 0: the time correlations of cells that divide are the tracers'",
        ));
    }
    Ok(())
}

fn dynamics(c: &Checker, d: &Dynamics) -> Result<(), SceneError> {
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
    if d.integrator.is_thermal() && d.effective_temperature.is_none_or(|t| t <= 0.0) {
        return Err(c.fail(
            "dynamics.effective_temperature",
            d.effective_temperature
                .map_or("(none)".into(), |t| t.to_string()),
            "a thermal scene needs the temperature: effective_temperature > 0, and no speed",
        ));
    }
    let tau = d.persistence_time;
    let key = "dynamics.persistence_time";
    c.range(key, tau, 1e-9..=1e9, "must be in [1e-9, 1e9]")?;
    c.positive("dynamics.dt", d.dt)?;
    c.non_negative("dynamics.transient", d.transient)?;
    c.positive("dynamics.duration", d.duration)?;
    c.positive("dynamics.snapshot_interval", d.snapshot_interval)?;
    let every = (d.snapshot_interval / d.dt).round();
    if every < 1.0 || ((every * d.dt) - d.snapshot_interval).abs() > 1e-9 * d.snapshot_interval {
        return Err(c.fail(
            "dynamics.snapshot_interval",
            d.snapshot_interval,
            "must be a whole number of time steps dt",
        ));
    }
    if (d.duration + d.transient) / d.dt > 1e12 {
        return Err(c.fail(
            "dynamics.duration",
            d.duration,
            "needs more than 10^12 steps: raise dt or shorten the run",
        ));
    }
    if (d.duration / d.snapshot_interval).floor() < 2.0 {
        return Err(c.fail(
            "dynamics.duration",
            d.duration,
            "must hold at least two snapshot intervals",
        ));
    }
    if let Some(ci) = d.checkpoint_interval {
        c.positive("dynamics.checkpoint_interval", ci)?;
    }
    if let Some(t) = d.velocity_alignment_time {
        c.positive("dynamics.velocity_alignment_time", t)?;
    }
    if let Some(j) = d.neighbour_alignment
        && !j.is_finite()
    {
        return Err(c.fail("dynamics.neighbour_alignment", j, "must be finite (1/time)"));
    }
    if d.integrator.is_thermal() && d.alignment().is_on() {
        return Err(c.fail(
            "dynamics.integrator",
            "thermal",
            "has no orientations to align: leave out velocity_alignment_time and \
             neighbour_alignment",
        ));
    }
    Ok(())
}

/// The most cells of an open sheet whose modes are predicted (dense, `(2N)²` doubles: 0.4 GB
/// at the paper's N = 3183 with its ring).
pub(crate) const OPEN_MODES_MAX: usize = 4000;

fn predictions(
    c: &Checker,
    p: &Predictions,
    o: &Observables,
    model: &Model,
) -> Result<(), SceneError> {
    c.range(
        "predictions.q_fit",
        p.q_fit,
        1e-3..=100.0,
        "must be in (0, 100]",
    )?;
    let open = !model.is_periodic();
    if open && (p.moduli || p.continuum) {
        return Err(c.fail(
            "predictions",
            "moduli/continuum",
            "need the D(q) of a periodic box: not available for the open sheet (its modes are)",
        ));
    }
    if let Some(f) = o.velocity_structure.as_ref().and_then(|s| s.interior) {
        let key = "observables.velocity_structure.interior";
        if !open {
            return Err(c.fail(
                key,
                f,
                "is for open sheets only: a periodic box has no edge",
            ));
        }
        c.range(key, f, 1e-9..=1.0, "must be in (0, 1]")?;
    }
    if let (true, true, Model::Spv(m)) = (open, p.modes, model)
        && m.cells > OPEN_MODES_MAX
    {
        return Err(c.fail(
            "predictions.modes",
            true,
            &format!(
                "an open sheet's modes take the dense path (its passive ring couples the modes),                  which this build allows up to {OPEN_MODES_MAX} cells; model.cells = {}",
                m.cells
            ),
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

impl Scene {
    /// Parses and checks a scene; `file` names it in errors.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, SceneError> {
        SceneFile::from_toml(text, file)?.check(file)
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
    /// ([`Stationarity`](crate::Stationarity)): known before the run starts.
    pub fn stationarity(&self) -> crate::results::Stationarity {
        crate::results::Stationarity::of(self)
    }
}
