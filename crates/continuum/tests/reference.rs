//! The continuum formulas against `shared/reference/continuum.json` (20-digit values computed
//! with arbitrary-precision arithmetic; a copy lives in `tests/data`), and the identities of
//! physics §5.

use serde_json::Value;
use swirl_continuum::*;

fn reference() -> Value {
    let text = include_str!("data/continuum.json");
    serde_json::from_str(text).expect("reference JSON parses")
}

fn num(v: &Value) -> f64 {
    v.as_str()
        .expect("numbers are strings")
        .parse()
        .expect("a number")
}

/// Relative error, with the convention that a reference below the f64 range (it parses to 0)
/// must come out as exactly 0.
fn rel(got: f64, want: f64) -> f64 {
    if want == 0.0 {
        got.abs()
    } else {
        ((got - want) / want).abs()
    }
}

#[test]
fn copy_matches_shared_reference() {
    let shared = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/reference/continuum.json"
    );
    if let Ok(text) = std::fs::read_to_string(shared) {
        assert_eq!(
            text,
            include_str!("data/continuum.json"),
            "tests/data copy is stale"
        );
    }
}

#[test]
fn k0_and_scaled_k0() {
    for case in reference()["k0"].as_array().unwrap() {
        let x = num(&case["x"]);
        let (k0, k0e) = (num(&case["k0"]), num(&case["k0e"]));
        assert!(
            rel(bessel::k0(x), k0) <= 1e-13,
            "K0({x}) = {} vs {k0}",
            bessel::k0(x)
        );
        assert!(rel(bessel::k0_scaled(x), k0e) <= 1e-13, "e^x K0({x})");
    }
}

/// An elastic solid with the given correlation lengths: ζ = τ = 1, μ = ξ_T², B = ξ_L² − ξ_T².
fn solid(v0: f64, a: f64, xi_l: f64, xi_t: f64, q_m: f64) -> Elastic {
    let noise = ActiveNoise::new(1.0, v0, 1.0).unwrap();
    let mu = xi_t * xi_t;
    Elastic::new(noise, xi_l * xi_l - mu, mu, a, Cutoff::Value(q_m)).unwrap()
}

#[test]
fn closed_forms() {
    for case in reference()["continuum"].as_array().unwrap() {
        let p = solid(
            num(&case["v0"]),
            num(&case["a"]),
            num(&case["xi_L"]),
            num(&case["xi_T"]),
            num(&case["q_m"]),
        );
        let msv = num(&case["mean_square_velocity"]);
        assert!(rel(mean_square_velocity(&p), msv) <= 1e-13, "<v²> {case}");
        for c in case["c_vv"].as_array().unwrap() {
            let (r, want) = (num(&c["r"]), num(&c["value"]));
            let got = velocity_correlation(&p, r).unwrap();
            assert!(rel(got, want) <= 1e-13, "C_vv({r}) = {got:e} vs {want:e}");
        }
        for g in case["g_q"].as_array().unwrap() {
            let (q, want) = (num(&g["q"]), num(&g["value"]));
            let got = velocity_structure(&p, q).unwrap();
            assert!(rel(got, want) <= 1e-13, "G({q}) = {got:e} vs {want:e}");
        }
    }
}

#[test]
fn regularised_velocity_correlation() {
    let case = &reference()["c_vv_regularised"];
    let p = solid(
        num(&case["v0"]),
        num(&case["a"]),
        num(&case["xi_L"]),
        num(&case["xi_T"]),
        num(&case["q_m"]),
    );
    for c in case["values"].as_array().unwrap() {
        let (r, want) = (num(&c["r"]), num(&c["value"]));
        let got = velocity_correlation_regularised(&p, r).unwrap();
        assert!(
            rel(got.value, want) <= 1e-10,
            "C_reg({r}) = {:e} vs {want:e}",
            got.value
        );
    }
    // r = 0 equals <v²>; within 2 % of the K0 form for 2a ≤ r ≤ 5 ξ_T.
    let c0 = velocity_correlation_regularised(&p, 0.0).unwrap().value;
    assert!(rel(c0, mean_square_velocity(&p)) <= 1e-12);
    for r in [2.0, 3.0, 5.0, 10.0, 15.0, 20.0, 25.0] {
        let reg = velocity_correlation_regularised(&p, r).unwrap().value;
        let k0 = velocity_correlation(&p, r).unwrap();
        assert!(rel(reg, k0) < 0.02, "r = {r}: {reg:e} vs K0 form {k0:e}");
    }
}

