//! `swirl.analysis`: the observables of `swirl-analysis` as compute objects, freud's way:
//! configured once, `compute(box, positions, velocities, reset)` per frame, results as arrays.

use crate::frames::InBox;
use crate::value_error;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use swirl_analysis::{ShellResult, VelocityStructure as Structure};

/// The velocity structure factor `G(q) = ⟨|v(q)|²⟩`, `v(q) = N^{-1/2} Σ_j e^{iq·r_j} v_j`
/// (length²/time²), over the shells of the periodic box's q-lattice with `|q| ≤ q_max`
/// (1/length; shells of width `2π/min(Lx, Ly)`), averaged over the frames given to `compute`,
/// with standard errors from `blocks` blocks of consecutive frames.
#[pyclass(module = "swirl._swirl")]
pub(crate) struct VelocityStructure {
    q_max: f64,
    blocks: usize,
    obs: InBox<Structure>,
}

impl VelocityStructure {
    /// The mean and block errors over the frames so far: `min(blocks, frames)` blocks, or the
    /// one frame with NaN errors.
    fn result(&self) -> PyResult<ShellResult> {
        let (s, frames) = (self.obs.get()?, self.obs.frames);
        if frames >= 2 {
            return s.result(self.blocks.min(frames)).map_err(value_error);
        }
        let shells = s.lattice().shells();
        Ok(ShellResult {
            q: shells.iter().map(|h| h.q).collect(),
            centre: shells.iter().map(|h| h.centre).collect(),
            vectors: shells.iter().map(|h| h.count).collect(),
            mean: s.last().map(<[f64]>::to_vec).unwrap_or_default(),
            standard_error: vec![f64::NAN; shells.len()],
            snapshots: frames,
        })
    }
}

#[pymethods]
impl VelocityStructure {
    #[new]
    #[pyo3(signature = (q_max, blocks = 10))]
    fn new(q_max: f64, blocks: usize) -> PyResult<Self> {
        if !(q_max.is_finite() && q_max > 0.0) {
            return Err(PyValueError::new_err(format!(
                "q_max = {q_max}: expected a finite wave number > 0 (1/length)"
            )));
        }
        if blocks < 2 {
            return Err(PyValueError::new_err(format!(
                "blocks = {blocks}: a standard error needs at least 2 blocks of frames"
            )));
        }
        Ok(Self {
            q_max,
            blocks,
            obs: InBox::new(),
        })
    }

    /// Adds one frame: `box = (Lx, Ly)` (length), `positions` and `velocities` of shape `(N, 2)`
    /// (length, length/time). `reset=True` (the default, as freud) starts the average over;
    /// `reset=False` adds to it, in the same box. Returns `self`.
    #[pyo3(signature = (r#box, positions, velocities, reset = true))]
    fn compute<'py>(
        mut slf: PyRefMut<'py, Self>,
        r#box: (f64, f64),
        positions: PyReadonlyArray2<'py, f64>,
        velocities: PyReadonlyArray2<'py, f64>,
        reset: bool,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let q_max = slf.q_max;
        let data = (&positions, &velocities);
        slf.obs
            .add(r#box, data, reset, |b| Structure::new(b, q_max))?;
        Ok(slf)
    }

    /// Frames averaged so far.
    #[getter]
    fn frames(&self) -> usize {
        self.obs.frames
    }

    /// Mean `|q|` of each shell's vectors (1/length).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result()?.q.into_pyarray(py))
    }

    /// Each shell's centre `(s + 1)·2π/min(Lx, Ly)` (1/length).
    #[getter]
    fn shell_centre<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result()?.centre.into_pyarray(py))
    }

    /// Lattice vectors of the half plane in each shell.
    #[getter]
    fn vectors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<usize>>> {
        Ok(self.result()?.vectors.into_pyarray(py))
    }

    /// `G(q)` per shell (length²/time²), the mean over the blocks' frames.
    #[getter(G)]
    fn structure<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result()?.mean.into_pyarray(py))
    }

    /// Standard errors of `G` from blocks of consecutive frames (NaN with one frame).
    #[getter]
    fn standard_error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result()?.standard_error.into_pyarray(py))
    }
}
