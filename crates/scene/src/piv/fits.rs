//! The fits of a PIV scene: the paper's two-step fit (ξ_T at fixed (B+μ)/μ, then τ at fixed
//! ξ_T; physics §6) and the windowed fits that model the PIV grid's windows, with their
//! jackknife intervals.

use swirl_analysis::Units;
use swirl_continuum::Cutoff;
use swirl_continuum::fits::{FitOptions, fit_correlation_length, fit_persistence_time, jackknife};
use swirl_continuum::window::{
    Sampling, ShellData, Window, WindowedFit, WindowedSetup, fit_windowed_persistence_time,
    fit_windowed_structure,
};

use super::measure::{Measured, Normalised};
use super::results::{PivFailure, PivStep};
use super::schema::{DEFAULT_OVERLAP, PivFit};
use crate::error::SceneError;

/// The paper's two fits: `ξ_T` from `G(q)`, then `τ` at it from the autocorrelation.
pub(super) fn paper_fits(
    (m, (norm, sigma)): (&Measured, Normalised<'_>),
    opts: &FitOptions,
    keep: &mut Failures<'_>,
) -> (
    Option<swirl_continuum::fits::StructureFit>,
    Option<swirl_continuum::fits::AutocorrelationFit>,
) {
    let gs = &m.structure;
    let xi = keep.keep(
        PivStep::PaperStructure,
        fit_correlation_length(&gs.q, &gs.mean, Some(&gs.standard_error), opts),
    );
    let tau = xi.and_then(|xi| {
        keep.keep(
            PivStep::PaperAutocorrelation,
            fit_persistence_time(
                &m.autocorrelation.lag,
                norm,
                Some(sigma),
                xi.xi_transverse.value,
                opts,
            ),
        )
    });
    (xi, tau)
}

/// The paper's method's settings: `a` the cell size when given (cut-off `2π/a`), else the grid
/// spacing (the mode-count cut-off `2√π/a`).
pub(super) fn paper_options(f: &PivFit, spacing: f64) -> FitOptions {
    FitOptions {
        modulus_ratio: f.modulus_ratio,
        cell_size: f.cell_size.unwrap_or(spacing),
        cutoff: if f.cell_size.is_some() {
            Cutoff::Paper
        } else {
            Cutoff::ModeCount
        },
        ..FitOptions::default()
    }
}

/// The fits that failed, each message with the data's units named.
pub(super) struct Failures<'a> {
    pub(super) list: &'a mut Vec<PivFailure>,
    pub(super) units: &'a Units,
}

impl Failures<'_> {
    /// The value of `r`, or `None` with its error kept as a failure of `step`.
    pub(super) fn keep<T>(
        &mut self,
        step: PivStep,
        r: Result<T, swirl_continuum::Error>,
    ) -> Option<T> {
        let u = self.units;
        r.map_err(|e| {
            self.list.push(PivFailure {
                step,
                message: format!("{e} (lengths in {}, times in {})", u.length, u.time),
            })
        })
        .ok()
    }
}

/// The windowed `G(q)` fit, its setup, and each block-left-out refit's amplitude (empty when
/// the jackknife failed).
pub(super) type WindowedGFit = (WindowedFit, WindowedSetup, Vec<f64>);

/// What the windowed fits read: the measured curves, the normalised autocorrelation with its
/// standard errors, the scene's fit settings, and whether the series is synthetic (generated on
/// the grid's lattice, so without windows unless the scene names them).
pub(super) struct FitData<'a> {
    pub(super) m: &'a Measured,
    pub(super) normalised: Normalised<'a>,
    pub(super) fit: &'a PivFit,
    pub(super) synthetic: bool,
}

