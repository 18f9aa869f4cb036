//! What a scene's time step costs, said before the run: the relative bias of `⟨|v|²⟩` of the
//! chain it integrates (Euler–Maruyama or Heun at its `dt`) against continuous time, and the
//! `dt` that would halve it.
//!
//! Per mode of stiffness `λ` the chain's stationary velocity variance `w_dt(λ)` is exact
//! ([`swirl_modes::Chain::velocity_variance`]); `⟨|v|²⟩ ∝ Σ_ν w(λ_ν)`. Two estimates:
//! * **trap bound**, before anything is known but the contact network: the largest per-mode
//!   relative bias `max_{0 ≤ λ ≤ λ_max} |w_dt(λ)/w_0(λ) − 1|` over every stiffness up to the
//!   bound `λ_max` on the Hessian's spectrum that the stability check uses. Since every weight is
//!   positive, the bias of the sum is at most this.
//! * **modes**, once the dense modes of the relaxed packing are known (the predictions after the
//!   transient): `Σ_ν w_dt(λ_ν) / Σ_ν w_0(λ_ν) − 1`, the bias itself.

use serde::{Deserialize, Serialize};
use swirl_modes::{Chain, Drive};

use crate::error::SceneError;
use crate::schema::IntegratorKind;

/// Stiffnesses sampled on `[0, λ_max]` by the trap bound (the per-mode bias is smooth in λ).
const TRAP_SAMPLES: usize = 512;

/// One estimate of the time step's bias.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BiasEstimate {
    /// Relative bias of `⟨|v|²⟩` at the scene's `dt` (signed for the modes, a magnitude for
    /// the trap bound).
    #[serde(with = "crate::nonfinite::f64")]
    pub relative_bias: f64,
    /// The time step at which the same estimate is half as large (time units).
    #[serde(with = "crate::nonfinite::f64")]
    pub halving_dt: f64,
}

/// The time step's cost, written to `results.json` as `time_step`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimeStepCost {
    /// The integrator.
    pub integrator: IntegratorKind,
    /// The time step (time units).
    #[serde(with = "crate::nonfinite::f64")]
    pub dt: f64,
    /// The bound on the Hessian's largest eigenvalue used by the trap bound (force/length).
    #[serde(with = "crate::nonfinite::f64")]
    pub lambda_max_bound: f64,
    /// The largest per-mode bias over stiffnesses up to `lambda_max_bound`.
    pub trap_bound: BiasEstimate,
    /// The bias over the relaxed packing's own modes (when the dense modes were computed).
    pub modes: Option<BiasEstimate>,
}

impl TimeStepCost {
    /// The trap bound for `integrator` at `dt` under `drive`, with `λ_max ≤ lambda_max_bound`.
    pub(crate) fn new(
        integrator: IntegratorKind,
        drive: Drive,
        dt: f64,
        lambda_max_bound: f64,
    ) -> Result<Self, SceneError> {
        // The integrator's own refusal, before any estimate (the same check it makes at step 0).
        let bound = 2.0 * drive.friction() / lambda_max_bound;
        if dt >= bound {
            return Err(swirl_dynamics::Error::TimeStepTooLarge {
                dt,
                bound,
                lambda_max: lambda_max_bound,
            }
            .into());
        }
        let samples: Vec<f64> = (0..=TRAP_SAMPLES)
            .map(|k| lambda_max_bound * k as f64 / TRAP_SAMPLES as f64)
            .collect();
        let bound = |dt: f64| -> Result<f64, SceneError> {
            let mut worst: f64 = 0.0;
            for &l in &samples {
                worst = worst.max(relative_bias(integrator, drive, dt, &[l])?.abs());
            }
            Ok(worst)
        };
        Ok(Self {
            integrator,
            dt,
            lambda_max_bound,
            trap_bound: estimate(dt, bound)?,
            modes: None,
        })
    }

