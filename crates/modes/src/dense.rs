//! The dense path: full eigendecomposition of the Hessian with faer.

use faer::{Mat, Side};
use swirl_geometry::details::Phases;
use swirl_geometry::{PeriodicBox, QLattice, Vec2};
use swirl_models::BlockHessian;

use crate::chain::{ChainWeight, Scheme};
use crate::{Drive, Error, velocity_variance};

/// Eigenvalues `λ_ν` (ascending, force/length) and orthonormal eigenvectors `ξ_ν` of a Hessian.
/// Eigenvalues with `|λ| ≤ 1e-9 λ_max` count as zero modes (the two translations of a periodic
/// system, two per rattler); any eigenvalue below `−1e-9 λ_max` is refused ([`Error::Unstable`]).
pub struct DenseModes {
    eigenvalues: Vec<f64>,
    vectors: Mat<f64>,
    zero_modes: usize,
    /// `1e-9 λ_max`: eigenvalues at or below it in magnitude are zero modes.
    zero_tolerance: f64,
}

impl DenseModes {
    /// Diagonalises `h` (faer `self_adjoint_eigen`, sequential: faer is built without rayon; O((2N)³)).
    pub fn new(h: &BlockHessian) -> Result<Self, Error> {
        let m = 2 * h.cells();
        let dense = h.to_dense();
        let a = Mat::from_fn(m, m, |i, j| dense[i * m + j]);
        let evd = a
            .self_adjoint_eigen(Side::Lower)
            .map_err(|e| Error::LinearAlgebra(format!("eigendecomposition failed: {e:?}")))?;
        let eigenvalues: Vec<f64> = (0..m).map(|k| evd.S()[k]).collect();
        let vectors = evd.U().to_owned();
        let scale = eigenvalues.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
        let tol = 1e-9 * scale;
        let negative: Vec<f64> = eigenvalues.iter().cloned().filter(|&l| l < -tol).collect();
        if !negative.is_empty() {
            return Err(Error::Unstable {
                count: negative.len(),
                most_negative: negative[0],
            });
        }
        let zero_modes = eigenvalues.iter().filter(|l| l.abs() <= tol).count();
        Ok(Self {
            eigenvalues,
            vectors,
            zero_modes,
            zero_tolerance: tol,
        })
    }

    /// Eigenvalues `λ_ν`, ascending.
    pub fn eigenvalues(&self) -> &[f64] {
        &self.eigenvalues
    }

