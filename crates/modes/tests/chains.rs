//! The per-mode stationary velocity variance of the Euler–Maruyama and Heun chains
//! ([`Chain::velocity_variance`]) against independent values: the impulse response of each
//! scheme's own update summed against `ρ^{|j−l|}`, the continuous-time limit, and a simulation
//! of independent cells in a harmonic trap with swirl's integrators.

use swirl_dynamics::{Integrator, Scheme, State};
use swirl_models::{HarmonicTrap, Vec2};
use swirl_modes::{Chain, Drive};

/// The velocity `u_n = v0 b_n − (λ/ζ) a_n` of one mode driven by a single unit impulse `b_0 = 1`,
/// from the scheme's update written out as the integrator does it (Heun: predictor with `b_n`,
/// corrector with `b_{n+1}`), for `steps` steps.
fn impulse_response(heun: bool, kappa: f64, dt: f64, v0: f64, steps: usize) -> Vec<f64> {
    // Step index n + 1, so that the step from n = −1 (which sees b_0 in Heun's corrector) runs.
    let b = |m: usize| if m == 1 { 1.0 } else { 0.0 };
    let mut a = 0.0;
    let mut u = Vec::with_capacity(steps);
    for m in 0..=steps {
        let f0 = v0 * b(m) - kappa * a;
        if m > 0 {
            u.push(f0);
        }
        a = if heun {
            let predicted = a + dt * f0;
            a + 0.5 * dt * (f0 + v0 * b(m + 1) - kappa * predicted)
        } else {
            a + dt * f0
        };
    }
    u
}

/// `⟨u²⟩ = ½ Σ_{j,l} w_j w_l ρ^{|j−l|}` summed directly from the impulse response `w`, as
/// `½ [Σ_j w_j² + 2 Σ_j w_j c_j]` with `c_j = Σ_{l<j} w_l ρ^{j−l} = ρ (c_{j−1} + w_{j−1})`.
fn summed(w: &[f64], rho: f64) -> f64 {
    let (mut total, mut c) = (0.0, 0.0);
    for (j, wj) in w.iter().enumerate() {
        if j > 0 {
            c = rho * (c + w[j - 1]);
        }
        total += wj * wj + 2.0 * wj * c;
    }
    0.5 * total
}

#[test]
fn closed_forms_equal_the_summed_impulse_response() {
    let (zeta, v0) = (1.5, 0.7);
    for tau in [0.3, 3.0, 200.0] {
        let drive = Drive::new(zeta, v0, tau).unwrap();
        for (lambda, dt) in [(0.01, 0.05), (0.8, 0.1), (2.0, 0.9), (5.0, 0.5)] {
            let kappa = lambda / zeta;
            let rho = (-dt / tau).exp();
            for heun in [false, true] {
                let chain = match heun {
                    true => Chain::Heun { dt },
                    false => Chain::EulerMaruyama { dt },
                };
                // Long enough that |s|^steps is below 1e-17 (h ≥ 3e-4 here).
                let steps = 200_000;
                let direct = summed(&impulse_response(heun, kappa, dt, v0, steps), rho);
                let closed = chain.velocity_variance(&drive, lambda).unwrap();
                assert!(
                    (closed / direct - 1.0).abs() < 1e-10,
                    "{chain:?} λ = {lambda} τ = {tau}: {closed} vs {direct}"
                );
            }
        }
    }
}

/// Both chains tend to `v0²/(2(1 + λτ/ζ))`: Euler's bias halves with dt (first order), Heun's
/// falls four-fold (second order).
#[test]
fn chains_converge_to_continuous_time_at_their_order() {
    let drive = Drive::new(1.0, 1.0, 2.0).unwrap();
    let lambda = 1.3;
    let exact = Chain::Continuous.velocity_variance(&drive, lambda).unwrap();
    assert_eq!(exact, 0.5 / (1.0 + 2.6));
    let bias = |c: Chain| c.velocity_variance(&drive, lambda).unwrap() / exact - 1.0;
    let (dt, half) = (1e-3, 5e-4);
    let em = bias(Chain::EulerMaruyama { dt }) / bias(Chain::EulerMaruyama { dt: half });
    let heun = bias(Chain::Heun { dt }) / bias(Chain::Heun { dt: half });
    assert!((em - 2.0).abs() < 2e-3, "Euler ratio {em}");
    assert!((heun - 4.0).abs() < 4e-3, "Heun ratio {heun}");
}

