//! `F_s(q, t)` at lags shorter than the snapshot interval, measured while the run steps: each
//! snapshot is a time origin, and the positions a few chosen steps later (log-spaced lags, all
//! before the next snapshot) are compared with it at once, so nothing but the origin's positions
//! is kept. A liquid whose `F_s` falls below ½ within one snapshot interval gets its `τ_α` from
//! these lags instead of only a bound.
//!
//! The origins are the snapshots `0 … T − 2` (the last one has no later steps); they are cut
//! into the same blocks as the snapshot correlations ([`crate::CellCorrelation`]: `B` blocks of
//! `W = ⌈T/B⌉` consecutive snapshots), and the standard error is the weighted scatter of the
//! block means, as there.

use swirl_geometry::Vec2;

use crate::{Error, TimeCorrelation};

/// The short-lag `F_s` accumulator: wave vectors, lags in steps, and per-block sums.
#[derive(Debug, Clone)]
pub struct ShortLagScattering {
    q: Vec<Vec2>,
    lag_steps: Vec<u64>,
    step_time: f64,
    frames: usize,
    width: usize,
    remove_drift: bool,
    /// `sums[b · lags + j]`: Σ over the origins of block `b` of that origin's `F_s` at lag `j`.
    sums: Vec<f64>,
    origin: Option<Origin>,
    cells: usize,
}

#[derive(Debug, Clone)]
struct Origin {
    frame: usize,
    positions: Vec<Vec2>,
    /// The next lag (index into `lag_steps`) still to be measured from this origin.
    next: usize,
}

/// Log-spaced lags in whole steps: `first · 10^{k/per_decade}` (time units) rounded to steps
/// of `step_time`, at least one step, strictly below `below` steps, without repeats.
pub fn log_lag_steps(first: f64, per_decade: usize, step_time: f64, below: u64) -> Vec<u64> {
    let mut out: Vec<u64> = Vec::new();
    if !(first > 0.0 && step_time > 0.0 && per_decade > 0) {
        return out;
    }
    for k in 0.. {
        let t = first * 10f64.powf(k as f64 / per_decade as f64);
        let s = ((t / step_time).round() as u64).max(1);
        if s >= below || !t.is_finite() {
            break;
        }
        if out.last() != Some(&s) {
            out.push(s);
        }
    }
    out
}

impl ShortLagScattering {
    /// `F_s` over the wave vectors `q` (1/length) at lags `lag_steps` (steps, increasing, ≥ 1)
    /// of `step_time` (time units), from the origins of `frames` snapshots in `blocks` blocks;
    /// `remove_drift` subtracts each lag's mean displacement of the cells.
    pub fn new(
        q: &[Vec2],
        lag_steps: &[u64],
        (step_time, frames, blocks): (f64, usize, usize),
        remove_drift: bool,
    ) -> Result<Self, Error> {
        if q.is_empty() || lag_steps.is_empty() {
            return Err(Error::NotEnoughData {
                what: "wave vectors and short lags",
                have: q.len().min(lag_steps.len()),
                need: 1,
            });
        }
        if let Some(i) = q.iter().position(|v| !(v.x.is_finite() && v.y.is_finite())) {
            return Err(Error::NonFinite {
                what: "wave vectors",
                index: i,
            });
        }
        if lag_steps[0] == 0 || lag_steps.windows(2).any(|w| w[1] <= w[0]) {
            return Err(Error::InvalidParameter {
                name: "short lags",
                value: lag_steps[0] as f64,
                expected: "whole steps, at least 1 and increasing",
            });
        }
        if !(step_time.is_finite() && step_time > 0.0) {
            return Err(Error::InvalidParameter {
                name: "time step",
                value: step_time,
                expected: "finite and positive",
            });
        }
        if blocks < 2 || frames < blocks + 1 {
            return Err(Error::NotEnoughData {
                what: "snapshots for two blocks of short-lag origins",
                have: frames,
                need: blocks.max(2) + 1,
            });
        }
        let width = frames.div_ceil(blocks);
        Ok(Self {
            q: q.to_vec(),
            lag_steps: lag_steps.to_vec(),
            step_time,
            frames,
            width,
            remove_drift,
            sums: vec![0.0; frames.div_ceil(width) * lag_steps.len()],
            origin: None,
            cells: 0,
        })
    }

    /// The lags (steps).
    pub fn lag_steps(&self) -> &[u64] {
        &self.lag_steps
    }

