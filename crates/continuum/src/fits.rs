//! Fits of the continuum theory to measured correlations: the experiment workflow of docs/physics.md
//! §6. First `ξ_T` from a measured, rms-normalised `G(q)` with the modulus ratio `(B+μ)/μ` held
//! fixed; then the persistence time `τ` (and with it `μ/ζ = ξ_T²/τ`) from the normalised velocity
//! autocorrelation at that `ξ_T`. Both are one-parameter least-squares fits in the logarithm of
//! the parameter: a coarse logarithmic scan finds the basin, Brent's method (argmin) refines it,
//! and the standard error comes from the Gauss–Newton curvature with Student-t intervals (statrs).

use argmin::core::{CostFunction, Executor};
use argmin::solver::brent::BrentOpt;
use statrs::distribution::{ContinuousCDF, StudentsT};

use crate::theory::ln1p_over_x;
use crate::{ActiveNoise, Cutoff, Elastic, Error, FrameVelocity, velocity_autocorrelation_of};

/// Settings shared by both fits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// `(B+μ)/μ`, held fixed (default 4.3, the soft-disk value the paper uses).
    pub modulus_ratio: f64,
    /// Microscopic length `a` in the data's length unit (for PIV: the cell radius, e.g. 11 µm).
    pub cell_size: f64,
    /// The cut-off `q_m` (default the paper's `2π/a`).
    pub cutoff: Cutoff,
    /// Confidence level of the reported interval (default 0.95).
    pub confidence: f64,
    /// What the measured velocities are (default instantaneous): PIV's are displacements over
    /// one frame interval, whose autocorrelation the model then averages over that interval.
    pub velocity: FrameVelocity,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            modulus_ratio: 4.3,
            cell_size: 1.0,
            cutoff: Cutoff::Paper,
            confidence: 0.95,
            velocity: FrameVelocity::Instantaneous,
        }
    }
}

/// A one-parameter fit result.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Fit {
    /// Best-fit value.
    pub value: f64,
    /// Standard error of the value (from the curvature of χ² in `ln value`, times the value).
    pub standard_error: f64,
    /// Confidence interval `[lo, hi]` at [`FitOptions::confidence`], symmetric in `ln value`.
    pub interval: [f64; 2],
    /// χ² per degree of freedom at the optimum (≈ 1 when the given σ are right).
    pub reduced_chi_squared: f64,
    /// Number of data points used.
    pub points: usize,
}

/// Result of [`fit_correlation_length`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StructureFit {
    /// Transverse correlation length `ξ_T` (data length unit) with its error and interval.
    pub xi_transverse: Fit,
    /// Implied `v0/v̄` with `v̄² = ⟨|v|²⟩`, from the `⟨|v|²⟩` formula at the fitted `ξ_T`.
    pub speed_ratio: f64,
}

/// Result of [`fit_persistence_time`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AutocorrelationFit {
    /// Persistence time `τ` (data time unit) with its error and interval.
    pub persistence_time: Fit,
    /// `μ/ζ = ξ_T²/τ` (length²/time) at the fitted `τ`.
    pub shear_over_friction: f64,
}

pub(crate) fn validate_data(
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
    opts: &FitOptions,
) -> Result<(), Error> {
    let bad = |name, value, expected| {
        Err(Error::InvalidParameter {
            name,
            value,
            expected,
        })
    };
    if x.len() != y.len() || sigma.is_some_and(|s| s.len() != x.len()) {
        return bad(
            "data length",
            y.len() as f64,
            "the same for abscissae, values and sigmas",
        );
    }
    if x.len() < 2 {
        return bad("data points", x.len() as f64, "at least 2");
    }
    for (&xi, &yi) in x.iter().zip(y) {
        if !(xi.is_finite() && xi >= 0.0) {
            return bad("abscissa", xi, "finite and non-negative");
        }
        if !yi.is_finite() {
            return bad("value", yi, "finite");
        }
    }
    if let Some(&v) = sigma.and_then(|s| s.iter().find(|v| !(v.is_finite() && **v > 0.0))) {
        return bad("sigma", v, "finite and positive");
    }
    if !(opts.modulus_ratio.is_finite() && opts.modulus_ratio >= 1.0) {
        return bad(
            "modulus_ratio",
            opts.modulus_ratio,
            "finite and at least 1 ((B+μ)/μ with B ≥ 0)",
        );
    }
    if !(opts.confidence > 0.0 && opts.confidence < 1.0) {
        return bad("confidence", opts.confidence, "between 0 and 1");
    }
    Ok(())
}

