//! Velocity fields on a regular grid (PIV frames, or a simulation sampled on a grid): `G(q)` by 2-D
//! FFT, `C_vv(r)` by zero-padded FFT with masks, the masked velocity autocorrelation, and a
//! generator of Gaussian fields with a prescribed `G(q)`.
//!
//! Grid point `(ix, iy)` sits at `origin + (ix·dx, iy·dy)`; vectors are stored row-major
//! (`k = iy·nx + ix`). A missing or non-finite vector is *masked*: left out of every sum and of
//! every normalisation (never counted as zero velocity).

use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;
use swirl_geometry::{PeriodicBox, QLattice, Vec2};

use crate::pairs::BinnedSeries;
use crate::{Error, RadialResult, ShellResult, TimeCorrelation};

/// One velocity field on an `nx × ny` grid of spacing `(dx, dy)` (length units).
#[derive(Debug, Clone, PartialEq)]
pub struct VelocityField {
    nx: usize,
    ny: usize,
    spacing: [f64; 2],
    origin: Vec2,
    velocity: Vec<Vec2>,
}

impl VelocityField {
    /// A field from its row-major vectors (NaN for a missing vector). Needs `nx, ny ≥ 1`, finite
    /// positive spacings, `nx·ny` vectors and at least one of them finite.
    pub fn new(
        nx: usize,
        ny: usize,
        spacing: [f64; 2],
        origin: Vec2,
        velocity: Vec<Vec2>,
    ) -> Result<Self, Error> {
        if nx == 0 || ny == 0 {
            return Err(Error::NotEnoughData {
                what: "grid points along each axis",
                have: nx.min(ny),
                need: 1,
            });
        }
        for s in spacing {
            if !(s.is_finite() && s > 0.0) {
                return Err(Error::InvalidParameter {
                    name: "grid spacing",
                    value: s,
                    expected: "finite and positive",
                });
            }
        }
        if !(origin.x.is_finite() && origin.y.is_finite()) {
            return Err(Error::NonFinite {
                what: "grid origin",
                index: 0,
            });
        }
        if velocity.len() != nx * ny {
            return Err(Error::LengthMismatch {
                what: "grid vectors",
                expected: nx * ny,
                got: velocity.len(),
            });
        }
        let f = Self {
            nx,
            ny,
            spacing,
            origin,
            velocity,
        };
        if f.valid_count() == 0 {
            return Err(Error::NotEnoughData {
                what: "valid (finite) vectors in the field",
                have: 0,
                need: 1,
            });
        }
        Ok(f)
    }

    /// Grid size `(nx, ny)`.
    pub fn shape(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// Grid spacing `(dx, dy)`.
    pub fn spacing(&self) -> [f64; 2] {
        self.spacing
    }

    /// Position of grid point `(0, 0)`.
    pub fn origin(&self) -> Vec2 {
        self.origin
    }

    /// Row-major vectors (non-finite where masked).
    pub fn velocity(&self) -> &[Vec2] {
        &self.velocity
    }

    /// Whether vector `k` is present (finite).
    #[inline]
    pub fn is_valid(&self, k: usize) -> bool {
        let v = self.velocity[k];
        v.x.is_finite() && v.y.is_finite()
    }

    /// Number of present vectors.
    pub fn valid_count(&self) -> usize {
        (0..self.velocity.len())
            .filter(|&k| self.is_valid(k))
            .count()
    }

    /// Number of masked vectors.
    pub fn masked_count(&self) -> usize {
        self.velocity.len() - self.valid_count()
    }

    /// Grid point positions, row-major.
    pub fn positions(&self) -> Vec<Vec2> {
        (0..self.ny)
            .flat_map(|iy| {
                (0..self.nx).map(move |ix| {
                    self.origin
                        + Vec2::new(ix as f64 * self.spacing[0], iy as f64 * self.spacing[1])
                })
            })
            .collect()
    }

    /// Spatial mean square velocity over the present vectors.
    pub fn mean_square(&self) -> f64 {
        let (s, c) = (0..self.velocity.len())
            .filter(|&k| self.is_valid(k))
            .fold((0.0, 0usize), |(s, c), k| {
                (s + self.velocity[k].norm_squared(), c + 1)
            });
        s / c as f64
    }

    /// The periodic box the grid spans, `(nx·dx) × (ny·dy)`: the lattice of its Fourier modes.
    pub fn periodic_box(&self) -> Result<PeriodicBox, Error> {
        Ok(PeriodicBox::new(
            self.nx as f64 * self.spacing[0],
            self.ny as f64 * self.spacing[1],
        )?)
    }

    fn same_grid(&self, other: &VelocityField) -> bool {
        self.nx == other.nx && self.ny == other.ny && self.spacing == other.spacing
    }
}

/// An error unless `frame` is on the grid `(nx, ny, spacing)` of the first frame.
fn same_grid(template: (usize, usize, [f64; 2]), frame: &VelocityField) -> Result<(), Error> {
    let (nx, ny, spacing) = template;
    if frame.nx != nx || frame.ny != ny || frame.spacing != spacing {
        return Err(Error::LengthMismatch {
            what: "grid points of the frame (grid differs from the first frame's)",
            expected: nx * ny,
            got: frame.nx * frame.ny,
        });
    }
    Ok(())
}

/// 2-D FFT of row-major `nx × ny` data in place (forward: `Σ_k x_k e^{−2πi(m ix/nx + n iy/ny)}`).
struct Fft2 {
    nx: usize,
    ny: usize,
    row: Arc<dyn Fft<f64>>,
    col: Arc<dyn Fft<f64>>,
    row_inv: Arc<dyn Fft<f64>>,
    col_inv: Arc<dyn Fft<f64>>,
    column: Vec<Complex64>,
}

impl std::fmt::Debug for Fft2 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Fft2({} × {})", self.nx, self.ny)
    }
}

