//! The dynamics crate's error type.

use thiserror::Error;

/// Everything that can go wrong in a run, a minimisation or a packing.
#[derive(Debug, Error)]
pub enum Error {
    /// A parameter outside its allowed range.
    #[error("invalid {name} = {value}: must be {expected}")]
    InvalidParameter {
        /// Name of the parameter.
        name: &'static str,
        /// Value given.
        value: f64,
        /// The allowed range.
        expected: &'static str,
    },
    /// The time step exceeds the stability bound of explicit position updates.
    #[error(
        "time step dt = {dt} exceeds the stability bound 2ζ/λ_max = {bound:.3e} (λ_max ≤ {lambda_max:.3e}); use dt < {bound:.3e}"
    )]
    TimeStepTooLarge {
        /// The time step asked for.
        dt: f64,
        /// `2ζ/λ_max`.
        bound: f64,
        /// The bound on the largest Hessian eigenvalue used.
        lambda_max: f64,
    },
    /// A step produced a non-finite position or moved a cell too far.
    #[error(
        "unstable step {step}: cell {cell} {what}; reduce dt (now {dt}) or check the configuration"
    )]
    Unstable {
        /// The step that failed.
        step: u64,
        /// The offending cell.
        cell: usize,
        /// What went wrong, in words.
        what: String,
        /// The time step.
        dt: f64,
    },
    /// A minimiser ran out of iterations before reaching its force tolerance.
    #[error(
        "minimisation stalled: max |F| = {max_force:.3e} after {iterations} iterations (tolerance {tolerance:.1e})"
    )]
    Stalled {
        /// Largest force reached.
        max_force: f64,
        /// Iterations used.
        iterations: u64,
        /// The tolerance asked for.
        tolerance: f64,
    },
    /// Buffers or states of the wrong size.
    #[error("{what}: expected {expected} cells, got {got}")]
    LengthMismatch {
        /// Which buffer.
        what: &'static str,
        /// Expected number.
        expected: usize,
        /// Given number.
        got: usize,
    },
    /// A checkpoint file that cannot be read back.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// The file.
        path: String,
        /// What is wrong.
        reason: String,
    },
    /// An error from the potential.
    #[error(transparent)]
    Model(#[from] swirl_models::Error),
    /// An error from the geometry crate.
    #[error(transparent)]
    Geometry(#[from] swirl_geometry::Error),
    /// An observer's own error (writing a snapshot, say), kept whole as the source so that the
    /// caller can take it back with `downcast`.
    #[error("{0}")]
    Observer(Box<dyn std::error::Error + Send + Sync>),
    /// An I/O error while writing or reading a checkpoint.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
}

pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, Error> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            expected: "finite and positive",
        })
    }
}

pub(crate) fn same_len(what: &'static str, expected: usize, got: usize) -> Result<(), Error> {
    if expected == got {
        Ok(())
    } else {
        Err(Error::LengthMismatch {
            what,
            expected,
            got,
        })
    }
}
