//! Criterion benchmarks: soft-disk forces (with neighbour-list upkeep) at the paper's density.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use std::hint::black_box;
use swirl_geometry::PeriodicBox;
use swirl_models::{Potential, SoftDisks, Vec2};

/// `n` disks, radii uniform in [0.85, 1.15], at φ = 1 (box side from Σπσ² = L²), random positions.
fn disks(n: usize) -> (SoftDisks<PeriodicBox>, Vec<Vec2>) {
    let mut rng = Pcg64::seed_from_u64(3);
    let radii: Vec<f64> = (0..n).map(|_| 0.85 + 0.3 * rng.random::<f64>()).collect();
    let area: f64 = radii.iter().map(|r| std::f64::consts::PI * r * r).sum();
    let l = area.sqrt();
    let pos = (0..n)
        .map(|_| Vec2::new(rng.random::<f64>() * l, rng.random::<f64>() * l))
        .collect();
    (
        SoftDisks::new(PeriodicBox::square(l).unwrap(), radii, 1.0).unwrap(),
        pos,
    )
}

fn forces(c: &mut Criterion) {
    let mut g = c.benchmark_group("soft_disk_forces");
    for n in [3183usize, 100_000] {
        let (mut p, pos) = disks(n);
        let mut f = vec![Vec2::zeros(); n];
        // Warm the neighbour list: a step in a run only checks displacements.
        p.forces(&pos, &mut f).unwrap();
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| p.forces(black_box(&pos), &mut f).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, forces);
criterion_main!(benches);
