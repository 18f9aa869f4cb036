//! Time correlations over all lags at once, by FFT over time (rustfft): the velocity
//! autocorrelation, the mean square displacement and the self-intermediate scattering function
//! on unwrapped positions, and `τ_α`.

use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;
use swirl_geometry::{Domain, PeriodicBox, Vec2};

use crate::Error;

/// `r[l] = Σ_{t=0}^{T−1−l} x(t+l) x̄(t)` for `l = 0 … max_lag`, added into `out`: zero-padded
/// FFT to length `≥ T + max_lag`, `|X|²`, inverse FFT (cost O(T log T)).
fn add_correlation(
    planner: &mut FftPlanner<f64>,
    x: &[Complex64],
    max_lag: usize,
    out: &mut [f64],
) {
    let len = (x.len() + max_lag).next_power_of_two();
    let mut buf = vec![Complex64::new(0.0, 0.0); len];
    buf[..x.len()].copy_from_slice(x);
    planner.plan_fft_forward(len).process(&mut buf);
    for z in &mut buf {
        *z = Complex64::new(z.norm_sqr(), 0.0);
    }
    planner.plan_fft_inverse(len).process(&mut buf);
    let inv = 1.0 / len as f64;
    for (o, z) in out.iter_mut().zip(&buf[..=max_lag]) {
        *o += z.re * inv;
    }
}

/// Result of a time correlation: lag times (time units), values, standard errors over cells.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeCorrelation {
    /// Lag times `l · dt`.
    pub lag: Vec<f64>,
    /// The correlation.
    pub value: Vec<f64>,
    /// Standard error from the scatter over cells (cells taken as independent).
    pub standard_error: Vec<f64>,
}

impl TimeCorrelation {
    /// Divided by its lag-0 value (`⟨v(t)·v(0)⟩/⟨|v|²⟩`).
    pub fn normalised(&self) -> Vec<f64> {
        let c0 = self.value[0];
        self.value.iter().map(|v| v / c0).collect()
    }
}

