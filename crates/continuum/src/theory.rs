//! The closed forms and integrals of the continuum theory (physics §5). `G(q)` uses the
//! intensive normalisation `v(q) = N^{-1/2} Σ_j e^{iq·r_j} v_j`, so `G → v0²` as `τ → 0`.

use std::f64::consts::PI;

use crate::params::finite;
use crate::quadrature::{Estimate, integrate};
use crate::{Elastic, Error, FrameVelocity, bessel};

/// Relative tolerance of the quadratures when none is given.
pub const DEFAULT_REL_TOL: f64 = 1e-12;

/// `ln(1 + x)/x`, exact as `x → 0` (→ 1) and for huge `x`.
#[inline]
pub(crate) fn ln1p_over_x(x: f64) -> f64 {
    if x.abs() < 1e-8 {
        1.0 - x / 2.0 + x * x / 3.0
    } else {
        x.ln_1p() / x
    }
}

/// `expm1(z)/z`, exact near 0 (→ 1).
#[inline]
fn expm1_over_z(z: f64) -> f64 {
    if z.abs() < 1e-8 {
        1.0 + z / 2.0 + z * z / 6.0
    } else {
        z.exp_m1() / z
    }
}

impl Elastic {
    /// `ξ_L²` and `ξ_T²` without a square root.
    fn xi2(&self) -> [f64; 2] {
        let s = self.noise().persistence_time() / self.noise().friction();
        [
            (self.bulk_modulus() + self.shear_modulus()) * s,
            self.shear_modulus() * s,
        ]
    }
    fn v02(&self) -> f64 {
        self.noise().speed() * self.noise().speed()
    }
}

fn non_negative(name: &'static str, v: f64) -> Result<f64, Error> {
    let v = finite(name, v)?;
    if v < 0.0 {
        return Err(Error::InvalidParameter {
            name,
            value: v,
            expected: "finite and non-negative",
        });
    }
    Ok(v)
}

/// Velocity structure factor `G(q) = (v0²/2) [1/(1 + ξ_L² q²) + 1/(1 + ξ_T² q²)]`
/// (length²/time²), for `q ≥ 0` (1/length).
pub fn velocity_structure(p: &Elastic, q: f64) -> Result<f64, Error> {
    let q = non_negative("q", q)?;
    let [l2, t2] = p.xi2();
    Ok(p.v02() * structure_shape(l2, t2, q))
}

/// The shape of `G(q)`: `G/v0² = ½ [1/(1 + ξ_L² q²) + 1/(1 + ξ_T² q²)]` (dimensionless), from
/// `ξ_L²`, `ξ_T²` (length²) and `q` (1/length); 1 at `q = 0`. The one form behind the theory,
/// the fits and the PIV scene's fitted curve. The raw form: its inputs are taken as given (a NaN
/// gives NaN); [`velocity_structure`] is the checked entry.
///
/// ```
/// // ξ_L = ξ_T = 1 at q = 1: each mode at half weight.
/// assert_eq!(swirl_continuum::structure_shape(1.0, 1.0, 1.0), 0.5);
/// ```
pub fn structure_shape(xi_longitudinal2: f64, xi_transverse2: f64, q: f64) -> f64 {
    let q2 = q * q;
    0.5 * (1.0 / (1.0 + xi_longitudinal2 * q2) + 1.0 / (1.0 + xi_transverse2 * q2))
}

/// Converts the intensive `G(q)` to the unnormalised `⟨|Σ_j e^{iq·r_j} v_j|²⟩ = N·G(q)` that some
/// papers plot, for `n_cells ≥ 1`.
pub fn to_unnormalised(g: f64, n_cells: usize) -> Result<f64, Error> {
    let g = finite("G(q)", g)?;
    if n_cells == 0 {
        return Err(Error::InvalidParameter {
            name: "n_cells",
            value: 0.0,
            expected: "at least 1",
        });
    }
    Ok(g * n_cells as f64)
}

/// Mean square velocity
/// `⟨|v|²⟩ = (v0² a²/8π) [ξ_L^{-2} ln(1 + ξ_L² q_m²) + ξ_T^{-2} ln(1 + ξ_T² q_m²)]`
/// (length²/time²), computed as `q_m² · ln(1+x)/x`, `x = ξ² q_m²`, so that `ξ → 0` gives the
/// finite limit `(v0² a²/4π) q_m²`.
pub fn mean_square_velocity(p: &Elastic) -> f64 {
    let qm2 = p.q_max() * p.q_max();
    let a2 = p.cell_size() * p.cell_size();
    let [l2, t2] = p.xi2();
    p.v02() * a2 / (8.0 * PI) * qm2 * (ln1p_over_x(l2 * qm2) + ln1p_over_x(t2 * qm2))
}