#[test]
fn velocity_autocorrelation_reference() {
    for case in reference()["velocity_autocorrelation"].as_array().unwrap() {
        let noise =
            ActiveNoise::new(num(&case["zeta"]), num(&case["v0"]), num(&case["tau"])).unwrap();
        let p = Elastic::new(
            noise,
            num(&case["B"]),
            num(&case["mu"]),
            num(&case["a"]),
            Cutoff::Value(num(&case["q_m"])),
        )
        .unwrap();
        for v in case["values"].as_array().unwrap() {
            let (t, want) = (num(&v["t"]), num(&v["value"]));
            let got = velocity_autocorrelation(&p, t).unwrap();
            assert!(
                rel(got.value, want) <= 1e-10,
                "tau = {}, t = {t}: {:e} vs {want:e}",
                num(&case["tau"]),
                got.value
            );
            assert!(
                got.error <= 1e-10 * want.abs(),
                "error estimate {:e}",
                got.error
            );
        }
    }
}

fn soft_disks(tau: f64) -> Elastic {
    let noise = ActiveNoise::new(1.0, 1.0, tau).unwrap();
    Elastic::new(noise, 1.684, 0.51, 1.0, Cutoff::Paper).unwrap()
}

#[test]
fn autocorrelation_at_zero_is_mean_square_velocity() {
    for tau in [1e-6, 0.2, 2.0, 20.0, 2000.0, 1e6] {
        let p = soft_disks(tau);
        let c0 = velocity_autocorrelation(&p, 0.0).unwrap().value;
        assert!(rel(c0, mean_square_velocity(&p)) <= 1e-12, "tau = {tau}");
    }
}

#[test]
fn autocorrelation_integrates_to_zero() {
    // ∫_0^∞ <v(t)·v(0)> dt = 0: nested quadrature over t on a geometric ladder up to 1e14 τ,
    // where the ~1/t² tail leaves less than 1e-13 of ∫|C| dt.
    for tau in [0.2, 20.0] {
        let p = soft_disks(tau);
        let mut breaks = vec![0.0];
        let mut t = 1e-4 * tau.min(1.0);
        while t < 1e14 * tau {
            breaks.push(t);
            t *= 4.0;
        }
        let c = |t: f64| velocity_autocorrelation(&p, t).unwrap().value;
        let abs = quadrature::integrate(|t| c(t).abs(), &breaks, 0.0, 1e-8, 4000).unwrap();
        let signed = quadrature::integrate(c, &breaks, 1e-13 * abs.value, 0.0, 4000).unwrap();
        assert!(
            signed.value.abs() <= 1e-12 * abs.value,
            "tau = {tau}: ∫C = {:e}, ∫|C| = {:e}",
            signed.value,
            abs.value
        );
    }
}

#[test]
fn structure_factor_limits() {
    // τ → 0: G(q) → v0² for every q (here to 1e-12 at τ = 1e-14).
    let p = soft_disks(1e-14);
    for q in [0.0, 0.1, 1.0, 3.0, 6.0] {
        assert!(rel(velocity_structure(&p, q).unwrap(), 1.0) <= 1e-12);
    }
    // Paper cut-off: <v²> → π v0² as τ → 0; the mode-count cut-off keeps v0².
    assert!(rel(mean_square_velocity(&p), std::f64::consts::PI) <= 1e-12);
    let noise = ActiveNoise::new(1.0, 1.0, 1e-14).unwrap();
    let p = Elastic::new(noise, 1.684, 0.51, 1.0, Cutoff::ModeCount).unwrap();
    assert!(rel(mean_square_velocity(&p), 1.0) <= 1e-12);
}

#[test]
fn mode_energy_limits() {
    // At fixed T_eff: E → T_eff/2 as τ → 0, and E → ζ² v0²/(4λ) as τ → ∞. The first-order
    // corrections are λτ/ζ and ζ/(λτ), so a 1e-10 agreement holds exactly where those are
    // ≤ 1e-10: λ ≤ 1e-2 at τ = 1e-8 and λ ≥ 1.5e2 at τ = 1e8 (ζ = 1.5).
    let (zeta, t_eff) = (1.5, 0.005);
    let fast = ActiveNoise::from_effective_temperature(zeta, t_eff, 1e-8).unwrap();
    let slow = ActiveNoise::from_effective_temperature(zeta, t_eff, 1e8).unwrap();
    for lambda in [0.0, 1e-6, 1e-3, 1e-2] {
        assert!(rel(fast.mode_energy(lambda).unwrap(), t_eff / 2.0) <= 1e-10);
    }
    for lambda in [2e2, 7e2, 1e6] {
        let v0 = slow.speed();
        let want = zeta * zeta * v0 * v0 / (4.0 * lambda);
        assert!(rel(slow.mode_energy(lambda).unwrap(), want) <= 1e-10);
    }
    // Outside those regimes the deviation is the first-order correction itself.
    let lambda = 0.5;
    let dev = fast.mode_energy(lambda).unwrap() / (t_eff / 2.0) - 1.0;
    assert!(rel(-dev, lambda * 1e-8 / zeta) <= 1e-6);
}

