//! One mode predictor: configured once with the dynamics it predicts (continuous time or the
//! Euler–Maruyama chain) and the linear algebra (dense, sparse, or chosen by size), then asked for
//! `G(q)` and `⟨|v|²⟩`.

use swirl_geometry::{PeriodicBox, QLattice, Vec2};
use swirl_models::BlockHessian;

use crate::chain::{ChainWeight, Scheme};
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
    /// The stochastic Heun chain with step `dt` (predictor at `θ_n`, corrector at `θ_{n+1}`):
    /// per mode `⟨u²⟩ = (v0²/2)[ω₀² + η²(1 + sρ)/((1 − s²)(1 − sρ)) − 2ω₀ηρ/(1 − sρ)]` with
    /// `s = 1 − h + h²/2`, `ω₀ = 1 − h/2`, `η = h(1 − h/2)²`; `O(dt²)` from continuous time. The
    /// dense path only (its partial fractions have complex shifts), so [`Solver::Sparse`] is
    /// refused, and [`Solver::Auto`] above [`ModePredictor::AUTO_DENSE_MAX`] cells.
    Heun {
        /// The time step.
        dt: f64,
    },
}

impl Chain {
    /// The time step of a discrete chain (`None` for continuous time).
    pub fn dt(&self) -> Option<f64> {
        match *self {
            Chain::Continuous => None,
            Chain::EulerMaruyama { dt } | Chain::Heun { dt } => Some(dt),
        }
    }

    /// The stationary velocity variance `⟨u²⟩` (length²/time², one component) of one mode of
    /// stiffness `lambda ≥ 0` (force/length) under this chain and `drive`; an error when `dt` is
    /// not finite and positive or `λ dt/ζ ≥ 2` (the mode is unstable).
    ///
    /// ```
    /// use swirl_modes::{Chain, Drive};
    /// let d = Drive::new(1.0, 1.0, 20.0)?;
    /// // λ = 0: the velocity is v0 b, ⟨u²⟩ = v0²/2 for every chain.
    /// assert_eq!(Chain::Heun { dt: 0.1 }.velocity_variance(&d, 0.0)?, 0.5);
    /// // λ = 1, τ = 20: continuous time 0.5/21; Euler at dt = 0.01 is within 1 %.
    /// let c = Chain::Continuous.velocity_variance(&d, 1.0)?;
    /// let e = Chain::EulerMaruyama { dt: 0.01 }.velocity_variance(&d, 1.0)?;
    /// assert!((c - 0.5 / 21.0).abs() < 1e-15 && (e / c - 1.0).abs() < 0.01);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn velocity_variance(&self, drive: &Drive, lambda: f64) -> Result<f64, Error> {
        if !(lambda.is_finite() && lambda >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "lambda",
                value: lambda,
                expected: "finite and non-negative",
            });
        }
        Ok(match self.weight(drive) {
            None => velocity_variance(drive, lambda),
            Some(w) => w.checked(lambda)?.of(lambda),
        })
    }

    /// The discrete chain's per-mode weight (`None` for continuous time).
    pub(crate) fn weight(&self, drive: &Drive) -> Option<ChainWeight> {
        match *self {
            Chain::Continuous => None,
            Chain::EulerMaruyama { dt } => Some(ChainWeight::new(Scheme::Euler, drive, dt)),
            Chain::Heun { dt } => Some(ChainWeight::new(Scheme::Heun, drive, dt)),
        }
    }
}

/// A mode prediction of `G(q)` with the spectrum it came from, when the dense path computed one.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeStructure {
    /// `G(q)` for every lattice vector (length²/time²).
    pub structure: Vec<f64>,
    /// The Hessian's eigenvalues ascending (force/length), from the dense path; `None` from the
    /// sparse one, which never forms them.
    pub eigenvalues: Option<Vec<f64>>,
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

/// Mode predictions of the velocity statistics of a packing at a minimum (physics §3–§5).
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
        if let Some(dt) = chain.dt()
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
        Ok(self
            .structure_and_spectrum(h, lattice, domain, positions)?
            .structure)
    }

    /// [`ModePredictor::structure`], with the eigenvalues when the dense path was taken (so that
    /// a caller can use the spectrum, e.g. the slowest relaxation time `ζ/λ_min`, without a
    /// second decomposition).
    pub fn structure_and_spectrum(
        &self,
        h: &BlockHessian,
        lattice: &QLattice,
        domain: &PeriodicBox,
        positions: &[Vec2],
    ) -> Result<ModeStructure, Error> {
        let d = &self.drive;
        if !self.is_dense(h.cells()) {
            let structure = match self.chain {
                Chain::Continuous => sparse_structure(h, lattice, domain, positions, d)?,
                Chain::EulerMaruyama { dt } => {
                    sparse_structure_euler(h, lattice, domain, positions, d, dt)?
                }
                Chain::Heun { .. } => return Err(self.heun_needs_dense(h.cells())),
            };
            return Ok(ModeStructure {
                structure,
                eigenvalues: None,
            });
        }
        let modes = DenseModes::new(h)?;
        let structure = match self.chain {
            Chain::Continuous => modes.structure(lattice, domain, positions, d)?,
            Chain::EulerMaruyama { dt } => {
                let w = modes.chain_weight(d, Scheme::Euler, dt)?;
                modes.weighted(lattice, domain, positions, |l| w.of(l))?
            }
            Chain::Heun { dt } => {
                let w = modes.chain_weight(d, Scheme::Heun, dt)?;
                modes.weighted(lattice, domain, positions, |l| w.of(l))?
            }
        };
        Ok(ModeStructure {
            structure,
            eigenvalues: Some(modes.eigenvalues().to_vec()),
        })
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
                let w = modes.chain_weight(d, Scheme::Euler, dt)?;
                Ok(modes.mean_weight(|l| w.of(l)))
            }
            (true, Chain::Heun { dt }) => {
                let modes = DenseModes::new(h)?;
                let w = modes.chain_weight(d, Scheme::Heun, dt)?;
                Ok(modes.mean_weight(|l| w.of(l)))
            }
            (false, Chain::Continuous) => sparse_mean_square_velocity(h, d),
            (false, Chain::EulerMaruyama { dt }) => sparse_mean_square_velocity_euler(h, d, dt),
            (false, Chain::Heun { .. }) => Err(self.heun_needs_dense(h.cells())),
        }
    }

    fn heun_needs_dense(&self, cells: usize) -> Error {
        Error::InvalidParameter {
            name: "cells",
            value: cells as f64,
            expected: "at most ModePredictor::AUTO_DENSE_MAX with Solver::Auto, or Solver::Dense: \
                       the Heun chain's mode sums need the eigenvalues (predict Chain::Continuous, \
                       O(dt²) away, on the sparse path)",
        }
    }
}
