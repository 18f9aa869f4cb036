//! The window's power averaged over directions, `w̄(q)`, and the velocity autocorrelation at
//! one grid point of a PIV field that it weights: the time half of the windowed model.

use super::{Window, sinc};
use crate::Error;
use crate::fits::FitName;

/// `w̄(q) = (1/2π) ∫ dθ |W(q cos θ, q sin θ)|²`, the window's power averaged over the directions
/// of `q` (dimensionless; 1 at `q = 0`), by composite 15-point Gauss–Kronrod over 8 panels of the
/// quadrant (the rectangle's `|W|²` is even in each component).
pub fn window_power(window: &Window, q: f64) -> f64 {
    const PANELS: usize = 8;
    let h = std::f64::consts::FRAC_PI_2 / PANELS as f64;
    let mut sum = 0.0;
    for k in 0..PANELS {
        let a = k as f64 * h;
        sum += crate::quadrature::gauss_kronrod_15(
            |th: f64| window.transfer([q * th.cos(), q * th.sin()]).powi(2),
            a,
            a + h,
        );
    }
    sum / std::f64::consts::FRAC_PI_2
}

/// [`window_power`] tabulated on `0 ≤ q ≤ q_max` with its derivative (4096 intervals, cubic
/// Hermite interpolation: smooth to first order, so adaptive quadrature over it converges, and
/// accurate to `h⁴ max|w̄⁗|/384`; checked against the direct quadrature in the tests), so that
/// a fit's many autocorrelations cost one table.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowPower {
    window: Window,
    step: f64,
    table: Vec<[f64; 2]>,
}

impl WindowPower {
    /// The table of `window`'s power up to `q_max` (1/length, finite and positive).
    pub fn new(window: Window, q_max: f64) -> Result<Self, Error> {
        crate::error::check("q_max", q_max, false)?;
        const N: usize = 4096;
        let step = q_max / N as f64;
        let table = (0..=N)
            .map(|k| window_power_and_slope(&window, k as f64 * step))
            .collect();
        Ok(Self {
            window,
            step,
            table,
        })
    }

    /// The window.
    pub fn window(&self) -> Window {
        self.window
    }

    /// `w̄(q)` by cubic Hermite interpolation; the direct quadrature beyond the table.
    pub fn at(&self, q: f64) -> f64 {
        let x = q / self.step;
        let k = x.floor();
        if !(k >= 0.0 && (k as usize) < self.table.len() - 1) {
            return window_power(&self.window, q);
        }
        // Hermite with w̄'s exact slope: spline1d and rsl-interpolation estimate slopes from the
        // values, which would lose the table's h⁴ accuracy.
        let (i, t) = (k as usize, x - k);
        let ([y0, d0], [y1, d1]) = (self.table[i], self.table[i + 1]);
        let (t2, t3) = (t * t, t * t * t);
        let h = self.step;
        (2.0 * t3 - 3.0 * t2 + 1.0) * y0
            + (t3 - 2.0 * t2 + t) * h * d0
            + (-2.0 * t3 + 3.0 * t2) * y1
            + (t3 - t2) * h * d1
    }
}

/// `(w̄(q), dw̄/dq)` by the quadrature of [`window_power`].
fn window_power_and_slope(window: &Window, q: f64) -> [f64; 2] {
    const PANELS: usize = 8;
    let h = std::f64::consts::FRAC_PI_2 / PANELS as f64;
    let [wx, wy] = window.side;
    let (mut value, mut slope) = (0.0, 0.0);
    for k in 0..PANELS {
        let a = k as f64 * h;
        value += crate::quadrature::gauss_kronrod_15(
            |th: f64| window.transfer([q * th.cos(), q * th.sin()]).powi(2),
            a,
            a + h,
        );
        slope += crate::quadrature::gauss_kronrod_15(
            |th: f64| {
                let (a, b) = (0.5 * wx * th.cos(), 0.5 * wy * th.sin());
                let (sa, sb) = (sinc(a * q), sinc(b * q));
                let dw = a * sinc_slope(a * q) * sb + b * sa * sinc_slope(b * q);
                2.0 * sa * sb * dw
            },
            a,
            a + h,
        );
    }
    [value, slope].map(|v| v / std::f64::consts::FRAC_PI_2)
}

/// `d sinc(u)/du = (cos u − sinc u)/u`, `−u/3 + u³/30` near 0.
fn sinc_slope(u: f64) -> f64 {
    if u.abs() < 1e-3 {
        -u / 3.0 + u * u * u / 30.0
    } else {
        (u.cos() - sinc(u)) / u
    }
}

/// The velocity autocorrelation at one grid point of PIV's field, `⟨v_W(t)·v_W(0)⟩`
/// (length²/time²): the continuum's [`crate::velocity_autocorrelation`] with each mode weighted
/// by the window's power `w̄(q)` ([`window_power`], from the table `power`) — a point's own time
/// series has no aliases. Relative tolerance `rel_tol` (≥ 1e-15) on the `q` integral.
pub fn windowed_autocorrelation(
    p: &crate::Elastic,
    power: &WindowPower,
    t: f64,
    rel_tol: f64,
) -> Result<crate::Estimate, Error> {
    windowed_autocorrelation_of(p, power, (t, crate::FrameVelocity::Instantaneous), rel_tol)
}

/// [`windowed_autocorrelation`] of the velocities a frame holds: for
/// [`crate::FrameVelocity::Displacement`], each mode also averaged over the frame interval
/// ([`crate::velocity_autocorrelation_of`]; lags 0 and `≥ Δ`).
pub fn windowed_autocorrelation_of(
    p: &crate::Elastic,
    power: &WindowPower,
    (t, frame): (f64, crate::FrameVelocity),
    rel_tol: f64,
) -> Result<crate::Estimate, Error> {
    let side = power.window.side[0].max(power.window.side[1]);
    // The zeros of sinc along the longer side: where w̄(q) has its minima.
    let breaks: Vec<f64> = (1..64)
        .map(|k| std::f64::consts::TAU * k as f64 / side)
        .take_while(|&q| q < p.q_max())
        .collect();
    let weight = |q: f64| power.at(q);
    let w = crate::theory::ModeWeight {
        weight: &weight,
        breaks: &breaks,
    };
    crate::theory::weighted_autocorrelation(p, (t, frame), rel_tol, Some(w))
}

/// [`crate::fits::fit_persistence_time`] for PIV: `τ` from the normalised autocorrelation of
/// the gridded field at fixed `ξ_T`, the model's modes weighted by the window's power
/// ([`windowed_autocorrelation_of`] of the frames' velocities [`FitOptions::velocity`](crate::fits::FitOptions::velocity),
/// relative tolerance 1e-8). A window removes the fast
/// short-wavelength modes, so the plain model read on PIV data returns too long a `τ`.
pub fn fit_windowed_persistence_time(
    (t, c, sigma): (&[f64], &[f64], Option<&[f64]>),
    xi_transverse: f64,
    opts: &crate::fits::FitOptions,
    window: &Window,
) -> Result<crate::fits::AutocorrelationFit, Error> {
    let what = FitName {
        fit: "windowed velocity autocorrelation",
        symbol: "τ",
        linear: 0,
    };
    let q_max = opts.cutoff.wave_number(opts.cell_size)?;
    let power = WindowPower::new(*window, q_max)?;
    let frame = opts.velocity;
    let auto = |s: &crate::Elastic, t: f64| {
        Ok(windowed_autocorrelation_of(s, &power, (t, frame), 1e-8)?.value)
    };
    crate::fits::fit_tau_with((t, c, sigma), xi_transverse, opts, &auto, what)
}
