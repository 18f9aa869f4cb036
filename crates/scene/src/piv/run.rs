//! Running a PIV scene: the series loaded and checked, measured, fitted and written.

use std::path::Path;

use swirl_analysis::{FieldSeries, Units, synthetic_field};

use super::blocks::choose_blocks;
use super::fits::{
    Failures, WindowedCurves, paper_fits, paper_options, predictions, windowed_curves,
    windowed_fits,
};
use super::measure::{Measured, max_lag, measure, normalised_autocorrelation, structure_curve};
use super::results::{Estimate, PivFailure, PivResults, PivStep, TracerRelaxation, WindowedReport};
use super::schema::PivScene;
use crate::error::SceneError;
use crate::output::{write_atomic, write_curves};
use crate::results::{Curve, Observable, PredictedCurve};
use crate::schema::UnitNames;
use swirl_continuum::fits::FitOptions;

/// Runs a PIV scene into `out`: `results.json` and one CSV per curve. `base` is the directory
/// relative to which a CSV source is found. A fit that fails is named in
/// [`PivResults::failures`] and the measured curves are still written.
/// A refused series writes nothing: `out` is made only once the series is read and measured.
pub fn run_piv_scene(scene: &PivScene, base: &Path, out: &Path) -> Result<PivResults, SceneError> {
    let (series, units, named) = load(scene, base)?;
    let mut res = analyse_piv_series(scene, &series, &units)?;
    res.units_assumed = super::input::assumed_units(&scene.piv, named);
    std::fs::create_dir_all(out).map_err(|e| SceneError::Io {
        path: out.display().to_string(),
        message: e.to_string(),
    })?;
    let json = serde_json::to_string_pretty(&res)?;
    write_atomic(&out.join("results.json"), json.as_bytes())?;
    write_curves(&res.curves, out)?;
    Ok(res)
}

/// Adds to the autocorrelation curve of `res` (panel D) the windowed `τ` fit's model at other
/// values `(ξ_T, τ)` (length, time) than its own, for example the calibrated ones of `swirl
/// experiment --simulate`: the same model on the same lags, windows and frame sampling as the
/// series' windowed fit (rebuilt from `res`'s scene and grid), labelled `label`, with `note`
/// among the curve's notes.
pub fn add_autocorrelation_model(
    res: &mut PivResults,
    (label, note): (&str, &str),
    (xi, tau): (f64, f64),
) -> Result<(), SceneError> {
    let (scene, grid) = (&res.scene, res.grid_spacing);
    let name = scene.name.clone();
    let opts = FitOptions {
        velocity: scene.piv.frame_velocity(),
        ..paper_options(&scene.fit, grid[0].max(grid[1]))
    };
    let sampling = super::fits::sampling(grid, &scene.fit, scene.piv.synthetic.is_some())?;
    let Some(curve) = res
        .curves
        .iter_mut()
        .find(|c| c.name.observable() == Some(Observable::VelocityAutocorrelation))
    else {
        return Err(SceneError::Value {
            file: name,
            key: "curves".into(),
            value: "no autocorrelation curve".into(),
            allowed: "the results of a PIV scene, which hold one".into(),
        });
    };
    let values = super::fits::windowed_tau_curve((&curve.x, sampling), &opts, (xi, tau))?;
    curve.predictions.push(PredictedCurve::other(label, values));
    curve.notes.push(note.to_string());
    Ok(())
}

