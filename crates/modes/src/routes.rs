//! The moduli by the other routes through `D(q)` that the paper's numbers may have taken, beside
//! [`crate::moduli`] (the correctly phased `D(q)`, intercept of `λ/q²` against `q²`):
//!
//! * [`moduli_through_origin`]: the paper's stated procedure, `λ_L = (B + μ) q²` and
//!   `λ_T = μ q²` fitted as lines through the origin over its first shells;
//! * [`moduli_per_component`]: `D(q)` with a phase per displacement component,
//!   `D_αβ(q) = N⁻¹ Σ_{j,l} e^{−i q_α r_{j,α}} K_{jα,lβ} e^{i q_β r_{l,β}}` (`e^{i q_x x}` on the x
//!   block, `e^{i q_y y}` on the y block) instead of `e^{i q·r}` on both, then fitted as
//!   [`crate::moduli`] does, to test whether that reproduces the paper's numbers.

use swirl_geometry::{PeriodicBox, QLattice, Vec2};
use swirl_models::BlockHessian;

use crate::dynamical::{DynamicalMatrix, check_cells, dynamical_matrix, shell_average};
use crate::{Error, Moduli};

/// Slope of the least-squares line through the origin `y = m x`, and its standard error
/// `sqrt(Σ(y − m x)² / ((n − 1) Σx²))`.
pub(crate) fn slope_through_origin(x: &[f64], y: &[f64]) -> (f64, f64) {
    let sxx: f64 = x.iter().map(|v| v * v).sum();
    let m = x.iter().zip(y).map(|(a, b)| a * b).sum::<f64>() / sxx;
    let rss: f64 = x.iter().zip(y).map(|(a, b)| (b - m * a).powi(2)).sum();
    (m, (rss / ((x.len() as f64 - 1.0) * sxx)).sqrt())
}

/// The shells of `domain`'s lattice up to and including the `count`-th (at least 3 needed).
fn first_shells(domain: &PeriodicBox, count: usize) -> Result<QLattice, Error> {
    if count < 3 {
        return Err(Error::InvalidParameter {
            name: "shells",
            value: count as f64,
            expected: "at least 3",
        });
    }
    // Shells are bins of width Δ = 2π/min(Lx, Ly) centred at (s + 1)Δ (`QLattice`): grow q_max
    // until the lattice holds `count` of them, then stop just below the upper edge of the last
    // one, so that it is whole.
    let delta = std::f64::consts::TAU / domain.lx().min(domain.ly());
    let mut q_max = 1.001 * delta;
    loop {
        let lattice = QLattice::new(domain, q_max)?;
        let shells = lattice.shells();
        if shells.len() > count {
            let edge = shells[count - 1].centre + 0.5 * delta;
            return Ok(QLattice::new(domain, edge * (1.0 - 1e-12))?);
        }
        q_max *= 1.2;
    }
}

/// The paper's stated procedure: `λ_L = (B + μ) q²` and `λ_T = μ q²`, each a line through the
/// origin over the first `shells` shells (the paper: 15) of the correctly phased `D(q)`, radially
/// averaged. Moduli per cell (force·length) with the fits' standard errors.
pub fn moduli_through_origin(
    h: &BlockHessian,
    domain: &PeriodicBox,
    positions: &[Vec2],
    shells: usize,
) -> Result<Moduli, Error> {
    check_cells(h, positions)?;
    let lattice = first_shells(domain, shells)?;
    let phases = swirl_geometry::details::Phases::new(&lattice, domain, positions);
    let idx = lattice.indices();
    let d = shell_average(&lattice, false, |k| dynamical_matrix(h, &phases, idx[k]));
    let fits = (
        slope_through_origin(&d.q2, &d.longitudinal),
        slope_through_origin(&d.q2, &d.transverse),
    );
    Ok(Moduli::from_fits(fits.0, fits.1, d.q2.len()))
}

/// `D_αβ(q)` with a phase per component (see the module docs), for wave vector `q` (finite);
/// `positions` those of the Hessian's cells.
pub fn dynamical_matrix_per_component(
    h: &BlockHessian,
    positions: &[Vec2],
    q: Vec2,
) -> Result<DynamicalMatrix, Error> {
    check_cells(h, positions)?;
    if !(q.x.is_finite() && q.y.is_finite()) {
        return Err(Error::InvalidParameter {
            name: "q",
            value: q.norm(),
            expected: "a finite wave vector",
        });
    }
    Ok(per_component(h, positions, q))
}

fn per_component(h: &BlockHessian, positions: &[Vec2], q: Vec2) -> DynamicalMatrix {
    // p[j] = (e^{i q_x x_j}, e^{i q_y y_j}) as (cos, sin) pairs.
    let p: Vec<[(f64, f64); 2]> = positions
        .iter()
        .map(|r| {
            let (sx, cx) = (q.x * r.x).sin_cos();
            let (sy, cy) = (q.y * r.y).sin_cos();
            [(cx, sx), (cy, sy)]
        })
        .collect();
    // Σ conj(a) k b over the components α, β into d[α][β] (re, im).
    let mut d = [[(0.0, 0.0); 2]; 2];
    let mut add = |j: usize, l: usize, k: [f64; 4]| {
        for (alpha, row) in d.iter_mut().enumerate() {
            for (beta, cell) in row.iter_mut().enumerate() {
                let (a, b) = (p[j][alpha], p[l][beta]);
                // conj(a) b = (a.0 b.0 + a.1 b.1) + i (a.0 b.1 − a.1 b.0).
                let kab = k[2 * alpha + beta];
                cell.0 += kab * (a.0 * b.0 + a.1 * b.1);
                cell.1 += kab * (a.0 * b.1 - a.1 * b.0);
            }
        }
    };
    for (j, &b) in h.diagonal().iter().enumerate() {
        add(j, j, b);
    }
    for &(j, l, b) in h.upper() {
        add(j as usize, l as usize, b);
        add(l as usize, j as usize, [b[0], b[2], b[1], b[3]]);
    }
    let inv = 1.0 / positions.len() as f64;
    DynamicalMatrix {
        xx: d[0][0].0 * inv,
        yy: d[1][1].0 * inv,
        xy: [d[0][1].0 * inv, d[0][1].1 * inv],
    }
}

/// `B` and `μ` from the per-component `D(q)` ([`dynamical_matrix_per_component`]), fitted as
/// [`crate::moduli`] fits the correct one: intercepts of `λ/q²` against `q²` over the shells
/// with `|q| ≤ q_fit`.
pub fn moduli_per_component(
    h: &BlockHessian,
    domain: &PeriodicBox,
    positions: &[Vec2],
    q_fit: f64,
) -> Result<Moduli, Error> {
    check_cells(h, positions)?;
    let lattice = QLattice::new(domain, q_fit)?;
    let vectors = lattice.vectors();
    let d = shell_average(&lattice, true, |k| per_component(h, positions, vectors[k]));
    Moduli::from_intercepts(&d, q_fit)
}
