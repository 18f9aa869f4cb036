//! The continuum dynamical matrix `D(q)` and the elastic moduli from its small-q eigenvalues.

use swirl_geometry::details::Phases;
use swirl_geometry::{PeriodicBox, QLattice, Vec2};
use swirl_models::BlockHessian;

use crate::Error;

/// A 2×2 Hermitian matrix `[[xx, xy], [conj(xy), yy]]` (force/length).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicalMatrix {
    /// `D_xx` (real).
    pub xx: f64,
    /// `D_yy` (real).
    pub yy: f64,
    /// `D_xy` as `(re, im)`.
    pub xy: [f64; 2],
}

impl DynamicalMatrix {
    /// Eigenvalues `(λ_L, λ_T)` for wave vector `q`: the longitudinal one is the eigenvalue whose
    /// eigenvector has the larger projection on `q̂`.
    pub fn longitudinal_transverse(&self, q: Vec2) -> (f64, f64) {
        let (a, d) = (self.xx, self.yy);
        let b2 = self.xy[0] * self.xy[0] + self.xy[1] * self.xy[1];
        let mean = 0.5 * (a + d);
        let rad = (0.25 * (a - d) * (a - d) + b2).sqrt();
        let (hi, lo) = (mean + rad, mean - rad);
        // Projection of the eigenvector of `hi` on q̂: for v = (b, hi − a) (or (hi − d, conj b)).
        let qh = q / q.norm();
        let proj = |lam: f64| {
            let (v0, v1) = if (lam - a).abs() + b2.sqrt() > (lam - d).abs() + b2.sqrt() {
                ([self.xy[0], self.xy[1]], [lam - a, 0.0])
            } else {
                ([lam - d, 0.0], [self.xy[0], -self.xy[1]])
            };
            let norm = (v0[0] * v0[0] + v0[1] * v0[1] + v1[0] * v1[0] + v1[1] * v1[1]).sqrt();
            if norm == 0.0 {
                return 0.5;
            }
            let re = qh.x * v0[0] + qh.y * v1[0];
            let im = qh.x * v0[1] + qh.y * v1[1];
            (re * re + im * im) / (norm * norm)
        };
        if proj(hi) >= proj(lo) {
            (hi, lo)
        } else {
            (lo, hi)
        }
    }
}

/// `D(q) = N⁻¹ Σ_{j,l} K_jl e^{iq·(r_l − r_j)}` for a lattice vector with indices `mn` (phases from
/// `phases`; any periodic image gives the same phase since `q` is on the box lattice).
pub fn dynamical_matrix(h: &BlockHessian, phases: &Phases, mn: [i32; 2]) -> DynamicalMatrix {
    let n = h.cells();
    let mut d = DynamicalMatrix {
        xx: 0.0,
        yy: 0.0,
        xy: [0.0, 0.0],
    };
    for b in h.diagonal() {
        d.xx += b[0];
        d.yy += b[3];
        d.xy[0] += b[1];
    }
    for &(j, l, b) in h.upper() {
        let (cj, sj) = phases.get(j as usize, mn);
        let (cl, sl) = phases.get(l as usize, mn);
        // e^{iq(r_l − r_j)} = (cl + i sl)(cj − i sj).
        let (c, s) = (cl * cj + sl * sj, sl * cj - cl * sj);
        // K_jl e^{iφ} + K_lj e^{−iφ} with K_lj = K_jlᵀ.
        d.xx += 2.0 * b[0] * c;
        d.yy += 2.0 * b[3] * c;
        d.xy[0] += (b[1] + b[2]) * c;
        d.xy[1] += (b[1] - b[2]) * s;
    }
    let inv = 1.0 / n as f64;
    d.xx *= inv;
    d.yy *= inv;
    d.xy = [d.xy[0] * inv, d.xy[1] * inv];
    d
}

/// Elastic moduli per cell (force·length) with standard errors.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Moduli {
    /// Bulk modulus `B`.
    pub bulk: f64,
    /// Standard error of `B`.
    pub bulk_se: f64,
    /// Shear modulus `μ`.
    pub shear: f64,
    /// Standard error of `μ`.
    pub shear_se: f64,
    /// Shells used in the fit.
    pub shells: usize,
}

