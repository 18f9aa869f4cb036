//! Observers: those the run loop calls while stepping (snapshots and checkpoints, progress, the
//! test-only pause), and the scene's observables, fed from the snapshot stream afterwards.

use std::path::Path;

use swirl_analysis::{
    Displacements, Relaxation, Snapshot, SpeedDistribution, TimeCorrelation, TrajectoryObservable,
    VelocityAutocorrelation, VelocityCorrelation, VelocityStructure, isotropic_wave_vectors,
    relaxation_time,
};
use swirl_dynamics::{Error, Frame, Observer, State, write_checkpoint};
use swirl_geometry::{OpenPlane, PeriodicBox, QLattice, Vec2};

use super::build::Packing;
use super::output::{append_xyz, write_atomic};
use super::results::{AlphaRelaxation, Observable};
use super::{Curve, FrameStore, Scene, SceneError};

/// The step schedule of a run (all in steps): snapshots every `every` after the transient,
/// checkpoints every `checkpoint_every` (a multiple of `every`) before the end.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Schedule {
    pub(crate) every: u64,
    pub(crate) transient: u64,
    pub(crate) total: u64,
    pub(crate) checkpoint_every: u64,
}

impl Schedule {
    /// From `[dynamics]`: the transient rounded and the duration floored to whole snapshot
    /// intervals; checkpoints every `checkpoint_interval` (default a tenth of the duration).
    pub(crate) fn new(scene: &Scene) -> Self {
        let d = &scene.dynamics;
        let every = (d.snapshot_interval / d.dt).round() as u64;
        let transient = (d.transient / d.dt / every as f64).round() as u64 * every;
        let production = (d.duration / d.dt / every as f64).floor() as u64 * every;
        let want = d.checkpoint_interval.unwrap_or(d.duration / 10.0);
        let checkpoint_every = ((want / d.dt / every as f64).round() as u64).max(1) * every;
        Self {
            every,
            transient,
            total: transient + production,
            checkpoint_every,
        }
    }

    /// Snapshots taken by the end of `step`.
    pub(crate) fn snapshots_at(&self, step: u64) -> u64 {
        step.saturating_sub(self.transient) / self.every
    }
}

/// An observer's own error, carried through the run loop.
fn carried(e: SceneError) -> Error {
    Error::Observer(Box::new(e))
}

/// Streams snapshots (after the transient, when `snapshots` is on) and writes checkpoints,
/// syncing the stream first so a checkpoint never counts a snapshot that is not on disk.
pub(crate) struct Recorder<'a> {
    pub(crate) frames: &'a mut FrameStore,
    pub(crate) checkpoint: &'a Path,
    pub(crate) schedule: Schedule,
    pub(crate) snapshots: bool,
    pub(crate) seed: u64,
    pub(crate) dt: f64,
}

impl Observer for Recorder<'_> {
    fn every(&self) -> u64 {
        if self.snapshots {
            self.schedule.every
        } else {
            self.schedule.checkpoint_every
        }
    }

    fn wants_velocities(&self) -> bool {
        self.snapshots
    }

    fn observe(&mut self, frame: &Frame<'_>) -> Result<(), Error> {
        let (s, plan) = (frame.step, self.schedule);
        if self.snapshots && s > plan.transient {
            let v = frame.velocities;
            self.frames.push(s, frame.positions, v).map_err(carried)?;
        }
        if s.is_multiple_of(plan.checkpoint_every) && s < plan.total {
            self.frames.sync().map_err(carried)?;
            let state = State {
                positions: frame.positions.to_vec(),
                orientations: frame.orientations.to_vec(),
                step: s,
            };
            write_checkpoint(self.checkpoint, &state, self.seed, self.dt)?;
            super::pause::at_checkpoint(s);
        }
        Ok(())
    }
}

/// Reports `(done, total)` steps every `every` steps.
pub(crate) struct Progress<'a> {
    pub(crate) every: u64,
    pub(crate) total: u64,
    pub(crate) report: &'a mut dyn FnMut(u64, u64),
}

impl Observer for Progress<'_> {
    fn every(&self) -> u64 {
        self.every
    }
    fn wants_velocities(&self) -> bool {
        false
    }
    fn observe(&mut self, frame: &Frame<'_>) -> Result<(), Error> {
        (self.report)(frame.step, self.total);
        Ok(())
    }
}

enum Pairs {
    Periodic(VelocityCorrelation<PeriodicBox>),
    Open(VelocityCorrelation<OpenPlane>),
}

