//! `swirl.modes`: the normal modes of a soft-disk packing or a periodic SPV sheet at its
//! minimum (physics §3–§5): the mode-predicted `G(q)` and `⟨|v|²⟩` of the active dynamics, and
//! the moduli by every route.

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use swirl_dynamics::{Minimiser, minimise};
use swirl_geometry::{PeriodicBox, QLattice, Vec2};
use swirl_models::{BlockHessian, Potential, SoftDisks as Disks, Spv as SpvModel, SpvCells};
use swirl_modes::{
    Chain, Drive, ModePredictor, Moduli, Solver, check_minimum, moduli, moduli_from_strain,
    moduli_per_component, moduli_through_origin,
};

use crate::frames::{periodic, rows, vectors};
use crate::value_error;

/// `(mean |q| per shell, values per shell)`.
type Shells<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// FIRE iterations allowed to relax a packing.
const MAX_ITERATIONS: u64 = 2_000_000;

/// The potential a [`Minimum`] was relaxed in, to build again in a strained box.
enum Model {
    Disks { radii: Vec<f64>, stiffness: f64 },
    Spv(SpvCells),
}

impl Model {
    fn make(&self, b: PeriodicBox) -> Result<Box<dyn Potential + Send>, swirl_models::Error> {
        Ok(match self {
            Model::Disks { radii, stiffness } => {
                Box::new(Disks::new(b, radii.clone(), *stiffness)?)
            }
            Model::Spv(cells) => Box::new(SpvModel::periodic(b, cells.clone())?),
        })
    }
}

/// A configuration at its minimum in a periodic box: the positions, the Hessian there and the
/// model; the base of [`SoftDisks`] and [`Spv`], which give everything the modes give.
#[pyclass(module = "swirl._swirl", subclass)]
pub(crate) struct Minimum {
    domain: PeriodicBox,
    positions: Vec<Vec2>,
    hessian: BlockHessian,
    model: Model,
}

impl Minimum {
    /// Relaxes the model from `positions` by FIRE to `max |F| ≤ tolerance` (unless `!relax`),
    /// checks the minimum and takes the Hessian there, with the GIL released.
    fn of(
        py: Python<'_>,
        (domain, model): (PeriodicBox, Model),
        mut r: Vec<Vec2>,
        (relax, tolerance): (bool, f64),
    ) -> PyResult<Self> {
        let mut potential = model.make(domain).map_err(value_error)?;
        let hessian = py.allow_threads(|| -> Result<BlockHessian, String> {
            let potential = &mut *potential;
            if relax {
                minimise(
                    potential,
                    &mut r,
                    Minimiser::Fire,
                    tolerance,
                    MAX_ITERATIONS,
                )
                .map_err(|e| format!("relaxing the configuration: {e}"))?;
            }
            check_minimum(potential, &r, 1e-6 + 10.0 * tolerance).map_err(|e| e.to_string())?;
            potential.hessian(&r).map_err(|e| e.to_string())
        });
        Ok(Self {
            domain,
            positions: r,
            hessian: hessian.map_err(PyValueError::new_err)?,
            model,
        })
    }
}

