//! PIV scenes: velocity fields from a file or a synthetic generator, their G(q) (each frame
//! normalised by its rms), C_vv(r) and autocorrelation, and the paper's two-step fit (ξ_T at fixed
//! (B+μ)/μ, then τ at fixed ξ_T; physics §6).
//!
//! ```toml
//! name = "piv-fit-synthetic"
//! seed = 7
//! [piv]
//! synthetic = { nx = 54, ny = 40, spacing = 16.0, frames = 288, xi_transverse = 40.0 }
//! frame_interval = 0.16667          # time between frames (h)
//! length_unit = "µm"
//! time_unit = "h"
//! [fit]
//! modulus_ratio = 4.3
//! ```

use std::path::Path;

use serde::{Deserialize, Serialize};
use swirl_analysis::{
    FieldSeries, GridCorrelation, GridStructure, Units, read_piv_csv, synthetic_field,
};
use swirl_continuum::Cutoff;
use swirl_continuum::fits::{FitOptions, fit_correlation_length, fit_persistence_time};

use super::output::{write_atomic, write_curves};
use super::{Curve, SceneError};

/// A synthetic field: continuum-shaped spectra `G_L ∝ 1/(1 + ξ_L²q²)`, `G_T ∝ 1/(1 + ξ_T²q²)` with
/// `ξ_L² = r ξ_T²`, independent frames.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Synthetic {
    /// Grid points along x.
    pub nx: usize,
    /// Grid points along y.
    pub ny: usize,
    /// Grid spacing (length unit).
    pub spacing: f64,
    /// Number of frames.
    pub frames: usize,
    /// Transverse correlation length `ξ_T` put in (length unit).
    pub xi_transverse: f64,
    /// Correlation time of successive frames (time unit): each frame is
    /// `ρ·previous + √(1 − ρ²)·fresh`, `ρ = e^{−Δt/t_c}`, which keeps G(q) and makes the
    /// autocorrelation `e^{−t/t_c}`. Default: independent frames.
    pub correlation_time: Option<f64>,
    /// The `(B+μ)/μ` the field is generated with (default: the fit's `modulus_ratio`), so that
    /// fits with other ratios can be run on the same frames.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modulus_ratio: Option<f64>,
}

/// Where the fields come from, and their units.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PivSource {
    /// A generated field (give this or `csv`).
    pub synthetic: Option<Synthetic>,
    /// A CSV file `frame,x,y,vx,vy` (relative to the scene file).
    pub csv: Option<String>,
    /// Time between frames.
    pub frame_interval: f64,
    /// Length unit (if the CSV header does not name it).
    #[serde(default = "um")]
    pub length_unit: String,
    /// Time unit.
    #[serde(default = "hours")]
    pub time_unit: String,
}

fn um() -> String {
    "µm".into()
}
fn hours() -> String {
    "h".into()
}

/// Fit settings.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PivFit {
    /// `(B+μ)/μ` held fixed (default 4.3, the paper's).
    #[serde(default = "ratio")]
    pub modulus_ratio: f64,
    /// Microscopic length `a` (default: the grid spacing, with the mode-count cut-off `2√π/a`).
    pub cell_size: Option<f64>,
    /// Largest lag of the autocorrelation fit, in frames (default a tenth of the frames).
    pub max_lag: Option<usize>,
    /// Blocks of frames for the standard errors (default 12).
    #[serde(default = "twelve")]
    pub blocks: usize,
}

fn ratio() -> f64 {
    4.3
}
fn twelve() -> usize {
    12
}

/// A PIV scene.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PivScene {
    /// Name.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Seed of the synthetic generator.
    #[serde(default)]
    pub seed: u64,
    /// The data.
    pub piv: PivSource,
    /// The fit.
    pub fit: PivFit,
}

/// What a PIV scene produced.
#[derive(Debug, Clone, Serialize)]
pub struct PivResults {
    /// The scene.
    pub scene: PivScene,
    /// Frames analysed.
    pub frames: usize,
    /// Masked vectors over all frames.
    pub masked: usize,
    /// Fitted `ξ_T` with its standard error and 95 % interval.
    pub xi_transverse: [f64; 4],
    /// Implied `v0/v̄`.
    pub speed_ratio: f64,
    /// Fitted `τ` with its standard error and interval.
    pub persistence_time: [f64; 4],
    /// `μ/ζ = ξ_T²/τ`.
    pub shear_over_friction: f64,
    /// Curves: G(q), C_vv(r), autocorrelation.
    pub curves: Vec<Curve>,
}