/// The scene's observables, fed snapshot by snapshot from the stream.
pub(crate) struct Observables<'a> {
    scene: &'a Scene,
    cells: usize,
    domain: Option<PeriodicBox>,
    g: Option<VelocityStructure>,
    cvv: Option<Pairs>,
    auto: Option<VelocityAutocorrelation>,
    disp: Option<Displacements>,
    speeds: Option<SpeedDistribution>,
    xyz: Option<(usize, String)>,
    msv_series: Vec<f64>,
    count: u64,
}

/// What the observables measured.
pub(crate) struct Measured {
    pub(crate) curves: Vec<Curve>,
    /// `⟨|v|²⟩` and its standard error.
    pub(crate) mean_square_velocity: (f64, f64),
    pub(crate) tau_alpha: Option<AlphaRelaxation>,
}

fn time_correlation_curve(o: Observable, y_label: &str, c: &TimeCorrelation) -> Curve {
    Curve {
        name: o.name().to_string(),
        x_label: "t".to_string(),
        y_label: y_label.to_string(),
        x: c.lag.clone(),
        y: c.value.clone(),
        se: c.standard_error.clone(),
        predictions: Vec::new(),
    }
}

impl<'a> Observables<'a> {
    /// The accumulators the scene asks for, and no others.
    pub(crate) fn new(
        scene: &'a Scene,
        packing: &Packing,
        lattice: Option<&QLattice>,
    ) -> Result<Self, SceneError> {
        let o = &scene.observables;
        let g = match (&o.velocity_structure, packing.domain, lattice) {
            (Some(s), Some(b), Some(_)) => Some(VelocityStructure::new(b, s.q_max)?),
            _ => None,
        };
        let cvv = match (&o.velocity_correlation, packing.domain) {
            (Some(s), Some(b)) => Some(Pairs::Periodic(VelocityCorrelation::new(
                b,
                s.r_max,
                s.bin_width,
            )?)),
            (Some(s), None) => Some(Pairs::Open(VelocityCorrelation::new(
                OpenPlane,
                s.r_max,
                s.bin_width,
            )?)),
            _ => None,
        };
        let disp = (o.self_intermediate_scattering.is_some()
            || o.mean_square_displacement.is_some())
        .then(|| Displacements::new(packing.domain));
        let speeds = match &o.speed_distribution {
            Some(h) => Some(SpeedDistribution::new(h.bins, h.s_max)?),
            None => None,
        };
        Ok(Self {
            scene,
            cells: packing.cells,
            domain: packing.domain,
            g,
            cvv,
            auto: o
                .velocity_autocorrelation
                .as_ref()
                .map(|_| VelocityAutocorrelation::new()),
            disp,
            speeds,
            xyz: o.trajectory.as_ref().map(|t| (t.every, String::new())),
            msv_series: Vec::new(),
            count: 0,
        })
    }

    /// Feeds every snapshot of `frames`, in order.
    pub(crate) fn feed(&mut self, frames: &mut FrameStore) -> Result<(), SceneError> {
        frames.for_each(|step, pos, vel| self.accumulate(step, pos, vel))
    }

    fn accumulate(&mut self, step: u64, pos: &[Vec2], vel: &[Vec2]) -> Result<(), SceneError> {
        // Cells only: the boundary ring of an open sheet is not measured.
        let cells = self.cells;
        let time = step as f64 * self.scene.dynamics.dt;
        let snapshot = Snapshot::new(&pos[..cells], &vel[..cells]).at(time);
        let v = snapshot.velocities;
        self.msv_series
            .push(v.iter().map(|x| x.norm_squared()).sum::<f64>() / cells as f64);
        let cvv: Option<&mut dyn TrajectoryObservable> = match &mut self.cvv {
            Some(Pairs::Periodic(c)) => Some(c),
            Some(Pairs::Open(c)) => Some(c),
            None => None,
        };
        let all: [Option<&mut dyn TrajectoryObservable>; 5] = [
            self.g.as_mut().map(|o| o as _),
            cvv,
            self.auto.as_mut().map(|o| o as _),
            self.disp.as_mut().map(|o| o as _),
            self.speeds.as_mut().map(|o| o as _),
        ];
        for o in all.into_iter().flatten() {
            o.accumulate(&snapshot)?;
        }
        if let Some((k, text)) = &mut self.xyz
            && self.count.is_multiple_of(*k as u64)
        {
            append_xyz(text, time, pos, vel, self.domain.as_ref());
        }
        self.count += 1;
        Ok(())
    }

