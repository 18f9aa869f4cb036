//! What PIV measures of the continuum's `G(q)` (physics §6): each PIV vector is the average of
//! the velocity over an interrogation window centred on its grid point, so the gridded field is
//! the continuum field convolved with the window and sampled on the grid. Its spectrum is
//!
//! `G_PIV(q) = A Σ_K |W(q + K)|² S(|q + K|) + N`,
//!
//! with `W` the window's transfer function, `K = 2π(m/Δx, n/Δy)` the grid's reciprocal vectors
//! (the aliases of wave numbers beyond the grid's Nyquist), `S` the continuum shape
//! [`crate::structure_shape`] at `ξ_L² = r ξ_T²`, `A` an amplitude and `N` a white floor (PIV's
//! measurement noise). [`fit_windowed_structure`] fits `ξ_T` with `A` and `N` free: the
//! amplitude is not tied to the continuum's `⟨|v|²⟩`, which PIV's windows do not see.
//!
//! ```
//! use swirl_continuum::window::Window;
//!
//! // 32 µm windows at 50 % overlap: a 16 µm grid.
//! let w = Window::from_overlap([16.0, 16.0], 0.5)?;
//! assert_eq!(w.side(), [32.0, 32.0]);
//! assert_eq!(w.transfer([0.0, 0.0]), 1.0);
//! // The first zero along x is at q = 2π/32 µm⁻¹, the grid's Nyquist wave number π/16.
//! assert!(w.transfer([std::f64::consts::PI / 16.0, 0.0]).abs() < 1e-15);
//! # Ok::<(), swirl_continuum::Error>(())
//! ```

use crate::Error;
use crate::fits::{Chi2, Fit, FitName, fit_log};

mod power;
pub use power::{
    WindowPower, fit_windowed_persistence_time, window_power, windowed_autocorrelation,
    windowed_autocorrelation_of,
};

/// The grid's aliases `K = 2π(m/Δx, n/Δy)` with `|m|, |n| ≤ ALIASES` in the model. The first ring
/// left out lies at `|q + K| ≥ 5π/Δ`, where `|W|² ≤ (Δ/(2.5π w))²` (0.004 for `w = 2Δ`) and `S`
/// has fallen below `1/(ξ_T q)²`; the test against windows averaged in real space checks the sum.
const ALIASES: i32 = 2;

/// A PIV interrogation window with uniform weight (top hat) over a `w_x × w_y` rectangle, the
/// weighting of a cross-correlation over a square window without a window function. Its
/// transfer function is `W(q) = sinc(q_x w_x/2) sinc(q_y w_y/2)`, `sinc u = sin u / u`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Window {
    side: [f64; 2],
}

impl Window {
    /// A window of sides `side` (length unit of the data), both finite and positive.
    pub fn new(side: [f64; 2]) -> Result<Self, Error> {
        for s in side {
            crate::error::check("window side", s, false)?;
        }
        Ok(Self { side })
    }

    /// The window of a PIV grid of spacing `spacing` whose windows overlap by the fraction
    /// `overlap ∈ [0, 1)` (0.5 is the common setting): side `= spacing / (1 − overlap)`.
    pub fn from_overlap(spacing: [f64; 2], overlap: f64) -> Result<Self, Error> {
        if !(overlap.is_finite() && (0.0..1.0).contains(&overlap)) {
            return Err(Error::InvalidParameter {
                name: "overlap",
                value: overlap,
                expected: "a fraction in [0, 1) (0.5 for windows overlapping by half)",
            });
        }
        Self::new(spacing.map(|d| d / (1.0 - overlap)))
    }

    /// The sides `[w_x, w_y]` (length).
    pub fn side(&self) -> [f64; 2] {
        self.side
    }

    /// `W(q) = sinc(q_x w_x/2) sinc(q_y w_y/2)` (dimensionless; `q` in 1/length).
    pub fn transfer(&self, q: [f64; 2]) -> f64 {
        sinc(0.5 * q[0] * self.side[0]) * sinc(0.5 * q[1] * self.side[1])
    }

