//! `swirl.analysis`'s time correlations of cells followed by index: the velocity
//! autocorrelation, the mean square displacement and `F_s(q, t)` with `τ_α`.

use std::sync::OnceLock;

use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use swirl_analysis::{
    Displacements, Lags, Relaxation, Snapshot, TimeCorrelation, TrajectoryObservable,
    VelocityAutocorrelation as Autocorrelation, isotropic_wave_vectors, relaxation_time,
    wave_shell,
};
use swirl_geometry::{PeriodicBox, Vec2};

use crate::frames::{frames, periodic};
use crate::value_error;

/// `F_s`'s wave vectors when no count is given (swirl's scenes' default).
const MAX_VECTORS: usize = 32;

/// The lags `0 … max_lag` frames `dt` apart (time) with `blocks` blocks of time origins, and
/// the result read once after the last `compute` (`cache`, emptied by each `compute`).
struct Read {
    lags: Lags,
    cache: OnceLock<TimeCorrelation>,
}

impl Read {
    fn new(max_lag: usize, dt: f64, blocks: usize) -> PyResult<Self> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(PyValueError::new_err(format!(
                "dt = {dt}: expected a finite time between frames > 0"
            )));
        }
        if blocks < 2 {
            return Err(PyValueError::new_err(format!(
                "blocks = {blocks}: a standard error needs at least 2 blocks of time origins"
            )));
        }
        Ok(Self {
            lags: Lags::new(max_lag, dt).with_blocks(blocks),
            cache: OnceLock::new(),
        })
    }

    /// The result, computed (without the GIL) on the first read after a `compute`.
    fn get(
        &self,
        py: Python<'_>,
        f: impl FnOnce(Lags) -> Result<TimeCorrelation, swirl_analysis::Error> + Send,
    ) -> PyResult<&TimeCorrelation> {
        if self.cache.get().is_none() {
            let lags = self.lags;
            let r = py.allow_threads(|| f(lags)).map_err(value_error)?;
            let _ = self.cache.set(r);
        }
        Ok(self.cache.get().expect("set above"))
    }
}

/// Feeds `frames` (from a `(N, 2)` or `(T, N, 2)` array) to `obs`, starting it over with
/// `fresh` when `reset`; the GIL released.
fn feed<O: TrajectoryObservable + Send>(
    py: Python<'_>,
    obs: &mut O,
    frames: &[Vec<Vec2>],
    (reset, fresh): (bool, impl FnOnce() -> O),
) -> PyResult<()> {
    if reset {
        *obs = fresh();
    }
    py.allow_threads(|| {
        frames
            .iter()
            .try_for_each(|f| obs.accumulate(&Snapshot::new(f, f)))
    })
    .map_err(value_error)
}

/// The velocity autocorrelation `⟨v_i(t0 + t)·v_i(t0)⟩` (length²/time²) over cells and every
/// time origin, lags `0 … max_lag` frames `dt` apart, standard errors from `blocks` blocks of
/// consecutive time origins; `normalised` divides by its lag-0 value. Cells are followed by
/// index (the same cells in every frame).
#[pyclass(module = "swirl._swirl")]
pub(crate) struct VelocityAutocorrelation {
    read: Read,
    inner: Autocorrelation,
    frames: usize,
}

#[pymethods]
impl VelocityAutocorrelation {
    #[new]
    #[pyo3(signature = (max_lag, dt = 1.0, blocks = 10))]
    fn new(max_lag: usize, dt: f64, blocks: usize) -> PyResult<Self> {
        Ok(Self {
            read: Read::new(max_lag, dt, blocks)?,
            inner: Autocorrelation::new(),
            frames: 0,
        })
    }

    /// Adds `velocities`: one frame `(N, 2)` or a trajectory `(T, N, 2)` (length/time), in
    /// time order. `reset=True` (the default) starts over. Returns `self`.
    #[pyo3(signature = (velocities, reset = true))]
    fn compute<'py>(
        mut slf: PyRefMut<'py, Self>,
        velocities: PyReadonlyArrayDyn<'py, f64>,
        reset: bool,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let v = frames("velocities", &velocities)?;
        let this = &mut *slf;
        this.read.cache = OnceLock::new();
        feed(
            velocities.py(),
            &mut this.inner,
            &v,
            (reset, Autocorrelation::new),
        )?;
        this.frames = if reset {
            v.len()
        } else {
            this.frames + v.len()
        };
        Ok(slf)
    }

    /// Frames accumulated.
    #[getter]
    fn frames(&self) -> usize {
        self.frames
    }

    /// Lag times `l·dt` (time).
    #[getter]
    fn lag<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result(py)?.lag.clone().into_pyarray(py))
    }

    /// `⟨v(t)·v(0)⟩` per lag (length²/time²).
    #[getter(C)]
    fn value<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result(py)?.value.clone().into_pyarray(py))
    }

    /// Standard errors from the blocks of time origins.
    #[getter]
    fn standard_error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result(py)?.standard_error.clone().into_pyarray(py))
    }

    /// `⟨v(t)·v(0)⟩/⟨|v|²⟩` (dimensionless).
    #[getter]
    fn normalised<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result(py)?.normalised().into_pyarray(py))
    }
}

