//! The scene's observables of a trajectory that swirl did not simulate (`swirl analyse`): GSD,
//! extended XYZ or SAMoS frames are streamed into the scene's snapshot file and measured by the
//! same accumulators, so a trajectory written by a scene and analysed again gives the scene's
//! curves.

use std::path::Path;

use serde::Serialize;
use swirl_geometry::{Domain, PeriodicBox, QLattice, Vec2};

use crate::check_observables::observables;
use crate::checker::Checker;
use crate::error::SceneError;
use crate::frames::FrameStore;
use crate::observe::{Observables as Accumulators, Sample};
use crate::results::AlphaRelaxation;
use crate::results::Curve;
use crate::schema::Scene;
use crate::schema::{Dynamics, IntegratorKind, Model, Observables, SoftDiskModel};
use swirl_io::Frame;

/// What to measure of a trajectory and how to read its frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// Name in the outputs (e.g. the file's stem).
    pub name: String,
    /// The file (or files) the frames came from, for errors.
    pub file: String,
    /// The observables, as in a scene's `[observables]` (a `trajectory` entry is refused).
    pub observables: Observables,
    /// Every `every`-th frame is used, from the first (1: all).
    pub every: usize,
    /// The periodic box `(Lx, Ly)` (length), when the frames do not state one; `None` and no
    /// box in the frames means the open plane.
    pub domain: Option<[f64; 2]>,
    /// Time between consecutive frames of the file (time), when the frames state no `Time`;
    /// `None` then counts time in frames.
    pub frame_interval: Option<f64>,
}

/// What [`analyse_trajectory`] measured (`results.json`).
#[derive(Debug, Clone, Serialize)]
pub struct AnalysisResults {
    /// The name.
    pub name: String,
    /// Particles measured per frame (an open sheet's ring, type `R` at the end, left out).
    pub particles: usize,
    /// Frames used (after `every`).
    pub frames: usize,
    /// Time between the frames used (time units of the file, or frames).
    pub frame_interval: f64,
    /// The time unit: `"file"` (the frames' `Time`, or the interval given) or `"frame"`.
    pub time_unit: &'static str,
    /// The box, if periodic.
    pub domain: Option<[f64; 2]>,
    /// `⟨|v|²⟩` (length²/time²) and its standard error over 20 blocks of frames, when the
    /// frames carry velocities.
    pub mean_square_velocity: Option<[f64; 2]>,
    /// `τ_α`, when `F_s` was asked for.
    pub tau_alpha: Option<AlphaRelaxation>,
    /// The curves, as a scene's (also the CSVs).
    pub curves: Vec<Curve>,
}

/// Measures `analysis.observables` on `frames` (in order) into `out`: the curves' CSVs and
/// `results.json`, with the snapshot file in `out/.work`. Every frame must hold the same
/// particles; velocities are needed by every observable but `F_s` and the MSD; frames must be
/// evenly spaced in time. Errors name the frame and what to change.
pub fn analyse_trajectory(
    frames: &[Frame],
    analysis: &Analysis,
    out: &Path,
) -> Result<AnalysisResults, SceneError> {
    let c = Checker {
        file: &analysis.file,
    };
    if analysis.every == 0 {
        return Err(c.fail("every", 0, "must be at least 1"));
    }
    if analysis.observables.trajectory.is_some() {
        return Err(c.fail(
            "observables.trajectory",
            "(set)",
            "a trajectory is not written again: use the file itself",
        ));
    }
    let used: Vec<&Frame> = frames.iter().step_by(analysis.every).collect();
    let layout = Layout::of(&used, analysis)?;
    let (dt, time_unit) = interval(&used, analysis)?;
    let scene = stand_in(analysis, &layout, used.len(), dt);
    observables(&c, &scene.observables, &scene.dynamics)?;
    let lattice = lattice(&c, &scene, &layout)?;
    let work = out.join(".work");
    std::fs::create_dir_all(&work).map_err(|e| crate::output::io_err(&work, e))?;
    let mut store = FrameStore::create(&work.join("frames.bin"), layout.cells, false)?;
    let zeros = vec![Vec2::zeros(); layout.cells];
    for (k, f) in used.iter().enumerate() {
        let p: Vec<Vec2> = match &layout.domain {
            Some(b) => f.positions[..layout.cells]
                .iter()
                .map(|&r| b.wrap(r))
                .collect(),
            None => f.positions[..layout.cells].to_vec(),
        };
        let v = f
            .velocities
            .as_ref()
            .map_or(&zeros[..], |v| &v[..layout.cells]);
        store.push(k as u64, &p, v, &[])?;
    }
    let sample = Sample::of(layout.cells, layout.domain);
    let mut acc = Accumulators::new(&scene, sample, lattice.as_ref())?;
    acc.feed(&mut store)?;
    let measured = acc.results(out)?;
    crate::output::write_curves(&measured.curves, out)?;
    let res = AnalysisResults {
        name: analysis.name.clone(),
        particles: layout.cells,
        frames: used.len(),
        frame_interval: dt,
        time_unit,
        domain: layout.domain.map(|b| [b.lx(), b.ly()]),
        mean_square_velocity: layout.velocities.then_some([
            measured.mean_square_velocity.0,
            measured.mean_square_velocity.1,
        ]),
        tau_alpha: measured.tau_alpha,
        curves: measured.curves,
    };
    let json = serde_json::to_string_pretty(&res)?;
    crate::output::write_atomic(&out.join("results.json"), json.as_bytes())?;
    Ok(res)
}