    /// The wave number at which `|W|²` along the longer side falls to ½,
    /// `q_½ = 2 u_½ / max(w_x, w_y)` with `sinc² u_½ = ½`, `u_½ = 1.3915574`: the default upper end
    /// of the fitted range, below the window's first strong suppression (1/length).
    pub fn half_power_wavenumber(&self) -> f64 {
        2.0 * HALF_POWER_U / self.side[0].max(self.side[1])
    }
}

/// The root of `sinc² u = ½` (to 1e-15; checked in the tests by bisection).
const HALF_POWER_U: f64 = 1.391_557_378_251_510_2;

fn sinc(u: f64) -> f64 {
    if u.abs() < 1e-4 {
        1.0 - u * u / 6.0
    } else {
        u.sin() / u
    }
}

/// The measured shells a windowed fit sees: per shell its lattice vectors `q` (1/length), the
/// measured `G(q)` averaged over them, and its standard error.
#[derive(Debug, Clone, Copy)]
pub struct ShellData<'a> {
    /// The lattice vectors of each shell (1/length).
    pub vectors: &'a [Vec<[f64; 2]>],
    /// The shells' measured `G` (any normalisation: the amplitude is fitted).
    pub g: &'a [f64],
    /// Their standard errors (same unit as `g`), finite and positive.
    pub sigma: &'a [f64],
}

/// How a gridded field samples the continuum.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Sampling {
    /// PIV: each vector the average over an interrogation window centred on its grid point
    /// (`W` of the window, and the grid's aliases).
    Windows(Window),
    /// Each vector the field at its grid point (`W = 1`, with the aliases): a continuum or a
    /// simulation read at points.
    Points,
    /// A field whose spectrum lives on the grid's own lattice (`W = 1`, no aliases): swirl's
    /// synthetic fields, generated on the grid.
    Lattice,
}

/// The PIV grid and window, and the fixed parameters of a windowed fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowedSetup {
    /// How the gridded vectors sample the field.
    pub sampling: Sampling,
    /// The grid spacing `[Δx, Δy]` (length), which sets the aliases.
    pub spacing: [f64; 2],
    /// `(B+μ)/μ`, held fixed.
    pub modulus_ratio: f64,
    /// Shells with `|q|` above this are left out (default: the window's
    /// [`Window::half_power_wavenumber`], or just below the grid's Nyquist `π/max(Δx, Δy)`
    /// without windows).
    pub q_max: Option<f64>,
    /// Confidence level of the interval (e.g. 0.95).
    pub confidence: f64,
}

/// A fitted value and its standard error.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Estimate2 {
    /// The value.
    pub value: f64,
    /// Its standard error (at the fitted `ξ_T`; the `ξ_T` error is carried by [`Fit`]).
    pub standard_error: f64,
}

/// Result of [`fit_windowed_structure`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct WindowedFit {
    /// `ξ_T` (length) with its standard error, interval and reduced χ² (3 parameters fitted).
    pub xi_transverse: Fit,
    /// The amplitude `A` of the windowed continuum term (unit of the data's `G`).
    pub amplitude: Estimate2,
    /// The white floor `N` (unit of the data's `G`).
    pub floor: Estimate2,
    /// The largest `|q|` fitted (1/length).
    pub q_max: f64,
}

/// The windowed model's parameters, `G_PIV(q) = A Σ_K |W(q+K)|² S(|q+K|; ξ_T) + N`: a fit's
/// ([`WindowedFit::model`]) or a field's true ones.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct WindowedModel {
    /// `ξ_T` (length).
    pub xi_transverse: f64,
    /// The amplitude `A` (unit of the data's `G`).
    pub amplitude: f64,
    /// The white floor `N` (unit of the data's `G`).
    pub floor: f64,
}

impl WindowedFit {
    /// The fitted values of the model's parameters.
    pub fn model(&self) -> WindowedModel {
        WindowedModel {
            xi_transverse: self.xi_transverse.value,
            amplitude: self.amplitude.value,
            floor: self.floor.value,
        }
    }
}

