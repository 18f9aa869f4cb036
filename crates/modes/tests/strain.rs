//! The strain route to the moduli (`moduli_from_strain`) against the prestressed triangular
//! lattice's closed forms (physics §7) and against the D(q) route on a disordered packing.

mod common;
use common::lattice;
use swirl_geometry::{PeriodicBox, Vec2};
use swirl_models::{Potential, SoftDisks};
use swirl_modes::{Error, moduli, moduli_from_strain};

fn disks_in(radii: Vec<f64>) -> impl FnMut(PeriodicBox) -> Result<Box<dyn Potential>, Error> {
    move |b| Ok(Box::new(SoftDisks::new(b, radii.clone(), 1.0)?) as Box<dyn Potential>)
}

/// Equal disks R = 0.55 at spacing d = 1 (contact force f = 0.1): a Bravais lattice, so the
/// affine strain induces no forces (no relaxation), and the D(q)-comparable moduli equal
/// B + μ = (3d²/8)(3k − f/d) and μ = (3d²/8)(k − 3f/d) to the finite-difference error.
#[test]
fn triangular_lattice_has_the_closed_form_moduli() {
    let (d, r) = (1.0, 0.55);
    let (b, pos, _) = lattice(12, 14, d, r);
    let radii = vec![r; pos.len()];
    let hess = SoftDisks::new(b, radii.clone(), 1.0)
        .unwrap()
        .hessian(&pos)
        .unwrap();
    let s = moduli_from_strain(&mut disks_in(radii), &b, &pos, &hess).unwrap();
    let (k, f) = (1.0, 2.0 * r - d);
    let (bl, mu) = (
        3.0 * d * d / 8.0 * (3.0 * k - f / d),
        3.0 * d * d / 8.0 * (k - 3.0 * f / d),
    );
    let m = s.moduli;
    assert!((m.shear - mu).abs() < 1e-6, "μ = {} vs {mu}", m.shear);
    assert!(
        (m.bulk + m.shear - bl).abs() < 1e-6,
        "B + μ = {} vs {bl}",
        m.bulk + m.shear
    );
    assert!(
        s.relaxation.iter().all(|x| x.abs() < 1e-9),
        "{:?}",
        s.relaxation
    );
    // Prestress: σ = −(per-cell pressure) = −(3 f d/2)/(a) with a = √3 d²/2 per cell … as
    // the virial of six bonds of force f at length d shared by two cells each.
    let sigma = -3.0 * f * d / (3f64.sqrt() * d * d);
    assert!(
        (s.stress[0] - sigma).abs() < 1e-8 && (s.stress[1] - sigma).abs() < 1e-8,
        "{:?} vs {sigma}",
        s.stress
    );
}

/// On a disordered packing (φ = 1, 30 % polydispersity) the relaxed strain route equals the
/// energy of the packing minimised in its strained box (an independent second derivative, FIRE
/// to 1e-13 at each strain), and the D(q) route (intercept of λ/q² against q²) equals the
/// strain route's affine part alone (Born plus stress terms): a plane wave is not an eigenmode of
/// a disordered packing, and its energy is the affine one.
#[test]
fn strain_route_relaxes_and_dynamical_matrix_route_is_affine() {
    use swirl_dynamics::{Minimiser, minimise};
    let p = swirl_dynamics::soft_disk_packing(24.0, 1.0, 0.3, 1.0, 4, 1e-13).unwrap();
    let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0).unwrap();
    let hess = disks.hessian(&p.positions).unwrap();
    let d = moduli(&hess, &p.domain, &p.positions, 1.5).unwrap();
    let s = moduli_from_strain(
        &mut disks_in(p.radii.clone()),
        &p.domain,
        &p.positions,
        &hess,
    )
    .unwrap();
    // Relaxed energies at ε_x = ±h, 0: W_xxxx = ∂²(E_min/A)/∂ε_x².
    let (lx, ly) = (p.domain.lx(), p.domain.ly());
    let relaxed = |ex: f64| {
        let b = PeriodicBox::new(lx * (1.0 + ex), ly).unwrap();
        let mut pos: Vec<Vec2> = p
            .positions
            .iter()
            .map(|r| Vec2::new(r.x * (1.0 + ex), r.y))
            .collect();
        let mut m = SoftDisks::new(b, p.radii.clone(), 1.0).unwrap();
        minimise(&mut m, &mut pos, Minimiser::Fire, 1e-13, 10_000_000).unwrap();
        m.energy(&pos).unwrap()
    };
    let h = 2e-4;
    let w_min = (relaxed(h) - 2.0 * relaxed(0.0) + relaxed(-h)) / (h * h * lx * ly);
    let w_route = s.born[0] - s.relaxation[0];
    assert!(
        (w_min / w_route - 1.0).abs() < 1e-3,
        "minimised {w_min} vs strain route {w_route}"
    );
    assert!(
        s.relaxation[0] > 0.1 * s.born[0],
        "the relaxation is not small here: {:?}",
        s.relaxation
    );
    // The affine part in D(q) form: (B + μ) = a W^B_11, μ = a (W^B_11 − W^B_12 + σ)/2.
    let a = lx * ly / p.positions.len() as f64;
    let (wb, sigma) = (
        0.5 * (s.born[0] + s.born[1]),
        0.5 * (s.stress[0] + s.stress[1]),
    );
    let (bl_affine, mu_affine) = (a * wb, a * 0.5 * (wb - s.born[2] + sigma));
    // A model tolerance, not a statistical one: the box strains shear the sample along its axes
    // only, while D(q) averages over every direction, and this finite sample is anisotropic
    // (W^B_xxxx and W^B_yyyy differ by 0.7 %); 2 % covers that.
    let rel = |x: f64, y: f64| (x / y - 1.0).abs();
    assert!(
        rel(d.shear, mu_affine) < 0.02,
        "μ: D(q) {} vs affine {mu_affine}",
        d.shear
    );
    let bl_d = d.bulk + d.shear;
    assert!(
        rel(bl_d, bl_affine) < 0.02,
        "B + μ: D(q) {bl_d} vs affine {bl_affine}"
    );
    // The relaxed moduli are well below: the D(q) route overstates μ by the relaxation.
    assert!(
        s.moduli.shear < 0.6 * d.shear,
        "relaxed μ {} vs D(q) {}",
        s.moduli.shear,
        d.shear
    );
}
