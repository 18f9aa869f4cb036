//! PIV scenes: velocity fields from a file or a synthetic generator, their G(q) (each frame
//! normalised by its rms), C_vv(r) and autocorrelation, and the paper's two-step fit (ξ_T at fixed
//! (B+μ)/μ, then τ at fixed ξ_T; physics §6).
//!
//! A scene reads a CSV file (`csv = "series.csv"`), a folder of per-frame exports
//! (`frames = "piv/"`, `format = "imagej" | "pivlab" | "openpiv"`, `pixel_size` for the pixel
//! formats), or generates its fields:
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
use swirl_analysis::{FieldSeries, GridCorrelation, GridStructure, Units, synthetic_field};
use swirl_continuum::Cutoff;
use swirl_continuum::fits::{FitOptions, fit_correlation_length, fit_persistence_time, jackknife};
use swirl_continuum::window::{
    Sampling, ShellData, Window, WindowedFit, WindowedSetup, fit_windowed_persistence_time,
    fit_windowed_structure,
};

use super::output::{write_atomic, write_curves};
use super::piv_input::PivFormat;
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
    /// A generated field (give this, `csv` or `frames`).
    pub synthetic: Option<Synthetic>,
    /// A CSV file `frame,x,y,vx,vy` (relative to the scene file).
    pub csv: Option<String>,
    /// A folder of one file per frame (relative to the scene file), written by `format`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frames: Option<String>,
    /// The program that wrote `frames`: `imagej`, `pivlab` or `openpiv`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub format: Option<PivFormat>,
    /// Length of one pixel in the length unit (ImageJ and OpenPIV frames, which are in pixels
    /// and pixels per frame).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pixel_size: Option<f64>,
    /// Time between frames.
    pub frame_interval: f64,
    /// Length unit. A CSV whose header names its units (`x [µm]`, `vx [µm/h]`) is read in
    /// those; a unit given here must then agree with the header's. Without either, µm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_unit: Option<String>,
    /// Time unit, likewise (default h).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_unit: Option<String>,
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
    /// Side of the PIV interrogation window (length unit; default: from `overlap` and the grid
    /// for a CSV source, none — vectors sampled at the grid points — for a synthetic one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<f64>,
    /// Fraction by which neighbouring windows overlap (default 0.5): the window's side is
    /// `spacing/(1 − overlap)` unless `window` is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overlap: Option<f64>,
    /// Largest |q| of the windowed fit (1/length; default where the window's |W|² falls to ½).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q_max: Option<f64>,
    /// Area per cell (length², e.g. 380 µm²): with it, the windowed fit's amplitude gives v0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cell_area: Option<f64>,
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

