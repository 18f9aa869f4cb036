//! The velocity structure factor `G(q) = ⟨|v(q)|²⟩`, `v(q) = N^{-1/2} Σ_j e^{iq·r_j} v_j`,
//! radially averaged over the shells of the box's q-lattice.

use swirl_geometry::{PeriodicBox, QLattice, Vec2};

use crate::Error;

/// Accumulates `G(q)` over snapshots: per snapshot, `|v(q)|²` on every lattice vector with
/// `|q| ≤ q_max`, radially averaged; the shell averages of each snapshot are kept (a few kB), so
/// the standard error can come from block averaging at the end. Cost per snapshot O(N · N_q)
/// with no trig call per (cell, q) pair (phases by recurrence over the lattice indices).
#[derive(Debug, Clone)]
pub struct VelocityStructure {
    domain: PeriodicBox,
    lattice: QLattice,
    snapshots: Vec<Vec<f64>>,
    // Workspace: Σ_j e^{iq·r_j} v_j per vector, (re x, im x, re y, im y).
    sums: Vec<[f64; 4]>,
    xpow: Vec<[f64; 2]>,
    ypow: Vec<[f64; 2]>,
    per_vector: Vec<f64>,
}

/// Shell-resolved result: `q` (1/length), mean `G` and its standard error (length²/time²).
#[derive(Debug, Clone, PartialEq)]
pub struct ShellResult {
    /// Mean `|q|` of each shell.
    pub q: Vec<f64>,
    /// Mean over snapshots.
    pub mean: Vec<f64>,
    /// Standard error from block averaging.
    pub standard_error: Vec<f64>,
    /// Snapshots used.
    pub snapshots: usize,
}

/// Mean and standard error of a time series by block averaging into `blocks` equal blocks
/// (trailing samples that do not fill a block are dropped): `SE = sd(block means)/sqrt(blocks)`.
pub fn block_mean_se(series: &[f64], blocks: usize) -> Result<(f64, f64), Error> {
    if blocks < 2 || series.len() < blocks {
        return Err(Error::NotEnoughData {
            what: "samples for block averaging",
            have: series.len(),
            need: blocks.max(2),
        });
    }
    let size = series.len() / blocks;
    let means: Vec<f64> = (0..blocks)
        .map(|b| series[b * size..(b + 1) * size].iter().sum::<f64>() / size as f64)
        .collect();
    let m = means.iter().sum::<f64>() / blocks as f64;
    let var = means.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (blocks - 1) as f64;
    Ok((m, (var / blocks as f64).sqrt()))
}

impl VelocityStructure {
    /// For the vectors of `domain`'s lattice with `|q| ≤ q_max`.
    pub fn new(domain: PeriodicBox, q_max: f64) -> Result<Self, Error> {
        let lattice = QLattice::new(&domain, q_max)?;
        Ok(Self {
            domain,
            sums: vec![[0.0; 4]; lattice.vectors().len()],
            per_vector: vec![0.0; lattice.vectors().len()],
            lattice,
            snapshots: Vec::new(),
            xpow: Vec::new(),
            ypow: Vec::new(),
        })
    }

    /// The q-lattice used.
    pub fn lattice(&self) -> &QLattice {
        &self.lattice
    }

    /// Adds one snapshot.
    pub fn accumulate(&mut self, positions: &[Vec2], velocities: &[Vec2]) -> Result<(), Error> {
        let n = positions.len();
        if velocities.len() != n {
            return Err(Error::LengthMismatch {
                what: "velocities",
                expected: n,
                got: velocities.len(),
            });
        }
        if n == 0 {
            return Err(Error::NotEnoughData {
                what: "cells in the snapshot",
                have: 0,
                need: 1,
            });
        }
        for (i, (r, v)) in positions.iter().zip(velocities).enumerate() {
            if !(r.x.is_finite() && r.y.is_finite() && v.x.is_finite() && v.y.is_finite()) {
                return Err(Error::NonFinite {
                    what: "position or velocity",
                    index: i,
                });
            }
        }
        let idx = self.lattice.indices();
        let mmax = idx.iter().map(|i| i[0].abs()).max().unwrap_or(0) as usize;
        let nmax = idx.iter().map(|i| i[1]).max().unwrap_or(0) as usize;
        self.sums.fill([0.0; 4]);
        let tau = std::f64::consts::TAU;
        let (lx, ly) = (self.domain.lx(), self.domain.ly());
        self.xpow.resize(2 * mmax + 1, [0.0; 2]);
        self.ypow.resize(nmax + 1, [0.0; 2]);
        let mul = |a: [f64; 2], b: [f64; 2]| [a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]];
        for (r, v) in positions.iter().zip(velocities) {
            // Powers of e^{2πi x/Lx} (m = −mmax … mmax) and e^{2πi y/Ly} (n = 0 … nmax).
            let (sx, cx) = (tau * r.x / lx).sin_cos();
            let (sy, cy) = (tau * r.y / ly).sin_cos();
            self.xpow[mmax] = [1.0, 0.0];
            for m in 1..=mmax {
                let p = mul(self.xpow[mmax + m - 1], [cx, sx]);
                self.xpow[mmax + m] = p;
                self.xpow[mmax - m] = [p[0], -p[1]];
            }
            self.ypow[0] = [1.0, 0.0];
            for k in 1..=nmax {
                self.ypow[k] = mul(self.ypow[k - 1], [cy, sy]);
            }
            for (s, &[m, nn]) in self.sums.iter_mut().zip(idx) {
                let e = mul(
                    self.xpow[(m + mmax as i32) as usize],
                    self.ypow[nn as usize],
                );
                s[0] += e[0] * v.x;
                s[1] += e[1] * v.x;
                s[2] += e[0] * v.y;
                s[3] += e[1] * v.y;
            }
        }
        let inv_n = 1.0 / n as f64;
        for (g, s) in self.per_vector.iter_mut().zip(&self.sums) {
            *g = inv_n * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2] + s[3] * s[3]);
        }
        self.snapshots
            .push(self.lattice.radial_average(&self.per_vector));
        Ok(())
    }

    /// `G(q)` per shell of the last snapshot alone.
    pub fn last(&self) -> Option<&[f64]> {
        self.snapshots.last().map(Vec::as_slice)
    }

    /// Mean over the snapshots per shell, with standard errors from `blocks` blocks of
    /// consecutive snapshots (choose blocks longer than the correlation time).
    pub fn result(&self, blocks: usize) -> Result<ShellResult, Error> {
        let shells = self.lattice.shells();
        let mut mean = Vec::with_capacity(shells.len());
        let mut se = Vec::with_capacity(shells.len());
        for s in 0..shells.len() {
            let series: Vec<f64> = self.snapshots.iter().map(|g| g[s]).collect();
            let (m, e) = block_mean_se(&series, blocks)?;
            mean.push(m);
            se.push(e);
        }
        Ok(ShellResult {
            q: shells.iter().map(|s| s.q).collect(),
            mean,
            standard_error: se,
            snapshots: self.snapshots.len(),
        })
    }
}