#[test]
fn bad_parameters_are_typed_errors() {
    assert!(ActiveNoise::new(0.0, 1.0, 1.0).is_err());
    assert!(ActiveNoise::new(1.0, -1.0, 1.0).is_err());
    assert!(ActiveNoise::new(1.0, 1.0, f64::NAN).is_err());
    assert!(ActiveNoise::new(1.0, 1.0, f64::INFINITY).is_err());
    let noise = ActiveNoise::new(1.0, 1.0, 1.0).unwrap();
    assert!(Elastic::new(noise, 1.0, 0.0, 1.0, Cutoff::Paper).is_err());
    assert!(Elastic::new(noise, -1.0, 1.0, 1.0, Cutoff::Paper).is_err());
    assert!(Elastic::new(noise, 1.0, 1.0, 0.0, Cutoff::Paper).is_err());
    assert!(Elastic::new(noise, 1.0, 1.0, 1.0, Cutoff::Value(-2.0)).is_err());
    let p = Elastic::new(noise, 1.0, 1.0, 1.0, Cutoff::Paper).unwrap();
    assert!(velocity_structure(&p, -1.0).is_err());
    assert!(velocity_structure(&p, f64::NAN).is_err());
    assert_eq!(velocity_correlation(&p, 0.0), Err(Error::DivergentAtOrigin));
    assert!(velocity_autocorrelation(&p, f64::NAN).is_err());
    assert!(noise.mode_amplitude_variance(0.0).is_err());
    assert!(noise.mode_energy(-1.0).is_err());
}

#[test]
fn regularised_correlation_far_out() {
    // r up to 10³ ξ_T: the oscillatory integral stays finite, its error estimate tiny against
    // <v²>, and beyond the K0 tail (which has underflowed to ~0) it only rings at the cut-off
    // scale: |C_reg| ≤ (a²/2π) q_m G(q_m) · sqrt(2q_m/πr) / r-ish; checked as ≤ 1e-6 <v²>.
    let noise = ActiveNoise::new(1.0, 1.0, 1.0).unwrap();
    let p = Elastic::new(noise, 75.0, 25.0, 1.0, Cutoff::Paper).unwrap(); // ξ_L = 10, ξ_T = 5
    let msv = mean_square_velocity(&p);
    for r in [500.0, 2000.0, 5000.0] {
        let c = velocity_correlation_regularised(&p, r).unwrap();
        assert!(
            c.value.is_finite() && c.error < 1e-12 * msv,
            "r = {r}: {c:?}"
        );
        assert!(c.value.abs() < 1e-6 * msv, "r = {r}: {c:?}");
    }
}

#[test]
fn displacement_autocorrelation_is_the_triangle_average_of_the_instantaneous() {
    // C_Δ(t) = Δ⁻² ∫_{−Δ}^{Δ} (Δ − |u|) C(|t + u|) du by nested quadrature of the instantaneous
    // autocorrelation, against the closed-form average of each mode; τ from a tenth of the
    // interval to a hundred intervals.
    for (tau, dt) in [(0.2, 2.0), (2.0, 0.5), (20.0, 0.2), (20.0, 5.0)] {
        let p = soft_disks(tau);
        let c = |t: f64| velocity_autocorrelation(&p, t.abs()).unwrap().value;
        for k in [0.0, 1.0, 3.0] {
            let t = k * dt;
            let frame = FrameVelocity::Displacement { interval: dt };
            let got = velocity_autocorrelation_of(&p, t, frame, 1e-12)
                .unwrap()
                .value;
            let breaks: Vec<f64> = (0..=16).map(|i| -dt + i as f64 * dt / 8.0).collect();
            let f = |u: f64| (dt - u.abs()) * c(t + u);
            let want = quadrature::integrate(f, &breaks, 0.0, 1e-11, 4000)
                .unwrap()
                .value
                / (dt * dt);
            assert!(
                rel(got, want) <= 1e-9,
                "tau = {tau}, dt = {dt}, t = {t}: {got} against {want}"
            );
        }
    }
    // Lags inside the first interval are not defined for displacements.
    let p = soft_disks(2.0);
    let frame = FrameVelocity::Displacement { interval: 1.0 };
    assert!(velocity_autocorrelation_of(&p, 0.5, frame, 1e-10).is_err());
    let bad = FrameVelocity::Displacement { interval: 0.0 };
    assert!(velocity_autocorrelation_of(&p, 0.0, bad, 1e-10).is_err());
}
