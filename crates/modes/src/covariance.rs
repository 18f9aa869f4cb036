//! The stationary velocity covariance when only some particles are self-propelled: the open
//! SPV sheet, whose boundary ring is passive (physics §2, §3), and the mode prediction of
//! `G(q)` over any chosen set of its cells.
//!
//! With the drive on the first `c` particles only, the modes' drives are correlated:
//! `⟨w_ν w_μ⟩ ∝ P̃_νμ = Σ_{i<2c} ξ_ν,i ξ_μ,i` (the eigenvectors' overlap on the driven
//! components), and the velocity covariance of the particles is
//! `C = Ξ (P̃ ∘ F) Ξᵀ`, `F_νμ = ⟨u_ν u_μ⟩/P̃_νμ` of the chain (continuous time:
//! `F = (v0²/2)(1 + 2x_νx_μ/(x_ν + x_μ))/((1 + x_ν)(1 + x_μ))`, `x = λτ/ζ`; a discrete chain:
//! see [`crate::Chain`]). With every particle driven, `P̃ = I` and `C` is the usual mode sum.

use faer::Mat;
use swirl_geometry::Vec2;

use crate::chain::{ChainWeight, Scheme};
use crate::{Chain, DenseModes, Drive, Error};

/// `⟨u_ν u_μ⟩/P̃_νμ` (length²/time²) of two modes under continuous-time dynamics:
/// `(v0²/2)(1 + 2x₁x₂/(x₁ + x₂))/((1 + x₁)(1 + x₂))`, `x = λτ/ζ` (the harmonic-mean form
/// does not overflow as `τ → ∞`); two zero modes give `v0²/2`.
fn continuous_pair(drive: &Drive, l1: f64, l2: f64) -> f64 {
    let v0 = drive.speed();
    let k = drive.persistence_time() / drive.friction();
    let (x1, x2) = (l1 * k, l2 * k);
    let mean = if x1 > 0.0 && x2 > 0.0 {
        2.0 / (1.0 / x1 + 1.0 / x2)
    } else {
        0.0
    };
    0.5 * v0 * v0 * (1.0 + mean) / (1.0 + x1) / (1.0 + x2)
}

/// The stationary velocity covariance (length²/time²) of the first `cells` particles of a
/// configuration whose modes are `modes`, when those particles are self-propelled and the rest
/// are passive (the ring of an open sheet). Dense: `O((2N)³)` time and `(2N)²` memory. Modes
/// within the dense path's zero-mode threshold (`|λ| ≤ 1e-9 λ_max`: translations, the open
/// sheet's rotation) count as exactly zero, so that a huge `τ` does not freeze them.
///
/// ```
/// use swirl_geometry::Vec2;
/// use swirl_models::{HarmonicTrap, Potential};
/// use swirl_modes::{Chain, DenseModes, Drive, DrivenCovariance};
///
/// // Two trapped particles (λ = 1), only the first driven, ζ = v0 = τ = 1: the first moves
/// // with ⟨|v|²⟩ = 2 · 1/4, the passive one not at all.
/// let pos = [Vec2::new(0.0, 0.0), Vec2::new(3.0, 0.0)];
/// let h = HarmonicTrap::new(2, 1.0, Vec2::zeros())?.hessian(&pos)?;
/// let modes = DenseModes::new(&h)?;
/// let c = DrivenCovariance::new(&modes, &Drive::new(1.0, 1.0, 1.0)?, Chain::Continuous, 1)?;
/// assert!((c.mean_square_velocity() - 0.5).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct DrivenCovariance {
    /// `2c × 2c`, components interleaved (`2j` is x of particle `j`, `2j + 1` its y).
    covariance: Mat<f64>,
    cells: usize,
}

impl DrivenCovariance {
    /// The covariance of the driven particles `0..cells` under `chain`; an error when `cells` is
    /// 0 or more than the modes' particles, or `dt` is above the chain's stability bound.
    pub fn new(
        modes: &DenseModes,
        drive: &Drive,
        chain: Chain,
        cells: usize,
    ) -> Result<Self, Error> {
        let m = modes.eigenvalues().len();
        if cells == 0 || 2 * cells > m {
            return Err(Error::InvalidParameter {
                name: "cells",
                value: cells as f64,
                expected: "between 1 and the number of particles of the modes",
            });
        }
        let pair = pair_weight(modes, drive, chain)?;
        let lambda = modes.zeroed_eigenvalues();
        let driven = modes.vectors().subrows(0, 2 * cells);
        let overlap = driven.transpose() * driven;
        let weighted = Mat::from_fn(m, m, |a, b| overlap[(a, b)] * pair(lambda[a], lambda[b]));
        let covariance = driven * &weighted * driven.transpose();
        Ok(Self { covariance, cells })
    }

