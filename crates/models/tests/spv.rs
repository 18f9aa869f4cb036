//! The self-propelled Voronoi model against independent values: the regular hexagonal lattice in
//! closed form, central finite differences of the energy (forces) and of the forces (Hessian),
//! tiles against the geometry crate's `Tessellation`, and invariances — periodic and open.

use proptest::prelude::*;
use swirl_geometry::{PeriodicBox, Tessellation};
use swirl_models::{Error, PaperBoundary, Potential, Spv, SpvCells, Vec2};

/// Generators of a triangular lattice of spacing `a`, `nx × ny` sites (`ny` even), in the box
/// `nx·a × ny·a·√3/2` that fits it periodically. Every tile is a regular hexagon of area
/// `(√3/2)a²` and perimeter `2√3·a`.
fn triangular(nx: usize, ny: usize, a: f64) -> (PeriodicBox, Vec<Vec2>) {
    let h = a * 3f64.sqrt() / 2.0;
    let b = PeriodicBox::new(nx as f64 * a, ny as f64 * h).unwrap();
    let mut p = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let x = (i as f64 + 0.5 * (j % 2) as f64 + 0.25) * a;
            p.push(Vec2::new(x, (j as f64 + 0.5) * h));
        }
    }
    (b, p)
}

/// Shortest Voronoi edge of the tessellation (open tiles included: a flip there hands a short
/// edge to the neighbouring cells). At a zero-length edge (a T1 point) the perimeters, and so the
/// forces, have a kink: finite differences across it measure the jump, not a derivative, so
/// configurations within `1e-3` of one are skipped by the difference tests.
fn shortest_edge(domain: Option<&PeriodicBox>, pos: &[Vec2]) -> f64 {
    let t = match domain {
        Some(b) => Tessellation::periodic(b, pos).unwrap(),
        None => Tessellation::open(pos).unwrap(),
    };
    (0..pos.len())
        .flat_map(|i| {
            let v = t.vertices(i).to_vec();
            let d = v.len();
            let closed = !t.is_boundary(i);
            (0..d)
                .filter(move |&k| closed || k + 1 < d)
                .map(move |k| (v[(k + 1) % d] - v[k]).norm())
        })
        .fold(f64::INFINITY, f64::min)
}

/// Whether some pair sits within `1e-3` of the open boundary's repulsion range, where the
/// repulsion's second derivative jumps by its stiffness (its forces stay continuous).
fn near_repulsion_edge(pos: &[Vec2]) -> bool {
    let a = PaperBoundary::default().repulsion_range;
    (0..pos.len()).any(|i| (i + 1..pos.len()).any(|j| ((pos[j] - pos[i]).norm() - a).abs() < 1e-3))
}

fn max_norm(f: &[Vec2]) -> f64 {
    f.iter().map(|v| v.norm()).fold(0.0, f64::max)
}

#[test]
fn hexagonal_lattice_in_closed_form() {
    let a = 1.3;
    let (b, pos) = triangular(6, 4, a);
    let area = 3f64.sqrt() / 2.0 * a * a;
    let perimeter = 2.0 * 3f64.sqrt() * a;
    let p_hex = 2.0 * (2.0 * 3f64.sqrt()).sqrt();
    // p0 of the hexagon with A0 = its area: zero energy, zero force.
    let cells = SpvCells::new(vec![area; pos.len()], p_hex, 1.0, 1.0).unwrap();
    let mut spv = Spv::periodic(b, cells).unwrap();
    let mut f = vec![Vec2::zeros(); pos.len()];
    let e = spv.forces(&pos, &mut f).unwrap();
    assert!(e.abs() < 1e-25, "energy {e}");
    assert!(max_norm(&f) < 1e-13, "force {}", max_norm(&f));
    for [ai, pi] in spv.areas_perimeters(&pos).unwrap() {
        assert!((ai - area).abs() < 1e-13 && (pi - perimeter).abs() < 1e-13);
    }
    // Another p0 and A0: every tile pays (K/2)(A−A0)² + (Γ/2)(P − p0√A0)², still no force.
    let (p0, a0, k, g) = (3.5, 2.0, 0.7, 1.9);
    let cells = SpvCells::new(vec![a0; pos.len()], p0, k, g).unwrap();
    let mut spv = Spv::periodic(b, cells).unwrap();
    let e = spv.forces(&pos, &mut f).unwrap();
    let per_cell = 0.5 * k * (area - a0).powi(2) + 0.5 * g * (perimeter - p0 * a0.sqrt()).powi(2);
    assert!((e / pos.len() as f64 - per_cell).abs() < 1e-13 * per_cell);
    assert!(max_norm(&f) < 1e-12, "force {}", max_norm(&f));
}