/// χ²(p) of a one-parameter model `m(p, x)`, `p` the logarithm of the parameter.
pub(crate) struct Chi2<'a, M: Fn(f64) -> Result<Vec<f64>, Error>> {
    pub(crate) model: M,
    pub(crate) y: &'a [f64],
    pub(crate) sigma: Option<&'a [f64]>,
}

impl<M: Fn(f64) -> Result<Vec<f64>, Error>> Chi2<'_, M> {
    fn chi2(&self, p: f64) -> f64 {
        match (self.model)(p) {
            Ok(m) => m
                .iter()
                .zip(self.y)
                .enumerate()
                .map(|(k, (mk, yk))| {
                    let s = self.sigma.map_or(1.0, |s| s[k]);
                    ((mk - yk) / s).powi(2)
                })
                .sum(),
            Err(_) => f64::INFINITY,
        }
    }
}

impl<M: Fn(f64) -> Result<Vec<f64>, Error>> CostFunction for Chi2<'_, M> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, p: &f64) -> Result<f64, argmin::core::Error> {
        Ok(self.chi2(*p))
    }
}

/// What a one-parameter fit is called in its errors, and how many linear parameters were
/// profiled out of its model (they count against the degrees of freedom).
#[derive(Debug, Clone, Copy)]
pub(crate) struct FitName {
    pub(crate) fit: &'static str,
    pub(crate) symbol: &'static str,
    pub(crate) linear: usize,
}

/// An error naming the fit when its optimum `p` (a logarithm) lies at an edge of `[lo, hi]`.
fn edge_check(p: f64, [lo, hi]: [f64; 2], what: FitName) -> Result<(), Error> {
    let slack = 1e-9 * (hi - lo);
    if p > lo + slack && p < hi - slack {
        return Ok(());
    }
    let edge = if p <= lo + slack { "lower" } else { "upper" };
    Err(Error::FitFailed(format!(
        "the {} fit ran to the {edge} edge of its search range: {} = {:.4e} in the data's units \
         (range [{:.3e}, {:.3e}]); the data do not constrain it",
        what.fit,
        what.symbol,
        p.exp(),
        lo.exp(),
        hi.exp()
    )))
}

/// Refuses a `ξ_T` the data cannot resolve: unless `ξ_L q_hi = √r ξ_T q_hi ≥ 1`, the longitudinal
/// part of `G` has not fallen to ½ anywhere in the fitted range, the shape there is flat to
/// `O(ξ² q²)`, and a small `ξ_T` only fits the noise (a white field gives one below the grid).
pub(crate) fn resolved(what: FitName, xi: f64, ratio: f64, q_hi: f64) -> Result<(), Error> {
    if ratio.sqrt() * xi * q_hi >= 1.0 {
        return Ok(());
    }
    Err(Error::FitFailed(format!(
        "the {} fit returns {} = {xi:.4e}, below what its shells resolve: ξ_L = √((B+μ)/μ) ξ_T \
         = {:.4e} is under 1/q_max = {:.4e} (in the data's units); the field is nearly \
         uncorrelated on the scales measured",
        what.fit,
        what.symbol,
        ratio.sqrt() * xi,
        1.0 / q_hi
    )))
}

/// The largest standard error of a fitted logarithm reported as a fit (a factor e ≈ 2.7 either
/// way): beyond it the interval says nothing, and the fit is refused.
const MAX_LOG_ERROR: f64 = 1.0;

