//! `swirl.experiment`: the PIV workflow's fits (the paper's and the windowed ones, with their
//! intervals) of a series given as numpy arrays or read from a file, the checked way
//! `swirl run` fits a PIV scene; the results handed back as JSON text.

use std::path::PathBuf;

use numpy::PyReadonlyArrayDyn;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use swirl_analysis::{FieldSeries, Units, VelocityField};
use swirl_geometry::Vec2;
use swirl_scene::{PivScene, analyse_piv_series, load_piv_series};

use crate::scene::{scene_error, toml_text};

/// `(T, ny, nx, 2)` vectors (row-major grid, `k = iy·nx + ix`; NaN masked) as frames of the
/// grid of `spacing` `(Δx, Δy)` (length), `frame_interval` apart.
fn series(
    a: &PyReadonlyArrayDyn<'_, f64>,
    spacing: (f64, f64),
    frame_interval: f64,
) -> PyResult<FieldSeries> {
    let v = a.as_array();
    let &[t, ny, nx, 2] = v.shape() else {
        return Err(PyValueError::new_err(format!(
            "velocities: expected shape (frames, ny, nx, 2), got {:?}",
            v.shape()
        )));
    };
    let flat: Vec<f64> = v.iter().copied().collect();
    let per = ny * nx;
    let frames: Result<Vec<VelocityField>, _> = (0..t)
        .map(|f| {
            let vectors = (0..per)
                .map(|k| Vec2::new(flat[2 * (f * per + k)], flat[2 * (f * per + k) + 1]))
                .collect();
            VelocityField::new(nx, ny, [spacing.0, spacing.1], Vec2::zeros(), vectors)
        })
        .collect();
    frames
        .and_then(|f| FieldSeries::new(f, frame_interval))
        .map_err(crate::value_error)
}

/// The PIV scene given as JSON text (its `piv` and `fit` tables), checked as a TOML file of
/// the same tables would be; `name` names it in errors.
fn piv_scene(json: &str, name: &str) -> PyResult<PivScene> {
    PivScene::from_toml(&toml_text(json, name)?, name).map_err(scene_error)
}

/// Fits the series `velocities` (`(T, ny, nx, 2)`, length/time) on a grid of `spacing` as the
/// PIV scene `json` says (its `piv.frame_interval`, `piv.velocity` and `fit`), in `units`
/// `(length, time)`; returns the results' JSON text. Writes nothing.
#[pyfunction]
pub(crate) fn fit_piv_arrays(
    py: Python<'_>,
    velocities: PyReadonlyArrayDyn<'_, f64>,
    spacing: (f64, f64),
    json: &str,
    units: (String, String),
) -> PyResult<String> {
    let scene = piv_scene(json, "<fit>")?;
    let s = series(&velocities, spacing, scene.piv.frame_interval)?;
    let units = Units::new(&units.0, &units.1);
    let r = py
        .allow_threads(|| analyse_piv_series(&scene, &s, &units))
        .map_err(scene_error)?;
    serde_json::to_string(&r).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// Fits the series the PIV scene `json` reads (`piv.csv` or `piv.frames`, relative to `base`)
/// as it says; returns the results' JSON text. Writes nothing.
#[pyfunction]
pub(crate) fn fit_piv_file(py: Python<'_>, json: &str, base: PathBuf) -> PyResult<String> {
    let scene = piv_scene(json, "<fit>")?;
    let r = py
        .allow_threads(|| {
            let (s, units) = load_piv_series(&scene, &base)?;
            analyse_piv_series(&scene, &s, &units)
        })
        .map_err(scene_error)?;
    serde_json::to_string(&r).map_err(|e| PyValueError::new_err(e.to_string()))
}
