//! The velocity structure factor `G(q) = ⟨|v(q)|²⟩`, `v(q) = N^{-1/2} Σ_j e^{iq·r_j} v_j`,
//! radially averaged over the shells of the box's q-lattice.

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;
use swirl_geometry::{PeriodicBox, QLattice, Vec2};

use crate::Error;

/// Accumulates `G(q)` over snapshots: per snapshot, `|v(q)|²` on every lattice vector with
/// `|q| ≤ q_max`, radially averaged; the shell averages of each snapshot are kept (a few kB), so
/// the standard error can come from block averaging at the end. With fewer than 400 lattice
/// vectors the sums are direct, O(N · N_q), with no trig call per (cell, q) pair (phases by
/// recurrence over the lattice indices); with more, a type-1 non-uniform FFT (Gaussian gridding
/// on a twice-oversampled grid) gives them in O(N w² + M log M), equal to the direct sum to
/// ~1e-15 of the largest `|v(q)|²` (designed for 1e-14).
#[derive(Debug, Clone)]
pub struct VelocityStructure {
    domain: PeriodicBox,
    lattice: QLattice,
    snapshots: Vec<Vec<f64>>,
    // Workspace: Σ_j e^{iq·r_j} v_j per vector, (re x, im x, re y, im y).
    sums: Vec<[f64; 4]>,
    work: Blocks,
    per_vector: Vec<f64>,
    nufft: Option<Nufft>,
}

/// Lattice vectors per snapshot from which the gridded transform (NUFFT) replaces the direct sum.
const NUFFT_VECTORS: usize = 400;

/// Type-1 non-uniform FFT by Gaussian gridding (Greengard & Lee 2004): each cell's velocity is
/// spread onto an oversampled periodic grid (ratio 2) with a Gaussian of variance 2τ, the grid is
/// Fourier transformed, and the Gaussian's transform divided out:
/// `Σ_j v_j e^{−i(mθ_j + nφ_j)} = f̂(m, n)/(ĝ(m) ĝ(n))`, `ĝ(m) = √(τ/π) e^{−m²τ}`. Spreading is cut at
/// `w` grid points each side and τ balances the cut against aliasing at relative error ~1e-14
/// (`w² = 2 ln²(1/ε)/π²`, `τ = (w h)²/(4 ln(1/ε))`, `h = 2π/M`).
#[derive(Clone)]
struct Nufft {
    size: [usize; 2],
    width: usize,
    tau: [f64; 2],
    grids: [Vec<Complex64>; 2],
    /// Real spreading grid, `(v_x, v_y)` interleaved, padded by `w` on every side so that each
    /// particle's stencil is `2w + 1` contiguous runs (folded back periodically afterwards).
    spread: Vec<[f64; 2]>,
    row: Arc<dyn Fft<f64>>,
    col: Arc<dyn Fft<f64>>,
    column: Vec<Complex64>,
    /// `e^{−k²h²/4τ}` for `k = −w … w`, per axis (the fixed factor of fast Gaussian gridding).
    fixed: [Vec<f64>; 2],
    /// Per lattice vector: grid index and the deconvolution factor 1/(ĝ(m)ĝ(n) M_x M_y).
    targets: Vec<(usize, f64)>,
}

impl std::fmt::Debug for Nufft {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Nufft({:?}, width {})", self.size, self.width)
    }
}