/// An error naming the fit when the standard error `se_log` of its logarithm `p` is not finite
/// or above [`MAX_LOG_ERROR`].
fn constrained(se_log: f64, p: f64, what: FitName) -> Result<(), Error> {
    if !se_log.is_finite() {
        return Err(Error::FitFailed(format!(
            "the {} fit's model does not depend on {} here",
            what.fit, what.symbol
        )));
    }
    if se_log > MAX_LOG_ERROR {
        return Err(Error::FitFailed(format!(
            "the {} fit does not constrain {}: {:.4e} with a standard error of {se_log:.2} in \
             its logarithm (a factor {:.1}); the data do not reach the scale it sets",
            what.fit,
            what.symbol,
            p.exp(),
            se_log.exp()
        )));
    }
    Ok(())
}

/// Minimises χ² over `ln value ∈ [lo, hi]`, and derives the error and interval.
pub(crate) fn fit_log<M: Fn(f64) -> Result<Vec<f64>, Error>>(
    chi: Chi2<'_, M>,
    [lo, hi]: [f64; 2],
    confidence: f64,
    what: FitName,
) -> Result<Fit, Error> {
    let n = chi.y.len();
    if n <= 1 + what.linear {
        return Err(Error::FitFailed(format!(
            "the {} fit has {n} points for {} parameters",
            what.fit,
            1 + what.linear
        )));
    }
    const SCAN: usize = 48;
    let step = (hi - lo) / SCAN as f64;
    let (best, _) = (0..=SCAN)
        .map(|k| (k, chi.chi2(lo + k as f64 * step)))
        .fold(
            (0, f64::INFINITY),
            |acc, (k, c)| if c < acc.1 { (k, c) } else { acc },
        );
    let (a, b) = (
        lo + (best.max(1) - 1) as f64 * step,
        lo + (best + 1).min(SCAN) as f64 * step,
    );
    let solver = BrentOpt::new(a, b).set_tolerance(1e-10, 1e-12);
    let res = Executor::new(chi, solver)
        .configure(|s| s.max_iters(200))
        .run()
        .map_err(|e| Error::FitFailed(e.to_string()))?;
    let p = res
        .state()
        .best_param
        .ok_or(Error::FitFailed("no optimum".into()))?;
    let chi = res
        .problem
        .problem
        .as_ref()
        .ok_or(Error::FitFailed("lost the problem".into()))?;
    edge_check(p, [lo, hi], what)?;
    let chi2_min = chi.chi2(p);
    // Gauss–Newton curvature: Σ (∂m_k/∂p / σ_k)², by central differences.
    let h = 1e-5;
    let (up, down) = ((chi.model)(p + h)?, (chi.model)(p - h)?);
    let jj: f64 = (0..n)
        .map(|k| {
            let s = chi.sigma.map_or(1.0, |s| s[k]);
            ((up[k] - down[k]) / (2.0 * h * s)).powi(2)
        })
        .sum();
    let dof = (n - 1 - what.linear) as f64;
    let reduced = chi2_min / dof;
    // Without σ the scatter estimates the noise; with σ, trust them.
    let scale = if chi.sigma.is_some() { 1.0 } else { reduced };
    let se_log = (scale / jj).sqrt();
    constrained(se_log, p, what)?;
    let t = StudentsT::new(0.0, 1.0, dof)
        .map_err(|e| Error::FitFailed(e.to_string()))?
        .inverse_cdf(0.5 + 0.5 * confidence);
    let value = p.exp();
    Ok(Fit {
        value,
        standard_error: value * se_log,
        interval: [(p - t * se_log).exp(), (p + t * se_log).exp()],
        reduced_chi_squared: reduced,
        points: n,
    })
}