impl Clone for Fft2 {
    fn clone(&self) -> Self {
        Self::new(self.nx, self.ny)
    }
}

impl Fft2 {
    fn new(nx: usize, ny: usize) -> Self {
        let mut p = FftPlanner::new();
        Self {
            nx,
            ny,
            row: p.plan_fft_forward(nx),
            col: p.plan_fft_forward(ny),
            row_inv: p.plan_fft_inverse(nx),
            col_inv: p.plan_fft_inverse(ny),
            column: vec![Complex64::new(0.0, 0.0); ny],
        }
    }

    fn run(&mut self, data: &mut [Complex64], inverse: bool) {
        let (row, col) = if inverse {
            (&self.row_inv, &self.col_inv)
        } else {
            (&self.row, &self.col)
        };
        row.process(data);
        for ix in 0..self.nx {
            for iy in 0..self.ny {
                self.column[iy] = data[iy * self.nx + ix];
            }
            col.process(&mut self.column);
            for iy in 0..self.ny {
                data[iy * self.nx + ix] = self.column[iy];
            }
        }
    }
}

/// `G(q)` of gridded fields by 2-D FFT: `v(q) = N_v^{-1/2} Σ_k e^{iq·r_k} v_k` over the `N_v`
/// present vectors, on the lattice of the box the grid spans, radially averaged like
/// [`crate::VelocityStructure`] (and equal to it fed the grid points as cells). With
/// `normalise`, every frame is first divided by its spatial rms speed (physics §6), so that
/// uncorrelated vectors give `G = 1`.
#[derive(Debug, Clone)]
pub struct GridStructure {
    template: (usize, usize, [f64; 2]),
    lattice: QLattice,
    normalise: bool,
    fft: Fft2,
    bufs: [Vec<Complex64>; 2],
    per_vector: Vec<f64>,
    snapshots: Vec<Vec<f64>>,
    masked: usize,
}

impl GridStructure {
    /// For frames shaped like `like`, all lattice vectors with `|q| ≤ q_max` (1/length), which may
    /// not exceed the grid's Nyquist wave number `π/max(dx, dy)`.
    pub fn new(like: &VelocityField, q_max: f64, normalise: bool) -> Result<Self, Error> {
        let nyquist = std::f64::consts::PI / like.spacing[0].max(like.spacing[1]);
        if q_max > nyquist * (1.0 + 1e-12) {
            return Err(Error::InvalidParameter {
                name: "q_max",
                value: q_max,
                expected: "at most the grid's Nyquist wave number π/max(dx, dy)",
            });
        }
        let lattice = QLattice::new(&like.periodic_box()?, q_max)?;
        let n = like.nx * like.ny;
        Ok(Self {
            template: (like.nx, like.ny, like.spacing),
            per_vector: vec![0.0; lattice.vectors().len()],
            lattice,
            normalise,
            fft: Fft2::new(like.nx, like.ny),
            bufs: [
                vec![Complex64::new(0.0, 0.0); n],
                vec![Complex64::new(0.0, 0.0); n],
            ],
            snapshots: Vec::new(),
            masked: 0,
        })
    }