/// Measures and fits a series already in memory as the PIV scene `scene` says (its `fit`, its
/// source's kind of vectors and its frame interval, which must be the series'), in `units`;
/// writes nothing. [`run_piv_scene`] is this on the scene's own series, written out.
pub fn analyse_piv_series(
    scene: &PivScene,
    series: &FieldSeries,
    units: &Units,
) -> Result<PivResults, SceneError> {
    same_interval(scene, series)?;
    super::measure::enough_frames(series)?;
    let frames = series.frames().len();
    let blocks = choose_blocks(series, &scene.fit, max_lag(&scene.fit, frames))?;
    let m = measure(series, &scene.fit, blocks.blocks)?;
    let speeds = super::speed::speed_curves(series, units, blocks.blocks)?;
    let a = scene.fit.cell_size.unwrap_or(m.spacing);
    let tracers = super::speed::tracer_curve(series, units, (a, blocks.blocks));
    let f = &scene.fit;
    let opts = paper_options(f, m.spacing);
    let mut failures = Vec::new();
    let mut keep = Failures {
        list: &mut failures,
        units,
    };
    let (norm, sigma) = normalised_autocorrelation(&m.autocorrelation);
    let (xi, tau) = paper_fits((&m, (&norm, &sigma)), &opts, &mut keep);
    let Windowed {
        fit: windowed,
        tau: windowed_tau,
        curves: windowed_curves,
    } = windowed_stage((scene, &m), (&norm, &sigma), &opts, &mut keep);
    if let Err(e) = &tracers {
        keep.list.push(PivFailure {
            step: PivStep::Tracers,
            message: format!("the tracers' F_s (panel F): {e}"),
        });
    }
    let predictions = match (&xi, &tau) {
        (Some(x), Some(t)) => Some(predictions(&m, &opts, x, t)?),
        _ => None,
    };
    let first = &series.frames()[0];
    let res = PivResults {
        scene: scene.clone(),
        frames,
        blocks,
        masked: series.masked_count(),
        units: UnitNames::from(units),
        grid_spacing: first.spacing(),
        grid_points: [first.shape().0, first.shape().1],
        cell_size: match f.cell_size {
            Some(a) => (a, "fit.cell_size, cut-off 2π/a"),
            None => (m.spacing, "the grid spacing, cut-off 2√π/a"),
        },
        xi_transverse: xi.map(|x| Estimate::from(&x.xi_transverse)),
        xi_transverse_reduced_chi_squared: xi.map(|x| x.xi_transverse.reduced_chi_squared),
        speed_ratio: xi.map(|x| x.speed_ratio),
        windowed: windowed.as_ref().map(|(w, setup, amplitudes)| {
            WindowedReport::new(
                (w, setup, amplitudes),
                windowed_tau.as_ref(),
                (&m, scene.piv.velocity()),
                f.cell_area,
            )
        }),
        persistence_time: tau.map(|t| Estimate::from(&t.persistence_time)),
        shear_over_friction: tau.map(|t| t.shear_over_friction),
        failures,
        units_assumed: None,
        curves: {
            let mut c = piv_curves(units, m, (predictions, windowed_curves), (norm, sigma));
            c.extend(speeds);
            c.extend(tracers.as_ref().ok().map(|t| t.0.clone()));
            c
        },
        tau_alpha: tracers
            .as_ref()
            .ok()
            .map(|&(_, q, r)| TracerRelaxation::new(q, r)),
    };
    Ok(res)
}

/// Refuses a series whose frame interval is not its scene's (the displacement model and the
/// lags would be another series').
fn same_interval(scene: &PivScene, series: &FieldSeries) -> Result<(), SceneError> {
    let dt = series.frame_interval();
    if dt != scene.piv.frame_interval {
        return Err(SceneError::Value {
            file: scene.name.clone(),
            key: "piv.frame_interval".into(),
            value: scene.piv.frame_interval.to_string(),
            allowed: format!("the series' own frame interval, {dt}"),
        });
    }
    Ok(())
}

/// The windowed fits of a scene's measured curves, and their curves: the τ model samples the
/// modes as the frames' vectors do ([`super::schema::PivSource::frame_velocity`]; the paper's
/// fit stays instantaneous, as the paper's method is).
fn windowed_stage(
    (scene, m): (&PivScene, &Measured),
    normalised: super::measure::Normalised<'_>,
    opts: &FitOptions,
    keep: &mut Failures<'_>,
) -> Windowed {
    let opts = FitOptions {
        velocity: scene.piv.frame_velocity(),
        ..*opts
    };
    let synthetic = scene.piv.synthetic.is_some();
    let data = super::fits::FitData {
        m,
        normalised,
        fit: &scene.fit,
        synthetic,
    };
    let (fit, tau) = windowed_fits(data, &opts, keep);
    let curves = fit
        .as_ref()
        .map(|(w, setup, _)| windowed_curves((m, w, setup), tau.as_ref(), &opts, keep));
    Windowed { fit, tau, curves }
}