/// Per-cell correlations (already divided by the number of time origins) → mean and SE.
fn mean_over_cells(per_cell: &[Vec<f64>], dt: f64) -> TimeCorrelation {
    let n = per_cell.len() as f64;
    let lags = per_cell[0].len();
    let mut value = vec![0.0; lags];
    let mut se = vec![0.0; lags];
    for l in 0..lags {
        let m = per_cell.iter().map(|c| c[l]).sum::<f64>() / n;
        let var = per_cell.iter().map(|c| (c[l] - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
        value[l] = m;
        se[l] = (var / n).sqrt();
    }
    TimeCorrelation {
        lag: (0..lags).map(|l| l as f64 * dt).collect(),
        value,
        standard_error: se,
    }
}

fn check_frame(what: &'static str, expected: usize, frame: &[Vec2]) -> Result<(), Error> {
    if frame.len() != expected {
        return Err(Error::LengthMismatch {
            what,
            expected,
            got: frame.len(),
        });
    }
    if let Some(i) = frame
        .iter()
        .position(|v| !(v.x.is_finite() && v.y.is_finite()))
    {
        return Err(Error::NonFinite { what, index: i });
    }
    Ok(())
}

/// Velocity autocorrelation `⟨v_i(t0 + t)·v_i(t0)⟩` averaged over cells and all time origins, for
/// every lag up to `max_lag` frames. Keeps the velocity series (16 bytes per cell and frame).
#[derive(Debug, Clone, Default)]
pub struct VelocityAutocorrelation {
    frames: Vec<Vec<Vec2>>,
}

impl VelocityAutocorrelation {
    /// An empty accumulator.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds the velocities of one frame (all frames equally spaced in time).
    fn add(&mut self, velocities: &[Vec2]) -> Result<(), Error> {
        let n = self.frames.first().map_or(velocities.len(), Vec::len);
        if n == 0 {
            return Err(Error::NotEnoughData {
                what: "cells",
                have: 0,
                need: 1,
            });
        }
        check_frame("velocities", n, velocities)?;
        self.frames.push(velocities.to_vec());
        Ok(())
    }

    /// The correlation for lags `0 … max_lag` (frames `dt` apart), `max_lag < frames`.
    pub fn result(&self, max_lag: usize, dt: f64) -> Result<TimeCorrelation, Error> {
        let t = self.frames.len();
        if t <= max_lag {
            return Err(Error::NotEnoughData {
                what: "frames for the lags asked",
                have: t,
                need: max_lag + 1,
            });
        }
        let n = self.frames[0].len();
        let mut planner = FftPlanner::new();
        let per_cell: Vec<Vec<f64>> = (0..n)
            .map(|j| {
                let mut c = vec![0.0; max_lag + 1];
                for comp in 0..2 {
                    let x: Vec<Complex64> = self
                        .frames
                        .iter()
                        .map(|f| Complex64::new(f[j][comp], 0.0))
                        .collect();
                    add_correlation(&mut planner, &x, max_lag, &mut c);
                }
                for (l, v) in c.iter_mut().enumerate() {
                    *v /= (t - l) as f64;
                }
                c
            })
            .collect();
        Ok(mean_over_cells(&per_cell, dt))
    }
}

/// Unwrapped trajectories for the mean square displacement and the self-intermediate scattering
/// function. Positions may come folded into a periodic box: each step is taken as the minimum
/// image of the change since the previous frame (valid while no cell moves more than half a box
/// between frames), so a cell crossing the box is followed correctly.
#[derive(Debug, Clone)]
pub struct Displacements {
    domain: Option<PeriodicBox>,
    last: Vec<Vec2>,
    unwrapped: Vec<Vec<Vec2>>,
}

impl Displacements {
    /// For positions in `domain` (`None`: the open plane, positions used as they are).
    pub fn new(domain: Option<PeriodicBox>) -> Self {
        Self {
            domain,
            last: Vec::new(),
            unwrapped: Vec::new(),
        }
    }

    /// Adds one frame of positions (wrapped or not).
    fn add(&mut self, positions: &[Vec2]) -> Result<(), Error> {
        if self.unwrapped.is_empty() {
            if positions.is_empty() {
                return Err(Error::NotEnoughData {
                    what: "cells",
                    have: 0,
                    need: 1,
                });
            }
            check_frame("positions", positions.len(), positions)?;
            self.last = positions.to_vec();
            self.unwrapped.push(positions.to_vec());
            return Ok(());
        }
        check_frame("positions", self.last.len(), positions)?;
        let next: Vec<Vec2> = self
            .unwrapped
            .last()
            .expect("one frame")
            .iter()
            .zip(self.last.iter().zip(positions))
            .map(|(u, (a, b))| match &self.domain {
                Some(d) => u + d.displacement(*a, *b),
                None => u + (b - a),
            })
            .collect();
        self.last = positions.to_vec();
        self.unwrapped.push(next);
        Ok(())
    }

    /// The unwrapped trajectory (frame-major).
    pub fn unwrapped(&self) -> &[Vec<Vec2>] {
        &self.unwrapped
    }

    fn check_lags(&self, max_lag: usize) -> Result<usize, Error> {
        let t = self.unwrapped.len();
        if t <= max_lag {
            return Err(Error::NotEnoughData {
                what: "frames for the lags asked",
                have: t,
                need: max_lag + 1,
            });
        }
        Ok(t)
    }

    /// Mean square displacement `⟨|r(t0 + t) − r(t0)|²⟩` over cells and time origins, lags
    /// `0 … max_lag`: `Σ_t (|r(t+l)|² + |r(t)|²) − 2 Σ_t r(t+l)·r(t)` with the cross term by FFT.
    pub fn mean_square_displacement(
        &self,
        max_lag: usize,
        dt: f64,
    ) -> Result<TimeCorrelation, Error> {
        let t = self.check_lags(max_lag)?;
        let n = self.unwrapped[0].len();
        let mut planner = FftPlanner::new();
        let per_cell: Vec<Vec<f64>> = (0..n)
            .map(|j| {
                // Relative to the first frame, so large absolute coordinates cost no precision.
                let r0 = self.unwrapped[0][j];
                let r: Vec<Vec2> = self.unwrapped.iter().map(|f| f[j] - r0).collect();
                let sq: Vec<f64> = r.iter().map(|v| v.norm_squared()).collect();
                let mut prefix = vec![0.0; t + 1];
                for k in 0..t {
                    prefix[k + 1] = prefix[k] + sq[k];
                }
                let mut cross = vec![0.0; max_lag + 1];
                for comp in 0..2 {
                    let x: Vec<Complex64> =
                        r.iter().map(|v| Complex64::new(v[comp], 0.0)).collect();
                    add_correlation(&mut planner, &x, max_lag, &mut cross);
                }
                (0..=max_lag)
                    .map(|l| {
                        // Σ_{t<T−l} |r(t+l)|² + |r(t)|².
                        let s = (prefix[t] - prefix[l]) + prefix[t - l];
                        ((s - 2.0 * cross[l]) / (t - l) as f64).max(0.0)
                    })
                    .collect()
            })
            .collect();
        Ok(mean_over_cells(&per_cell, dt))
    }

    /// Self-intermediate scattering `F_s(q, t) = ⟨N⁻¹ Σ_j e^{iq·(r_j(t0+t) − r_j(t0))}⟩` averaged
    /// over time origins and over the given wave vectors (those of one shell, or a set of
    /// directions of the same |q|); real part, lags `0 … max_lag`.
    pub fn self_intermediate_scattering(
        &self,
        q: &[Vec2],
        max_lag: usize,
        dt: f64,
    ) -> Result<TimeCorrelation, Error> {
        let t = self.check_lags(max_lag)?;
        if q.is_empty() {
            return Err(Error::NotEnoughData {
                what: "wave vectors",
                have: 0,
                need: 1,
            });
        }
        let n = self.unwrapped[0].len();
        let mut planner = FftPlanner::new();
        let per_cell: Vec<Vec<f64>> = (0..n)
            .map(|j| {
                let mut c = vec![0.0; max_lag + 1];
                for k in q {
                    let x: Vec<Complex64> = self
                        .unwrapped
                        .iter()
                        .map(|f| {
                            let (s, co) = k.dot(&(f[j] - self.unwrapped[0][j])).sin_cos();
                            Complex64::new(co, s)
                        })
                        .collect();
                    add_correlation(&mut planner, &x, max_lag, &mut c);
                }
                for (l, v) in c.iter_mut().enumerate() {
                    *v /= ((t - l) * q.len()) as f64;
                }
                c
            })
            .collect();
        Ok(mean_over_cells(&per_cell, dt))
    }
}

/// `n` wave vectors of modulus `q` at equally spaced angles in `[0, π)` (F_s is even in q), for
/// systems without a periodic box.
pub fn isotropic_wave_vectors(q: f64, n: usize) -> Vec<Vec2> {
    (0..n)
        .map(|a| {
            let th = std::f64::consts::PI * a as f64 / n as f64;
            Vec2::new(q * th.cos(), q * th.sin())
        })
        .collect()
}

/// The structural relaxation time from `F_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Relaxation {
    /// `τ_α`: the first lag time at which `F_s < 0.5`.
    Reached(f64),
    /// `F_s` never fell below 0.5: `τ_α ≥` this (the longest lag computed).
    AtLeast(f64),
}

/// `τ_α` = first lag with `F_s < 0.5`, or "≥ the longest lag" if it is never reached.
pub fn relaxation_time(fs: &TimeCorrelation) -> Relaxation {
    match fs.value.iter().position(|&f| f < 0.5) {
        Some(l) => Relaxation::Reached(fs.lag[l]),
        None => Relaxation::AtLeast(*fs.lag.last().unwrap_or(&0.0)),
    }
}

impl crate::TrajectoryObservable for VelocityAutocorrelation {
    fn accumulate(&mut self, snapshot: &crate::Snapshot<'_>) -> Result<(), Error> {
        crate::snapshot::refuse_ids(snapshot)?;
        self.add(snapshot.velocities)
    }
}

impl crate::TrajectoryObservable for Displacements {
    fn accumulate(&mut self, snapshot: &crate::Snapshot<'_>) -> Result<(), Error> {
        crate::snapshot::refuse_ids(snapshot)?;
        self.add(snapshot.positions)
    }
}
