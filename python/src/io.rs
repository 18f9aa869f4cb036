//! `swirl.io`: GSD trajectories (HOOMD's schema) read by swirl's own reader, frames as numpy
//! arrays.

use std::path::PathBuf;

use crate::frames::rows;
use numpy::IntoPyArray;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Every frame of the GSD file at `path` as a dict: `step`, `time` (time, or None), `box`
/// (`(Lx, Ly)`, length, or None for an open sheet), `species` (type name per particle),
/// `positions` and, when present, `velocities`, `polarities` (`(N, 2)`; length, length/time,
/// unit vectors), `radii` (length) and `ids`. swirl's own files read back to the bit (their
/// f64 logs); others give the schema's float32 values. A file that cannot be opened raises
/// `OSError`; a file that is not a readable GSD trajectory `ValueError` naming the frame.
#[pyfunction]
pub(crate) fn read_gsd(py: Python<'_>, path: PathBuf) -> PyResult<Vec<Bound<'_, PyDict>>> {
    std::fs::File::open(&path)
        .map_err(|e| PyOSError::new_err(format!("{}: {e}", path.display())))?;
    let (frames, steps) = py
        .allow_threads(|| swirl_io::gsd::read_gsd(&path))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    frames
        .into_iter()
        .zip(steps)
        .map(|(f, step)| {
            let d = PyDict::new(py);
            d.set_item("step", step)?;
            d.set_item("time", f.time)?;
            d.set_item("box", f.domain.map(|[lx, ly]| (lx, ly)))?;
            d.set_item("species", f.species)?;
            d.set_item("positions", rows(py, &f.positions)?)?;
            if let Some(v) = &f.velocities {
                d.set_item("velocities", rows(py, v)?)?;
            }
            if let Some(n) = &f.polarities {
                d.set_item("polarities", rows(py, n)?)?;
            }
            if let Some(r) = f.radii {
                d.set_item("radii", r.into_pyarray(py))?;
            }
            if let Some(ids) = f.ids {
                d.set_item("ids", ids.into_pyarray(py))?;
            }
            Ok(d)
        })
        .collect()
}
