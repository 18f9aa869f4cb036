//! G(q) from snapshots against exact cases: uncorrelated velocities, a plane wave, and the
//! direct sum with trig calls.

use rand::SeedableRng;
use rand_distr::{Distribution, Normal, Uniform};
use rand_pcg::Pcg64;
use swirl_analysis::{Snapshot, TrajectoryObservable, VelocityStructure};
use swirl_geometry::{PeriodicBox, Vec2};

#[test]
fn uncorrelated_velocities_give_flat_g() {
    let b = PeriodicBox::new(30.0, 25.0).unwrap();
    let mut rng = Pcg64::seed_from_u64(4);
    let (ux, uy) = (
        Uniform::new(0.0, 30.0).unwrap(),
        Uniform::new(0.0, 25.0).unwrap(),
    );
    let normal = Normal::new(0.0, 0.7).unwrap();
    let mut g = VelocityStructure::new(b, 2.0).unwrap();
    for _ in 0..200 {
        let pos: Vec<Vec2> = (0..400)
            .map(|_| Vec2::new(ux.sample(&mut rng), uy.sample(&mut rng)))
            .collect();
        let vel: Vec<Vec2> = (0..400)
            .map(|_| Vec2::new(normal.sample(&mut rng), normal.sample(&mut rng)))
            .collect();
        g.accumulate(&Snapshot::new(&pos, &vel)).unwrap();
    }
    let r = g.result(20).unwrap();
    // <|v(q)|²> = <|v|²> = 2·0.49 for every q; count how many shells lie within 3 SE.
    let within = r
        .mean
        .iter()
        .zip(&r.standard_error)
        .filter(|(m, se)| (*m - 0.98).abs() <= 3.0 * *se)
        .count();
    assert!(
        within as f64 >= 0.97 * r.mean.len() as f64,
        "{within} of {}",
        r.mean.len()
    );
}

#[test]
fn plane_wave_puts_all_weight_on_its_vector_and_matches_the_direct_sum() {
    // v_j = u cos(k·r_j) on a grid of 20 × 16 points: v(q) = N^{1/2} u/2 at q = ±k.
    let b = PeriodicBox::new(20.0, 16.0).unwrap();
    let tau = std::f64::consts::TAU;
    let k = Vec2::new(tau * 3.0 / 20.0, tau * 2.0 / 16.0);
    let u = Vec2::new(-2.0, 3.0) / 13f64.sqrt();
    let pos: Vec<Vec2> = (0..320)
        .map(|i| Vec2::new((i % 20) as f64 + 0.5, (i / 20) as f64 + 0.25))
        .collect();
    let vel: Vec<Vec2> = pos.iter().map(|r| u * k.dot(r).cos()).collect();
    let mut g = VelocityStructure::new(b, 3.0).unwrap();
    g.accumulate(&Snapshot::new(&pos, &vel)).unwrap();
    // Per-vector check through shells: only the shell containing k carries weight, and there
    // exactly N|u|²/4 / count.
    let lat = g.lattice().clone();
    let ks = lat
        .vectors()
        .iter()
        .position(|q| (q - k).norm() < 1e-12)
        .unwrap();
    let shell = lat.shell_of()[ks] as usize;
    let last = g.last().unwrap();
    for (s, &v) in last.iter().enumerate() {
        let want = if s == shell {
            320.0 / 4.0 / lat.shells()[s].count as f64
        } else {
            0.0
        };
        assert!((v - want).abs() < 1e-9, "shell {s}: {v} vs {want}");
    }
    // Random data: the recurrence equals the direct sum with trig calls to 1e-12.
    let mut rng = Pcg64::seed_from_u64(9);
    let uni = Uniform::new(-50.0, 50.0).unwrap();
    let pos: Vec<Vec2> = (0..300)
        .map(|_| Vec2::new(uni.sample(&mut rng), uni.sample(&mut rng)))
        .collect();
    let vel: Vec<Vec2> = (0..300)
        .map(|_| Vec2::new(uni.sample(&mut rng), uni.sample(&mut rng)) / 50.0)
        .collect();
    let mut g = VelocityStructure::new(b, 3.0).unwrap();
    g.accumulate(&Snapshot::new(&pos, &vel)).unwrap();
    let mut direct = vec![0.0; lat.vectors().len()];
    for (d, q) in direct.iter_mut().zip(lat.vectors()) {
        let (mut a, mut bb) = ([0.0; 2], [0.0; 2]);
        for (r, v) in pos.iter().zip(&vel) {
            let (s, c) = q.dot(r).sin_cos();
            a[0] += c * v.x;
            a[1] += s * v.x;
            bb[0] += c * v.y;
            bb[1] += s * v.y;
        }
        *d = (a[0] * a[0] + a[1] * a[1] + bb[0] * bb[0] + bb[1] * bb[1]) / 300.0;
    }
    let want = lat.radial_average(&direct);
    for (x, y) in g.last().unwrap().iter().zip(&want) {
        assert!((x - y).abs() <= 1e-12 * y.abs().max(1.0), "{x} vs {y}");
    }
}

#[test]
fn bad_input_is_a_typed_error() {
    let b = PeriodicBox::square(10.0).unwrap();
    let mut g = VelocityStructure::new(b, 2.0).unwrap();
    assert!(g.accumulate(&Snapshot::new(&[Vec2::zeros()], &[])).is_err());
    assert!(g.accumulate(&Snapshot::new(&[], &[])).is_err());
    assert!(
        g.accumulate(&Snapshot::new(
            &[Vec2::new(f64::NAN, 0.0)],
            &[Vec2::zeros()]
        ))
        .is_err()
    );
    assert!(g.result(2).is_err(), "no snapshots yet");
}