/// Equal-time velocity correlation in real space, valid for `r ≳ a`:
/// `C_vv(r) = (a² v0²/4π) [K0(r/ξ_L)/ξ_L² + K0(r/ξ_T)/ξ_T²]` (length²/time²), `r > 0`.
/// Underflows to 0 where the true value is below ~1e-308 (`r/ξ ≳ 705`).
pub fn velocity_correlation(p: &Elastic, r: f64) -> Result<f64, Error> {
    let r = non_negative("r", r)?;
    if r == 0.0 {
        return Err(Error::DivergentAtOrigin);
    }
    let pre = p.cell_size() * p.cell_size() * p.v02() / (4.0 * PI);
    let term = |xi2: f64| bessel::k0(r / xi2.sqrt()) / xi2;
    let [l2, t2] = p.xi2();
    Ok(pre * (term(l2) + term(t2)))
}

/// Large-distance asymptote (`r ≫ ξ`) of [`velocity_correlation`]:
/// `(a² v0²/4π) sqrt(π/2r) [e^{−r/ξ_L}/ξ_L^{3/2} + e^{−r/ξ_T}/ξ_T^{3/2}]`, `r > 0`.
pub fn velocity_correlation_asymptotic(p: &Elastic, r: f64) -> Result<f64, Error> {
    let r = non_negative("r", r)?;
    if r == 0.0 {
        return Err(Error::DivergentAtOrigin);
    }
    let pre = p.cell_size() * p.cell_size() * p.v02() / (4.0 * PI) * (PI / (2.0 * r)).sqrt();
    let term = |xi: f64| (-r / xi).exp() / (xi * xi.sqrt());
    Ok(pre * (term(p.xi_longitudinal()) + term(p.xi_transverse())))
}

/// Cut-off-regularised velocity correlation
/// `C_vv(r) = (a²/2π) ∫_0^{q_m} q J0(qr) G(q) dq` (length²/time²), finite at `r = 0` where it
/// equals [`mean_square_velocity`]. The oscillatory integral is split at the half periods `π/r`
/// of `J0(qr)` and at the scales `1/ξ` of `G`, each panel integrated adaptively; the cost grows as
/// `q_m r` (about 10⁴ panels at `q_m r = 3·10⁴`).
pub fn velocity_correlation_regularised(p: &Elastic, r: f64) -> Result<Estimate, Error> {
    let r = non_negative("r", r)?;
    let qm = p.q_max();
    let [l2, t2] = p.xi2();
    let mut breaks = vec![0.0, qm];
    for xi2 in [l2, t2] {
        // The Lorentzians vary on 1/ξ: geometric breakpoints from there up to q_m.
        let mut q = 0.25 / xi2.sqrt();
        while q < qm {
            breaks.push(q);
            q *= 4.0;
        }
    }
    if r > 0.0 {
        let n = (qm * r / PI).ceil();
        if n > 1e7 {
            return Err(Error::InvalidParameter {
                name: "r",
                value: r,
                expected: "at most 1e7·π/q_m (the oscillatory integral would need over 10^7 panels)",
            });
        }
        let h = qm / n;
        breaks.extend((1..n as usize).map(|k| k as f64 * h));
    }
    breaks.sort_unstable_by(f64::total_cmp);
    breaks.dedup();
    let v02 = p.v02();
    let g = |q: f64| v02 * structure_shape(l2, t2, q);
    // Absolute tolerance scaled by the r = 0 value: the sum of the oscillating panels can be far
    // smaller than its terms.
    let scale = mean_square_velocity(p);
    let pre = p.cell_size() * p.cell_size() / (2.0 * PI);
    let e = integrate(
        |q| q * bessel::j0(q * r) * g(q),
        &breaks,
        1e-17 * scale / pre,
        DEFAULT_REL_TOL,
        100 * breaks.len() + 1000,
    )?;
    Ok(Estimate {
        value: pre * e.value,
        error: pre * e.error,
        evaluations: e.evaluations,
    })
}

/// The autocorrelation integrand of one branch with modulus `M`, in the variable `x = M q²/ζ`:
/// `h(x) = (x e^{−xt} − c e^{−ct}) / (x² − c²)` with `c = 1/τ` (time). The removable singularity
/// at `x = c` is divided out analytically: with `z = (c − x)t`,
/// `h = e^{−ct} [1 − x t · expm1(z)/z] / (x + c)` for `|z| ≤ 1`; the direct form elsewhere.
#[inline]
pub fn autocorrelation_integrand(x: f64, c: f64, t: f64) -> f64 {
    let z = (c - x) * t;
    if z.abs() <= 1.0 {
        (-c * t).exp() * (1.0 - x * t * expm1_over_z(z)) / (x + c)
    } else {
        (x * (-x * t).exp() - c * (-c * t).exp()) / ((x - c) * (x + c))
    }
}

/// Velocity autocorrelation
/// `⟨v(t)·v(0)⟩ = (a² v0² ζ/4πτ) ∫_0^{q_m} q dq [T(B+μ, q, t) + T(μ, q, t)]` (length²/time²) with
/// `T(M,q,t) = (M q² e^{−Mq²t/ζ} − (ζ/τ)e^{−t/τ}) / (M² q⁴ − (ζ/τ)²)`, by adaptive quadrature to
/// relative tolerance [`DEFAULT_REL_TOL`]. Even in `t`. At `t = 0` it equals
/// [`mean_square_velocity`]; its time integral over `[0, ∞)` vanishes.
pub fn velocity_autocorrelation(p: &Elastic, t: f64) -> Result<Estimate, Error> {
    velocity_autocorrelation_with(p, t, DEFAULT_REL_TOL)
}

