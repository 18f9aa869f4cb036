//! The PIV window model against independent values: the transfer function against a direct
//! quadrature of the window average of a plane wave, the half-power point against bisection, and
//! the fit's failures and refusals.

use swirl_continuum::Error;
use swirl_continuum::window::{Sampling, ShellData, Window, WindowedSetup, fit_windowed_structure};

#[test]
fn the_transfer_function_is_the_window_average_of_a_plane_wave() {
    let w = Window::new([3.0, 1.7]).unwrap();
    // Midpoint rule for (1/w_x w_y) ∫∫ cos(q·x) over the centred window: error O((q h)²/24).
    let m = 2000;
    for q in [[0.3, 0.0], [1.1, -0.7], [2.0, 2.9], [0.0, 3.69]] {
        let mut sum = 0.0;
        for i in 0..m {
            let x = ((i as f64 + 0.5) / m as f64 - 0.5) * 3.0;
            let mut row = 0.0;
            for j in 0..m {
                let y = ((j as f64 + 0.5) / m as f64 - 0.5) * 1.7;
                row += (q[0] * x + q[1] * y).cos();
            }
            sum += row;
        }
        let direct = sum / (m * m) as f64;
        assert!(
            (w.transfer(q) - direct).abs() < 1e-6,
            "{q:?}: {} vs {direct}",
            w.transfer(q)
        );
    }
    assert_eq!(w.transfer([0.0, 0.0]), 1.0);
}

#[test]
fn the_half_power_point_is_where_sinc_squared_is_one_half() {
    let (mut lo, mut hi) = (1.0f64, 2.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (mid.sin() / mid).powi(2) > 0.5 {
            lo = mid
        } else {
            hi = mid
        }
    }
    let w = Window::from_overlap([10.0, 8.0], 0.5).unwrap();
    assert_eq!(w.side(), [20.0, 16.0]);
    assert!((w.half_power_wavenumber() - 2.0 * lo / 20.0).abs() < 1e-15);
    assert!((w.transfer([w.half_power_wavenumber(), 0.0]).powi(2) - 0.5).abs() < 1e-14);
}

/// The shells of an `n × n` grid of spacing 1 up to the grid's Nyquist, grouped by |q| into
/// shells of width 2π/n.
fn shells(n: usize) -> Vec<Vec<[f64; 2]>> {
    let dq = std::f64::consts::TAU / n as f64;
    let mut out: Vec<Vec<[f64; 2]>> = Vec::new();
    for a in -(n as i32) / 2..=(n as i32) / 2 {
        for b in 0..=(n as i32) / 2 {
            if b == 0 && a <= 0 {
                continue;
            }
            let q = [a as f64 * dq, b as f64 * dq];
            let s = ((q[0].hypot(q[1]) / dq).round() as usize).max(1) - 1;
            if q[0].hypot(q[1]) <= std::f64::consts::PI {
                if out.len() <= s {
                    out.resize(s + 1, Vec::new());
                }
                out[s].push(q);
            }
        }
    }
    out
}

fn setup() -> WindowedSetup {
    WindowedSetup {
        sampling: Sampling::Windows(Window::from_overlap([1.0, 1.0], 0.5).unwrap()),
        spacing: [1.0, 1.0],
        modulus_ratio: 4.3,
        q_max: None,
        confidence: 0.95,
    }
}

#[test]
fn a_field_without_a_length_is_refused_naming_the_fit() {
    // G ∝ |W|²/q² has no scale: ξ_T is not constrained.
    let v = shells(40);
    let s = setup();
    let Sampling::Windows(w) = s.sampling else {
        unreachable!()
    };
    let g: Vec<f64> = v
        .iter()
        .map(|sh| {
            sh.iter()
                .map(|q| w.transfer(*q).powi(2) / (q[0] * q[0] + q[1] * q[1]))
                .sum::<f64>()
                / sh.len() as f64
        })
        .collect();
    let sigma: Vec<f64> = g.iter().map(|g| 0.01 * g).collect();
    let e = fit_windowed_structure(
        ShellData {
            vectors: &v,
            g: &g,
            sigma: &sigma,
        },
        &s,
    )
    .unwrap_err();
    let Error::FitFailed(m) = e else {
        panic!("{e:?}")
    };
    assert!(
        m.contains("windowed G(q)") && m.contains("does not constrain ξ_T"),
        "{m}"
    );
}