/// What [`windowed_stage`] made; each part `None` where its fit failed (and was kept).
struct Windowed {
    fit: Option<super::fits::WindowedGFit>,
    tau: Option<swirl_continuum::fits::AutocorrelationFit>,
    curves: Option<WindowedCurves>,
}

/// The scene's frames: generated (synthetic Gaussian fields, correlated in time when asked), or
/// read from its CSV file relative to `base`.
/// The series of a PIV scene (read, or generated) and its units, with the scene's `fit.blocks`
/// checked against its frames: each block must hold a frame, or the block errors and the
/// jackknife are not over the blocks they claim.
pub fn load_piv_series(scene: &PivScene, base: &Path) -> Result<(FieldSeries, Units), SceneError> {
    load(scene, base).map(|(series, units, _)| (series, units))
}

/// [`load_piv_series`], and whether the file named its units.
fn load(scene: &PivScene, base: &Path) -> Result<(FieldSeries, Units, bool), SceneError> {
    let (series, units, named) = piv_series(scene, base)?;
    let frames = series.frames().len();
    if let Some(b) = scene.fit.blocks
        && b > frames
        && frames >= 4
    {
        return Err(SceneError::Value {
            file: scene.name.clone(),
            key: "fit.blocks (--blocks)".into(),
            value: b.to_string(),
            allowed: format!(
                "must be at most {frames}, this series' frames (a frame a block at least)"
            ),
        });
    }
    still_or_uniform(&series, &scene.name)?;
    Ok((series, units, named))
}

/// Refuses a series in which nothing moves (every vector zero) or everything moves alike (each
/// frame's vectors equal to their mean): the correlations of velocity fluctuations are then
/// empty, and every fit would fail with a zero scale.
pub(super) fn still_or_uniform(series: &FieldSeries, name: &str) -> Result<(), SceneError> {
    let (mut moving, mut varying) = (false, false);
    for f in series.frames() {
        let v: Vec<swirl_geometry::Vec2> = (0..f.velocity().len())
            .filter(|&k| f.is_valid(k))
            .map(|k| f.velocity()[k])
            .collect();
        moving |= v.iter().any(|u| u.x != 0.0 || u.y != 0.0);
        varying |= v.iter().any(|&u| u != v[0]);
    }
    let what = match (moving, varying) {
        (false, _) => "every vector of every frame is zero: nothing moves",
        (true, false) => {
            "every frame's vectors are equal (a uniform drift): no fluctuation is left to \
             correlate once each frame's mean velocity is removed"
        }
        _ => return Ok(()),
    };
    Err(SceneError::Value {
        file: name.into(),
        key: "piv (the series)".into(),
        value: format!("{} frames", series.frames().len()),
        allowed: format!("{what}; check the file's velocity columns and units"),
    })
}

/// The series, its units, and whether the file named them (a generated field's are the
/// scene's).
pub(super) fn piv_series(
    scene: &PivScene,
    base: &Path,
) -> Result<(FieldSeries, Units, bool), SceneError> {
    let p = &scene.piv;
    let given = super::input::given_units(p);
    let Some(g) = &p.synthetic else {
        let data = super::input::read_piv_source(p, base)?;
        return Ok((data.series, data.units, data.units_named));
    };
    let r = g.modulus_ratio.unwrap_or(scene.fit.modulus_ratio);
    let t2 = g.xi_transverse.powi(2);
    let rho = g
        .correlation_time
        .map_or(0.0, |tc| (-p.frame_interval / tc).exp());
    let fresh = (1.0 - rho * rho).sqrt();
    let mut frames: Vec<swirl_analysis::VelocityField> = Vec::with_capacity(g.frames);
    for k in 0..g.frames {
        let f = synthetic_field(
            g.nx,
            g.ny,
            [g.spacing, g.spacing],
            |q| 0.5 / (1.0 + r * t2 * q * q),
            |q| 0.5 / (1.0 + t2 * q * q),
            scene.seed.wrapping_add(k as u64),
        )?;
        let f = match frames.last() {
            Some(prev) if rho > 0.0 => {
                let v = prev
                    .velocity()
                    .iter()
                    .zip(f.velocity())
                    .map(|(a, b)| a * rho + b * fresh)
                    .collect();
                let (nx, ny) = f.shape();
                swirl_analysis::VelocityField::new(nx, ny, f.spacing(), f.origin(), v)?
            }
            _ => f,
        };
        frames.push(f);
    }
    // A generated field is in the scene's units by construction.
    Ok((FieldSeries::new(frames, p.frame_interval)?, given, true))
}