/// What a PIV scene produced. A fit that failed leaves its fields `None` and says why in
/// `failures`; the measured curves are written all the same.
#[derive(Debug, Clone, Serialize)]
pub struct PivResults {
    /// The scene.
    pub scene: PivScene,
    /// Frames analysed.
    pub frames: usize,
    /// Masked vectors over all frames.
    pub masked: usize,
    /// The units `(length, time)`: the CSV header's, else the scene's, else µm and h.
    pub units: (String, String),
    /// The grid spacing `[Δx, Δy]` (length unit).
    pub grid_spacing: [f64; 2],
    /// Grid points `[nx, ny]`: the field of view is `nx Δx × ny Δy`.
    pub grid_points: [usize; 2],
    /// The microscopic length `a` of the paper's method's cut-off (length unit; the grid
    /// spacing unless `fit.cell_size` is given), and which cut-off it sets.
    pub cell_size: (f64, &'static str),
    /// The paper's single-parameter `ξ_T` (amplitude tied to the continuum's `⟨|v|²⟩`, no
    /// window): value, standard error, 95 % interval.
    pub xi_transverse: Option<[f64; 4]>,
    /// Reduced χ² of the paper's fit.
    pub xi_transverse_reduced_chi_squared: Option<f64>,
    /// Implied `v0/v̄` of the paper's fit.
    pub speed_ratio: Option<f64>,
    /// The windowed fit (free amplitude and floor; see [`WindowedReport`]).
    pub windowed: Option<WindowedReport>,
    /// Fitted `τ` at the paper's `ξ_T`, with its standard error and interval.
    pub persistence_time: Option<[f64; 4]>,
    /// `μ/ζ = ξ_T²/τ`.
    pub shear_over_friction: Option<f64>,
    /// Each fit that failed, named, with the reason (and the tracers', if they could not be
    /// followed).
    pub failures: Vec<String>,
    /// `τ_α` of the tracers' `F_s` (panel F).
    pub tau_alpha: Option<TracerRelaxation>,
    /// Curves: G(q), C_vv(r), the autocorrelation, the mean speed over time and the speed
    /// distribution.
    pub curves: Vec<Curve>,
}

impl WindowedReport {
    fn new(
        (w, setup, amplitudes): (&WindowedFit, &WindowedSetup, &[f64]),
        tau: Option<&swirl_continuum::fits::AutocorrelationFit>,
        m: &Measured,
        cell_area: Option<f64>,
    ) -> Self {
        let x = &w.xi_transverse;
        let t = tau.map(|t| &t.persistence_time);
        let v0 = cell_area.map(|ac| self_propulsion(w, (setup, amplitudes), m, ac));
        Self {
            grid_rms_speed: m.mean_square.sqrt(),
            self_propulsion_speed: v0,
            jackknife_blocks: m.jackknife.len(),
            persistence_time: t.map(|t| [t.value, t.standard_error, t.interval[0], t.interval[1]]),
            persistence_time_reduced_chi_squared: t.map(|t| t.reduced_chi_squared),
            shear_over_friction: tau.map(|t| t.shear_over_friction),
            xi_transverse: [x.value, x.standard_error, x.interval[0], x.interval[1]],
            reduced_chi_squared: x.reduced_chi_squared,
            shells: x.points,
            amplitude: [w.amplitude.value, w.amplitude.standard_error],
            floor: [w.floor.value, w.floor.standard_error],
            window: match setup.sampling {
                Sampling::Windows(w) => Some(w.side()),
                _ => None,
            },
            q_max: w.q_max,
        }
    }
}

/// `v0 = √(A Δx Δy/a_c · ⟨|v|²⟩)` with its jackknife interval over `amplitudes` (one refit per
/// block left out, with the other blocks' mean square speed); without them, the error of `A` at
/// fixed `ξ_T` and the interval `v0 ± 1.96 SE`.
fn self_propulsion(
    w: &WindowedFit,
    (setup, amplitudes): (&WindowedSetup, &[f64]),
    m: &Measured,
    cell_area: f64,
) -> [f64; 4] {
    let [dx, dy] = setup.spacing;
    let v0_of = |a: f64, ms: f64| (a * dx * dy / cell_area * ms).sqrt();
    let v0 = v0_of(w.amplitude.value, m.mean_square);
    let se = 0.5 * v0 * w.amplitude.standard_error / w.amplitude.value.abs();
    let fallback = [v0, se, v0 - 1.96 * se, v0 + 1.96 * se];
    // The other blocks' ⟨|v|²⟩, over the jackknife's blocks of frames.
    let rows: Vec<Vec<f64>> = m.frame_mean_square.iter().map(|&x| vec![x]).collect();
    let Ok(others) = swirl_analysis::leave_one_block_out_means(&rows, amplitudes.len()) else {
        return fallback;
    };
    let samples: Vec<f64> = amplitudes
        .iter()
        .zip(&others)
        .map(|(&a, ms)| v0_of(a, ms[0]))
        .collect();
    let fit = swirl_continuum::fits::Fit {
        value: v0,
        standard_error: se,
        interval: [fallback[2], fallback[3]],
        reduced_chi_squared: w.xi_transverse.reduced_chi_squared,
        points: w.xi_transverse.points,
    };
    match jackknife(&fit, &samples, setup.confidence) {
        Ok(j) => [j.value, j.standard_error, j.interval[0], j.interval[1]],
        Err(_) => fallback,
    }
}

/// `τ_α` of tracers carried by a PIV field: the first lag with `F_s(q, t) < 0.5`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TracerRelaxation {
    /// The wave number (1/length).
    pub q: f64,
    /// `τ_α` (time unit), or the longest lag when `F_s` never fell below 0.5.
    pub value: f64,
    /// Whether `F_s` fell below 0.5 (`false`: `τ_α` is at least `value`).
    pub reached: bool,
}

