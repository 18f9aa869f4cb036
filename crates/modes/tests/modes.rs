//! Mode predictions against exact identities, the dense path against the sparse one, and the
//! triangular lattice against its analytic phonon dynamical matrix and closed-form moduli.

mod common;
use common::lattice;
use swirl_dynamics::soft_disk_packing;
use swirl_geometry::details::Phases;
use swirl_geometry::{PeriodicBox, QLattice, Vec2};
use swirl_models::{Potential, SoftDisks};
use swirl_modes::*;

/// `G(q)` at every vector of `q` by the predictor with `chain` and `solver`.
fn structure(
    h: &swirl_models::BlockHessian,
    (q, b, pos): (&QLattice, &PeriodicBox, &[Vec2]),
    drive: Drive,
    chain: Chain,
    solver: Solver,
) -> Result<Vec<f64>, Error> {
    ModePredictor::new(drive, chain, solver)?.structure(h, q, b, pos)
}

/// `⟨|v|²⟩` by the predictor with `chain` and `solver`.
fn msv(h: &swirl_models::BlockHessian, drive: Drive, chain: Chain, solver: Solver) -> f64 {
    ModePredictor::new(drive, chain, solver)
        .unwrap()
        .mean_square_velocity(h)
        .unwrap()
}

/// A minimised soft-disk packing at φ = 1 in a box of side 40 (N = 509), and its Hessian.
fn packing() -> (
    PeriodicBox,
    Vec<Vec2>,
    swirl_models::BlockHessian,
    MinimumReport,
) {
    let p = soft_disk_packing(40.0, 1.0, 0.3, 1.0, 17, 1e-12).unwrap();
    let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0).unwrap();
    let report = check_minimum(&mut disks, &p.positions, 1e-10).unwrap();
    let h = disks.hessian(&p.positions).unwrap();
    (p.domain, p.positions, h, report)
}

#[test]
fn dense_and_sparse_agree_and_complete() {
    let (b, pos, h, report) = packing();
    assert_eq!(pos.len(), 509);
    let modes = DenseModes::new(&h).unwrap();
    // Two translations plus two per rattler.
    assert_eq!(modes.zero_modes(), 2 + 2 * report.rattlers.len());
    let q = QLattice::new(&b, std::f64::consts::PI).unwrap();
    // Completeness: Σ_ν |ξ_ν(q)|² = 2 for every q, so at τ = 0 G(q) = v0² exactly.
    let p = modes.projections(&q, &b, &pos).unwrap();
    for k in 0..p.nrows() {
        let s: f64 = (0..p.ncols()).map(|v| p[(k, v)]).sum();
        assert!((s - 2.0).abs() < 1e-11, "Σ|ξ(q)|² = {s}");
    }
    let v0 = 0.3;
    let white = Drive::new(1.0, v0, 0.0).unwrap();
    let at = (&q, &b, &pos[..]);
    for (solver, tol) in [(Solver::Dense, 1e-11), (Solver::Sparse, 1e-13)] {
        for g in structure(&h, at, white, Chain::Continuous, solver).unwrap() {
            assert!((g / (v0 * v0) - 1.0).abs() < tol, "{solver:?}");
        }
    }
    // τ = 20: dense mode sum against the sparse solve, every q.
    let drive = Drive::new(1.0, v0, 20.0).unwrap();
    let dense = structure(&h, at, drive, Chain::Continuous, Solver::Dense).unwrap();
    let sparse = structure(&h, at, drive, Chain::Continuous, Solver::Sparse).unwrap();
    let worst = dense
        .iter()
        .zip(&sparse)
        .map(|(a, s)| ((a - s) / s).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-8, "dense vs sparse: {worst:e}");
    // <|v|²> = (v0²/2N) tr (I + τK/ζ)⁻¹ against the mode sum Σ_ν <ȧ_ν²> / N.
    let tr = msv(&h, drive, Chain::Continuous, Solver::Sparse);
    let sum: f64 = modes
        .eigenvalues()
        .iter()
        .map(|&l| 0.5 * v0 * v0 / (1.0 + l.max(0.0) * 20.0))
        .sum::<f64>()
        / pos.len() as f64;
    assert!((tr / sum - 1.0).abs() < 1e-10, "{tr} vs {sum}");
    let dense_msv = msv(&h, drive, Chain::Continuous, Solver::Dense);
    assert!(
        (dense_msv / sum - 1.0).abs() < 1e-14,
        "{dense_msv} vs {sum}"
    );
}