#[pymethods]
impl Minimum {
    /// The positions at the minimum, `(N, 2)` (length).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, &self.positions)
    }

    /// The Hessian `∂²V/∂r_i∂r_j` at the minimum as a dense `(2N, 2N)` array (force/length),
    /// coordinates ordered `(x_0, y_0, x_1, y_1, …)`.
    fn hessian<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = 2 * self.positions.len();
        PyArray1::from_vec(py, self.hessian.to_dense()).reshape([m, m])
    }

    /// The mode-predicted `G(q)` (length²/time²) of the active dynamics with `drive = (ζ, v0,
    /// τ)`, per lattice vector `G = (v0²/2N) Σ_ν |e_ν(q)|² w(λ_ν)` shell-averaged over
    /// `0 < |q| ≤ q_max`: `(mean |q| per shell, G)`. `chain`: `"continuous"` time, or the
    /// `"euler"` / `"heun"` chain a run with step `dt` integrates; `solver`: `"sparse"`
    /// (Cholesky, no eigendecomposition), `"dense"` or `"auto"`.
    #[pyo3(signature = (q_max, drive, chain = "continuous", dt = None, solver = "auto"))]
    fn structure<'py>(
        &self,
        py: Python<'py>,
        q_max: f64,
        drive: (f64, f64, f64),
        chain: &str,
        dt: Option<f64>,
        solver: &str,
    ) -> PyResult<Shells<'py>> {
        let p = predictor(drive, (chain, dt), solver)?;
        let lattice = QLattice::new(&self.domain, q_max).map_err(value_error)?;
        let g = py
            .allow_threads(|| p.structure(&self.hessian, &lattice, &self.domain, &self.positions))
            .map_err(value_error)?;
        let q: Vec<f64> = lattice.shells().iter().map(|s| s.q).collect();
        Ok((
            q.into_pyarray(py),
            lattice.radial_average(&g).into_pyarray(py),
        ))
    }

    /// The mode-predicted `⟨|v|²⟩ = N⁻¹ Σ_ν w(λ_ν)` (length²/time²) of the active dynamics with
    /// `drive = (ζ, v0, τ)`, by the chain and solver as for `structure` (the sparse path's exact
    /// trace).
    #[pyo3(signature = (drive, chain = "continuous", dt = None, solver = "auto"))]
    fn mean_square_velocity(
        &self,
        py: Python<'_>,
        drive: (f64, f64, f64),
        chain: &str,
        dt: Option<f64>,
        solver: &str,
    ) -> PyResult<f64> {
        let p = predictor(drive, (chain, dt), solver)?;
        py.allow_threads(|| p.mean_square_velocity(&self.hessian))
            .map_err(value_error)
    }

    /// The moduli `B`, `μ` (force/length per cell) by every route (physics §5, §7):
    /// `"dq"` the intercept of `λ/q²` against `q²` of the dynamical matrix `D(q)` over
    /// `|q| ≤ q_fit` (1/length), `"origin"` `D(q)` through the origin over `origin_shells`
    /// shells (default: those with `|q| ≤ q_fit`; the paper took 15 in its box of side 100),
    /// `"per_component"` `D(q)` with per-component phases, `"strain"` the relaxed strain route
    /// (the model relaxed again in the strained box) and `"strain_affine"` its affine part.
    /// Each a dict `{B, B_se, mu, mu_se, shells}`.
    #[pyo3(signature = (q_fit = 1.5, origin_shells = None))]
    fn moduli<'py>(
        &self,
        py: Python<'py>,
        q_fit: f64,
        origin_shells: Option<usize>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (h, b, r) = (&self.hessian, &self.domain, &self.positions[..]);
        let shells = match origin_shells {
            Some(n) => n,
            None => QLattice::new(b, q_fit).map_err(value_error)?.shells().len(),
        };
        let model = &self.model;
        let routes = py.allow_threads(|| -> Result<_, swirl_modes::Error> {
            let mut make = |b: PeriodicBox| -> Result<Box<dyn Potential>, swirl_modes::Error> {
                Ok(model.make(b)? as Box<dyn Potential>)
            };
            let strain = moduli_from_strain(&mut make, b, r, h)?;
            Ok([
                ("dq", moduli(h, b, r, q_fit)?),
                ("origin", moduli_through_origin(h, b, r, shells)?),
                ("per_component", moduli_per_component(h, b, r, q_fit)?),
                ("strain", strain.moduli),
                ("strain_affine", strain.affine),
            ])
        });
        let d = PyDict::new(py);
        for (name, m) in routes.map_err(value_error)? {
            d.set_item(name, moduli_dict(py, &m)?)?;
        }
        Ok(d)
    }
}

/// A packing of harmonic soft disks `V = Σ_{i<j} (k/2)(σ_i + σ_j − r_ij)²` (overlaps only) of
/// radii `σ_i` (length) and stiffness `k` (force/length) in the periodic `box` `(Lx, Ly)`,
/// relaxed by FIRE to `max |F| ≤ tolerance` (force) unless `relax=False`, and checked to be a
/// minimum (no negative mode beyond the two translations).
#[pyclass(module = "swirl._swirl", extends = Minimum)]
pub(crate) struct SoftDisks;

