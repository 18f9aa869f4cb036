//! The stationary velocity variance of one mode under each time-stepping chain.
//!
//! A mode of stiffness `λ` with amplitude `a` obeys `ȧ = v0 b − (λ/ζ) a`, where `b` is one
//! component of the polarity, `⟨b(t) b(0)⟩ = e^{−|t|/τ}/2`. The integrators' exact angle update
//! makes the sampled `b_n` a stationary sequence with `⟨b_m b_l⟩ = ρ^{|m−l|}/2`, `ρ = e^{−dt/τ}`,
//! so both schemes are linear recursions `a_{n+1} = s a_n + c₀ b_n + c₁ b_{n+1}` whose measured
//! velocity `u_n = v0 b_n − (λ/ζ) a_n = v0 Σ_j ω_j b_{n−j}` has `ω_0 = ω₀`,
//! `ω_j = −η s^{j−1}` (j ≥ 1). Summing the geometric series,
//! `⟨u²⟩ = (v0²/2) [ω₀² + η²(1 + sρ)/((1 − s²)(1 − sρ)) − 2ω₀ηρ/(1 − sρ)]`, with `h = λ dt/ζ`:
//!
//! | chain | `s` | `ω₀` | `η` |
//! |---|---|---|---|
//! | Euler–Maruyama | `1 − h` | `1` | `h` |
//! | stochastic Heun | `1 − h + h²/2` | `1 − h/2` | `h(1 − h/2)²` |
//!
//! For both schemes the bracket simplifies (checked symbolically, and in the tests against the
//! summed series) to one positive ratio, with `ε = 1 − ρ`:
//! `⟨u²⟩ = (v0²/2) · 2ε ω₀² / ((1 + s)(ε s + 1 − s))`,
//! which is how it is computed: the three-term form cancels to `O(1/(λτ))` when `λτ/ζ ≫ 1`
//! and loses `λτ/ζ × 10⁻¹⁶` of relative accuracy there (1e-7 at τ = 10⁸); this form has no
//! cancellation. Both chains are stable for `0 ≤ h < 2` and tend to `v0²/(2(1 + λτ/ζ))` as
//! `dt → 0`; `τ → ∞` gives 0 for every `λ > 0`, `τ → 0` gives `ω₀²·2/(1 + s)`.

use crate::{Drive, Error};

/// One scheme's per-mode recursion at a fixed `h = λ dt/ζ`, with `1 − s` formed directly (so
/// that a soft mode, where `s` rounds to 1, keeps its digits).
struct Recursion {
    s: f64,
    one_minus_s: f64,
    one_plus_s: f64,
    omega0: f64,
}

impl Recursion {
    fn euler(h: f64) -> Self {
        Self {
            s: 1.0 - h,
            one_minus_s: h,
            one_plus_s: 2.0 - h,
            omega0: 1.0,
        }
    }

    fn heun(h: f64) -> Self {
        let half = 1.0 - 0.5 * h;
        Self {
            s: 1.0 - h + 0.5 * h * h,
            one_minus_s: h * half,
            one_plus_s: 2.0 - h + 0.5 * h * h,
            omega0: half,
        }
    }
}

/// Which recursion, or none (continuous time).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Scheme {
    Euler,
    Heun,
}

/// The stationary `⟨u²⟩` (length²/time²) of one mode of a chain with step `dt`, for every
/// stiffness `λ` (the constants of `dt` and `τ` computed once).
pub(crate) struct ChainWeight {
    scheme: Scheme,
    friction: f64,
    speed: f64,
    dt: f64,
    one_minus_rho: f64,
}

impl ChainWeight {
    /// The weight of `scheme` at step `dt` under `drive`.
    pub(crate) fn new(scheme: Scheme, drive: &Drive, dt: f64) -> Self {
        let tau = drive.persistence_time();
        Self {
            scheme,
            friction: drive.friction(),
            speed: drive.speed(),
            dt,
            one_minus_rho: -(-dt / tau).exp_m1(),
        }
    }

    /// `h = λ dt/ζ` of a mode of stiffness `l`.
    pub(crate) fn h(&self, l: f64) -> f64 {
        l * self.dt / self.friction
    }

    /// `⟨u²⟩` of a mode of stiffness `l ≥ 0` (`h < 2` is the caller's to check).
    pub(crate) fn of(&self, l: f64) -> f64 {
        let h = self.h(l);
        let speed = self.speed;
        // A zero mode moves as v0 b: ⟨u²⟩ = v0²/2 exactly, also when dt/τ underflows to 0
        // (the ratio would be 0/0 there).
        if h == 0.0 {
            return 0.5 * speed * speed;
        }
        let r = self.recursion(h);
        let eps = self.one_minus_rho;
        let chain = 2.0 * eps * r.omega0 * r.omega0 / (r.one_plus_s * (eps * r.s + r.one_minus_s));
        0.5 * speed * speed * chain
    }

    /// `⟨u_ν u_μ⟩ / P̃_νμ` (length²/time²) of two modes of stiffnesses `l1, l2 ≥ 0` whose drives
    /// are correlated as `⟨w_ν,m w_μ,l⟩ = P̃_νμ ρ^{|m−l|}/2` (a drive on only some particles). The
    /// same geometric sums as [`ChainWeight::of`], with `a = 1 − s_ν`, `b = 1 − s_μ`, simplify
    /// (checked symbolically with sympy, and in the tests against a discrete Lyapunov solve) to
    /// `(v0²/2) ω₀ν ω₀μ · ε(ε(a + b) + 2abρ) / ((a + b − ab)(a + ε s_ν)(b + ε s_μ))`,
    /// which is `of(l)` at `l1 = l2 = l`; two zero modes give `v0²/2`, one gives `ε/(a + ε s)`.
    pub(crate) fn pair(&self, l1: f64, l2: f64) -> f64 {
        let (h1, h2) = (self.h(l1), self.h(l2));
        let half_v2 = 0.5 * self.speed * self.speed;
        if h1 == 0.0 && h2 == 0.0 {
            return half_v2;
        }
        let (r1, r2) = (self.recursion(h1), self.recursion(h2));
        let eps = self.one_minus_rho;
        let (a, b) = (r1.one_minus_s, r2.one_minus_s);
        // One zero mode: the factors below would be 0 · ∞ when ε underflows to 0.
        if h1 == 0.0 || h2 == 0.0 {
            let r = if h1 == 0.0 { &r2 } else { &r1 };
            return half_v2 * r.omega0 * eps / (r.one_minus_s + eps * r.s);
        }
        let first = eps / (a + eps * r1.s);
        let second = 1.0 / (b + eps * r2.s);
        let mixed = (eps * (a + b) + 2.0 * a * b * (1.0 - eps)) / (a + b - a * b);
        half_v2 * r1.omega0 * r2.omega0 * first * second * mixed
    }

    fn recursion(&self, h: f64) -> Recursion {
        match self.scheme {
            Scheme::Euler => Recursion::euler(h),
            Scheme::Heun => Recursion::heun(h),
        }
    }

    /// Refuses a `dt` that is not finite and positive, or at or above the stability bound
    /// `2ζ/λ_max` of the stiffest mode `lambda_max`.
    pub(crate) fn checked(self, lambda_max: f64) -> Result<Self, Error> {
        if !(self.dt.is_finite() && self.dt > 0.0 && self.h(lambda_max) < 2.0) {
            return Err(Error::InvalidParameter {
                name: "dt",
                value: self.dt,
                expected: "positive and below the stability bound 2ζ/λ_max",
            });
        }
        Ok(self)
    }
}