#[test]
fn mode_energies_and_their_limits() {
    let (_, _, h, _) = packing();
    let modes = DenseModes::new(&h).unwrap();
    let (zeta, t_eff) = (1.0f64, 0.005f64);
    for tau in [1e-8f64, 1e8] {
        let v0 = (2.0 * t_eff / (zeta * tau)).sqrt();
        let e = modes.mode_energies(&Drive::new(zeta, v0, tau).unwrap());
        for (&l, &e) in modes.eigenvalues().iter().zip(&e) {
            let x = l.max(0.0) * tau / zeta;
            // E/(T_eff/2) = 1/(1 + λτ/ζ) and E/(ζ²v0²/4λ) = x/(1 + x): the limits up to the
            // exact first-order correction (which alone exceeds 1e-10 for λ ~ 1 at τ = 1e-8).
            if tau < 1.0 {
                assert!((e / (0.5 * t_eff) * (1.0 + x) - 1.0).abs() < 1e-12);
                assert!((e / (0.5 * t_eff) - 1.0).abs() <= x * (1.0 + 1e-6));
            } else if l > 1e-6 {
                let lim = zeta * zeta * v0 * v0 / (4.0 * l);
                assert!((e / lim - 1.0).abs() <= (1.0 / x) * (1.0 + 1e-6), "λ = {l}");
            }
        }
    }
}

#[test]
fn below_jamming_is_refused() {
    let p = soft_disk_packing(30.0, 0.6, 0.3, 1.0, 2, 1e-12).unwrap();
    let mut disks = SoftDisks::new(p.domain, p.radii, 1.0).unwrap();
    assert!(matches!(
        check_minimum(&mut disks, &p.positions, 1e-10),
        Err(Error::NotRigid { .. })
    ));
    // A configuration away from force balance is refused too.
    let (b, mut pos, _, _) = packing();
    pos[3] += Vec2::new(0.05, 0.0);
    let q = soft_disk_packing(40.0, 1.0, 0.3, 1.0, 17, 1e-12).unwrap();
    let mut disks = SoftDisks::new(b, q.radii, 1.0).unwrap();
    assert!(matches!(
        check_minimum(&mut disks, &pos, 1e-10),
        Err(Error::NotAMinimum { .. })
    ));
}

#[test]
fn triangular_lattice_dynamical_matrix_and_moduli() {
    let (d, r, k) = (1.0, 0.55, 1.0);
    let f = k * (2.0 * r - d);
    let (b, pos, mut disks) = lattice(24, 28, d, r);
    let h = disks.hessian(&pos).unwrap();
    let q = QLattice::new(&b, 3.0).unwrap();
    let phases = Phases::new(&q, &b, &pos);
    // Analytic: D(q) = Σ_l [k n_l n_l − (f/d) t_l t_l] (1 − cos q·d_l) over the six neighbours.
    for (kq, qv) in q.vectors().iter().enumerate() {
        let mut want = [0.0; 3];
        for a in 0..6 {
            let th = std::f64::consts::FRAC_PI_3 * a as f64;
            let n = Vec2::new(th.cos(), th.sin());
            let w = 1.0 - (qv.dot(&n) * d).cos();
            want[0] += (k * n.x * n.x - f / d * n.y * n.y) * w;
            want[1] += (k * n.y * n.y - f / d * n.x * n.x) * w;
            want[2] += (k + f / d) * n.x * n.y * w;
        }
        let got = dynamical_matrix(&h, &phases, q.indices()[kq]);
        for (g, w) in [got.xx, got.yy, got.xy[0]].iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "q = {qv:?}: {got:?} vs {want:?}");
        }
        assert!(got.xy[1].abs() < 1e-12);
    }
    // Closed-form moduli (physics §7): B + μ = (3d²/8)(3k − f/d), μ = (3d²/8)(k − 3f/d).
    let m = moduli(&h, &b, &pos, 1.0).unwrap();
    let (bl, mu) = (
        3.0 * d * d / 8.0 * (3.0 * k - f / d),
        3.0 * d * d / 8.0 * (k - 3.0 * f / d),
    );
    assert!((mu - 0.2625).abs() < 1e-15);
    assert!((m.shear / mu - 1.0).abs() < 1e-3, "μ = {} vs {mu}", m.shear);
    assert!(
        ((m.bulk + m.shear) / bl - 1.0).abs() < 1e-3,
        "B+μ = {} vs {bl}",
        m.bulk + m.shear
    );
}

