//! Active Brownian dynamics for swirl (physics §1): the state of a run, Euler–Maruyama and
//! stochastic-Heun integrators with the exact angle update, FIRE and steepest-descent
//! minimisers, initial packings, a run loop with scheduled observers, and atomic checkpoints.
//!
//! "physics §N" cites the sections of swirl's physics notes: `docs/physics.md` in the repository,
//! [`swirl::physics`](https://docs.rs/swirl-active/latest/swirl/physics/index.html) on docs.rs.
//!
//! Every random number comes from a `rand_pcg` stream fixed by `(seed, purpose, step, chunk)`
//! ([`noise`]), so the same seed gives the same trajectory bit for bit, a restart from a
//! checkpoint continues it exactly, and nothing depends on thread count.
//!
//! ```
//! use swirl_dynamics::{Drive, Integrator, Scheme, State};
//! use swirl_models::{Free, Vec2};
//!
//! // Ten free cells, v0 = 1, τ = 2: each step moves a cell by exactly v0·dt.
//! let drive = Drive::new(1.0, 1.0, 2.0)?;
//! let mut cells = Free::new(10)?;
//! let mut state = State::new(vec![Vec2::zeros(); 10], 42)?;
//! let mut integrator = Integrator::new(drive, 0.01, Scheme::EulerMaruyama, 42)?;
//! integrator.step(&mut state, &mut cells)?;
//! assert!(state.positions.iter().all(|r| (r.norm() - 0.01).abs() < 1e-15));
//! # Ok::<(), swirl_dynamics::Error>(())
//! ```

#![warn(missing_docs)]

mod checkpoint;
mod error;
mod headings;
mod integrate;
mod minimise;
pub mod noise;
mod packing;
mod population;
mod run;
mod trig;

use rand::RngExt;
use swirl_models::Vec2;

pub use checkpoint::{
    read_checkpoint, read_population_checkpoint, write_checkpoint, write_population_checkpoint,
};
pub use error::Error;
pub use integrate::{Alignment, Integrator, MAX_STEP_FRACTION, PARALLEL_CELLS, Scheme};
pub use minimise::{Minimised, Minimiser, minimise};
pub use packing::{
    SoftDiskPacking, SoftDiskRecipe, SpvLayout, SpvPacking, SpvRecipe, soft_disk_packing,
    spv_open_sheet, spv_periodic_packing,
};
pub use population::{DivisionRules, Ledger, Population};
pub use run::{Frame, Observer, continue_run, run, run_population};
/// The active drive (ζ, v0, τ), the same type the mode predictions take.
pub use swirl_models::Drive;

/// The state of a run: positions (unwrapped: never folded into the box, so displacements are
/// real), orientations `θ_i` (radians) and the step counter. The random streams are fixed by
/// the seed and the step, so this is the whole state.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Cell positions.
    pub positions: Vec<Vec2>,
    /// Orientations `θ_i`, `n_i = (cos θ_i, sin θ_i)`.
    pub orientations: Vec<f64>,
    /// Steps taken.
    pub step: u64,
}

impl State {
    /// A state at step 0 with orientations uniform in `[0, 2π)` drawn from `seed`'s streams.
    pub fn new(positions: Vec<Vec2>, seed: u64) -> Result<Self, Error> {
        if positions.is_empty() {
            return Err(Error::InvalidParameter {
                name: "number of cells",
                value: 0.0,
                expected: "at least 1",
            });
        }
        if let Some((i, r)) = positions
            .iter()
            .enumerate()
            .find(|(_, r)| !(r.x.is_finite() && r.y.is_finite()))
        {
            return Err(Error::Geometry(swirl_geometry::Error::NonFinitePosition {
                index: i,
                x: r.x,
                y: r.y,
            }));
        }
        let mut orientations = vec![0.0; positions.len()];
        for (c, chunk) in orientations.chunks_mut(noise::CHUNK).enumerate() {
            let mut rng = noise::stream(seed, noise::Purpose::InitialOrientation, 0, c as u64);
            for th in chunk {
                *th = std::f64::consts::TAU * rng.random::<f64>();
            }
        }
        Ok(Self {
            positions,
            orientations,
            step: 0,
        })
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there are no cells.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }
}
