//! Trajectories from a PIV series (the paper's SI): tracers start at every grid point with a
//! vector, at time origins `stride` frames apart, and move with the field interpolated
//! bilinearly in space and linearly in time (midpoint rule, `substeps` per frame). A tracer
//! stops when it would leave the grid or meet a masked vector (at a step's evaluation or at a
//! frame), and then no longer counts;
//! `F_s(q, t) = ⟨cos q·Δr⟩` is averaged over 16 directions of `q`, the tracers still moving at
//! lag `t` and the origins, with standard errors from blocks of consecutive origins. The curve
//! ends early at the first lag where fewer than two blocks of origins still hold a tracer.

use swirl_geometry::Vec2;

use crate::{Error, FieldSeries, TimeCorrelation, VelocityField, isotropic_wave_vectors};

/// How tracers are started and followed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TracerSettings {
    /// Frames between time origins (≥ 1).
    pub stride: usize,
    /// Largest lag, in frames (≥ 1, below the number of frames).
    pub max_lag: usize,
    /// Midpoint steps per frame interval (≥ 1).
    pub substeps: usize,
    /// Blocks of consecutive origins for the standard errors (≥ 2).
    pub blocks: usize,
}

/// The field's velocity at `p` (length) in `frame`, bilinear between the four grid points
/// around it; `None` outside the grid or next to a masked vector.
fn at(frame: &VelocityField, p: Vec2) -> Option<Vec2> {
    let (nx, ny) = frame.shape();
    let [dx, dy] = frame.spacing();
    let o = frame.origin();
    let (gx, gy) = ((p.x - o.x) / dx, (p.y - o.y) / dy);
    let (i, j) = (gx.floor(), gy.floor());
    if !(i >= 0.0 && j >= 0.0 && (i as usize) < nx - 1 && (j as usize) < ny - 1) {
        return None;
    }
    let (i, j, fx, fy) = (i as usize, j as usize, gx - i, gy - j);
    let k = j * nx + i;
    let corners = [k, k + 1, k + nx, k + nx + 1];
    if corners.iter().any(|&c| !frame.is_valid(c)) {
        return None;
    }
    // Bilinear weights of four grid values (no crate: four products).
    let v = frame.velocity();
    Some(
        v[k] * ((1.0 - fx) * (1.0 - fy))
            + v[k + 1] * (fx * (1.0 - fy))
            + v[k + nx] * ((1.0 - fx) * fy)
            + v[k + nx + 1] * (fx * fy),
    )
}

/// The velocity at `p`, a fraction `s ∈ [0, 1]` of the way from frame `k` to `k + 1`.
fn between(series: &FieldSeries, k: usize, s: f64, p: Vec2) -> Option<Vec2> {
    let f = series.frames();
    let a = at(&f[k], p)?;
    if s == 0.0 {
        return Some(a);
    }
    Some(a * (1.0 - s) + at(&f[k + 1], p)? * s)
}

/// Moves a tracer from `p` over frame interval `k → k + 1`, or `None` if it stops.
fn advance(series: &FieldSeries, k: usize, substeps: usize, mut p: Vec2) -> Option<Vec2> {
    let h = series.frame_interval() / substeps as f64;
    for m in 0..substeps {
        let s = m as f64 / substeps as f64;
        let v1 = between(series, k, s, p)?;
        let mid = p + v1 * (0.5 * h);
        let v2 = between(series, k, s + 0.5 / substeps as f64, mid)?;
        p += v2 * h;
    }
    Some(p)
}

/// `F_s(q, t)` of tracers carried by the field (see the module), lags `0 … max_lag` frames.
pub fn tracer_self_intermediate(
    series: &FieldSeries,
    q: f64,
    s: TracerSettings,
) -> Result<TimeCorrelation, Error> {
    let t = series.frames().len();
    if !(q.is_finite() && q > 0.0) {
        return Err(Error::InvalidParameter {
            name: "tracer F_s wave number",
            value: q,
            expected: "finite and positive",
        });
    }
    if s.stride == 0 || s.substeps == 0 || s.max_lag == 0 || s.max_lag >= t || s.blocks < 2 {
        return Err(Error::NotEnoughData {
            what: "frames for tracers (stride, substeps ≥ 1, 1 ≤ max_lag < frames, blocks ≥ 2)",
            have: t,
            need: s.max_lag + 1,
        });
    }
    let lags = s.max_lag + 1;
    let origins: Vec<usize> = (0..t - 1).step_by(s.stride).collect();
    let qs = isotropic_wave_vectors(q, 16);
    // Per origin: Σ_tracers ⟨cos q·Δr⟩ and the count, at each lag.
    let per_origin: Vec<(Vec<f64>, Vec<f64>)> = origins
        .iter()
        .map(|&o| {
            let (mut sum, mut n) = (vec![0.0; lags], vec![0.0; lags]);
            let start = &series.frames()[o];
            for (k, r0) in start.positions().into_iter().enumerate() {
                if !start.is_valid(k) {
                    continue;
                }
                let mut p = Some(r0);
                for l in 0..lags.min(t - o) {
                    // Counted at lag l only while its position there is inside the field.
                    let Some(r) = p.filter(|&r| at(&series.frames()[o + l], r).is_some()) else {
                        break;
                    };
                    let d = r - r0;
                    sum[l] += qs.iter().map(|q| q.dot(&d).cos()).sum::<f64>() / qs.len() as f64;
                    n[l] += 1.0;
                    p = (o + l + 1 < t)
                        .then(|| advance(series, o + l, s.substeps, r))
                        .flatten();
                }
            }
            (sum, n)
        })
        .collect();
    let mut fs = origin_blocks(&per_origin, lags, s.blocks, series.frame_interval())?;
    fs.cells = series.frames()[0].valid_count();
    Ok(fs)
}

/// The mean over (tracer, origin) pairs at each lag and its block standard error
/// ([`crate::field::ratio_block_mean`] over blocks of consecutive origins); the curve ends at
/// the first lag where fewer than two blocks still hold tracers.
fn origin_blocks(
    per_origin: &[(Vec<f64>, Vec<f64>)],
    lags: usize,
    blocks: usize,
    dt: f64,
) -> Result<TimeCorrelation, Error> {
    let width = per_origin.len().div_ceil(blocks).max(1);
    let groups: Vec<&[(Vec<f64>, Vec<f64>)]> = per_origin.chunks(width).collect();
    let (mut value, mut se, mut used) = (Vec::new(), Vec::new(), Vec::new());
    for l in 0..lags {
        let per_block = groups.iter().map(|g| {
            g.iter()
                .fold((0.0, 0.0), |(s, n), (a, b)| (s + a[l], n + b[l]))
        });
        let Some((m, e, k)) = crate::field::ratio_block_mean(per_block) else {
            if l >= 2 {
                break;
            }
            return Err(Error::NotEnoughData {
                what: "blocks of origins with tracers still in the field after one frame",
                have: groups
                    .iter()
                    .filter(|g| g.iter().any(|(_, n)| n[l] > 0.0))
                    .count(),
                need: 2,
            });
        };
        value.push(m);
        se.push(e);
        used.push(k);
    }
    Ok(TimeCorrelation {
        lag: (0..value.len()).map(|l| l as f64 * dt).collect(),
        origins: vec![per_origin.len(); value.len()],
        value,
        standard_error: se,
        blocks: used,
        cells: 0,
    })
}