#[pymethods]
impl SoftDisks {
    #[new]
    #[pyo3(signature = (r#box, positions, radii, stiffness = 1.0, relax = true, tolerance = 1e-12))]
    fn new(
        r#box: (f64, f64),
        positions: PyReadonlyArray2<'_, f64>,
        radii: PyReadonlyArray1<'_, f64>,
        stiffness: f64,
        relax: bool,
        tolerance: f64,
    ) -> PyResult<(Self, Minimum)> {
        let domain = periodic(r#box)?;
        let r = vectors("positions", &positions)?;
        let radii = radii.as_array().to_vec();
        let model = Model::Disks { radii, stiffness };
        let minimum = Minimum::of(positions.py(), (domain, model), r, (relax, tolerance))?;
        Ok((Self, minimum))
    }
}

/// A periodic sheet of self-propelled Voronoi cells, `V = Σ_i (K/2)(A_i − A0_i)² +
/// (Γ/2)(P_i − P0_i)²` with `P0_i = p0 √A0_i` (areas length², perimeters length, `K`
/// energy/length⁴, `Γ` energy/length²), in the periodic `box` `(Lx, Ly)`, relaxed and checked
/// as [`SoftDisks`].
#[pyclass(module = "swirl._swirl", extends = Minimum)]
pub(crate) struct Spv;

#[pymethods]
impl Spv {
    #[new]
    #[pyo3(signature = (r#box, positions, target_areas, shape_index = 3.6, area_stiffness = 1.0,
                        perimeter_stiffness = 1.0, relax = true, tolerance = 1e-12))]
    #[allow(clippy::too_many_arguments)] // Python's keyword arguments, each with its default.
    fn new(
        r#box: (f64, f64),
        positions: PyReadonlyArray2<'_, f64>,
        target_areas: PyReadonlyArray1<'_, f64>,
        shape_index: f64,
        area_stiffness: f64,
        perimeter_stiffness: f64,
        relax: bool,
        tolerance: f64,
    ) -> PyResult<(Self, Minimum)> {
        let domain = periodic(r#box)?;
        let r = vectors("positions", &positions)?;
        let cells = SpvCells::new(
            target_areas.as_array().to_vec(),
            shape_index,
            area_stiffness,
            perimeter_stiffness,
        )
        .map_err(value_error)?;
        let minimum = Minimum::of(
            positions.py(),
            (domain, Model::Spv(cells)),
            r,
            (relax, tolerance),
        )?;
        Ok((Self, minimum))
    }

    /// The energy `V` (energy) at `positions` `(N, 2)` (default: the minimum).
    #[pyo3(signature = (positions = None))]
    fn energy(slf: PyRef<'_, Self>, positions: Option<PyReadonlyArray2<'_, f64>>) -> PyResult<f64> {
        let (mut spv, r) = model_at(slf.as_super(), positions)?;
        spv.energy(&r).map_err(value_error)
    }

    /// The forces `F_i = −∂V/∂r_i` `(N, 2)` (force) at `positions` (default: the minimum).
    #[pyo3(signature = (positions = None))]
    fn forces<'py>(
        slf: PyRef<'py, Self>,
        positions: Option<PyReadonlyArray2<'_, f64>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let py = slf.py();
        let (mut spv, r) = model_at(slf.as_super(), positions)?;
        let mut f = vec![Vec2::zeros(); r.len()];
        spv.forces(&r, &mut f).map_err(value_error)?;
        rows(py, &f)
    }

    /// Each cell's Voronoi area `A_i` (length²) and perimeter `P_i` (length) at the minimum,
    /// `(N, 2)`.
    fn areas_perimeters<'py>(slf: PyRef<'py, Self>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let py = slf.py();
        let (mut spv, r) = model_at(slf.as_super(), None)?;
        let ap = spv.areas_perimeters(&r).map_err(value_error)?;
        let n = ap.len();
        PyArray1::from_vec(py, ap.into_iter().flatten().collect()).reshape([n, 2])
    }
}

/// The SPV model of `minimum` in its box, and `positions` as vectors (one per cell; default
/// the minimum's).
fn model_at(
    minimum: &Minimum,
    positions: Option<PyReadonlyArray2<'_, f64>>,
) -> PyResult<(SpvModel, Vec<Vec2>)> {
    let Model::Spv(cells) = &minimum.model else {
        return Err(PyValueError::new_err("not an SPV sheet"));
    };
    let spv = SpvModel::periodic(minimum.domain, cells.clone()).map_err(value_error)?;
    let Some(p) = positions else {
        return Ok((spv, minimum.positions.clone()));
    };
    let r = vectors("positions", &p)?;
    if r.len() != minimum.positions.len() {
        return Err(PyValueError::new_err(format!(
            "positions: {} rows for {} cells",
            r.len(),
            minimum.positions.len()
        )));
    }
    Ok((spv, r))
}

/// `(friction ζ, speed v0, persistence time τ)` as swirl's drive.
fn drive((friction, speed, tau): (f64, f64, f64)) -> PyResult<Drive> {
    Drive::new(friction, speed, tau).map_err(value_error)
}

/// The chain: `"continuous"`, or `"euler"`/`"heun"` with the time step `dt`.
fn chain(name: &str, dt: Option<f64>) -> PyResult<Chain> {
    match (name, dt) {
        ("continuous", _) => Ok(Chain::Continuous),
        ("euler", Some(dt)) => Ok(Chain::EulerMaruyama { dt }),
        ("heun", Some(dt)) => Ok(Chain::Heun { dt }),
        _ => Err(PyValueError::new_err(format!(
            "chain = {name:?} (dt = {dt:?}): expected \"continuous\", or \"euler\" or \"heun\" \
             with the time step dt"
        ))),
    }
}

fn solver(name: &str) -> PyResult<Solver> {
    match name {
        "dense" => Ok(Solver::Dense),
        "sparse" => Ok(Solver::Sparse),
        "auto" => Ok(Solver::Auto),
        _ => Err(PyValueError::new_err(format!(
            "solver = {name:?}: expected \"dense\", \"sparse\" or \"auto\""
        ))),
    }
}

/// One route's moduli as a dict: `B`, `B_se`, `mu`, `mu_se` (force/length per cell, as the
/// modes give them) and the shells fitted.
fn moduli_dict<'py>(py: Python<'py>, m: &Moduli) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("B", m.bulk)?;
    d.set_item("B_se", m.bulk_se)?;
    d.set_item("mu", m.shear)?;
    d.set_item("mu_se", m.shear_se)?;
    d.set_item("shells", m.shells)?;
    Ok(d)
}

/// The mode predictor of `drive`, the chain `(name, dt)` and the solver named.
fn predictor(
    drive: (f64, f64, f64),
    (chain, dt): (&str, Option<f64>),
    solver: &str,
) -> PyResult<ModePredictor> {
    ModePredictor::new(
        self::drive(drive)?,
        self::chain(chain, dt)?,
        self::solver(solver)?,
    )
    .map_err(value_error)
}
