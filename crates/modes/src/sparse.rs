//! The sparse path: `G(q)` and `⟨|v|²⟩` from one sparse Cholesky factorisation of `I + τK/ζ`,
//! no eigendecomposition.

use faer::Mat;
use faer::Side;
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use swirl_geometry::{PeriodicBox, Phases, QLattice, Vec2};
use swirl_models::BlockHessian;

use crate::{Activity, Error};

/// Right-hand sides solved together.
const BATCH: usize = 64;

/// `I + (τ/ζ) K` as a faer sparse matrix (lower triangle), factorised.
fn factorise(
    h: &BlockHessian,
    friction: f64,
    tau: f64,
) -> Result<faer::sparse::linalg::solvers::Llt<usize, f64>, Error> {
    let m = 2 * h.cells();
    let s = tau / friction;
    let mut t: Vec<Triplet<usize, usize, f64>> = Vec::with_capacity(3 * m + 4 * h.upper().len());
    for (i, d) in h.diagonal().iter().enumerate() {
        t.push(Triplet::new(2 * i, 2 * i, 1.0 + s * d[0]));
        t.push(Triplet::new(2 * i + 1, 2 * i, s * d[2]));
        t.push(Triplet::new(2 * i + 1, 2 * i + 1, 1.0 + s * d[3]));
    }
    for &(i, j, b) in h.upper() {
        // Block K_ji = K_ijᵀ sits in the lower triangle (j > i): rows 2j.., columns 2i...
        let (i, j) = (i as usize, j as usize);
        t.push(Triplet::new(2 * j, 2 * i, s * b[0]));
        t.push(Triplet::new(2 * j, 2 * i + 1, s * b[2]));
        t.push(Triplet::new(2 * j + 1, 2 * i, s * b[1]));
        t.push(Triplet::new(2 * j + 1, 2 * i + 1, s * b[3]));
    }
    let a = SparseColMat::<usize, f64>::try_new_from_triplets(m, m, &t)
        .map_err(|e| Error::LinearAlgebra(format!("sparse assembly: {e:?}")))?;
    a.sp_cholesky(Side::Lower).map_err(|e| {
        Error::LinearAlgebra(format!(
            "I + τK/ζ is not positive definite ({e:?}): the Hessian has a negative eigenvalue, so the configuration is not a minimum"
        ))
    })
}

/// `G(q) = (v0²/2N) Σ_α e_α(q)† (I + τK/ζ)⁻¹ e_α(q)` for every lattice vector (length²/time²),
/// with `e_α(q)` holding `e^{iq·r_j}` in component α of every cell. Real arithmetic: for a real
/// symmetric matrix `e†A⁻¹e = cᵀA⁻¹c + sᵀA⁻¹s` with `e = c + is`. One factorisation serves every
/// `q`; the right-hand sides are solved in batches of 64.
pub fn sparse_structure(
    h: &BlockHessian,
    lattice: &QLattice,
    domain: &PeriodicBox,
    positions: &[Vec2],
    drive: &Activity,
) -> Result<Vec<f64>, Error> {
    let n = h.cells();
    if positions.len() != n {
        return Err(Error::InvalidParameter {
            name: "number of positions",
            value: positions.len() as f64,
            expected: "the number of cells of the Hessian",
        });
    }
    let llt = factorise(h, drive.friction, drive.persistence_time)?;
    let phases = Phases::new(lattice, domain, positions);
    let idx = lattice.indices();
    let pre = 0.5 * drive.speed * drive.speed / n as f64;
    let mut out = Vec::with_capacity(idx.len());
    // Per q: four columns (cos, sin) × (x, y).
    for chunk in idx.chunks(BATCH / 4) {
        let mut rhs = Mat::<f64>::zeros(2 * n, 4 * chunk.len());
        for (k, &mn) in chunk.iter().enumerate() {
            for j in 0..n {
                let (c, s) = phases.get(j, mn);
                rhs[(2 * j, 4 * k)] = c;
                rhs[(2 * j, 4 * k + 1)] = s;
                rhs[(2 * j + 1, 4 * k + 2)] = c;
                rhs[(2 * j + 1, 4 * k + 3)] = s;
            }
        }
        let mut sol = rhs.clone();
        llt.solve_in_place(sol.as_mut());
        for k in 0..chunk.len() {
            let mut g = 0.0;
            for col in 4 * k..4 * k + 4 {
                // Only the non-zero rows of the right-hand side contribute.
                let a = col % 4 / 2; // component: 0 = x, 1 = y
                for j in 0..n {
                    g += rhs[(2 * j + a, col)] * sol[(2 * j + a, col)];
                }
            }
            out.push(pre * g);
        }
    }
    Ok(out)
}

