//! One frame of a trajectory: what every reader returns and every writer takes.

use swirl_geometry::Vec2;

/// One frame of a trajectory (lengths and times in the file's units).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Frame {
    /// `Time=` of the frame, if stated.
    pub time: Option<f64>,
    /// The box `(Lx, Ly)` from `Lattice=`, if stated (rectangular only).
    pub domain: Option<[f64; 2]>,
    /// Species (type name) per particle: `C` for a cell or disk, `R` for an open sheet's ring.
    pub species: Vec<String>,
    /// Positions.
    pub positions: Vec<Vec2>,
    /// Velocities (`velo`), if present.
    pub velocities: Option<Vec<Vec2>>,
    /// Radii (`radius`), if present.
    pub radii: Option<Vec<f64>>,
    /// Polarities `n_i` (`polarity`, unit vectors), if present.
    pub polarities: Option<Vec<Vec2>>,
    /// Stable cell ids (`id`), if present: cells that divide keep theirs from frame to frame.
    pub ids: Option<Vec<u64>>,
}
