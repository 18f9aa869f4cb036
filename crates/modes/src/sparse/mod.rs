//! The sparse path: `G(q)` and `⟨|v|²⟩` from one sparse Cholesky factorisation of `I + τK/ζ`,
//! no eigendecomposition.

use faer::Mat;
use faer::Side;
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use swirl_geometry::details::Phases;
use swirl_geometry::{PeriodicBox, QLattice, Vec2};
use swirl_models::BlockHessian;

use crate::{Drive, Error};

mod forward;

use forward::{Fill, Forward, LANES};

/// `I + (τ/ζ) K` as a faer sparse matrix (lower triangle).
fn assemble(h: &BlockHessian, friction: f64, tau: f64) -> Result<SparseColMat<usize, f64>, Error> {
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
    SparseColMat::<usize, f64>::try_new_from_triplets(m, m, &t)
        .map_err(|e| Error::LinearAlgebra(format!("sparse assembly: {e:?}")))
}

fn not_positive_definite(e: impl std::fmt::Debug) -> Error {
    Error::LinearAlgebra(format!(
        "I + τK/ζ is not positive definite ({e:?}): the Hessian has a negative eigenvalue, so the configuration is not a minimum"
    ))
}

/// `I + (τ/ζ) K`, factorised for solves.
fn factorise(
    h: &BlockHessian,
    friction: f64,
    tau: f64,
) -> Result<faer::sparse::linalg::solvers::Llt<usize, f64>, Error> {
    assemble(h, friction, tau)?
        .sp_cholesky(Side::Lower)
        .map_err(not_positive_definite)
}

/// `G(q) = (v0²/2N) Σ_α e_α(q)† (I + τK/ζ)⁻¹ e_α(q)` for every lattice vector (length²/time²),
/// with `e_α(q)` holding `e^{iq·r_j}` in component α of every cell. Real arithmetic: for a real
/// symmetric matrix `e†A⁻¹e = cᵀA⁻¹c + sᵀA⁻¹s` with `e = c + is`. One sparse Cholesky
/// factorisation `A = PᵀLLᵀP` serves every `q`, and each form is `|L⁻¹Pb|²`: a forward
/// substitution, no back substitution.
pub(crate) fn sparse_structure(
    h: &BlockHessian,
    lattice: &QLattice,
    domain: &PeriodicBox,
    positions: &[Vec2],
    drive: &Drive,
) -> Result<Vec<f64>, Error> {
    let n = check_positions(h, positions)?;
    let factor = Forward::new(h, drive.friction(), drive.persistence_time())?;
    let pre = 0.5 * drive.speed() * drive.speed() / n as f64;
    Ok(plane_wave_forms(&factor, lattice, domain, positions)
        .into_iter()
        .map(|f| pre * f)
        .collect())
}

/// The same prediction for the Euler–Maruyama chain with step `dt` that a simulation actually
/// runs (the sparse counterpart of the dense Euler chain, `DenseModes::chain_weight`). Its per-mode weight,
/// with `h = λ dt/ζ`, `ρ = e^{−dt/τ}`, splits into partial fractions,
/// `1 + h(1 + (1−h)ρ)/((2 − h)(1 − ρ + hρ)) − 2hρ/(1 − ρ + hρ)
///   = c/(2 − h) + (2ρ/(1+ρ))/(1 + hρ/(1 − ρ))`, `c = 2(1 − ρ)/(1 + ρ)`,
/// so that
/// `G(q) = (v0²/2N) Σ_α [(c/2) e†(I − (dt/2ζ)K)⁻¹e + (2ρ/(1+ρ)) e†(I + τ'K/ζ)⁻¹e]`,
/// `τ' = ρ dt/(1 − ρ)` (→ τ − dt/2): two factorisations. `I − (dt/2ζ)K` is positive definite
/// exactly when `dt` is below the stability bound `2ζ/λ_max`; above it, an error.
pub(crate) fn sparse_structure_euler(
    h: &BlockHessian,
    lattice: &QLattice,
    domain: &PeriodicBox,
    positions: &[Vec2],
    drive: &Drive,
    dt: f64,
) -> Result<Vec<f64>, Error> {
    let n = check_positions(h, positions)?;
    let split = EulerSplit::new(h, drive, dt)?;
    let pre = 0.5 * drive.speed() * drive.speed() / n as f64;
    let a = plane_wave_forms(&split.stiff, lattice, domain, positions);
    let b = plane_wave_forms(&split.relaxing, lattice, domain, positions);
    Ok(a.iter()
        .zip(&b)
        .map(|(a, b)| pre * (0.5 * split.c * a + split.d * b))
        .collect())
}

