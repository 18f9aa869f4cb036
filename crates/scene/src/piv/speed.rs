//! The speeds and trajectories of a PIV series (paper Fig. 4E, 4G and the SI's F_s): the mean
//! speed of each frame over time; the distribution of `s = |v|/⟨|v|⟩` (each frame's speeds over
//! its own mean speed) with a band of one standard error from blocks of consecutive frames; and
//! `F_s(q, t)` of tracers carried by the field ([`swirl_analysis::tracer_self_intermediate`]).

use swirl_analysis::{FieldSeries, Units, block_mean_se};

use crate::error::SceneError;
use crate::results::{Curve, Observable};

/// Bins of the speed distribution over `0 ≤ s < S_MAX`.
const BINS: usize = 40;
const S_MAX: f64 = 4.0;

/// `⟨|v|⟩` per frame over its unmasked vectors (length/time), or an error naming the frame when
/// it has none that move.
fn mean_speeds(series: &FieldSeries) -> Result<Vec<f64>, SceneError> {
    series
        .frames()
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let (sum, n) = (0..f.velocity().len())
                .filter(|&i| f.is_valid(i))
                .fold((0.0, 0usize), |(s, n), i| {
                    (s + f.velocity()[i].norm(), n + 1)
                });
            if n == 0 || sum <= 0.0 {
                let what = match n {
                    0 => "every vector is masked: no mean speed",
                    _ => "no vector moves: no mean speed to divide the speeds by",
                };
                return Err(SceneError::Trajectory {
                    file: "the PIV series".into(),
                    frame: k,
                    what: what.into(),
                });
            }
            Ok(sum / n as f64)
        })
        .collect()
}

/// The mean speed over time and the speed distribution, in `units`, with `blocks` blocks.
pub(crate) fn speed_curves(
    series: &FieldSeries,
    units: &Units,
    blocks: usize,
) -> Result<[Curve; 2], SceneError> {
    let means = mean_speeds(series)?;
    let dt = series.frame_interval();
    let width = S_MAX / BINS as f64;
    // Per frame: the density of s in each bin.
    let per_frame: Vec<Vec<f64>> = series
        .frames()
        .iter()
        .zip(&means)
        .map(|(f, m)| {
            let mut counts = vec![0.0; BINS];
            let mut n = 0usize;
            for (_, v) in f
                .velocity()
                .iter()
                .enumerate()
                .filter(|(i, _)| f.is_valid(*i))
            {
                n += 1;
                if let Some(c) = counts.get_mut((v.norm() / m / width) as usize) {
                    *c += 1.0;
                }
            }
            counts.iter().map(|c| c / (n as f64 * width)).collect()
        })
        .collect();
    let (mut density, mut se) = (Vec::with_capacity(BINS), Vec::with_capacity(BINS));
    for b in 0..BINS {
        let series: Vec<f64> = per_frame.iter().map(|d| d[b]).collect();
        let (m, e) = block_mean_se(&series, blocks.min(series.len()))?;
        density.push(m);
        se.push(e);
    }
    let (l, t) = (&units.length, &units.time);
    let speed = Curve {
        name: "mean_speed".into(),
        x_label: format!("t [{t}]"),
        y_label: format!("<|v|> [{l}/{t}]"),
        x: (0..means.len()).map(|k| k as f64 * dt).collect(),
        y: means,
        se: vec![0.0; series.frames().len()],
        notes: vec![
            "<|v|>: the mean speed of each frame over its unmasked vectors; t: the frame's time \
             from the first; standard_error: none (one frame's spatial mean)"
                .into(),
        ],
        ..Curve::default()
    };
    let distribution = Curve {
        name: Observable::SpeedDistribution.into(),
        x_label: "|v|/<|v|>".into(),
        y_label: "P(|v|/<|v|>)".into(),
        x: (0..BINS).map(|b| (b as f64 + 0.5) * width).collect(),
        y: density,
        se,
        notes: vec![
            "P(|v|/<|v|>): the density of each frame's speeds over that frame's mean speed, in bins \
             of 0.1 centred at |v|/<|v|>, averaged over frames"
                .into(),
            "standard_error: the band over frames, from blocks of consecutive frames".into(),
        ],
        ..Curve::default()
    };
    Ok([speed, distribution])
}

/// `F_s(q, t)` of tracers advected through the field, `q = 2π/a` (`a` the cell size, or the
/// grid spacing), lags to half the series (or while tracers remain), origins every `T/24`
/// frames, and its `τ_α`.
pub(crate) fn tracer_curve(
    series: &FieldSeries,
    units: &Units,
    (a, blocks): (f64, usize),
) -> Result<(Curve, f64, swirl_analysis::Relaxation), SceneError> {
    let t = series.frames().len();
    let settings = swirl_analysis::TracerSettings {
        stride: (t / 24).max(1),
        max_lag: (t / 2).max(1),
        substeps: 2,
        blocks,
    };
    let q = std::f64::consts::TAU / a;
    let fs = swirl_analysis::tracer_self_intermediate(series, q, settings)?;
    let relaxation = swirl_analysis::relaxation_time(&fs);
    let curve = Curve {
        name: Observable::SelfIntermediateScattering.into(),
        x_label: format!("t [{}]", units.time),
        y_label: "F_s(q, t)".into(),
        notes: vec![
            format!(
                "F_s(q, t) = <cos q·Δr> of tracers started at every grid point every {} frames \
                 and carried by the field (bilinear in space, linear in time, midpoint rule with \
                 2 steps per frame), over 16 directions of q, q = 2π/{a} = {q:.5} 1/{}; a tracer \
                 that would leave the field or meet a masked vector stops and no longer counts",
                settings.stride, units.length
            ),
            "standard_error: from blocks of consecutive time origins".into(),
        ],
        x: fs.lag,
        y: fs.value,
        se: fs.standard_error,
        log_axes: [true, false],
        ..Curve::default()
    };
    Ok((curve, q, relaxation))
}