    /// The q-lattice used.
    pub fn lattice(&self) -> &QLattice {
        &self.lattice
    }

    /// Masked vectors seen so far, over all frames.
    pub fn masked(&self) -> usize {
        self.masked
    }

    /// Adds one frame (same grid as the template).
    pub fn accumulate(&mut self, frame: &VelocityField) -> Result<(), Error> {
        let (nx, ny, _) = self.template;
        same_grid(self.template, frame)?;
        let valid = frame.valid_count();
        self.masked += frame.velocity.len() - valid;
        let scale = if self.normalise {
            1.0 / frame.mean_square().sqrt()
        } else {
            1.0
        };
        if !scale.is_finite() {
            return Err(Error::NotEnoughData {
                what: "moving vectors in the frame (its rms speed is zero)",
                have: 0,
                need: 1,
            });
        }
        for (k, v) in frame.velocity.iter().enumerate() {
            let (x, y) = if frame.is_valid(k) {
                (v.x * scale, v.y * scale)
            } else {
                (0.0, 0.0)
            };
            self.bufs[0][k] = Complex64::new(x, 0.0);
            self.bufs[1][k] = Complex64::new(y, 0.0);
        }
        for b in &mut self.bufs {
            self.fft.run(b, false);
        }
        let inv = 1.0 / valid as f64;
        for (g, &[m, n]) in self.per_vector.iter_mut().zip(self.lattice.indices()) {
            // |Σ e^{+iq·r} v|² = |Σ e^{−iq·r} v|² at −q for real v, and the origin offset is a
            // phase: the FFT bin (−m, −n) mod (nx, ny) gives |v(q)|².
            let k = (-n).rem_euclid(ny as i32) as usize * nx + (-m).rem_euclid(nx as i32) as usize;
            *g = inv * (self.bufs[0][k].norm_sqr() + self.bufs[1][k].norm_sqr());
        }
        self.snapshots
            .push(self.lattice.radial_average(&self.per_vector));
        Ok(())
    }

    /// Mean over frames per shell, standard errors from `blocks` blocks of consecutive frames.
    pub fn result(&self, blocks: usize) -> Result<ShellResult, Error> {
        crate::structure::shell_result(&self.lattice, &self.snapshots, blocks)
    }

    /// The jackknife's samples: for each of the `blocks` blocks of consecutive frames (the
    /// blocks of [`GridStructure::result`], trailing frames dropped), the per-shell mean over
    /// the other blocks. A fit repeated on each gives its spread over blocks.
    pub fn leave_one_block_out(&self, blocks: usize) -> Result<Vec<Vec<f64>>, Error> {
        crate::structure::leave_one_block_out_means(&self.snapshots, blocks)
    }
}

/// `C_vv(r)` of gridded fields: for every lag `Δ ≠ 0`, `Σ_k m_k m_{k+Δ} v_k·v_{k+Δ}` and the number
/// of such pairs, both from zero-padded FFTs (the field is not taken as periodic, and masked
/// vectors drop out of both), binned by `|Δ|` in shells of `bin_width` up to `r_max`. Each frame
/// is also normalised by its own `⟨|v|²⟩` ([`RadialResult::normalised`]).
#[derive(Debug, Clone)]
pub struct GridCorrelation {
    template: (usize, usize, [f64; 2]),
    bin_width: f64,
    bins: usize,
    /// Bin of each padded lag (`usize::MAX`: outside `r_max`, or `Δ = 0`).
    bin_of: Vec<usize>,
    fft: Fft2,
    bufs: [Vec<Complex64>; 3],
    series: BinnedSeries,
}