impl VelocityAutocorrelation {
    fn result(&self, py: Python<'_>) -> PyResult<&TimeCorrelation> {
        let inner = &self.inner;
        self.read.get(py, |lags| inner.result(lags))
    }
}

/// Unwrapped trajectories: positions given folded into `box` (or in the open plane, `None`),
/// each step the minimum image of the change since the previous frame; the centre-of-mass
/// drift removed unless `keep_drift`.
struct Paths {
    domain: Option<PeriodicBox>,
    keep_drift: bool,
    inner: Displacements,
    frames: usize,
}

impl Paths {
    fn new(sides: Option<(f64, f64)>, keep_drift: bool) -> PyResult<Self> {
        let domain = sides.map(periodic).transpose()?;
        Ok(Self {
            domain,
            keep_drift,
            inner: Displacements::new(domain).keep_drift(keep_drift),
            frames: 0,
        })
    }

    fn add(
        &mut self,
        py: Python<'_>,
        positions: &PyReadonlyArrayDyn<'_, f64>,
        reset: bool,
    ) -> PyResult<()> {
        let r = frames("positions", positions)?;
        let (domain, keep) = (self.domain, self.keep_drift);
        let fresh = move || Displacements::new(domain).keep_drift(keep);
        feed(py, &mut self.inner, &r, (reset, fresh))?;
        self.frames = if reset {
            r.len()
        } else {
            self.frames + r.len()
        };
        Ok(())
    }
}

/// The mean square displacement `⟨|Δr(t)|²⟩` (length²) over cells and every time origin, lags
/// `0 … max_lag` frames `dt` apart, standard errors from `blocks` blocks of time origins; the
/// centre-of-mass drift removed unless `keep_drift`. Positions may be folded into `box`.
#[pyclass(module = "swirl._swirl")]
pub(crate) struct MeanSquareDisplacement {
    read: Read,
    paths: Paths,
}

#[pymethods]
impl MeanSquareDisplacement {
    #[new]
    #[pyo3(signature = (max_lag, dt = 1.0, r#box = None, blocks = 10, keep_drift = false))]
    fn new(
        max_lag: usize,
        dt: f64,
        r#box: Option<(f64, f64)>,
        blocks: usize,
        keep_drift: bool,
    ) -> PyResult<Self> {
        Ok(Self {
            read: Read::new(max_lag, dt, blocks)?,
            paths: Paths::new(r#box, keep_drift)?,
        })
    }

    /// Adds `positions`: one frame `(N, 2)` or a trajectory `(T, N, 2)` (length), in time
    /// order. `reset=True` (the default) starts over. Returns `self`.
    #[pyo3(signature = (positions, reset = true))]
    fn compute<'py>(
        mut slf: PyRefMut<'py, Self>,
        positions: PyReadonlyArrayDyn<'py, f64>,
        reset: bool,
    ) -> PyResult<PyRefMut<'py, Self>> {
        slf.read.cache = OnceLock::new();
        slf.paths.add(positions.py(), &positions, reset)?;
        Ok(slf)
    }

    /// Frames accumulated.
    #[getter]
    fn frames(&self) -> usize {
        self.paths.frames
    }

    /// Lag times `l·dt` (time).
    #[getter]
    fn lag<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result(py)?.lag.clone().into_pyarray(py))
    }

    /// The MSD per lag (length²).
    #[getter]
    fn msd<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result(py)?.value.clone().into_pyarray(py))
    }

    /// Standard errors from the blocks of time origins (0 at lag 0).
    #[getter]
    fn standard_error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result(py)?.standard_error.clone().into_pyarray(py))
    }
}

impl MeanSquareDisplacement {
    fn result(&self, py: Python<'_>) -> PyResult<&TimeCorrelation> {
        let inner = &self.paths.inner;
        self.read
            .get(py, |lags| inner.mean_square_displacement(lags))
    }
}

