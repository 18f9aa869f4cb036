//! One mode predictor: configured once with the dynamics it predicts (continuous time or the
//! Euler–Maruyama chain) and the linear algebra (dense, sparse, or chosen by size), then asked for
//! `G(q)` and `⟨|v|²⟩`.

use swirl_geometry::{PeriodicBox, QLattice, Vec2};
use swirl_models::BlockHessian;

use crate::dense::DenseModes;
use crate::sparse::{
    sparse_mean_square_velocity, sparse_mean_square_velocity_euler, sparse_structure,
    sparse_structure_euler,
};
use crate::{Drive, Error, velocity_variance};

/// The dynamics whose stationary velocities are predicted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Chain {
    /// The continuous-time dynamics: per mode `⟨ȧ²⟩ = v0²/(2(1 + λτ/ζ))`.
    Continuous,
    /// The Euler–Maruyama chain with step `dt` (time) that a simulation actually runs: per mode
    /// `⟨u²⟩ = (v0²/2)[1 + h(1 + sρ)/((2 − h)(1 − sρ)) − 2hρ/(1 − sρ)]`, `h = λ dt/ζ`,
    /// `s = 1 − h`, `ρ = e^{−dt/τ}`; needs `dt` below the stability bound `2ζ/λ_max`.
    EulerMaruyama {
        /// The time step.
        dt: f64,
    },
}

/// How the mode sums are evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Solver {
    /// Full eigendecomposition (faer), `O((2N)³)`.
    Dense,
    /// One or two sparse Cholesky factorisations, no eigendecomposition.
    Sparse,
    /// Dense up to [`ModePredictor::AUTO_DENSE_MAX`] cells, sparse above.
    #[default]
    Auto,
}

/// Mode predictions of the velocity statistics of a packing at a minimum (PHYSICS.md §3–§5).
///
/// ```
/// use swirl_geometry::{PeriodicBox, QLattice, Vec2};
/// use swirl_models::{HarmonicTrap, Potential};
/// use swirl_modes::{Chain, Drive, ModePredictor, Solver};
///
/// // One cell in a trap of stiffness 1 (two modes of λ = 1), ζ = v0 = τ = 1:
/// // ⟨|v|²⟩ = 2 · v0²/(2(1 + λτ/ζ)) = 1/2.
/// let pos = [Vec2::new(1.0, 2.0)];
/// let h = HarmonicTrap::new(1, 1.0, Vec2::zeros())?.hessian(&pos)?;
/// let p = ModePredictor::new(Drive::new(1.0, 1.0, 1.0)?, Chain::Continuous, Solver::Auto)?;
/// assert!((p.mean_square_velocity(&h)? - 0.5).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModePredictor {
    drive: Drive,
    chain: Chain,
    solver: Solver,
}

impl ModePredictor {
    /// The largest number of cells that [`Solver::Auto`] diagonalises densely. Not a speed
    /// crossover: the sparse path is faster at every size measured (criterion, 2 cores: 14 ms
    /// against 392 ms for the dense decomposition and mode sum at N = 509; 0.67 s against 94 s at
    /// N = 3183). Up to 2500 cells the dense path stays under a minute, and its results are
    /// those the validation was set against (the two paths agree to 1e-8 relative).
    pub const AUTO_DENSE_MAX: usize = 2500;

    /// A predictor for `drive` under `chain`; `dt` of the Euler chain finite and positive.
    pub fn new(drive: Drive, chain: Chain, solver: Solver) -> Result<Self, Error> {
        if let Chain::EulerMaruyama { dt } = chain
            && !(dt.is_finite() && dt > 0.0)
        {
            return Err(Error::InvalidParameter {
                name: "dt",
                value: dt,
                expected: "finite and positive",
            });
        }
        Ok(Self {
            drive,
            chain,
            solver,
        })
    }

    /// The drive.
    pub fn drive(&self) -> &Drive {
        &self.drive
    }

    /// The chain predicted.
    pub fn chain(&self) -> Chain {
        self.chain
    }

    /// Whether a Hessian of `cells` cells is diagonalised densely.
    pub fn is_dense(&self, cells: usize) -> bool {
        match self.solver {
            Solver::Dense => true,
            Solver::Sparse => false,
            Solver::Auto => cells <= Self::AUTO_DENSE_MAX,
        }
    }

    /// `G(q) = (1/N) Σ_ν w(λ_ν) |Σ_j e^{iq·r_j} ξ_ν^j|²` (length²/time²) for every vector of
    /// `lattice`, `w` the chain's per-mode velocity variance; `positions` are those of the
    /// minimum whose Hessian is `h`.
    pub fn structure(
        &self,
        h: &BlockHessian,
        lattice: &QLattice,
        domain: &PeriodicBox,
        positions: &[Vec2],
    ) -> Result<Vec<f64>, Error> {
        let d = &self.drive;
        match (self.is_dense(h.cells()), self.chain) {
            (true, Chain::Continuous) => {
                DenseModes::new(h)?.structure(lattice, domain, positions, d)
            }
            (true, Chain::EulerMaruyama { dt }) => {
                DenseModes::new(h)?.structure_euler(lattice, domain, positions, d, dt)
            }
            (false, Chain::Continuous) => sparse_structure(h, lattice, domain, positions, d),
            (false, Chain::EulerMaruyama { dt }) => {
                sparse_structure_euler(h, lattice, domain, positions, d, dt)
            }
        }
    }

    /// `⟨|v|²⟩ = (1/N) Σ_ν w(λ_ν)` (length²/time², per cell, both components), exactly.
    pub fn mean_square_velocity(&self, h: &BlockHessian) -> Result<f64, Error> {
        let d = &self.drive;
        match (self.is_dense(h.cells()), self.chain) {
            (true, Chain::Continuous) => {
                Ok(DenseModes::new(h)?.mean_weight(|l| velocity_variance(d, l)))
            }
            (true, Chain::EulerMaruyama { dt }) => {
                let modes = DenseModes::new(h)?;
                let w = modes.euler_weight(d, dt)?;
                Ok(modes.mean_weight(|l| w.of(l)))
            }
            (false, Chain::Continuous) => sparse_mean_square_velocity(h, d),
            (false, Chain::EulerMaruyama { dt }) => sparse_mean_square_velocity_euler(h, d, dt),
        }
    }
}