/// The q lattice of G(q) in the frames' box, its tables checked against the memory limit.
fn lattice(c: &Checker, scene: &Scene, layout: &Layout) -> Result<Option<QLattice>, SceneError> {
    Ok(
        match (&scene.observables.velocity_structure, layout.domain) {
            (Some(s), Some(b)) => {
                let (bytes, what) = crate::memory_check::lattice_bytes(
                    layout.cells as f64,
                    b.lx() * b.ly(),
                    s.q_max,
                );
                crate::memory::check(bytes).map_err(|e| {
                    let key = "observables.velocity_structure.q_max (--q-max, in the box of --box)";
                    c.fail(key, what, &format!("G(q) {e}"))
                })?;
                Some(QLattice::new(&b, s.q_max)?)
            }
            (Some(_), None) => {
                return Err(c.fail(
                    "observables.velocity_structure",
                    "(set)",
                    "needs a periodic box: the frames state none, so give one (--box LX,LY)",
                ));
            }
            _ => None,
        },
    )
}

/// The particles every frame shares.
struct Layout {
    cells: usize,
    domain: Option<PeriodicBox>,
    velocities: bool,
    /// Mean radius (length) from the frames' radii, if they carry them.
    mean_radius: Option<f64>,
}

impl Layout {
    fn of(frames: &[&Frame], a: &Analysis) -> Result<Self, SceneError> {
        let fail = |k: usize, what: &str| SceneError::Trajectory {
            file: a.file.clone(),
            frame: k * a.every,
            what: what.to_string(),
        };
        let first = frames
            .first()
            .ok_or_else(|| fail(0, "the trajectory holds no frame"))?;
        let n = first.positions.len();
        // An open sheet's ring (type R, written last) is not measured, as in a scene.
        let cells = match first.species.is_empty() {
            true => n,
            false => first.species.iter().take_while(|s| *s != "R").count(),
        };
        if cells == 0 {
            return Err(fail(0, "every particle is of the ring type R"));
        }
        let velocities = first.velocities.is_some();
        for (k, f) in frames.iter().enumerate() {
            if f.positions.len() != n {
                let what = format!(
                    "holds {} particles where the first holds {n}: every frame must hold the \
                     same particles in the same order",
                    f.positions.len()
                );
                return Err(fail(k, &what));
            }
            if a.domain.is_none() && f.domain != first.domain {
                return Err(fail(
                    k,
                    "has another box than the first: a changing box is not supported",
                ));
            }
            if f.velocities.is_some() != velocities {
                return Err(fail(
                    k,
                    "has velocities where the first has none, or the other way",
                ));
            }
        }
        let domain = a.domain.or(first.domain);
        let layout = Self {
            cells,
            domain: domain
                .map(|[lx, ly]| PeriodicBox::new(lx, ly))
                .transpose()?,
            velocities,
            mean_radius: first
                .radii
                .as_ref()
                .map(|r| r[..cells].iter().sum::<f64>() / cells as f64),
        };
        layout.needs_velocities(a)?;
        Ok(layout)
    }

