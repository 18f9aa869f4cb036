//! The geometry crate's error type.

use thiserror::Error;

/// Everything that can go wrong in the geometry crate. Each message says what was wrong and how
/// to fix it.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// A periodic box with a side that is zero, negative or not finite.
    #[error("invalid periodic box {lx} x {ly}: both side lengths must be finite and positive")]
    InvalidBox {
        /// Requested `Lx`.
        lx: f64,
        /// Requested `Ly`.
        ly: f64,
    },
    /// A position with a NaN or infinite coordinate.
    #[error(
        "position of cell {index} is not finite ({x}, {y}); check the input file or the time step that produced it"
    )]
    NonFinitePosition {
        /// Index of the offending cell.
        index: usize,
        /// Its x coordinate.
        x: f64,
        /// Its y coordinate.
        y: f64,
    },
    /// Two generators at the same point (after folding into the box): a tessellation needs
    /// distinct points. (spade would silently merge them.)
    #[error(
        "cells {first} and {second} sit at the same position ({x}, {y}); a tessellation needs distinct points: remove or displace one of them"
    )]
    DuplicatePoints {
        /// The lower index.
        first: usize,
        /// The higher index.
        second: usize,
        /// Shared x coordinate (folded into the box).
        x: f64,
        /// Shared y coordinate.
        y: f64,
    },
    /// The pair range of a neighbour list reaches half a box side, where the minimum image is no
    /// longer unique.
    #[error(
        "pair range {range} (cut-off + skin) must be below half the smallest box side ({limit}); use a larger box, a smaller cut-off or a smaller skin"
    )]
    RangeTooLarge {
        /// Cut-off plus skin.
        range: f64,
        /// Half the smallest box side.
        limit: f64,
    },
    /// A scalar parameter outside its allowed range.
    #[error("invalid {name} = {value}: must be {expected}")]
    InvalidParameter {
        /// Name of the parameter.
        name: &'static str,
        /// Value given.
        value: f64,
        /// The allowed range, in words.
        expected: &'static str,
    },
    /// No points at all.
    #[error("empty system: {what} needs at least one point")]
    Empty {
        /// What was asked for.
        what: &'static str,
    },
    /// More points than the 32-bit indices used internally can address.
    #[error("{n} points is more than the 2^32 - 1 that the tessellation can index")]
    TooManyPoints {
        /// Number of points given.
        n: usize,
    },
    /// spade refused the input (coordinates beyond about 3e60, for example).
    #[error("Delaunay triangulation failed: {0}")]
    Triangulation(String),
    /// The ghost layer of a periodic tessellation was grown to its limit without every tile
    /// closing; with finite distinct points this indicates a bug, so it is reported, not hidden.
    #[error(
        "periodic tessellation did not close with a ghost margin of {margin} (box {lx} x {ly}); please report this configuration"
    )]
    Incomplete {
        /// Largest margin tried.
        margin: f64,
        /// Box side `Lx`.
        lx: f64,
        /// Box side `Ly`.
        ly: f64,
    },
}
