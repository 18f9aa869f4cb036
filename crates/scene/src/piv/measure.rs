//! The measured curves of a field series: G(q) (each frame normalised by its rms, and over the
//! series' mean square for the windowed fit), C_vv(r) and the autocorrelation, with their block
//! standard errors.

use swirl_analysis::{FieldSeries, GridCorrelation, GridStructure, Units};

use super::schema::PivFit;
use crate::error::SceneError;
use crate::results::{Curve, Observable, PredictedCurve};

/// What a PIV series measures: `G(q)`, `C_vv(r)` and the velocity autocorrelation.
pub(super) struct Measured {
    pub(super) spacing: f64,
    pub(super) grid: [f64; 2],
    /// Grid points `[nx, ny]`.
    pub(super) shape: [usize; 2],
    /// The `C_vv` estimator, for its bins.
    pub(super) correlation_lags: GridCorrelation,
    pub(super) shell_vectors: Vec<Vec<[f64; 2]>>,
    pub(super) structure: swirl_analysis::ShellResult,
    /// `G(q)` over the series' mean square `⟨|v|²⟩` (a ratio of means), which the windowed fit
    /// fits: each frame over its own mean square (`structure`) is a mean of ratios, biased where a
    /// shell holds a visible share of the frame's `|v|²`: on 32 × 32 windowed fields with
    /// `ξ_T = 2` it leaves the lowest shells low and the fitted `ξ_T` 1.8 % low.
    pub(super) series_structure: swirl_analysis::ShellResult,
    pub(super) correlation: swirl_analysis::RadialResult,
    pub(super) autocorrelation: swirl_analysis::TimeCorrelation,
    /// Per block left out: the other blocks' shells' `G` over their mean square (as
    /// `series_structure`) and their autocorrelation.
    pub(super) jackknife: Vec<(Vec<f64>, Vec<f64>)>,
    /// `⟨|v|²⟩` over frames of each frame's mean over its unmasked vectors (length²/time²).
    pub(super) mean_square: f64,
    /// Each frame's mean `|v|²` over its unmasked vectors (length²/time²).
    pub(super) frame_mean_square: Vec<f64>,
}

/// The autocorrelation's longest lag (frames): `fit.max_lag`, else a tenth of the frames, within
/// `1 … frames − 1`.
pub(super) fn max_lag(f: &PivFit, frames: usize) -> usize {
    f.max_lag
        .unwrap_or(frames / 10)
        .clamp(1, frames.saturating_sub(1).max(1))
}

/// Refuses a series of fewer than 4 frames.
pub(super) fn enough_frames(series: &FieldSeries) -> Result<(), SceneError> {
    if series.frames().len() < 4 {
        return Err(SceneError::Analysis(swirl_analysis::Error::NotEnoughData {
            what: "PIV frames (standard errors need two blocks of frames, the \
                   autocorrelation a lag)",
            have: series.frames().len(),
            need: 4,
        }));
    }
    Ok(())
}

/// The curves of `series` with their errors from `blocks` blocks of frames.
pub(super) fn measure(
    series: &FieldSeries,
    f: &PivFit,
    blocks: usize,
) -> Result<Measured, SceneError> {
    enough_frames(series)?;
    let first = &series.frames()[0];
    let spacing = first.spacing()[0].max(first.spacing()[1]);
    let blocks = blocks.min(series.frames().len());
    let q_max = std::f64::consts::PI / spacing;
    let (mut g, mut raw) = (
        GridStructure::new(first, q_max, true)?,
        GridStructure::new(first, q_max, false)?,
    );
    let (nx, ny) = first.shape();
    let r_max = 0.5 * (nx.min(ny) as f64) * spacing;
    let mut c = GridCorrelation::new(first, r_max, spacing)?;
    for frame in series.frames() {
        g.accumulate(frame)?;
        raw.accumulate(frame)?;
        c.accumulate(frame)?;
    }
    let max_lag = max_lag(f, series.frames().len());
    let frame_mean_square: Vec<f64> = series.frames().iter().map(|f| f.mean_square()).collect();
    let mean_square = frame_mean_square.iter().sum::<f64>() / frame_mean_square.len() as f64;
    let correlation_result = c.result(blocks)?;
    let rows: Vec<Vec<f64>> = frame_mean_square.iter().map(|&x| vec![x]).collect();
    let jackknife = raw
        .leave_one_block_out(blocks)?
        .into_iter()
        .zip(swirl_analysis::leave_one_block_out_means(&rows, blocks)?)
        .map(|(g, ms)| g.iter().map(|x| x / ms[0]).collect())
        .zip(series.autocorrelation_leave_one_block_out(max_lag, blocks)?)
        .collect();
    let mut series_structure = raw.result(blocks)?;
    for x in series_structure
        .mean
        .iter_mut()
        .chain(&mut series_structure.standard_error)
    {
        *x /= mean_square;
    }
    Ok(Measured {
        spacing,
        grid: first.spacing(),
        shape: [nx, ny],
        correlation_lags: c,
        shell_vectors: g.lattice().vectors_by_shell(),
        structure: g.result(blocks)?,
        correlation: correlation_result,
        autocorrelation: series.velocity_autocorrelation(max_lag, blocks)?,
        series_structure,
        jackknife,
        mean_square,
        frame_mean_square,
    })
}

/// The `G(q)/⟨|v|²⟩` curve with the fits drawn over it.
pub(super) fn structure_curve(
    p: &Units,
    gs: swirl_analysis::ShellResult,
    fits: Vec<PredictedCurve>,
) -> Curve {
    Curve {
        name: Observable::VelocityStructure.into(),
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

/// The normalised autocorrelation and its standard errors, computed once per run.
pub(super) type Normalised<'a> = (&'a [f64], &'a [f64]);

/// The autocorrelation over its value at 0, with its standard errors scaled alike (floored at
/// 1e-12 so a zero error does not divide).
pub(super) fn normalised_autocorrelation(
    auto: &swirl_analysis::TimeCorrelation,
) -> (Vec<f64>, Vec<f64>) {
    let c0 = auto.value[0];
    let sigma = auto
        .standard_error
        .iter()
        .map(|s| (s / c0).max(1e-12))
        .collect();
    (auto.normalised(), sigma)
}
