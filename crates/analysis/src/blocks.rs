//! The kernel of every time correlation: sums over the time origins of each block, one cell at a
//! time, by FFT (rustfft), and the block-averaged mean and standard error at the end.
//!
//! The `T` frames' time origins are cut into `B` blocks of `W = ⌈T/B⌉` consecutive origins
//! (block `b` holds origins `t0 ∈ [bW, (b+1)W)`). At lag `l` only origins `t0 < T − l` count, so
//! the last blocks hold fewer (or none) at long lags. The value at lag `l` is the mean over all
//! `N (T − l)` (cell, origin) pairs, which is exactly the origin-weighted mean of the block means;
//! its standard error is the weighted scatter of the block means,
//! `SE² = B'/(B' − 1) Σ_b w_b² (x_b − x̄)²`, `w_b = n_b/Σ n_b`, over the `B'` blocks holding origins
//! (for equal blocks, `sd(x_b)/√B`). Cells that move together and successive origins that are
//! correlated are both inside one block, so the error is honest when a block is longer than the
//! correlation time and than the lag.

use std::sync::Arc;

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

use crate::Error;

/// The layout of the blocks and lags, and the per-block sums of one correlation.
#[derive(Clone)]
pub(crate) struct BlockSums {
    frames: usize,
    max_lag: usize,
    width: usize,
    /// `sums[b * (max_lag + 1) + l]`: Σ over the cells and origins of block `b` at lag `l`.
    pub(crate) sums: Vec<f64>,
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
}

impl std::fmt::Debug for BlockSums {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "BlockSums({} frames, lags 0..={}, {} blocks)",
            self.frames,
            self.max_lag,
            self.blocks()
        )
    }
}

impl BlockSums {
    /// Blocks for `frames` frames and lags `0 … max_lag`; the largest lag must keep at least two
    /// blocks with origins (`T − max_lag > ⌈T/B⌉`).
    pub(crate) fn new(frames: usize, max_lag: usize, blocks: usize) -> Result<Self, Error> {
        if blocks < 2 {
            return Err(Error::NotEnoughData {
                what: "blocks of time origins for the standard errors",
                have: blocks,
                need: 2,
            });
        }
        let width = frames.div_ceil(blocks).max(1);
        if frames <= max_lag + width {
            return Err(Error::NotEnoughData {
                what: "frames: the largest lag must leave two blocks of time origins \
                       (frames > max_lag + ⌈frames/blocks⌉; lower max_lag or blocks)",
                have: frames,
                need: max_lag + width + 1,
            });
        }
        let len = (width + max_lag).next_power_of_two();
        let mut planner = FftPlanner::new();
        Ok(Self {
            frames,
            max_lag,
            width,
            sums: vec![0.0; frames.div_ceil(width) * (max_lag + 1)],
            forward: planner.plan_fft_forward(len),
            inverse: planner.plan_fft_inverse(len),
        })
    }

    pub(crate) fn frames(&self) -> usize {
        self.frames
    }

    pub(crate) fn lags(&self) -> usize {
        self.max_lag + 1
    }

    pub(crate) fn blocks(&self) -> usize {
        self.frames.div_ceil(self.width)
    }

    /// Origins `[a, c)` of block `b` (before the lag's own cut `t0 < T − l`).
    pub(crate) fn origins(&self, b: usize) -> (usize, usize) {
        (b * self.width, ((b + 1) * self.width).min(self.frames))
    }

    /// Origins of block `b` at lag `l`.
    pub(crate) fn count(&self, b: usize, l: usize) -> usize {
        let (a, c) = self.origins(b);
        c.min(self.frames - l).saturating_sub(a)
    }

    /// A zeroed copy (same layout and plans) for one group of cells.
    pub(crate) fn empty_like(&self) -> Self {
        Self {
            sums: vec![0.0; self.sums.len()],
            ..self.clone()
        }
    }

    /// Adds another group's sums, element by element.
    pub(crate) fn merge(&mut self, other: &Self) {
        for (s, o) in self.sums.iter_mut().zip(&other.sums) {
            *s += o;
        }
    }

    /// Adds `Re Σ_{t0 ∈ block, t0 < T−l} x(t0 + l) x̄(t0)` for every block and lag, scaled by
    /// `weight`: per block, a zero-padded FFT of the origins' segment against the segment that
    /// reaches `max_lag` further (cost O(B (W + L) log(W + L))).
    pub(crate) fn add_correlation(&mut self, x: &[Complex64], weight: f64) {
        let len = self.forward.len();
        let inv = weight / len as f64;
        let lags = self.lags();
        let zero = Complex64::new(0.0, 0.0);
        let mut y = vec![zero; len];
        let mut z = vec![zero; len];
        for b in 0..self.blocks() {
            let (a, c) = self.origins(b);
            let end = (c + self.max_lag).min(self.frames);
            y.fill(zero);
            z.fill(zero);
            y[..end - a].copy_from_slice(&x[a..end]);
            z[..c - a].copy_from_slice(&x[a..c]);
            self.forward.process(&mut y);
            self.forward.process(&mut z);
            for (p, q) in y.iter_mut().zip(&z) {
                *p *= q.conj();
            }
            self.inverse.process(&mut y);
            let row = &mut self.sums[b * lags..(b + 1) * lags];
            for (o, v) in row.iter_mut().zip(&y[..lags]) {
                *o += v.re * inv;
            }
        }
    }

    /// Adds `Σ_{t0 ∈ block, t0 < T−l} s(t0 + l) + s(t0)` for a real series `s` (the squared
    /// norms of the MSD), from prefix sums.
    pub(crate) fn add_end_sums(&mut self, s: &[f64], weight: f64) {
        let mut prefix = vec![0.0; s.len() + 1];
        for (k, v) in s.iter().enumerate() {
            prefix[k + 1] = prefix[k] + v;
        }
        let lags = self.lags();
        for b in 0..self.blocks() {
            let (a, c) = self.origins(b);
            for l in 0..lags {
                let hi = c.min(self.frames - l);
                if hi <= a {
                    continue;
                }
                let later = prefix[hi + l] - prefix[a + l];
                let earlier = prefix[hi] - prefix[a];
                self.sums[b * lags + l] += weight * (later + earlier);
            }
        }
    }
}

/// Mean and block standard error at every lag, for sums over `cells` cells each weighted so that
/// one (cell, origin) pair counts `1`: `(value, standard error, blocks holding origins)`.
pub(crate) fn reduce(sums: &BlockSums, cells: usize) -> (Vec<f64>, Vec<f64>, Vec<usize>) {
    let lags = sums.lags();
    let mut value = Vec::with_capacity(lags);
    let mut se = Vec::with_capacity(lags);
    let mut used = Vec::with_capacity(lags);
    for l in 0..lags {
        let origins = (sums.frames - l) as f64;
        let total: f64 = (0..sums.blocks()).map(|b| sums.sums[b * lags + l]).sum();
        let mean = total / (cells as f64 * origins);
        let mut var = 0.0;
        let mut nonempty = 0usize;
        for b in 0..sums.blocks() {
            let n = sums.count(b, l);
            if n == 0 {
                continue;
            }
            nonempty += 1;
            let x = sums.sums[b * lags + l] / (cells as f64 * n as f64);
            let w = n as f64 / origins;
            var += (w * (x - mean)).powi(2);
        }
        let k = nonempty as f64;
        value.push(mean);
        se.push((var * k / (k - 1.0)).sqrt());
        used.push(nonempty);
    }
    (value, se, used)
}
