//! Calibration of the windowed fits by a matched simulation (indirect inference, physics §6).
//!
//! A series' windowed fits `θ_obs = (ξ_T, τ, v0)` carry the continuum's own error at the `q`
//! that PIV resolves and the grid's and windows' leftovers. A simulation given inputs `θ_in`
//! and seen through the series' grid, windows and frame interval, then fitted exactly as the
//! series, finds `θ_sim`; the simulation's bias `θ_sim/θ_in` corrects the series:
//!
//! `θ_cal = θ_in · (θ_obs/θ_sim)^(1/p)`,
//!
//! where `p = Δ ln ξ_sim / Δ ln ξ_in` is the ξ_T fit's log-log slope through the last two
//! rounds (1 with one round, so that the first correction is the plain ratio; held within
//! [`SLOPE_BOUNDS`]), and `p = 1` for τ and v0 ([`slopes`]). `θ_cal` is also the next round's input (a secant step on
//! `ln θ_sim(ln θ_in) = ln θ_obs`), until `θ_sim` agrees with `θ_obs` within the simulation's
//! own standard error. The interval of `θ_cal` joins the series' log half-widths and the
//! simulation's in quadrature, both carried through the slope (a larger `θ_sim` lowers
//! `θ_cal`, so the simulation's upper half-width widens the lower one):
//!
//! `lo = θ_cal exp(−√(a_lo² + b_hi²)/p)`, `hi = θ_cal exp(√(a_hi² + b_lo²)/p)`,
//! `a_lo = ln(θ_obs/lo_obs)`, `b_hi = ln(hi_sim/θ_sim)`, …, and
//! `SE = θ_cal √((SE_obs/θ_obs)² + (SE_sim/θ_sim)²)/p`.

use serde::Serialize;

use super::results::Estimate;

/// The three windowed quantities the calibration corrects, in the series' units: the
/// transverse correlation length `ξ_T = √(μτ/ζ)` (length), the persistence time `τ` (time) and
/// the self-propulsion speed `v0` (length/time).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Windowed<T> {
    /// `ξ_T` (length).
    pub xi_transverse: T,
    /// `τ` (time).
    pub persistence_time: T,
    /// `v0` (length/time).
    pub speed: T,
}

impl<T: Copy> Windowed<T> {
    /// `[ξ_T, τ, v0]`.
    pub fn to_array(self) -> [T; 3] {
        [self.xi_transverse, self.persistence_time, self.speed]
    }

    /// From `[ξ_T, τ, v0]`.
    pub fn from_array([xi_transverse, persistence_time, speed]: [T; 3]) -> Self {
        Self {
            xi_transverse,
            persistence_time,
            speed,
        }
    }

    /// Each quantity with its counterpart in `other` through `f`.
    fn zip<U: Copy, V>(self, other: Windowed<U>, f: impl Fn(T, U) -> V) -> Windowed<V> {
        let ([a, b, c], [x, y, z]) = (self.to_array(), other.to_array());
        Windowed {
            xi_transverse: f(a, x),
            persistence_time: f(b, y),
            speed: f(c, z),
        }
    }
}

impl Windowed<f64> {
    /// The simulation inputs as the matched scene takes them: `μ/ζ = ξ_T²/τ` (length²/time).
    pub fn shear_over_friction(&self) -> f64 {
        self.xi_transverse * self.xi_transverse / self.persistence_time
    }
}

/// One matched simulation: what it was given and what the series' fits found in its PIV view.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CalibrationRound {
    /// Its inputs `θ_in` (`ξ_T = √(μτ/ζ)` from its packing's `μ/ζ`).
    pub inputs: Windowed<f64>,
    /// The series' windowed fits of its PIV view, `θ_sim`.
    pub fitted: Windowed<Estimate>,
}

impl CalibrationRound {
    /// Whether every `θ_sim` lies within one of its own standard errors of `θ_obs`: the
    /// simulation reproduces the series as closely as it can tell.
    pub fn reproduces(&self, observed: &Windowed<Estimate>) -> bool {
        let close = observed.zip(self.fitted, |o, s| {
            (s.value - o.value).abs() <= s.standard_error
        });
        close.to_array().iter().all(|&c| c)
    }
}

/// The range ξ_T's slope `p` is held in: a fit that barely follows its input (or follows it
/// more than threefold) is read as noise, not as a slope.
pub const SLOPE_BOUNDS: [f64; 2] = [1.0 / 3.0, 3.0];