/// The Euler chain's weight in partial fractions, `(c/2)/(1 − h/2) + d/(1 + hρ/(1 − ρ))`: the two
/// factorised matrices `I − (dt/2ζ)K` (`stiff`) and `I + τ'K/ζ` (`relaxing`) and the constants
/// `c = 2(1 − ρ)/(1 + ρ)`, `d = 2ρ/(1 + ρ)`.
struct EulerSplit {
    stiff: Forward,
    relaxing: Forward,
    c: f64,
    d: f64,
}

impl EulerSplit {
    fn new(h: &BlockHessian, drive: &Drive, dt: f64) -> Result<Self, Error> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::InvalidParameter {
                name: "dt",
                value: dt,
                expected: "finite and positive",
            });
        }
        let (friction, tau) = (drive.friction(), drive.persistence_time());
        let rho = (-dt / tau).exp();
        let one_minus_rho = -(-dt / tau).exp_m1();
        // τ' = ρ dt/(1 − ρ); for τ = 0 (ρ = 0) the chain's noise is white and τ' = 0.
        let tau_shifted = if one_minus_rho > 0.0 {
            rho * dt / one_minus_rho
        } else {
            tau
        };
        let relaxing = Forward::new(h, friction, tau_shifted)?;
        let stiff = Forward::new(h, friction, -0.5 * dt).map_err(|_| Error::InvalidParameter {
            name: "dt",
            value: dt,
            expected: "below the Euler–Maruyama stability bound 2ζ/λ_max (I − (dt/2ζ)K is not positive definite)",
        })?;
        Ok(Self {
            stiff,
            relaxing,
            c: 2.0 * one_minus_rho / (1.0 + rho),
            d: 2.0 * rho / (1.0 + rho),
        })
    }
}

fn check_positions(h: &BlockHessian, positions: &[Vec2]) -> Result<usize, Error> {
    if positions.len() != h.cells() {
        return Err(Error::InvalidParameter {
            name: "number of positions",
            value: positions.len() as f64,
            expected: "the number of cells of the Hessian",
        });
    }
    Ok(h.cells())
}

/// `Σ_α e_α(q)† A⁻¹ e_α(q)` for every lattice vector, `A` the factorised matrix.
fn plane_wave_forms(
    factor: &Forward,
    lattice: &QLattice,
    domain: &PeriodicBox,
    positions: &[Vec2],
) -> Vec<f64> {
    let n = positions.len();
    let phases = Phases::new(lattice, domain, positions);
    let idx = lattice.indices();
    // Per q: four right-hand sides, (cos, sin) × (x, y); a batch holds whole vectors q.
    const _: () = assert!(LANES.is_multiple_of(4));
    // Cell by cell, so that each row of the batch is written once, whole.
    let forms = factor.forms(4 * idx.len(), Fill::Whole, |first, lanes, rhs| {
        let vectors = &idx[first / 4..(first + lanes) / 4];
        for j in 0..n {
            let (mut x, mut y) = ([0.0; LANES], [0.0; LANES]);
            for (k, &mn) in vectors.iter().enumerate() {
                let (c, s) = phases.get(j, mn);
                (x[4 * k], x[4 * k + 1]) = (c, s);
                (y[4 * k + 2], y[4 * k + 3]) = (c, s);
            }
            rhs.set_row(2 * j, x);
            rhs.set_row(2 * j + 1, y);
        }
    });
    forms.chunks_exact(4).map(|f| f.iter().sum()).collect()
}

/// `⟨|v|²⟩ = (v0²/2N) tr (I + τK/ζ)⁻¹` (length²/time²), exactly: `tr A⁻¹ = Σ_k |L⁻¹P e_k|²`
/// over the columns of the identity (cost ~ 2N forward substitutions).
pub(crate) fn sparse_mean_square_velocity(h: &BlockHessian, drive: &Drive) -> Result<f64, Error> {
    let factor = Forward::new(h, drive.friction(), drive.persistence_time())?;
    let v0 = drive.speed();
    Ok(0.5 * v0 * v0 / h.cells() as f64 * trace(&factor))
}

/// The Euler–Maruyama chain's `⟨|v|²⟩ = (v0²/2N) [(c/2) tr(I − (dt/2ζ)K)⁻¹ + d tr(I + τ'K/ζ)⁻¹]`
/// (the partial fractions of [`sparse_structure_euler`]), exactly.
pub(crate) fn sparse_mean_square_velocity_euler(
    h: &BlockHessian,
    drive: &Drive,
    dt: f64,
) -> Result<f64, Error> {
    let split = EulerSplit::new(h, drive, dt)?;
    let v0 = drive.speed();
    let traces = 0.5 * split.c * trace(&split.stiff) + split.d * trace(&split.relaxing);
    Ok(0.5 * v0 * v0 / h.cells() as f64 * traces)
}