/// The windowed fits: `ξ_T` and `τ` at it, each with its interval from the jackknife over the
/// blocks (every fit repeated with one block of frames left out; see
/// [`swirl_continuum::fits::jackknife`]). A failure, of a fit or of a block's refit, is kept.
pub(super) fn windowed_fits(
    data: FitData<'_>,
    opts: &FitOptions,
    keep: &mut Failures<'_>,
) -> (
    Option<WindowedGFit>,
    Option<swirl_continuum::fits::AutocorrelationFit>,
) {
    let FitData {
        m,
        normalised: (norm, sigma),
        fit: f,
        synthetic,
    } = data;
    let Some((mut w, setup, weights)) =
        keep.keep(PivStep::WindowedStructure, windowed_fit(m, f, synthetic))
    else {
        return (None, None);
    };
    let mut tau = keep.keep(
        PivStep::WindowedAutocorrelation,
        tau_at(
            TauData {
                m,
                setup: &setup,
                sigma,
                opts,
            },
            norm,
            w.xi_transverse.value,
        ),
    );
    // The same fits with each block left out: G(q)'s first (ξ_T, and A for v0), then τ at each
    // refit's ξ_T, so that a τ refit that fails leaves ξ_T's and v0's intervals standing.
    let refits: Result<Vec<WindowedFit>, _> = m
        .jackknife
        .iter()
        .map(|(g, _)| {
            let data = ShellData {
                vectors: &m.shell_vectors,
                g,
                sigma: &weights,
            };
            fit_windowed_structure(data, &setup)
        })
        .collect();
    let jack = refits.and_then(|r| {
        let xis: Vec<f64> = r.iter().map(|f| f.xi_transverse.value).collect();
        let amplitudes: Vec<f64> = r.iter().map(|f| f.amplitude.value).collect();
        Ok((
            jackknife(&w.xi_transverse, &xis, setup.confidence)?,
            xis,
            amplitudes,
        ))
    });
    let (xis, amplitudes) =
        match jack {
            Ok((x, xis, amplitudes)) => {
                w.xi_transverse = x;
                (xis, amplitudes)
            }
            Err(e) => {
                keep.keep::<()>(PivStep::Jackknife, Err(swirl_continuum::Error::FitFailed(format!(
                "the jackknife of the windowed G(q) fit (ξ_T's, v0's and τ's intervals are the \
                 curvature's): {e}"
            ))));
                return (Some((w, setup, Vec::new())), tau);
            }
        };
    if let Some(t) = tau.as_mut() {
        let d = TauData {
            m,
            setup: &setup,
            sigma,
            opts,
        };
        jackknife_tau(t, d, &xis, keep);
    }
    (Some((w, setup, amplitudes)), tau)
}

/// τ's interval from the jackknife: each block-left-out autocorrelation refitted at that
/// block's `ξ_T` (`xis`); a refit that fails keeps the curvature's interval and is reported.
pub(super) fn jackknife_tau(
    t: &mut swirl_continuum::fits::AutocorrelationFit,
    d: TauData<'_>,
    xis: &[f64],
    keep: &mut Failures<'_>,
) {
    let samples: Result<Vec<f64>, _> =
        d.m.jackknife
            .iter()
            .zip(xis)
            .map(|((_, auto), &xi)| {
                let norm: Vec<f64> = auto.iter().map(|c| c / auto[0]).collect();
                Ok(tau_at(d, &norm, xi)?.persistence_time.value)
            })
            .collect();
    match samples.and_then(|v| jackknife(&t.persistence_time, &v, d.setup.confidence)) {
        Ok(j) => t.persistence_time = j,
        Err(e) => {
            keep.keep::<()>(
                PivStep::Jackknife,
                Err(swirl_continuum::Error::FitFailed(format!(
                    "the jackknife of the windowed τ fit (its interval is the curvature's): {e}"
                ))),
            );
        }
    }
}

/// What every `τ` fit of one windowed fit shares: the measured curves, the windows' setup, the
/// standard errors of the normalised autocorrelation, and the fit's options.
#[derive(Clone, Copy)]
pub(super) struct TauData<'a> {
    pub(super) m: &'a Measured,
    pub(super) setup: &'a WindowedSetup,
    pub(super) sigma: &'a [f64],
    pub(super) opts: &'a FitOptions,
}

