//! Observers: those the run loop calls while stepping (snapshots and checkpoints, progress, the
//! test-only pause), and the scene's observables, fed from the snapshot stream afterwards.

use std::path::Path;

use swirl_analysis::{
    Drift, Snapshot, SpeedDistribution, TrajectoryObservable, VelocityCorrelation,
    VelocityStructure,
};
use swirl_dynamics::{
    Error, Frame, Observer, State, write_checkpoint, write_population_checkpoint,
};
use swirl_geometry::{OpenPlane, PeriodicBox, QLattice, Vec2};

use crate::build::{Packing, Window};
use crate::error::SceneError;
use crate::frames::FrameStore;
use crate::output::{Shot, TrajectoryOut};
use crate::results::Curve;
use crate::results::{AlphaRelaxation, Observable};
use crate::schema::Scene;
use crate::timecorr::{TimeCurves, time_correlations};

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
            let angles = frame.orientations;
            match frame.population {
                None => self.frames.push(s, frame.positions, v, angles),
                Some(p) => {
                    // The tracers first, in label order (which never changes for them).
                    let order = tracers_first(p.tracers());
                    let pick = |x: &[swirl_geometry::Vec2]| -> Vec<swirl_geometry::Vec2> {
                        order.iter().map(|&i| x[i]).collect()
                    };
                    let (r, v) = (pick(frame.positions), pick(v));
                    let a: Vec<f64> = order.iter().map(|&i| angles[i]).collect();
                    let ids: Vec<u64> = order.iter().map(|&i| p.ids()[i]).collect();
                    let radii: Vec<f64> = order.iter().map(|&i| p.radii()[i]).collect();
                    self.frames
                        .push_cells(s, (&r, &v, &a), Some((&ids, &radii)))
                }
            }
            .map_err(carried)?;
        }
        if s.is_multiple_of(plan.checkpoint_every) && s < plan.total {
            self.frames.sync().map_err(carried)?;
            let state = State {
                positions: frame.positions.to_vec(),
                orientations: frame.orientations.to_vec(),
                step: s,
            };
            match frame.population {
                None => write_checkpoint(self.checkpoint, &state, self.seed, self.dt)?,
                Some(p) => write_population_checkpoint(self.checkpoint, &state, p, self.dt)?,
            }
            crate::pause::at_checkpoint(s);
        }
        Ok(())
    }
}

/// The labels with the tracers first, each group in label order.
fn tracers_first(tracers: &[bool]) -> Vec<usize> {
    let (mut first, mut rest): (Vec<usize>, Vec<usize>) =
        (0..tracers.len()).partition(|&i| tracers[i]);
    first.append(&mut rest);
    first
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

/// The scene's observables, fed snapshot by snapshot from the stream; the time correlations
/// afterwards, cell by cell (see the `timecorr` module).
pub(crate) struct Observables<'a> {
    scene: &'a Scene,
    cells: usize,
    /// Cells that divide: every snapshot's cells are measured, the time correlations and the
    /// drift on the tracers that lead each snapshot.
    tracers: Option<usize>,
    /// Cells in each snapshot (cells that divide only).
    cell_counts: Vec<f64>,
    domain: Option<PeriodicBox>,
    g: Option<VelocityStructure>,
    /// An open sheet's Fourier window (the cells `G(q)` sums over) and its note.
    window: Option<(Vec<usize>, String)>,
    cvv: Option<Pairs>,
    drift: Option<Drift>,
    speeds: Option<SpeedDistribution>,
    trajectory: Option<TrajectoryOut>,
    msv_series: Vec<f64>,
    count: u64,
    first_time: f64,
    times: TimeCurves,
}

/// What the observables measured.
pub(crate) struct Measured {
    pub(crate) curves: Vec<Curve>,
    /// `⟨|v|²⟩` and its standard error.
    pub(crate) mean_square_velocity: (f64, f64),
    pub(crate) tau_alpha: Option<AlphaRelaxation>,
    /// Time of the first snapshot (time units from step 0).
    pub(crate) first_time: f64,
    /// Mean number of cells over the first and second half of the snapshots.
    pub(crate) cells_halves: [f64; 2],
}

