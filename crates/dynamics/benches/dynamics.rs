//! Criterion benchmarks: one full Euler–Maruyama (and Heun) step of soft disks at φ = 1.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use swirl_dynamics::{Drive, Integrator, Scheme, State, soft_disk_packing};
use swirl_models::SoftDisks;

fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group("soft_disk_step");
    // Box side 100 at φ = 1: N = 3183 (the paper's system), relaxed once.
    let p = soft_disk_packing(100.0, 1.0, 0.3, 1.0, 1, 1e-8).unwrap();
    for scheme in [Scheme::EulerMaruyama, Scheme::Heun] {
        let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0).unwrap();
        let drive = Drive::from_effective_temperature(1.0, 0.005, 20.0).unwrap();
        let mut integ = Integrator::new(drive, 0.01, scheme, 1).unwrap();
        let mut state = State::new(p.positions.clone(), 1).unwrap();
        g.bench_with_input(
            BenchmarkId::new(format!("{scheme:?}"), p.radii.len()),
            &(),
            |b, _| b.iter(|| integ.step(&mut state, &mut disks).unwrap()),
        );
    }
    g.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