impl Nufft {
    fn new(lattice: &QLattice) -> Self {
        let idx = lattice.indices();
        let mmax = idx.iter().map(|i| i[0].unsigned_abs()).max().unwrap_or(0) as usize;
        let nmax = idx.iter().map(|i| i[1].unsigned_abs()).max().unwrap_or(0) as usize;
        let ln_eps = 14.0 * std::f64::consts::LN_10;
        let width = ((2.0f64).sqrt() * ln_eps / std::f64::consts::PI).ceil() as usize;
        // Oversampling ≥ 2, at least enough grid for the stencil, rounded up to a 2·3·5·7-smooth
        // length so that the FFT needs no prime-size (Rader) passes.
        let smooth = |mut m: usize| loop {
            let mut r = m;
            for p in [2, 3, 5, 7] {
                while r.is_multiple_of(p) {
                    r /= p;
                }
            }
            if r == 1 {
                return m;
            }
            m += 1;
        };
        let size = [
            smooth((4 * mmax + 2).max(2 * width + 2)),
            smooth((4 * nmax + 2).max(2 * width + 2)),
        ];
        let tau = size.map(|m| {
            let h = std::f64::consts::TAU / m as f64;
            (width as f64 * h).powi(2) / (4.0 * ln_eps)
        });
        let mut planner = FftPlanner::new();
        let g =
            |m: i32, t: f64| (t / std::f64::consts::PI).sqrt() * (-(m as f64).powi(2) * t).exp();
        let targets = idx
            .iter()
            .map(|&[m, n]| {
                let k = n.rem_euclid(size[1] as i32) as usize * size[0]
                    + m.rem_euclid(size[0] as i32) as usize;
                (
                    k,
                    1.0 / (g(m, tau[0]) * g(n, tau[1]) * (size[0] * size[1]) as f64),
                )
            })
            .collect();
        Self {
            size,
            width,
            tau,
            grids: [
                vec![Complex64::new(0.0, 0.0); size[0] * size[1]],
                vec![Complex64::new(0.0, 0.0); size[0] * size[1]],
            ],
            spread: vec![[0.0; 2]; (size[0] + 2 * width) * (size[1] + 2 * width)],
            row: planner.plan_fft_forward(size[0]),
            col: planner.plan_fft_forward(size[1]),
            column: vec![Complex64::new(0.0, 0.0); size[1]],
            fixed: [0, 1].map(|a| {
                let h = std::f64::consts::TAU / size[a] as f64;
                (-(width as i64)..=width as i64)
                    .map(|k| (-((k as f64) * h).powi(2) / (4.0 * tau[a])).exp())
                    .collect()
            }),
            targets,
        }
    }

    /// `|Σ_j e^{iq·r_j} v_j|²` for every lattice vector, into `out`.
    fn power(
        &mut self,
        domain: &PeriodicBox,
        positions: &[Vec2],
        velocities: &[Vec2],
        out: &mut [f64],
    ) {
        self.spread_points(domain, positions, velocities);
        self.fold_and_transform();
        for (o, &(k, c)) in out.iter_mut().zip(&self.targets) {
            *o = c * c * (self.grids[0][k].norm_sqr() + self.grids[1][k].norm_sqr());
        }
    }

    /// Spreads every velocity onto the padded grid with the Gaussian kernel.
    fn spread_points(&mut self, domain: &PeriodicBox, positions: &[Vec2], velocities: &[Vec2]) {
        let [mx, my] = self.size;
        self.spread.fill([0.0; 2]);
        let tau = std::f64::consts::TAU;
        let (lx, ly) = (domain.lx(), domain.ly());
        let (hx, hy) = (tau / mx as f64, tau / my as f64);
        let span = 2 * self.width + 1;
        let (mut ex, mut ey) = (vec![0.0; span], vec![0.0; span]);
        let px = mx + 2 * self.width;
        for (r, v) in positions.iter().zip(velocities) {
            // Angles in [0, 2π) and the nearest grid points.
            let th = (r.x / lx).rem_euclid(1.0) * tau;
            let ph = (r.y / ly).rem_euclid(1.0) * tau;
            // The grid point at or below (clamped, should rounding give M).
            let ax = ((th / hx).floor() as i64).clamp(0, mx as i64 - 1);
            let ay = ((ph / hy).floor() as i64).clamp(0, my as i64 - 1);
            let d0 = [ax as f64 * hx - th, ay as f64 * hy - ph];
            gaussian(&mut ex, d0[0], hx, self.tau[0], &self.fixed[0]);
            gaussian(&mut ey, d0[1], hy, self.tau[1], &self.fixed[1]);
            // Padded coordinates: grid point ax − w + a sits at padded column ax + a.
            let (ax, ay) = (ax as usize, ay as usize);
            for (b, &gy) in ey.iter().enumerate() {
                let start = (ay + b) * px + ax;
                let line = &mut self.spread[start..start + span];
                let (sx, sy) = (v.x * gy, v.y * gy);
                for (p, &gx) in line.iter_mut().zip(&ex) {
                    p[0] += sx * gx;
                    p[1] += sy * gx;
                }
            }
        }
    }

