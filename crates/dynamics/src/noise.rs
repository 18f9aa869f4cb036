//! Reproducible random streams.
//!
//! Every random number of a run comes from a `rand_pcg::Pcg64` stream determined by
//! `(seed, purpose, step, chunk)`: the stream of chunk `c` (cells `256c … 256c + 255`) at step `n`
//! is `Pcg64::new(mix(seed, purpose, n), c)`. Nothing is carried from step to step, so a
//! checkpoint needs only the step counter, and results do not depend on thread count or order.

use rand_pcg::Pcg64;

/// Cells per random stream.
pub const CHUNK: usize = 256;

/// What a stream is used for; distinct purposes never share a stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Purpose {
    /// Rotational noise of the orientations.
    Rotation = 1,
    /// Initial orientations.
    InitialOrientation = 2,
    /// Initial positions and per-cell parameters of a packing.
    Packing = 3,
    /// Translational noise of passive Brownian motion.
    Translation = 4,
    /// Division and extrusion draws of a population attempt.
    Population = 5,
    /// The choice of tracer cells.
    Tracers = 6,
}

/// splitmix64 finaliser.
#[inline]
fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The stream for `(seed, purpose, step, chunk)`.
pub fn stream(seed: u64, purpose: Purpose, step: u64, chunk: u64) -> Pcg64 {
    let a = splitmix(seed ^ splitmix(purpose as u64));
    let b = splitmix(a ^ splitmix(step.wrapping_add(0x5851_f42d_4c95_7f2d)));
    let state = ((a as u128) << 64) | b as u128;
    Pcg64::new(state, chunk as u128)
}
