//! The blocks of frames behind every standard error and jackknife interval of a PIV scene: as
//! the scene gives them, or from the data, each block at least [`BLOCK_SPAN`] correlation times
//! long (the longer of the whole field's and its slowest resolved modes',
//! [`FieldSeries::slowest_mode_autocorrelation`]) and at least the autocorrelation's longest
//! lag, so that blocks are nearly independent samples. In active elastic dynamics the field's
//! own time is its fast modes' (3 frames where τ = 15 frames) while the slow modes that set
//! `ξ_T` and `τ` persist over `τ`: blocks from the field's time alone held τ in 32 of 40
//! intervals at 100 frames (`tests/piv_dynamics.rs`), from the slowest modes' in 39. Measured on
//! windowed fields correlated over 15 frames (`tests/piv_window.rs`): ξ_T in 38 and v0 in 38 of
//! 40 nominal 95 % intervals at 300 frames; before the slowest modes were counted, 39 and 38,
//! and at 100 frames (two blocks, said too short) 39 and 36, at 1000 (10 blocks) 75 and 75 of 80.

use serde::Serialize;
use swirl_analysis::{FieldSeries, IntegratedTime};

use super::schema::PivFit;
use crate::error::SceneError;

/// Correlation times a block spans at least (the field's, `τ_f/2` of [`IntegratedTime`]).
pub const BLOCK_SPAN: f64 = 3.0;
/// The fewest blocks a jackknife interval can be made with (Student's t with 1 degree of
/// freedom); a series that holds fewer blocks of [`BLOCK_SPAN`] is said to be too short.
pub const MIN_BLOCKS: usize = 2;
/// The most blocks chosen from the data: more change an interval little (the SE's own relative
/// error is `1/√(2(B − 1))`, 11 % at 40) and cost a refit each.
pub const MAX_BLOCKS: usize = 40;

/// How a series was cut into blocks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BlockChoice {
    /// Blocks of consecutive frames.
    pub blocks: usize,
    /// Frames per block, `⌈frames/blocks⌉`.
    pub frames_per_block: usize,
    /// The field's correlation time `τ_f/2` (frames; [`IntegratedTime`] of its normalised
    /// velocity autocorrelation), when it was measured (blocks from the data).
    pub correlation_time: Option<f64>,
    /// The correlation time of the field's slowest resolved modes (frames; [`IntegratedTime`]
    /// of [`FieldSeries::slowest_mode_autocorrelation`]), when it was measured: the blocks span
    /// [`BLOCK_SPAN`] of the longer of it and `correlation_time`. In active elastic dynamics
    /// the fast modes set the field's time and the slow ones persist over `τ`.
    pub slowest_mode_time: Option<f64>,
    /// Whether the scene gave the blocks (`fit.blocks`, `--blocks`) rather than the data.
    pub given: bool,
    /// Why the intervals cannot be trusted, when they cannot: the series is too short for
    /// [`MIN_BLOCKS`] blocks of [`BLOCK_SPAN`] correlation times, or its correlation does not
    /// decay within it. `None` when they can.
    pub too_short: Option<String>,
}

/// The blocks of `series` for the fit `f` with the autocorrelation's longest lag `max_lag`
/// (frames).
pub(super) fn choose_blocks(
    series: &FieldSeries,
    f: &PivFit,
    max_lag: usize,
) -> Result<BlockChoice, SceneError> {
    let frames = series.frames().len();
    let per_block = |b: usize| frames.div_ceil(b);
    if let Some(b) = f.blocks {
        let b = b.min(frames);
        return Ok(BlockChoice {
            blocks: b,
            frames_per_block: per_block(b),
            correlation_time: None,
            slowest_mode_time: None,
            given: true,
            too_short: None,
        });
    }
    // The field's autocorrelation, and its slowest modes', over three quarters of the series,
    // so that Sokal's window (five integrated times) closes on a series of about seven
    // correlation times (its blocks of origins are for its own errors, which are not used).
    let lags = (3 * frames / 4).saturating_sub(1).max(1);
    let auto = series.velocity_autocorrelation(lags, 8.min(frames))?;
    let time = IntegratedTime::of(&auto.normalised())?;
    let slow = IntegratedTime::of(&series.slowest_mode_autocorrelation(lags)?)?;
    let (t_c, t_s) = (time.correlation_time(), slow.correlation_time());
    let t = t_c.max(t_s);
    let length = (BLOCK_SPAN * t).max(max_lag as f64).ceil().max(1.0);
    let fit = ((frames as f64 / length).floor() as usize).min(MAX_BLOCKS);
    let unconverged = [(&time, "field's velocity"), (&slow, "slowest modes'")]
        .into_iter()
        .find(|(x, _)| !x.converged);
    let too_short = if let Some((x, what)) = unconverged {
        Some(format!(
            "the {what} autocorrelation has not decayed within {} of the {frames} frames \
             (Sokal's window of {} integrated times does not close: τ_f ≥ {:.3} frames), so no \
             block length can be trusted; blocks from that lower bound",
            x.window,
            IntegratedTime::WINDOW,
            x.time
        ))
    } else if fit < MIN_BLOCKS {
        Some(format!(
            "{frames} frames hold {fit} block(s) of {BLOCK_SPAN} correlation times (t_c = \
             {t:.3} frames, the longer of the field's {t_c:.3} and its slowest modes' {t_s:.3}) \
             and the longest lag ({max_lag} frames); an honest interval needs {MIN_BLOCKS}: the \
             intervals come from {MIN_BLOCKS} shorter blocks and are too narrow. Record longer"
        ))
    } else {
        None
    };
    let blocks = fit.max(MIN_BLOCKS).min(frames);
    Ok(BlockChoice {
        blocks,
        frames_per_block: per_block(blocks),
        correlation_time: Some(t_c),
        slowest_mode_time: Some(t_s),
        given: false,
        too_short,
    })
}