    /// Opens snapshot `frame` (0-based) as the time origin, with its cells' unwrapped positions
    /// (length); the earlier origin's lags not yet measured are dropped. The last snapshot is no
    /// origin and is ignored.
    pub fn begin(&mut self, frame: usize, positions: &[Vec2]) -> Result<(), Error> {
        self.origin = None;
        if frame + 1 >= self.frames {
            return Ok(());
        }
        if self.cells != 0 && positions.len() != self.cells {
            return Err(Error::LengthMismatch {
                what: "cells at a short-lag origin",
                expected: self.cells,
                got: positions.len(),
            });
        }
        if let Some(i) = positions
            .iter()
            .position(|v| !(v.x.is_finite() && v.y.is_finite()))
        {
            return Err(Error::NonFinite {
                what: "positions",
                index: i,
            });
        }
        self.cells = positions.len();
        self.origin = Some(Origin {
            frame,
            positions: positions.to_vec(),
            next: 0,
        });
        Ok(())
    }

    /// Whether `steps` after the open origin is one of the lags still to measure.
    pub fn due(&self, steps: u64) -> bool {
        self.origin
            .as_ref()
            .is_some_and(|o| self.lag_steps.get(o.next) == Some(&steps))
    }

    /// Measures `F_s` of the open origin at `steps` after it, from the same cells' unwrapped
    /// positions then; a step that is no lag still due is ignored.
    pub fn observe(&mut self, steps: u64, positions: &[Vec2]) -> Result<(), Error> {
        if !self.due(steps) {
            return Ok(());
        }
        let origin = self.origin.as_mut().expect("due: an origin is open");
        if positions.len() != origin.positions.len() {
            return Err(Error::LengthMismatch {
                what: "cells at a short lag",
                expected: origin.positions.len(),
                got: positions.len(),
            });
        }
        let n = positions.len() as f64;
        let shift = if self.remove_drift {
            let sum = positions
                .iter()
                .zip(&origin.positions)
                .fold(Vec2::zeros(), |s, (r, r0)| s + (r - r0));
            sum / n
        } else {
            Vec2::zeros()
        };
        let mut total = 0.0;
        for (r, r0) in positions.iter().zip(&origin.positions) {
            let d = r - r0 - shift;
            total += self.q.iter().map(|k| k.dot(&d).cos()).sum::<f64>();
        }
        let value = total / (n * self.q.len() as f64);
        if !value.is_finite() {
            return Err(Error::NonFinite {
                what: "positions at a short lag",
                index: 0,
            });
        }
        let block = origin.frame / self.width;
        self.sums[block * self.lag_steps.len() + origin.next] += value;
        origin.next += 1;
        Ok(())
    }

    /// The per-block sums, to be kept with a checkpoint ([`ShortLagScattering::restore`]).
    pub fn sums(&self) -> &[f64] {
        &self.sums
    }