/// `τ` at `xi` from the normalised autocorrelation `norm` (standard errors `d.sigma`), the
/// modes seen through the setup's windows when it has them.
pub(super) fn tau_at(
    d: TauData<'_>,
    norm: &[f64],
    xi: f64,
) -> Result<swirl_continuum::fits::AutocorrelationFit, swirl_continuum::Error> {
    let TauData {
        m,
        setup,
        sigma,
        opts,
    } = d;
    let data = (&m.autocorrelation.lag[..], norm, Some(sigma));
    match setup.sampling {
        Sampling::Windows(window) => fit_windowed_persistence_time(data, xi, opts, &window),
        _ => fit_persistence_time(data.0, data.1, data.2, xi, opts),
    }
}

/// The windowed fits' curves on the measured points; a curve that cannot be made is a kept
/// failure naming its panel.
pub(super) fn windowed_curves(
    (m, w, setup): (&Measured, &WindowedFit, &WindowedSetup),
    tau: Option<&swirl_continuum::fits::AutocorrelationFit>,
    opts: &FitOptions,
    keep: &mut Failures<'_>,
) -> WindowedCurves {
    let failed = |panel: &str, e| {
        swirl_continuum::Error::FitFailed(format!("{panel} of the windowed fit: {e}"))
    };
    let c = windowed_cvv(m, w, setup).map_err(|e| failed("C_vv (panel C)", e));
    let auto = tau.map(|t| {
        let fitted = (w.xi_transverse.value, t.persistence_time.value);
        windowed_tau_curve((&m.autocorrelation.lag, setup.sampling), opts, fitted)
            .map_err(|e| failed("the autocorrelation (panel D)", e))
    });
    WindowedCurves {
        structure: windowed_prediction(m, w, setup),
        correlation: keep.keep(PivStep::Curve, c),
        autocorrelation: auto.and_then(|a| keep.keep(PivStep::Curve, a)),
    }
}

/// The windowed `τ` fit's model on the measured `lags`: the normalised autocorrelation of the
/// continuum at the windowed `ξ_T` and `τ`, seen through the `sampling`'s windows (when it has
/// them) and sampled as the frames' velocities are ([`FitOptions::velocity`]).
pub(super) fn windowed_tau_curve(
    (lags, sampling): (&[f64], Sampling),
    opts: &FitOptions,
    (xi, tau): (f64, f64),
) -> Result<Vec<f64>, swirl_continuum::Error> {
    use swirl_continuum::window::{WindowPower, windowed_autocorrelation_of};
    use swirl_continuum::{ActiveNoise, Elastic, velocity_autocorrelation_of};
    let mu = xi * xi / tau;
    let noise = ActiveNoise::new(1.0, 1.0, tau)?;
    let ratio = opts.modulus_ratio;
    let solid = Elastic::new(noise, (ratio - 1.0) * mu, mu, opts.cell_size, opts.cutoff)?;
    let frame = opts.velocity;
    let power = match sampling {
        Sampling::Windows(w) => Some(WindowPower::new(w, solid.q_max())?),
        _ => None,
    };
    let auto = |t: f64| match &power {
        Some(p) => windowed_autocorrelation_of(&solid, p, (t, frame), 1e-8).map(|e| e.value),
        None => velocity_autocorrelation_of(&solid, t, frame, 1e-10).map(|e| e.value),
    };
    let c0 = auto(0.0)?;
    lags.iter().map(|&t| Ok(auto(t)? / c0)).collect()
}

/// The windowed `G(q)` fit on the measured shells, the setup it assumed, and the weights it
/// was fitted with ([`pooled_sigma`] at a first fit weighted by the block SEs).
pub(super) fn windowed_fit(
    m: &Measured,
    f: &PivFit,
    synthetic: bool,
) -> Result<(WindowedFit, WindowedSetup, Vec<f64>), swirl_continuum::Error> {
    let setup = WindowedSetup {
        sampling: sampling(m.grid, f, synthetic)?,
        spacing: m.grid,
        modulus_ratio: f.modulus_ratio,
        q_max: f.q_max,
        confidence: 0.95,
    };
    let gs = &m.series_structure;
    let data = ShellData {
        vectors: &m.shell_vectors,
        g: &gs.mean,
        sigma: &gs.standard_error,
    };
    let first = fit_windowed_structure(data, &setup)?;
    let sigma = pooled_sigma(m, &windowed_prediction(m, &first, &setup));
    let data = ShellData {
        sigma: &sigma,
        ..data
    };
    Ok((fit_windowed_structure(data, &setup)?, setup, sigma))
}