/// G(q), C_vv(r) and the autocorrelation, normalised by `⟨|v|²⟩`, in the data's units; `normalised` is the
/// autocorrelation over its value at 0 with its errors.
pub(super) fn piv_curves(
    p: &Units,
    m: Measured,
    (paper, windowed): (Option<[Vec<f64>; 3]>, Option<WindowedCurves>),
    normalised: (Vec<f64>, Vec<f64>),
) -> Vec<Curve> {
    let (gs, cs) = (m.structure, m.correlation);
    let (mut g_fits, mut cvv_fits, mut auto_fits) = (Vec::new(), Vec::new(), Vec::new());
    if let Some([g, cvv, auto]) = paper {
        g_fits.push(PredictedCurve::other("paper's single-parameter fit", g));
        cvv_fits.push(PredictedCurve::other("continuum at the fit", cvv));
        auto_fits.push(PredictedCurve::other("continuum fit", auto));
    }
    if let Some(w) = windowed {
        g_fits.push(PredictedCurve::other("windowed fit", w.structure));
        cvv_fits.extend(
            w.correlation
                .map(|c| PredictedCurve::other("windowed fit", c)),
        );
        auto_fits.extend(
            w.autocorrelation
                .map(|c| PredictedCurve::other("windowed fit", c)),
        );
    }
    vec![
        structure_curve(p, gs, g_fits),
        Curve {
            name: Observable::VelocityCorrelation.into(),
            x_label: format!("r [{}]", p.length),
            y_label: "C_vv(r)/<|v|²>".into(),
            x: cs.r,
            y: cs.normalised,
            se: cs.normalised_standard_error,
            columns: vec![("pairs".into(), cs.pairs)],
            log_axes: [false, false],
            notes: vec![
                "C_vv(r)/<|v|²> over pairs of unmasked grid points at separation in the bin of \
                 centre r (one grid spacing wide); a bin without pairs has pairs = 0 and NaN"
                    .into(),
                "standard_error: from blocks of consecutive frames".into(),
                "continuum at the fit: C_vv(r)/<|v|²> of the continuum at the fitted ξ_T and τ \
                 (the K0 form, valid for r ≳ a)"
                    .into(),
                "windowed fit: the covariance that the windowed G(q) fit (A, N, ξ_T, window, \
                 aliases) implies at each lag, over its value at r = 0, averaged over the bin \
                 with unmasked pair counts"
                    .into(),
            ],
            predictions: cvv_fits,
        },
        Curve {
            name: Observable::VelocityAutocorrelation.into(),
            x_label: format!("t [{}]", p.time),
            y_label: "<v(t)·v(0)>/<|v|²>".into(),
            x: m.autocorrelation.lag,
            se: normalised.1,
            y: normalised.0,
            notes: vec![
                "<v(t)·v(0)>/<|v|²> over unmasked grid points and time origins; t: lag".into(),
                "standard_error: from blocks of consecutive time origins (the whole field of a \
                 block one sample)"
                    .into(),
                "continuum fit: the normalised continuum autocorrelation at the paper's fitted \
                 τ and ξ_T (instantaneous velocities, no window)"
                    .into(),
                "windowed fit: the windowed τ fit's model at its τ and the windowed ξ_T: each \
                 mode weighted by the window's power and, for displacement vectors, averaged \
                 over one frame interval"
                    .into(),
            ],
            predictions: auto_fits,
            ..Curve::default()
        },
    ]
}