/// The Euler–Maruyama chain's G(q) on a Hessian with one eigenvalue λ (cells in a harmonic trap,
/// K = λI): Σ_ν |ξ_ν(q)|² = 2 gives G = v0²·chain(λ), against the textbook form of the chain
/// variance `1 + h²(1 + sρ)/((1 − s²)(1 − sρ)) − 2hρ/(1 − sρ)` where it has no cancellation, its
/// limit 1 at λ → 0 (where that form is 0/0), and the continuous 1/(1 + λτ/ζ) as dt → 0.
#[test]
fn euler_chain_structure_is_stable_at_zero_modes() {
    let b = PeriodicBox::square(6.0).unwrap();
    let pos: Vec<Vec2> = (0..9)
        .map(|i| Vec2::new((i % 3) as f64 * 2.0 + 0.3, (i / 3) as f64 * 2.0 + 0.7))
        .collect();
    let q = QLattice::new(&b, 2.0).unwrap();
    let (v0, tau, zeta) = (0.7, 3.0, 1.5);
    let act = Drive::new(zeta, v0, tau).unwrap();
    let g = |lambda: f64, dt: f64| {
        let mut trap = swirl_models::HarmonicTrap::new(9, lambda, Vec2::zeros()).unwrap();
        let h = trap.hessian(&pos).unwrap();
        let chain = Chain::EulerMaruyama { dt };
        structure(&h, (&q, &b, &pos), act, chain, Solver::Dense).unwrap()
    };
    let textbook = |lambda: f64, dt: f64| {
        let (h, rho) = (lambda * dt / zeta, (-dt / tau).exp());
        let s = 1.0 - h;
        1.0 + h * h * (1.0 + s * rho) / ((1.0 - s * s) * (1.0 - s * rho))
            - 2.0 * h * rho / (1.0 - s * rho)
    };
    for x in g(0.8, 0.1) {
        assert!((x / (v0 * v0) - textbook(0.8, 0.1)).abs() < 1e-13);
    }
    for x in g(1e-300, 0.01) {
        assert!((x / (v0 * v0) - 1.0).abs() < 1e-13, "{x}");
    }
    let cont = 1.0 / (1.0 + 0.8 * tau / zeta);
    for x in g(0.8, 1e-5) {
        assert!((x / (v0 * v0) - cont).abs() < 1e-4 * cont);
    }
}

/// Hutchinson's estimate of ⟨|v|²⟩ against the exact trace, within 3 standard errors, and its
/// standard error falling as 1/√probes.
#[test]
fn stochastic_trace_agrees_with_the_exact_one() {
    let (_, _, h, _) = packing();
    let act = Drive::new(1.0, 1.0, 20.0).unwrap();
    let exact = msv(&h, act, Chain::Continuous, Solver::Sparse);
    let a = stochastic_mean_square_velocity(&h, &act, 256, 1).unwrap();
    assert!(
        (a.value - exact).abs() < 3.0 * a.standard_error,
        "{a:?} vs {exact}"
    );
    let b = stochastic_mean_square_velocity(&h, &act, 1024, 2).unwrap();
    assert!(
        (b.value - exact).abs() < 3.0 * b.standard_error,
        "{b:?} vs {exact}"
    );
    let ratio = a.standard_error / b.standard_error;
    assert!(
        (ratio - 2.0).abs() < 0.4,
        "SE ratio {ratio} for 4× the probes"
    );
    assert!(stochastic_mean_square_velocity(&h, &act, 1, 1).is_err());
}