    /// Adds the estimate from the relaxed packing's eigenvalues.
    pub(crate) fn with_modes(
        mut self,
        drive: Drive,
        eigenvalues: &[f64],
    ) -> Result<Self, SceneError> {
        let (integrator, dt) = (self.integrator, self.dt);
        let exact = |dt: f64| relative_bias(integrator, drive, dt, eigenvalues);
        self.modes = Some(estimate(dt, exact)?);
        Ok(self)
    }

    /// One line for the user: the bias, where it comes from, and the `dt` that halves it.
    pub fn summary(&self) -> String {
        let name = match self.integrator {
            IntegratorKind::EulerMaruyama => "Euler–Maruyama",
            IntegratorKind::Heun => "Heun",
            IntegratorKind::Thermal => {
                "thermal Euler–Maruyama; the bias is that of <|r|²>, not <|v|²>"
            }
        };
        match self.modes {
            Some(m) => format!(
                "time step: dt = {} ({name}) biases <|v|²> by {:+.3} % (the chain against \
                 continuous time over the relaxed packing's modes); dt = {:.3e} would halve it",
                self.dt,
                100.0 * m.relative_bias,
                m.halving_dt
            ),
            None => format!(
                "time step: dt = {} ({name}) biases <|v|²> by at most {:.3} % (the chain against \
                 continuous time, for any mode stiffness up to λ_max ≤ {:.3}); \
                 dt = {:.3e} would halve that bound",
                self.dt,
                100.0 * self.trap_bound.relative_bias,
                self.lambda_max_bound,
                self.trap_bound.halving_dt
            ),
        }
    }
}

/// `Σ w_dt(λ) / Σ w_0(λ) − 1` over `eigenvalues` (negative rounding-level ones taken as 0).
fn relative_bias(
    integrator: IntegratorKind,
    drive: Drive,
    dt: f64,
    eigenvalues: &[f64],
) -> Result<f64, SceneError> {
    let chain = match integrator {
        IntegratorKind::EulerMaruyama => Chain::EulerMaruyama { dt },
        IntegratorKind::Heun => Chain::Heun { dt },
        IntegratorKind::Thermal => return Ok(thermal_bias(drive.friction(), dt, eigenvalues)),
    };
    let (mut discrete, mut continuous) = (0.0, 0.0);
    for &l in eigenvalues {
        let l = l.max(0.0);
        discrete += chain.velocity_variance(&drive, l)?;
        continuous += Chain::Continuous.velocity_variance(&drive, l)?;
    }
    Ok(discrete / continuous - 1.0)
}

/// The bias at `dt` and, by bisection on `(0, dt]`, the step where its magnitude is half
/// (60 halvings: to rounding; a bias that is already 0 is halved by any step, so `dt`).
fn estimate(
    dt: f64,
    bias: impl Fn(f64) -> Result<f64, SceneError>,
) -> Result<BiasEstimate, SceneError> {
    let at = bias(dt)?;
    let target = 0.5 * at.abs();
    let (mut lo, mut hi) = (0.0, dt);
    if target > 0.0 {
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            match bias(mid)?.abs() > target {
                true => hi = mid,
                false => lo = mid,
            }
        }
    }
    Ok(BiasEstimate {
        relative_bias: at,
        halving_dt: if target > 0.0 { 0.5 * (lo + hi) } else { dt },
    })
}

/// The Brownian chain's relative bias of the position variance over the modes: per mode of
/// stiffness `λ > 0` the chain holds `T/(λ(1 − h/2))` against `T/λ`, `h = λ dt/ζ`, so the bias
/// is `Σ 1/(λ(1 − h/2)) / Σ 1/λ − 1` (0 with no stiff mode).
fn thermal_bias(friction: f64, dt: f64, eigenvalues: &[f64]) -> f64 {
    let (mut chain, mut continuum) = (0.0, 0.0);
    for &l in eigenvalues.iter().filter(|&&l| l > 0.0) {
        let h = l * dt / friction;
        chain += 1.0 / (l * (1.0 - 0.5 * h));
        continuum += 1.0 / l;
    }
    if continuum > 0.0 {
        chain / continuum - 1.0
    } else {
        0.0
    }
}