/// `⟨|v|²⟩ = (v0²/2N) tr (I + τK/ζ)⁻¹` (length²/time²), exactly, by solving for the columns of
/// the identity in batches (cost ~ 2N solves).
pub fn sparse_mean_square_velocity(h: &BlockHessian, drive: &Activity) -> Result<f64, Error> {
    let m = 2 * h.cells();
    let llt = factorise(h, drive.friction, drive.persistence_time)?;
    let mut trace = 0.0;
    let mut start = 0;
    while start < m {
        let w = BATCH.min(m - start);
        let mut e = Mat::<f64>::zeros(m, w);
        for k in 0..w {
            e[(start + k, k)] = 1.0;
        }
        llt.solve_in_place(e.as_mut());
        for k in 0..w {
            trace += e[(start + k, k)];
        }
        start += w;
    }
    Ok(0.5 * drive.speed * drive.speed / h.cells() as f64 * trace)
}

/// A stochastic estimate with its standard error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceEstimate {
    /// The estimate.
    pub value: f64,
    /// Its standard error (sample standard deviation over the probes / √probes).
    pub standard_error: f64,
    /// Probe vectors used.
    pub probes: usize,
}

/// `⟨|v|²⟩ = (v0²/2N) tr (I + τK/ζ)⁻¹` for large N by Hutchinson's estimator: the mean of
/// `zᵀ(I + τK/ζ)⁻¹z` over `probes` Rademacher vectors `z` (entries ±1 from a `rand_pcg` stream of
/// `seed`), with one sparse Cholesky factorisation and the solves in batches. Unbiased; the
/// standard error comes from the scatter of the probes. Needs at least 2 probes.
pub fn stochastic_mean_square_velocity(
    h: &BlockHessian,
    drive: &Activity,
    probes: usize,
    seed: u64,
) -> Result<TraceEstimate, Error> {
    use rand::{RngExt, SeedableRng};
    if probes < 2 {
        return Err(Error::InvalidParameter {
            name: "probes",
            value: probes as f64,
            expected: "at least 2 (for a standard error)",
        });
    }
    let m = 2 * h.cells();
    let llt = factorise(h, drive.friction, drive.persistence_time)?;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let mut samples = Vec::with_capacity(probes);
    let mut done = 0;
    while done < probes {
        let w = BATCH.min(probes - done);
        let z = Mat::<f64>::from_fn(m, w, |_, _| if rng.random::<bool>() { 1.0 } else { -1.0 });
        let mut x = z.clone();
        llt.solve_in_place(x.as_mut());
        for k in 0..w {
            samples.push((0..m).map(|r| z[(r, k)] * x[(r, k)]).sum::<f64>());
        }
        done += w;
    }
    let pre = 0.5 * drive.speed * drive.speed / h.cells() as f64;
    let n = samples.len() as f64;
    let mean = samples.iter().sum::<f64>() / n;
    let var = samples.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / (n - 1.0);
    Ok(TraceEstimate {
        value: pre * mean,
        standard_error: pre * (var / n).sqrt(),
        probes,
    })
}

/// The shift-inverted operator `(I + K/σ)⁻¹` through one sparse Cholesky factorisation.
struct ShiftInvert {
    llt: faer::sparse::linalg::solvers::Llt<usize, f64>,
    n: usize,
}