    /// The particles whose covariance this is.
    pub fn cells(&self) -> usize {
        self.cells
    }

    /// `⟨v_a v_b⟩` (length²/time²) of two velocity components, `a = 2j` the x of particle `j`
    /// and `2j + 1` its y, both below `2·cells`.
    pub fn component(&self, a: usize, b: usize) -> f64 {
        self.covariance[(a, b)]
    }

    /// `⟨|v|²⟩ = c⁻¹ Σ_{j<c} ⟨|v_j|²⟩` (length²/time²) over the driven particles.
    pub fn mean_square_velocity(&self) -> f64 {
        let trace: f64 = (0..2 * self.cells).map(|i| self.covariance[(i, i)]).sum();
        trace / self.cells as f64
    }

    /// `G(q) = ⟨|v(q)|²⟩`, `v(q) = |W|^{-1/2} Σ_{j∈W} e^{iq·r_j} v_j` (length²/time²) over the
    /// particles `window` (indices below [`Self::cells`]) at the reference positions
    /// `positions` (all particles, or at least the window's), for every wave vector of `qs`;
    /// an error for an empty window, a passive or missing particle, or a non-finite input.
    pub fn structure(
        &self,
        window: &[usize],
        positions: &[Vec2],
        qs: &[Vec2],
    ) -> Result<Vec<f64>, Error> {
        let bad = window
            .iter()
            .find(|&&j| j >= self.cells || j >= positions.len());
        if window.is_empty() || bad.is_some() {
            return Err(Error::InvalidParameter {
                name: "window",
                value: bad.map_or(0.0, |&j| j as f64),
                expected: "a non-empty set of driven particles with positions",
            });
        }
        let finite = |v: &Vec2| v.x.is_finite() && v.y.is_finite();
        if let Some(v) = qs
            .iter()
            .chain(window.iter().map(|&j| &positions[j]))
            .find(|v| !finite(v))
        {
            return Err(Error::InvalidParameter {
                name: "wave vector or window position",
                value: if v.x.is_finite() { v.y } else { v.x },
                expected: "finite",
            });
        }
        let w = window.len();
        let phase = |k: usize, j: usize| qs[k].dot(&positions[window[j]]);
        let cos = Mat::from_fn(qs.len(), w, |k, j| phase(k, j).cos());
        let sin = Mat::from_fn(qs.len(), w, |k, j| phase(k, j).sin());
        let mut g = vec![0.0; qs.len()];
        for axis in 0..2 {
            let block = Mat::from_fn(w, w, |a, b| {
                self.covariance[(2 * window[a] + axis, 2 * window[b] + axis)]
            });
            for trig in [&cos, &sin] {
                let t = trig * &block;
                for (k, gk) in g.iter_mut().enumerate() {
                    *gk += (0..w).map(|j| t[(k, j)] * trig[(k, j)]).sum::<f64>();
                }
            }
        }
        Ok(g.into_iter().map(|x| x / w as f64).collect())
    }
}

/// The chain's `⟨u_ν u_μ⟩/P̃_νμ` as a function of two stiffnesses, after the stability check.
fn pair_weight(
    modes: &DenseModes,
    drive: &Drive,
    chain: Chain,
) -> Result<Box<dyn Fn(f64, f64) -> f64>, Error> {
    let scheme = match chain {
        Chain::Continuous => {
            let d = *drive;
            return Ok(Box::new(move |a, b| continuous_pair(&d, a, b)));
        }
        Chain::EulerMaruyama { .. } => Scheme::Euler,
        Chain::Heun { .. } => Scheme::Heun,
    };
    let dt = chain.dt().unwrap_or_default();
    let w: ChainWeight = modes.chain_weight(drive, scheme, dt)?;
    Ok(Box::new(move |a, b| w.pair(a, b)))
}