/// A `G(q)` that rises with q is the model with a negative amplitude: refused, not reported.
#[test]
fn a_negative_amplitude_is_refused() {
    let v = shells(40);
    let s = setup();
    let Sampling::Windows(w) = s.sampling else {
        unreachable!()
    };
    // 2 − |W|² S(q) with ξ_T = 3: the windowed model exactly, with A = −1 and N = 2.
    let model = |q: &[f64; 2]| {
        let q2 = q[0] * q[0] + q[1] * q[1];
        let t = 0.5 / (1.0 + 9.0 * q2) + 0.5 / (1.0 + 4.3 * 9.0 * q2);
        2.0 - w.transfer(*q).powi(2) * t
    };
    let g: Vec<f64> = v
        .iter()
        .map(|sh| sh.iter().map(model).sum::<f64>() / sh.len() as f64)
        .collect();
    let sigma: Vec<f64> = g.iter().map(|g| 0.01 * g).collect();
    let data = ShellData {
        vectors: &v,
        g: &g,
        sigma: &sigma,
    };
    let e = fit_windowed_structure(data, &s).unwrap_err();
    assert!(format!("{e}").contains("amplitude is not positive"), "{e}");
}

#[test]
fn too_few_shells_and_bad_windows_are_refused() {
    let v = shells(8);
    let g = vec![1.0; v.len()];
    let sigma = vec![0.1; v.len()];
    let e = fit_windowed_structure(
        ShellData {
            vectors: &v,
            g: &g,
            sigma: &sigma,
        },
        &setup(),
    )
    .unwrap_err();
    assert!(format!("{e}").contains("at least 4 shells"), "{e}");
    for bad in [1.0, -0.1, f64::NAN] {
        assert!(matches!(
            Window::from_overlap([1.0, 1.0], bad),
            Err(Error::InvalidParameter {
                name: "overlap",
                ..
            })
        ));
    }
    assert!(Window::new([0.0, 1.0]).is_err());
    let mut s = setup();
    s.spacing = [1.0, f64::INFINITY];
    let v = shells(40);
    let g = vec![1.0; v.len()];
    let sigma = vec![0.1; v.len()];
    assert!(
        fit_windowed_structure(
            ShellData {
                vectors: &v,
                g: &g,
                sigma: &sigma
            },
            &s
        )
        .is_err()
    );
}

/// The mode formula of physics §5 written out: `T(M, q, t) = (M q² e^{−Mq²t/ζ} − (ζ/τ) e^{−t/τ})
/// / (M² q⁴ − (ζ/τ)²)`.
fn mode(m: f64, q: f64, t: f64, zeta: f64, tau: f64) -> f64 {
    let x = m * q * q;
    (x * (-x * t / zeta).exp() - zeta / tau * (-t / tau).exp()) / (x * x - (zeta / tau).powi(2))
}