impl TracerRelaxation {
    fn new(q: f64, r: swirl_analysis::Relaxation) -> Self {
        let (value, reached) = match r {
            swirl_analysis::Relaxation::Reached(t) => (t, true),
            swirl_analysis::Relaxation::AtLeast(t) => (t, false),
        };
        Self { q, value, reached }
    }
}

/// The paper's method's numbers, when its two fits held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperFits {
    /// `ξ_T`: value, standard error, 95 % interval (length unit).
    pub xi_transverse: [f64; 4],
    /// Implied `v0/v̄`.
    pub speed_ratio: f64,
    /// `τ`: value, standard error, 95 % interval (time unit).
    pub persistence_time: [f64; 4],
    /// `μ/ζ = ξ_T²/τ` (length²/time).
    pub shear_over_friction: f64,
}

impl PivResults {
    /// The paper's two fits, or the failures that stopped them.
    pub fn paper_fits(&self) -> Result<PaperFits, String> {
        match (
            self.xi_transverse,
            self.speed_ratio,
            self.persistence_time,
            self.shear_over_friction,
        ) {
            (Some(xi_transverse), Some(speed_ratio), Some(persistence_time), Some(mz)) => {
                Ok(PaperFits {
                    xi_transverse,
                    speed_ratio,
                    persistence_time,
                    shear_over_friction: mz,
                })
            }
            _ => Err(self.failures.join("; ")),
        }
    }
}

/// The windowed `G(q)` fit of [`swirl_continuum::window`]: `ξ_T` with the window's transfer
/// function, the grid's aliases and a white floor in the model.
#[derive(Debug, Clone, Serialize)]
pub struct WindowedReport {
    /// `ξ_T` (length unit): value, standard error, 95 % interval.
    pub xi_transverse: [f64; 4],
    /// Reduced χ² (n − 3 degrees of freedom).
    pub reduced_chi_squared: f64,
    /// Shells fitted.
    pub shells: usize,
    /// The amplitude `A` and its standard error (units of G/⟨|v|²⟩).
    pub amplitude: [f64; 2],
    /// The white floor `N` and its standard error (units of G/⟨|v|²⟩).
    pub floor: [f64; 2],
    /// The window's sides (length unit), or `None` for a synthetic field (its spectrum on the
    /// grid's lattice: no window, no aliases).
    pub window: Option<[f64; 2]>,
    /// The largest |q| fitted (1/length).
    pub q_max: f64,
    /// `τ` at this `ξ_T`, the model's modes seen through the same window (time unit): value,
    /// standard error, 95 % interval.
    pub persistence_time: Option<[f64; 4]>,
    /// Reduced χ² of the `τ` fit.
    pub persistence_time_reduced_chi_squared: Option<f64>,
    /// `μ/ζ = ξ_T²/τ` (length²/time).
    pub shear_over_friction: Option<f64>,
    /// Blocks of the jackknife that gives the standard errors and intervals (unless
    /// `failures` says it failed; then they are the fits' curvature's).
    pub jackknife_blocks: usize,
    /// The field's rms speed `√⟨|v|²⟩` over frames and unmasked vectors (length/time): what the
    /// windows leave of the cells' speeds.
    pub grid_rms_speed: f64,
    /// `v0 = √(A Δx Δy / a_c · ⟨|v|²⟩)` with the area per cell `a_c` = `fit.cell_area`
    /// (length/time): the
    /// continuum's `G = v0² S` per cell seen through the windows on the grid. Value, standard
    /// error, 95 % interval, from the jackknife over the same blocks (each refit's `A`, which
    /// moves with its `ξ_T`, and the other blocks' `⟨|v|²⟩`); from `A`'s error at fixed `ξ_T`
    /// when the jackknife failed.
    pub self_propulsion_speed: Option<[f64; 4]>,
}