/// The log-log slopes `p`: for ξ_T, `Δ ln ξ_sim / Δ ln ξ_in` through the last two rounds,
/// within [`SLOPE_BOUNDS`] (1 with fewer rounds, or where the two inputs differ by under 1 %);
/// for τ and v0, 1. At a given ξ_T the fitted v0 scales with the input's (velocities are linear
/// in v0 in an elastic sheet) and τ's fit follows its input's time scale, but both move with
/// ξ_T (the windowed amplitude and the relaxation rates `μq²/ζ` depend on it): a slope through
/// two rounds that changed ξ_T too would be ξ_T's effect, not theirs.
pub fn slopes(rounds: &[CalibrationRound]) -> Windowed<f64> {
    let [.., a, b] = rounds else {
        return Windowed::from_array([1.0; 3]);
    };
    let i = (b.inputs.xi_transverse / a.inputs.xi_transverse).ln();
    let f = (b.fitted.xi_transverse.value / a.fitted.xi_transverse.value).ln();
    let p = f / i;
    let p = match i.abs() >= 0.01 && p.is_finite() {
        true => p.clamp(SLOPE_BOUNDS[0], SLOPE_BOUNDS[1]),
        false => 1.0,
    };
    Windowed::from_array([p, 1.0, 1.0])
}

/// The next round's inputs, `θ_in (θ_obs/θ_sim)^(1/p)` from the last round (module docs);
/// `None` without a round.
pub fn next_inputs(
    observed: &Windowed<Estimate>,
    rounds: &[CalibrationRound],
) -> Option<Windowed<f64>> {
    let last = rounds.last()?;
    let step = observed.zip(last.fitted, |o, s| o.value / s.value);
    let step = step.zip(slopes(rounds), |r, p| r.powf(1.0 / p));
    Some(last.inputs.zip(step, |i, r| i * r))
}

/// A round whose PIV view could not be fitted: what it was given and which fit failed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FailedRound {
    /// Its inputs.
    pub inputs: Windowed<f64>,
    /// The fit that failed, and why.
    pub reason: String,
}

/// The calibration of one series.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Calibration {
    /// The series' own windowed fits, `θ_obs`.
    pub raw: Windowed<Estimate>,
    /// `θ_cal` with the joined interval (module docs).
    pub calibrated: Windowed<Estimate>,
    /// Every round whose view was fitted, in order.
    pub rounds: Vec<CalibrationRound>,
    /// The rounds whose view could not be fitted (not used).
    pub failed: Vec<FailedRound>,
    /// The slopes `p` of the last correction.
    pub slopes: Windowed<f64>,
    /// Whether the last round reproduced the series ([`CalibrationRound::reproduces`]).
    pub converged: bool,
}

/// `θ_cal` and its interval from the series' estimate `obs`, the last round's input `input`
/// and fit `sim` of one quantity and the slope `p` (module docs).
fn corrected(obs: Estimate, (input, sim): (f64, Estimate), p: f64) -> Estimate {
    let value = input * (obs.value / sim.value).powf(1.0 / p);
    // Log half-widths; an interval reaching 0 has an infinite lower one.
    let below = |lo: f64, v: f64| {
        if lo > 0.0 {
            (v / lo).ln()
        } else {
            f64::INFINITY
        }
    };
    let (a_lo, a_hi) = (
        below(obs.interval[0], obs.value),
        (obs.interval[1] / obs.value).ln(),
    );
    let (b_lo, b_hi) = (
        below(sim.interval[0], sim.value),
        (sim.interval[1] / sim.value).ln(),
    );
    let rel = (obs.standard_error / obs.value).hypot(sim.standard_error / sim.value);
    Estimate {
        value,
        standard_error: value * rel / p,
        interval: [
            value * (-a_lo.hypot(b_hi) / p).exp(),
            value * (a_hi.hypot(b_lo) / p).exp(),
        ],
    }
}