#[test]
fn the_windowed_autocorrelation_is_the_window_weighted_mode_integral() {
    use swirl_continuum::window::{WindowPower, window_power, windowed_autocorrelation};
    use swirl_continuum::{ActiveNoise, Cutoff, Elastic};
    let (zeta, tau, b, mu) = (1.0, 20.0, 1.68, 0.51);
    let solid = Elastic::new(
        ActiveNoise::new(zeta, 0.7, tau).unwrap(),
        b,
        mu,
        1.0,
        Cutoff::Paper,
    )
    .unwrap();
    let w = Window::new([3.1, 2.4]).unwrap();
    let qm = solid.q_max();
    let power = WindowPower::new(w, qm).unwrap();
    // Polar midpoint rule over the disk |q| < q_m, directly in (q, θ): the doc's
    // (a² v0² ζ/4πτ) ∫ q dq [T(B+μ) + T(μ)] with |W|² averaged over the angle at each q.
    let (nr, na) = (12000, 240);
    for t in [0.0, 3.0, 40.0] {
        let mut sum = 0.0;
        for i in 0..nr {
            let q = (i as f64 + 0.5) / nr as f64 * qm;
            let modes = mode(b + mu, q, t, zeta, tau) + mode(mu, q, t, zeta, tau);
            let mut ang = 0.0;
            for j in 0..na {
                let th = (j as f64 + 0.5) / na as f64 * std::f64::consts::TAU;
                ang += w.transfer([q * th.cos(), q * th.sin()]).powi(2);
            }
            sum += q * modes * ang / na as f64;
        }
        let direct = sum * qm / nr as f64 * 0.49 * zeta / (4.0 * std::f64::consts::PI * tau);
        let got = windowed_autocorrelation(&solid, &power, t, 1e-10)
            .unwrap()
            .value;
        assert!(
            (got - direct).abs() < 2e-6 * direct.abs().max(1e-3 * got.abs()),
            "t = {t}: {got} vs {direct}"
        );
    }
    // The angular mean power against a plain midpoint sum over the full circle.
    for q in [0.2, 1.3, 4.0] {
        let n = 20000;
        let direct: f64 = (0..n)
            .map(|j| {
                let th = (j as f64 + 0.5) / n as f64 * std::f64::consts::TAU;
                w.transfer([q * th.cos(), q * th.sin()]).powi(2)
            })
            .sum::<f64>()
            / n as f64;
        assert!((window_power(&w, q) - direct).abs() < 1e-12, "q = {q}");
        // The table (cubic Hermite, h = q_m/4096: h⁴ w̄⁗/384 ≈ 1e-13 here).
        assert!(
            (power.at(q) - direct).abs() < 1e-7,
            "q = {q}: table {}",
            power.at(q)
        );
    }
    // A window far below the cell size sees every mode: the plain autocorrelation.
    let tiny = WindowPower::new(Window::new([1e-6, 1e-6]).unwrap(), qm).unwrap();
    for t in [0.0, 5.0] {
        let plain = swirl_continuum::velocity_autocorrelation_with(&solid, t, 1e-10)
            .unwrap()
            .value;
        let got = windowed_autocorrelation(&solid, &tiny, t, 1e-10)
            .unwrap()
            .value;
        assert!(
            (got - plain).abs() < 1e-9 * plain.abs(),
            "t = {t}: {got} vs {plain}"
        );
    }
}

#[test]
fn the_jackknife_by_hand() {
    use swirl_continuum::fits::{Fit, jackknife};
    // Samples 1, e, e²: logs 0, 1, 2, mean 1, SE² = (2/3)(1 + 0 + 1) = 4/3; t_2(0.975) = 4.302653.
    let f = Fit {
        value: 2.0,
        standard_error: 0.1,
        interval: [1.9, 2.1],
        reduced_chi_squared: 1.3,
        points: 7,
    };
    let e = std::f64::consts::E;
    let j = jackknife(&f, &[1.0, e, e * e], 0.95).unwrap();
    let se = (4.0f64 / 3.0).sqrt();
    assert!((j.standard_error - 2.0 * se).abs() < 1e-14);
    let t = 4.302_652_729_911_275;
    assert!((j.interval[0] - 2.0 * (-t * se).exp()).abs() < 1e-9);
    assert!((j.interval[1] - 2.0 * (t * se).exp()).abs() < 1e-6);
    assert_eq!((j.value, j.reduced_chi_squared, j.points), (2.0, 1.3, 7));
}

fn fitted(xi: f64, amplitude: f64, floor: f64) -> swirl_continuum::window::WindowedModel {
    swirl_continuum::window::WindowedModel {
        xi_transverse: xi,
        amplitude,
        floor,
    }
}