impl PivScene {
    /// Parses and checks a PIV scene.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, SceneError> {
        let s: PivScene = toml::from_str(text).map_err(|e| SceneError::Syntax {
            file: file.into(),
            message: super::check::syntax_message(&e),
        })?;
        let c = super::check::Checker { file };
        c.file_name("name", &s.name)?;
        let p = &s.piv;
        super::piv_input::check_source(p, &c)?;
        if let Some(g) = &p.synthetic {
            check_synthetic(g, &c)?;
        }
        if !(p.frame_interval.is_finite() && p.frame_interval > 0.0) {
            return Err(c.fail("piv.frame_interval", p.frame_interval, "must be > 0"));
        }
        check_fit(&s.fit, &c)?;
        Ok(s)
    }
}

/// The `[piv.synthetic]` table's values, each named by its key when out of range.
fn check_synthetic(g: &Synthetic, c: &super::check::Checker<'_>) -> Result<(), SceneError> {
    if g.nx < 4 || g.ny < 4 || g.nx.checked_mul(g.ny).is_none_or(|n| n > 1 << 22) {
        return Err(c.fail("piv.synthetic.nx", g.nx, "nx, ny ≥ 4 and nx·ny ≤ 2^22"));
    }
    if !(g.spacing.is_finite() && g.spacing > 0.0) {
        return Err(c.fail("piv.synthetic.spacing", g.spacing, "must be > 0"));
    }
    if !(2..=100_000).contains(&g.frames) {
        return Err(c.fail("piv.synthetic.frames", g.frames, "must be in [2, 100000]"));
    }
    // The series is held whole: 16 B per vector and frame.
    let bytes = 16.0 * g.frames as f64 * (g.nx * g.ny) as f64;
    crate::memory::check(bytes).map_err(|e| {
        let what = format!("{} frames of {} × {}", g.frames, g.nx, g.ny);
        c.fail("piv.synthetic.frames", what, &format!("the series {e}"))
    })?;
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
    Ok(())
}

/// The `[fit]` table's values, each named by its key when out of range.
fn check_fit(f: &PivFit, c: &super::check::Checker<'_>) -> Result<(), SceneError> {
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
    for (key, v) in [
        ("fit.window", f.window),
        ("fit.q_max", f.q_max),
        ("fit.cell_area", f.cell_area),
    ] {
        if let Some(v) = v
            && !(v.is_finite() && v > 0.0)
        {
            return Err(c.fail(key, v, "must be > 0"));
        }
    }
    if let Some(o) = f.overlap
        && !(o.is_finite() && (0.0..1.0).contains(&o))
    {
        return Err(c.fail("fit.overlap", o, "must be a fraction in [0, 1)"));
    }
    if f.window.is_some() && f.overlap.is_some() {
        return Err(c.fail(
            "fit.overlap",
            "window and overlap",
            "give the window's side or the overlap, not both",
        ));
    }
    Ok(())
}