/// The fit with its error and interval from the jackknife: `samples` are the same fit repeated
/// with each of `B` blocks of the data left out. In the logarithm `p = ln value`,
/// `SE² = (B − 1)/B Σ_b (p_b − p̄)²` and the interval is `p ± t_{B−1} SE`; the value and the
/// reduced χ² stay the full fit's. The spread between blocks carries every correlation the
/// per-point errors miss (between lags, shells, neighbouring vectors and frames).
pub fn jackknife(fit: &Fit, samples: &[f64], confidence: f64) -> Result<Fit, Error> {
    let b = samples.len();
    if b < 2 {
        return Err(Error::InvalidParameter {
            name: "jackknife samples",
            value: b as f64,
            expected: "at least 2 (one fit per block left out)",
        });
    }
    if let Some(&v) = samples.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        return Err(Error::InvalidParameter {
            name: "jackknife sample",
            value: v,
            expected: "finite and positive (a fitted scale)",
        });
    }
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(Error::InvalidParameter {
            name: "confidence",
            value: confidence,
            expected: "between 0 and 1",
        });
    }
    // The replicates are refits with blocks left out; stats-claw's jackknife resamples single
    // observations itself, so only this three-line combination is needed here.
    let logs: Vec<f64> = samples.iter().map(|v| v.ln()).collect();
    let mean = logs.iter().sum::<f64>() / b as f64;
    let var = logs.iter().map(|p| (p - mean).powi(2)).sum::<f64>() * (b - 1) as f64 / b as f64;
    let se_log = var.sqrt();
    let t = StudentsT::new(0.0, 1.0, (b - 1) as f64)
        .map_err(|e| Error::FitFailed(e.to_string()))?
        .inverse_cdf(0.5 + 0.5 * confidence);
    let p = fit.value.ln();
    Ok(Fit {
        standard_error: fit.value * se_log,
        interval: [(p - t * se_log).exp(), (p + t * se_log).exp()],
        ..*fit
    })
}

/// `⟨|v|²⟩/v0²` for correlation lengths² `(ξ_L², ξ_T²)`, cell size `a` and cut-off `q_m`.
fn msv_over_v02(l2: f64, t2: f64, a: f64, qm: f64) -> f64 {
    let qm2 = qm * qm;
    a * a / (8.0 * std::f64::consts::PI) * qm2 * (ln1p_over_x(l2 * qm2) + ln1p_over_x(t2 * qm2))
}

fn q_max(opts: &FitOptions) -> Result<f64, Error> {
    // Validates a and the cut-off through the constructor.
    let noise = ActiveNoise::new(1.0, 1.0, 1.0)?;
    Ok(Elastic::new(noise, 1.0, 1.0, opts.cell_size, opts.cutoff)?.q_max())
}

/// Fits `ξ_T` to a measured `G(q)/⟨|v|²⟩` (each frame normalised by its spatial rms, so the data
/// are dimensionless), with `ξ_L² = r ξ_T²`, `r` = [`FitOptions::modulus_ratio`]. The model
/// `G(q)/⟨|v|²⟩ = ½[1/(1+ξ_L²q²) + 1/(1+ξ_T²q²)] / (⟨|v|²⟩/v0²)` does not depend on `v0`; the
/// implied `v0/v̄` is returned beside `ξ_T`. `sigma`: standard errors of the data, if known
/// (otherwise the scatter about the fit sets the error). `q` in 1/length of the data.
pub fn fit_correlation_length(
    q: &[f64],
    g: &[f64],
    sigma: Option<&[f64]>,
    opts: &FitOptions,
) -> Result<StructureFit, Error> {
    validate_data(q, g, sigma, opts)?;
    let qm = q_max(opts)?;
    let r = opts.modulus_ratio;
    let a = opts.cell_size;
    let model = |p: f64| -> Result<Vec<f64>, Error> {
        let t2 = (2.0 * p).exp();
        let l2 = r * t2;
        let norm = msv_over_v02(l2, t2, a, qm);
        Ok(q.iter()
            .map(|&q| crate::structure_shape(l2, t2, q) / norm)
            .collect())
    };
    let (qlo, qhi) = q
        .iter()
        .filter(|&&q| q > 0.0)
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), &q| {
            (lo.min(q), hi.max(q))
        });
    if !qlo.is_finite() {
        return Err(Error::InvalidParameter {
            name: "q",
            value: 0.0,
            expected: "at least one wave number > 0",
        });
    }
    let range = [(1e-3 / qhi).ln(), (1e3 / qlo).ln()];
    let what = FitName {
        fit: "paper's single-parameter G(q)",
        symbol: "ξ_T",
        linear: 0,
    };
    let fit = fit_log(Chi2 { model, y: g, sigma }, range, opts.confidence, what)?;
    resolved(what, fit.value, r, qhi)?;
    let t2 = fit.value * fit.value;
    Ok(StructureFit {
        xi_transverse: fit,
        speed_ratio: 1.0 / msv_over_v02(r * t2, t2, a, qm).sqrt(),
    })
}

