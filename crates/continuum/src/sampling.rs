//! What a frame's velocity is: the instantaneous velocity, or (PIV's, and that of any tracked
//! position) the displacement over one frame interval divided by it (physics §6, "The
//! autocorrelation through the frame interval").
//!
//! A displacement velocity `v_Δ(t) = Δ⁻¹ ∫_t^{t+Δ} v(s) ds` has the autocorrelation
//! `C_Δ(t) = Δ⁻² ∫_{−Δ}^{Δ} (Δ − |u|) C(t + u) du` (a triangle of width `2Δ` over `C`, even in
//! its argument). Each mode of the continuum's `C` is a sum of exponentials `e^{−λt}`, so the
//! triangle acts on each exponential in closed form: at a lag `t ≥ Δ`,
//! `e^{−λt} → e^{−λ(t−Δ)} S(λΔ)²` with `S(y) = (1 − e^{−y})/y`, and at `t = 0`,
//! `e^{−λ|t|} → 2P(λΔ)` with `P(y) = (y − 1 + e^{−y})/y²`. Lags strictly between 0 and `Δ` mix
//! both and are never measured; they are refused.

use crate::Error;

/// How a frame's velocity samples the motion.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum FrameVelocity {
    /// The velocity at the frame's instant (a simulation's, or a synthetic field's).
    #[default]
    Instantaneous,
    /// The displacement over one frame interval divided by it, `(r(t + Δ) − r(t))/Δ`: what PIV
    /// and particle tracking measure. `interval` is `Δ` (time; finite and positive).
    Displacement {
        /// The frame interval `Δ` (time).
        interval: f64,
    },
}

impl FrameVelocity {
    /// The frame interval of a displacement velocity, checked finite and positive; `None` for
    /// an instantaneous one.
    pub(crate) fn interval(self) -> Result<Option<f64>, Error> {
        match self {
            Self::Instantaneous => Ok(None),
            Self::Displacement { interval } => {
                crate::error::check("frame interval", interval, false).map(Some)
            }
        }
    }
}

/// `S(y) = (1 − e^{−y})/y` (1 at 0) and `S'(y) = (e^{−y}(1 + y) − 1)/y²` (its series below 2).
fn s_and_slope(y: f64) -> (f64, f64) {
    let s = if y == 0.0 { 1.0 } else { -(-y).exp_m1() / y };
    let slope = if y < 2.0 {
        // Σ_{n≥1} (−1)ⁿ n yⁿ⁻¹/(n+1)!
        series(y, 1, true)
    } else {
        ((-y).exp() * (1.0 + y) - 1.0) / (y * y)
    };
    (s, slope)
}

/// `P(y) = (y − 1 + e^{−y})/y²` (½ at 0) and `P'(y) = (2 − y − (2 + y)e^{−y})/y³`, by their
/// series below 2 (where the closed forms cancel).
fn p_and_slope(y: f64) -> (f64, f64) {
    if y < 2.0 {
        // P = Σ_{n≥0} (−1)ⁿ yⁿ/(n+2)!, P' = Σ_{n≥1} (−1)ⁿ n yⁿ⁻¹/(n+2)!
        (series(y, 2, false), series(y, 2, true))
    } else {
        let e = (-y).exp();
        (
            (y - 1.0 + e) / (y * y),
            (2.0 - y - (2.0 + y) * e) / (y * y * y),
        )
    }
}

/// `Σ_{n≥0} (−1)ⁿ yⁿ/(n+k)!` (`slope` false) or its derivative `Σ_{n≥1} (−1)ⁿ n yⁿ⁻¹/(n+k)!`
/// (`slope` true), for `0 ≤ y < 2`: 30 terms leave less than `2³⁰/32!` ≈ 4e-27.
fn series(y: f64, k: usize, slope: bool) -> f64 {
    let mut factorial: f64 = (1..=k).map(|i| i as f64).product();
    let (mut power, mut sum) = (1.0, 0.0);
    for n in 0..30 {
        if n > 0 {
            factorial *= (n + k) as f64;
        }
        let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
        match (slope, n) {
            (false, _) => {
                sum += sign * power / factorial;
                power *= y;
            }
            (true, 0) => {}
            (true, _) => {
                sum += sign * n as f64 * power / factorial;
                power *= y;
            }
        }
    }
    sum
}

/// The triangle-averaged exponential `F(λ)` and `G(λ) = d(λF)/dλ` at one lag: `t ≥ Δ` gives
/// `F = e^{−λs} S(λΔ)²` with `s = t − Δ`; `t = 0` gives `F = 2P(λΔ)`.
fn averaged(lambda: f64, t: f64, interval: f64) -> (f64, f64) {
    let y = lambda * interval;
    if t == 0.0 {
        let (p, dp) = p_and_slope(y);
        (2.0 * p, 2.0 * (p + y * dp))
    } else {
        let s = t - interval;
        let e = (-lambda * s).exp();
        let (sy, dsy) = s_and_slope(y);
        let f = e * sy * sy;
        (f, f * (1.0 - lambda * s) + e * 2.0 * y * sy * dsy)
    }
}

