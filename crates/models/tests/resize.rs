//! Disks born and removed: forces equal those of disks built afresh with the same cells, the
//! phase-in stiffness rule by hand and by finite differences, coordination by hand.

use swirl_geometry::PeriodicBox;
use swirl_models::{Potential, Resizable, SoftDisks, Vec2};

fn forces(d: &mut SoftDisks<PeriodicBox>, r: &[Vec2]) -> (f64, Vec<Vec2>) {
    let mut f = vec![Vec2::zeros(); r.len()];
    let e = d.forces(r, &mut f).unwrap();
    (e, f)
}

fn grid(n: usize) -> Vec<Vec2> {
    (0..n)
        .map(|i| Vec2::new(1.7 * (i % 6) as f64 + 0.1 * i as f64, 1.8 * (i / 6) as f64))
        .collect()
}

#[test]
fn births_and_removals_give_the_forces_of_disks_built_afresh() {
    let b = PeriodicBox::square(12.0).unwrap();
    let mut pos = grid(24);
    let mut radii: Vec<f64> = (0..24).map(|i| 0.9 + 0.01 * i as f64).collect();
    let mut d = SoftDisks::new(b, radii.clone(), 2.0).unwrap();
    forces(&mut d, &pos); // the list is built
    // A larger cell than any (its reach exceeds the old list's range), then a removal and a
    // birth that leave the count unchanged but relabel the cells.
    d.push_cell(1.5).unwrap();
    radii.push(1.5);
    pos.push(Vec2::new(4.0, 4.0));
    let fresh = |radii: &[f64]| SoftDisks::new(b, radii.to_vec(), 2.0).unwrap();
    assert_eq!(forces(&mut d, &pos), forces(&mut fresh(&radii), &pos));
    d.remove_cell(3).unwrap();
    radii.remove(3);
    pos.remove(3);
    d.push_cell(0.95).unwrap();
    radii.push(0.95);
    pos.push(Vec2::new(8.1, 2.2));
    assert_eq!(pos.len(), 25);
    let (e, f) = forces(&mut d, &pos);
    let (e0, f0) = forces(&mut fresh(&radii), &pos);
    assert_eq!(e.to_bits(), e0.to_bits());
    assert_eq!(f, f0);
    assert!(
        f.iter().map(|v| v.norm()).fold(0.0, f64::max) > 0.1,
        "cells touch"
    );
}

/// The smallest size the integrator's step limit uses follows births, removals and new radii:
/// the minimum of the radii as they are now.
#[test]
fn the_smallest_size_follows_the_radii() {
    let b = PeriodicBox::square(12.0).unwrap();
    let mut d = SoftDisks::new(b, vec![1.0, 0.8, 1.2], 1.0).unwrap();
    assert_eq!(d.smallest_size(), 0.8);
    d.push_cell(0.5).unwrap();
    assert_eq!(d.smallest_size(), 0.5);
    d.push_cell(0.9).unwrap();
    assert_eq!(d.smallest_size(), 0.5);
    d.remove_cell(3).unwrap(); // the 0.5
    assert_eq!(d.smallest_size(), 0.8);
    d.remove_cell(1).unwrap(); // the 0.8
    assert_eq!(d.smallest_size(), 0.9);
    d.set_radii(vec![2.0, 0.3, 1.0]).unwrap();
    assert_eq!(d.smallest_size(), 0.3);
}

/// Two disks of radius 1 at distance 1.5: full stiffness gives |F| = k·0.5.
#[test]
fn the_pair_stiffness_follows_the_phase_in_rule() {
    let b = PeriodicBox::square(10.0).unwrap();
    let pos = [Vec2::new(1.0, 1.0), Vec2::new(2.5, 1.0)];
    let mut d = SoftDisks::new(b, vec![1.0, 1.0], 2.0).unwrap();
    // (α_i, α_j) → α_ij: both young → α_i + α_j − 1, else α_i α_j.
    for (ai, aj, aij) in [
        (0.5, 0.5, 0.0),
        (0.75, 0.75, 0.5),
        (0.6, 0.9, 0.5),
        (0.5, 1.0, 0.5),
        (0.75, 1.0, 0.75),
        (1.0, 1.0, 1.0),
    ] {
        let young: Vec<(usize, f64)> = [ai, aj]
            .into_iter()
            .enumerate()
            .filter(|(_, a)| *a < 1.0)
            .collect();
        d.set_phase_in(&young).unwrap();
        let (e, f) = forces(&mut d, &pos);
        assert!((f[1].x - 2.0 * 0.5 * aij).abs() < 1e-15, "{ai} {aj}: {f:?}");
        assert!((e - 0.5 * 2.0 * aij * 0.25).abs() < 1e-15);
        assert_eq!(d.energy(&pos).unwrap().to_bits(), e.to_bits());
    }
    d.set_phase_in(&[]).unwrap();
    assert!((forces(&mut d, &pos).1[1].x - 1.0).abs() < 1e-15);
}

