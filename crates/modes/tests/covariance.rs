//! The velocity covariance of a partly driven system ([`DrivenCovariance`]) against values that
//! do not use its closed forms: the impulse response of the schemes' own updates summed against
//! the polarity's correlation `ρ^{|j−l|}/2`, component by component; the ordinary mode sum when
//! every particle is driven; and a direct Fourier sum of its own covariance over a window.

use swirl_geometry::{PeriodicBox, QLattice, Vec2};
use swirl_models::BlockHessian;
use swirl_modes::{Chain, DenseModes, Drive, DrivenCovariance, ModePredictor, Solver};

/// Four particles joined by five springs with tension (a rigid, floppy-free frame: two
/// translations and one rotation are its zero modes, as for an open sheet).
fn frame() -> (Vec<Vec2>, BlockHessian) {
    let pos = vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(1.1, 0.1),
        Vec2::new(0.2, 0.9),
        Vec2::new(1.3, 1.2),
    ];
    let springs = [
        (0, 1, 1.0),
        (0, 2, 1.7),
        (1, 2, 0.6),
        (1, 3, 2.2),
        (2, 3, 0.9),
    ];
    let mut h = BlockHessian::zeros(pos.len());
    for (i, j, k) in springs {
        let d: Vec2 = pos[j] - pos[i];
        let n = d / d.norm();
        // Stiffness along the bond; a tension that is balanced by the rigid frame does not enter
        // here, so the frame keeps its rotation as a zero mode.
        let b = [k * n.x * n.x, k * n.x * n.y, k * n.y * n.x, k * n.y * n.y];
        h.add_diagonal(i, b);
        h.add_diagonal(j, b);
        h.add_pair(i, j, b.map(|x| -x));
    }
    h.compress();
    (pos, h)
}

/// `ζ u = −K x + ζ v0 P b`: the velocity's response `W_j` (columns: a unit impulse `b_0 = e_d`
/// on driven component `d`) at lags `j = 0, 1, …`, from the scheme's own update, and then
/// `C = ½ Σ_{j,l} W_j W_lᵀ ρ^{|j−l|}` summed directly (as `Σ_j W_j W_jᵀ + W_j Cjᵀ + Cj W_jᵀ`,
/// `Cj = ρ (C_{j−1} + W_{j−1})`).
fn summed_covariance(k: &[f64], m: usize, driven: usize, step: (f64, f64, f64, bool)) -> Vec<f64> {
    let (zeta, v0, dt, heun) = step;
    let kx = |x: &[f64]| -> Vec<f64> {
        (0..m)
            .map(|r| (0..m).map(|c| k[r * m + c] * x[c]).sum::<f64>() / zeta)
            .collect()
    };
    let mut total = vec![0.0; m * m];
    let mut responses: Vec<Vec<Vec<f64>>> = Vec::new(); // per driven d, per lag j, a vector
    // Long enough that the slowest non-zero mode (h ≈ 2e-3 here) has decayed below 1e-16.
    let steps = 25_000;
    let rho = (-DT / TAU).exp();
    for d in 0..driven {
        let b = |n: usize, r: usize| if n == 1 && r == d { v0 } else { 0.0 };
        let mut x = vec![0.0; m];
        let mut w = Vec::with_capacity(steps);
        for n in 0..=steps {
            let kxn = kx(&x);
            let f0: Vec<f64> = (0..m).map(|r| b(n, r) - kxn[r]).collect();
            if n > 0 {
                w.push(f0.clone());
            }
            if heun {
                let pred: Vec<f64> = (0..m).map(|r| x[r] + dt * f0[r]).collect();
                let kp = kx(&pred);
                for r in 0..m {
                    x[r] += 0.5 * dt * (f0[r] + b(n + 1, r) - kp[r]);
                }
            } else {
                for r in 0..m {
                    x[r] += dt * f0[r];
                }
            }
        }
        responses.push(w);
    }
    for w in &responses {
        let mut c = vec![0.0; m];
        for j in 0..w.len() {
            if j > 0 {
                for r in 0..m {
                    c[r] = rho * (c[r] + w[j - 1][r]);
                }
            }
            for a in 0..m {
                for bb in 0..m {
                    total[a * m + bb] +=
                        0.5 * (w[j][a] * w[j][bb] + w[j][a] * c[bb] + c[a] * w[j][bb]);
                }
            }
        }
    }
    total
}

