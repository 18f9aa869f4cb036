//! Criterion benchmarks: neighbour-list build and periodic tessellation at N = 3183, 10⁴, 10⁵.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use std::hint::black_box;
use swirl_geometry::{NeighbourList, PeriodicBox, Tessellation, Vec2};

/// `n` uniform random points in a square box at number density `rho`.
fn random_points(n: usize, rho: f64, seed: u64) -> (PeriodicBox, Vec<Vec2>) {
    let l = (n as f64 / rho).sqrt();
    let mut rng = Pcg64::seed_from_u64(seed);
    let pts = (0..n)
        .map(|_| Vec2::new(rng.random::<f64>() * l, rng.random::<f64>() * l))
        .collect();
    (PeriodicBox::square(l).unwrap(), pts)
}

fn neighbour_list(c: &mut Criterion) {
    let mut g = c.benchmark_group("neighbour_list_rebuild");
    // Soft disks of the paper: mean radius 1, φ = 1 → ρ = 1/π; contact range 2·1.15, skin 0.3.
    for n in [3183usize, 10_000, 100_000] {
        let (b, pts) = random_points(n, 1.0 / std::f64::consts::PI, 1);
        let mut list = NeighbourList::new(2.3, 0.3).unwrap();
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |bench, _| {
            bench.iter(|| list.rebuild(&b, black_box(&pts)).unwrap())
        });
    }
    g.finish();
}

fn tessellation(c: &mut Criterion) {
    let mut g = c.benchmark_group("periodic_tessellation");
    g.sample_size(20);
    for n in [3183usize, 10_000, 100_000] {
        let (b, pts) = random_points(n, 1.0, 2);
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |bench, _| {
            bench.iter(|| Tessellation::periodic(&b, black_box(&pts)).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, neighbour_list, tessellation);
criterion_main!(benches);