impl std::fmt::Debug for ShiftInvert {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ShiftInvert({})", self.n)
    }
}

impl faer::matrix_free::LinOp<f64> for ShiftInvert {
    fn apply_scratch(&self, _: usize, _: faer::Par) -> faer::dyn_stack::StackReq {
        faer::dyn_stack::StackReq::EMPTY
    }
    fn nrows(&self) -> usize {
        self.n
    }
    fn ncols(&self) -> usize {
        self.n
    }
    fn apply(
        &self,
        mut out: faer::MatMut<'_, f64>,
        rhs: faer::MatRef<'_, f64>,
        _: faer::Par,
        _: &mut faer::dyn_stack::MemStack,
    ) {
        out.copy_from(rhs);
        self.llt.solve_in_place(out.as_mut());
    }
    fn conj_apply(
        &self,
        out: faer::MatMut<'_, f64>,
        rhs: faer::MatRef<'_, f64>,
        par: faer::Par,
        stack: &mut faer::dyn_stack::MemStack,
    ) {
        self.apply(out, rhs, par, stack);
    }
}

/// The `count` lowest normal modes of `K`, by shift-invert Krylov–Schur (faer's
/// `partial_self_adjoint_eigen` on `(I + K/σ)⁻¹`, whose largest eigenvalues `1/(1 + λ/σ)` belong
/// to the smallest `λ`). `shift` σ (force/length, > 0) should be of the order of the eigenvalues
/// wanted. Returns the eigenvalues ascending and the `2N × count` eigenvectors (column-major, one
/// column per mode, coordinates `(x_0, y_0, x_1, …)`); an error if fewer than `count` converged.
pub fn lowest_modes(
    h: &BlockHessian,
    count: usize,
    shift: f64,
) -> Result<(Vec<f64>, Vec<Vec<f64>>), Error> {
    let m = 2 * h.cells();
    if count == 0 || count >= m {
        return Err(Error::InvalidParameter {
            name: "count",
            value: count as f64,
            expected: "between 1 and 2N − 1",
        });
    }
    if !(shift.is_finite() && shift > 0.0) {
        return Err(Error::InvalidParameter {
            name: "shift",
            value: shift,
            expected: "finite and positive",
        });
    }
    // factorise builds I + (τ/ζ)K: τ/ζ = 1/σ.
    let op = ShiftInvert {
        llt: factorise(h, shift, 1.0)?,
        n: m,
    };
    let params = faer::matrix_free::eigen::PartialEigenParams::default();
    let par = faer::Par::Seq;
    let mut buf = faer::dyn_stack::MemBuffer::new(
        faer::matrix_free::eigen::partial_self_adjoint_eigen_scratch(&op, count, par, params),
    );
    let mut vecs = Mat::<f64>::zeros(m, count);
    let mut vals = vec![0.0; count];
    // A fixed, generic start vector (no randomness: the same modes every call).
    let v0 = faer::Col::<f64>::from_fn(m, |i| 1.0 + 0.5 * ((i as f64) * 0.754_877_666).sin());
    let info = faer::matrix_free::eigen::partial_self_adjoint_eigen(
        vecs.as_mut(),
        &mut vals,
        &op,
        v0.as_ref(),
        1e-12,
        par,
        faer::dyn_stack::MemStack::new(&mut buf),
        params,
    );
    if info.n_converged_eigen < count {
        return Err(Error::LinearAlgebra(format!(
            "shift-invert Krylov–Schur converged {} of {count} modes; try a shift closer to them",
            info.n_converged_eigen
        )));
    }
    let mut modes: Vec<(f64, Vec<f64>)> = vals
        .iter()
        .enumerate()
        .map(|(k, &mu)| {
            let lambda = shift * (1.0 / mu - 1.0);
            (lambda, (0..m).map(|r| vecs[(r, k)]).collect())
        })
        .collect();
    modes.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(modes.into_iter().unzip())
}
