//! Closed-form continuum theory of active elasticity (physics §3, §5): the velocity structure
//! factor `G(q)`, the mean square velocity, the real-space velocity correlation `C_vv(r)` (K0 form,
//! its asymptote and the cut-off-regularised integral), the velocity autocorrelation by
//! quadrature, mode energies and the active-noise correlator.
//!
//! "physics §N" cites the sections of swirl's physics notes: `docs/physics.md` in the repository,
//! [`swirl::physics`](https://docs.rs/swirl-active/latest/swirl/physics/index.html) on docs.rs.
//!
//! Pure functions of validated numbers; no other workspace crate is needed, so a user fitting PIV
//! data depends on this crate alone. Units are whatever the inputs use (simulation units, or µm
//! and h for experiments); each item states its dimensions.
//!
//! ```
//! use swirl_continuum::{ActiveNoise, Cutoff, Elastic, mean_square_velocity, velocity_structure};
//!
//! // ζ = 1, v0 = 1, τ = 20; B = 1.684, μ = 0.51 (soft disks); a = 1, q_m = 2π/a.
//! let noise = ActiveNoise::new(1.0, 1.0, 20.0)?;
//! let solid = Elastic::new(noise, 1.684, 0.51, 1.0, Cutoff::Paper)?;
//! assert!((solid.xi_transverse() - (0.51f64 * 20.0).sqrt()).abs() < 1e-15);
//! // G(0) = v0², and G falls off beyond q ~ 1/ξ.
//! assert_eq!(velocity_structure(&solid, 0.0)?, 1.0);
//! assert!(velocity_structure(&solid, 1.0)? < 0.1);
//! assert!((mean_square_velocity(&solid) - 0.030170009275720398).abs() < 1e-15);
//! # Ok::<(), swirl_continuum::Error>(())
//! ```

#![warn(missing_docs)]

pub mod bessel;
mod error;
pub mod fits;
mod params;
pub mod quadrature;
pub mod sampling;
mod theory;
pub mod window;

pub use error::Error;
pub use params::{ActiveNoise, Cutoff, Elastic};
pub use quadrature::Estimate;
pub use sampling::{FrameVelocity, displacement_integrand};
pub use theory::{
    DEFAULT_REL_TOL, autocorrelation_integrand, mean_square_velocity, structure_shape,
    to_unnormalised, velocity_autocorrelation, velocity_autocorrelation_of,
    velocity_autocorrelation_with, velocity_correlation, velocity_correlation_asymptotic,
    velocity_correlation_regularised, velocity_structure,
};
