//! Initial packings.

use rand::RngExt;
use swirl_geometry::PeriodicBox;
use swirl_models::{SoftDisks, Vec2};

use crate::noise::{Purpose, stream};
use crate::{Error, Minimised, Minimiser, minimise};

/// A relaxed soft-disk packing in a periodic square box.
#[derive(Debug, Clone)]
pub struct SoftDiskPacking {
    /// The box.
    pub domain: PeriodicBox,
    /// Radii (mean 1).
    pub radii: Vec<f64>,
    /// Positions at the energy minimum (folded into the box).
    pub positions: Vec<Vec2>,
    /// What the minimiser reached.
    pub minimised: Minimised,
}

/// The paper's protocol (PHYSICS.md §8): a square periodic box of side `l`,
/// `N = round(φ L²/π)` disks with radii uniform in `[1 − p/2, 1 + p/2]` (so the realised
/// `Σπσ²/L²` is `φ(1 + p²/12)`), uniform random positions from `seed`, then FIRE to
/// `max |F| < tolerance`. `φ > 0`, `0 ≤ p < 2`, stiffness `k > 0`.
pub fn soft_disk_packing(
    l: f64,
    phi: f64,
    polydispersity: f64,
    stiffness: f64,
    seed: u64,
    tolerance: f64,
) -> Result<SoftDiskPacking, Error> {
    let domain = PeriodicBox::square(l)?;
    crate::error::positive("packing fraction", phi)?;
    if !(polydispersity.is_finite() && (0.0..2.0).contains(&polydispersity)) {
        return Err(Error::InvalidParameter {
            name: "polydispersity",
            value: polydispersity,
            expected: "in [0, 2) (radii uniform in [1 − p/2, 1 + p/2])",
        });
    }
    let n = (phi * l * l / std::f64::consts::PI).round() as usize;
    if n == 0 {
        return Err(Error::InvalidParameter {
            name: "box side",
            value: l,
            expected: "large enough to hold one disk at this packing fraction",
        });
    }
    let mut rng = stream(seed, Purpose::Packing, 0, 0);
    let radii: Vec<f64> = (0..n)
        .map(|_| 1.0 + polydispersity * (rng.random::<f64>() - 0.5))
        .collect();
    let mut positions: Vec<Vec2> = (0..n)
        .map(|_| Vec2::new(rng.random::<f64>() * l, rng.random::<f64>() * l))
        .collect();
    let mut disks = SoftDisks::new(domain, radii.clone(), stiffness)?;
    let minimised = minimise(
        &mut disks,
        &mut positions,
        Minimiser::Fire,
        tolerance,
        2_000_000,
    )?;
    use swirl_geometry::Domain;
    for r in &mut positions {
        *r = domain.wrap(*r);
    }
    Ok(SoftDiskPacking {
        domain,
        radii,
        positions,
        minimised,
    })
}
