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
    /// A malformed input file.
    #[error("{file}, line {line}: {what}")]
    Parse {
        /// The file.
        file: String,
        /// The line (1-based).
        line: usize,
        /// What is wrong, and how to fix it.
        what: String,
    },
    /// A file that could not be read.
    #[error("{file}: {message}")]
    Io {
        /// The file.
        file: String,
        /// The system's message.
        message: String,
    },
    /// From geometry.
    #[error(transparent)]
    Geometry(#[from] swirl_geometry::Error),
}