/// The mode function of the autocorrelation integral for displacement velocities over the
/// frame interval `interval` (`Δ`, time), in the variable `x = Mq²/ζ` with `c = 1/τ`:
/// `h_Δ(x) = (x F(x) − c F(c))/(x² − c²)`, the triangle average of
/// [`crate::autocorrelation_integrand`] (module docs for `F`). Where `x` and `c` are close
/// (`|x − c| ≤ (x + c)/2` and `|x − c|(t − Δ) ≤ 1`) the difference is written as
/// `∫_c^x (λF)' dλ / ((x − c)(x + c))`, a 15-point Kronrod rule over a smooth integrand,
/// which is exact to rounding at `x = c`; the direct form elsewhere. Defined at `t = 0` and
/// at `t ≥ Δ` (1/time).
pub fn displacement_integrand(x: f64, c: f64, t: f64, interval: f64) -> f64 {
    let d = x - c;
    let s = (t - interval).max(0.0);
    if d.abs() <= 0.5 * (x + c) && d.abs() * s <= 1.0 {
        if d == 0.0 {
            return averaged(c, t, interval).1 / (2.0 * c);
        }
        let integral = crate::quadrature::gauss_kronrod_15(|l| averaged(l, t, interval).1, c, x);
        integral / (d * (x + c))
    } else {
        (x * averaged(x, t, interval).0 - c * averaged(c, t, interval).0) / (d * (x + c))
    }
}

/// Checks that a displacement velocity's autocorrelation is asked at a lag it defines:
/// `t = 0` or `t ≥ Δ` (to one part in 10⁹, for lags written as `k·Δ`); returns the lag, with
/// `t` within that rounding of `Δ` taken as `Δ`.
pub(crate) fn displacement_lag(t: f64, interval: f64) -> Result<f64, Error> {
    if t == 0.0 || t >= interval {
        return Ok(t);
    }
    if t >= interval * (1.0 - 1e-9) {
        return Ok(interval);
    }
    Err(Error::InvalidParameter {
        name: "lag t of a displacement velocity's autocorrelation",
        value: t,
        expected: "0 or at least one frame interval (lags between mix the two sides of the \
                   triangle and are never measured)",
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quadrature::integrate;

    /// The triangle average `Δ⁻² ∫_{−Δ}^{Δ} (Δ − |u|) h(x, c, |t + u|) du` of the plain mode
    /// function, by adaptive quadrature (split at `u = 0` and `u = −t`).
    fn brute(x: f64, c: f64, t: f64, dt: f64) -> f64 {
        let f = |u: f64| (dt - u.abs()) * crate::autocorrelation_integrand(x, c, (t + u).abs());
        let mut breaks = vec![-dt, 0.0, dt];
        if t > 0.0 && t < dt {
            breaks.push(-t);
        }
        breaks.sort_unstable_by(f64::total_cmp);
        integrate(f, &breaks, 0.0, 1e-14, 2000).unwrap().value / (dt * dt)
    }

    /// Against the direct quadrature of the triangle over the plain mode function, at the
    /// removable singularity `x = c`, next to it, far from it, and for rates from 10⁻⁶ to 10³
    /// per frame interval.
    #[test]
    fn matches_the_triangle_average_of_the_instantaneous_mode() {
        let dt = 0.7;
        for c in [1e-6, 0.03, 1.3, 40.0, 1.5e3] {
            for x in [
                0.0,
                1e-7,
                0.3 * c,
                c * (1.0 - 1e-9),
                c,
                c * (1.0 + 1e-6),
                1.4 * c,
                9.0 * c,
            ] {
                for t in [0.0, dt, 2.0 * dt, 7.0 * dt] {
                    let (got, want) = (displacement_integrand(x, c, t, dt), brute(x, c, t, dt));
                    let scale = brute(0.0, c, t, dt).abs().max(want.abs());
                    assert!(
                        (got - want).abs() <= 2e-12 * scale,
                        "x = {x}, c = {c}, t = {t}: {got} against {want}"
                    );
                }
            }
        }
    }

    /// As the interval shrinks the average becomes the instantaneous mode function.
    #[test]
    fn a_vanishing_interval_gives_the_instantaneous_mode() {
        for (x, c, t) in [(0.2, 0.05, 3.0), (0.05, 0.05, 0.0), (4.0, 0.1, 1.0)] {
            let dt = 1e-7;
            let want = crate::autocorrelation_integrand(x, c, t);
            let got = displacement_integrand(x, c, t.max(dt), dt);
            assert!(
                (got - want).abs() <= 1e-6 * want.abs(),
                "{got} against {want}"
            );
        }
    }

    /// The series and the closed forms of `S'`, `P` and `P'` meet at `y = 2`, and `P'` is the
    /// slope of `P` (a central difference).
    #[test]
    fn series_and_closed_forms_agree() {
        let (y, e) = (2.0f64, (-2.0f64).exp());
        assert!((s_and_slope(y - 1e-15).1 - (e * (1.0 + y) - 1.0) / (y * y)).abs() < 1e-15);
        let (p, dp) = p_and_slope(y - 1e-15);
        assert!((p - (y - 1.0 + e) / (y * y)).abs() < 1e-15);
        assert!((dp - (2.0 - y - (2.0 + y) * e) / (y * y * y)).abs() < 1e-15);
        for y in [0.0, 0.3, 1.9, 2.5, 30.0] {
            let h = 1e-5;
            let fd = (p_and_slope(y + h).0 - p_and_slope((y - h).max(0.0)).0)
                / (y + h - (y - h).max(0.0));
            assert!((p_and_slope(y).1 - fd).abs() < 1e-6, "y = {y}");
        }
        assert_eq!(p_and_slope(0.0), (0.5, -1.0 / 6.0));
        assert_eq!(s_and_slope(0.0), (1.0, -0.5));
    }

    #[test]
    fn lags_inside_the_first_interval_are_refused() {
        assert_eq!(displacement_lag(0.0, 2.0), Ok(0.0));
        assert_eq!(displacement_lag(2.0 * (1.0 - 1e-12), 2.0), Ok(2.0));
        assert_eq!(displacement_lag(6.0, 2.0), Ok(6.0));
        let e = displacement_lag(1.0, 2.0).unwrap_err().to_string();
        assert!(e.contains("at least one frame interval"), "{e}");
    }
}