/// Fits the persistence time `τ` to a measured normalised velocity autocorrelation
/// `C(t)/C(0)` at fixed `ξ_T` (from [`fit_correlation_length`]): with `μ/ζ = ξ_T²/τ` and
/// `(B+μ)/ζ = r μ/ζ`, the normalised theory depends on `τ` alone. Times in the data's unit; `t ≥ 0`
/// (for displacement velocities, [`FitOptions::velocity`], 0 or at least one frame interval).
pub fn fit_persistence_time(
    t: &[f64],
    c: &[f64],
    sigma: Option<&[f64]>,
    xi_transverse: f64,
    opts: &FitOptions,
) -> Result<AutocorrelationFit, Error> {
    let what = FitName {
        fit: "velocity autocorrelation",
        symbol: "τ",
        linear: 0,
    };
    let frame = opts.velocity;
    let plain = |s: &Elastic, t: f64| Ok(velocity_autocorrelation_of(s, t, frame, 1e-10)?.value);
    fit_tau_with((t, c, sigma), xi_transverse, opts, &plain, what)
}

/// A lag series `(t, C(t)/C(0), σ)`.
pub(crate) type LagData<'a> = (&'a [f64], &'a [f64], Option<&'a [f64]>);

/// An autocorrelation `C(t)` of a solid (plain, or seen through a window).
pub(crate) type Autocorrelation<'a> = dyn Fn(&Elastic, f64) -> Result<f64, Error> + 'a;

/// [`fit_persistence_time`] with the autocorrelation `auto` as the model's `C(t)`.
pub(crate) fn fit_tau_with(
    (t, c, sigma): LagData<'_>,
    xi_transverse: f64,
    opts: &FitOptions,
    auto: &Autocorrelation<'_>,
    what: FitName,
) -> Result<AutocorrelationFit, Error> {
    validate_data(t, c, sigma, opts)?;
    crate::error::check("xi_transverse", xi_transverse, false)?;
    let r = opts.modulus_ratio;
    let xi2 = xi_transverse * xi_transverse;
    let solid = |tau: f64| -> Result<Elastic, Error> {
        let noise = ActiveNoise::new(1.0, 1.0, tau)?;
        let mu = xi2 / tau;
        Elastic::new(noise, (r - 1.0) * mu, mu, opts.cell_size, opts.cutoff)
    };
    let model = |p: f64| -> Result<Vec<f64>, Error> {
        let s = solid(p.exp())?;
        let c0 = auto(&s, 0.0)?;
        t.iter().map(|&t| Ok(auto(&s, t)? / c0)).collect()
    };
    let t_max = t.iter().cloned().fold(0.0, f64::max);
    let t_min = t
        .iter()
        .cloned()
        .filter(|&t| t > 0.0)
        .fold(f64::INFINITY, f64::min);
    if !t_min.is_finite() {
        return Err(Error::InvalidParameter {
            name: "t",
            value: 0.0,
            expected: "at least one lag > 0",
        });
    }
    let range = [(1e-3 * t_min).ln(), (1e3 * t_max).ln()];
    let fit = fit_log(Chi2 { model, y: c, sigma }, range, opts.confidence, what)?;
    Ok(AutocorrelationFit {
        persistence_time: fit,
        shear_over_friction: xi2 / fit.value,
    })
}
