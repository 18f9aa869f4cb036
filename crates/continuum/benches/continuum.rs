//! Criterion benchmarks: K0 per call, and the velocity autocorrelation at one lag across
//! relative tolerances (the error-vs-time table is `cargo xtask bench`'s).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use swirl_continuum::*;

fn k0(c: &mut Criterion) {
    let xs: Vec<f64> = (0..64).map(|k| 1e-3 * 1.2f64.powi(k)).collect();
    c.bench_function("k0_per_call", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) & 63;
            bessel::k0(black_box(xs[i]))
        })
    });
}

fn autocorrelation(c: &mut Criterion) {
    let noise = ActiveNoise::new(1.0, 1.0, 20.0).unwrap();
    let p = Elastic::new(noise, 1.684, 0.51, 1.0, Cutoff::Paper).unwrap();
    let mut g = c.benchmark_group("velocity_autocorrelation_t1");
    for tol in [1e-6, 1e-8, 1e-10, 1e-12] {
        g.bench_with_input(BenchmarkId::from_parameter(tol), &tol, |b, &tol| {
            b.iter(|| velocity_autocorrelation_with(&p, black_box(1.0), tol).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, k0, autocorrelation);
criterion_main!(benches);