/// [`velocity_autocorrelation`] with a chosen relative tolerance (≥ 1e-15).
pub fn velocity_autocorrelation_with(p: &Elastic, t: f64, rel_tol: f64) -> Result<Estimate, Error> {
    weighted_autocorrelation(p, (t, FrameVelocity::Instantaneous), rel_tol, None)
}

/// The autocorrelation of the velocities a frame holds (length²/time²): for
/// [`FrameVelocity::Displacement`] over `Δ`, `C_Δ(t) = Δ⁻² ∫_{−Δ}^{Δ} (Δ − |u|) C(t + u) du`
/// of [`velocity_autocorrelation`]'s `C`, each mode averaged in closed form
/// ([`crate::displacement_integrand`]); at `t = 0` and `t ≥ Δ` only (an error between).
/// [`FrameVelocity::Instantaneous`] gives [`velocity_autocorrelation_with`].
pub fn velocity_autocorrelation_of(
    p: &Elastic,
    t: f64,
    frame: FrameVelocity,
    rel_tol: f64,
) -> Result<Estimate, Error> {
    weighted_autocorrelation(p, (t, frame), rel_tol, None)
}

/// A weight `w(q)` on the modes of the autocorrelation's integral (a PIV window's angular mean
/// power), and the wave numbers where it has kinks or minima (quadrature breakpoints).
pub(crate) struct ModeWeight<'a> {
    pub(crate) weight: &'a dyn Fn(f64) -> f64,
    pub(crate) breaks: &'a [f64],
}

/// The autocorrelation's integral at lag `t` of the frames' velocities `frame`, with each mode
/// `q` weighted by `w(q)` (none: weight 1).
pub(crate) fn weighted_autocorrelation(
    p: &Elastic,
    (t, frame): (f64, FrameVelocity),
    rel_tol: f64,
    weight: Option<ModeWeight<'_>>,
) -> Result<Estimate, Error> {
    let t = finite("t", t)?.abs();
    let interval = frame.interval()?;
    let t = match interval {
        Some(dt) => crate::sampling::displacement_lag(t, dt)?,
        None => t,
    };
    let h = |x: f64, c: f64| match interval {
        Some(dt) => crate::sampling::displacement_integrand(x, c, t, dt),
        None => autocorrelation_integrand(x, c, t),
    };
    if !(rel_tol.is_finite() && rel_tol >= 1e-15) {
        return Err(Error::InvalidParameter {
            name: "rel_tol",
            value: rel_tol,
            expected: "finite and at least 1e-15",
        });
    }
    let zeta = p.noise().friction();
    let tau = p.noise().persistence_time();
    let c = 1.0 / tau;
    let qm2 = p.q_max() * p.q_max();
    // q dq = ζ dx / (2M): each branch is (1/2M) ∫_0^{M q_m²/ζ} h(x) dx.
    let mut total = 0.0;
    let mut error = 0.0;
    let mut evaluations = 0;
    for m in [p.bulk_modulus() + p.shear_modulus(), p.shear_modulus()] {
        let x_max = m * qm2 / zeta;
        // Breakpoints on a geometric ladder from the smallest scale of h (c, or 1/t where e^{−xt}
        // decays) up to x_max, plus the removable singularity x = c itself.
        let mut breaks = vec![0.0, x_max];
        let mut smallest = if t > 0.0 { c.min(1.0 / t) } else { c };
        if let Some(dt) = interval {
            // The triangle over one interval bends h where x ~ 1/Δ.
            smallest = smallest.min(1.0 / dt);
            if 1.0 / dt < x_max {
                breaks.push(1.0 / dt);
            }
        }
        let mut x = 0.5 * smallest;
        while x < x_max {
            breaks.push(x);
            x *= 8.0;
        }
        if c < x_max {
            breaks.push(c);
        }
        let e = match &weight {
            None => {
                breaks.sort_unstable_by(f64::total_cmp);
                integrate(|x| h(x, c), &breaks, 0.0, rel_tol, 400)?
            }
            Some(w) => {
                let to_x = |q: f64| m * q * q / zeta;
                breaks.extend(w.breaks.iter().map(|&q| to_x(q)).filter(|&x| x < x_max));
                breaks.sort_unstable_by(f64::total_cmp);
                let f = |x: f64| (w.weight)((x * zeta / m).sqrt()) * h(x, c);
                integrate(f, &breaks, 0.0, rel_tol, 4000)?
            }
        };
        total += e.value / (2.0 * m);
        error += e.error / (2.0 * m);
        evaluations += e.evaluations;
    }
    let pre = p.cell_size() * p.cell_size() * p.v02() * zeta / (4.0 * PI * tau);
    Ok(Estimate {
        value: pre * total,
        error: pre * error,
        evaluations,
    })
}