/// `tr A⁻¹ = Σ_k |L⁻¹P e_k|²` over the columns of the identity.
fn trace(factor: &Forward) -> f64 {
    let m = factor.position.len();
    factor
        .forms(m, Fill::Zeroed, |first, lanes, rhs| {
            for lane in 0..lanes {
                rhs.set(first + lane, lane, 1.0);
            }
        })
        .iter()
        .sum()
}

/// A stochastic estimate with its standard error.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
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
    drive: &Drive,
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
    let factor = Forward::new(h, drive.friction(), drive.persistence_time())?;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    // zᵀA⁻¹z = |L⁻¹Pz|²; the probes are drawn one after another, entry by entry.
    let samples = factor.forms(probes, Fill::Zeroed, |_, lanes, rhs| {
        for lane in 0..lanes {
            for r in 0..m {
                rhs.set(r, lane, if rng.random::<bool>() { 1.0 } else { -1.0 });
            }
        }
    });
    let pre = 0.5 * drive.speed() * drive.speed() / h.cells() as f64;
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

/// `bᵀ K⁺ b` for each `b` orthogonal to `K`'s null space (the translations and rattlers, on
/// which a strain induces no force), as `T bᵀ(I + T K)⁻¹ b = Σ_ν b_ν²/(λ_ν + 1/T)` with one
/// sparse Cholesky factorisation: the limit `T → ∞` is taken at `T = t`, a relative error of
/// about `1/(t λ_min)` (length²·force⁻¹·…: `b` in force units gives length·force).
pub(crate) fn pseudo_inverse_forms(
    h: &BlockHessian,
    vectors: &[Vec<f64>],
    t: f64,
) -> Result<Vec<f64>, Error> {
    let factor = Forward::new(h, 1.0, t)?;
    let m = factor.position.len();
    let forms = factor.forms(vectors.len(), Fill::Zeroed, |first, lanes, rhs| {
        for lane in 0..lanes {
            for (r, &v) in vectors[first + lane].iter().enumerate().take(m) {
                rhs.set(r, lane, v);
            }
        }
    });
    Ok(forms.into_iter().map(|f| t * f).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 substitution performs the portable one's operations in the same order: the same
    /// bits on every processor. Checked against `L⁻¹` applied column by column as well.
    #[test]
    fn wide_and_portable_substitutions_agree_bit_for_bit() {
        let p = swirl_dynamics::soft_disk_packing(12.0, 1.0, 0.3, 1.0, 3, 1e-12).unwrap();
        let mut disks = swirl_models::SoftDisks::new(p.domain, p.radii.clone(), 1.0).unwrap();
        let h = swirl_models::Potential::hessian(&mut disks, &p.positions).unwrap();
        let f = Forward::new(&h, 1.0, 20.0).unwrap();
        let m = f.position.len();
        let y0: Vec<[f64; LANES]> = (0..m)
            .map(|r| std::array::from_fn(|k| ((r * 31 + k * 17) % 23) as f64 - 11.0))
            .collect();
        let (mut a, mut b) = (y0.clone(), y0.clone());
        let sa = f.substitute(&mut a);
        let sb = f.substitute_portable(&mut b);
        let same = |x: &f64, y: &f64| x.to_bits() == y.to_bits();
        assert!(
            a.iter()
                .flatten()
                .zip(b.iter().flatten())
                .all(|(x, y)| same(x, y))
        );
        assert!(sa.iter().zip(&sb).all(|(x, y)| same(x, y)));
        // |L⁻¹Pb|² = bᵀA⁻¹b against faer's full solve.
        let llt = factorise(&h, 1.0, 20.0).unwrap();
        let forms = f.forms(3, Fill::Zeroed, |_, lanes, rhs| {
            for lane in 0..lanes {
                for r in 0..m {
                    rhs.set(r, lane, ((r * (lane + 2)) % 7) as f64 - 3.0);
                }
            }
        });
        for (lane, form) in forms.iter().enumerate() {
            let b = Mat::<f64>::from_fn(m, 1, |r, _| ((r * (lane + 2)) % 7) as f64 - 3.0);
            let mut x = b.clone();
            llt.solve_in_place(x.as_mut());
            let direct: f64 = (0..m).map(|r| b[(r, 0)] * x[(r, 0)]).sum();
            assert!((form / direct - 1.0).abs() < 1e-12, "{form} vs {direct}");
        }
    }
}