    /// The largest lag of a time correlation in snapshots: `max_lag` (default a tenth of the
    /// duration), within `[1, snapshots − 1]`.
    fn lag_of(&self, max_lag: Option<f64>) -> usize {
        let d = &self.scene.dynamics;
        let t = self.count as usize;
        let l = max_lag.unwrap_or(d.duration / 10.0);
        ((l / d.snapshot_interval).round() as usize).clamp(1, t.saturating_sub(1).max(1))
    }

    /// The curves, `⟨|v|²⟩` and `τ_α`; the trajectory, if asked, is written to `out`.
    pub(crate) fn results(&self, out: &Path) -> Result<Measured, SceneError> {
        let mut curves = Vec::new();
        self.spatial_curves(&mut curves)?;
        let tau_alpha = self.time_curves(&mut curves)?;
        if let Some(h) = &self.speeds {
            let r = h.result()?;
            curves.push(Curve {
                name: Observable::SpeedDistribution.name().into(),
                x_label: "|v|/sqrt<|v|²>".into(),
                y_label: "density".into(),
                se: vec![0.0; r.s.len()],
                x: r.s,
                y: r.density,
                predictions: Vec::new(),
            });
        }
        if let Some((_, text)) = &self.xyz {
            write_atomic(&out.join("trajectory.xyz"), text.as_bytes())?;
        }
        let s = &self.msv_series;
        let msv = swirl_analysis::block_mean_se(s, 20.min(s.len()))?;
        Ok(Measured {
            curves,
            mean_square_velocity: msv,
            tau_alpha,
        })
    }

    /// `G(q)` and `C_vv(r)`.
    fn spatial_curves(&self, curves: &mut Vec<Curve>) -> Result<(), SceneError> {
        let o = &self.scene.observables;
        if let (Some(g), Some(s)) = (&self.g, &o.velocity_structure) {
            let r = g.result(s.blocks)?;
            curves.push(Curve {
                name: Observable::VelocityStructure.name().into(),
                x_label: "q".into(),
                y_label: "G(q)".into(),
                x: r.q,
                y: r.mean,
                se: r.standard_error,
                predictions: Vec::new(),
            });
        }
        let blocks = o.velocity_correlation.as_ref().map_or(10, |s| s.blocks);
        let radial = match &self.cvv {
            Some(Pairs::Periodic(c)) => Some(c.result(blocks)?),
            Some(Pairs::Open(c)) => Some(c.result(blocks)?),
            None => None,
        };
        if let Some(r) = radial {
            curves.push(Curve {
                name: Observable::VelocityCorrelation.name().into(),
                x_label: "r".into(),
                y_label: "C_vv(r)".into(),
                x: r.r,
                y: r.mean,
                se: r.standard_error,
                predictions: Vec::new(),
            });
        }
        Ok(())
    }

    /// `⟨v(t)·v(0)⟩`, `F_s(q, t)` (with `τ_α`) and the MSD.
    fn time_curves(&self, curves: &mut Vec<Curve>) -> Result<Option<AlphaRelaxation>, SceneError> {
        let (o, d) = (&self.scene.observables, &self.scene.dynamics);
        if let (Some(a), Some(s)) = (&self.auto, &o.velocity_autocorrelation) {
            let c = a.result(self.lag_of(s.max_lag), d.snapshot_interval)?;
            let name = Observable::VelocityAutocorrelation;
            curves.push(time_correlation_curve(name, "<v(t)·v(0)>", &c));
        }
        let mut tau_alpha = None;
        let Some(x) = &self.disp else {
            return Ok(None);
        };
        if let Some(s) = &o.self_intermediate_scattering {
            let q = s.q.unwrap_or(std::f64::consts::TAU);
            let vectors = isotropic_wave_vectors(q, 8);
            let lag = self.lag_of(s.max_lag);
            let fs = x.self_intermediate_scattering(&vectors, lag, d.snapshot_interval)?;
            tau_alpha = Some(match relaxation_time(&fs) {
                Relaxation::Reached(t) => AlphaRelaxation {
                    value: t,
                    reached: true,
                },
                Relaxation::AtLeast(t) => AlphaRelaxation {
                    value: t,
                    reached: false,
                },
            });
            let name = Observable::SelfIntermediateScattering;
            curves.push(time_correlation_curve(name, "F_s(q, t)", &fs));
        }
        if let Some(s) = &o.mean_square_displacement {
            let lag = self.lag_of(s.max_lag);
            let m = x.mean_square_displacement(lag, d.snapshot_interval)?;
            let name = Observable::MeanSquareDisplacement;
            curves.push(time_correlation_curve(name, "<|Δr|²>", &m));
        }
        Ok(tau_alpha)
    }
}
