//! The simulations matched to an experiment (issue #22, physics §1–2): the experiment-matched
//! soft disks, the dividing soft disks and the SPV sheet (`scenes/matched-*.toml`) rebuilt in
//! the fitted units of one PIV series — its field of view as the periodic box, its area per
//! cell, the windowed fits' `v0` and `τ`, and stiffnesses scaled so that the packing's shear
//! modulus gives the fitted `μ/ζ` — and run at the series' frame interval.

use crate::check::SceneFile;
use crate::check_model::ModelFile;
use crate::error::SceneError;
use crate::schema::Model;
use crate::schema::{Observables, Scene, TrajectoryFormat, TrajectorySettings, UnitNames};

/// One of the three matched simulations.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MatchedKind {
    /// The soft attractive disks of `matched-soft-disks.toml`.
    SoftDisks,
    /// The same disks dividing and extruded (`matched-dividing.toml`).
    Dividing,
    /// The SPV sheet at `p0 = 3.6` (`matched-spv.toml`).
    Spv,
}

impl MatchedKind {
    /// All three, in the order the plots list them.
    pub const ALL: [MatchedKind; 3] = [Self::SoftDisks, Self::Dividing, Self::Spv];

    /// A short name for folders and legends.
    pub fn name(self) -> &'static str {
        match self {
            Self::SoftDisks => "soft-disks",
            Self::Dividing => "dividing",
            Self::Spv => "spv",
        }
    }

    /// The scene file it starts from.
    fn template(self) -> &'static str {
        match self {
            Self::SoftDisks => include_str!("../scenes/matched-soft-disks.toml"),
            Self::Dividing => include_str!("../scenes/matched-dividing.toml"),
            Self::Spv => include_str!("../scenes/matched-spv.toml"),
        }
    }
}

/// What an experiment fixes in its matched simulations (its own units throughout).
#[derive(Debug, Clone, PartialEq)]
pub struct Matching {
    /// The field of view `[Lx, Ly]` = grid points × spacing (length): the periodic box.
    pub field_of_view: [f64; 2],
    /// Area per cell (length²): the mean radius `√(a_c/π)` at confluence.
    pub cell_area: f64,
    /// Time between frames (time): the snapshot interval.
    pub frame_interval: f64,
    /// Simulated time after the transient (time).
    pub duration: f64,
    /// Self-propulsion speed `v0` (length/time; `None`: the template's, 90 µm/h).
    pub speed: Option<f64>,
    /// Persistence time `τ` (time; `None`: the template's, 2.5 h).
    pub persistence_time: Option<f64>,
    /// `μ/ζ` (length²/time; `None`: the template's stiffnesses).
    pub shear_over_friction: Option<f64>,
    /// The experiment's unit names, given to the scene's outputs (the templates are in µm and
    /// h: a parameter left to the template is only meaningful in those).
    pub units: UnitNames,
    /// The seed of its packing and noise (`None`: the template's, 1).
    pub seed: Option<u64>,
}

/// A matched scene and what it took from the experiment and what from its template.
#[derive(Debug, Clone)]
pub struct MatchedScene {
    /// Which simulation.
    pub kind: MatchedKind,
    /// The scene to run.
    pub scene: Scene,
    /// The template's value used for each parameter the experiment did not fix, and how the
    /// stiffness was set.
    pub notes: Vec<String>,
}

/// Builds `kind`'s scene matched to `m`. Measuring the template packing's shear modulus (to set
/// the stiffness from `μ/ζ`) relaxes one packing (seconds for ~1500 cells).
pub fn matched_scene(kind: MatchedKind, m: &Matching) -> Result<MatchedScene, SceneError> {
    check(m)?;
    let mut f = SceneFile::from_toml(kind.template(), kind.name())?;
    // The template's values, its defaults applied, for the parameters derived from them.
    let template = f.clone().check(kind.name())?;
    let mut notes = Vec::new();
    fit_model(&mut f.model, &template.model, m);
    let s = &mut f;
    let d = &mut s.dynamics;
    let template_tau = d.persistence_time;
    match m.speed {
        Some(v) => d.speed = Some(v),
        None => notes.push(format!(
            "v0 = {} (template; the experiment gave none: pass --cell-area)",
            d.speed.unwrap_or(0.0)
        )),
    }
    match m.persistence_time {
        Some(t) => d.persistence_time = t,
        None => notes.push(format!("τ = {template_tau} (template; τ was not fitted)")),
    }
    let tau = d.persistence_time;
    d.transient = d.transient.max(4.0 * tau);
    d.duration = m.duration;
    d.snapshot_interval = m.frame_interval;
    d.checkpoint_interval = None;
    s.observables = Observables {
        trajectory: Some(TrajectorySettings {
            every: 1,
            format: TrajectoryFormat::Gsd,
        }),
        ..Observables::default()
    };
    if let Some(p) = &s.population {
        notes.push(format!(
            "division {:.4} and extrusion {:.4} per time unit (the template's, per h)",
            p.division_rate, p.death_rate
        ));
    }
    s.description = format!("{} (matched to an experiment)", s.description);
    if let Some(seed) = m.seed {
        s.seed = seed;
    }
    s.units = Some(m.units.clone());
    let file = format!("{} (matched)", s.name);
    let template_dt = s.dynamics.dt;
    // The packing whose shear modulus sets the scale: the template's stiffnesses, with a time
    // step that divides the frame interval so that the scene checks.
    let mut probe = f.clone();
    fit_time_step(&mut probe, template_dt, 1.0);
    let unscaled = probe.check(&file)?;
    let scale = stiffness_scale(&unscaled, m.shear_over_friction, &mut notes)?;
    scale_stiffness(&mut f.model, &unscaled.model, scale);
    fit_time_step(&mut f, template_dt, scale);
    Ok(MatchedScene {
        kind,
        scene: f.check(&file)?,
        notes,
    })
}