/// With cells phasing in, forces are −∂V/∂r (central differences, harmonic and attractive).
#[test]
fn phased_forces_are_the_gradient_of_the_phased_energy() {
    let b = PeriodicBox::square(12.0).unwrap();
    let pos = grid(24);
    let radii: Vec<f64> = (0..24).map(|i| 0.9 + 0.01 * i as f64).collect();
    let phase: Vec<f64> = (0..24)
        .map(|i| {
            if i % 3 == 0 {
                0.5 + 0.02 * i as f64
            } else {
                1.0
            }
        })
        .collect();
    // The second set makes other cells young without moving anything (the pairs to correct
    // must be found again), the third only changes the factors.
    let other: Vec<f64> = phase.iter().rev().cloned().collect();
    let older: Vec<f64> = other
        .iter()
        .map(|a| if *a < 1.0 { a + 0.01 } else { 1.0 })
        .collect();
    let mut models = [
        SoftDisks::new(b, radii.clone(), 2.0).unwrap(),
        SoftDisks::attractive(b, radii.clone(), 2.0, 1.15).unwrap(),
    ];
    for (m, phase) in [
        (0, &phase),
        (1, &phase),
        (0, &other),
        (1, &other),
        (0, &older),
    ] {
        let d = &mut models[m];
        let young: Vec<(usize, f64)> = phase
            .iter()
            .cloned()
            .enumerate()
            .filter(|(_, a)| *a < 1.0)
            .collect();
        d.set_phase_in(&young).unwrap();
        let (_, f) = forces(d, &pos);
        let h = 1e-6;
        for i in 0..24 {
            for c in 0..2 {
                let mut p = pos.clone();
                p[i][c] += h;
                let up = d.energy(&p).unwrap();
                p[i][c] -= 2.0 * h;
                let down = d.energy(&p).unwrap();
                let fd = -(up - down) / (2.0 * h);
                assert!((fd - f[i][c]).abs() < 1e-7, "{i},{c}: {fd} vs {}", f[i][c]);
            }
        }
        let total: Vec2 = f.iter().sum();
        assert!(total.norm() < 1e-12);
    }
}

#[test]
fn coordination_counts_the_cells_within_reach() {
    let b = PeriodicBox::square(20.0).unwrap();
    // Unit disks: 1 at 1.9 from 0 (touching), 2 at 2.1 (not touching, but within the
    // attraction's reach 2·1.3 = 2.6), 3 far away.
    let pos = [
        Vec2::new(5.0, 5.0),
        Vec2::new(6.9, 5.0),
        Vec2::new(5.0, 7.1),
        Vec2::new(15.0, 15.0),
    ];
    let mut z = Vec::new();
    let mut d = SoftDisks::new(b, vec![1.0; 4], 1.0).unwrap();
    d.coordination(&pos, &mut z).unwrap();
    assert_eq!(z, [1, 1, 0, 0]);
    let mut d = SoftDisks::attractive(b, vec![1.0; 4], 1.0, 1.15).unwrap();
    d.coordination(&pos, &mut z).unwrap();
    // 1–2 are √(1.9² + 2.1²) = 2.83 apart: beyond 2.6.
    assert_eq!(z, [2, 1, 1, 0]);
}

#[test]
fn bad_cells_and_factors_are_refused() {
    let b = PeriodicBox::square(10.0).unwrap();
    let mut d = SoftDisks::new(b, vec![1.0, 1.0], 1.0).unwrap();
    assert!(
        d.push_cell(f64::NAN)
            .unwrap_err()
            .to_string()
            .contains("radius")
    );
    assert!(d.push_cell(0.0).is_err());
    assert!(d.remove_cell(2).is_err());
    assert!(
        d.set_phase_in(&[(0, 0.4)])
            .unwrap_err()
            .to_string()
            .contains("phase-in")
    );
    assert!(d.set_phase_in(&[(2, 0.7)]).is_err());
    assert!(d.set_phase_in(&[(1, 0.7), (0, 0.7)]).is_err());
    assert!(d.set_radii(vec![]).is_err());
    d.remove_cell(0).unwrap();
    assert!(
        d.remove_cell(0)
            .unwrap_err()
            .to_string()
            .contains("last cell")
    );
}