/// The factorised covariance equals the plain double sum `Σ_q G(q) e^{iq·Δ}/(P² N)` over the
/// padded lattice, complex exponentials and all, to rounding.
#[test]
fn the_windowed_correlation_is_the_lattice_sum() {
    use swirl_continuum::window::{CORRELATION_PADDING, windowed_correlation, windowed_shape};
    let mut s = setup();
    s.spacing = [1.0, 1.3];
    s.sampling = Sampling::Windows(Window::from_overlap(s.spacing, 0.5).unwrap());
    let (nx, ny) = (6usize, 5usize);
    let fit = fitted(2.0, 0.8, 0.05);
    let c = windowed_correlation(&s, &fit, [nx, ny]).unwrap();
    let p = CORRELATION_PADDING;
    let (mx, my) = (p * nx, p * ny);
    for ly in 0..ny {
        for lx in 0..nx {
            let (mut re, mut im) = (0.0, 0.0);
            for m in -(mx as i64) / 2..(mx as i64 + 1) / 2 {
                for n in -(my as i64) / 2..(my as i64 + 1) / 2 {
                    let q = [
                        std::f64::consts::TAU * m as f64 / (mx as f64 * s.spacing[0]),
                        std::f64::consts::TAU * n as f64 / (my as f64 * s.spacing[1]),
                    ];
                    let g = 0.8 * windowed_shape(&s, &[q], 2.0) + 0.05;
                    let phase = q[0] * lx as f64 * s.spacing[0] + q[1] * ly as f64 * s.spacing[1];
                    re += g * phase.cos();
                    im += g * phase.sin();
                }
            }
            let direct = re / (mx * my) as f64;
            let got = c[ly * nx + lx];
            assert!(
                (got - direct).abs() < 1e-13,
                "({lx}, {ly}): {got} vs {direct}"
            );
            assert!(im.abs() / ((mx * my) as f64) < 1e-13);
        }
    }
    // The floor is white: it adds N at Δ = 0 and nothing elsewhere.
    let without = windowed_correlation(&s, &fitted(2.0, 0.8, 0.0), [nx, ny]).unwrap();
    assert!((c[0] - without[0] - 0.05).abs() < 1e-14);
    assert!((c[7] - without[7]).abs() < 1e-14);
}

/// Point samples of the continuum: the covariance is the continuum's real-space
/// `A Δx Δy Σ_{L,T} ½ K0(r/ξ)/(2π ξ²)` (the Fourier pair of `1/(1 + ξ²q²)`). The tolerance is the
/// model's discretisation, not statistics: the aliases stop at `|q_x|, |q_y| < 5π/Δ`, and the
/// tail of `S ~ 1/q²` beyond that is worst along the axes (measured 6.6e-4 at r = 2Δ, 2e-4 at
/// 8Δ, below 1e-6 off the axes).
#[test]
fn point_samples_give_the_continuums_k0_form() {
    use swirl_continuum::window::windowed_correlation;
    let mut s = setup();
    s.sampling = Sampling::Points;
    let (xi_t, a) = (5.0, 1.0);
    let xi_l = (4.3f64).sqrt() * xi_t;
    let c = windowed_correlation(&s, &fitted(xi_t, a, 0.0), [64, 64]).unwrap();
    let k0 = |r: f64, xi: f64| {
        0.5 * swirl_continuum::bessel::k0(r / xi) / (std::f64::consts::TAU * xi * xi)
    };
    for (lx, ly, tolerance) in [
        (2usize, 0usize, 2e-3),
        (3, 4, 1e-5),
        (8, 0, 1e-3),
        (10, 10, 1e-5),
        (20, 5, 1e-5),
    ] {
        let r = (lx as f64).hypot(ly as f64);
        let exact = a * (k0(r, xi_l) + k0(r, xi_t));
        let got = c[ly * 64 + lx];
        assert!(
            (got / exact - 1.0).abs() < tolerance,
            "r = {r}: {got} vs {exact}"
        );
    }
}