impl PivScene {
    /// Parses and checks a PIV scene.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, SceneError> {
        let s: PivScene = toml::from_str(text).map_err(|e| SceneError::Syntax {
            file: file.into(),
            message: e.to_string(),
        })?;
        let c = super::check::Checker { file };
        let p = &s.piv;
        match (&p.synthetic, &p.csv) {
            (Some(g), None) => {
                if g.nx < 4 || g.ny < 4 || g.nx * g.ny > 1 << 22 {
                    return Err(c.fail("piv.synthetic.nx", g.nx, "nx, ny ≥ 4 and nx·ny ≤ 2^22"));
                }
                if !(g.spacing.is_finite() && g.spacing > 0.0) {
                    return Err(c.fail("piv.synthetic.spacing", g.spacing, "must be > 0"));
                }
                if !(2..=100_000).contains(&g.frames) {
                    return Err(c.fail("piv.synthetic.frames", g.frames, "must be in [2, 100000]"));
                }
                if !(g.xi_transverse.is_finite() && g.xi_transverse > 0.0) {
                    return Err(c.fail(
                        "piv.synthetic.xi_transverse",
                        g.xi_transverse,
                        "must be > 0",
                    ));
                }
                if let Some(tc) = g.correlation_time
                    && !(tc.is_finite() && tc > 0.0)
                {
                    return Err(c.fail("piv.synthetic.correlation_time", tc, "must be > 0"));
                }
                if let Some(r) = g.modulus_ratio
                    && !(r.is_finite() && r >= 1.0)
                {
                    return Err(c.fail("piv.synthetic.modulus_ratio", r, "must be ≥ 1 ((B+μ)/μ)"));
                }
            }
            (None, Some(_)) => {}
            _ => {
                return Err(c.fail(
                    "piv",
                    "synthetic/csv",
                    "give exactly one of `synthetic` and `csv`",
                ));
            }
        }
        if !(p.frame_interval.is_finite() && p.frame_interval > 0.0) {
            return Err(c.fail("piv.frame_interval", p.frame_interval, "must be > 0"));
        }
        let f = &s.fit;
        if !(f.modulus_ratio.is_finite() && f.modulus_ratio >= 1.0) {
            return Err(c.fail(
                "fit.modulus_ratio",
                f.modulus_ratio,
                "must be ≥ 1 ((B+μ)/μ)",
            ));
        }
        if let Some(a) = f.cell_size
            && !(a.is_finite() && a > 0.0)
        {
            return Err(c.fail("fit.cell_size", a, "must be > 0"));
        }
        if f.blocks < 2 {
            return Err(c.fail("fit.blocks", f.blocks, "must be at least 2"));
        }
        Ok(s)
    }
}

/// Runs a PIV scene into `out`: `results.json` and one CSV per curve. `base` is the directory
/// relative to which a CSV source is found.
pub fn run_piv_scene(scene: &PivScene, base: &Path, out: &Path) -> Result<PivResults, SceneError> {
    std::fs::create_dir_all(out).map_err(|e| SceneError::Io {
        path: out.display().to_string(),
        message: e.to_string(),
    })?;
    let series = piv_series(scene, base)?;
    let m = measure(&series, &scene.fit)?;
    let f = &scene.fit;
    let opts = FitOptions {
        modulus_ratio: f.modulus_ratio,
        cell_size: f.cell_size.unwrap_or(m.spacing),
        cutoff: if f.cell_size.is_some() {
            Cutoff::Paper
        } else {
            Cutoff::ModeCount
        },
        ..FitOptions::default()
    };
    let (gs, auto) = (&m.structure, &m.autocorrelation);
    let xi = fit_correlation_length(&gs.q, &gs.mean, Some(&gs.standard_error), &opts)?;
    let norm = auto.normalised();
    let c0 = auto.value[0];
    let sigma: Vec<f64> = auto
        .standard_error
        .iter()
        .map(|s| (s / c0).max(1e-12))
        .collect();
    let t_xi = xi.xi_transverse.value;
    let tau = fit_persistence_time(&auto.lag, &norm, Some(&sigma), t_xi, &opts)?;
    let fitted_g: Vec<f64> = {
        let t2 = xi.xi_transverse.value.powi(2);
        let l2 = f.modulus_ratio * t2;
        let r = xi.speed_ratio;
        gs.q.iter()
            .map(|&q| r * r * swirl_continuum::structure_shape(l2, t2, q))
            .collect()
    };
    let tau_fit = tau.persistence_time.value;
    let [cvv, autocorr] = fitted_theory(&opts, (t_xi, tau_fit), (&m.correlation.r, &auto.lag))?;
    let fit4 =
        |x: &swirl_continuum::fits::Fit| [x.value, x.standard_error, x.interval[0], x.interval[1]];
    let res = PivResults {
        scene: scene.clone(),
        frames: series.frames().len(),
        masked: series.masked_count(),
        xi_transverse: fit4(&xi.xi_transverse),
        speed_ratio: xi.speed_ratio,
        persistence_time: fit4(&tau.persistence_time),
        shear_over_friction: tau.shear_over_friction,
        curves: piv_curves(&scene.piv, m, [fitted_g, cvv, autocorr], (norm, sigma)),
    };
    let json = serde_json::to_string_pretty(&res)?;
    write_atomic(&out.join("results.json"), json.as_bytes())?;
    write_curves(&res.curves, out)?;
    Ok(res)
}

