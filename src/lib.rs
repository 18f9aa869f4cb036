//! swirl: mechanics of dense active matter and confluent cell sheets.
//!
//! This facade re-exports the workspace's crates: six libraries (geometry, models, dynamics,
//! modes, continuum, analysis), the file formats ([`io`]), scenes ([`scene`]: a TOML file naming
//! the model, the dynamics, what to measure and what to predict) and sweeps ([`sweep`]); it holds
//! the `swirl` command ([`cli`]) and the comparisons the cross-crate tests and validation share
//! ([`compare`]). The cross-crate tests live in `tests/`.
//!
//! ```
//! use swirl::geometry::{PeriodicBox, Tessellation, Vec2};
//! let tiles = Tessellation::periodic(&PeriodicBox::square(1.0)?, &[Vec2::new(0.5, 0.5)])?;
//! assert!((tiles.area(0).unwrap() - 1.0).abs() < 1e-12);
//! # Ok::<(), swirl::geometry::Error>(())
//! ```

pub use swirl_analysis as analysis;
pub use swirl_continuum as continuum;
pub use swirl_dynamics as dynamics;
pub use swirl_geometry as geometry;
pub use swirl_io as io;
pub use swirl_models as models;
pub use swirl_modes as modes;
pub use swirl_scene as scene;
pub use swirl_sweep as sweep;

#[cfg(feature = "cli")]
pub mod cli;
pub mod compare;

/// The physics and conventions swirl implements, cited in the code as "physics §N" (the
/// repository's `docs/physics.md`).
#[doc = include_str!("../docs/physics.md")]
pub mod physics {}
