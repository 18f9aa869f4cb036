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
    work: Blocks,
    per_vector: Vec<f64>,
}

/// Per-block phase tables of [`VelocityStructure::accumulate`].
#[derive(Debug, Clone, Default)]
struct Blocks {
    xre: Vec<f64>,
    xim: Vec<f64>,
    txr: Vec<f64>,
    txi: Vec<f64>,
    tyr: Vec<f64>,
    tyi: Vec<f64>,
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

/// Block-averaged mean and standard error per shell of per-snapshot shell averages.
pub(crate) fn shell_result(
    lattice: &QLattice,
    snapshots: &[Vec<f64>],
    blocks: usize,
) -> Result<ShellResult, Error> {
    let shells = lattice.shells();
    let mut mean = Vec::with_capacity(shells.len());
    let mut se = Vec::with_capacity(shells.len());
    for s in 0..shells.len() {
        let series: Vec<f64> = snapshots.iter().map(|g| g[s]).collect();
        let (m, e) = block_mean_se(&series, blocks)?;
        mean.push(m);
        se.push(e);
    }
    Ok(ShellResult {
        q: shells.iter().map(|s| s.q).collect(),
        mean,
        standard_error: se,
        snapshots: snapshots.len(),
    })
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
            work: Blocks::default(),
        })
    }

    /// The q-lattice used.
    pub fn lattice(&self) -> &QLattice {
        &self.lattice
    }

    /// Adds one snapshot.
    pub fn accumulate(&mut self, positions: &[Vec2], velocities: &[Vec2]) -> Result<(), Error> {
        crate::pairs::check_snapshot(positions, velocities)?;
        let n = positions.len();
        let idx = self.lattice.indices();
        let mmax = idx.iter().map(|i| i[0].abs()).max().unwrap_or(0) as usize;
        let nmax = idx.iter().map(|i| i[1]).max().unwrap_or(0) as usize;
        self.sums.fill([0.0; 4]);
        let tau = std::f64::consts::TAU;
        let (lx, ly) = (self.domain.lx(), self.domain.ly());
        let (wm, wn) = (2 * mmax + 1, nmax + 1);
        // Blocks of BLOCK cells. Per block, the powers X^m = e^{2πi m x/Lx} are stored m-major
        // with the cells contiguous, and T^n = e^{2πi n y/Ly} v likewise, so that every q = (m, n)
        // is two contiguous complex dot products over the block (vectorisable), and the q sums
        // are touched once per block rather than once per cell.
        const BLOCK: usize = 64;
        let w = &mut self.work;
        w.xre.resize(wm * BLOCK, 0.0);
        w.xim.resize(wm * BLOCK, 0.0);
        for buf in [&mut w.txr, &mut w.txi, &mut w.tyr, &mut w.tyi] {
            buf.resize(wn * BLOCK, 0.0);
        }
        for start in (0..n).step_by(BLOCK) {
            let end = (start + BLOCK).min(n);
            for (b, (r, v)) in positions[start..end]
                .iter()
                .zip(&velocities[start..end])
                .enumerate()
            {
                let (sx, cx) = (tau * r.x / lx).sin_cos();
                let (sy, cy) = (tau * r.y / ly).sin_cos();
                let (mut pr, mut pi) = (1.0, 0.0);
                w.xre[mmax * BLOCK + b] = 1.0;
                w.xim[mmax * BLOCK + b] = 0.0;
                for m in 1..=mmax {
                    (pr, pi) = (pr * cx - pi * sx, pr * sx + pi * cx);
                    w.xre[(mmax + m) * BLOCK + b] = pr;
                    w.xim[(mmax + m) * BLOCK + b] = pi;
                    w.xre[(mmax - m) * BLOCK + b] = pr;
                    w.xim[(mmax - m) * BLOCK + b] = -pi;
                }
                let (mut qr, mut qi) = (1.0, 0.0);
                for k in 0..wn {
                    if k > 0 {
                        (qr, qi) = (qr * cy - qi * sy, qr * sy + qi * cy);
                    }
                    w.txr[k * BLOCK + b] = qr * v.x;
                    w.txi[k * BLOCK + b] = qi * v.x;
                    w.tyr[k * BLOCK + b] = qr * v.y;
                    w.tyi[k * BLOCK + b] = qi * v.y;
                }
            }
            // Cells past the end of a short last block contribute zero.
            let used = end - start;
            for k in 0..wn {
                for buf in [&mut w.txr, &mut w.txi, &mut w.tyr, &mut w.tyi] {
                    buf[k * BLOCK + used..(k + 1) * BLOCK].fill(0.0);
                }
            }
            for (s, &[m, nn]) in self.sums.iter_mut().zip(idx) {
                let xo = (m + mmax as i32) as usize * BLOCK;
                let to = nn as usize * BLOCK;
                let (xr, xi) = (&w.xre[xo..xo + BLOCK], &w.xim[xo..xo + BLOCK]);
                let (ar, ai) = (&w.txr[to..to + BLOCK], &w.txi[to..to + BLOCK]);
                let (br, bi) = (&w.tyr[to..to + BLOCK], &w.tyi[to..to + BLOCK]);
                let mut acc = [0.0; 4];
                for b in 0..BLOCK {
                    acc[0] += xr[b] * ar[b] - xi[b] * ai[b];
                    acc[1] += xr[b] * ai[b] + xi[b] * ar[b];
                    acc[2] += xr[b] * br[b] - xi[b] * bi[b];
                    acc[3] += xr[b] * bi[b] + xi[b] * br[b];
                }
                for (t, a) in s.iter_mut().zip(acc) {
                    *t += a;
                }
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
        shell_result(&self.lattice, &self.snapshots, blocks)
    }
}