impl GridCorrelation {
    /// For frames shaped like `like`, bins of width `bin_width` up to `r_max` (length).
    pub fn new(like: &VelocityField, r_max: f64, bin_width: f64) -> Result<Self, Error> {
        let bins = crate::pairs::check_bins(r_max, bin_width)?;
        let (nx, ny) = (like.nx, like.ny);
        let (px, py) = (2 * nx, 2 * ny);
        let mut bin_of = vec![usize::MAX; px * py];
        for jy in 0..py {
            for jx in 0..px {
                // Padded index j ↔ lag j (j < n) or j − 2n (j ≥ n); |lag| < n always.
                let lx = if jx < nx {
                    jx as f64
                } else {
                    jx as f64 - px as f64
                };
                let ly = if jy < ny {
                    jy as f64
                } else {
                    jy as f64 - py as f64
                };
                let r = (lx * like.spacing[0]).hypot(ly * like.spacing[1]);
                if r > 0.0 && r < r_max {
                    bin_of[jy * px + jx] = ((r / bin_width) as usize).min(bins - 1);
                }
            }
        }
        Ok(Self {
            template: (nx, ny, like.spacing),
            bin_width,
            bins,
            bin_of,
            fft: Fft2::new(px, py),
            bufs: std::array::from_fn(|_| vec![Complex64::new(0.0, 0.0); px * py]),
            series: BinnedSeries::default(),
        })
    }

    /// Bin centres.
    pub fn centres(&self) -> Vec<f64> {
        (0..self.bins)
            .map(|k| (k as f64 + 0.5) * self.bin_width)
            .collect()
    }

    /// Adds one frame.
    pub fn accumulate(&mut self, frame: &VelocityField) -> Result<(), Error> {
        let (nx, ny, _) = self.template;
        same_grid(self.template, frame)?;
        let px = 2 * nx;
        for b in &mut self.bufs {
            b.fill(Complex64::new(0.0, 0.0));
        }
        for iy in 0..ny {
            for ix in 0..nx {
                let k = iy * nx + ix;
                if frame.is_valid(k) {
                    let v = frame.velocity[k];
                    let j = iy * px + ix;
                    self.bufs[0][j] = Complex64::new(v.x, 0.0);
                    self.bufs[1][j] = Complex64::new(v.y, 0.0);
                    self.bufs[2][j] = Complex64::new(1.0, 0.0);
                }
            }
        }
        for b in &mut self.bufs {
            self.fft.run(b, false);
            for z in b.iter_mut() {
                *z = Complex64::new(z.norm_sqr(), 0.0);
            }
            self.fft.run(b, true);
        }
        let norm = 1.0 / self.bufs[0].len() as f64;
        let mut sums = vec![0.0; self.bins];
        let mut counts = vec![0.0; self.bins];
        for (j, &b) in self.bin_of.iter().enumerate() {
            if b == usize::MAX {
                continue;
            }
            // Pair counts are integers: round away the FFT's rounding.
            let c = (self.bufs[2][j].re * norm).round();
            if c > 0.0 {
                sums[b] += (self.bufs[0][j].re + self.bufs[1][j].re) * norm;
                counts[b] += c;
            }
        }
        // The transform counts each pair both ways: halve sums and counts (exact, a power of
        // two) so the counts are of unordered pairs, as the particle estimator's are.
        let half = |v: Vec<f64>| v.into_iter().map(|x| 0.5 * x).collect();
        self.series
            .push(half(sums), half(counts), frame.mean_square());
        Ok(())
    }

    /// Mean and standard error per bin from `blocks` blocks of consecutive frames.
    pub fn result(&self, blocks: usize) -> Result<RadialResult, Error> {
        self.series.result(&self.centres(), blocks)
    }

    /// `value(|lx|, |ly|)` averaged over each bin's lags `Δ = (lx Δx, ly Δy)` (every sign), each
    /// weighted by its number of pairs in an unmasked frame, `(nx − |lx|)(ny − |ly|)`: a model's
    /// covariance in the bins of [`GridCorrelation::result`]; NaN for a bin without lags.
    pub fn bin_lags(&self, value: impl Fn(usize, usize) -> f64) -> Vec<f64> {
        let (nx, ny, _) = self.template;
        let (px, py) = (2 * nx, 2 * ny);
        let (mut sums, mut weights) = (vec![0.0; self.bins], vec![0.0; self.bins]);
        for jy in 0..py {
            for jx in 0..px {
                let b = self.bin_of[jy * px + jx];
                if b == usize::MAX {
                    continue;
                }
                // Padded index j ↔ lag j (j < n) or j − 2n, as in `new`.
                let lx = if jx < nx { jx } else { px - jx };
                let ly = if jy < ny { jy } else { py - jy };
                let w = ((nx - lx) * (ny - ly)) as f64;
                sums[b] += w * value(lx, ly);
                weights[b] += w;
            }
        }
        sums.iter()
            .zip(&weights)
            .map(|(s, w)| if *w > 0.0 { s / w } else { f64::NAN })
            .collect()
    }
}

