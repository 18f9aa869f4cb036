//! Interaction potentials of swirl (physics §2): energy, forces and the sparse Hessian of
//! soft harmonic disks ([`SoftDisks`]) and of the self-propelled Voronoi model ([`Spv`]), periodic
//! or with the paper's open boundary, and the active [`Drive`] (ζ, v0, τ) that the dynamics and
//! the mode predictions share.
//!
//! "physics §N" cites the sections of swirl's physics notes: `docs/physics.md` in the repository,
//! [`swirl::physics`](https://docs.rs/swirl-active/latest/swirl/physics/index.html) on docs.rs.
//!
//! ```
//! use swirl_models::{Potential, SoftDisks, Vec2};
//! use swirl_geometry::PeriodicBox;
//!
//! // Two disks of radius 1 at distance 1.5 overlap by 0.5: V = (k/2)·0.5², |F| = k·0.5.
//! let mut disks = SoftDisks::new(PeriodicBox::square(10.0)?, vec![1.0, 1.0], 2.0)?;
//! let positions = [Vec2::new(1.0, 1.0), Vec2::new(2.5, 1.0)];
//! let mut forces = [Vec2::zeros(); 2];
//! let energy = disks.forces(&positions, &mut forces)?;
//! assert!((energy - 0.25).abs() < 1e-15);
//! assert!((forces[0] - Vec2::new(-1.0, 0.0)).norm() < 1e-15);
//! # Ok::<(), swirl_models::Error>(())
//! ```

#![warn(missing_docs)]

mod drive;
mod dual;
mod error;
mod external;
mod hessian;
mod resize;
mod soft_disks;
mod voronoi;

pub use drive::Drive;
pub use error::Error;
pub use external::{Free, HarmonicTrap};
pub use hessian::{Block, BlockHessian};
pub use resize::Resizable;
pub use soft_disks::{PARALLEL_DISKS, PairLaw, SKIN_FRACTION, SoftDisks};
pub use swirl_geometry::Vec2;
pub use voronoi::{PaperBoundary, Spv, SpvCells};

/// An interaction model: energy `V` (energy units), forces `F_i = −∂V/∂r_i`, Hessian and contact
/// network at given positions. A potential owns its workspace (neighbour list, tessellation) and
/// updates it in place, so evaluating forces allocates nothing once the workspace is warm.
pub trait Potential {
    /// Number of cells.
    fn len(&self) -> usize;

    /// Whether there are no cells (never, for a constructed potential).
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Energy `V`.
    fn energy(&mut self, positions: &[Vec2]) -> Result<f64, Error>;

    /// Energy `V`, with the forces `F_i = −∂V/∂r_i` written (overwritten) into `forces`.
    fn forces(&mut self, positions: &[Vec2], forces: &mut [Vec2]) -> Result<f64, Error>;

    /// The forces `F_i = −∂V/∂r_i` alone, written (overwritten) into `forces`: what a time step
    /// needs. The same bits as [`Potential::forces`]; a model may skip summing the energy. The
    /// default calls [`Potential::forces`].
    fn forces_only(&mut self, positions: &[Vec2], forces: &mut [Vec2]) -> Result<(), Error> {
        self.forces(positions, forces).map(|_| ())
    }

    /// Sparse symmetric Hessian `∂²V/∂r_i∂r_j`.
    fn hessian(&mut self, positions: &[Vec2]) -> Result<BlockHessian, Error>;

    /// Interacting pairs `[i, j]`, `i < j`, sorted (contacts of disks, Voronoi neighbours of cells).
    fn contacts(&mut self, positions: &[Vec2]) -> Result<Vec<[u32; 2]>, Error>;

    /// An upper bound on the largest Hessian eigenvalue `λ_max` (force/length), cheap enough to
    /// check before a run: explicit time steps need `dt < 2ζ/λ_max`.
    fn max_stiffness_bound(&mut self, positions: &[Vec2]) -> Result<f64, Error>;

    /// Particles `0..active_count()` are self-propelled; the rest (the boundary ring of an open
    /// sheet) are passive. All of them by default.
    fn active_count(&self) -> usize {
        self.len()
    }

    /// The smallest cell size (length: the smallest radius of disks); integrators flag any step
    /// that moves a cell by more than a fraction of it. `f64::INFINITY` when there is none.
    fn smallest_size(&self) -> f64;

    /// The potential as one whose cells can be born and removed ([`Resizable`]); `None` (the
    /// default) for a fixed set of cells (an SPV tessellation, an external field).
    fn resizable(&mut self) -> Option<&mut dyn Resizable> {
        None
    }
}

/// How many Hessians this process has assembled (any model): for tests that must show a
/// computation never built one.
pub fn hessians_built() -> u64 {
    HESSIANS.load(std::sync::atomic::Ordering::Relaxed)
}

static HESSIANS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

pub(crate) fn count_hessian() {
    HESSIANS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
}

pub(crate) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), Error> {
    if expected == got {
        Ok(())
    } else {
        Err(Error::LengthMismatch {
            what,
            expected,
            got,
        })
    }
}
