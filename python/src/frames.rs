//! numpy arrays of 2-vectors as swirl's frames: `(N, 2)` one frame, `(T, N, 2)` a trajectory.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use swirl_analysis::{Snapshot, TrajectoryObservable};
use swirl_geometry::{PeriodicBox, Vec2};

use crate::value_error;

/// `(N, 2)` float64 rows of 2-vectors (a new array, for results).
pub(crate) fn rows<'py>(py: Python<'py>, v: &[Vec2]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flat_map(|p| [p.x, p.y]).collect();
    PyArray1::from_vec(py, flat).reshape([v.len(), 2])
}

/// `(N, 2)` float64 rows as 2-vectors (one copy of 16 bytes per cell, which the ~N·N_q sums
/// of any observable dwarf), or a `ValueError` naming `what` and the shape.
pub(crate) fn vectors(what: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Vec2>> {
    let v = a.as_array();
    if v.ncols() != 2 {
        return Err(PyValueError::new_err(format!(
            "{what}: expected shape (N, 2), got {:?}",
            v.shape()
        )));
    }
    Ok(v.rows()
        .into_iter()
        .map(|r| Vec2::new(r[0], r[1]))
        .collect())
}

/// One frame `(N, 2)` or a trajectory `(T, N, 2)` (frame-major) as frames of 2-vectors; any
/// other shape is a `ValueError` naming `what`.
pub(crate) fn frames(what: &str, a: &PyReadonlyArrayDyn<'_, f64>) -> PyResult<Vec<Vec<Vec2>>> {
    let v = a.as_array();
    let shape = v.shape();
    let bad = || {
        PyValueError::new_err(format!(
            "{what}: expected shape (N, 2) for one frame or (T, N, 2) for a trajectory, got \
             {shape:?}"
        ))
    };
    let (t, n) = match *shape {
        [n, 2] => (1, n),
        [t, n, 2] => (t, n),
        _ => return Err(bad()),
    };
    let flat: Vec<f64> = v.iter().copied().collect();
    Ok((0..t)
        .map(|f| {
            (0..n)
                .map(|j| Vec2::new(flat[2 * (f * n + j)], flat[2 * (f * n + j) + 1]))
                .collect()
        })
        .collect())
}

/// The periodic box `(Lx, Ly)` (length), or a `ValueError` with swirl's message.
pub(crate) fn periodic(sides: (f64, f64)) -> PyResult<PeriodicBox> {
    PeriodicBox::new(sides.0, sides.1).map_err(value_error)
}

/// An observable of frames in one periodic box, fed by `compute(box, positions, velocities,
/// reset)`: started over (by `make`) on `reset` or at the first frame, and refusing a frame in
/// another box without `reset`.
pub(crate) struct InBox<O> {
    sides: Option<(f64, f64)>,
    inner: Option<O>,
    /// Frames fed since the last start.
    pub(crate) frames: usize,
}

impl<O: TrajectoryObservable + Send> InBox<O> {
    pub(crate) fn new() -> Self {
        Self {
            sides: None,
            inner: None,
            frames: 0,
        }
    }

    /// Adds one frame of `(positions, velocities)` `(N, 2)` in the box `sides`, the GIL
    /// released; starts over with `make(box)` when `reset` or at the first frame.
    pub(crate) fn add(
        &mut self,
        sides: (f64, f64),
        (positions, velocities): (&PyReadonlyArray2<'_, f64>, &PyReadonlyArray2<'_, f64>),
        reset: bool,
        make: impl FnOnce(PeriodicBox) -> Result<O, swirl_analysis::Error>,
    ) -> PyResult<()> {
        if !reset && self.sides.is_some_and(|s| s != sides) {
            return Err(PyValueError::new_err(format!(
                "box {sides:?} differs from the frames' so far {:?}: reset=True to start over",
                self.sides.unwrap_or_default()
            )));
        }
        let (r, v) = (
            vectors("positions", positions)?,
            vectors("velocities", velocities)?,
        );
        if reset || self.inner.is_none() {
            self.inner = Some(make(periodic(sides)?).map_err(value_error)?);
            self.sides = Some(sides);
            self.frames = 0;
        }
        let o = self.inner.as_mut().expect("made above");
        positions
            .py()
            .allow_threads(|| o.accumulate(&Snapshot::new(&r, &v)))
            .map_err(value_error)?;
        self.frames += 1;
        Ok(())
    }

    /// The observable, once a frame was fed.
    pub(crate) fn get(&self) -> PyResult<&O> {
        self.inner
            .as_ref()
            .ok_or_else(|| PyValueError::new_err("no frame yet: call compute(...) first"))
    }
}
