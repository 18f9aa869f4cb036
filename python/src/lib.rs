//! Python bindings of swirl (`import swirl`), the errors as `ValueError` carrying swirl's
//! message: the continuum theory of `swirl-continuum` (physics §5 of `docs/physics.md`) on numpy
//! arrays of any shape, and the observables of `swirl-analysis` as compute objects (configured
//! once, fed frame by frame), and scenes run the checked way the command runs them. The Python
//! package (`python/swirl/`) wraps them as `swirl.continuum`, `swirl.analysis` and
//! `swirl.scene`.

use numpy::ndarray::ArrayD;
use numpy::{IntoPyArray, PyArrayDyn, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

mod analysis;
mod continuum;
mod experiment;
mod frames;
mod io;
mod modes;
mod pairs;
mod scene;
mod time;

/// swirl's error as a Python `ValueError` (every continuum and analysis error is bad input).
pub(crate) fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// `f` of every element of `x` (same shape), with the GIL released; the first error raised.
pub(crate) fn map_array<'py>(
    py: Python<'py>,
    x: PyReadonlyArrayDyn<'py, f64>,
    f: impl Fn(f64) -> Result<f64, swirl_continuum::Error> + Send + Sync,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let view = x.as_array();
    let shape = view.shape().to_vec();
    // The view reads numpy's buffer in place (no copy, any strides), without the GIL.
    let out: Result<Vec<f64>, _> = py.allow_threads(|| view.iter().map(|&v| f(v)).collect());
    let out = ArrayD::from_shape_vec(shape, out.map_err(value_error)?)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(out.into_pyarray(py))
}

/// The extension module `swirl._swirl`.
#[pymodule]
fn _swirl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<continuum::Elastic>()?;
    m.add_class::<analysis::VelocityStructure>()?;
    m.add_class::<pairs::VelocityCorrelation>()?;
    m.add_class::<pairs::SpeedDistribution>()?;
    m.add_class::<time::VelocityAutocorrelation>()?;
    m.add_class::<time::MeanSquareDisplacement>()?;
    m.add_class::<time::SelfIntermediateScattering>()?;
    m.add_class::<modes::Minimum>()?;
    m.add_class::<modes::SoftDisks>()?;
    m.add_class::<modes::Spv>()?;
    m.add_function(wrap_pyfunction!(scene::run_scene_file, m)?)?;
    m.add_function(wrap_pyfunction!(scene::run_scene_json, m)?)?;
    m.add_function(wrap_pyfunction!(io::read_gsd, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::fit_piv_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::fit_piv_file, m)?)?;
    Ok(())
}
