//! numpy arrays of 2-vectors as swirl's frames: `(N, 2)` one frame, `(T, N, 2)` a trajectory.

use numpy::{PyReadonlyArray2, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use swirl_geometry::{PeriodicBox, Vec2};

use crate::value_error;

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
