//! The analysis crate's error type.

use thiserror::Error;

/// Everything that can go wrong in an analysis.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// Positions and velocities (or successive snapshots) of different sizes.
    #[error("{what}: expected {expected} entries, got {got}")]
    LengthMismatch {
        /// Which input.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// Not enough data for the requested statistics.
    #[error("{what}: have {have}, need at least {need}")]
    NotEnoughData {
        /// What is short.
        what: &'static str,
        /// How many there are.
        have: usize,
        /// How many are needed.
        need: usize,
    },
    /// A NaN or infinite input value.
    #[error("non-finite {what} at index {index}")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Where.
        index: usize,
    },
    /// From geometry.
    #[error(transparent)]
    Geometry(#[from] swirl_geometry::Error),
}
