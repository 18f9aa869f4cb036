//! The registry of validation checks, one module per crate.

mod continuum;
mod dynamics;
mod geometry;

use crate::validate::Check;

/// Every check, in the order they run.
pub fn all() -> Vec<Check> {
    let mut v = Vec::new();
    v.extend(geometry::checks());
    v.extend(continuum::checks());
    v.extend(dynamics::checks());
    v
}
