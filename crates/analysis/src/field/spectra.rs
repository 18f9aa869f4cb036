//! `G(q)` and `C_vv(r)` of gridded fields by FFT: [`GridStructure`] and [`GridCorrelation`].

use rustfft::num_complex::Complex64;
use swirl_geometry::QLattice;

use super::{Fft2, VelocityField, same_grid};
use crate::pairs::BinnedSeries;
use crate::{Error, RadialResult, ShellResult};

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
