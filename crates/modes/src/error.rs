//! The modes crate's error type.

use thiserror::Error;

/// Everything that can go wrong in a normal-mode analysis.
#[derive(Debug, Error)]
pub enum Error {
    /// The configuration is not at force balance.
    #[error(
        "not a minimum: max |F| = {max_force:.3e} exceeds {tolerance:.1e}; minimise the configuration at v0 = 0 first"
    )]
    NotAMinimum {
        /// Largest force.
        max_force: f64,
        /// The tolerance.
        tolerance: f64,
    },
    /// Negative Hessian eigenvalues: a saddle, not a minimum.
    #[error(
        "{count} negative Hessian eigenvalue(s), the most negative {most_negative:.3e}: the configuration is not a stable minimum"
    )]
    Unstable {
        /// How many.
        count: usize,
        /// The most negative.
        most_negative: f64,
    },
    /// No rigid contact network (a packing below jamming).
    #[error(
        "no rigid network: {rattlers} of {cells} cells have fewer than 3 contacts (a packing below jamming?); modes of a fluid are not defined"
    )]
    NotRigid {
        /// Cells with fewer than 3 contacts.
        rattlers: usize,
        /// All cells.
        cells: usize,
    },
    /// A parameter outside its range.
    #[error("invalid {name} = {value}: must be {expected}")]
    InvalidParameter {
        /// Name.
        name: &'static str,
        /// Value.
        value: f64,
        /// The allowed range.
        expected: &'static str,
    },
    /// A linear-algebra failure (the message says which).
    #[error("linear algebra: {0}")]
    LinearAlgebra(String),
    /// From the potential.
    #[error(transparent)]
    Model(#[from] swirl_models::Error),
    /// From geometry.
    #[error(transparent)]
    Geometry(#[from] swirl_geometry::Error),
}
