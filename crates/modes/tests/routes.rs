//! The other D(q) routes to the moduli against independent values: the triangular lattice's
//! analytic dynamical matrix (physics §7) fitted by the test itself, and a direct double sum
//! over the dense Hessian for the per-component phases.

mod common;
use common::lattice;
use swirl_geometry::{QLattice, Vec2};
use swirl_models::{Potential, SoftDisks};
use swirl_modes::{dynamical_matrix_per_component, moduli_per_component, moduli_through_origin};

/// The analytic `D(q) = Σ_l [k n_l n_l − (f/d) t_l t_l](1 − cos q·d_l)`, its eigenvalues
/// `(λ_L, λ_T)` by the projection of the eigenvector on q̂.
fn analytic(q: Vec2, d: f64, k: f64, f: f64) -> (f64, f64) {
    let (mut xx, mut yy, mut xy) = (0.0, 0.0, 0.0);
    for a in 0..6 {
        let th = std::f64::consts::FRAC_PI_3 * a as f64;
        let n = Vec2::new(th.cos(), th.sin());
        let w = 1.0 - (q.dot(&n) * d).cos();
        xx += (k * n.x * n.x - f / d * n.y * n.y) * w;
        yy += (k * n.y * n.y - f / d * n.x * n.x) * w;
        xy += (k + f / d) * n.x * n.y * w;
    }
    let (m, r) = (0.5 * (xx + yy), (0.25 * (xx - yy).powi(2) + xy * xy).sqrt());
    let (hi, lo) = (m + r, m - r);
    // Eigenvector of hi: (xy, hi − xx), or (1, 0) when diagonal.
    let v = if xy.abs() > 1e-300 {
        Vec2::new(xy, hi - xx)
    } else if xx >= yy {
        Vec2::new(1.0, 0.0)
    } else {
        Vec2::new(0.0, 1.0)
    };
    let along = (v.dot(&q) / (v.norm() * q.norm())).powi(2);
    if along >= 0.5 { (hi, lo) } else { (lo, hi) }
}

/// Route (2) on the prestressed lattice: the test fits the analytic eigenvalues, shell-averaged,
/// through the origin over the first 15 shells, and the library must give the same slopes.
#[test]
fn through_origin_fits_the_analytic_dispersion() {
    let (d, r, k) = (1.0, 0.55, 1.0);
    let f = k * (2.0 * r - d);
    let (b, pos, mut disks) = lattice(24, 28, d, r);
    let h = disks.hessian(&pos).unwrap();
    let got = moduli_through_origin(&h, &b, &pos, 15).unwrap();
    assert_eq!(got.shells, 15);
    // The same 15 shells, the analytic eigenvalues averaged over each.
    // Every bin of width Δ = 2π/min(L) holds vectors here, so 15 whole shells end at 15.5 Δ.
    let delta = 2.0 * std::f64::consts::PI / b.lx().min(b.ly());
    let lat = QLattice::new(&b, 15.5 * delta * (1.0 - 1e-9)).unwrap();
    assert_eq!(lat.shells().len(), 15);
    let (mut sx, mut sl, mut st) = (0.0, 0.0, 0.0);
    // Shell means through the library's own radial average of the analytic per-vector values.
    let (l, t): (Vec<f64>, Vec<f64>) = lat.vectors().iter().map(|q| analytic(*q, d, k, f)).unzip();
    let (l, t) = (lat.radial_average(&l), lat.radial_average(&t));
    for (shell, (a, c)) in lat.shells().iter().zip(l.iter().zip(&t)) {
        let x = shell.q * shell.q;
        sx += x * x;
        sl += x * a;
        st += x * c;
    }
    let (bl, mu) = (sl / sx, st / sx);
    assert!(
        (got.shear / mu - 1.0).abs() < 1e-10,
        "μ {} vs {mu}",
        got.shear
    );
    assert!(((got.bulk + got.shear) / bl - 1.0).abs() < 1e-10);
    // The curvature of the dispersion pulls the through-origin slopes below the long-wavelength
    // moduli (3d²/8)(3k − f/d) and (3d²/8)(k − 3f/d).
    assert!(got.shear < 3.0 * d * d / 8.0 * (k - 3.0 * f / d));
}

/// Route (3) against a direct double sum over the dense Hessian with per-component phases, on a
/// jittered lattice (so that no symmetry hides a wrong phase).
#[test]
fn per_component_phases_equal_the_dense_double_sum() {
    let (b, mut pos, _) = lattice(8, 10, 1.0, 0.55);
    for (i, p) in pos.iter_mut().enumerate() {
        let a = i as f64;
        *p += Vec2::new(0.05 * (1.7 * a).sin(), 0.05 * (2.3 * a).cos());
    }
    let mut disks = SoftDisks::new(b, vec![0.55; pos.len()], 1.0).unwrap();
    let h = disks.hessian(&pos).unwrap();
    let dense = h.to_dense();
    let (n, m) = (pos.len(), 2 * pos.len());
    for q in [
        Vec2::new(2.0 * std::f64::consts::PI / b.lx(), 0.0),
        Vec2::new(
            2.0 * std::f64::consts::PI / b.lx(),
            4.0 * std::f64::consts::PI / b.ly(),
        ),
    ] {
        let mut want = [[(0.0, 0.0); 2]; 2];
        for j in 0..n {
            for l in 0..n {
                for al in 0..2 {
                    for be in 0..2 {
                        let kv = dense[(2 * j + al) * m + 2 * l + be];
                        let phase = -q[al] * pos[j][al] + q[be] * pos[l][be];
                        want[al][be].0 += kv * phase.cos() / n as f64;
                        want[al][be].1 += kv * phase.sin() / n as f64;
                    }
                }
            }
        }
        let got = dynamical_matrix_per_component(&h, &pos, q).unwrap();
        assert!((got.xx - want[0][0].0).abs() < 1e-12 && want[0][0].1.abs() < 1e-12);
        assert!((got.yy - want[1][1].0).abs() < 1e-12);
        assert!(
            (got.xy[0] - want[0][1].0).abs() < 1e-12 && (got.xy[1] - want[0][1].1).abs() < 1e-12,
            "{got:?} vs {want:?}"
        );
    }
    // Along an axis the per-component phases leave the transverse block unphased: for q = (q, 0)
    // D_yy = N⁻¹ Σ_{j,l} K_{jy,ly} = 0 exactly, by translation invariance (the rows of K sum to
    // zero), whatever the packing; the correctly phased D_yy is the transverse stiffness.
    let q = Vec2::new(2.0 * std::f64::consts::PI / b.lx(), 0.0);
    let scale = dense.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    assert!(
        dynamical_matrix_per_component(&h, &pos, q)
            .unwrap()
            .yy
            .abs()
            < 1e-12 * scale
    );
    let fit = moduli_per_component(&h, &b, &pos, 3.0).unwrap();
    assert!(fit.shells >= 3 && fit.shear.is_finite());
}
