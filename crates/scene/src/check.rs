//! From the scene file to the typed [`Scene`]: the TOML is parsed into a raw form (the flat
//! `[model]` table as written), then each section is checked by its own function, which names
//! the key, the value and the allowed range of anything wrong and applies the section's
//! defaults. Limits that belong to a crate (the smallest box soft disks accept) are asked of it.

use serde::Deserialize;
use swirl_models::SoftDisks;

use super::SceneError;
use super::schema::{
    Dynamics, LagSettings, Model, Observables, OpenSheet, PopulationSettings, Predictions, Scene,
    SoftDiskModel, SpvBoundary, SpvModel, UnitNames,
};

/// The scene file as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScene {
    name: String,
    #[serde(default)]
    description: String,
    seed: u64,
    model: RawModel,
    dynamics: Dynamics,
    #[serde(default)]
    observables: Observables,
    #[serde(default)]
    predictions: Predictions,
    population: Option<PopulationSettings>,
    units: Option<UnitNames>,
}

/// `[model]` as written: one flat table for both models, so that a key of the other model is
/// named as such.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawModel {
    kind: Kind,
    box_side: Option<f64>,
    box_height: Option<f64>,
    box_aspect: Option<f64>,
    radius: Option<f64>,
    attraction: Option<f64>,
    packing_fraction: Option<f64>,
    polydispersity: Option<f64>,
    stiffness: Option<f64>,
    cells: Option<usize>,
    shape_index: Option<f64>,
    area_spread: Option<f64>,
    area_stiffness: Option<f64>,
    perimeter_stiffness: Option<f64>,
    boundary: Option<Boundary>,
    line_tension: Option<f64>,
    bending: Option<f64>,
    boundary_particles: Option<usize>,
    relax_tolerance: Option<f64>,
}

#[derive(Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "snake_case")]
enum Kind {
    SoftDisks,
    Spv,
}

#[derive(Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "snake_case")]
enum Boundary {
    Periodic,
    Open,
}

/// Range checks, each naming its key.
pub(crate) struct Checker<'a> {
    pub(crate) file: &'a str,
}

