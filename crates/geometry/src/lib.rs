//! Geometry for swirl: periodic and open domains, Verlet neighbour lists, and Delaunay/Voronoi
//! tessellations (periodic through ghost images, open with boundary cells flagged).
//!
//! "physics §N" cites the sections of swirl's physics notes: `docs/physics.md` in the repository,
//! [`swirl::physics`](https://docs.rs/swirl-active/latest/swirl/physics/index.html) on docs.rs.
//!
//! Lengths are in simulation units throughout. Usable on its own, without any physics.
//!
//! ```
//! use swirl_geometry::{Domain, NeighbourList, PeriodicBox, Tessellation, Vec2};
//!
//! // A 2 × 2 square lattice of spacing 1 in a 2 × 2 periodic box: every tile is a unit square.
//! let domain = PeriodicBox::new(2.0, 2.0)?;
//! let points = [
//!     Vec2::new(0.5, 0.5), Vec2::new(1.5, 0.5), Vec2::new(0.5, 1.5), Vec2::new(1.5, 1.5),
//! ];
//! let tiles = Tessellation::periodic(&domain, &points)?;
//! for i in 0..tiles.len() {
//!     assert!((tiles.area(i).unwrap() - 1.0).abs() < 1e-12);
//!     assert!((tiles.perimeter(i).unwrap() - 4.0).abs() < 1e-12);
//! }
//!
//! // Minimum-image displacement: 1.75 − 0.25 = 1.5 is folded to −0.5 in a box of side 2.
//! let d = domain.displacement(Vec2::new(0.25, 0.5), Vec2::new(1.75, 0.5));
//! assert_eq!(d, Vec2::new(-0.5, 0.0));
//!
//! // A neighbour list of range 0.6 + 0.1.
//! let mut list = NeighbourList::new(0.6, 0.1)?;
//! list.update(&domain, &points)?;
//! assert!(list.pairs().is_empty()); // spacing 1 > 0.7
//! # Ok::<(), swirl_geometry::Error>(())
//! ```

#![warn(missing_docs)]

mod domain;
mod error;
mod grid;
#[cfg(feature = "tessellation")]
mod mesh;
mod neighbours;
mod pairs;
mod qspace;
#[cfg(feature = "tessellation")]
mod tessellation;

pub use domain::{Domain, OpenPlane, PeriodicBox};
pub use error::Error;
#[cfg(feature = "tessellation")]
pub use mesh::{Mesh, MeshStats};
pub use neighbours::NeighbourList;
pub use pairs::{CellBlock, CellBlocks, PairVisitor};
pub use qspace::{QLattice, Shell};
#[cfg(feature = "tessellation")]
pub use tessellation::Tessellation;

/// What the other swirl crates and the tests share but a user of the geometry need not see (as
/// parry's `details`): the mesh's fan entries, images and repair records, the O(N²) pair search
/// that the tests hold the neighbour list against, the plane-wave phase tables, the
/// circumcentre.
pub mod details {
    #[cfg(feature = "tessellation")]
    pub use crate::mesh::{FanEntry, RebuildReason, Repair};
    pub use crate::neighbours::brute_force_pairs;
    pub use crate::qspace::Phases;
    #[cfg(feature = "tessellation")]
    pub use crate::tessellation::{Image, circumcentre};
}

/// How many Delaunay/Voronoi structures this process has built (tessellations and meshes,
/// rebuilds included): for tests that must show a computation never triangulated anything.
pub fn triangulations_built() -> u64 {
    TRIANGULATIONS.load(std::sync::atomic::Ordering::Relaxed)
}

pub(crate) static TRIANGULATIONS: std::sync::atomic::AtomicU64 =
    std::sync::atomic::AtomicU64::new(0);

#[cfg(feature = "tessellation")]
pub(crate) fn count_triangulation() {
    TRIANGULATIONS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
}

/// Two-dimensional vector of the workspace's public API (`nalgebra::Vector2<f64>`).
pub type Vec2 = nalgebra::Vector2<f64>;
