//! The continuum crate's error type.

use thiserror::Error;

/// Everything that can go wrong in the continuum crate.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// A parameter outside its allowed range.
    #[error("invalid {name} = {value}: must be {expected}")]
    InvalidParameter {
        /// Name of the parameter (as in the physics: `persistence_time`, `shear_modulus`, …).
        name: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        expected: &'static str,
    },
    /// The K0 form of C_vv(r) diverges logarithmically at r = 0.
    #[error(
        "the K0 form of C_vv(r) diverges at r = 0; use velocity_correlation_regularised, which is finite there"
    )]
    DivergentAtOrigin,
    /// Adaptive quadrature did not reach its tolerance within its interval budget.
    #[error(
        "quadrature did not converge: estimate {value:e} with error {error:e} after {intervals} intervals (tolerance {tolerance:e})"
    )]
    NotConverged {
        /// Best estimate reached.
        value: f64,
        /// Its error estimate.
        error: f64,
        /// Intervals used.
        intervals: usize,
        /// The tolerance asked for.
        tolerance: f64,
    },
    /// An integrand that is not finite somewhere on the integration range.
    #[error("the integrand is not finite on [{a}, {b}] (value {value}): cannot integrate")]
    NonFiniteIntegrand {
        /// Start of the panel where it happened.
        a: f64,
        /// End of the panel.
        b: f64,
        /// The panel's estimate.
        value: f64,
    },
    /// A fit that could not produce a trustworthy estimate (the reason says why).
    #[error("fit failed: {0}")]
    FitFailed(String),
}

/// Checks `value` is finite and `> 0` (or `≥ 0` when `allow_zero`).
pub(crate) fn check(name: &'static str, value: f64, allow_zero: bool) -> Result<f64, Error> {
    let ok = value.is_finite() && (value > 0.0 || (allow_zero && value == 0.0));
    if ok {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            expected: if allow_zero {
                "finite and non-negative"
            } else {
                "finite and positive"
            },
        })
    }
}