/// The continuum at the fitted `ξ_T` and `τ` (`μ/ζ = ξ_T²/τ`, `(B+μ)/μ` held): `C_vv(r)/⟨|v|²⟩`
/// at the separations `r` (1 at r = 0; the K0 form of physics §4 otherwise) and the
/// normalised autocorrelation at the lags `t`, both independent of `v0`.
fn fitted_theory(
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

/// The scene's frames: generated (synthetic Gaussian fields, correlated in time when asked), or
/// read from its CSV file relative to `base`.
fn piv_series(scene: &PivScene, base: &Path) -> Result<FieldSeries, SceneError> {
    let p = &scene.piv;
    let Some(g) = &p.synthetic else {
        let csv = p.csv.as_ref().expect("checked: synthetic or csv");
        let units = Units::new(&p.length_unit, &p.time_unit);
        return Ok(read_piv_csv(&base.join(csv), p.frame_interval, Some(units))?.series);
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
    Ok(FieldSeries::new(frames, p.frame_interval)?)
}

/// What a PIV series measures: `G(q)`, `C_vv(r)` and the velocity autocorrelation.
struct Measured {
    spacing: f64,
    structure: swirl_analysis::ShellResult,
    correlation: swirl_analysis::RadialResult,
    autocorrelation: swirl_analysis::TimeCorrelation,
}

fn measure(series: &FieldSeries, f: &PivFit) -> Result<Measured, SceneError> {
    let first = &series.frames()[0];
    let spacing = first.spacing()[0].max(first.spacing()[1]);
    let blocks = f.blocks.min(series.frames().len());
    let mut g = GridStructure::new(first, std::f64::consts::PI / spacing, true)?;
    let (nx, ny) = first.shape();
    let r_max = 0.5 * (nx.min(ny) as f64) * spacing;
    let mut c = GridCorrelation::new(first, r_max, spacing)?;
    for frame in series.frames() {
        g.accumulate(frame)?;
        c.accumulate(frame)?;
    }
    let max_lag = f
        .max_lag
        .unwrap_or(series.frames().len() / 10)
        .clamp(1, series.frames().len() - 1);
    Ok(Measured {
        spacing,
        structure: g.result(blocks)?,
        correlation: c.result(blocks)?,
        autocorrelation: series.velocity_autocorrelation(max_lag)?,
    })
}

/// The three curves, normalised by `⟨|v|²⟩`, in the data's units; `normalised` is the
/// autocorrelation over its value at 0 with its errors.
fn piv_curves(
    p: &PivSource,
    m: Measured,
    [fitted_g, fitted_cvv, fitted_auto]: [Vec<f64>; 3],
    normalised: (Vec<f64>, Vec<f64>),
) -> Vec<Curve> {
    let (gs, cs) = (m.structure, m.correlation);
    vec![
        Curve {
            name: "velocity_structure".into(),
            x_label: format!("q [1/{}]", p.length_unit),
            y_label: "G(q)/<|v|²>".into(),
            x: gs.q,
            y: gs.mean,
            se: gs.standard_error,
            columns: vec![
                ("shell_centre".into(), gs.centre),
                (
                    "vectors".into(),
                    gs.vectors.iter().map(|&v| v as f64).collect(),
                ),
            ],
            notes: vec![
                "G(q)/<|v|²>: each frame normalised by its spatial mean square speed; q: mean |q| \
                 of the shell's lattice vectors, shell_centre its centre, vectors their number"
                    .into(),
                "standard_error: from blocks of consecutive frames".into(),
            ],
            log_axes: [true, true],
            predictions: vec![("continuum fit".into(), fitted_g)],
        },
        Curve {
            name: "velocity_correlation".into(),
            x_label: format!("r [{}]", p.length_unit),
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
            ],
            predictions: vec![("continuum at the fit".into(), fitted_cvv)],
        },
        Curve {
            name: "velocity_autocorrelation".into(),
            x_label: format!("t [{}]", p.time_unit),
            y_label: "<v(t)·v(0)>/<|v|²>".into(),
            x: m.autocorrelation.lag,
            se: normalised.1,
            y: normalised.0,
            notes: vec![
                "<v(t)·v(0)>/<|v|²> over unmasked grid points and time origins; t: lag".into(),
                "standard_error: scatter over grid points taken as independent (an \
                 underestimate where the field is correlated)"
                    .into(),
                "continuum fit: the normalised continuum autocorrelation at the fitted τ (and \
                 the fitted ξ_T)"
                    .into(),
            ],
            predictions: vec![("continuum fit".into(), fitted_auto)],
            ..Curve::default()
        },
    ]
}
