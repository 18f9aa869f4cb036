//! The time correlations of a scene, streamed from the snapshot file a chunk of cells at a time:
//! memory holds one chunk's series (at most [`CHUNK_BYTES`]) and the per-block sums, never the
//! whole trajectory.

use swirl_analysis::{
    CellCorrelation, Lags, TimeCorrelation, cell_path, isotropic_wave_vectors, wave_shell,
};
use swirl_geometry::{PeriodicBox, Vec2};

use swirl_analysis::{Drift, Snapshot, TrajectoryObservable};

use crate::error::SceneError;
use crate::frames::FrameStore;
use crate::results::Curve;
use crate::results::{AlphaRelaxation, Observable, WaveVectors};
use crate::schema::{LagSettings, Scene};

/// Bytes of cell series read into memory at once: positions, velocities and up to two paths
/// (drift removed and kept), 16 bytes per cell and snapshot each.
pub const CHUNK_BYTES: usize = 128 << 20;

/// Cells per chunk for `frames` snapshots (at least one).
pub(crate) fn cells_per_chunk(frames: usize) -> usize {
    (CHUNK_BYTES / (64 * frames.max(1))).max(1)
}

/// The time curves and `τ_α`.
#[derive(Debug, Clone, Default)]
pub struct TimeCurves {
    /// `⟨v(t)·v(0)⟩`, `F_s(q, t)` and the MSD, as the scene asks.
    pub curves: Vec<Curve>,
    /// `τ_α`, when `F_s` was asked for.
    pub tau_alpha: Option<AlphaRelaxation>,
}

/// The time correlations `scene` asks for, from a snapshot file of its first `cells` cells
/// (snapshots `scene.dynamics.snapshot_interval` apart, positions in `domain`), without holding
/// the trajectory: one pass over the snapshots for the centre-of-mass drift, then the cells a
/// chunk at a time (at most [`CHUNK_BYTES`] of series in memory).
pub fn stream_time_correlations(
    scene: &Scene,
    frames: &mut FrameStore,
    cells: usize,
    domain: Option<PeriodicBox>,
) -> Result<TimeCurves, SceneError> {
    let mut drift = Drift::new(domain);
    let mut first = None;
    frames.for_each(|step, p, _, _| {
        first.get_or_insert(step as f64 * scene.dynamics.dt);
        Ok(drift.accumulate(&Snapshot::new(&p[..cells], &[]))?)
    })?;
    let first = first.unwrap_or(f64::NAN);
    time_correlations(scene, frames, cells, domain, Some(drift.path()), first)
}

/// One asked-for correlation with what its notes need.
struct Wanted {
    observable: Observable,
    settings: LagSettings,
    sums: CellCorrelation,
    remove_drift: bool,
    vectors: Option<WaveVectors>,
}

/// `F_s`'s wave vectors: the lattice shell `|q| ≈ q` of a periodic box, or evenly spaced
/// directions in the open plane.
pub(crate) fn wave_vectors(
    s: &LagSettings,
    domain: Option<PeriodicBox>,
    radius: f64,
) -> Result<(Vec<Vec2>, WaveVectors), SceneError> {
    let q = s.q.unwrap_or(std::f64::consts::TAU / radius);
    let max = s.max_vectors.unwrap_or(LagSettings::MAX_VECTORS);
    Ok(match domain {
        Some(b) => {
            let width = s
                .shell_width
                .unwrap_or(std::f64::consts::TAU / b.lx().min(b.ly()));
            let shell = wave_shell(&b, q, width, max)?;
            let info = WaveVectors {
                q,
                mean_q: shell.mean,
                shell_width: Some(width),
                vectors: shell.vectors.len(),
                in_shell: shell.in_shell,
            };
            (shell.vectors, info)
        }
        None => {
            let v = isotropic_wave_vectors(q, max);
            let info = WaveVectors {
                q,
                mean_q: q,
                shell_width: None,
                vectors: max,
                in_shell: max,
            };
            (v, info)
        }
    })
}