/// How the windowed fits see the grid's vectors: averages over the scene's windows (`fit.window`,
/// or the grid spacing at `fit.overlap`, by default 50 %), or a synthetic field's lattice values.
pub(super) fn sampling(
    grid: [f64; 2],
    f: &PivFit,
    synthetic: bool,
) -> Result<Sampling, swirl_continuum::Error> {
    Ok(match (f.window, f.overlap, synthetic) {
        (Some(w), _, _) => Sampling::Windows(Window::new([w, w])?),
        (None, Some(o), _) => Sampling::Windows(Window::from_overlap(grid, o)?),
        // Synthetic fields are generated on the grid's lattice; PIV's vectors are averages
        // over windows.
        (None, None, true) => Sampling::Lattice,
        (None, None, false) => Sampling::Windows(Window::from_overlap(grid, DEFAULT_OVERLAP)?),
    })
}

/// The weights of the windowed `G(q)` fit and of its block refits: `σ_k = c Ĝ_k/√n_k`, with
/// `Ĝ_k` a first fit's model at shell `k` and `n_k` its lattice vectors, and
/// `c² = ⟨SE_k² n_k/G_k²⟩` pooled over the shells (a Gaussian field's shell mean has relative
/// error `∝ 1/√n_k`). Each shell's own block SE scatters by `1/√(2(B − 1))` (24 % at 10 blocks)
/// and with its own `G_k`: weighted by it, the fit leans on shells that fell low (ξ_T 2 % low)
/// and, since the refits keep the weights, the jackknife misses their noise (its SE 1.2× below
/// the scatter over series of independent frames). Shells the model leaves out (NaN) keep
/// their SE.
pub(super) fn pooled_sigma(m: &Measured, model: &[f64]) -> Vec<f64> {
    let gs = &m.series_structure;
    let n = |k: usize| m.shell_vectors[k].len() as f64;
    let used: Vec<usize> = (0..model.len())
        .filter(|&k| model[k].is_finite() && gs.mean[k] > 0.0 && gs.standard_error[k] > 0.0)
        .collect();
    if used.is_empty() {
        return gs.standard_error.clone();
    }
    let c2 = used
        .iter()
        .map(|&k| (gs.standard_error[k] / gs.mean[k]).powi(2) * n(k))
        .sum::<f64>()
        / used.len() as f64;
    (0..model.len())
        .map(|k| {
            let s = c2.sqrt() * model[k] / n(k).sqrt();
            if model[k].is_finite() && s > 0.0 {
                s
            } else {
                gs.standard_error[k]
            }
        })
        .collect()
}

/// The windowed fit's `A Σ_K |W(q+K)|² S + N` on the shells it fitted (NaN beyond `q_max`:
/// the fit says nothing there).
pub(super) fn windowed_prediction(
    m: &Measured,
    w: &WindowedFit,
    setup: &WindowedSetup,
) -> Vec<f64> {
    m.shell_vectors
        .iter()
        .map(|sh| {
            if sh
                .iter()
                .any(|q| q[0].hypot(q[1]) > w.q_max * (1.0 + 1e-12))
            {
                return f64::NAN;
            }
            let shape = swirl_continuum::window::windowed_shape(setup, sh, w.xi_transverse.value);
            w.amplitude.value * shape + w.floor.value
        })
        .collect()
}

/// The windowed fits' curves: `G(q)` on the measured shells and, unless they failed, the
/// `C_vv(r)` it implies and the `τ` fit's normalised autocorrelation.
pub(super) struct WindowedCurves {
    pub(super) structure: Vec<f64>,
    pub(super) correlation: Option<Vec<f64>>,
    pub(super) autocorrelation: Option<Vec<f64>>,
}