/// The template's model in the series' units: its field of view as the box, the radius from
/// its area per cell (the disks' `N = φ Lx Ly/(π σ̄²)`, so `a_c = π σ̄²/φ` per disk; the SPV
/// sheet's `N = Lx Ly/a_c` cells with the template's `K r̄² = Γ` at the new radius).
fn fit_model(f: &mut ModelFile, template: &Model, m: &Matching) {
    let [lx, ly] = m.field_of_view;
    let radius = (m.cell_area / std::f64::consts::PI).sqrt();
    match template {
        Model::SoftDisks(d) => {
            f.box_side = Some(lx);
            f.box_height = Some(ly);
            f.radius = Some(radius * d.packing_fraction.sqrt());
        }
        Model::Spv(c) => {
            f.cells = Some((lx * ly / m.cell_area).round().max(4.0) as usize);
            f.radius = Some(radius);
            f.box_aspect = Some(ly / lx);
            f.area_stiffness = Some(c.perimeter_stiffness / (radius * radius));
        }
    }
}

/// The factor on the stiffnesses that gives the packing `μ/ζ` = `target`: `μ ∝ k` (soft disks'
/// whole pair law, SPV's `K` and `Γ` together), so one measurement at the template's sets it.
fn stiffness_scale(
    s: &Scene,
    target: Option<f64>,
    notes: &mut Vec<String>,
) -> Result<f64, SceneError> {
    let Some(target) = target else {
        notes.push("stiffness of the template (μ/ζ was not fitted)".into());
        return Ok(1.0);
    };
    let mu = crate::predict::packing_moduli(s)?.shear / s.dynamics.friction;
    if mu.is_nan() || mu <= 0.0 {
        return Err(SceneError::Value {
            file: s.name.clone(),
            key: "model".into(),
            value: format!("μ/ζ = {mu}"),
            allowed: "a packing with a positive shear modulus".into(),
        });
    }
    notes.push(format!(
        "stiffness × {:.4}: the template packing's μ/ζ = {mu:.4} made {target:.4}",
        target / mu
    ));
    Ok(target / mu)
}

/// Multiplies the stiffnesses of `model` (the scene's, checked) by `scale` in `f`.
fn scale_stiffness(f: &mut ModelFile, model: &Model, scale: f64) {
    match model {
        Model::SoftDisks(d) => f.stiffness = Some(d.stiffness * scale),
        Model::Spv(c) => {
            f.area_stiffness = Some(c.area_stiffness * scale);
            f.perimeter_stiffness = Some(c.perimeter_stiffness * scale);
        }
    }
}

/// The time step for stiffnesses `scale` times the template's: `dt/scale` (the template's
/// `k dt`, 0.055), at most `τ/200`, rounded down to a whole number of steps per frame, and the
/// population's step counts kept in time.
fn fit_time_step(f: &mut SceneFile, template_dt: f64, scale: f64) {
    let frame = f.dynamics.snapshot_interval;
    let wanted = (template_dt / scale).min(f.dynamics.persistence_time / 200.0);
    let steps = (frame / wanted).ceil().max(1.0);
    f.dynamics.dt = frame / steps;
    if let Some(p) = &mut f.population {
        let ratio = template_dt / f.dynamics.dt;
        p.every = ((p.every as f64) * ratio).round().max(1.0) as u64;
        p.phase_in_steps = ((p.phase_in_steps as f64) * ratio).round() as u64;
    }
}

/// The matching's numbers, each finite and positive.
fn check(m: &Matching) -> Result<(), SceneError> {
    let c = crate::checker::Checker { file: "matching" };
    let [lx, ly] = m.field_of_view;
    c.positive("field_of_view.x", lx)?;
    c.positive("field_of_view.y", ly)?;
    c.positive("cell_area", m.cell_area)?;
    c.positive("frame_interval", m.frame_interval)?;
    c.positive("duration", m.duration)?;
    for (key, v) in [
        ("speed", m.speed),
        ("persistence_time", m.persistence_time),
        ("shear_over_friction", m.shear_over_friction),
    ] {
        if let Some(v) = v {
            c.positive(key, v)?;
        }
    }
    Ok(())
}
