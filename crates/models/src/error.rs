//! The models crate's error type.

use thiserror::Error;

/// Everything that can go wrong when evaluating a potential.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// A model parameter outside its allowed range.
    #[error("invalid {name} = {value}: must be {expected}")]
    InvalidParameter {
        /// Name of the parameter.
        name: &'static str,
        /// Value given.
        value: f64,
        /// The allowed range.
        expected: &'static str,
    },
    /// A per-cell parameter (radius, target area, …) outside its allowed range.
    #[error("invalid {name} of cell {index}: {value} (must be {expected})")]
    InvalidCellParameter {
        /// Name of the parameter.
        name: &'static str,
        /// The cell.
        index: usize,
        /// Value given.
        value: f64,
        /// The allowed range.
        expected: &'static str,
    },
    /// Buffers whose length does not match the number of cells of the potential.
    #[error("{what} has {got} entries but the potential has {expected} cells")]
    LengthMismatch {
        /// Which buffer.
        what: &'static str,
        /// Number of cells.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// A configuration the model cannot evaluate, with the reason.
    #[error("{0}")]
    Model(String),
    /// An error from the geometry crate (non-finite positions, a box too small, …).
    #[error(transparent)]
    Geometry(#[from] swirl_geometry::Error),
}
