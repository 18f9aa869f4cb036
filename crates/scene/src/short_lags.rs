//! `F_s` at lags below the snapshot interval (`short_lags`), measured while the run steps: an
//! observer that opens each snapshot as a time origin and measures the log-spaced lags after it
//! ([`swirl_analysis::ShortLagScattering`]), keeps its sums beside each checkpoint so that a
//! resumed run gives the same bits, and whose result is spliced into the `F_s` curve before its
//! first snapshot lag.

use std::path::{Path, PathBuf};

use swirl_analysis::{ShortLagScattering, TimeCorrelation};
use swirl_dynamics::{Error, Frame, Observer};

use crate::error::SceneError;
use crate::observe::{Measured, Schedule};
use crate::output::{io_err, write_atomic};
use crate::results::{AlphaRelaxation, Observable};
use crate::schema::{LagSettings, Scene, ShortLags};

/// The short-lag observer of a run: the accumulator, the cells it follows, the schedule, and
/// the working folder its kept sums go to.
pub(crate) struct ShortLagObserver {
    sums: ShortLagScattering,
    settings: ShortLags,
    cells: usize,
    plan: Schedule,
    work: PathBuf,
}

/// The kept sums of the checkpoint at `step`.
fn kept(work: &Path, step: u64) -> PathBuf {
    work.join(format!("short_lags-{step}.bin"))
}

/// Removes every kept short-lag sum of `work` (another scene's, when the scene changed).
pub(crate) fn remove_kept(work: &Path) {
    let Ok(entries) = std::fs::read_dir(work) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let name = name.to_string_lossy();
        if name.starts_with("short_lags-") && name.ends_with(".bin") {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

impl ShortLagObserver {
    /// The observer `scene` asks for (`None` without `short_lags`), following the first `cells`
    /// cells in `domain` with the wave vectors of the scene's `F_s`.
    pub(crate) fn of(
        scene: &Scene,
        (cells, domain): (usize, Option<swirl_geometry::PeriodicBox>),
        plan: Schedule,
        work: &Path,
    ) -> Result<Option<Self>, SceneError> {
        let Some(s) = &scene.observables.self_intermediate_scattering else {
            return Ok(None);
        };
        let Some(settings) = &s.short_lags else {
            return Ok(None);
        };
        let (q, _) = crate::timecorr::wave_vectors(s, domain, scene.model.mean_radius())?;
        let frames = plan.snapshots_at(plan.total) as usize;
        let blocks = s.blocks.unwrap_or(LagSettings::BLOCKS);
        let d = &scene.dynamics;
        let sums = ShortLagScattering::new(
            &q,
            &settings.steps(d),
            (d.dt, frames, blocks),
            s.remove_drift.unwrap_or(true),
        )?;
        Ok(Some(Self {
            sums,
            settings: settings.clone(),
            cells,
            plan,
            work: work.to_path_buf(),
        }))
    }

    /// Continues a run resumed at the checkpoint `step` (whose `positions` are given): the sums
    /// kept with that checkpoint, and the origin of its snapshot.
    pub(crate) fn resume(
        &mut self,
        step: u64,
        positions: &[swirl_geometry::Vec2],
    ) -> Result<(), SceneError> {
        if step <= self.plan.transient {
            return Ok(());
        }
        let file = kept(&self.work, step);
        let bytes = std::fs::read(&file).map_err(|e| io_err(&file, e))?;
        let values: Vec<f64> = bytes
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
            .collect();
        self.sums.restore(&values, self.cells)?;
        self.open(step, positions)?;
        Ok(())
    }

    /// Opens the snapshot at `step` as an origin.
    fn open(&mut self, step: u64, positions: &[swirl_geometry::Vec2]) -> Result<(), SceneError> {
        let frame = (self.plan.snapshots_at(step) - 1) as usize;
        Ok(self.sums.begin(frame, &positions[..self.cells])?)
    }

    /// Writes the sums for the checkpoint at `step` and removes those older than the
    /// checkpoint before it (the checkpoint itself is written after them, so a kill between
    /// the two leaves the earlier checkpoint's sums).
    fn keep(&self, step: u64) -> Result<(), SceneError> {
        let bytes: Vec<u8> = self
            .sums
            .sums()
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        write_atomic(&kept(&self.work, step), &bytes)?;
        if let Some(old) = step.checked_sub(2 * self.plan.checkpoint_every) {
            let _ = std::fs::remove_file(kept(&self.work, old));
        }
        Ok(())
    }

    /// The measured short lags.
    pub(crate) fn result(&self) -> Result<TimeCorrelation, SceneError> {
        Ok(self.sums.result()?)
    }

    /// The note the `F_s` curve gets for the spliced short lags.
    fn note(&self, r: &TimeCorrelation, interval: f64) -> String {
        format!(
            "t < {interval}: {} short lags measured while stepping ({} per decade from {}, \
             rounded to whole time steps), from the {} snapshots before the last as origins, \
             in the same blocks",
            r.lag.len(),
            self.settings.per_decade,
            self.settings.first,
            r.origins.first().copied().unwrap_or(0)
        )
    }
}

impl Observer for ShortLagObserver {
    fn every(&self) -> u64 {
        1
    }

    fn wants_velocities(&self) -> bool {
        false
    }

    fn observe(&mut self, frame: &Frame<'_>) -> Result<(), Error> {
        let (s, plan) = (frame.step, self.plan);
        let carried = |e: SceneError| Error::Observer(Box::new(e));
        if s.is_multiple_of(plan.checkpoint_every) && s < plan.total && s > plan.transient {
            self.keep(s).map_err(carried)?;
        }
        if s <= plan.transient {
            return Ok(());
        }
        let since = (s - plan.transient) % plan.every;
        if since == 0 {
            return self.open(s, frame.positions).map_err(carried);
        }
        let r = self.sums.observe(since, &frame.positions[..self.cells]);
        r.map_err(|e| carried(e.into()))
    }
}

/// Splices the short lags into the measured `F_s` curve (after its lag 0) and takes `τ_α` again
/// from the whole curve.
pub(crate) fn splice(
    measured: &mut Measured,
    observer: &ShortLagObserver,
    interval: f64,
) -> Result<(), SceneError> {
    let r = observer.result()?;
    let name: crate::results::CurveName = Observable::SelfIntermediateScattering.into();
    let Some(c) = measured.curves.iter_mut().find(|c| c.name == name) else {
        return Ok(());
    };
    let at = 1.min(c.x.len());
    c.x.splice(at..at, r.lag.iter().copied());
    c.y.splice(at..at, r.value.iter().copied());
    c.se.splice(at..at, r.standard_error.iter().copied());
    for (label, column) in &mut c.columns {
        if label == "blocks" {
            column.splice(at..at, r.blocks.iter().map(|&b| b as f64));
        }
    }
    c.notes.push(observer.note(&r, interval));
    if let Some(a) = &mut measured.tau_alpha {
        *a = AlphaRelaxation::from_curve(&c.x, &c.y, a.wave_vectors, a.drift_removed);
    }
    Ok(())
}