    /// The eigenvectors as columns (`2N × 2N`, rows interleaved x, y per particle).
    pub(crate) fn vectors(&self) -> faer::MatRef<'_, f64> {
        self.vectors.as_ref()
    }

    /// The eigenvalues with the zero modes (`|λ| ≤ 1e-9 λ_max`) set to exactly 0, so that a
    /// rounding-level stiffness is not frozen by a huge `τ`.
    pub(crate) fn zeroed_eigenvalues(&self) -> Vec<f64> {
        let tol = self.zero_tolerance;
        let zeroed = |l: f64| if l.abs() <= tol { 0.0 } else { l };
        self.eigenvalues.iter().map(|&l| zeroed(l)).collect()
    }

    /// Number of zero modes.
    pub fn zero_modes(&self) -> usize {
        self.zero_modes
    }

    /// Mode energies `E_ν = ζ v0² τ / (4 (1 + λ_ν τ/ζ))` (energy units), zero modes taken at λ = 0.
    pub fn mode_energies(&self, drive: &Drive) -> Vec<f64> {
        // E_ν = λ⟨a²⟩/2 = (ζ τ/2) ⟨ȧ²⟩.
        let scale = 0.5 * drive.friction() * drive.persistence_time();
        self.eigenvalues
            .iter()
            .map(|&l| scale * velocity_variance(drive, l.max(0.0)))
            .collect()
    }

    /// `|ξ_ν(q)|²` for every lattice vector (rows) and mode (columns), with
    /// `ξ_ν(q) = N^{-1/2} Σ_j e^{iq·r_j} ξ_ν^j`. Each row sums to 2 (completeness).
    pub fn projections(
        &self,
        lattice: &QLattice,
        domain: &PeriodicBox,
        positions: &[Vec2],
    ) -> Result<Mat<f64>, Error> {
        let n = positions.len();
        if 2 * n != self.eigenvalues.len() {
            return Err(Error::InvalidParameter {
                name: "number of positions",
                value: n as f64,
                expected: "half the Hessian dimension",
            });
        }
        let phases = Phases::new(lattice, domain, positions);
        let nq = lattice.vectors().len();
        let idx = lattice.indices();
        let c = Mat::from_fn(nq, n, |k, j| phases.get(j, idx[k]).0);
        let s = Mat::from_fn(nq, n, |k, j| phases.get(j, idx[k]).1);
        let ux = Mat::from_fn(n, 2 * n, |j, v| self.vectors[(2 * j, v)]);
        let uy = Mat::from_fn(n, 2 * n, |j, v| self.vectors[(2 * j + 1, v)]);
        let (cx, sx, cy, sy) = (&c * &ux, &s * &ux, &c * &uy, &s * &uy);
        let inv_n = 1.0 / n as f64;
        Ok(Mat::from_fn(nq, 2 * n, |k, v| {
            inv_n
                * (cx[(k, v)].powi(2)
                    + sx[(k, v)].powi(2)
                    + cy[(k, v)].powi(2)
                    + sy[(k, v)].powi(2))
        }))
    }

    /// Mode prediction of the velocity structure factor for every lattice vector:
    /// `G(q) = Σ_ν ⟨ȧ_ν²⟩ |ξ_ν(q)|²`, `⟨ȧ_ν²⟩ = v0²/(2(1 + λ_ν τ/ζ))` (length²/time²).
    pub(crate) fn structure(
        &self,
        lattice: &QLattice,
        domain: &PeriodicBox,
        positions: &[Vec2],
        drive: &Drive,
    ) -> Result<Vec<f64>, Error> {
        self.weighted(lattice, domain, positions, |l| velocity_variance(drive, l))
    }

    /// The chain's per-mode velocity variance, after checking that `dt` is below the stability
    /// bound of every mode: with it, [`DenseModes::weighted`] gives the prediction for a
    /// time-stepping chain with step `dt` instead of the continuous-time dynamics, so that a
    /// simulation can be compared with no time-step bias: per mode the chain's stationary
    /// variance of the measured velocity (see [`crate::Chain`]; for Euler–Maruyama, with
    /// `h = λ dt/ζ`, `s = 1 − h`, `ρ = e^{−dt/τ}`,
    /// `⟨u²⟩ = (v0²/2) [1 + h²(1 + sρ)/((1 − s²)(1 − sρ)) − 2hρ/(1 − sρ)]`), which tends to
    /// `v0²/(2(1 + λτ/ζ))` as `dt → 0`. Needs `0 < h < 2` for every mode.
    pub(crate) fn chain_weight(
        &self,
        drive: &Drive,
        scheme: Scheme,
        dt: f64,
    ) -> Result<ChainWeight, Error> {
        let lmax = self.eigenvalues.last().copied().unwrap_or(0.0);
        ChainWeight::new(scheme, drive, dt).checked(lmax)
    }

    /// `(1/N) Σ_ν w(λ_ν)` (the mean over cells of `Σ` over each cell's two components).
    pub(crate) fn mean_weight(&self, weight: impl Fn(f64) -> f64) -> f64 {
        let n = (self.eigenvalues.len() / 2) as f64;
        self.eigenvalues
            .iter()
            .map(|&l| weight(l.max(0.0)))
            .sum::<f64>()
            / n
    }

    /// `Σ_ν w(λ_ν) |ξ_ν(q)|²` for any per-mode weight `w(λ)` (negative rounding-level eigenvalues
    /// are passed as 0), e.g. to leave out the zero modes of rattlers.
    pub fn weighted(
        &self,
        lattice: &QLattice,
        domain: &PeriodicBox,
        positions: &[Vec2],
        weight: impl Fn(f64) -> f64,
    ) -> Result<Vec<f64>, Error> {
        let p = self.projections(lattice, domain, positions)?;
        let w: Vec<f64> = self
            .eigenvalues
            .iter()
            .map(|&l| weight(l.max(0.0)))
            .collect();
        Ok((0..p.nrows())
            .map(|k| (0..p.ncols()).map(|v| w[v] * p[(k, v)]).sum())
            .collect())
    }
}
