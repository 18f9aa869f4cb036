//! `swirl.analysis`'s real-space observables: `C_vv(r)` and the speed distribution.

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use swirl_analysis::{
    Distribution, RadialResult, Snapshot, SpeedDistribution as Speeds, TrajectoryObservable,
    VelocityCorrelation as Correlation,
};
use swirl_geometry::PeriodicBox;

use crate::frames::{InBox, vectors};
use crate::value_error;

/// The equal-time velocity correlation `C_vv(r) = ⟨v_i·v_j⟩` over pairs `i ≠ j` at separation
/// `r` (minimum image; length²/time²), in bins of width `bin_width` up to `r_max` (length; at
/// most half the box), averaged over frames by blocks of `⌊T/B⌋` consecutive frames
/// (`B = min(blocks, frames)`, the last `T mod B` frames left out); standard errors from the
/// blocks (NaN with one). `normalised` divides each frame by its own `⟨|v|²⟩`.
#[pyclass(module = "swirl._swirl")]
pub(crate) struct VelocityCorrelation {
    r_max: f64,
    bin_width: f64,
    blocks: usize,
    obs: InBox<Correlation<PeriodicBox>>,
}

impl VelocityCorrelation {
    fn result(&self) -> PyResult<RadialResult> {
        let c = self.obs.get()?;
        c.result(self.blocks.min(self.obs.frames))
            .map_err(value_error)
    }
}

#[pymethods]
impl VelocityCorrelation {
    #[new]
    #[pyo3(signature = (r_max, bin_width, blocks = 10))]
    fn new(r_max: f64, bin_width: f64, blocks: usize) -> PyResult<Self> {
        if blocks == 0 {
            return Err(PyValueError::new_err(
                "blocks = 0: expected at least 1 block",
            ));
        }
        // The bins checked now by swirl's own constructor, in a box wide enough for any r_max
        // (the half-box limit is the frames' own, checked at compute).
        let side = 4.0 * r_max.abs().max(1.0);
        if let Ok(b) = PeriodicBox::new(side, side) {
            Correlation::new(b, r_max, bin_width).map_err(value_error)?;
        }
        Ok(Self {
            r_max,
            bin_width,
            blocks,
            obs: InBox::new(),
        })
    }

    /// Adds one frame: `box = (Lx, Ly)` (length), `positions`, `velocities` `(N, 2)`.
    /// `reset=True` (the default, as freud) starts over. Returns `self`.
    #[pyo3(signature = (r#box, positions, velocities, reset = true))]
    fn compute<'py>(
        mut slf: PyRefMut<'py, Self>,
        r#box: (f64, f64),
        positions: PyReadonlyArray2<'py, f64>,
        velocities: PyReadonlyArray2<'py, f64>,
        reset: bool,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let (r_max, width) = (slf.r_max, slf.bin_width);
        let data = (&positions, &velocities);
        slf.obs
            .add(r#box, data, reset, |b| Correlation::new(b, r_max, width))?;
        Ok(slf)
    }

    /// Frames accumulated.
    #[getter]
    fn frames(&self) -> usize {
        self.obs.frames
    }

    /// Bin centres `(k + ½)·bin_width` (length).
    #[getter]
    fn r<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result()?.r.into_pyarray(py))
    }

    /// `C_vv(r)` per bin (length²/time²; NaN in a bin without pairs).
    #[getter(C)]
    fn correlation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result()?.mean.into_pyarray(py))
    }

    /// Standard errors of `C` from the blocks (NaN with one block).
    #[getter]
    fn standard_error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result()?.standard_error.into_pyarray(py))
    }

    /// `C_vv(r)/⟨|v|²⟩`, each frame by its own mean square velocity (dimensionless).
    #[getter]
    fn normalised<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result()?.normalised.into_pyarray(py))
    }

    /// Standard errors of `normalised`.
    #[getter]
    fn normalised_standard_error<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result()?.normalised_standard_error.into_pyarray(py))
    }

    /// Unordered pairs `i < j` counted in each bin over the frames used.
    #[getter]
    fn pairs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result()?.pairs.into_pyarray(py))
    }
}

/// The distribution of `s = |v|/√⟨|v|²⟩` (each frame by its own mean square velocity) in
/// `bins` bins over `[0, s_max)`: the probability density `p(s)` (`Σ p Δs` is the fraction
/// inside the range) and the fraction beyond.
#[pyclass(module = "swirl._swirl")]
pub(crate) struct SpeedDistribution {
    bins: usize,
    s_max: f64,
    inner: Speeds,
}

impl SpeedDistribution {
    fn result(&self) -> PyResult<Distribution> {
        self.inner.result().map_err(value_error)
    }
}

#[pymethods]
impl SpeedDistribution {
    #[new]
    #[pyo3(signature = (bins = 40, s_max = 4.0))]
    fn new(bins: usize, s_max: f64) -> PyResult<Self> {
        Ok(Self {
            bins,
            s_max,
            inner: Speeds::new(bins, s_max).map_err(value_error)?,
        })
    }

    /// Adds one frame of `velocities` `(N, 2)` (length/time). `reset=True` starts over.
    #[pyo3(signature = (velocities, reset = true))]
    fn compute<'py>(
        mut slf: PyRefMut<'py, Self>,
        velocities: PyReadonlyArray2<'py, f64>,
        reset: bool,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let v = vectors("velocities", &velocities)?;
        if reset {
            slf.inner = Speeds::new(slf.bins, slf.s_max).map_err(value_error)?;
        }
        slf.inner
            .accumulate(&Snapshot::new(&v, &v))
            .map_err(value_error)?;
        Ok(slf)
    }

    /// Bin centres of `s` (dimensionless).
    #[getter]
    fn s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result()?.s.into_pyarray(py))
    }

    /// Probability density `p(s)` per bin.
    #[getter]
    fn density<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result()?.density.into_pyarray(py))
    }

    /// Fraction of samples with `s ≥ s_max`.
    #[getter]
    fn beyond(&self) -> PyResult<f64> {
        Ok(self.result()?.beyond)
    }

    /// Cell velocities counted.
    #[getter]
    fn samples(&self) -> PyResult<u64> {
        Ok(self.result()?.samples)
    }
}