/// The self-intermediate scattering function
/// `F_s(q, t) = ⟨N⁻¹ Σ_j cos(q·Δr_j(t))⟩` over cells, time origins and wave vectors of modulus
/// `q` (1/length): in a periodic `box` the lattice shell `|q ± π/L|`, `L = min(Lx, Ly)`, in the
/// open plane `max_vectors` directions evenly spaced in `[0, π)`; thinned to `max_vectors`
/// evenly spaced in angle. `τ_α` is the first lag time with `F_s < 0.5`. Drift removed unless
/// `keep_drift`.
#[pyclass(module = "swirl._swirl")]
pub(crate) struct SelfIntermediateScattering {
    read: Read,
    paths: Paths,
    vectors: Vec<Vec2>,
}

#[pymethods]
impl SelfIntermediateScattering {
    #[new]
    #[pyo3(signature = (q, max_lag, dt = 1.0, r#box = None, blocks = 10, keep_drift = false))]
    fn new(
        q: f64,
        max_lag: usize,
        dt: f64,
        r#box: Option<(f64, f64)>,
        blocks: usize,
        keep_drift: bool,
    ) -> PyResult<Self> {
        if !(q.is_finite() && q > 0.0) {
            return Err(PyValueError::new_err(format!(
                "q = {q}: expected a finite wave number > 0 (1/length)"
            )));
        }
        let paths = Paths::new(r#box, keep_drift)?;
        let vectors = match paths.domain {
            Some(b) => {
                let width = std::f64::consts::TAU / b.lx().min(b.ly());
                wave_shell(&b, q, width, MAX_VECTORS)
                    .map_err(value_error)?
                    .vectors
            }
            None => isotropic_wave_vectors(q, MAX_VECTORS),
        };
        Ok(Self {
            read: Read::new(max_lag, dt, blocks)?,
            paths,
            vectors,
        })
    }

    /// Adds `positions`: one frame `(N, 2)` or a trajectory `(T, N, 2)` (length), in time
    /// order. `reset=True` (the default) starts over. Returns `self`.
    #[pyo3(signature = (positions, reset = true))]
    fn compute<'py>(
        mut slf: PyRefMut<'py, Self>,
        positions: PyReadonlyArrayDyn<'py, f64>,
        reset: bool,
    ) -> PyResult<PyRefMut<'py, Self>> {
        slf.read.cache = OnceLock::new();
        slf.paths.add(positions.py(), &positions, reset)?;
        Ok(slf)
    }

    /// Frames accumulated.
    #[getter]
    fn frames(&self) -> usize {
        self.paths.frames
    }

    /// The wave vectors averaged over, `(K, 2)` (1/length).
    #[getter]
    fn wave_vectors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> = self.vectors.iter().map(|q| vec![q.x, q.y]).collect();
        PyArray2::from_vec2(py, &rows).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Lag times `l·dt` (time).
    #[getter]
    fn lag<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result(py)?.lag.clone().into_pyarray(py))
    }

    /// `F_s(q, t)` per lag (dimensionless; 1 at lag 0).
    #[getter(F_s)]
    fn value<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result(py)?.value.clone().into_pyarray(py))
    }

    /// Standard errors from the blocks of time origins (0 at lag 0).
    #[getter]
    fn standard_error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.result(py)?.standard_error.clone().into_pyarray(py))
    }

    /// `τ_α` (time): the first lag time with `F_s < 0.5`, or the longest lag when `F_s` never
    /// falls below it (then `tau_alpha_reached` is false and `τ_α` is a lower bound).
    #[getter]
    fn tau_alpha(&self, py: Python<'_>) -> PyResult<f64> {
        Ok(match relaxation_time(self.result(py)?) {
            Relaxation::Reached(t) | Relaxation::AtLeast(t) => t,
        })
    }

    /// Whether `F_s` fell below 0.5 within the lags.
    #[getter]
    fn tau_alpha_reached(&self, py: Python<'_>) -> PyResult<bool> {
        Ok(matches!(
            relaxation_time(self.result(py)?),
            Relaxation::Reached(_)
        ))
    }
}

impl SelfIntermediateScattering {
    fn result(&self, py: Python<'_>) -> PyResult<&TimeCorrelation> {
        let (inner, q) = (&self.paths.inner, &self.vectors);
        self.read
            .get(py, |lags| inner.self_intermediate_scattering(q, lags))
    }
}