/// A time series of velocity fields on one grid, `frame_interval` (time units) apart.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldSeries {
    frames: Vec<VelocityField>,
    frame_interval: f64,
}

impl FieldSeries {
    /// Frames (at least one, all on the same grid) `frame_interval > 0` apart.
    pub fn new(frames: Vec<VelocityField>, frame_interval: f64) -> Result<Self, Error> {
        let Some(first) = frames.first() else {
            return Err(Error::NotEnoughData {
                what: "frames",
                have: 0,
                need: 1,
            });
        };
        if !(frame_interval.is_finite() && frame_interval > 0.0) {
            return Err(Error::InvalidParameter {
                name: "frame interval",
                value: frame_interval,
                expected: "finite and positive",
            });
        }
        if let Some(k) = frames.iter().position(|f| !f.same_grid(first)) {
            return Err(Error::LengthMismatch {
                what: "grid points of a frame (frames must share one grid)",
                expected: first.nx * first.ny,
                got: frames[k].nx * frames[k].ny,
            });
        }
        Ok(Self {
            frames,
            frame_interval,
        })
    }

    /// The frames.
    pub fn frames(&self) -> &[VelocityField] {
        &self.frames
    }

    /// Time between frames.
    pub fn frame_interval(&self) -> f64 {
        self.frame_interval
    }

    /// Masked vectors over all frames.
    pub fn masked_count(&self) -> usize {
        self.frames.iter().map(VelocityField::masked_count).sum()
    }

    /// `⟨v(t)·v(0)⟩` for lags `0 … max_lag` frames, averaged over all (grid point, time origin)
    /// pairs whose two vectors are present (masked vectors left out). The standard error comes
    /// from `blocks` blocks of consecutive time origins, as for cells (see [`crate::Lags`]): the
    /// origins are cut into blocks of `W = ⌈T/B⌉`, each block's mean is taken over its pairs, and
    /// `SE² = B'/(B' − 1) Σ_b w_b² (x_b − x̄)²` with `w_b` the block's share of the pairs. The
    /// whole field of a block is one sample, so neither the overlap of PIV windows nor the
    /// correlation of neighbouring vectors or successive frames is counted as independent
    /// (honest when a block is longer than the correlation time and the lag). The largest lag
    /// must leave two blocks: `T > max_lag + W`.
    pub fn velocity_autocorrelation(
        &self,
        max_lag: usize,
        blocks: usize,
    ) -> Result<TimeCorrelation, Error> {
        let t = self.frames.len();
        let width = self.origin_width(max_lag, blocks)?;
        let lags = max_lag + 1;
        let (sums, counts) = self.origin_block_sums(lags, width);
        let (value, standard_error, used) = counted_block_means(&sums, &counts, lags)?;
        Ok(TimeCorrelation {
            lag: (0..=max_lag)
                .map(|l| l as f64 * self.frame_interval)
                .collect(),
            value,
            standard_error,
            blocks: used,
            origins: (0..=max_lag).map(|l| t - l).collect(),
            cells: self.frames[0].velocity.len(),
        })
    }
}

impl FieldSeries {
    /// The width `⌈T/B⌉` of the blocks of time origins, when the largest lag leaves two blocks.
    fn origin_width(&self, max_lag: usize, blocks: usize) -> Result<usize, Error> {
        let t = self.frames.len();
        let width = t.div_ceil(blocks.max(1)).max(1);
        if blocks < 2 || t <= max_lag + width {
            return Err(Error::NotEnoughData {
                what: "frames: the largest lag must leave two blocks of time origins \
                       (frames > max_lag + ⌈frames/blocks⌉, blocks ≥ 2; lower max_lag or blocks)",
                have: t,
                need: max_lag + width + 1,
            });
        }
        Ok(width)
    }