    /// Continues from `sums` kept at a checkpoint (of the same scene and layout) with `cells`
    /// cells; no origin is open until the next [`ShortLagScattering::begin`].
    pub fn restore(&mut self, sums: &[f64], cells: usize) -> Result<(), Error> {
        if sums.len() != self.sums.len() {
            return Err(Error::LengthMismatch {
                what: "kept short-lag sums",
                expected: self.sums.len(),
                got: sums.len(),
            });
        }
        if let Some(i) = sums.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: "kept short-lag sums",
                index: i,
            });
        }
        self.sums.copy_from_slice(sums);
        self.cells = cells;
        self.origin = None;
        Ok(())
    }

    /// Origins of block `b`: snapshots `[bW, (b + 1)W)` below the last.
    fn count(&self, b: usize) -> usize {
        let hi = ((b + 1) * self.width).min(self.frames - 1);
        hi.saturating_sub(b * self.width)
    }

    /// `F_s` at each lag (`lag = steps · step_time`): the mean over the `T − 1` origins, its
    /// standard error `SE² = B/(B − 1) Σ_b w_b² (x_b − x̄)²` with `w_b = n_b/(T − 1)`, the blocks,
    /// and the origins. An error if no snapshot has been an origin.
    pub fn result(&self) -> Result<TimeCorrelation, Error> {
        if self.cells == 0 {
            return Err(Error::NotEnoughData {
                what: "cells at the short-lag origins",
                have: 0,
                need: 1,
            });
        }
        let lags = self.lag_steps.len();
        let blocks = self.sums.len() / lags;
        let origins = self.frames - 1;
        let (mut value, mut standard_error) = (Vec::new(), Vec::new());
        for j in 0..lags {
            let total: f64 = (0..blocks).map(|b| self.sums[b * lags + j]).sum();
            let mean = total / origins as f64;
            let mut var = 0.0;
            let mut nonempty = 0usize;
            for b in (0..blocks).filter(|&b| self.count(b) > 0) {
                let n = self.count(b) as f64;
                let x = self.sums[b * lags + j] / n;
                var += (n / origins as f64 * (x - mean)).powi(2);
                nonempty += 1;
            }
            let k = nonempty as f64;
            value.push(mean);
            standard_error.push((var * k / (k - 1.0)).sqrt());
        }
        let used = (0..blocks).filter(|&b| self.count(b) > 0).count();
        Ok(TimeCorrelation {
            lag: self
                .lag_steps
                .iter()
                .map(|&s| s as f64 * self.step_time)
                .collect(),
            value,
            standard_error,
            blocks: vec![used; lags],
            origins: vec![origins; lags],
            cells: self.cells,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_lags_are_whole_distinct_steps_below_the_interval() {
        // 0.01 · 10^{k/5} over steps of 0.01 below 100 steps: 1, 1.58→2, 2.51→3, 3.98→4, 6.31→6,
        // 10, 15.8→16, 25.1→25, 39.8→40, 63.1→63.
        let s = log_lag_steps(0.01, 5, 0.01, 100);
        assert_eq!(s, vec![1, 2, 3, 4, 6, 10, 16, 25, 40, 63]);
        // A first lag under half a step is one step; repeats collapse.
        assert_eq!(log_lag_steps(0.001, 10, 0.01, 3), vec![1, 2]);
        assert!(log_lag_steps(0.5, 5, 0.01, 10).is_empty());
    }

    #[test]
    fn one_cell_moving_uniformly_gives_the_cosine_of_its_displacement() {
        // Without drift removal, a cell moving (0.1, 0) per step has F_s(t) = cos(q_x · 0.1 t)
        // exactly, at every origin, with no scatter between blocks.
        let q = [Vec2::new(2.0, 0.0), Vec2::new(0.0, 3.0)];
        let mut f = ShortLagScattering::new(&q, &[1, 3], (0.5, 5, 2), false).unwrap();
        let at = |step: u64| vec![Vec2::new(0.1 * step as f64, 0.0)];
        for frame in 0..5 {
            let s0 = 10 * frame as u64;
            f.begin(frame, &at(s0)).unwrap();
            for k in 1..10 {
                f.observe(k, &at(s0 + k)).unwrap();
            }
        }
        let r = f.result().unwrap();
        assert_eq!(r.lag, vec![0.5, 1.5]);
        assert_eq!(r.origins, vec![4, 4]);
        for (j, l) in [1.0f64, 3.0].iter().enumerate() {
            let want = ((2.0 * 0.1 * l).cos() + 1.0) / 2.0;
            assert!((r.value[j] - want).abs() < 1e-15, "{} {want}", r.value[j]);
            assert!(r.standard_error[j] < 1e-15);
        }
        // With the drift removed, a lone cell never moves relative to the centre: F_s = 1.
        let mut g = ShortLagScattering::new(&q, &[1, 3], (0.5, 5, 2), true).unwrap();
        g.begin(0, &at(0)).unwrap();
        g.observe(1, &at(1)).unwrap();
        g.observe(3, &at(3)).unwrap();
        assert_eq!(g.result().unwrap().value[0] * 4.0, 1.0);
    }

    #[test]
    fn kept_sums_continue_to_the_same_bits() {
        let q = [Vec2::new(1.0, 0.5)];
        let walk = |s: u64| -> Vec<Vec2> {
            (0..3)
                .map(|i| Vec2::new((s as f64 * (0.3 + i as f64)).sin(), 0.01 * s as f64))
                .collect()
        };
        let feed = |f: &mut ShortLagScattering, frames: std::ops::Range<usize>| {
            for frame in frames {
                let s0 = 8 * frame as u64;
                f.begin(frame, &walk(s0)).unwrap();
                for k in 1..8 {
                    f.observe(k, &walk(s0 + k)).unwrap();
                }
            }
        };
        let new = || ShortLagScattering::new(&q, &[1, 2, 5], (0.1, 6, 3), true).unwrap();
        let mut whole = new();
        feed(&mut whole, 0..6);
        let mut first = new();
        feed(&mut first, 0..3);
        let mut resumed = new();
        resumed.restore(first.sums(), 3).unwrap();
        feed(&mut resumed, 3..6);
        assert_eq!(whole.result().unwrap(), resumed.result().unwrap());
        assert!(resumed.restore(&[0.0; 2], 3).is_err());
    }

    #[test]
    fn bad_layouts_are_refused() {
        let q = [Vec2::new(1.0, 0.0)];
        assert!(ShortLagScattering::new(&q, &[2, 2], (0.1, 10, 2), true).is_err());
        assert!(ShortLagScattering::new(&q, &[0, 2], (0.1, 10, 2), true).is_err());
        assert!(ShortLagScattering::new(&q, &[1], (f64::NAN, 10, 2), true).is_err());
        assert!(ShortLagScattering::new(&q, &[1], (0.1, 2, 2), true).is_err());
        assert!(ShortLagScattering::new(&[], &[1], (0.1, 10, 2), true).is_err());
    }
}