fn wanted(
    scene: &Scene,
    frames: usize,
    domain: Option<PeriodicBox>,
) -> Result<Vec<Wanted>, SceneError> {
    let o = &scene.observables;
    let mut out = Vec::new();
    for (observable, settings) in [
        (
            Observable::VelocityAutocorrelation,
            &o.velocity_autocorrelation,
        ),
        (
            Observable::SelfIntermediateScattering,
            &o.self_intermediate_scattering,
        ),
        (
            Observable::MeanSquareDisplacement,
            &o.mean_square_displacement,
        ),
    ] {
        let Some(s) = settings else { continue };
        // Within [1, snapshots − 1]; the checker has made sure two blocks remain.
        let lag = s.lag_snapshots(&scene.dynamics);
        let lags = Lags::new(
            lag.clamp(1, frames.saturating_sub(1).max(1)),
            scene.dynamics.snapshot_interval,
        )
        .with_blocks(s.blocks.unwrap_or(LagSettings::BLOCKS));
        let (sums, vectors) = match observable {
            Observable::VelocityAutocorrelation => (
                CellCorrelation::velocity_autocorrelation(frames, lags)?,
                None,
            ),
            Observable::MeanSquareDisplacement => (
                CellCorrelation::mean_square_displacement(frames, lags)?,
                None,
            ),
            _ => {
                let (v, info) = wave_vectors(s, domain, scene.model.mean_radius())?;
                let c = CellCorrelation::self_intermediate_scattering(&v, frames, lags)?;
                (c, Some(info))
            }
        };
        out.push(Wanted {
            observable,
            settings: s.clone(),
            sums,
            remove_drift: observable != Observable::VelocityAutocorrelation
                && s.remove_drift.unwrap_or(true),
            vectors,
        });
    }
    Ok(out)
}

/// The paths of a chunk's cells, drift removed (`drift` given) or kept.
fn paths(
    wrapped: &[Vec2],
    frames: usize,
    domain: Option<&PeriodicBox>,
    drift: Option<&[Vec2]>,
) -> Result<Vec<Vec2>, SceneError> {
    let mut out = Vec::with_capacity(wrapped.len());
    for cell in wrapped.chunks(frames) {
        out.extend(cell_path(domain, cell, drift)?);
    }
    Ok(out)
}

/// The scene's time correlations from the snapshot file: `cells` cells (the ring of an open
/// sheet left out), the drift `R(t)` from the snapshot pass when a correlation removes it.
pub(crate) fn time_correlations(
    scene: &Scene,
    frames: &mut FrameStore,
    cells: usize,
    domain: Option<PeriodicBox>,
    drift: Option<&[Vec2]>,
    first_time: f64,
) -> Result<TimeCurves, SceneError> {
    let t = frames.count() as usize;
    let mut want = wanted(scene, t, domain)?;
    if want.is_empty() {
        return Ok(TimeCurves::default());
    }
    let velocities = want.iter().any(|w| !w.is_path());
    let positions = want.iter().any(Wanted::is_path);
    let chunk = cells_per_chunk(t);
    for start in (0..cells).step_by(chunk) {
        let range = start..(start + chunk).min(cells);
        let series = frames.read_cells(range, positions, velocities)?;
        let (mut removed, mut kept) = (None, None);
        for w in &mut want {
            if !w.is_path() {
                w.sums.add_cells(&series.velocities)?;
                continue;
            }
            let slot = if w.remove_drift {
                &mut removed
            } else {
                &mut kept
            };
            if slot.is_none() {
                let r = if w.remove_drift { drift } else { None };
                *slot = Some(paths(&series.positions, t, domain.as_ref(), r)?);
            }
            w.sums.add_cells(slot.as_deref().expect("just filled"))?;
        }
    }
    let mut out = TimeCurves::default();
    for w in want {
        let c = w.sums.result()?;
        if let Some(v) = w.vectors {
            out.tau_alpha = Some(alpha(&c, v, w.remove_drift));
        }
        out.curves.push(w.curve(scene, c, first_time));
    }
    Ok(out)
}