/// The calibration of `raw` by the rounds made (at least one fitted; `None` for none) and
/// the ones that failed.
pub fn calibrate(
    raw: Windowed<Estimate>,
    rounds: Vec<CalibrationRound>,
    failed: Vec<FailedRound>,
) -> Option<Calibration> {
    let last = *rounds.last()?;
    let slopes = slopes(&rounds);
    let sims = last.inputs.zip(last.fitted, |i, s| (i, s));
    let calibrated = raw
        .zip(sims, |o, is| (o, is))
        .zip(slopes, |(o, is), p| corrected(o, is, p));
    Some(Calibration {
        raw,
        calibrated,
        converged: last.reproduces(&raw),
        rounds,
        failed,
        slopes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn est(value: f64, se: f64) -> Estimate {
        Estimate::normal(value, se)
    }

    /// A simulation whose fits are its inputs times fixed factors: one round corrects the
    /// series exactly, and the next round's inputs reproduce the series.
    #[test]
    fn a_pure_bias_is_removed_in_one_round() {
        let bias = [1.1, 1.25, 0.93];
        let raw = Windowed::from_array([est(44.0, 2.0), est(25.0, 1.0), est(20.0, 0.5)]);
        let inputs = Windowed::from_array([40.0, 20.0, 21.0]);
        let fit = |i: Windowed<f64>| {
            let a = i.to_array();
            Windowed::from_array([0, 1, 2].map(|k| est(a[k] * bias[k], 0.01 * a[k])))
        };
        let mut rounds = vec![CalibrationRound {
            inputs,
            fitted: fit(inputs),
        }];
        let next = next_inputs(&raw, &rounds).unwrap();
        let truth = [44.0 / 1.1, 25.0 / 1.25, 20.0 / 0.93];
        for (got, want) in next.to_array().iter().zip(truth) {
            assert!((got / want - 1.0).abs() < 1e-15, "{got} vs {want}");
        }
        assert!(!rounds[0].reproduces(&raw));
        rounds.push(CalibrationRound {
            inputs: next,
            fitted: fit(next),
        });
        assert!(rounds[1].reproduces(&raw));
        // The slope through the two rounds of a proportional fit is 1.
        for p in slopes(&rounds).to_array() {
            assert!((p - 1.0).abs() < 1e-12, "{p}");
        }
        let c = calibrate(raw, rounds, Vec::new()).unwrap();
        assert!(c.converged);
        for (got, want) in c.calibrated.to_array().iter().zip(truth) {
            assert!((got.value / want - 1.0).abs() < 1e-14);
        }
    }

    /// A ξ_T fit that goes as the square of its input, `ξ_sim = ξ_in²/c`: the secant through
    /// two rounds has slope 2, and its step lands on the exact inverse `√(c ξ_obs)`.
    #[test]
    fn a_power_law_fit_is_inverted_by_the_secant() {
        let c = 50.0;
        let raw = Windowed::from_array([est(72.0, 3.0); 3]);
        let round = |x: f64| CalibrationRound {
            inputs: Windowed::from_array([x; 3]),
            fitted: Windowed::from_array([est(x * x / c, 1.0); 3]),
        };
        let rounds = vec![round(40.0), round(55.0)];
        let p = slopes(&rounds);
        assert!((p.xi_transverse - 2.0).abs() < 1e-12, "{p:?}");
        assert_eq!([p.persistence_time, p.speed], [1.0, 1.0]);
        let want = (c * 72.0f64).sqrt();
        let next = next_inputs(&raw, &rounds).unwrap();
        assert!((next.xi_transverse / want - 1.0).abs() < 1e-14, "{next:?}");
        // τ and v0: the plain ratio at the last round, 55 · 72/(55²/50).
        assert!(
            (next.speed / (72.0 * c / 55.0) - 1.0).abs() < 1e-14,
            "{next:?}"
        );
        // The series' interval maps through the slope: its log half-width halves.
        let cal = calibrate(raw, rounds, Vec::new())
            .unwrap()
            .calibrated
            .xi_transverse;
        let sim = est(55.0 * 55.0 / c, 1.0);
        let a_hi = (raw.speed.interval[1] / 72.0f64).ln();
        let b_lo = (sim.value / sim.interval[0]).ln();
        let hi = want * (a_hi.hypot(b_lo) / 2.0).exp();
        assert!((cal.interval[1] / hi - 1.0).abs() < 1e-13, "{cal:?}");
    }

    /// The joined interval by hand: the series' log half-widths and the simulation's in
    /// quadrature about the corrected value; an asymmetric simulation interval widens the
    /// opposite side; an interval reaching zero has no lower end.
    #[test]
    fn intervals_join_in_quadrature() {
        let obs = est(10.0, 0.5 / 1.96);
        let sim = Estimate {
            value: 12.0,
            standard_error: 0.2,
            interval: [12.0 * 0.97, 12.0 * 1.06],
        };
        let c = corrected(obs, (10.0, sim), 1.0);
        assert!((c.value - 10.0 * 10.0 / 12.0).abs() < 1e-14);
        let (a_lo, a_hi) = ((10.0f64 / 9.5).ln(), 1.05f64.ln());
        let lo = (-(a_lo.hypot(1.06f64.ln()))).exp();
        let hi = a_hi.hypot((1.0 / 0.97f64).ln()).exp();
        assert!(
            (c.interval[0] / c.value - lo).abs() < 1e-14,
            "{:?}",
            c.interval
        );
        assert!(
            (c.interval[1] / c.value - hi).abs() < 1e-14,
            "{:?}",
            c.interval
        );
        let se = ((0.5 / 1.96 / 10.0f64).powi(2) + (0.2 / 12.0f64).powi(2)).sqrt();
        assert!((c.standard_error / c.value - se).abs() < 1e-15);
        let wide = corrected(est(1.0, 1.0), (1.0, sim), 1.0);
        assert_eq!(wide.interval[0], 0.0);
    }

    #[test]
    fn no_round_no_calibration() {
        let raw = Windowed::from_array([est(1.0, 0.1); 3]);
        assert!(calibrate(raw, Vec::new(), Vec::new()).is_none());
        assert!(next_inputs(&raw, &[]).is_none());
    }
}