/// Runs a PIV scene into `out`: `results.json` and one CSV per curve. `base` is the directory
/// relative to which a CSV source is found. A fit that fails is named in
/// [`PivResults::failures`] and the measured curves are still written.
/// A refused series writes nothing: `out` is made only once the series is read and measured.
pub fn run_piv_scene(scene: &PivScene, base: &Path, out: &Path) -> Result<PivResults, SceneError> {
    let (series, units) = load_piv_series(scene, base)?;
    let m = measure(&series, &scene.fit)?;
    std::fs::create_dir_all(out).map_err(|e| SceneError::Io {
        path: out.display().to_string(),
        message: e.to_string(),
    })?;
    let speeds = super::piv_speed::speed_curves(&series, &units, scene.fit.blocks)?;
    let a = scene.fit.cell_size.unwrap_or(m.spacing);
    let tracers = super::piv_speed::tracer_curve(&series, &units, (a, scene.fit.blocks));
    let f = &scene.fit;
    let opts = paper_options(f, m.spacing);
    let mut failures = Vec::new();
    let mut keep = Failures {
        list: &mut failures,
        units: &units,
    };
    let (norm, sigma) = normalised_autocorrelation(&m.autocorrelation);
    let (xi, tau) = paper_fits((&m, (&norm, &sigma)), &opts, &mut keep);
    let synthetic = scene.piv.synthetic.is_some();
    let (windowed, windowed_tau) =
        windowed_fits((&m, (&norm, &sigma)), (f, synthetic), &opts, &mut keep);
    if let Err(e) = &tracers {
        keep.list.push(format!("the tracers' F_s (panel F): {e}"));
    }
    let windowed_curves = windowed.as_ref().map(|(w, setup, _)| {
        let g = windowed_prediction(&m, w, setup);
        let c = keep.keep(windowed_cvv(&m, w, setup).map_err(|e| {
            swirl_continuum::Error::FitFailed(format!("C_vv of the windowed fit (panel C): {e}"))
        }));
        (g, c)
    });
    let predictions = match (&xi, &tau) {
        (Some(x), Some(t)) => Some(predictions(&m, &opts, x, t)?),
        _ => None,
    };
    let fit4 =
        |x: &swirl_continuum::fits::Fit| [x.value, x.standard_error, x.interval[0], x.interval[1]];
    let first = &series.frames()[0];
    let res = PivResults {
        scene: scene.clone(),
        frames: series.frames().len(),
        masked: series.masked_count(),
        units: (units.length.clone(), units.time.clone()),
        grid_spacing: first.spacing(),
        grid_points: [first.shape().0, first.shape().1],
        cell_size: match f.cell_size {
            Some(a) => (a, "fit.cell_size, cut-off 2π/a"),
            None => (m.spacing, "the grid spacing, cut-off 2√π/a"),
        },
        xi_transverse: xi.map(|x| fit4(&x.xi_transverse)),
        xi_transverse_reduced_chi_squared: xi.map(|x| x.xi_transverse.reduced_chi_squared),
        speed_ratio: xi.map(|x| x.speed_ratio),
        windowed: windowed.as_ref().map(|(w, setup, amplitudes)| {
            WindowedReport::new(
                (w, setup, amplitudes),
                windowed_tau.as_ref(),
                &m,
                f.cell_area,
            )
        }),
        persistence_time: tau.map(|t| fit4(&t.persistence_time)),
        shear_over_friction: tau.map(|t| t.shear_over_friction),
        failures,
        curves: {
            let mut c = piv_curves(&units, m, (predictions, windowed_curves), (norm, sigma));
            c.extend(speeds);
            c.extend(tracers.as_ref().ok().map(|t| t.0.clone()));
            c
        },
        tau_alpha: tracers
            .as_ref()
            .ok()
            .map(|&(_, q, r)| TracerRelaxation::new(q, r)),
    };
    let json = serde_json::to_string_pretty(&res)?;
    write_atomic(&out.join("results.json"), json.as_bytes())?;
    write_curves(&res.curves, out)?;
    Ok(res)
}

/// The paper's two fits: `ξ_T` from `G(q)`, then `τ` at it from the autocorrelation.
fn paper_fits(
    (m, (norm, sigma)): (&Measured, Normalised<'_>),
    opts: &FitOptions,
    keep: &mut Failures<'_>,
) -> (
    Option<swirl_continuum::fits::StructureFit>,
    Option<swirl_continuum::fits::AutocorrelationFit>,
) {
    let gs = &m.structure;
    let xi = keep.keep(fit_correlation_length(
        &gs.q,
        &gs.mean,
        Some(&gs.standard_error),
        opts,
    ));
    let tau = xi.and_then(|xi| {
        keep.keep(fit_persistence_time(
            &m.autocorrelation.lag,
            norm,
            Some(sigma),
            xi.xi_transverse.value,
            opts,
        ))
    });
    (xi, tau)
}

/// The paper's method's settings: `a` the cell size when given (cut-off `2π/a`), else the grid
/// spacing (the mode-count cut-off `2√π/a`).
fn paper_options(f: &PivFit, spacing: f64) -> FitOptions {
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
struct Failures<'a> {
    list: &'a mut Vec<String>,
    units: &'a Units,
}

impl Failures<'_> {
    fn keep<T>(&mut self, r: Result<T, swirl_continuum::Error>) -> Option<T> {
        let u = self.units;
        r.map_err(|e| {
            self.list.push(format!(
                "{e} (lengths in {}, times in {})",
                u.length, u.time
            ))
        })
        .ok()
    }
}

/// The normalised autocorrelation and its standard errors, computed once per run.
type Normalised<'a> = (&'a [f64], &'a [f64]);