/// The shell-averaged small-q dispersion of a packing: per shell of the q-lattice, its mean `q²`
/// and the averages over its vectors of `λ_L/q²` and `λ_T/q²` (force·length), the eigenvalues of
/// `D(q)` divided by `|q|²` vector by vector.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Dispersion {
    /// Mean `|q|²` of each shell (1/length²).
    pub q2: Vec<f64>,
    /// Shell averages of `λ_L/q²` (force·length).
    pub longitudinal: Vec<f64>,
    /// Shell averages of `λ_T/q²` (force·length).
    pub transverse: Vec<f64>,
}

/// Shell averages over `lattice` of `(λ_L, λ_T)` of the dynamical matrix `d(k)` of its `k`-th
/// vector, each divided by `|q|²` first when `over_q2`.
pub(crate) fn shell_average(
    lattice: &QLattice,
    over_q2: bool,
    d: impl Fn(usize) -> DynamicalMatrix,
) -> Dispersion {
    let (mut l, mut t) = (Vec::new(), Vec::new());
    for (k, q) in lattice.vectors().iter().enumerate() {
        let (a, b) = d(k).longitudinal_transverse(*q);
        let q2 = if over_q2 { q.norm_squared() } else { 1.0 };
        l.push(a / q2);
        t.push(b / q2);
    }
    Dispersion {
        q2: lattice.shells().iter().map(|s| s.q * s.q).collect(),
        longitudinal: lattice.radial_average(&l),
        transverse: lattice.radial_average(&t),
    }
}

/// `positions` must be the Hessian's cells.
pub(crate) fn check_cells(h: &BlockHessian, positions: &[Vec2]) -> Result<(), Error> {
    if positions.len() != h.cells() {
        return Err(Error::InvalidParameter {
            name: "number of positions",
            value: positions.len() as f64,
            expected: "the Hessian's number of cells",
        });
    }
    Ok(())
}

/// The correctly phased `D(q)`'s [`Dispersion`] over the shells with `|q| ≤ q_max`.
pub fn dispersion(
    h: &BlockHessian,
    domain: &PeriodicBox,
    positions: &[Vec2],
    q_max: f64,
) -> Result<Dispersion, Error> {
    check_cells(h, positions)?;
    let lattice = QLattice::new(domain, q_max)?;
    let phases = Phases::new(&lattice, domain, positions);
    let idx = lattice.indices();
    Ok(shell_average(&lattice, true, |k| {
        dynamical_matrix(h, &phases, idx[k])
    }))
}

/// `B` and `μ` from the radially averaged eigenvalues of `D(q)` over the shells with
/// `|q| ≤ q_fit` (default in the paper 1.5): `λ_L/q² = (B + μ) + c_L q²` and
/// `λ_T/q² = μ + c_T q²` fitted as straight lines in `q²`, so the `O(q⁴)` curvature of the
/// dispersion does not bias the moduli. Needs at least 3 shells.
pub fn moduli(
    h: &BlockHessian,
    domain: &PeriodicBox,
    positions: &[Vec2],
    q_fit: f64,
) -> Result<Moduli, Error> {
    let d = dispersion(h, domain, positions, q_fit)?;
    Moduli::from_intercepts(&d, q_fit)
}

impl Moduli {
    /// `B = M_L − μ`, `μ = M_T` from the longitudinal and transverse fits `(value, SE)`.
    pub(crate) fn from_fits((ml, sl): (f64, f64), (mt, st): (f64, f64), shells: usize) -> Self {
        Self {
            bulk: ml - mt,
            bulk_se: (sl * sl + st * st).sqrt(),
            shear: mt,
            shear_se: st,
            shells,
        }
    }

    /// The intercepts of `λ/q²` against `q²` of a dispersion (at least 3 shells; `q_fit` named
    /// in the error).
    pub(crate) fn from_intercepts(d: &Dispersion, q_fit: f64) -> Result<Self, Error> {
        if d.q2.len() < 3 {
            return Err(Error::InvalidParameter {
                name: "q_fit",
                value: q_fit,
                expected: "large enough to include at least 3 shells",
            });
        }
        let fits = (
            intercept(&d.q2, &d.longitudinal),
            intercept(&d.q2, &d.transverse),
        );
        Ok(Self::from_fits(fits.0, fits.1, d.q2.len()))
    }
}

/// Intercept of the least-squares line `y = a + b x`, and its standard error.
pub(crate) fn intercept(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let b = sxy / sxx;
    let a = my - b * mx;
    let rss: f64 = x.iter().zip(y).map(|(u, v)| (v - a - b * u).powi(2)).sum();
    let s2 = rss / (n - 2.0);
    (a, (s2 * (1.0 / n + mx * mx / sxx)).sqrt())
}
