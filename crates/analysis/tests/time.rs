//! Time correlations against exact results: an Ornstein–Uhlenbeck (AR(1)) velocity series,
//! Brownian motion (MSD = 4Dt, F_s = e^{−Dq²t}), a cell crossing a periodic box, and τ_α on an
//! exactly known F_s.

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64;
use swirl_analysis::*;
use swirl_geometry::{PeriodicBox, Vec2};

#[test]
fn ornstein_uhlenbeck_autocorrelation_is_exponential() {
    // Each component: x' = ρx + sqrt(1 − ρ²) ξ, stationary variance 1, so <v(t)·v(0)> = 2ρ^l.
    let (cells, frames, dt, tau) = (400, 2000, 0.1f64, 1.0f64);
    let rho = (-dt / tau).exp();
    let kick = (1.0 - rho * rho).sqrt();
    let mut rng = Pcg64::seed_from_u64(1);
    let unit = Normal::new(0.0, 1.0).unwrap();
    let mut v: Vec<Vec2> = (0..cells)
        .map(|_| Vec2::new(unit.sample(&mut rng), unit.sample(&mut rng)))
        .collect();
    let mut acf = VelocityAutocorrelation::new();
    for _ in 0..frames {
        acf.accumulate(&Snapshot::new(&[], &v)).unwrap();
        for x in &mut v {
            *x = *x * rho + Vec2::new(unit.sample(&mut rng), unit.sample(&mut rng)) * kick;
        }
    }
    let c = acf.result(Lags::new(40, dt)).unwrap();
    for l in [0, 1, 3, 10, 20, 40] {
        let want = 2.0 * rho.powi(l as i32);
        assert!(
            (c.value[l] - want).abs() <= 3.0 * c.standard_error[l],
            "lag {l}: {} ± {} vs {want}",
            c.value[l],
            c.standard_error[l]
        );
    }
    assert!((c.lag[10] - 1.0).abs() < 1e-15);
    assert!((c.normalised()[0] - 1.0).abs() < 1e-15);
}