    /// Per block of `width` time origins and lag `< lags` (`[b * lags + l]`): the sum of
    /// `v(t0)·v(t0 + l)` over the block's present pairs, and their number.
    fn origin_block_sums(&self, lags: usize, width: usize) -> (Vec<f64>, Vec<usize>) {
        let t = self.frames.len();
        let nb = t.div_ceil(width);
        let mut sums = vec![0.0; nb * lags];
        let mut counts = vec![0usize; nb * lags];
        for t0 in 0..t {
            let row = t0 / width * lags;
            let a = &self.frames[t0];
            for l in 0..lags.min(t - t0) {
                let b = &self.frames[t0 + l];
                let (mut s, mut c) = (0.0, 0usize);
                for (k, (va, vb)) in a.velocity.iter().zip(&b.velocity).enumerate() {
                    if a.is_valid(k) && b.is_valid(k) {
                        s += va.dot(vb);
                        c += 1;
                    }
                }
                sums[row + l] += s;
                counts[row + l] += c;
            }
        }
        (sums, counts)
    }

    /// The jackknife's samples of [`FieldSeries::velocity_autocorrelation`]: for each block of
    /// time origins (the same blocks), the autocorrelation over the pairs of the other blocks.
    pub fn autocorrelation_leave_one_block_out(
        &self,
        max_lag: usize,
        blocks: usize,
    ) -> Result<Vec<Vec<f64>>, Error> {
        let width = self.origin_width(max_lag, blocks)?;
        let lags = max_lag + 1;
        let (sums, counts) = self.origin_block_sums(lags, width);
        let nb = sums.len() / lags;
        let totals: Vec<(f64, usize)> = (0..lags)
            .map(|l| {
                (0..nb).fold((0.0, 0), |(s, c), b| {
                    (s + sums[b * lags + l], c + counts[b * lags + l])
                })
            })
            .collect();
        (0..nb)
            .map(|b| {
                (0..lags)
                    .map(|l| {
                        let (s, c) = totals[l];
                        let (s, c) = (s - sums[b * lags + l], c - counts[b * lags + l]);
                        if c == 0 {
                            return Err(Error::NotEnoughData {
                                what: "vector pairs outside one block at this lag",
                                have: 0,
                                need: 1,
                            });
                        }
                        Ok(s / c as f64)
                    })
                    .collect()
            })
            .collect()
    }
}

/// Per lag: mean, standard error, blocks holding pairs.
type BlockMeans = (Vec<f64>, Vec<f64>, Vec<usize>);

/// Means and block standard errors at each lag from per-block sums and pair counts
/// (`[b * lags + l]`): `x̄ = Σ s_b / Σ n_b`, `SE² = B'/(B' − 1) Σ_b (n_b/n)² (s_b/n_b − x̄)²` over
/// the `B'` blocks holding pairs; and `B'`.
fn counted_block_means(sums: &[f64], counts: &[usize], lags: usize) -> Result<BlockMeans, Error> {
    let nb = sums.len() / lags;
    let (mut value, mut se, mut used) = (Vec::new(), Vec::new(), Vec::new());
    for l in 0..lags {
        let per_block = (0..nb).map(|b| (sums[b * lags + l], counts[b * lags + l] as f64));
        let Some((m, e, k)) = ratio_block_mean(per_block) else {
            return Err(Error::NotEnoughData {
                what: "blocks of time origins with vector pairs at this lag",
                have: (0..nb).filter(|&b| counts[b * lags + l] > 0).count(),
                need: 2,
            });
        };
        value.push(m);
        se.push(e);
        used.push(k);
    }
    Ok((value, se, used))
}

/// One lag's ratio estimate from per-block sums and counts `(s_b, n_b)`: `x̄ = Σ s_b / Σ n_b`
/// and `SE² = B'/(B' − 1) Σ_b (n_b/n)² (s_b/n_b − x̄)²` over the `B'` blocks with `n_b > 0`,
/// with `B'`; `None` when fewer than two blocks hold pairs.
pub(crate) fn ratio_block_mean(
    per_block: impl Iterator<Item = (f64, f64)>,
) -> Option<(f64, f64, usize)> {
    let full: Vec<(f64, f64)> = per_block.filter(|&(_, n)| n > 0.0).collect();
    if full.len() < 2 {
        return None;
    }
    let n: f64 = full.iter().map(|p| p.1).sum();
    let mean = full.iter().map(|p| p.0).sum::<f64>() / n;
    let var: f64 = full
        .iter()
        .map(|&(s, nb)| (nb / n * (s / nb - mean)).powi(2))
        .sum();
    let k = full.len() as f64;
    Some((mean, (var * k / (k - 1.0)).sqrt(), full.len()))
}

