//! Normal modes of mechanically stable packings (physics §3–§5): checks that a configuration
//! is a minimum, the dense eigendecomposition (faer) with mode energies and the mode sum for
//! `G(q)`, the sparse path `G(q) = (v0²/2N) Σ_α e_α(q)† (I + τK/ζ)⁻¹ e_α(q)` by one sparse
//! Cholesky factorisation (faer), the continuum dynamical matrix `D(q)` and the moduli `B`, `μ`,
//! and the velocity covariance when only some particles are driven ([`DrivenCovariance`], the
//! open sheet with its passive ring).
//!
//! "physics §N" cites the sections of swirl's physics notes: `docs/physics.md` in the repository,
//! [`swirl::physics`](https://docs.rs/swirl-active/latest/swirl/physics/index.html) on docs.rs.
//!
//! `modes` never minimises: the caller relaxes the configuration (with `swirl-dynamics`) first.
//!
//! ```
//! use swirl_geometry::{PeriodicBox, QLattice, Vec2};
//! use swirl_models::{HarmonicTrap, Potential};
//! use swirl_modes::{Chain, DenseModes, Drive, ModePredictor, Solver};
//!
//! // Two cells, each alone in a trap of stiffness 1: four modes of λ = 1. With τ = ζ = v0 = 1,
//! // every mode carries <ȧ²> = v0²/(2(1 + λτ/ζ)) = 1/4, so G(q) = 2 · 1/4 = 1/2 for all q.
//! let b = PeriodicBox::square(10.0)?;
//! let pos = [Vec2::new(1.0, 2.0), Vec2::new(6.0, 7.0)];
//! let h = HarmonicTrap::new(2, 1.0, Vec2::zeros())?.hessian(&pos)?;
//! let modes = DenseModes::new(&h)?;
//! let q = QLattice::new(&b, 1.0)?;
//! let drive = Drive::new(1.0, 1.0, 1.0)?;
//! for solver in [Solver::Dense, Solver::Sparse] {
//!     let predictor = ModePredictor::new(drive, Chain::Continuous, solver)?;
//!     let g = predictor.structure(&h, &q, &b, &pos)?;
//!     assert!(g.iter().all(|g| (g - 0.5).abs() < 1e-12));
//! }
//! // The eigenvalues themselves, for whoever wants the modes.
//! assert!(DenseModes::new(&h)?.eigenvalues().iter().all(|l| (l - 1.0).abs() < 1e-12));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

mod chain;
mod check;
mod covariance;
mod dense;
mod dynamical;
mod error;
mod predictor;
mod routes;
mod sparse;
mod strain;

pub use check::{MinimumReport, check_minimum};
pub use covariance::DrivenCovariance;
pub use dense::DenseModes;
pub use dynamical::{Dispersion, DynamicalMatrix, Moduli, dispersion, dynamical_matrix, moduli};
pub use error::Error;

pub use predictor::{Chain, ModePredictor, ModeStructure, Solver};
pub use routes::{dynamical_matrix_per_component, moduli_per_component, moduli_through_origin};
pub use sparse::{TraceEstimate, lowest_modes, stochastic_mean_square_velocity};
pub use strain::{InBox, STRAIN_STEP, StrainModuli, moduli_from_strain};

/// The active drive (ζ, v0, τ), the same type the dynamics integrates; `τ = 0` is the
/// uncorrelated limit.
pub use swirl_models::Drive;

/// `⟨ȧ²⟩ = v0²/(2(1 + λτ/ζ))` (length²/time²) of a mode of stiffness `λ ≥ 0` under the
/// continuous-time dynamics.
pub(crate) fn velocity_variance(drive: &Drive, lambda: f64) -> f64 {
    let v0 = drive.speed();
    0.5 * v0 * v0 / (1.0 + lambda * drive.persistence_time() / drive.friction())
}