    /// Refuses observables of velocities when the frames have none.
    fn needs_velocities(&self, a: &Analysis) -> Result<(), SceneError> {
        let o = &a.observables;
        let asks = [
            ("velocity_structure", o.velocity_structure.is_some()),
            ("velocity_correlation", o.velocity_correlation.is_some()),
            (
                "velocity_autocorrelation",
                o.velocity_autocorrelation.is_some(),
            ),
            ("speed_distribution", o.speed_distribution.is_some()),
        ];
        match asks.iter().find(|(_, asked)| *asked) {
            Some((name, _)) if !self.velocities => Err(Checker { file: &a.file }.fail(
                &format!("observables.{name}"),
                "(set)",
                "needs velocities, and the frames carry none: ask only for fs and msd",
            )),
            _ => Ok(()),
        }
    }
}

/// The time between the frames used, and its unit: from the frames' `Time` (evenly spaced to
/// 1e-9 relative), else the interval given, else one frame.
fn interval(frames: &[&Frame], a: &Analysis) -> Result<(f64, &'static str), SceneError> {
    let c = Checker { file: &a.file };
    let times: Option<Vec<f64>> = frames.iter().map(|f| f.time).collect();
    if times.is_none()
        && a.frame_interval.is_none()
        && let Some(first) = frames.iter().position(|f| f.time.is_some())
    {
        let k = frames.iter().position(|f| f.time.is_none()).unwrap_or(0);
        return Err(SceneError::Trajectory {
            file: a.file.clone(),
            frame: k * a.every,
            what: format!(
                "states no time where frame {} does: every frame must state its Time, or give \
                 --frame-interval to count frames instead",
                first * a.every
            ),
        });
    }
    let every = a.every as f64;
    let (dt, unit) = match (times, a.frame_interval) {
        (_, Some(dt)) => {
            c.positive("frame_interval", dt)?;
            return Ok((dt * every, "file"));
        }
        (Some(t), None) if t.len() >= 2 => {
            let dt = t[1] - t[0];
            for (k, w) in t.windows(2).enumerate() {
                if !((w[1] - w[0]) - dt).abs().le(&(1e-9 * dt.abs())) || dt <= 0.0 {
                    let what = format!(
                        "is at time {} after {}: the frames used must be evenly spaced in time \
                         (give --frame-interval to count frames instead)",
                        w[1], w[0]
                    );
                    return Err(SceneError::Trajectory {
                        file: a.file.clone(),
                        frame: (k + 1) * a.every,
                        what,
                    });
                }
            }
            (dt, "file")
        }
        _ => (every, "frame"),
    };
    Ok((dt, unit))
}

/// A scene that carries the observables and the frames' timing: the run loop's keys the
/// accumulators read (`dt` = `snapshot_interval` = the frame interval, no transient, the
/// duration `frames × dt`); its model is never built.
fn stand_in(a: &Analysis, layout: &Layout, frames: usize, dt: f64) -> Scene {
    let mut observables = a.observables.clone();
    // F_s at 2π/σ̄ (physics §6) with σ̄ the frames' mean radius when they state radii.
    if let (Some(s), Some(r)) = (
        &mut observables.self_intermediate_scattering,
        layout.mean_radius,
    ) && s.q.is_none()
    {
        s.q = Some(std::f64::consts::TAU / r);
    }
    let mut duration = frames as f64 * dt;
    if (duration / dt).floor() < frames as f64 {
        duration = duration.next_up();
    }
    Scene {
        name: a.name.clone(),
        description: "analysis of a trajectory".into(),
        seed: 0,
        model: Model::SoftDisks(SoftDiskModel::new(1.0)),
        dynamics: Dynamics {
            friction: 1.0,
            speed: Some(0.0),
            effective_temperature: None,
            persistence_time: 1.0,
            dt,
            transient: 0.0,
            duration,
            integrator: IntegratorKind::default(),
            snapshot_interval: dt,
            checkpoint_interval: None,
            velocity_alignment_time: None,
            neighbour_alignment: None,
        },
        observables,
        predictions: Default::default(),
        population: None,
        units: None,
    }
}
