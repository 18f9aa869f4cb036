//! Criterion benchmarks: sparse G(q) for every shell q ≤ π on the paper's N = 3183 packing, and
//! the dense path on a smaller packing (the dense eigendecomposition at N = 3183 takes minutes;
//! `cargo xtask bench` reports both against N).

use criterion::{Criterion, criterion_group, criterion_main};
use swirl_dynamics::soft_disk_packing;
use swirl_geometry::QLattice;
use swirl_models::{Potential, SoftDisks};
use swirl_modes::{Chain, DenseModes, Drive, ModePredictor, Solver};

fn modes(c: &mut Criterion) {
    let mut g = c.benchmark_group("modes");
    g.sample_size(10);
    let p = soft_disk_packing(100.0, 1.0, 0.3, 1.0, 1, 1e-10).unwrap();
    let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0).unwrap();
    let h = disks.hessian(&p.positions).unwrap();
    let q = QLattice::new(&p.domain, std::f64::consts::PI).unwrap();
    let drive = Drive::new(1.0, 1.0, 20.0).unwrap();
    let sparse = ModePredictor::new(drive, Chain::Continuous, Solver::Sparse).unwrap();
    let dense = ModePredictor::new(drive, Chain::Continuous, Solver::Dense).unwrap();
    g.bench_function("sparse_structure_3183_q_le_pi", |b| {
        b.iter(|| sparse.structure(&h, &q, &p.domain, &p.positions).unwrap())
    });
    let small = soft_disk_packing(40.0, 1.0, 0.3, 1.0, 1, 1e-10).unwrap();
    let mut disks = SoftDisks::new(small.domain, small.radii.clone(), 1.0).unwrap();
    let hs = disks.hessian(&small.positions).unwrap();
    let qs = QLattice::new(&small.domain, std::f64::consts::PI).unwrap();
    g.bench_function("dense_eigen_509", |b| {
        b.iter(|| DenseModes::new(&hs).unwrap())
    });
    g.bench_function("sparse_structure_509_q_le_pi", |b| {
        b.iter(|| {
            sparse
                .structure(&hs, &qs, &small.domain, &small.positions)
                .unwrap()
        })
    });
    // The dense path's whole cost (decomposition and mode sum), beside the sparse one above.
    g.bench_function("dense_structure_509_q_le_pi", |b| {
        b.iter(|| {
            dense
                .structure(&hs, &qs, &small.domain, &small.positions)
                .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, modes);
criterion_main!(benches);
