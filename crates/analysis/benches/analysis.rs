//! Criterion benchmarks: G(q) of one snapshot, N = 3183, all shells up to q = π.

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use swirl_analysis::VelocityStructure;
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
        bch.iter(|| g.accumulate(&pos, &vel).unwrap())
    });
}

criterion_group!(benches, structure);
criterion_main!(benches);
