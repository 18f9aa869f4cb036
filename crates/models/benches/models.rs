//! Criterion benchmarks: soft-disk forces (with neighbour-list upkeep) at the paper's density, and
//! SPV forces with the upkeep of the kept triangulation.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use std::hint::black_box;
use swirl_geometry::PeriodicBox;
use swirl_models::{PaperBoundary, Potential, SoftDisks, Spv, SpvCells, Vec2};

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

/// `n` SPV cells (A0 = π·U[0.85, 1.15], p0 = 3.6, K = Γ = 1) on a jittered triangular lattice in
/// a periodic box of area Σ A0.
fn spv(n: usize) -> (Spv, Vec<Vec2>) {
    let mut rng = Pcg64::seed_from_u64(5);
    let a0: Vec<f64> = (0..n)
        .map(|_| std::f64::consts::PI * (0.85 + 0.3 * rng.random::<f64>()))
        .collect();
    let area: f64 = a0.iter().sum();
    let l = area.sqrt();
    let side = (n as f64).sqrt().ceil() as usize;
    let a = l / side as f64;
    let pos = (0..n)
        .map(|i| {
            let (x, y) = ((i % side) as f64, (i / side) as f64);
            let jitter = Vec2::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5) * 0.4 * a;
            Vec2::new((x + 0.5 * (y % 2.0)) * a, y * a) + jitter
        })
        .collect();
    let cells = SpvCells::new(a0, 3.6, 1.0, 1.0).unwrap();
    (
        Spv::periodic(PeriodicBox::square(l).unwrap(), cells).unwrap(),
        pos,
    )
}

fn spv_forces(c: &mut Criterion) {
    let mut g = c.benchmark_group("spv_forces");
    for n in [3183usize, 10_000, 100_000] {
        let (mut p, mut pos) = spv(n);
        let mut f = vec![Vec2::zeros(); n];
        p.forces(&pos, &mut f).unwrap();
        // Each evaluation follows a small move along the forces (as a time step would), so the
        // triangulation is checked and, now and then, repaired by flips.
        let mut sign = 1.0;
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                for (r, fi) in pos.iter_mut().zip(&f) {
                    *r += fi * (1e-3 * sign);
                }
                sign = -sign;
                p.forces(black_box(&pos), &mut f).unwrap()
            })
        });
        eprintln!("spv n = {n}: {:?}", p.mesh_stats());
    }
    g.finish();
}

/// The paper's open sheet: 3183 cells on a jittered triangular lattice in a disk, ringed by 177
/// boundary particles; forces after small moves, as in `spv_forces`.
fn spv_open_forces(c: &mut Criterion) {
    let mut rng = Pcg64::seed_from_u64(6);
    let n = 3183;
    let a0: Vec<f64> = (0..n)
        .map(|_| std::f64::consts::PI * (0.85 + 0.3 * rng.random::<f64>()))
        .collect();
    let spacing = (2.0 * std::f64::consts::PI / 3f64.sqrt()).sqrt();
    let mut sites: Vec<Vec2> = (-40i32..=40)
        .flat_map(|j| {
            (-40i32..=40).map(move |i| {
                Vec2::new(
                    (i as f64 + 0.5 * j.rem_euclid(2) as f64) * spacing,
                    j as f64 * spacing * 3f64.sqrt() / 2.0,
                )
            })
        })
        .collect();
    sites.sort_by(|p, q| p.norm_squared().total_cmp(&q.norm_squared()));
    sites.truncate(n);
    for s in &mut sites {
        *s += Vec2::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5) * (0.3 * spacing);
    }
    let outer = sites.iter().map(|p| p.norm()).fold(0.0, f64::max) + 1.0;
    let m = 177;
    sites.extend((0..m).map(|k| {
        let th = std::f64::consts::TAU * k as f64 / m as f64;
        Vec2::new(outer * th.cos(), outer * th.sin())
    }));
    let cells = SpvCells::new(a0, 3.6, 1.0, 1.0).unwrap();
    let mut p = Spv::open(cells, m, PaperBoundary::default()).unwrap();
    let mut f = vec![Vec2::zeros(); sites.len()];
    p.forces(&sites, &mut f).unwrap();
    let mut sign = 1.0;
    c.bench_function("spv_open_forces/3183", |b| {
        b.iter(|| {
            for (r, fi) in sites.iter_mut().zip(&f) {
                *r += fi * (1e-3 * sign);
            }
            sign = -sign;
            p.forces(black_box(&sites), &mut f).unwrap()
        })
    });
    eprintln!("spv open: {:?}", p.mesh_stats());
}

criterion_group!(benches, forces, spv_forces, spv_open_forces);
criterion_main!(benches);
