//! The fits recover known parameters from synthetic data made by the same formulas plus Gaussian
//! noise: the 95 % intervals cover the truth in 95 % of data sets (within 3 binomial standard
//! errors), and the reported standard error matches the scatter of the fitted values.

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64;
use swirl_continuum::fits::{FitOptions, fit_correlation_length, fit_persistence_time};
use swirl_continuum::*;

/// PIV-like units: cell radius 11 µm, ξ_T = 30 µm, (B+μ)/μ = 4.3, τ = 2.5 h.
const A: f64 = 11.0;
const XI_T: f64 = 30.0;
const TAU: f64 = 2.5;

fn opts() -> FitOptions {
    FitOptions {
        cell_size: A,
        ..FitOptions::default()
    }
}

fn solid() -> Elastic {
    let noise = ActiveNoise::new(1.0, 1.0, TAU).unwrap();
    let mu = XI_T * XI_T / TAU;
    Elastic::new(noise, 3.3 * mu, mu, A, Cutoff::Paper).unwrap()
}

fn coverage_and_scatter(fits: &[(f64, [f64; 2], f64)], truth: f64) -> (f64, f64) {
    let n = fits.len() as f64;
    let covered = fits
        .iter()
        .filter(|f| f.1[0] <= truth && truth <= f.1[1])
        .count() as f64;
    let mean = fits.iter().map(|f| f.0).sum::<f64>() / n;
    let sd = (fits.iter().map(|f| (f.0 - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let se = fits.iter().map(|f| f.2).sum::<f64>() / n;
    (covered / n, sd / se)
}

#[test]
fn correlation_length_is_recovered() {
    let p = solid();
    let msv = mean_square_velocity(&p);
    // Wave numbers of a 54 × 40 grid of 16 µm spacing: 2π/864 µm⁻¹ up to near Nyquist.
    let q: Vec<f64> = (1..=30).map(|k| k as f64 * 0.0065).collect();
    let clean: Vec<f64> = q
        .iter()
        .map(|&q| velocity_structure(&p, q).unwrap() / msv)
        .collect();
    let sigma: Vec<f64> = clean.iter().map(|g| 0.03 * g).collect();
    let mut rng = Pcg64::seed_from_u64(7);
    let unit = Normal::new(0.0, 1.0).unwrap();
    let mut fits = Vec::new();
    for _ in 0..200 {
        let g: Vec<f64> = clean
            .iter()
            .zip(&sigma)
            .map(|(g, s)| g + s * unit.sample(&mut rng))
            .collect();
        let f = fit_correlation_length(&q, &g, Some(&sigma), &opts()).unwrap();
        let x = f.xi_transverse;
        fits.push((x.value, x.interval, x.standard_error));
        // v0/v̄ follows from the <v²> formula at the fitted ξ_T.
        let expected_ratio = (1.0 / (msv / p.noise().speed().powi(2))).sqrt();
        assert!((f.speed_ratio / expected_ratio - 1.0).abs() < 0.2);
    }
    let (coverage, ratio) = coverage_and_scatter(&fits, XI_T);
    let band = 3.0 * (0.95f64 * 0.05 / 200.0).sqrt();
    assert!((coverage - 0.95).abs() <= band, "coverage {coverage}");
    assert!(
        (ratio - 1.0).abs() <= 0.15,
        "scatter / reported error = {ratio}"
    );
    // Noise-free data give the truth.
    let f = fit_correlation_length(&q, &clean, None, &opts()).unwrap();
    assert!((f.xi_transverse.value / XI_T - 1.0).abs() < 1e-6);
}

#[test]
fn persistence_time_is_recovered() {
    let p = solid();
    let c0 = velocity_autocorrelation(&p, 0.0).unwrap().value;
    // A frame every 10 min for 10 h.
    let t: Vec<f64> = (1..=60).map(|k| k as f64 / 6.0).collect();
    let clean: Vec<f64> = t
        .iter()
        .map(|&t| velocity_autocorrelation(&p, t).unwrap().value / c0)
        .collect();
    let sigma = vec![0.01; t.len()];
    let mut rng = Pcg64::seed_from_u64(11);
    let unit = Normal::new(0.0, 1.0).unwrap();
    let mut fits = Vec::new();
    for _ in 0..60 {
        let c: Vec<f64> = clean
            .iter()
            .zip(&sigma)
            .map(|(c, s)| c + s * unit.sample(&mut rng))
            .collect();
        let f = fit_persistence_time(&t, &c, Some(&sigma), XI_T, &opts()).unwrap();
        let x = f.persistence_time;
        assert!(
            (f.shear_over_friction - XI_T * XI_T / x.value).abs() < 1e-9 * f.shear_over_friction
        );
        fits.push((x.value, x.interval, x.standard_error));
    }
    let (coverage, ratio) = coverage_and_scatter(&fits, TAU);
    let band = 3.0 * (0.95f64 * 0.05 / 60.0).sqrt();
    assert!((coverage - 0.95).abs() <= band, "coverage {coverage}");
    assert!(
        (ratio - 1.0).abs() <= 0.3,
        "scatter / reported error = {ratio}"
    );
    let f = fit_persistence_time(&t, &clean, None, XI_T, &opts()).unwrap();
    assert!((f.persistence_time.value / TAU - 1.0).abs() < 1e-5);
}

#[test]
fn bad_fit_input_is_a_typed_error() {
    let o = opts();
    assert!(fit_correlation_length(&[0.1], &[1.0], None, &o).is_err());
    assert!(fit_correlation_length(&[0.1, 0.2], &[1.0], None, &o).is_err());
    assert!(fit_correlation_length(&[0.1, f64::NAN], &[1.0, 0.5], None, &o).is_err());
    assert!(fit_correlation_length(&[0.1, 0.2], &[1.0, 0.5], Some(&[0.1, -1.0]), &o).is_err());
    let bad = FitOptions {
        modulus_ratio: 0.5,
        ..o
    };
    assert!(fit_correlation_length(&[0.1, 0.2], &[1.0, 0.5], None, &bad).is_err());
    // Flat data cannot fix ξ_T: the optimum runs to the edge of the range, which is reported.
    let q: Vec<f64> = (1..10).map(|k| k as f64 * 0.01).collect();
    let flat = vec![0.0; q.len()];
    assert!(matches!(
        fit_correlation_length(&q, &flat, None, &o),
        Err(Error::FitFailed(_))
    ));
}