impl Checker<'_> {
    pub(crate) fn fail(
        &self,
        key: &str,
        value: impl std::fmt::Display,
        allowed: &str,
    ) -> SceneError {
        SceneError::Value {
            file: self.file.to_string(),
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }

    pub(crate) fn positive(&self, key: &str, x: f64) -> Result<(), SceneError> {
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

    /// A scene's `name`, which names its output folder `runs/NAME`: one path component that
    /// is not hidden (at most 200 bytes; no `/`, `\\`, control character or leading `.`).
    pub(crate) fn file_name(&self, key: &str, name: &str) -> Result<(), SceneError> {
        let bad = name.is_empty()
            || name.len() > 200
            || name.starts_with('.')
            || name
                .chars()
                .any(|ch| ch == '/' || ch == '\\' || ch.is_control());
        if bad {
            return Err(self.fail(
                key,
                format!("{name:?}"),
                "must be a file name, which names the output folder runs/NAME: not empty, at \
                 most 200 bytes, no '/', '\\', control character or leading '.'",
            ));
        }
        Ok(())
    }

    fn forbid<T>(&self, key: &str, x: &Option<T>, why: &str) -> Result<(), SceneError> {
        match x {
            Some(_) => Err(self.fail(key, "(set)", why)),
            None => Ok(()),
        }
    }
}

/// A TOML error's message with every line cut to 200 characters: the parser quotes the line it
/// stopped in, which may be megabytes long.
pub fn syntax_message(e: &toml::de::Error) -> String {
    const WIDTH: usize = 200;
    e.to_string()
        .lines()
        .map(|l| match l.char_indices().nth(WIDTH) {
            Some((at, _)) => format!("{}… ({} more bytes)", &l[..at], l.len() - at),
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Parses and checks a scene; `file` names it in errors.
pub(crate) fn scene(text: &str, file: &str) -> Result<Scene, SceneError> {
    let raw: RawScene = toml::from_str(text).map_err(|e| SceneError::Syntax {
        file: file.to_string(),
        message: syntax_message(&e),
    })?;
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
    super::memory_check::memory(&c, &model, &raw.observables, &raw.dynamics)?;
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
    if timed && p.tracer_fraction == 0.0 {
        return Err(c.fail(
            "population.tracer_fraction",
            0.0,
            "must be > 0: the time correlations of cells that divide are the tracers'",
        ));
    }
    Ok(())
}

/// `model.radius`, the mean cell radius of either model (length).
fn mean_radius(c: &Checker, r: f64) -> Result<(), SceneError> {
    c.range(
        "model.radius",
        r,
        1e-6,
        1e6,
        "must be in [1e-6, 1e6] (length)",
    )
}

fn model(c: &Checker, m: &RawModel) -> Result<Model, SceneError> {
    let model = match m.kind {
        Kind::SoftDisks => Model::SoftDisks(soft_disks(c, m)?),
        Kind::Spv => Model::Spv(spv(c, m)?),
    };
    if let Some(t) = m.relax_tolerance {
        c.range(
            "model.relax_tolerance",
            t,
            1e-14,
            1.0,
            "must be in [1e-14, 1]",
        )?;
    }
    Ok(model)
}

fn soft_disks(c: &Checker, m: &RawModel) -> Result<SoftDiskModel, SceneError> {
    let why = "applies to `kind = \"spv\"` only";
    c.forbid("model.cells", &m.cells, why)?;
    c.forbid("model.box_aspect", &m.box_aspect, why)?;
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
    let d = SoftDiskModel::new(l);
    let out = SoftDiskModel {
        box_height: m.box_height,
        radius: m.radius,
        attraction: m.attraction,
        packing_fraction: m.packing_fraction.unwrap_or(d.packing_fraction),
        polydispersity: m.polydispersity.unwrap_or(d.polydispersity),
        stiffness: m.stiffness.unwrap_or(d.stiffness),
        relax_tolerance: m.relax_tolerance,
        ..d
    };
    let r = out.mean_radius();
    mean_radius(c, r)?;
    c.range("model.box_side", l, r, 1e5 * r, "must be in [1, 1e5] radii")?;
    let ly = out.sides()[1];
    c.range(
        "model.box_height",
        ly,
        r,
        1e5 * r,
        "must be in [1, 1e5] radii",
    )?;
    if let Some(e) = out.attraction {
        let key = "model.attraction";
        c.range(
            key,
            e,
            1.0 + 1e-9,
            2.0,
            "ε must be in (1, 2]: the reach is (2ε − 1)(σ_i + σ_j)",
        )?;
    }
    let phi = out.packing_fraction;
    let key = "model.packing_fraction";
    c.range(key, phi, 1e-3, 3.0, "must be in [0.001, 3]")?;
    let n = (phi * l * ly / (std::f64::consts::PI * r * r)).round();
    if n < 1.0 {
        return Err(c.fail(
            "model.box_side",
            l,
            "too small to hold one disk at this packing fraction",
        ));
    }
    soft_disk_box(c, &out)?;
    let k = out.stiffness;
    c.range("model.stiffness", k, 1e-6, 1e6, "must be in [1e-6, 1e6]")?;
    Ok(out)
}

/// The box must hold a disk and exceed twice the largest reach plus skin, so that no disk meets
/// two images of another.
fn soft_disk_box(c: &Checker, out: &SoftDiskModel) -> Result<(), SceneError> {
    let (r, [l, ly], phi) = (out.mean_radius(), out.sides(), out.packing_fraction);
    let p = out.polydispersity;
    c.range("model.polydispersity", p, 0.0, 1.9, "must be in [0, 1.9]")?;
    // Radii are uniform in σ̄[1 − p/2, 1 + p/2]: the largest σ̄(1 + p/2); the attraction
    // reaches (2ε − 1) times further.
    let reach = out.law().range_factor();
    let smallest = SoftDisks::smallest_box_side(reach * r * (1.0 + p / 2.0), r);
    if l.min(ly) <= smallest {
        let range = smallest / 2.0;
        let key = if l <= smallest {
            "model.box_side"
        } else {
            "model.box_height"
        };
        return Err(c.fail(
            key,
            l.min(ly),
            &format!(
                "must exceed {smallest:.2} (twice the largest contact distance plus skin) so \
                 that no disk meets two images of another; at this packing fraction that means \
                 N ≥ {}",
                (phi * 4.0 * range * range / (std::f64::consts::PI * r * r)).ceil()
            ),
        ));
    }
    Ok(())
}

fn spv(c: &Checker, m: &RawModel) -> Result<SpvModel, SceneError> {
    let why = "applies to `kind = \"soft_disks\"` only";
    c.forbid("model.box_side", &m.box_side, why)?;
    c.forbid("model.box_height", &m.box_height, why)?;
    c.forbid("model.attraction", &m.attraction, why)?;
    c.forbid("model.packing_fraction", &m.packing_fraction, why)?;
    c.forbid("model.polydispersity", &m.polydispersity, why)?;
    c.forbid("model.stiffness", &m.stiffness, why)?;
    let Some(n) = m.cells else {
        return Err(c.fail("model.cells", "(missing)", "SPV needs the number of cells"));
    };
    if !(4..=2_000_000).contains(&n) {
        return Err(c.fail("model.cells", n, "must be in [4, 2000000]"));
    }
    let d = SpvModel::new(n);
    let out = SpvModel {
        radius: m.radius,
        box_aspect: m.box_aspect,
        shape_index: m.shape_index.unwrap_or(d.shape_index),
        area_spread: m.area_spread.unwrap_or(d.area_spread),
        area_stiffness: m.area_stiffness.unwrap_or(d.area_stiffness),
        perimeter_stiffness: m.perimeter_stiffness.unwrap_or(d.perimeter_stiffness),
        relax_tolerance: m.relax_tolerance,
        ..d
    };
    let p0 = out.shape_index;
    c.range("model.shape_index", p0, 0.0, 10.0, "must be in [0, 10]")?;
    let s = out.area_spread;
    c.range("model.area_spread", s, 0.0, 1.9, "must be in [0, 1.9]")?;
    c.non_negative("model.area_stiffness", out.area_stiffness)?;
    c.non_negative("model.perimeter_stiffness", out.perimeter_stiffness)?;
    if let Some(r) = out.radius {
        mean_radius(c, r)?;
    }
    if let Some(a) = out.box_aspect {
        c.range(
            "model.box_aspect",
            a,
            0.1,
            10.0,
            "must be in [0.1, 10] (Ly/Lx)",
        )?;
    }
    let boundary = spv_boundary(c, m)?;
    if boundary != SpvBoundary::Periodic && out.box_aspect.is_some() {
        return Err(c.fail(
            "model.box_aspect",
            "(set)",
            "applies to a periodic box only: an open sheet is a disk",
        ));
    }
    Ok(SpvModel { boundary, ..out })
}

fn spv_boundary(c: &Checker, m: &RawModel) -> Result<SpvBoundary, SceneError> {
    if m.boundary != Some(Boundary::Open) {
        let why = "applies to `boundary = \"open\"` only";
        c.forbid("model.line_tension", &m.line_tension, why)?;
        c.forbid("model.bending", &m.bending, why)?;
        c.forbid("model.boundary_particles", &m.boundary_particles, why)?;
        return Ok(SpvBoundary::Periodic);
    }
    let d = OpenSheet::default();
    let sheet = OpenSheet {
        line_tension: m.line_tension.unwrap_or(d.line_tension),
        bending: m.bending.unwrap_or(d.bending),
        boundary_particles: m.boundary_particles,
    };
    c.non_negative("model.line_tension", sheet.line_tension)?;
    c.non_negative("model.bending", sheet.bending)?;
    if let Some(k) = sheet.boundary_particles
        && k < 3
    {
        return Err(c.fail("model.boundary_particles", k, "must be at least 3"));
    }
    Ok(SpvBoundary::Open(sheet))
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
    c.range(key, tau, 1e-9, 1e9, "must be in [1e-9, 1e9]")?;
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

pub(crate) fn observables(c: &Checker, o: &Observables, d: &Dynamics) -> Result<(), SceneError> {
    let snapshots = (d.duration / d.snapshot_interval).floor();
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
        let key = "observables.velocity_structure.q_max";
        c.range(key, s.q_max, 1e-6, 100.0, "must be in (0, 100]")?;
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
    time_correlations(c, o, d)?;
    if let Some(h) = &o.speed_distribution {
        if !(1..=100_000).contains(&h.bins) {
            return Err(c.fail(
                "observables.speed_distribution.bins",
                h.bins,
                "must be in [1, 100000]",
            ));
        }
        let key = "observables.speed_distribution.s_max";
        c.range(key, h.s_max, 1e-3, 1e3, "must be in [0.001, 1000]")?;
    }
    if let Some(t) = &o.trajectory
        && t.every == 0
    {
        return Err(c.fail("observables.trajectory.every", 0, "must be at least 1"));
    }
    Ok(())
}

fn time_correlations(c: &Checker, o: &Observables, d: &Dynamics) -> Result<(), SceneError> {
    for (key, s) in [
        ("velocity_autocorrelation", &o.velocity_autocorrelation),
        (
            "self_intermediate_scattering",
            &o.self_intermediate_scattering,
        ),
        ("mean_square_displacement", &o.mean_square_displacement),
    ] {
        let Some(s) = s else { continue };
        if let Some(l) = s.max_lag {
            c.range(
                &format!("observables.{key}.max_lag"),
                l,
                d.snapshot_interval,
                d.duration - d.snapshot_interval,
                "must be between one snapshot interval and the duration less one interval",
            )?;
        }
        lag_blocks(c, key, s, d)?;
        only_for(c, key, "remove_drift", s.remove_drift.is_some(), FS_MSD)?;
        only_for(c, key, "q", s.q.is_some(), FS)?;
        only_for(c, key, "shell_width", s.shell_width.is_some(), FS)?;
        only_for(c, key, "max_vectors", s.max_vectors.is_some(), FS)?;
        if let Some(q) = s.q {
            let key = format!("observables.{key}.q");
            c.range(&key, q, 1e-6, 1e3, "must be in (0, 1000]")?;
        }
        if let Some(w) = s.shell_width {
            let key = format!("observables.{key}.shell_width");
            c.range(&key, w, 1e-9, 1e3, "must be in (0, 1000]")?;
        }
        if s.max_vectors == Some(0) {
            let key = format!("observables.{key}.max_vectors");
            return Err(c.fail(&key, 0, "must be at least 1"));
        }
    }
    Ok(())
}

const FS: &[&str] = &["self_intermediate_scattering"];
const FS_MSD: &[&str] = &["self_intermediate_scattering", "mean_square_displacement"];

/// A key that applies to some time correlations only.
fn only_for(
    c: &Checker,
    key: &str,
    name: &str,
    given: bool,
    allowed: &[&str],
) -> Result<(), SceneError> {
    if given && !allowed.contains(&key) {
        return Err(c.fail(
            &format!("observables.{key}.{name}"),
            "(set)",
            &format!("applies to {} only", allowed.join(" and ")),
        ));
    }
    Ok(())
}

/// At least two blocks, and the largest lag leaves two blocks of time origins:
/// `snapshots > lag + ⌈snapshots/blocks⌉`.
fn lag_blocks(c: &Checker, key: &str, s: &LagSettings, d: &Dynamics) -> Result<(), SceneError> {
    let blocks = s.blocks.unwrap_or(LagSettings::BLOCKS);
    let name = format!("observables.{key}.blocks");
    if blocks < 2 {
        return Err(c.fail(&name, blocks, "must be at least 2"));
    }
    let frames = (d.duration / d.snapshot_interval).floor() as usize;
    let lag = s.lag_snapshots(d);
    if frames <= lag + frames.div_ceil(blocks) {
        return Err(c.fail(
            &name,
            blocks,
            &format!(
                "leaves fewer than two blocks of time origins at the largest lag ({lag} of {frames} snapshots): raise blocks, lower max_lag or run longer"
            ),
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
        1e-3,
        100.0,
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
        c.range(key, f, 1e-9, 1.0, "must be in (0, 1]")?;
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
