//! Criterion benchmarks: G(q) and real-space C_vv of one snapshot (N = 3183 in the paper's
//! 100 × 100 box), and a 54 × 40 PIV series of 288 frames (G(q), C_vv, autocorrelation).

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use swirl_analysis::{
    FieldSeries, GridCorrelation, GridStructure, Snapshot, TrajectoryObservable,
    VelocityCorrelation, VelocityStructure, synthetic_field,
};
use swirl_geometry::{PeriodicBox, Vec2};

fn structure(c: &mut Criterion) {
    let b = PeriodicBox::square(100.0).unwrap();
    let mut rng = Pcg64::seed_from_u64(1);
    let pos: Vec<Vec2> = (0..3183)
        .map(|_| Vec2::new(100.0 * rng.random::<f64>(), 100.0 * rng.random::<f64>()))
        .collect();
    let vel: Vec<Vec2> = (0..3183)
        .map(|_| Vec2::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5))
        .collect();
    let mut g = VelocityStructure::new(b, std::f64::consts::PI).unwrap();
    c.bench_function("velocity_structure_3183_q_le_pi", |bch| {
        bch.iter(|| g.accumulate(&Snapshot::new(&pos, &vel)).unwrap())
    });
    let mut cvv = VelocityCorrelation::new(b, 25.0, 0.5).unwrap();
    c.bench_function("velocity_correlation_3183_r_le_25", |bch| {
        bch.iter(|| cvv.accumulate(&Snapshot::new(&pos, &vel)).unwrap())
    });
}

fn piv_series(c: &mut Criterion) {
    // The paper's PIV: 54 × 40 vectors 16 µm apart, 288 frames (48 h every 10 min).
    let g = |q: f64| 0.5 / (1.0 + 400.0 * q * q);
    let frames: Vec<_> = (0..288)
        .map(|s| synthetic_field(54, 40, [16.0, 16.0], g, g, s).unwrap())
        .collect();
    let series = FieldSeries::new(frames, 1.0 / 6.0).unwrap();
    let first = &series.frames()[0];
    c.bench_function("piv_54x40x288_g_cvv_autocorrelation", |bch| {
        bch.iter(|| {
            let mut gs = GridStructure::new(first, std::f64::consts::PI / 16.0, true).unwrap();
            let mut cs = GridCorrelation::new(first, 300.0, 16.0).unwrap();
            for f in series.frames() {
                gs.accumulate(f).unwrap();
                cs.accumulate(f).unwrap();
            }
            let a = series.velocity_autocorrelation(144, 12).unwrap();
            (gs.result(12).unwrap(), cs.result(12).unwrap(), a)
        })
    });
}

criterion_group!(benches, structure, piv_series);
criterion_main!(benches);