/// What the observables measure: the first `cells` particles of each snapshot, in `domain`
/// (none: the open plane), over an open sheet's Fourier `window`, with the disks' `radii` for
/// the trajectory file.
pub(crate) struct Sample<'p> {
    pub(crate) cells: usize,
    /// Cells that divide: the tracers leading each snapshot.
    pub(crate) tracers: Option<usize>,
    pub(crate) domain: Option<PeriodicBox>,
    pub(crate) window: Option<&'p Window>,
    pub(crate) radii: Option<Vec<f64>>,
}

impl Sample<'_> {
    /// The first `cells` particles of each snapshot in `domain`, without window, radii or
    /// tracers.
    pub(crate) fn of(cells: usize, domain: Option<PeriodicBox>) -> Self {
        Sample {
            cells,
            tracers: None,
            domain,
            window: None,
            radii: None,
        }
    }
}

impl Packing {
    /// The cells a scene measures (its ring left out).
    pub(crate) fn sample(&self) -> Sample<'_> {
        Sample {
            cells: self.cells,
            tracers: None,
            domain: self.domain,
            window: self.window.as_ref(),
            radii: match &self.model {
                crate::build::Model::Disks(d) => Some(d.radii().to_vec()),
                _ => None,
            },
        }
    }
}

impl<'a> Observables<'a> {
    /// The accumulators the scene asks for, and no others.
    pub(crate) fn new(
        scene: &'a Scene,
        packing: Sample<'_>,
        lattice: Option<&QLattice>,
    ) -> Result<Self, SceneError> {
        let o = &scene.observables;
        let holding = packing.window.map(|w| w.holding);
        let g = match (&o.velocity_structure, packing.domain.or(holding), lattice) {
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
        let removes = |s: &Option<crate::schema::LagSettings>| {
            s.as_ref().is_some_and(|s| s.remove_drift.unwrap_or(true))
        };
        let drift = (removes(&o.self_intermediate_scattering)
            || removes(&o.mean_square_displacement))
        .then(|| Drift::new(packing.domain));
        let speeds = match &o.speed_distribution {
            Some(h) => Some(SpeedDistribution::new(h.bins, h.s_max)?),
            None => None,
        };
        Ok(Self {
            scene,
            cells: packing.cells,
            tracers: packing.tracers,
            cell_counts: Vec::new(),
            domain: packing.domain,
            g,
            window: packing.window.map(|w| (w.cells.clone(), window_note(w))),
            cvv,
            drift,
            speeds,
            trajectory: o.trajectory.clone().map(|t| {
                // Cells that divide are all cells (`C`), whatever their number.
                let cells = packing.tracers.map_or(packing.cells, |_| usize::MAX);
                TrajectoryOut::new(t, packing.domain, (cells, packing.radii))
            }),
            msv_series: Vec::new(),
            count: 0,
            first_time: f64::NAN,
            times: TimeCurves::default(),
        })
    }

    /// Feeds every snapshot of `frames`, in order, then computes the time correlations from
    /// the same file, a chunk of cells at a time.
    pub(crate) fn feed(&mut self, frames: &mut FrameStore) -> Result<(), SceneError> {
        frames.for_each_cells(|step, arrays, cells| self.accumulate(step, arrays, cells))?;
        let drift = self.drift.as_ref().map(Drift::path);
        let (scene, domain) = (self.scene, self.domain);
        let cells = self.tracers.unwrap_or(self.cells);
        self.times = time_correlations(scene, frames, cells, domain, drift, self.first_time)?;
        Ok(())
    }

    fn accumulate(
        &mut self,
        step: u64,
        (pos, vel, angles): crate::frames::Arrays<'_>,
        ids_radii: Option<(&[u64], &[f64])>,
    ) -> Result<(), SceneError> {
        // Cells only: the boundary ring of an open sheet is not measured. Cells that divide are
        // all measured, as many as the snapshot has.
        let cells = if self.tracers.is_some() {
            self.cell_counts.push(pos.len() as f64);
            pos.len()
        } else {
            self.cells
        };
        let time = step as f64 * self.scene.dynamics.dt;
        if self.count == 0 {
            self.first_time = time;
        }
        let snapshot = Snapshot::new(&pos[..cells], &vel[..cells]).at(time);
        let v = snapshot.velocities;
        self.msv_series
            .push(v.iter().map(|x| x.norm_squared()).sum::<f64>() / cells as f64);
        let cvv: Option<&mut dyn TrajectoryObservable> = match &mut self.cvv {
            Some(Pairs::Periodic(c)) => Some(c),
            Some(Pairs::Open(c)) => Some(c),
            None => None,
        };
        if let (Some(g), Some((w, _))) = (&mut self.g, &self.window) {
            let (p, v): (Vec<Vec2>, Vec<Vec2>) = w.iter().map(|&j| (pos[j], vel[j])).unzip();
            g.accumulate(&Snapshot::new(&p, &v).at(time))?;
        }
        let g = match self.window {
            None => self.g.as_mut().map(|o| o as _),
            Some(_) => None,
        };
        let all: [Option<&mut dyn TrajectoryObservable>; 3] =
            [g, cvv, self.speeds.as_mut().map(|o| o as _)];
        for o in all.into_iter().flatten() {
            o.accumulate(&snapshot)?;
        }
        if let Some(d) = &mut self.drift {
            // The drift of the cells the time correlations follow.
            match self.tracers {
                None => d.accumulate(&snapshot)?,
                Some(k) => d.accumulate(&Snapshot::new(&pos[..k], &vel[..k]).at(time))?,
            }
        }
        if let Some(t) = &mut self.trajectory {
            t.push(&Shot {
                count: self.count,
                step,
                time,
                positions: pos,
                velocities: vel,
                angles,
                cells: ids_radii,
            });
        }
        self.count += 1;
        Ok(())
    }

    /// The curves, `⟨|v|²⟩` and `τ_α`; the trajectory, if asked, is written to `out`.
    pub(crate) fn results(self, out: &Path) -> Result<Measured, SceneError> {
        let mut curves = Vec::new();
        self.spatial_curves(&mut curves)?;
        curves.extend(self.times.curves);
        if let Some(h) = &self.speeds {
            curves.push(speed_curve(h)?);
        }
        if let Some(t) = &self.trajectory {
            t.write(out)?;
        }
        let s = &self.msv_series;
        let msv = swirl_analysis::block_mean_se(s, 20.min(s.len()))?;
        let c = &self.cell_counts;
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len().max(1) as f64;
        Ok(Measured {
            curves,
            mean_square_velocity: msv,
            tau_alpha: self.times.tau_alpha,
            first_time: self.first_time,
            cells_halves: [mean(&c[..c.len() / 2]), mean(&c[c.len() / 2..])],
        })
    }

    /// `G(q)` and `C_vv(r)`.
    fn spatial_curves(&self, curves: &mut Vec<Curve>) -> Result<(), SceneError> {
        let o = &self.scene.observables;
        if let (Some(g), Some(s)) = (&self.g, &o.velocity_structure) {
            let mut curve = structure_curve(&g.result(s.blocks)?, s.blocks);
            curve
                .notes
                .extend(self.window.as_ref().map(|(_, note)| note.clone()));
            curves.push(curve);
        }
        let settings = o.velocity_correlation.clone().unwrap_or_default();
        let radial = match &self.cvv {
            Some(Pairs::Periodic(c)) => Some(c.result(settings.blocks)?),
            Some(Pairs::Open(c)) => Some(c.result(settings.blocks)?),
            None => None,
        };
        if let Some(r) = radial {
            curves.push(correlation_curve(r, &settings));
        }
        Ok(())
    }
}

/// What an open sheet's `G(q)` sums over, for the curve's notes.
fn window_note(w: &crate::build::Window) -> String {
    format!(
        "open sheet: N in v(q) is the {} cells of the Fourier window (the ring excluded), at \
         their current positions; wave vectors of the square box of side L = {:.4} that holds the \
         initial sheet (ring radius R = {:.4} about the cells' centroid)",
        w.cells.len(),
        w.holding.lx(),
        w.ring_radius
    )
}

fn structure_curve(r: &swirl_analysis::ShellResult, blocks: usize) -> Curve {
    Curve {
        name: Observable::VelocityStructure.into(),
        x_label: "q".into(),
        y_label: "G(q)".into(),
        x: r.q.clone(),
        y: r.mean.clone(),
        se: r.standard_error.clone(),
        columns: vec![
            ("shell_centre".into(), r.centre.clone()),
            (
                "vectors".into(),
                r.vectors.iter().map(|&v| v as f64).collect(),
            ),
        ],
        notes: vec![
            "G(q) = <|v(q)|²>, v(q) = N^(-1/2) Σ_j e^(iq·r_j) v_j (velocity², length²/time²), \
             averaged over the snapshots and the lattice vectors of each shell"
                .into(),
            "q: mean |q| of the shell's vectors (1/length); shell_centre: (s + 1)·2π/L, the \
             shell holding shell_centre ± π/L; vectors: lattice vectors in the shell (half plane)"
                .into(),
            format!(
                "standard_error: from {blocks} blocks of consecutive snapshots ({} snapshots)",
                r.snapshots
            ),
        ],
        log_axes: [true, true],
        predictions: Vec::new(),
    }
}

fn correlation_curve(
    r: swirl_analysis::RadialResult,
    s: &crate::schema::CorrelationSettings,
) -> Curve {
    Curve {
        name: Observable::VelocityCorrelation.into(),
        x_label: "r".into(),
        y_label: "C_vv(r)".into(),
        x: r.r,
        y: r.mean,
        se: r.standard_error,
        columns: vec![
            ("normalised".into(), r.normalised),
            (
                "normalised_standard_error".into(),
                r.normalised_standard_error,
            ),
            ("pairs".into(), r.pairs),
            (
                "blocks".into(),
                r.blocks.iter().map(|&b| b as f64).collect(),
            ),
        ],
        log_axes: [false, false],
        notes: vec![
            "C_vv(r) = <v_i·v_j> over pairs i < j at separation in [r − w/2, r + w/2) \
             (velocity², length²/time²); r: bin centre (length)"
                .into(),
            format!(
                "bin width w = {} (length), up to r_max = {}; every bin written, a bin without \
                 pairs with pairs = 0 and NaN values",
                s.bin_width, s.r_max
            ),
            format!(
                "normalised: C_vv(r)/<|v|²>, each snapshot by its own <|v|²> (<|v|²> = {:e}); \
                 standard errors from {} blocks of consecutive snapshots ({} snapshots); \
                 blocks: those whose bin holds pairs",
                r.mean_square_velocity, s.blocks, r.snapshots
            ),
        ],
        predictions: Vec::new(),
    }
}

fn speed_curve(h: &SpeedDistribution) -> Result<Curve, SceneError> {
    let r = h.result()?;
    Ok(Curve {
        name: Observable::SpeedDistribution.into(),
        x_label: "|v|/sqrt<|v|²>".into(),
        y_label: "density".into(),
        se: vec![0.0; r.s.len()],
        notes: vec![
            "density: probability density of s = |v|/sqrt<|v|²>, each snapshot scaled by its \
             own <|v|²>; s: bin centre (dimensionless)"
                .into(),
            format!(
                "{} samples; a fraction {:e} lies beyond the last bin; standard_error not \
                 estimated (0)",
                r.samples, r.beyond
            ),
        ],
        x: r.s,
        y: r.density,
        ..Curve::default()
    })
}