    /// Folds the padding back onto the periodic grid and takes the 2-D FFT (rows, then columns).
    fn fold_and_transform(&mut self) {
        let [mx, my] = self.size;
        let px = mx + 2 * self.width;
        for g in &mut self.grids {
            g.fill(Complex64::new(0.0, 0.0));
        }
        let wu = self.width;
        for (pr, row) in self.spread.chunks(px).enumerate() {
            let iy = (pr + my - wu % my) % my;
            let base = iy * mx;
            for (pc, p) in row.iter().enumerate() {
                let ix = (pc + mx - wu % mx) % mx;
                self.grids[0][base + ix].re += p[0];
                self.grids[1][base + ix].re += p[1];
            }
        }
        for g in &mut self.grids {
            self.row.process(g);
            for ix in 0..mx {
                for iy in 0..my {
                    self.column[iy] = g[iy * mx + ix];
                }
                self.col.process(&mut self.column);
                for iy in 0..my {
                    g[iy * mx + ix] = self.column[iy];
                }
            }
        }
    }
}

/// Fast Gaussian gridding along one axis: with `d0 = x_a − θ` (a the nearest grid point below)
/// and `d = d0 + k h`, `e^{−d²/4τ} = e^{−d0²/4τ} · (e^{−d0 h/2τ})^k · e^{−k²h²/4τ}`: three
/// exponentials instead of `2w + 1`; `fixed` holds `e^{−k²h²/4τ}`, `out` the `2w + 1` weights.
#[inline]
fn gaussian(out: &mut [f64], d0: f64, h: f64, t: f64, fixed: &[f64]) {
    let base = (-d0 * d0 / (4.0 * t)).exp();
    let step = (-d0 * h / (2.0 * t)).exp();
    let back = 1.0 / step;
    let c = out.len() / 2;
    out[c] = base * fixed[c];
    let (mut up, mut down) = (base, base);
    for k in 1..=c {
        up *= step;
        down *= back;
        out[c + k] = up * fixed[c + k];
        out[c - k] = down * fixed[c - k];
    }
}

/// Cells per block of the direct path: per block, the powers `X^m = e^{2πi m x/Lx}` are stored
/// m-major with the cells contiguous, and `T^n = e^{2πi n y/Ly} v` likewise, so that every
/// `q = (m, n)` is two contiguous complex dot products over the block (vectorisable), and the q
/// sums are touched once per block rather than once per cell.
const BLOCK: usize = 64;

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

impl Blocks {
    /// The phase tables of one block of at most [`BLOCK`] cells in a box of sides `l`; cells
    /// past the end of a short block contribute zero.
    fn fill(
        &mut self,
        (positions, velocities): (&[Vec2], &[Vec2]),
        l: [f64; 2],
        mmax: usize,
        wn: usize,
    ) {
        for (b, (r, v)) in positions.iter().zip(velocities).enumerate() {
            let tau = std::f64::consts::TAU;
            // 2π x/L written as (2π x)/L, as before.
            let (sx, cx) = (tau * r.x / l[0]).sin_cos();
            let (sy, cy) = (tau * r.y / l[1]).sin_cos();
            let (mut pr, mut pi) = (1.0, 0.0);
            self.xre[mmax * BLOCK + b] = 1.0;
            self.xim[mmax * BLOCK + b] = 0.0;
            for m in 1..=mmax {
                (pr, pi) = (pr * cx - pi * sx, pr * sx + pi * cx);
                self.xre[(mmax + m) * BLOCK + b] = pr;
                self.xim[(mmax + m) * BLOCK + b] = pi;
                self.xre[(mmax - m) * BLOCK + b] = pr;
                self.xim[(mmax - m) * BLOCK + b] = -pi;
            }
            let (mut qr, mut qi) = (1.0, 0.0);
            for k in 0..wn {
                if k > 0 {
                    (qr, qi) = (qr * cy - qi * sy, qr * sy + qi * cy);
                }
                self.txr[k * BLOCK + b] = qr * v.x;
                self.txi[k * BLOCK + b] = qi * v.x;
                self.tyr[k * BLOCK + b] = qr * v.y;
                self.tyi[k * BLOCK + b] = qi * v.y;
            }
        }
        let used = positions.len();
        for k in 0..wn {
            for buf in [&mut self.txr, &mut self.txi, &mut self.tyr, &mut self.tyi] {
                buf[k * BLOCK + used..(k + 1) * BLOCK].fill(0.0);
            }
        }
    }