/// `Σ_K |W(q + K)|² S(|q + K|)` averaged over a shell's vectors: the windowed, aliased continuum
/// shape the grid sees (dimensionless). Total: a NaN `xi_transverse` gives NaN.
pub fn windowed_shape(setup: &WindowedSetup, shell: &[[f64; 2]], xi_transverse: f64) -> f64 {
    let t2 = xi_transverse * xi_transverse;
    let l2 = setup.modulus_ratio * t2;
    let k = setup.spacing.map(|d| std::f64::consts::TAU / d);
    let (window, aliases) = match setup.sampling {
        Sampling::Windows(w) => (Some(w), ALIASES),
        Sampling::Points => (None, ALIASES),
        Sampling::Lattice => (None, 0),
    };
    let mut sum = 0.0;
    for q in shell {
        for m in -aliases..=aliases {
            for n in -aliases..=aliases {
                let p = [q[0] + m as f64 * k[0], q[1] + n as f64 * k[1]];
                let w = window.map_or(1.0, |w| w.transfer(p));
                sum += w * w * crate::structure_shape(l2, t2, p[0].hypot(p[1]));
            }
        }
    }
    sum / shell.len() as f64
}

/// How much finer than the grid's own lattice [`windowed_correlation`] samples `q` for PIV
/// windows and points: the covariance of a field `4×` the field of view, so periodic images sit
/// 4 fields away.
pub const CORRELATION_PADDING: usize = 4;

/// [`windowed_correlation`]'s padding `P`, once its inputs are checked: a grid of at least one
/// point a side and at most 2^24 padded points, positive spacings and `ξ_T`, finite `A`, `N`.
fn correlation_padding(
    setup: &WindowedSetup,
    model: &WindowedModel,
    [nx, ny]: [usize; 2],
) -> Result<usize, Error> {
    let p = match setup.sampling {
        Sampling::Lattice => 1,
        _ => CORRELATION_PADDING,
    };
    let points = nx.saturating_mul(ny);
    if nx == 0 || ny == 0 || points.saturating_mul(p * p) > 1 << 24 {
        return Err(Error::InvalidParameter {
            name: "grid points",
            value: points as f64,
            expected: "at least one along each axis, at most 2^20 in all (2^24 for a lattice)",
        });
    }
    let positive = [
        ("grid spacing", setup.spacing[0]),
        ("grid spacing", setup.spacing[1]),
        ("xi_transverse", model.xi_transverse),
    ];
    let finite = [("amplitude", model.amplitude), ("floor", model.floor)];
    for (name, v) in positive {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::InvalidParameter {
                name,
                value: v,
                expected: "finite and positive",
            });
        }
    }
    for (name, v) in finite {
        if !v.is_finite() {
            return Err(Error::InvalidParameter {
                name,
                value: v,
                expected: "finite",
            });
        }
    }
    Ok(p)
}