/// The extremes: a zero mode is `v0²/2` for every chain even when `dt/τ` underflows to 0
/// (τ = 1e305, dt = 1e-20); at τ = 10¹⁵ a stiff mode's ⟨u²⟩ ~ 10⁻¹⁵ v0² keeps its digits (the
/// chain is within O(h) = 1e-4 of continuous time, where the three-term form would be off by
/// ~10 %); τ → 0 gives the white-noise limit; a mode near the stability bound stays finite.
#[test]
fn chains_hold_at_their_extremes() {
    let slow = Drive::new(1.0, 2.0, 1e305).unwrap();
    for chain in [
        Chain::EulerMaruyama { dt: 1e-20 },
        Chain::Heun { dt: 1e-20 },
    ] {
        assert_eq!(chain.velocity_variance(&slow, 0.0).unwrap(), 2.0);
    }
    let persistent = Drive::new(1.0, 1.0, 1e15).unwrap();
    let exact = Chain::Continuous
        .velocity_variance(&persistent, 1.0)
        .unwrap();
    for chain in [Chain::EulerMaruyama { dt: 1e-4 }, Chain::Heun { dt: 1e-4 }] {
        let v = chain.velocity_variance(&persistent, 1.0).unwrap();
        assert!((v / exact - 1.0).abs() < 1e-3, "{chain:?}: {v} vs {exact}");
    }
    // τ = 0: the polarity decorrelates every step (ρ = 0); Euler's mode velocity is
    // v0 b_n − h v0 b_{n−1} s^0…: ⟨u²⟩ = (v0²/2)(1 + h²/(1 − s²)) = (v0²/2)(1 + h/(2 − h)).
    let white = Drive::new(1.0, 1.0, 0.0).unwrap();
    let (dt, lambda) = (0.5, 1.0);
    let em = Chain::EulerMaruyama { dt }
        .velocity_variance(&white, lambda)
        .unwrap();
    assert!((em - 0.5 * (1.0 + 0.5 / 1.5)).abs() < 1e-15, "{em}");
    for chain in [
        Chain::EulerMaruyama { dt: 1.999 },
        Chain::Heun { dt: 1.999 },
    ] {
        let v = chain
            .velocity_variance(&Drive::new(1.0, 1.0, 2.0).unwrap(), 1.0)
            .unwrap();
        assert!(v.is_finite() && v > 0.0, "{chain:?}: {v}");
    }
}

#[test]
fn unstable_or_invalid_steps_are_refused() {
    let drive = Drive::new(1.0, 1.0, 2.0).unwrap();
    for chain in [Chain::EulerMaruyama { dt: 2.0 }, Chain::Heun { dt: 2.0 }] {
        // λ dt/ζ = 2: at the stability bound.
        assert!(chain.velocity_variance(&drive, 1.0).is_err());
        assert!(chain.velocity_variance(&drive, 0.999).is_ok());
    }
    assert!(
        Chain::Heun { dt: f64::NAN }
            .velocity_variance(&drive, 0.0)
            .is_err()
    );
    assert!(Chain::Continuous.velocity_variance(&drive, -1.0).is_err());
}

/// 4000 independent cells in a trap of stiffness k = 1 (ζ = τ = v0 = 1) at dt = 0.5 (h = 1/2),
/// where the two schemes' stationary ⟨|v|²⟩ differ from continuous time by +51 % (Euler) and
/// −12 % (Heun): each scheme's measurement agrees with its own chain within 4 standard errors
/// (cells are independent), and is more than 10 standard errors from the other chain's.
#[test]
fn trap_simulations_match_their_own_chain() {
    let (cells, dt) = (4000, 0.5);
    let drive = Drive::new(1.0, 1.0, 1.0).unwrap();
    let em = 2.0
        * Chain::EulerMaruyama { dt }
            .velocity_variance(&drive, 1.0)
            .unwrap();
    let heun = 2.0 * Chain::Heun { dt }.velocity_variance(&drive, 1.0).unwrap();
    for (scheme, own, other) in [(Scheme::EulerMaruyama, em, heun), (Scheme::Heun, heun, em)] {
        let mut trap = HarmonicTrap::new(cells, 1.0, Vec2::zeros()).unwrap();
        let mut state = State::new(vec![Vec2::zeros(); cells], 11).unwrap();
        let mut integ = Integrator::new(drive, dt, scheme, 11).unwrap();
        let mut v = Vec::new();
        for _ in 0..40 {
            integ.step(&mut state, &mut trap).unwrap();
        }
        let (samples, mut per_cell) = (800, vec![0.0; cells]);
        for _ in 0..samples {
            integ.step(&mut state, &mut trap).unwrap();
            integ.velocities(&mut trap, &state, &mut v).unwrap();
            for (p, u) in per_cell.iter_mut().zip(&v) {
                *p += u.norm_squared() / samples as f64;
            }
        }
        let m = per_cell.iter().sum::<f64>() / cells as f64;
        let var = per_cell.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (cells - 1) as f64;
        let se = (var / cells as f64).sqrt();
        assert!(
            (m - own).abs() < 4.0 * se,
            "{scheme:?}: {m} ± {se} vs {own}"
        );
        assert!(
            (m - other).abs() > 10.0 * se,
            "{scheme:?}: {m} ± {se} vs {other}"
        );
    }
}