fn alpha(fs: &TimeCorrelation, wave_vectors: WaveVectors, drift_removed: bool) -> AlphaRelaxation {
    AlphaRelaxation::from_curve(&fs.lag, &fs.value, wave_vectors, drift_removed)
}

impl Wanted {
    /// Whether the correlation is of positions (MSD, `F_s`) rather than velocities.
    fn is_path(&self) -> bool {
        self.observable != Observable::VelocityAutocorrelation
    }

    fn curve(&self, scene: &Scene, c: TimeCorrelation, first_time: f64) -> Curve {
        let d = &scene.dynamics;
        let (y_label, definition) = match self.observable {
            Observable::VelocityAutocorrelation => (
                "<v(t)·v(0)>",
                "<v_i(t0 + t)·v_i(t0)> (velocity², length²/time²)".to_string(),
            ),
            Observable::MeanSquareDisplacement => (
                "<|Δr|²>",
                "<|r_i(t0 + t) − r_i(t0)|²> on unwrapped positions (length²); exactly 0 at t = 0"
                    .to_string(),
            ),
            _ => ("F_s(q, t)", self.fs_definition()),
        };
        // Cells that divide: the time correlations follow the tracers, which never divide nor die.
        let whose = if scene.population.is_some() {
            "tracer cells (the cells that never divide nor die)"
        } else {
            "cells"
        };
        let mut notes = vec![
            format!(
                "{y_label}: {definition}, averaged over {} {whose} and the T − l time origins of \
                 each lag",
                c.cells
            ),
            format!(
                "t: lag (time units), a multiple of the snapshot interval {}; {} snapshots, \
                 the first at time {} from step 0 (the transient of {} discarded)",
                d.snapshot_interval, c.origins[0], first_time, d.transient
            ),
            format!(
                "standard_error: scatter of the means of {} blocks of consecutive time origins \
                 (blocks: those holding origins at the lag)",
                self.settings.blocks.unwrap_or(LagSettings::BLOCKS)
            ),
        ];
        if self.is_path() {
            notes.push(if self.remove_drift {
                "centre-of-mass drift removed: r_i − R, R(t) = N⁻¹ Σ_j (r_j(t) − r_j(0))".into()
            } else {
                "centre-of-mass drift kept (remove_drift = false)".into()
            });
        }
        Curve {
            name: self.observable.into(),
            x_label: "t".to_string(),
            y_label: y_label.to_string(),
            x: c.lag,
            y: c.value,
            se: c.standard_error,
            columns: vec![(
                "blocks".into(),
                c.blocks.iter().map(|&b| b as f64).collect(),
            )],
            notes,
            // The MSD log–log, F_s against log t; the autocorrelation changes sign: linear.
            log_axes: match self.observable {
                Observable::MeanSquareDisplacement => [true, true],
                Observable::SelfIntermediateScattering => [true, false],
                _ => [false, false],
            },
            predictions: Vec::new(),
        }
    }

    fn fs_definition(&self) -> String {
        let v = self.vectors.expect("F_s has wave vectors");
        let shell = match v.shell_width {
            Some(w) => format!(
                "{} of the {} lattice vectors (half plane) with |q| in [{q} − {w}/2, {q} + {w}/2), \
                 mean |q| = {}",
                v.vectors,
                v.in_shell,
                v.mean_q,
                q = v.q
            ),
            None => format!("{} directions at |q| = {} (open plane)", v.vectors, v.q),
        };
        format!("<cos q·(r_i(t0 + t) − r_i(t0))> over {shell} (1/length); exactly 1 at t = 0")
    }
}