/// The real-space covariance `C(Δ)/⟨|v|²⟩` that the windowed model implies at the grid's
/// lags `Δ = (lx Δx, ly Δy)`, `0 ≤ lx < nx`, `0 ≤ ly < ny` (row-major, `ly` slow):
///
/// `C(Δ) = (1/(P² nx ny)) Σ_q [A Σ_K |W(q+K)|² S(|q+K|) + N] cos(q_x Δ_x) cos(q_y Δ_y)`
///
/// over the grid's Brillouin zone sampled `P` times finer than its own lattice
/// (`P =` [`CORRELATION_PADDING`] for windows and points, the continuous field's covariance with
/// images `P` fields away; `P = 1` for [`Sampling::Lattice`], whose fields are periodic on the
/// grid). With `G` normalised so that its lattice mean is `⟨|v|²⟩`, this is the covariance the
/// grid's `C_vv(r)` estimates (the floor `N` only at `Δ = 0`); `C(0) = 1` where the model
/// describes every `q`, not only the fitted shells. The model is even in `q_x` and `q_y`
/// separately, so the sines cancel and the sum factorises: `O(P² nx ny (ny + nx/P))`.
pub fn windowed_correlation(
    setup: &WindowedSetup,
    model: &WindowedModel,
    [nx, ny]: [usize; 2],
) -> Result<Vec<f64>, Error> {
    let p = correlation_padding(setup, model, [nx, ny])?;
    let (mx, my) = (p * nx, p * ny);
    // Signed index m ↔ q = 2π m/(P n Δ), m in [−⌊Pn/2⌋, ⌈Pn/2⌉).
    let wave = |m: usize, count: usize, d: f64| {
        let s = if m < count.div_ceil(2) {
            m as f64
        } else {
            m as f64 - count as f64
        };
        std::f64::consts::TAU * s / (count as f64 * d)
    };
    let [dx, dy] = setup.spacing;
    let qx: Vec<f64> = (0..mx).map(|m| wave(m, mx, dx)).collect();
    let qy: Vec<f64> = (0..my).map(|n| wave(n, my, dy)).collect();
    let (a, floor, xi) = (model.amplitude, model.floor, model.xi_transverse);
    // cy[n][ly] = cos(q_y ly Δy); h[m][ly] = Σ_n G(m, n) cy[n][ly].
    let cy: Vec<Vec<f64>> = qy
        .iter()
        .map(|q| (0..ny).map(|l| (q * l as f64 * dy).cos()).collect())
        .collect();
    let mut h = vec![0.0; mx * ny];
    for (m, &q0) in qx.iter().enumerate() {
        for (n, &q1) in qy.iter().enumerate() {
            let g = a * windowed_shape(setup, &[[q0, q1]], xi) + floor;
            for (l, c) in cy[n].iter().enumerate() {
                h[m * ny + l] += g * c;
            }
        }
    }
    let norm = 1.0 / (mx * my) as f64;
    let mut out = vec![0.0; nx * ny];
    for (m, &q0) in qx.iter().enumerate() {
        for lx in 0..nx {
            let c = (q0 * lx as f64 * dx).cos() * norm;
            for ly in 0..ny {
                out[ly * nx + lx] += c * h[m * ny + ly];
            }
        }
    }
    Ok(out)
}

/// Weighted least squares of `y ≈ A b + N` for fixed `b`: `(A, N)` and their covariance
/// diagonal, or `None` when `b` is constant over the points (then `A` and `N` are degenerate).
fn linear_two(b: &[f64], y: &[f64], sigma: &[f64]) -> Option<([f64; 2], [f64; 2])> {
    let (mut s00, mut s01, mut s11, mut r0, mut r1) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for ((&b, &y), &s) in b.iter().zip(y).zip(sigma) {
        let w = 1.0 / (s * s);
        s00 += w * b * b;
        s01 += w * b;
        s11 += w;
        r0 += w * b * y;
        r1 += w * y;
    }
    let det = s00 * s11 - s01 * s01;
    if det.is_nan() || det <= 1e-12 * s00 * s11 {
        return None;
    }
    let a = (s11 * r0 - s01 * r1) / det;
    let n = (s00 * r1 - s01 * r0) / det;
    Some(([a, n], [s11 / det, s00 / det]))
}

