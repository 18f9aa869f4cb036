//! Is the configuration a minimum with a rigid network?

use swirl_models::{Potential, Vec2};

use crate::Error;

/// What [`check_minimum`] found.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MinimumReport {
    /// `max_i |F_i|` (force units).
    pub max_force: f64,
    /// Contacts per cell.
    pub contacts: Vec<u32>,
    /// Cells with fewer than 3 contacts (rattlers: each adds two zero modes).
    pub rattlers: Vec<usize>,
}

/// Checks that `positions` is at force balance (`max |F| ≤ force_tolerance`) and that at least half
/// the cells belong to the rigid network (≥ 3 contacts); reports the rattlers.
pub fn check_minimum(
    potential: &mut dyn Potential,
    positions: &[Vec2],
    force_tolerance: f64,
) -> Result<MinimumReport, Error> {
    let mut f = vec![Vec2::zeros(); positions.len()];
    potential.forces(positions, &mut f)?;
    let max_force = f.iter().map(|v| v.norm()).fold(0.0, f64::max);
    if max_force.is_nan() || max_force > force_tolerance {
        return Err(Error::NotAMinimum {
            max_force,
            tolerance: force_tolerance,
        });
    }
    let mut contacts = vec![0u32; positions.len()];
    for [i, j] in potential.contacts(positions)? {
        contacts[i as usize] += 1;
        contacts[j as usize] += 1;
    }
    let rattlers: Vec<usize> = (0..contacts.len()).filter(|&i| contacts[i] < 3).collect();
    if 2 * rattlers.len() > contacts.len() {
        return Err(Error::NotRigid {
            rattlers: rattlers.len(),
            cells: contacts.len(),
        });
    }
    Ok(MinimumReport {
        max_force,
        contacts,
        rattlers,
    })
}