/// The windowed fit's real-space `C_vv(r)/C_vv(0)` in the measured bins
/// ([`swirl_continuum::window::windowed_correlation`] at each lattice lag, binned by
/// [`GridCorrelation::bin_lags`] with each lag's pair count), over its value at 0 as each
/// measured frame is over its own `⟨|v|²⟩`.
pub(super) fn windowed_cvv(
    m: &Measured,
    w: &WindowedFit,
    setup: &WindowedSetup,
) -> Result<Vec<f64>, swirl_continuum::Error> {
    let [nx, _] = m.shape;
    let c = swirl_continuum::window::windowed_correlation(setup, &w.model(), m.shape)?;
    if c[0].is_nan() || c[0] <= 0.0 {
        return Err(swirl_continuum::Error::FitFailed(format!(
            "the windowed fit's variance C(0) = {:.4e} is not positive (a negative floor)",
            c[0]
        )));
    }
    Ok(m.correlation_lags.bin_lags(|lx, ly| c[ly * nx + lx] / c[0]))
}

/// The paper's fit drawn over the data: `G(q)/⟨|v|²⟩`, `C_vv(r)/⟨|v|²⟩` and the normalised
/// autocorrelation of the continuum at the fitted `ξ_T` and `τ`.
pub(super) fn predictions(
    m: &Measured,
    opts: &FitOptions,
    xi: &swirl_continuum::fits::StructureFit,
    tau: &swirl_continuum::fits::AutocorrelationFit,
) -> Result<[Vec<f64>; 3], SceneError> {
    let t_xi = xi.xi_transverse.value;
    let t2 = t_xi * t_xi;
    let l2 = opts.modulus_ratio * t2;
    let r = xi.speed_ratio;
    let g = m
        .structure
        .q
        .iter()
        .map(|&q| r * r * swirl_continuum::structure_shape(l2, t2, q))
        .collect();
    let tau_fit = tau.persistence_time.value;
    let [cvv, auto] = fitted_theory(
        opts,
        (t_xi, tau_fit),
        (&m.correlation.r, &m.autocorrelation.lag),
    )?;
    Ok([g, cvv, auto])
}

/// The continuum at the fitted `ξ_T` and `τ` (`μ/ζ = ξ_T²/τ`, `(B+μ)/μ` held): `C_vv(r)/⟨|v|²⟩`
/// at the separations `r` (1 at r = 0; the K0 form of physics §4 otherwise) and the
/// normalised autocorrelation at the lags `t`, both independent of `v0`.
pub(super) fn fitted_theory(
    opts: &FitOptions,
    (xi, tau): (f64, f64),
    (r, t): (&[f64], &[f64]),
) -> Result<[Vec<f64>; 2], SceneError> {
    use swirl_continuum::{ActiveNoise, Elastic, mean_square_velocity, velocity_correlation};
    let mu = xi * xi / tau;
    let noise = ActiveNoise::new(1.0, 1.0, tau)?;
    let ratio = opts.modulus_ratio;
    let solid = Elastic::new(noise, (ratio - 1.0) * mu, mu, opts.cell_size, opts.cutoff)?;
    let msv = mean_square_velocity(&solid);
    let cvv = r
        .iter()
        .map(|&r| match r > 0.0 {
            true => Ok(velocity_correlation(&solid, r)? / msv),
            false => Ok(1.0),
        })
        .collect::<Result<Vec<f64>, swirl_continuum::Error>>()?;
    let auto = |t: f64| swirl_continuum::velocity_autocorrelation_with(&solid, t, 1e-10);
    let c0 = auto(0.0)?.value;
    let autocorrelation = t
        .iter()
        .map(|&t| Ok(auto(t)?.value / c0))
        .collect::<Result<Vec<f64>, swirl_continuum::Error>>()?;
    Ok([cvv, autocorrelation])
}