/// Fits `ξ_T` to PIV's `G(q)` with the model of this module: for each trial `ξ_T` the amplitude
/// `A` and the floor `N` are solved by weighted least squares (variable projection), and `ξ_T`
/// minimises the profiled χ²; its standard error comes from the curvature of that profile (which
/// carries the correlation with `A` and `N`), its interval from Student's t with `n − 3` degrees
/// of freedom. Shells above [`WindowedSetup::q_max`] are left out; at least 4 must remain. A
/// non-positive amplitude at the optimum (a `G(q)` rising with q) fails the fit.
pub fn fit_windowed_structure(
    data: ShellData<'_>,
    setup: &WindowedSetup,
) -> Result<WindowedFit, Error> {
    let q_max = check_setup(setup, &data)?;
    let (shells, g, sigma) = select_shells(data, q_max);
    let x: Vec<f64> = shells.iter().map(|s| s[0][0].hypot(s[0][1])).collect();
    let opts = crate::fits::FitOptions {
        modulus_ratio: setup.modulus_ratio,
        confidence: setup.confidence,
        ..Default::default()
    };
    if shells.len() < 4 {
        return Err(Error::FitFailed(format!(
            "the windowed G(q) fit needs at least 4 shells with 0 < |q| ≤ q_max = {q_max:.4e} \
             (1/length) and has {}; raise q_max or give a larger field of view",
            shells.len()
        )));
    }
    crate::fits::validate_data(&x, &g, Some(&sigma), &opts)?;
    let profile = |p: f64| -> Option<(Vec<f64>, [f64; 2], [f64; 2])> {
        let b: Vec<f64> = shells
            .iter()
            .map(|s| windowed_shape(setup, s, p.exp()))
            .collect();
        let (an, var) = linear_two(&b, &g, &sigma)?;
        Some((b.iter().map(|b| an[0] * b + an[1]).collect(), an, var))
    };
    let model = |p: f64| {
        profile(p).map(|m| m.0).ok_or_else(|| {
            Error::FitFailed("the windowed shape is flat over the fitted shells".into())
        })
    };
    let (qlo, qhi) = x.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), &q| {
        (lo.min(q), hi.max(q))
    });
    let what = FitName {
        fit: "windowed G(q) (free amplitude and floor)",
        symbol: "ξ_T",
        linear: 2,
    };
    let chi = Chi2 {
        model,
        y: &g,
        sigma: Some(&sigma),
    };
    let range = [(1e-2 / qhi).ln(), (1e2 / qlo).ln()];
    let xi = fit_log(chi, range, setup.confidence, what)?;
    crate::fits::resolved(what, xi.value, setup.modulus_ratio, qhi)?;
    let (_, an, var) = profile(xi.value.ln())
        .ok_or_else(|| Error::FitFailed("the windowed shape is flat at the optimum".into()))?;
    let est = |k: usize| Estimate2 {
        value: an[k],
        standard_error: var[k].sqrt(),
    };
    if an[0].is_nan() || an[0] <= 0.0 {
        return Err(Error::FitFailed(format!(
            "the {} fit's amplitude is not positive (A = {:.4e} at ξ_T = {:.4e}): G(q) does not \
             fall with q over the fitted shells as the model requires",
            what.fit, an[0], xi.value
        )));
    }
    Ok(WindowedFit {
        xi_transverse: xi,
        amplitude: est(0),
        floor: est(1),
        q_max,
    })
}

/// Shells (their vectors), values and standard errors.
type Selected<'a> = (Vec<&'a [[f64; 2]]>, Vec<f64>, Vec<f64>);

/// The shells with `0 < |q| ≤ q_max` for all their vectors, with their data and errors.
fn select_shells<'a>(data: ShellData<'a>, q_max: f64) -> Selected<'a> {
    let norm = |v: &[f64; 2]| v[0].hypot(v[1]);
    let keep: Vec<usize> = (0..data.vectors.len())
        .filter(|&k| {
            let s = &data.vectors[k];
            !s.is_empty()
                && s.iter()
                    .all(|v| norm(v) > 0.0 && norm(v) <= q_max * (1.0 + 1e-12))
        })
        .collect();
    (
        keep.iter().map(|&k| &data.vectors[k][..]).collect(),
        keep.iter().map(|&k| data.g[k]).collect(),
        keep.iter().map(|&k| data.sigma[k]).collect(),
    )
}

/// Checks the grid and the data's lengths, and returns the fitted range's `q_max`.
fn check_setup(setup: &WindowedSetup, data: &ShellData<'_>) -> Result<f64, Error> {
    for d in setup.spacing {
        crate::error::check("grid spacing", d, false)?;
    }
    if data.g.len() != data.vectors.len() || data.sigma.len() != data.vectors.len() {
        return Err(Error::InvalidParameter {
            name: "shell data length",
            value: data.g.len() as f64,
            expected: "one value and one standard error per shell",
        });
    }
    let nyquist = std::f64::consts::PI / setup.spacing[0].max(setup.spacing[1]);
    let q_max = setup.q_max.unwrap_or(match setup.sampling {
        Sampling::Windows(w) => w.half_power_wavenumber().min(nyquist),
        // Strictly below: an even grid's Nyquist lines have no consistent direction.
        Sampling::Points | Sampling::Lattice => nyquist * (1.0 - 1e-9),
    });
    crate::error::check("q_max", q_max, false)
}