/// Central differences of the energy in every coordinate (Richardson-extrapolated from steps `h`
/// and `h/2`, error O(h⁴): random tiles can be nearly degenerate and strongly curved), against the
/// forces.
fn check_forces(spv: &mut Spv, pos: &[Vec2], h: f64) -> Result<(), TestCaseError> {
    let mut f = vec![Vec2::zeros(); pos.len()];
    spv.forces(pos, &mut f).unwrap();
    let scale = max_norm(&f).max(1e-3);
    let mut p = pos.to_vec();
    let mut diff = |p: &mut Vec<Vec2>, i: usize, alpha: usize, h: f64| {
        p[i][alpha] = pos[i][alpha] + h;
        let ep = spv.energy(p).unwrap();
        p[i][alpha] = pos[i][alpha] - h;
        let em = spv.energy(p).unwrap();
        p[i][alpha] = pos[i][alpha];
        -(ep - em) / (2.0 * h)
    };
    for (i, fi) in f.iter().enumerate() {
        for (alpha, &fa) in fi.iter().enumerate() {
            let fd = (4.0 * diff(&mut p, i, alpha, 0.5 * h) - diff(&mut p, i, alpha, h)) / 3.0;
            prop_assert!(
                (fd - fa).abs() <= 1e-7 * scale,
                "cell {i} component {alpha}: force {fa} vs finite difference {fd} (scale {scale})"
            );
        }
    }
    Ok(())
}

/// Central differences of the forces (Richardson-extrapolated from steps `h` and `h/2`, error
/// O(h⁴)) against the Hessian; Voronoi tiles next to near-degenerate triangles make some entries
/// large and strongly curved, so plain O(h²) differences are not an accurate enough reference.
fn check_hessian(spv: &mut Spv, pos: &[Vec2], h: f64) -> Result<(), TestCaseError> {
    let n = pos.len();
    let k = spv.hessian(pos).unwrap().to_dense();
    let scale = k.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let mut p = pos.to_vec();
    let (mut fp, mut fm) = (vec![Vec2::zeros(); n], vec![Vec2::zeros(); n]);
    let mut diff = |p: &mut Vec<Vec2>, j: usize, beta: usize, h: f64| {
        p[j][beta] = pos[j][beta] + h;
        spv.forces(p, &mut fp).unwrap();
        p[j][beta] = pos[j][beta] - h;
        spv.forces(p, &mut fm).unwrap();
        p[j][beta] = pos[j][beta];
        (0..2 * n)
            .map(|r| -(fp[r / 2][r % 2] - fm[r / 2][r % 2]) / (2.0 * h))
            .collect::<Vec<f64>>()
    };
    for j in 0..n {
        for beta in 0..2 {
            let coarse = diff(&mut p, j, beta, h);
            let fine = diff(&mut p, j, beta, 0.5 * h);
            for r in 0..2 * n {
                let fd = (4.0 * fine[r] - coarse[r]) / 3.0;
                let kij = k[r * 2 * n + 2 * j + beta];
                prop_assert!(
                    (fd - kij).abs() <= 1e-6 * scale,
                    "K[{}{}, {j}{beta}] = {kij} vs finite difference {fd}",
                    r / 2,
                    r % 2
                );
            }
        }
    }
    Ok(())
}