/// The persistence time and step of the summed chains.
const TAU: f64 = 3.0;
const DT: f64 = 0.05;

#[test]
fn the_covariance_equals_the_summed_impulse_response() {
    let (_, h) = frame();
    let modes = DenseModes::new(&h).unwrap();
    assert_eq!(modes.zero_modes(), 3);
    let soft = modes.eigenvalues()[3] * DT / 1.3;
    assert!((1.0 - soft).powi(25_000) < 1e-16, "h_min = {soft}");
    let m = 2 * h.cells();
    let k = h.to_dense();
    let (zeta, v0) = (1.3, 0.8);
    let drive = Drive::new(zeta, v0, TAU).unwrap();
    for heun in [false, true] {
        for driven in [2, 3, 4] {
            let chain = if heun {
                Chain::Heun { dt: DT }
            } else {
                Chain::EulerMaruyama { dt: DT }
            };
            let cov = DrivenCovariance::new(&modes, &drive, chain, driven).unwrap();
            let direct = summed_covariance(&k, m, 2 * driven, (zeta, v0, DT, heun));
            let scale = direct.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
            for a in 0..2 * driven {
                for b in 0..2 * driven {
                    let d = cov.component(a, b) - direct[a * m + b];
                    assert!(
                        d.abs() < 1e-9 * scale,
                        "heun {heun}, {driven} driven, ({a}, {b}): {} vs {}",
                        cov.component(a, b),
                        direct[a * m + b]
                    );
                }
            }
        }
    }
}

#[test]
fn the_discrete_chains_tend_to_continuous_time() {
    let (_, h) = frame();
    let modes = DenseModes::new(&h).unwrap();
    let drive = Drive::new(1.0, 1.0, 2.0).unwrap();
    let c = DrivenCovariance::new(&modes, &drive, Chain::Continuous, 3).unwrap();
    // Euler's bias is O(dt): halving dt halves the distance (to 1 %).
    let dist = |dt: f64| {
        let e = DrivenCovariance::new(&modes, &drive, Chain::EulerMaruyama { dt }, 3).unwrap();
        (0..6)
            .flat_map(|a| (0..6).map(move |b| (a, b)))
            .map(|(a, b)| (e.component(a, b) - c.component(a, b)).abs())
            .fold(0.0, f64::max)
    };
    let (d1, d2) = (dist(1e-3), dist(5e-4));
    assert!((d1 / d2 - 2.0).abs() < 0.02, "{d1} / {d2}");
    assert!(d1 < 1e-3, "{d1}");
}