    /// Adds the block's `Σ_j e^{iq·r_j} v_j` (real and imaginary, x and y) to `sums` for every
    /// lattice index.
    fn add_sums(&self, sums: &mut [[f64; 4]], idx: &[[i32; 2]], mmax: usize) {
        for (s, &[m, nn]) in sums.iter_mut().zip(idx) {
            let xo = (m + mmax as i32) as usize * BLOCK;
            let to = nn as usize * BLOCK;
            let (xr, xi) = (&self.xre[xo..xo + BLOCK], &self.xim[xo..xo + BLOCK]);
            let (ar, ai) = (&self.txr[to..to + BLOCK], &self.txi[to..to + BLOCK]);
            let (br, bi) = (&self.tyr[to..to + BLOCK], &self.tyi[to..to + BLOCK]);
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
}

/// Shell-resolved result: `q` (1/length), mean `G` and its standard error (length²/time²).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ShellResult {
    /// Mean `|q|` of each shell's vectors (1/length).
    pub q: Vec<f64>,
    /// Each shell's centre `(s + 1)·2π/L` (1/length; see [`swirl_geometry::QLattice`]).
    pub centre: Vec<f64>,
    /// Lattice vectors (of the half plane) in each shell.
    pub vectors: Vec<usize>,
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

/// The jackknife's samples of a mean over snapshots: `rows[t][k]` is quantity `k` of snapshot
/// `t`; for each of `blocks` blocks of `⌊T/B⌋` consecutive snapshots (the blocks of
/// [`block_mean_se`], trailing snapshots dropped), the mean of every quantity over the other
/// blocks, `Σ_{c ≠ b} m_c/(B − 1)` from the block means `m_c`.
pub fn leave_one_block_out_means(rows: &[Vec<f64>], blocks: usize) -> Result<Vec<Vec<f64>>, Error> {
    let n = rows.len();
    if blocks < 2 || n < blocks {
        return Err(Error::NotEnoughData {
            what: "snapshots for the blocks of the jackknife",
            have: n,
            need: blocks.max(2),
        });
    }
    let size = n / blocks;
    let width = rows[0].len();
    if let Some(r) = rows.iter().find(|r| r.len() != width) {
        return Err(Error::InvalidParameter {
            name: "snapshot length (every snapshot needs the first one's quantities)",
            value: r.len() as f64,
            expected: "the first snapshot's length",
        });
    }
    let block_means: Vec<Vec<f64>> = rows[..size * blocks]
        .chunks(size)
        .map(|block| {
            let mut m = vec![0.0; width];
            for row in block {
                m.iter_mut()
                    .zip(row)
                    .for_each(|(a, v)| *a += v / size as f64);
            }
            m
        })
        .collect();
    // Σ over the other blocks directly (not the total less one block, which would round
    // differently): B² · width additions, a few thousand.
    Ok((0..blocks)
        .map(|b| {
            (0..width)
                .map(|k| {
                    let others: f64 = (0..blocks)
                        .filter(|&c| c != b)
                        .map(|c| block_means[c][k])
                        .sum();
                    others / (blocks - 1) as f64
                })
                .collect()
        })
        .collect())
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
        centre: shells.iter().map(|s| s.centre).collect(),
        vectors: shells.iter().map(|s| s.count).collect(),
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
            nufft: (lattice.vectors().len() >= NUFFT_VECTORS).then(|| Nufft::new(&lattice)),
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
    fn add(&mut self, positions: &[Vec2], velocities: &[Vec2]) -> Result<(), Error> {
        crate::pairs::check_snapshot(positions, velocities)?;
        let n = positions.len();
        if let Some(nu) = &mut self.nufft {
            nu.power(&self.domain, positions, velocities, &mut self.per_vector);
            let inv_n = 1.0 / n as f64;
            for g in &mut self.per_vector {
                *g *= inv_n;
            }
            self.snapshots
                .push(self.lattice.radial_average(&self.per_vector));
            return Ok(());
        }
        let idx = self.lattice.indices();
        let mmax = idx.iter().map(|i| i[0].abs()).max().unwrap_or(0) as usize;
        let nmax = idx.iter().map(|i| i[1]).max().unwrap_or(0) as usize;
        self.sums.fill([0.0; 4]);
        let (lx, ly) = (self.domain.lx(), self.domain.ly());
        let (wm, wn) = (2 * mmax + 1, nmax + 1);
        // Blocks of BLOCK cells (see BLOCK).
        let w = &mut self.work;
        w.xre.resize(wm * BLOCK, 0.0);
        w.xim.resize(wm * BLOCK, 0.0);
        for buf in [&mut w.txr, &mut w.txi, &mut w.tyr, &mut w.tyi] {
            buf.resize(wn * BLOCK, 0.0);
        }
        for start in (0..n).step_by(BLOCK) {
            let end = (start + BLOCK).min(n);
            let cells = (&positions[start..end], &velocities[start..end]);
            w.fill(cells, [lx, ly], mmax, wn);
            w.add_sums(&mut self.sums, idx, mmax);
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

impl crate::TrajectoryObservable for VelocityStructure {
    fn accumulate(&mut self, snapshot: &crate::Snapshot<'_>) -> Result<(), Error> {
        self.add(snapshot.positions, snapshot.velocities)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The gridded transform against the direct recurrence sum, per lattice vector.
    #[test]
    fn nufft_equals_the_direct_sum() {
        let mut s = 0x9e37_79b9_7f4a_7c15_u64;
        let mut u = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for (lx, ly, n, q) in [
            (100.0, 100.0, 3183, std::f64::consts::PI),
            (37.0, 61.0, 500, 2.5),
        ] {
            let b = PeriodicBox::new(lx, ly).unwrap();
            // Unwrapped positions (some outside the box) and correlated-looking velocities.
            let pos: Vec<Vec2> = (0..n)
                .map(|_| Vec2::new(u() * lx * 1.3 - 0.1 * lx, u() * ly))
                .collect();
            let vel: Vec<Vec2> = pos
                .iter()
                .map(|p| Vec2::new((0.3 * p.y).sin() + u() - 0.5, u() - 0.5))
                .collect();
            let mut fast = VelocityStructure::new(b, q).unwrap();
            assert!(fast.nufft.is_some());
            let mut direct = fast.clone();
            direct.nufft = None;
            fast.add(&pos, &vel).unwrap();
            let per_fast = fast.per_vector.clone();
            direct.add(&pos, &vel).unwrap();
            let scale = direct.per_vector.iter().cloned().fold(0.0, f64::max);
            let worst = per_fast
                .iter()
                .zip(&direct.per_vector)
                .map(|(a, b)| (a - b).abs() / scale)
                .fold(0.0, f64::max);
            // Designed for 1e-14; measured 4e-16 and 1e-15.
            assert!(
                worst < 1e-13,
                "{lx}×{ly}: worst relative difference {worst:e}"
            );
        }
    }
}