/// A Gaussian random velocity field on a periodic `nx × ny` grid of spacing `(dx, dy)` whose
/// longitudinal and transverse parts have the prescribed spectra: with `v(q) = a_L q̂ + a_T q̂⊥`,
/// `⟨|a_L(q)|²⟩ = g_long(|q|)` and `⟨|a_T(q)|²⟩ = g_trans(|q|)`, so `G(q) = g_long + g_trans`
/// (the `N^{-1/2}` convention of physics §4; velocity² units). The `q = 0` mode is zero (no
/// mean flow), and so are the Nyquist lines `m = nx/2`, `n = ny/2` of an even grid (each is its
/// own mirror image, so it has no consistent direction `q̂`). Its exact correlation is
/// `C_vv(Δ) = N⁻¹ Σ_q G(q) cos(q·Δ)` over the other modes. Seeded with
/// `rand_pcg`: the same seed gives the same field.
pub fn synthetic_field(
    nx: usize,
    ny: usize,
    spacing: [f64; 2],
    g_long: impl Fn(f64) -> f64,
    g_trans: impl Fn(f64) -> f64,
    seed: u64,
) -> Result<VelocityField, Error> {
    // Validates the grid (with a placeholder field).
    VelocityField::new(nx, ny, spacing, Vec2::zeros(), vec![Vec2::zeros(); nx * ny])?;
    let mut rng = Pcg64::seed_from_u64(seed);
    let n = nx * ny;
    let mut wx: Vec<Complex64> = (0..n)
        .map(|_| Complex64::new(StandardNormal.sample(&mut rng), 0.0))
        .collect();
    let mut wy: Vec<Complex64> = (0..n)
        .map(|_| Complex64::new(StandardNormal.sample(&mut rng), 0.0))
        .collect();
    let mut fft = Fft2::new(nx, ny);
    fft.run(&mut wx, false);
    fft.run(&mut wy, false);
    let tau = std::f64::consts::TAU;
    let (lx, ly) = (nx as f64 * spacing[0], ny as f64 * spacing[1]);
    for iy in 0..ny {
        for ix in 0..nx {
            let k = iy * nx + ix;
            // Signed indices, so that q(−k) = −q(k); the Nyquist bin maps to itself.
            let m = if 2 * ix > nx {
                ix as f64 - nx as f64
            } else {
                ix as f64
            };
            let nn = if 2 * iy > ny {
                iy as f64 - ny as f64
            } else {
                iy as f64
            };
            let q = Vec2::new(tau * m / lx, tau * nn / ly);
            let qn = q.norm();
            // The Nyquist lines of an even grid are their own mirror images: no consistent q̂.
            let nyquist =
                (nx.is_multiple_of(2) && 2 * ix == nx) || (ny.is_multiple_of(2) && 2 * iy == ny);
            if qn == 0.0 || nyquist {
                wx[k] = Complex64::new(0.0, 0.0);
                wy[k] = Complex64::new(0.0, 0.0);
                continue;
            }
            let (gl, gt) = (g_long(qn), g_trans(qn));
            if !(gl.is_finite() && gl >= 0.0 && gt.is_finite() && gt >= 0.0) {
                return Err(Error::InvalidParameter {
                    name: "prescribed spectrum",
                    value: if gl.is_finite() && gl >= 0.0 { gt } else { gl },
                    expected: "finite and ≥ 0 at every grid wave number",
                });
            }
            let u = q / qn;
            // White noise has ⟨|w(q)|²⟩ = N per component in the unnormalised FFT.
            let a_l = (wx[k] * u.x + wy[k] * u.y) * gl.sqrt();
            let a_t = (-wx[k] * u.y + wy[k] * u.x) * gt.sqrt();
            wx[k] = a_l * u.x - a_t * u.y;
            wy[k] = a_l * u.y + a_t * u.x;
        }
    }
    fft.run(&mut wx, true);
    fft.run(&mut wy, true);
    // v_k = N^{-1} Σ_q e^{iq·r} ṽ(q) with ⟨|ṽ|²⟩ = N G: then ⟨|N^{-1/2} Σ_k e^{−iq·r} v_k|²⟩ = G.
    let inv = 1.0 / n as f64;
    let velocity = wx
        .iter()
        .zip(&wy)
        .map(|(x, y)| Vec2::new(x.re * inv, y.re * inv))
        .collect();
    VelocityField::new(nx, ny, spacing, Vec2::zeros(), velocity)
}
