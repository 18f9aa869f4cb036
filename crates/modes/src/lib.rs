//! Normal modes of mechanically stable packings (PHYSICS.md §3–§5): checks that a configuration
//! is a minimum, the dense eigendecomposition (faer) with mode energies and the mode sum for
//! `G(q)`, the sparse path `G(q) = (v0²/2N) Σ_α e_α(q)† (I + τK/ζ)⁻¹ e_α(q)` by one sparse
//! Cholesky factorisation (faer), the continuum dynamical matrix `D(q)` and the moduli `B`, `μ`.
//!
//! `modes` never minimises: the caller relaxes the configuration (with `swirl-dynamics`) first.
//!
//! ```
//! use swirl_geometry::{PeriodicBox, QLattice, Vec2};
//! use swirl_models::{HarmonicTrap, Potential};
//! use swirl_modes::{Activity, DenseModes, sparse_structure};
//!
//! // Two cells, each alone in a trap of stiffness 1: four modes of λ = 1. With τ = ζ = v0 = 1,
//! // every mode carries <ȧ²> = v0²/(2(1 + λτ/ζ)) = 1/4, so G(q) = 2 · 1/4 = 1/2 for all q.
//! let b = PeriodicBox::square(10.0)?;
//! let pos = [Vec2::new(1.0, 2.0), Vec2::new(6.0, 7.0)];
//! let h = HarmonicTrap::new(2, 1.0, Vec2::zeros())?.hessian(&pos)?;
//! let modes = DenseModes::new(&h)?;
//! let q = QLattice::new(&b, 1.0)?;
//! let drive = Activity::new(1.0, 1.0, 1.0)?;
//! let g = modes.structure(&q, &b, &pos, &drive)?;
//! assert!(g.iter().all(|g| (g - 0.5).abs() < 1e-12));
//! let g2 = sparse_structure(&h, &q, &b, &pos, &drive)?;
//! assert!(g2.iter().all(|g| (g - 0.5).abs() < 1e-12));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

mod check;
mod dense;
mod dynamical;
mod error;
mod sparse;

pub use check::{MinimumReport, check_minimum};
pub use dense::DenseModes;
pub use dynamical::{DynamicalMatrix, Moduli, dynamical_matrix, moduli};
pub use error::Error;

pub use sparse::{
    TraceEstimate, lowest_modes, sparse_mean_square_velocity, sparse_structure,
    sparse_structure_euler, stochastic_mean_square_velocity,
};

/// The active drive of the mode predictions: friction `ζ` (force·time/length), self-propulsion
/// speed `v0` (length/time) and persistence time `τ` (time; `τ = 0` is the uncorrelated limit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Activity {
    friction: f64,
    speed: f64,
    persistence_time: f64,
}

impl Activity {
    /// `ζ > 0`, `v0 ≥ 0`, `τ ≥ 0`, all finite.
    pub fn new(friction: f64, speed: f64, persistence_time: f64) -> Result<Self, Error> {
        for (name, v, zero_ok) in [
            ("friction", friction, false),
            ("speed", speed, true),
            ("persistence_time", persistence_time, true),
        ] {
            if !(v.is_finite() && (v > 0.0 || zero_ok && v == 0.0)) {
                return Err(Error::InvalidParameter {
                    name,
                    value: v,
                    expected: if zero_ok {
                        "finite and non-negative"
                    } else {
                        "finite and positive"
                    },
                });
            }
        }
        Ok(Self {
            friction,
            speed,
            persistence_time,
        })
    }

    /// `⟨ȧ²⟩ = v0²/(2(1 + λτ/ζ))` of a mode of stiffness `λ ≥ 0`.
    pub(crate) fn velocity_variance(&self, lambda: f64) -> f64 {
        0.5 * self.speed * self.speed / (1.0 + lambda * self.persistence_time / self.friction)
    }
}
