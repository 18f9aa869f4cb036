//! Velocity fields on a regular grid (PIV frames, or a simulation sampled on a grid): `G(q)` by 2-D
//! FFT, `C_vv(r)` by zero-padded FFT with masks, the masked velocity autocorrelation, and a
//! generator of Gaussian fields with a prescribed `G(q)`.
//!
//! Grid point `(ix, iy)` sits at `origin + (ix·dx, iy·dy)`; vectors are stored row-major
//! (`k = iy·nx + ix`). A missing or non-finite vector is *masked*: left out of every sum and of
//! every normalisation (never counted as zero velocity).

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;
use swirl_geometry::{PeriodicBox, Vec2};

use crate::{Error, TimeCorrelation};

mod spectra;
mod synthetic;
pub use spectra::{GridCorrelation, GridStructure};
pub use synthetic::synthetic_field;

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

/// The lattice indices `(m, n)` of [`FieldSeries::slowest_mode_autocorrelation`]'s wave
/// vectors: `0 < m² + n² ≤ 5`, one of each `±q` (enough vectors that the correlation time of
/// their mean is not one mode's noise).
pub const SLOWEST_MODES: [(i32, i32); 10] = [
    (1, 0),
    (0, 1),
    (1, 1),
    (1, -1),
    (2, 0),
    (0, 2),
    (1, 2),
    (1, -2),
    (2, 1),
    (2, -1),
];

impl FieldSeries {
    /// The normalised time autocorrelation of the field's slowest resolved modes, for lags
    /// `0 … max_lag` frames: the amplitudes `a_q(t) = Σ_k e^{−iq·r_k} v_k(t)` over the present
    /// grid points at the field of view's ten lowest wave vectors ([`SLOWEST_MODES`], one of
    /// each `±q`), `q = (m 2π/(nx Δx), n 2π/(ny Δy))` with `0 < m² + n² ≤ 5`, and
    /// `ρ(l) = Re Σ_q Σ_t a_q(t + l)·a_q*(t) / Re Σ_q Σ_t |a_q(t)|²`
    /// over every origin `t < T − l` (`ρ(0) = 1`). The whole field's autocorrelation decays
    /// with its many fast modes; these decay as slowly as any mode the field of view holds.
    pub fn slowest_mode_autocorrelation(&self, max_lag: usize) -> Result<Vec<f64>, Error> {
        let t = self.frames.len();
        if max_lag >= t {
            return Err(Error::NotEnoughData {
                what: "frames (the longest lag must leave an origin)",
                have: t,
                need: max_lag + 1,
            });
        }
        let first = &self.frames[0];
        let (nx, ny) = first.shape();
        let [dx, dy] = first.spacing();
        let tau = std::f64::consts::TAU;
        let (qx, qy) = (tau / (nx as f64 * dx), tau / (ny as f64 * dy));
        let waves: Vec<Vec2> = SLOWEST_MODES
            .iter()
            .map(|&(m, n)| Vec2::new(m as f64 * qx, n as f64 * qy))
            .collect();
        let positions = first.positions();
        // Per frame and wave vector: a_q = Σ_k (cos, −sin)(q·r_k) v_k, as (Re, Im) of each
        // velocity component.
        let amplitudes: Vec<Vec<[f64; 4]>> = self
            .frames
            .iter()
            .map(|f| {
                waves
                    .iter()
                    .map(|q| {
                        let mut a = [0.0; 4];
                        for (k, (r, v)) in positions.iter().zip(f.velocity()).enumerate() {
                            if !f.is_valid(k) {
                                continue;
                            }
                            let (s, c) = q.dot(r).sin_cos();
                            a[0] += c * v.x;
                            a[1] -= s * v.x;
                            a[2] += c * v.y;
                            a[3] -= s * v.y;
                        }
                        a
                    })
                    .collect()
            })
            .collect();
        let dot = |a: &[f64; 4], b: &[f64; 4]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let value = |l: usize| -> f64 {
            (0..t - l)
                .map(|t0| {
                    (0..waves.len())
                        .map(|w| dot(&amplitudes[t0][w], &amplitudes[t0 + l][w]))
                        .sum::<f64>()
                })
                .sum::<f64>()
                / (t - l) as f64
        };
        let zero = value(0);
        if zero.is_nan() || zero <= 0.0 {
            return Err(Error::NotEnoughData {
                what: "moving grid points (the slowest modes carry no velocity)",
                have: 0,
                need: 1,
            });
        }
        Ok((0..=max_lag).map(|l| value(l) / zero).collect())
    }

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