/// The autocorrelation over its value at 0, with its standard errors scaled alike (floored at
/// 1e-12 so a zero error does not divide).
fn normalised_autocorrelation(auto: &swirl_analysis::TimeCorrelation) -> (Vec<f64>, Vec<f64>) {
    let c0 = auto.value[0];
    let sigma = auto
        .standard_error
        .iter()
        .map(|s| (s / c0).max(1e-12))
        .collect();
    (auto.normalised(), sigma)
}

/// The windowed `G(q)` fit, its setup, and each block-left-out refit's amplitude (empty when
/// the jackknife failed).
type WindowedGFit = (WindowedFit, WindowedSetup, Vec<f64>);

/// The windowed fits: `ξ_T` and `τ` at it, each with its interval from the jackknife over the
/// blocks (every fit repeated with one block of frames left out; see
/// [`swirl_continuum::fits::jackknife`]). A failure, of a fit or of a block's refit, is kept.
fn windowed_fits(
    (m, (norm, sigma)): (&Measured, Normalised<'_>),
    (f, synthetic): (&PivFit, bool),
    opts: &FitOptions,
    keep: &mut Failures<'_>,
) -> (
    Option<WindowedGFit>,
    Option<swirl_continuum::fits::AutocorrelationFit>,
) {
    let Some((mut w, setup)) = keep.keep(windowed_fit(m, f, synthetic)) else {
        return (None, None);
    };
    let mut tau = keep.keep(tau_at(
        m,
        &setup,
        (norm, sigma),
        w.xi_transverse.value,
        opts,
    ));
    // The same fits with each block left out: G(q)'s first (ξ_T, and A for v0), then τ at each
    // refit's ξ_T, so that a τ refit that fails leaves ξ_T's and v0's intervals standing.
    let refits: Result<Vec<WindowedFit>, _> = m
        .jackknife
        .iter()
        .map(|(g, _)| {
            let data = ShellData {
                vectors: &m.shell_vectors,
                g,
                sigma: &m.structure.standard_error,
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
    let (xis, amplitudes) = match jack {
        Ok((x, xis, amplitudes)) => {
            w.xi_transverse = x;
            (xis, amplitudes)
        }
        Err(e) => {
            keep.keep::<()>(Err(swirl_continuum::Error::FitFailed(format!(
                "the jackknife of the windowed G(q) fit (ξ_T's, v0's and τ's intervals are the \
                 curvature's): {e}"
            ))));
            return (Some((w, setup, Vec::new())), tau);
        }
    };
    if let Some(t) = tau.as_mut() {
        jackknife_tau(t, (m, &setup, sigma), (&xis, opts), keep);
    }
    (Some((w, setup, amplitudes)), tau)
}

/// τ's interval from the jackknife: each block-left-out autocorrelation refitted at that
/// block's `ξ_T` (`xis`); a refit that fails keeps the curvature's interval and is reported.
fn jackknife_tau(
    t: &mut swirl_continuum::fits::AutocorrelationFit,
    (m, setup, sigma): (&Measured, &WindowedSetup, &[f64]),
    (xis, opts): (&[f64], &FitOptions),
    keep: &mut Failures<'_>,
) {
    let samples: Result<Vec<f64>, _> = m
        .jackknife
        .iter()
        .zip(xis)
        .map(|((_, auto), &xi)| {
            let norm: Vec<f64> = auto.iter().map(|c| c / auto[0]).collect();
            Ok(tau_at(m, setup, (&norm, sigma), xi, opts)?
                .persistence_time
                .value)
        })
        .collect();
    match samples.and_then(|v| jackknife(&t.persistence_time, &v, setup.confidence)) {
        Ok(j) => t.persistence_time = j,
        Err(e) => {
            keep.keep::<()>(Err(swirl_continuum::Error::FitFailed(format!(
                "the jackknife of the windowed τ fit (its interval is the curvature's): {e}"
            ))));
        }
    }
}

/// `τ` at `xi` from the normalised autocorrelation `(norm, sigma)`, the modes seen through the
/// setup's windows when it has them.
fn tau_at(
    m: &Measured,
    setup: &WindowedSetup,
    (norm, sigma): (&[f64], &[f64]),
    xi: f64,
    opts: &FitOptions,
) -> Result<swirl_continuum::fits::AutocorrelationFit, swirl_continuum::Error> {
    let data = (&m.autocorrelation.lag[..], norm, Some(sigma));
    match setup.sampling {
        Sampling::Windows(window) => fit_windowed_persistence_time(data, xi, opts, &window),
        _ => fit_persistence_time(data.0, data.1, data.2, xi, opts),
    }
}

/// The windowed `G(q)` fit on the measured shells, and the setup it assumed.
fn windowed_fit(
    m: &Measured,
    f: &PivFit,
    synthetic: bool,
) -> Result<(WindowedFit, WindowedSetup), swirl_continuum::Error> {
    let sampling = match (f.window, f.overlap, synthetic) {
        (Some(w), _, _) => Sampling::Windows(Window::new([w, w])?),
        (None, Some(o), _) => Sampling::Windows(Window::from_overlap(m.grid, o)?),
        // Synthetic fields are generated on the grid's lattice; PIV's vectors are averages
        // over windows.
        (None, None, true) => Sampling::Lattice,
        (None, None, false) => Sampling::Windows(Window::from_overlap(m.grid, 0.5)?),
    };
    let setup = WindowedSetup {
        sampling,
        spacing: m.grid,
        modulus_ratio: f.modulus_ratio,
        q_max: f.q_max,
        confidence: 0.95,
    };
    let gs = &m.structure;
    let data = ShellData {
        vectors: &m.shell_vectors,
        g: &gs.mean,
        sigma: &gs.standard_error,
    };
    Ok((fit_windowed_structure(data, &setup)?, setup))
}

/// The windowed fit's `A Σ_K |W(q+K)|² S + N` on the shells it fitted (NaN beyond `q_max`:
/// the fit says nothing there).
fn windowed_prediction(m: &Measured, w: &WindowedFit, setup: &WindowedSetup) -> Vec<f64> {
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

/// The windowed fit's `G(q)` on the measured shells and, unless it failed, its `C_vv(r)`.
type WindowedCurves = (Vec<f64>, Option<Vec<f64>>);

/// The windowed fit's real-space `C_vv(r)/C_vv(0)` in the measured bins
/// ([`swirl_continuum::window::windowed_correlation`] at each lattice lag, binned by
/// [`GridCorrelation::bin_lags`] with each lag's pair count), over its value at 0 as each
/// measured frame is over its own `⟨|v|²⟩`.
fn windowed_cvv(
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
fn predictions(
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
/// The series of a PIV scene (read, or generated) and its units, with the scene's `fit.blocks`
/// checked against its frames: each block must hold a frame, or the block errors and the
/// jackknife are not over the blocks they claim.
pub fn load_piv_series(scene: &PivScene, base: &Path) -> Result<(FieldSeries, Units), SceneError> {
    let (series, units) = piv_series(scene, base)?;
    let frames = series.frames().len();
    if scene.fit.blocks > frames && frames >= 4 {
        return Err(SceneError::Value {
            file: scene.name.clone(),
            key: "fit.blocks (--blocks)".into(),
            value: scene.fit.blocks.to_string(),
            allowed: format!(
                "must be at most {frames}, this series' frames (a frame a block at least)"
            ),
        });
    }
    still_or_uniform(&series, &scene.name)?;
    Ok((series, units))
}

/// Refuses a series in which nothing moves (every vector zero) or everything moves alike (each
/// frame's vectors equal to their mean): the correlations of velocity fluctuations are then
/// empty, and every fit would fail with a zero scale.
fn still_or_uniform(series: &FieldSeries, name: &str) -> Result<(), SceneError> {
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

fn piv_series(scene: &PivScene, base: &Path) -> Result<(FieldSeries, Units), SceneError> {
    let p = &scene.piv;
    let given = super::piv_input::given_units(p);
    let Some(g) = &p.synthetic else {
        let data = super::piv_input::read_piv_source(p, base)?;
        return Ok((data.series, data.units));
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
    Ok((FieldSeries::new(frames, p.frame_interval)?, given))
}

/// What a PIV series measures: `G(q)`, `C_vv(r)` and the velocity autocorrelation.
struct Measured {
    spacing: f64,
    grid: [f64; 2],
    /// Grid points `[nx, ny]`.
    shape: [usize; 2],
    /// The `C_vv` estimator, for its bins.
    correlation_lags: GridCorrelation,
    shell_vectors: Vec<Vec<[f64; 2]>>,
    structure: swirl_analysis::ShellResult,
    correlation: swirl_analysis::RadialResult,
    autocorrelation: swirl_analysis::TimeCorrelation,
    /// Per block left out: the shells' `G` and the autocorrelation of the other blocks.
    jackknife: Vec<(Vec<f64>, Vec<f64>)>,
    /// `⟨|v|²⟩` over frames of each frame's mean over its unmasked vectors (length²/time²).
    mean_square: f64,
    /// Each frame's mean `|v|²` over its unmasked vectors (length²/time²).
    frame_mean_square: Vec<f64>,
}

fn measure(series: &FieldSeries, f: &PivFit) -> Result<Measured, SceneError> {
    let first = &series.frames()[0];
    if series.frames().len() < 4 {
        return Err(SceneError::Analysis(swirl_analysis::Error::NotEnoughData {
            what: "PIV frames (standard errors need two blocks of frames, the \
                   autocorrelation a lag)",
            have: series.frames().len(),
            need: 4,
        }));
    }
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
    let frame_mean_square: Vec<f64> = series.frames().iter().map(|f| f.mean_square()).collect();
    let correlation_result = c.result(blocks)?;
    let jackknife = g
        .leave_one_block_out(blocks)?
        .into_iter()
        .zip(series.autocorrelation_leave_one_block_out(max_lag, blocks)?)
        .collect();
    Ok(Measured {
        spacing,
        grid: first.spacing(),
        shape: [nx, ny],
        correlation_lags: c,
        shell_vectors: g.lattice().vectors_by_shell(),
        structure: g.result(blocks)?,
        correlation: correlation_result,
        autocorrelation: series.velocity_autocorrelation(max_lag, blocks)?,
        jackknife,
        mean_square: frame_mean_square.iter().sum::<f64>() / frame_mean_square.len() as f64,
        frame_mean_square,
    })
}

/// The `G(q)/⟨|v|²⟩` curve with the fits drawn over it.
fn structure_curve(
    p: &Units,
    gs: swirl_analysis::ShellResult,
    fits: Vec<(String, Vec<f64>)>,
) -> Curve {
    Curve {
        name: "velocity_structure".into(),
        x_label: format!("q [1/{}]", p.length),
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
            "paper's single-parameter fit: the continuum's G(q)/<|v|²> with the amplitude tied to \
             its <|v|²> (physics §6), no window"
                .into(),
            "windowed fit: A Σ_K |W(q+K)|² S(|q+K|) + N, the continuum seen through the PIV \
             window W and the grid's aliases K, with free amplitude A and floor N; NaN beyond \
             the fitted q_max"
                .into(),
        ],
        log_axes: [true, true],
        predictions: fits,
    }
}

/// G(q), C_vv(r) and the autocorrelation, normalised by `⟨|v|²⟩`, in the data's units; `normalised` is the
/// autocorrelation over its value at 0 with its errors.
fn piv_curves(
    p: &Units,
    m: Measured,
    (paper, windowed): (Option<[Vec<f64>; 3]>, Option<WindowedCurves>),
    normalised: (Vec<f64>, Vec<f64>),
) -> Vec<Curve> {
    let (gs, cs) = (m.structure, m.correlation);
    let (mut g_fits, mut cvv_fits, mut auto_fits) = (Vec::new(), Vec::new(), Vec::new());
    if let Some([g, cvv, auto]) = paper {
        g_fits.push(("paper's single-parameter fit".to_string(), g));
        cvv_fits.push(("continuum at the fit".to_string(), cvv));
        auto_fits.push(("continuum fit".to_string(), auto));
    }
    if let Some((g, c)) = windowed {
        g_fits.push(("windowed fit".to_string(), g));
        cvv_fits.extend(c.map(|c| ("windowed fit".to_string(), c)));
    }
    vec![
        structure_curve(p, gs, g_fits),
        Curve {
            name: "velocity_correlation".into(),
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
            name: "velocity_autocorrelation".into(),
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
                "continuum fit: the normalised continuum autocorrelation at the fitted τ (and \
                 the fitted ξ_T)"
                    .into(),
            ],
            predictions: auto_fits,
            ..Curve::default()
        },
    ]
}
