//! Property tests over log-uniform parameters (1e-12 … 1e12 in their units): every result is
//! finite and of the right sign where the sign is known, and the autocorrelation integrand is
//! finite and continuous at and around its removable singularity.

use proptest::prelude::*;
use swirl_continuum::*;

fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

fn solid(zeta: f64, v0: f64, tau: f64, b: f64, mu: f64, a: f64) -> Elastic {
    let noise = ActiveNoise::new(zeta, v0, tau).unwrap();
    Elastic::new(noise, b, mu, a, Cutoff::Paper).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn closed_forms_are_finite_and_positive(
        tau in log_uniform(1e-12, 1e12),
        mu in log_uniform(1e-12, 1e12),
        ratio in log_uniform(1.0, 1e3),
        v0 in log_uniform(1e-6, 1e6),
        q in log_uniform(1e-12, 1e12),
        r in log_uniform(1e-12, 1e12),
    ) {
        let p = solid(1.0, v0, tau, (ratio - 1.0) * mu, mu, 1.0);
        let g = velocity_structure(&p, q).unwrap();
        prop_assert!(g.is_finite() && g >= 0.0 && g <= v0 * v0 * (1.0 + 1e-15));
        let msv = mean_square_velocity(&p);
        prop_assert!(msv.is_finite() && msv > 0.0);
        // Never above the ξ → 0 limit π v0² (paper cut-off, a = 1).
        prop_assert!(msv <= std::f64::consts::PI * v0 * v0 * (1.0 + 1e-14));
        let c = velocity_correlation(&p, r).unwrap();
        prop_assert!(c.is_finite() && c >= 0.0);
        let c = velocity_correlation_asymptotic(&p, r).unwrap();
        prop_assert!(c.is_finite() && c >= 0.0);
    }

    #[test]
    fn autocorrelation_is_finite_and_bounded(
        tau in log_uniform(1e-12, 1e12),
        mu in log_uniform(1e-12, 1e12),
        t in log_uniform(1e-12, 1e12),
    ) {
        let p = solid(1.0, 1.0, tau, 3.3 * mu, mu, 1.0);
        let c0 = velocity_autocorrelation(&p, 0.0).unwrap();
        prop_assert!(c0.value.is_finite() && c0.value > 0.0);
        let c = velocity_autocorrelation(&p, t).unwrap();
        prop_assert!(c.value.is_finite() && c.error.is_finite());
        // |C(t)| ≤ C(0) (Cauchy–Schwarz), up to the quadrature error.
        prop_assert!(c.value.abs() <= c0.value * (1.0 + 1e-9) + c.error + c0.error);
    }

    #[test]
    fn integrand_is_continuous_through_the_removable_singularity(
        c in log_uniform(1e-12, 1e12),
        t in log_uniform(1e-12, 1e12),
        rel in -1e-6..1e-6f64,
    ) {
        let at = autocorrelation_integrand(c, c, t);
        prop_assert!(at.is_finite());
        for k in [1e-15, 1e-12, 1e-9] {
            for x in [c * (1.0 + k), c * (1.0 - k), c * (1.0 + rel)] {
                let h = autocorrelation_integrand(x, c, t);
                prop_assert!(h.is_finite());
                // h is smooth: its change over δx is at most ~|h'| δx, and near x = c,
                // c·|h'| ≤ e^{−ct}(1 + ct)²/(2c), the size of h before the cancellation in
                // (1 − ct); rounding is relative to that size too.
                let scale = (-c * t).exp() * (1.0 + c * t).powi(2) / (2.0 * c);
                prop_assert!((h - at).abs() <= 4.0 * scale * ((x - c) / c).abs() + 1e-12 * scale,
                    "x = {x}, c = {c}, t = {t}: {h} vs {at}");
            }
        }
    }
}

#[test]
fn integrand_is_exact_at_the_singularity() {
    // The limit at x = c is e^{−ct}(1 − ct)/(2c).
    for (c, t) in [(1.0f64, 0.0f64), (0.5, 2.0), (3.0, 0.1), (1e-6, 1e3)] {
        let want = (-c * t).exp() * (1.0 - c * t) / (2.0 * c);
        let got = autocorrelation_integrand(c, c, t);
        assert!(
            (got - want).abs() <= 1e-15 * want.abs().max(1e-300),
            "{got} vs {want}"
        );
    }
}
