//! Criterion benchmarks: one full Euler–Maruyama (and Heun) step of soft disks at φ = 1, at the
//! paper's N = 3183 and at N = 10⁵ on one and two threads; one SPV step at N = 3183.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use swirl_dynamics::{
    Drive, Integrator, Scheme, SpvRecipe, State, soft_disk_packing, spv_periodic_packing,
};
use swirl_models::{PaperBoundary, SoftDisks, Vec2};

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

/// 10⁵ disks at φ = 1 (random positions, so the step is all overlaps: the cost, not the physics).
fn step_large(c: &mut Criterion) {
    use rand::{RngExt, SeedableRng};
    let mut g = c.benchmark_group("soft_disk_step_1e5");
    g.sample_size(20);
    let n = 100_000;
    let l = (n as f64 * std::f64::consts::PI).sqrt();
    let b = swirl_geometry::PeriodicBox::square(l).unwrap();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(2);
    let pos: Vec<Vec2> = (0..n)
        .map(|_| Vec2::new(rng.random::<f64>() * l, rng.random::<f64>() * l))
        .collect();
    let radii: Vec<f64> = (0..n).map(|_| 0.85 + 0.3 * rng.random::<f64>()).collect();
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut disks = SoftDisks::new(b, radii.clone(), 1.0).unwrap();
        let drive = Drive::from_effective_temperature(1.0, 0.005, 20.0).unwrap();
        let mut integ = Integrator::new(drive, 0.001, Scheme::EulerMaruyama, 1).unwrap();
        let mut state = State::new(pos.clone(), 1).unwrap();
        g.bench_with_input(BenchmarkId::new("threads", threads), &(), |bch, _| {
            pool.install(|| bch.iter(|| integ.step(&mut state, &mut disks).unwrap()))
        });
    }
    g.finish();
}

/// One Euler–Maruyama step of the paper's SPV cells (N = 3183, p0 = 3.6), periodic.
fn step_spv(c: &mut Criterion) {
    let p = spv_periodic_packing(&SpvRecipe::paper(3183), 1, 1e-6).unwrap();
    let mut spv = p.potential(PaperBoundary::default()).unwrap();
    let drive = Drive::from_effective_temperature(1.0, 0.005, 20.0).unwrap();
    let mut integ = Integrator::new(drive, 0.01, Scheme::EulerMaruyama, 1).unwrap();
    let mut state = State::new(p.positions.clone(), 1).unwrap();
    c.bench_function("spv_step/3183", |b| {
        b.iter(|| integ.step(&mut state, &mut spv).unwrap())
    });
}

/// 100 steps (one division attempt) of the paper's soft disks (N = 3183 at the start) dividing
/// and extruded at the homeostatic rates of a 48 h cell cycle at dt = 0.001 h (a = dt/48 per
/// step, d = 4a, phase-in over 1000 steps, so newborns are phasing in all the time), against 100
/// steps with N fixed of a copy of the same cells at the same moment: both benchmarks advance
/// the one dividing system, so they see the same N and density. The goal is a ratio ≤ 1.2.
fn step_dividing(c: &mut Criterion) {
    use std::time::{Duration, Instant};
    use swirl_dynamics::{DivisionRules, Population, continue_run, run_population};
    use swirl_models::Resizable;
    let mut g = c.benchmark_group("dividing_100_steps");
    g.sample_size(20);
    let p = soft_disk_packing(100.0, 1.0, 0.3, 1.0, 1, 1e-8).unwrap();
    let drive = Drive::from_effective_temperature(1.0, 0.005, 20.0).unwrap();
    let dt = 0.01;
    // The per-step probability of the matched units, a·dt = 0.001 h / 48 h.
    let a = 0.001 / 48.0 / dt;
    let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0).unwrap();
    let mut integ = Integrator::new(drive, dt, Scheme::EulerMaruyama, 1).unwrap();
    let mut state = State::new(p.positions.clone(), 1).unwrap();
    let mut pop = Population::new(DivisionRules::new(4.0 * a, a), p.radii.clone(), 1, dt).unwrap();
    // Births under way first.
    run_population(
        (&mut integ, &mut disks),
        &mut state,
        &mut pop,
        3000,
        &mut [],
    )
    .unwrap();
    let n0 = state.len();
    for dividing in [false, true] {
        let name = if dividing { "dividing" } else { "fixed" };
        g.bench_function(BenchmarkId::new(name, n0), |b| {
            b.iter_custom(|iters| {
                let mut spent = Duration::ZERO;
                for _ in 0..iters {
                    let (mut i2, mut d2, mut s2) = (integ.clone(), disks.clone(), state.clone());
                    d2.set_phase_in(&[]).unwrap();
                    let t0 = Instant::now();
                    if !dividing {
                        continue_run(&mut i2, &mut d2, &mut s2, 100, &mut []).unwrap();
                        spent += t0.elapsed();
                    }
                    let t0 = Instant::now();
                    let system = (&mut integ, &mut disks as &mut dyn swirl_models::Potential);
                    run_population(system, &mut state, &mut pop, 100, &mut []).unwrap();
                    if dividing {
                        spent += t0.elapsed();
                    }
                }
                spent
            })
        });
    }
    eprintln!("dividing: N = {n0} → {}, {:?}", state.len(), pop.ledger());
    g.finish();
}

criterion_group!(benches, step, step_large, step_spv, step_dividing);
criterion_main!(benches);