#[test]
fn every_particle_driven_is_the_ordinary_mode_sum() {
    // A periodic triangle-free lattice of springs: 9 particles in a 3 × 3 box.
    let b = PeriodicBox::square(3.0).unwrap();
    let pos: Vec<Vec2> = (0..9)
        .map(|i| Vec2::new((i % 3) as f64 + 0.1 * (i as f64).sin(), (i / 3) as f64))
        .collect();
    let mut h = BlockHessian::zeros(9);
    for i in 0..9 {
        let (x, y) = (i % 3, i / 3);
        let right = (x + 1) % 3 + 3 * y;
        let up = x + 3 * ((y + 1) % 3);
        let diag = (x + 1) % 3 + 3 * ((y + 1) % 3);
        for (j, blk) in [
            (right, [1.0, 0.0, 0.0, 0.2]),
            (up, [0.3, 0.0, 0.0, 1.4]),
            (diag, [0.5, 0.5, 0.5, 0.5]),
        ] {
            h.add_diagonal(i, blk);
            h.add_diagonal(j, blk);
            h.add_pair(i, j, blk.map(|v| -v));
        }
    }
    h.compress();
    let modes = DenseModes::new(&h).unwrap();
    let lattice = QLattice::new(&b, 5.0).unwrap();
    let drive = Drive::new(1.0, 0.5, 7.0).unwrap();
    for chain in [
        Chain::Continuous,
        Chain::EulerMaruyama { dt: 0.1 },
        Chain::Heun { dt: 0.1 },
    ] {
        let cov = DrivenCovariance::new(&modes, &drive, chain, 9).unwrap();
        let window: Vec<usize> = (0..9).collect();
        let g = cov.structure(&window, &pos, lattice.vectors()).unwrap();
        let p = ModePredictor::new(drive, chain, Solver::Dense).unwrap();
        let reference = p.structure(&h, &lattice, &b, &pos).unwrap();
        for (a, r) in g.iter().zip(&reference) {
            assert!(
                (a - r).abs() < 1e-12 * r.abs().max(1e-3),
                "{chain:?}: {a} vs {r}"
            );
        }
        let msv = p.mean_square_velocity(&h).unwrap();
        assert!(
            (cov.mean_square_velocity() - msv).abs() < 1e-12,
            "{chain:?}"
        );
    }
}

#[test]
fn the_structure_is_the_fourier_sum_of_the_window() {
    let (pos, h) = frame();
    let modes = DenseModes::new(&h).unwrap();
    let drive = Drive::new(1.0, 1.0, 5.0).unwrap();
    let cov = DrivenCovariance::new(&modes, &drive, Chain::Continuous, 3).unwrap();
    let window = [0, 2];
    let qs = [
        Vec2::new(0.0, 0.0),
        Vec2::new(0.7, -1.9),
        Vec2::new(2.5, 0.4),
    ];
    let g = cov.structure(&window, &pos, &qs).unwrap();
    for (q, gq) in qs.iter().zip(&g) {
        let mut direct = 0.0;
        for &j in &window {
            for &l in &window {
                let c = (q.dot(&(pos[j] - pos[l]))).cos();
                for axis in 0..2 {
                    direct += c * cov.component(2 * j + axis, 2 * l + axis);
                }
            }
        }
        direct /= window.len() as f64;
        assert!((gq - direct).abs() < 1e-13, "{gq} vs {direct}");
    }
    // Refused: an empty window and a passive particle.
    assert!(cov.structure(&[], &pos, &qs).is_err());
    assert!(cov.structure(&[3], &pos, &qs).is_err());
    assert!(DrivenCovariance::new(&modes, &drive, Chain::Continuous, 0).is_err());
    assert!(DrivenCovariance::new(&modes, &drive, Chain::Continuous, 5).is_err());
}

#[test]
fn the_covariance_holds_at_its_extremes() {
    let (_, h) = frame();
    let modes = DenseModes::new(&h).unwrap();
    let v0 = 0.9;
    // τ = 0: white-noise velocities v0 n, ⟨|v|²⟩ = v0² on every driven particle, exactly.
    let white = Drive::new(1.0, v0, 0.0).unwrap();
    let c = DrivenCovariance::new(&modes, &white, Chain::Continuous, 3).unwrap();
    assert!((c.mean_square_velocity() - v0 * v0).abs() < 1e-14);
    // τ → ∞: only the zero modes move, so ⟨|v|²⟩ is finite, positive and below v0²; the
    // discrete chains agree with continuous time there (the finite modes are frozen).
    let frozen = Drive::new(1.0, v0, 1e305).unwrap();
    let msv = |chain| {
        DrivenCovariance::new(&modes, &frozen, chain, 3)
            .unwrap()
            .mean_square_velocity()
    };
    let c = msv(Chain::Continuous);
    assert!(c.is_finite() && c > 0.0 && c < v0 * v0, "{c}");
    for chain in [Chain::EulerMaruyama { dt: 0.1 }, Chain::Heun { dt: 0.1 }] {
        assert!(
            (msv(chain) - c).abs() < 1e-12 * c,
            "{chain:?}: {} vs {c}",
            msv(chain)
        );
    }
}