/// `n` random cells in a periodic box of area `n` (mean tile area 1), target areas spread ±15 %.
fn periodic_config() -> impl Strategy<Value = (PeriodicBox, Vec<Vec2>, Vec<f64>)> {
    (4usize..30, 0.5..2.0f64).prop_flat_map(|(n, aspect)| {
        let lx = (n as f64 * aspect).sqrt();
        let ly = n as f64 / lx;
        (
            prop::collection::vec((0.0..lx, 0.0..ly), n),
            prop::collection::vec(0.85..1.15f64, n),
        )
            .prop_map(move |(p, a0)| {
                (
                    PeriodicBox::new(lx, ly).unwrap(),
                    p.into_iter().map(|(x, y)| Vec2::new(x, y)).collect(),
                    a0,
                )
            })
    })
}

/// An open sheet: `n` cells inside a disk, ringed by boundary particles on a circle (counter-
/// clockwise, spacing ≈ 0.8, radial jitter).
fn open_config() -> impl Strategy<Value = (Vec<Vec2>, usize, Vec<f64>)> {
    (8usize..30).prop_flat_map(|n| {
        let r = (n as f64 / std::f64::consts::PI).sqrt() + 0.6;
        let m = (2.0 * std::f64::consts::PI * r / 0.8).round() as usize;
        (
            prop::collection::vec((0.0..1.0f64, 0.0..1.0f64), n),
            prop::collection::vec(-0.15..0.15f64, m),
            prop::collection::vec(0.85..1.15f64, n),
        )
            .prop_map(move |(cells, jitter, a0)| {
                let mut p: Vec<Vec2> = cells
                    .into_iter()
                    .map(|(u, t)| {
                        let (rr, th) = ((r - 0.7) * u.sqrt(), 2.0 * std::f64::consts::PI * t);
                        Vec2::new(rr * th.cos(), rr * th.sin())
                    })
                    .collect();
                for (k, j) in jitter.iter().enumerate() {
                    let th = 2.0 * std::f64::consts::PI * k as f64 / m as f64;
                    p.push(Vec2::new((r + j) * th.cos(), (r + j) * th.sin()));
                }
                (p, m, a0)
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn periodic_forces_are_minus_the_energy_gradient(
        (b, pos, a0) in periodic_config(),
        p0 in 3.0..4.2f64,
    ) {
        prop_assume!(shortest_edge(Some(&b), &pos) > 1e-3);
        let mut spv = Spv::periodic(b, SpvCells::new(a0, p0, 1.0, 0.8).unwrap()).unwrap();
        check_forces(&mut spv, &pos, 1e-6)?;
        // Total force zero; energy unchanged by a translation and by relabelling.
        let mut f = vec![Vec2::zeros(); pos.len()];
        let e = spv.forces(&pos, &mut f).unwrap();
        let total: Vec2 = f.iter().sum();
        prop_assert!(total.norm() <= 1e-12 * max_norm(&f).max(1.0) * pos.len() as f64);
        let shifted: Vec<Vec2> = pos.iter().map(|p| p + Vec2::new(0.37, -1.9)).collect();
        let mut fresh = spv.clone();
        prop_assert!((fresh.energy(&shifted).unwrap() - e).abs() <= 1e-12 * e.max(1.0));
    }

    #[test]
    fn open_forces_are_minus_the_energy_gradient(
        (pos, m, a0) in open_config(),
        p0 in 3.0..4.2f64,
    ) {
        prop_assume!(shortest_edge(None, &pos) > 1e-3);
        let cells = SpvCells::new(a0, p0, 1.0, 0.8).unwrap();
        let mut spv = Spv::open(cells, m, PaperBoundary::default()).unwrap();
        check_forces(&mut spv, &pos, 1e-6)?;
        let mut f = vec![Vec2::zeros(); pos.len()];
        let e = spv.forces(&pos, &mut f).unwrap();
        let total: Vec2 = f.iter().sum();
        prop_assert!(total.norm() <= 1e-12 * max_norm(&f).max(1.0) * pos.len() as f64);
        // Rotation about an arbitrary point leaves the energy unchanged.
        let (c, s) = (0.3f64.cos(), 0.3f64.sin());
        let rotated: Vec<Vec2> = pos
            .iter()
            .map(|p| {
                let q = p - Vec2::new(1.0, 2.0);
                Vec2::new(c * q.x - s * q.y, s * q.x + c * q.y)
            })
            .collect();
        let mut fresh = Spv::open(spv.cells().clone(), m, PaperBoundary::default()).unwrap();
        prop_assert!((fresh.energy(&rotated).unwrap() - e).abs() <= 1e-12 * e.max(1.0));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn periodic_hessian_is_the_force_jacobian((b, pos, a0) in periodic_config()) {
        prop_assume!(shortest_edge(Some(&b), &pos) > 1e-3);
        let mut spv = Spv::periodic(b, SpvCells::new(a0, 3.7, 1.0, 0.8).unwrap()).unwrap();
        check_hessian(&mut spv, &pos, 1e-5)?;
        // Translation invariance: every row of K sums to zero in each component.
        let h = spv.hessian(&pos).unwrap();
        let ones: Vec<Vec2> = vec![Vec2::new(1.0, 0.0); pos.len()];
        let mut y = vec![Vec2::zeros(); pos.len()];
        h.mul(&ones, &mut y);
        let scale = h.diagonal().iter().map(|d| d[0].abs()).fold(0.0, f64::max);
        prop_assert!(max_norm(&y) <= 1e-12 * scale * 10.0, "{}", max_norm(&y));
    }

    #[test]
    fn open_hessian_is_the_force_jacobian((pos, m, a0) in open_config()) {
        prop_assume!(shortest_edge(None, &pos) > 1e-3 && !near_repulsion_edge(&pos));
        let cells = SpvCells::new(a0, 3.7, 1.0, 0.8).unwrap();
        let mut spv = Spv::open(cells, m, PaperBoundary::default()).unwrap();
        check_hessian(&mut spv, &pos, 1e-5)?;
    }
}

#[test]
fn tiles_match_the_tessellation_and_relabelling_leaves_energy_unchanged() {
    let (b, mut pos) = triangular(8, 6, 1.0);
    // Disorder the lattice strongly.
    for (i, p) in pos.iter_mut().enumerate() {
        let t = i as f64 * 2.399;
        *p += Vec2::new(t.cos(), t.sin()) * 0.35;
    }
    let n = pos.len();
    let a0: Vec<f64> = (0..n).map(|i| 0.8 + 0.01 * i as f64).collect();
    let mut spv = Spv::periodic(b, SpvCells::new(a0.clone(), 3.6, 1.0, 1.0).unwrap()).unwrap();
    let t = Tessellation::periodic(&b, &pos).unwrap();
    for (i, [a, p]) in spv.areas_perimeters(&pos).unwrap().into_iter().enumerate() {
        assert!((a - t.area(i).unwrap()).abs() < 1e-12);
        assert!((p - t.perimeter(i).unwrap()).abs() < 1e-12);
    }
    let e = spv.energy(&pos).unwrap();
    // Reverse the labels (positions and per-cell targets together).
    let rpos: Vec<Vec2> = pos.iter().rev().cloned().collect();
    let ra0: Vec<f64> = a0.iter().rev().cloned().collect();
    let mut r = Spv::periodic(b, SpvCells::new(ra0, 3.6, 1.0, 1.0).unwrap()).unwrap();
    assert!((r.energy(&rpos).unwrap() - e).abs() < 1e-12 * e);
}

#[test]
fn elongated_tiles_and_three_neighbour_cells() {
    // A 3 × 0.5 rectangular lattice (jittered so that no four points are cocircular) gives tiles
    // of about 3 × 0.5: shape index near 2·3.5/√1.5 ≈ 5.7.
    // A cell between three far neighbours has a triangle-shaped tile.
    let b = PeriodicBox::new(12.0, 4.0).unwrap();
    let stretched: Vec<Vec2> = (0..32)
        .map(|i| {
            let (x, y) = (i % 4, i / 4);
            let (jx, jy) = (0.01 * ((i * 7) % 5) as f64, 0.013 * ((i * 3) % 4) as f64);
            Vec2::new(3.0 * x as f64 + jx, 0.5 * y as f64 + 0.25 + jy)
        })
        .collect();
    let mut spv = Spv::periodic(b, SpvCells::new(vec![1.5; 32], 3.8, 1.0, 1.0).unwrap()).unwrap();
    let shapes = spv.shape_indices(&stretched).unwrap();
    assert!(shapes.iter().all(|&s| s > 5.0), "{shapes:?}");
    check_forces(&mut spv, &stretched, 1e-6).unwrap();
    check_hessian(&mut spv, &stretched, 1e-5).unwrap();

    let pts = vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(1.0, 0.0),
        Vec2::new(-0.5, 0.9),
        Vec2::new(-0.5, -0.9),
    ];
    let mut p = pts.clone();
    // Three cells around cell 0, plus a ring of boundary particles far away.
    for k in 0..12 {
        let th = 2.0 * std::f64::consts::PI * k as f64 / 12.0;
        p.push(Vec2::new(3.0 * th.cos(), 3.0 * th.sin()));
    }
    let cells = SpvCells::new(vec![1.0; 4], 3.6, 1.0, 1.0).unwrap();
    let mut spv = Spv::open(cells, 12, PaperBoundary::default()).unwrap();
    assert_eq!(spv.mesh().map(|m| m.fan(0).len()), None);
    spv.energy(&p).unwrap();
    assert_eq!(spv.mesh().unwrap().fan(0).len(), 3);
    check_forces(&mut spv, &p, 1e-6).unwrap();
    check_hessian(&mut spv, &p, 1e-5).unwrap();
}

#[test]
fn bad_input_is_a_typed_error() {
    assert!(matches!(
        SpvCells::new(vec![1.0, -1.0], 3.6, 1.0, 1.0),
        Err(Error::InvalidCellParameter { index: 1, .. })
    ));
    assert!(matches!(
        SpvCells::new(vec![1.0, f64::NAN], 3.6, 1.0, 1.0),
        Err(Error::InvalidCellParameter { index: 1, .. })
    ));
    assert!(matches!(
        SpvCells::new(vec![1.0], -3.6, 1.0, 1.0),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        SpvCells::new(vec![1.0], 3.6, -1.0, 1.0),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        SpvCells::new(vec![], 3.6, 1.0, 1.0),
        Err(Error::InvalidParameter { .. })
    ));
    let cells = SpvCells::new(vec![1.0; 2], 3.6, 1.0, 1.0).unwrap();
    let mut spv = Spv::periodic(PeriodicBox::square(2.0).unwrap(), cells.clone()).unwrap();
    assert!(matches!(
        spv.energy(&[Vec2::new(0.0, 0.0)]),
        Err(Error::LengthMismatch { .. })
    ));
    assert!(
        spv.energy(&[Vec2::new(0.0, 0.0), Vec2::new(f64::NAN, 1.0)])
            .is_err()
    );
    // A clockwise ring, and a cell outside the ring.
    let mut p = vec![Vec2::new(0.1, 0.0), Vec2::new(-0.1, 0.2)];
    for k in 0..8 {
        let th = -2.0 * std::f64::consts::PI * k as f64 / 8.0;
        p.push(Vec2::new(2.0 * th.cos(), 2.0 * th.sin()));
    }
    let mut open = Spv::open(cells.clone(), 8, PaperBoundary::default()).unwrap();
    let err = open.energy(&p).unwrap_err().to_string();
    assert!(err.contains("counter-clockwise"), "{err}");
    for k in 0..8 {
        p[2 + k].y = -p[2 + k].y;
    }
    p[0] = Vec2::new(5.0, 0.0);
    let mut open = Spv::open(cells, 8, PaperBoundary::default()).unwrap();
    let err = open.energy(&p).unwrap_err().to_string();
    assert!(err.contains("hull"), "{err}");
}
