//! Packings in physical units: soft disks in a rectangular box with a length scale, and SPV
//! cells of a length scale in a rectangular periodic box, against scale invariance and the
//! identities of a relaxed confluent tiling.

use swirl_dynamics::{SoftDiskRecipe, SpvRecipe, spv_periodic_packing};
use swirl_models::{PairLaw, PaperBoundary, Potential, Vec2};

/// The matched recipe (867 × 662 µm, r̄ = 11 µm) holds round(φ·867·662/(π·11²)) = 1510 disks
/// whose radii are exactly 11 times those of the same recipe in units of r̄ (the same draws),
/// relaxed to the force tolerance.
#[test]
fn soft_disks_in_micrometres_are_the_unit_recipe_scaled() {
    let um = SoftDiskRecipe {
        sides: [867.0, 662.0],
        packing_fraction: 1.0,
        polydispersity: 0.3,
        mean_radius: 11.0,
        stiffness: 55.0,
        law: PairLaw::Attractive { epsilon: 1.15 },
    };
    let p = um.pack(1, 1e-8).unwrap();
    let n = (867.0 * 662.0 / (std::f64::consts::PI * 121.0)).round() as usize;
    assert_eq!((p.radii.len(), n), (1510, 1510));
    assert!(p.minimised.max_force < 1e-8);
    assert_eq!((p.domain.lx(), p.domain.ly()), (867.0, 662.0));
    let unit = SoftDiskRecipe {
        sides: [867.0 / 11.0, 662.0 / 11.0],
        mean_radius: 1.0,
        ..um
    };
    let q = unit.pack(1, 1e-8).unwrap();
    assert_eq!(q.radii.len(), 1510);
    for (a, b) in p.radii.iter().zip(&q.radii) {
        assert!((a / b - 11.0).abs() < 1e-14, "{a} vs 11 × {b}");
        assert!((0.85 * 11.0..=1.15 * 11.0).contains(a));
    }
}

/// SPV cells of mean radius 3 in a box with Ly/Lx = 1/2: the box has the area Σ A0 and the
/// proportions asked, the tiles fill it, and the relaxed forces vanish.
#[test]
fn spv_cells_of_a_length_scale_tile_a_rectangular_box() {
    let recipe = SpvRecipe {
        mean_radius: 3.0,
        aspect: 0.5,
        ..SpvRecipe::paper(120)
    };
    let p = spv_periodic_packing(&recipe, 3, 1e-9).unwrap();
    let b = p.domain.unwrap();
    let a0: f64 = p.cells.target_areas().iter().sum();
    assert!((b.ly() / b.lx() - 0.5).abs() < 1e-15);
    assert!((b.lx() * b.ly() - a0).abs() < 1e-12 * a0);
    let mean = a0 / 120.0;
    assert!(
        (mean / (std::f64::consts::PI * 9.0) - 1.0).abs() < 0.05,
        "mean A0 {mean}"
    );
    let mut spv = p.potential(PaperBoundary::default()).unwrap();
    let mut f = vec![Vec2::zeros(); 120];
    spv.forces(&p.positions, &mut f).unwrap();
    let fmax = f.iter().map(|v| v.norm()).fold(0.0, f64::max);
    assert!(fmax < 1e-9, "max |F| {fmax}");
    let total: f64 = spv
        .areas_perimeters(&p.positions)
        .unwrap()
        .iter()
        .map(|x| x[0])
        .sum();
    assert!((total - b.lx() * b.ly()).abs() < 1e-10 * total);
}