/// Shift-invert Krylov–Schur: the lowest modes of a 509-disk packing equal the dense ones
/// (eigenvalues to 1e-9, and each vector is an eigenvector: |Kv − λv| ≤ 1e-8).
#[test]
fn lowest_modes_by_shift_invert_match_the_dense_spectrum() {
    let (_, _, h, _) = packing();
    let dense = DenseModes::new(&h).unwrap();
    let count = 16;
    let (vals, vecs) = lowest_modes(&h, count, 0.01).unwrap();
    for (k, (a, b)) in vals.iter().zip(dense.eigenvalues()).enumerate() {
        assert!((a - b).abs() < 1e-9, "mode {k}: {a} vs dense {b}");
    }
    let n = h.cells();
    for (l, v) in vals.iter().zip(&vecs) {
        let x: Vec<Vec2> = (0..n).map(|i| Vec2::new(v[2 * i], v[2 * i + 1])).collect();
        let mut y = vec![Vec2::zeros(); n];
        h.mul(&x, &mut y);
        let r: f64 = x
            .iter()
            .zip(&y)
            .map(|(x, y)| (y - x * *l).norm_squared())
            .sum::<f64>()
            .sqrt();
        let norm: f64 = x.iter().map(|x| x.norm_squared()).sum::<f64>().sqrt();
        assert!(r <= 1e-8 * norm, "residual {r}");
    }
    assert!(lowest_modes(&h, 0, 0.01).is_err());
    assert!(lowest_modes(&h, 4, -1.0).is_err());
}

#[test]
fn sparse_euler_chain_equals_the_dense_one() {
    let (b, pos, h, _) = packing();
    let modes = DenseModes::new(&h).unwrap();
    let q = QLattice::new(&b, 2.0).unwrap();
    let lmax = *modes.eigenvalues().last().unwrap();
    for &(tau, dt) in &[
        (20.0, 0.01),
        (2.0, 0.1),
        (0.0, 0.05),
        (1e6, 0.01),
        (20.0, 1.9 / lmax),
    ] {
        let drive = Drive::new(1.0, 0.3, tau).unwrap();
        let chain = Chain::EulerMaruyama { dt };
        let at = (&q, &b, &pos[..]);
        let dense = structure(&h, at, drive, chain, Solver::Dense).unwrap();
        let sparse = structure(&h, at, drive, chain, Solver::Sparse).unwrap();
        let worst = dense
            .iter()
            .zip(&sparse)
            .map(|(a, s)| ((a - s) / a).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-8, "τ = {tau}, dt = {dt}: {worst:e}");
        // ⟨|v|²⟩ of the chain: the sparse traces of the partial fractions against the dense
        // mode sum of the chain weight.
        let (d, s) = (
            msv(&h, drive, chain, Solver::Dense),
            msv(&h, drive, chain, Solver::Sparse),
        );
        assert!(
            (d / s - 1.0).abs() < 1e-9,
            "τ = {tau}, dt = {dt}: {d} vs {s}"
        );
    }
    // Above the stability bound 2ζ/λ_max: refused, by both paths.
    let drive = Drive::new(1.0, 0.3, 20.0).unwrap();
    for solver in [Solver::Dense, Solver::Sparse] {
        let chain = Chain::EulerMaruyama { dt: 2.1 / lmax };
        assert!(structure(&h, (&q, &b, &pos), drive, chain, solver).is_err());
        let p = ModePredictor::new(drive, chain, solver).unwrap();
        assert!(p.mean_square_velocity(&h).is_err());
    }
    let nan = Chain::EulerMaruyama { dt: f64::NAN };
    assert!(ModePredictor::new(drive, nan, Solver::Sparse).is_err());
}
