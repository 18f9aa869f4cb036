//! The registry of validation checks, one module per crate.

mod continuum;
mod dynamics;
mod geometry;
mod physics;

use crate::cli::validate::Check;

/// Every check, in the order they run.
pub fn all() -> Vec<Check> {
    let mut v = Vec::new();
    v.extend(geometry::checks());
    v.extend(continuum::checks());
    v.extend(dynamics::checks());
    v.extend(physics::checks());
    v
}