#[test]
fn brownian_msd_and_self_intermediate_scattering() {
    let (cells, frames, dt, d) = (1000, 400, 0.1f64, 0.5f64);
    let step = (2.0 * d * dt).sqrt();
    let mut rng = Pcg64::seed_from_u64(2);
    let unit = Normal::new(0.0, 1.0).unwrap();
    let mut r = vec![Vec2::zeros(); cells];
    let mut traj = Displacements::new(None);
    for _ in 0..frames {
        traj.accumulate(&Snapshot::new(&r, &[])).unwrap();
        for x in &mut r {
            *x += Vec2::new(unit.sample(&mut rng), unit.sample(&mut rng)) * step;
        }
    }
    let q = 2.0;
    let vectors = isotropic_wave_vectors(q, 8);
    let lags = Lags::new(50, dt);
    // Drift removed (the default), each path is Δ_j − N⁻¹Σ_k Δ_k, of variance (1 − 1/N) times
    // that of Δ_j: MSD = 4Dt(1 − 1/N), F_s = e^{−Dq²t(1 − 1/N)}; kept, the textbook values.
    for (traj, shrink) in [
        (traj.clone(), 1.0 - 1.0 / cells as f64),
        (traj.clone().keep_drift(true), 1.0),
    ] {
        let msd = traj.mean_square_displacement(lags).unwrap();
        let fs = traj.self_intermediate_scattering(&vectors, lags).unwrap();
        for l in [1, 5, 20, 50] {
            let t = l as f64 * dt;
            let want = 4.0 * d * t * shrink;
            assert!(
                (msd.value[l] - want).abs() <= 3.0 * msd.standard_error[l],
                "MSD lag {l}: {} ± {} vs {want}",
                msd.value[l],
                msd.standard_error[l]
            );
            let want = (-d * q * q * t * shrink).exp();
            assert!(
                (fs.value[l] - want).abs() <= 3.0 * fs.standard_error[l],
                "F_s lag {l}: {} vs {want}",
                fs.value[l]
            );
        }
        // Lag 0 is an identity: no displacement, |e^{iθ}|² = 1.
        assert_eq!((msd.value[0], msd.standard_error[0]), (0.0, 0.0));
        assert_eq!((fs.value[0], fs.standard_error[0]), (1.0, 0.0));
    }
    let fs = traj.self_intermediate_scattering(&vectors, lags).unwrap();
    // τ_α: e^{−Dq²t} = 1/2 at t = ln 2/2 ≈ 0.35.
    match relaxation_time(&fs) {
        Relaxation::Reached(t) => assert!((t - 0.4).abs() < 1e-12, "{t}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_cell_crossing_the_box_is_unwrapped() {
    let b = PeriodicBox::new(5.0, 4.0).unwrap();
    let v = Vec2::new(0.7, -0.3);
    // One cell is its own centre of mass: keep the drift to see its motion.
    let mut traj = Displacements::new(Some(b)).keep_drift(true);
    for k in 0..60 {
        let raw = Vec2::new(1.0, 2.0) + v * k as f64;
        // Folded into the box, as a simulation writing wrapped coordinates would.
        let wrapped = Vec2::new(raw.x.rem_euclid(5.0), raw.y.rem_euclid(4.0));
        traj.accumulate(&Snapshot::new(&[wrapped], &[])).unwrap();
    }
    let msd = traj
        .mean_square_displacement(Lags::new(30, 1.0).with_blocks(3))
        .unwrap();
    for l in 0..=30 {
        let want = v.norm_squared() * (l * l) as f64;
        assert!(
            (msd.value[l] - want).abs() <= 1e-9 * want.max(1.0),
            "lag {l}: {} vs {want}",
            msd.value[l]
        );
    }
    let last = traj.unwrapped().last().unwrap()[0];
    assert!((last - (Vec2::new(1.0, 2.0) + v * 59.0)).norm() < 1e-12);
}

#[test]
fn relaxation_time_of_a_known_function() {
    let lag: Vec<f64> = (0..50).map(|l| l as f64 * 0.1).collect();
    let f = TimeCorrelation {
        value: lag.iter().map(|t| (-t / 2.0).exp()).collect(),
        standard_error: vec![0.0; 50],
        lag: lag.clone(),
        blocks: vec![10; 50],
        origins: vec![100; 50],
        cells: 1,
    };
    // e^{−t/2} < 1/2 first at t = 1.4 (2 ln 2 = 1.386).
    assert_eq!(relaxation_time(&f), Relaxation::Reached(lag[14]));
    let slow = TimeCorrelation {
        value: lag.iter().map(|t| (-t / 100.0).exp()).collect(),
        standard_error: vec![0.0; 50],
        lag,
        blocks: vec![10; 50],
        origins: vec![100; 50],
        cells: 1,
    };
    assert_eq!(relaxation_time(&slow), Relaxation::AtLeast(4.9));
}

#[test]
fn bad_input_is_a_typed_error() {
    let mut acf = VelocityAutocorrelation::new();
    acf.accumulate(&Snapshot::new(&[], &[Vec2::zeros(), Vec2::zeros()]))
        .unwrap();
    assert!(
        acf.accumulate(&Snapshot::new(&[], &[Vec2::zeros()]))
            .is_err()
    );
    assert!(
        acf.accumulate(&Snapshot::new(
            &[],
            &[Vec2::zeros(), Vec2::new(f64::NAN, 0.0)]
        ))
        .is_err()
    );
    assert!(acf.result(Lags::new(5, 1.0)).is_err(), "not enough frames");
    let mut d = Displacements::new(None);
    assert!(d.accumulate(&Snapshot::new(&[], &[])).is_err());
    d.accumulate(&Snapshot::new(&[Vec2::zeros()], &[])).unwrap();
    assert!(
        d.self_intermediate_scattering(&[], Lags::new(0, 1.0))
            .is_err()
    );
}

/// The observables that follow cells by index refuse snapshots with ids (cells that divide are
/// not followed yet); the instantaneous ones take them, and the ids change nothing.
#[test]
fn snapshots_with_ids_are_refused_where_cells_are_followed_by_index() {
    let (p, v) = (
        [Vec2::new(1.0, 2.0), Vec2::new(3.0, 1.0)],
        [Vec2::new(0.5, 0.0); 2],
    );
    let ids = [7u64, 9];
    let with_ids = Snapshot {
        ids: Some(&ids),
        ..Snapshot::new(&p, &v)
    };
    assert!(
        VelocityAutocorrelation::new()
            .accumulate(&with_ids)
            .is_err()
    );
    assert!(Displacements::new(None).accumulate(&with_ids).is_err());
    let mut h = SpeedDistribution::new(10, 4.0).unwrap();
    h.accumulate(&with_ids).unwrap();
    let mut plain = SpeedDistribution::new(10, 4.0).unwrap();
    plain.accumulate(&Snapshot::new(&p, &v)).unwrap();
    assert_eq!(h.result().unwrap().density, plain.result().unwrap().density);
}
