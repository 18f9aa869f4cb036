//! The one protocol of the trajectory observables: each is configured once, fed [`Snapshot`]s
//! in time order through [`TrajectoryObservable::accumulate`], and read at the end.

use swirl_geometry::Vec2;

use crate::Error;

/// One snapshot of a trajectory: borrowed, never copied.
#[derive(Debug, Clone, Copy)]
pub struct Snapshot<'a> {
    /// Time of the snapshot (time units). The time correlations assume equally spaced
    /// snapshots and take the spacing when read.
    pub time: f64,
    /// Positions (length), wrapped or unwrapped; unwrapped ones give true displacements.
    pub positions: &'a [Vec2],
    /// Velocities (length/time), one per position; may be empty for an observable that needs
    /// positions only (the displacements).
    pub velocities: &'a [Vec2],
    /// Stable cell ids, one per position, when cells divide or leave (none: the index is the
    /// id and the cells are the same in every snapshot).
    pub ids: Option<&'a [u64]>,
}

impl<'a> Snapshot<'a> {
    /// A snapshot at time 0 without ids.
    pub fn new(positions: &'a [Vec2], velocities: &'a [Vec2]) -> Self {
        Self {
            time: 0.0,
            positions,
            velocities,
            ids: None,
        }
    }

    /// The same snapshot at `time`.
    pub fn at(self, time: f64) -> Self {
        Self { time, ..self }
    }
}

/// A trajectory observable (freud's compute objects): fed snapshot after snapshot, read at the
/// end by its own `result`.
pub trait TrajectoryObservable {
    /// Adds one snapshot. Observables that follow cells in time (autocorrelation,
    /// displacements) refuse a snapshot whose cell count changed or that carries ids: dividing
    /// cells are not followed yet.
    fn accumulate(&mut self, snapshot: &Snapshot<'_>) -> Result<(), Error>;
}

/// The ids are refused by the observables that follow cells by index.
pub(crate) fn refuse_ids(snapshot: &Snapshot<'_>) -> Result<(), Error> {
    match snapshot.ids {
        None => Ok(()),
        Some(_) => Err(Error::InvalidParameter {
            name: "snapshot ids",
            value: f64::NAN,
            expected: "absent: this observable follows cells by index (no division)",
        }),
    }
}
