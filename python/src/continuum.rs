//! `swirl.continuum`: the continuum theory of `swirl-continuum` on numpy arrays.

use numpy::{PyArrayDyn, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use swirl_continuum::{ActiveNoise, Cutoff, Elastic as Solid, Estimate};

use crate::{map_array, value_error};

/// A continuum active elastic solid (physics §5): friction `ζ`, self-propulsion speed `v0`
/// (length/time), persistence time `τ` (time), bulk and shear moduli `B`, `μ` (force/length per
/// cell, as the modes give them), cell size `a` (length) and the wave-number cut-off `q_m`:
/// `"paper"` (`2π/a`), `"mode_count"` (`2√π/a`) or a number (1/length).
#[pyclass(frozen, module = "swirl._swirl")]
pub(crate) struct Elastic {
    inner: Solid,
}

/// The cut-off from Python: `"paper"`, `"mode_count"` or a positive number.
fn cutoff(obj: &Bound<'_, PyAny>) -> PyResult<Cutoff> {
    if let Ok(name) = obj.extract::<String>() {
        return match name.as_str() {
            "paper" => Ok(Cutoff::Paper),
            "mode_count" => Ok(Cutoff::ModeCount),
            other => Err(PyValueError::new_err(format!(
                "cutoff = {other:?}: expected \"paper\" (q_m = 2π/a), \"mode_count\" \
                 (q_m = 2√π/a) or a wave number"
            ))),
        };
    }
    Ok(Cutoff::Value(obj.extract::<f64>()?))
}

impl Elastic {
    /// `part` (the value or the error) of the autocorrelation's quadrature at every lag.
    fn autocorrelation<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArrayDyn<'py, f64>,
        part: fn(Estimate) -> f64,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let p = self.inner;
        map_array(py, t, move |t| {
            swirl_continuum::velocity_autocorrelation(&p, t).map(part)
        })
    }
}

#[pymethods]
impl Elastic {
    #[new]
    #[pyo3(signature = (*, friction, speed, persistence_time, bulk_modulus, shear_modulus, cell_size, cutoff = None))]
    fn new(
        friction: f64,
        speed: f64,
        persistence_time: f64,
        bulk_modulus: f64,
        shear_modulus: f64,
        cell_size: f64,
        cutoff: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let noise = ActiveNoise::new(friction, speed, persistence_time).map_err(value_error)?;
        let cut = cutoff.map_or(Ok(Cutoff::Paper), self::cutoff)?;
        let inner =
            Solid::new(noise, bulk_modulus, shear_modulus, cell_size, cut).map_err(value_error)?;
        Ok(Self { inner })
    }

    /// `ξ_T = √(μτ/ζ)` (length).
    #[getter]
    fn xi_transverse(&self) -> f64 {
        self.inner.xi_transverse()
    }

    /// `ξ_L = √((B + μ)τ/ζ)` (length).
    #[getter]
    fn xi_longitudinal(&self) -> f64 {
        self.inner.xi_longitudinal()
    }

    /// The cut-off `q_m` (1/length).
    #[getter]
    fn q_max(&self) -> f64 {
        self.inner.q_max()
    }

    /// `G(q) = (v0²/2) [1/(1 + ξ_L² q²) + 1/(1 + ξ_T² q²)]` (length²/time²) at every `q ≥ 0`
    /// (1/length) of the array.
    fn velocity_structure<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let p = self.inner;
        map_array(py, q, move |q| swirl_continuum::velocity_structure(&p, q))
    }

    /// `⟨|v|²⟩ = (v0² a²/8π) [ξ_L⁻² ln(1 + ξ_L² q_m²) + ξ_T⁻² ln(1 + ξ_T² q_m²)]`
    /// (length²/time²).
    fn mean_square_velocity(&self) -> f64 {
        swirl_continuum::mean_square_velocity(&self.inner)
    }

    /// `C_vv(r) = (a² v0²/4π) [K0(r/ξ_L)/ξ_L² + K0(r/ξ_T)/ξ_T²]` (length²/time²) at every
    /// `r > 0` (length) of the array; valid for `r ≳ a`.
    fn velocity_correlation<'py>(
        &self,
        py: Python<'py>,
        r: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let p = self.inner;
        map_array(py, r, move |r| swirl_continuum::velocity_correlation(&p, r))
    }

    /// `⟨v(t)·v(0)⟩` (length²/time²) at every lag `t ≥ 0` (time) of the array, by adaptive
    /// quadrature (physics §5); its absolute error estimates are
    /// [`Elastic::velocity_autocorrelation_error`].
    fn velocity_autocorrelation<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.autocorrelation(py, t, |e| e.value)
    }

    /// The quadrature's absolute error estimate of `velocity_autocorrelation` at every lag.
    fn velocity_autocorrelation_error<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.autocorrelation(py, t, |e| e.error)
    }

    fn __repr__(&self) -> String {
        let n = self.inner.noise();
        format!(
            "Elastic(friction={}, speed={}, persistence_time={}, bulk_modulus={}, \
             shear_modulus={}, cell_size={}, q_max={})",
            n.friction(),
            n.speed(),
            n.persistence_time(),
            self.inner.bulk_modulus(),
            self.inner.shear_modulus(),
            self.inner.cell_size(),
            self.inner.q_max()
        )
    }
}
