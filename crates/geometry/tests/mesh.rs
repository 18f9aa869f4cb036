//! The locally repaired [`Mesh`] against a fresh `spade` build after every step of random walks,
//! periodic and open, and its tiles against the [`Tessellation`].

use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use swirl_geometry::details::{RebuildReason, Repair, circumcentre};
use swirl_geometry::{Mesh, PeriodicBox, Tessellation, Vec2};

/// Tile area of cell `i` from the mesh fan (shoelace over circumcentres in the cell's frame).
fn fan_area(m: &Mesh, pos: &[Vec2], i: usize) -> f64 {
    let r = pos[i];
    let v: Vec<Vec2> = m
        .fan(i)
        .iter()
        .map(|f| {
            let t = m.triangles()[f.triangle as usize];
            let p = t.map(|c| m.image_position(pos, c));
            // The triangle in the cell's own frame: shift it so corner `corner` sits at r.
            let d = r - p[f.corner as usize];
            circumcentre(p[0] + d, p[1] + d, p[2] + d).0
        })
        .collect();
    let d = v.len();
    0.5 * (0..d)
        .map(|k| {
            let (p, q) = (v[k] - r, v[(k + 1) % d] - r);
            p.x * q.y - p.y * q.x
        })
        .sum::<f64>()
}

/// Random walk of `n` points; returns (flips, rebuilds, steps whose hull changed without a
/// rebuild).
fn walk(periodic: bool, n: usize, steps: usize, step: f64, seed: u64) -> (u64, u64, u64) {
    let l = (n as f64).sqrt();
    let domain = PeriodicBox::square(l).unwrap();
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut pos: Vec<Vec2> = (0..n)
        .map(|_| Vec2::new(rng.random::<f64>() * l, rng.random::<f64>() * l))
        .collect();
    let build = |p: &[Vec2]| {
        if periodic {
            Mesh::periodic(&domain, p).unwrap()
        } else {
            Mesh::open(p).unwrap()
        }
    };
    let mut mesh = build(&pos);
    let hull = |m: &Mesh| (0..n).map(|i| m.is_closed(i)).collect::<Vec<bool>>();
    let mut local_hull_changes = 0;
    for s in 0..steps {
        let before = hull(&mesh);
        for p in pos.iter_mut() {
            *p += Vec2::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5) * step;
        }
        let outcome = mesh.repair(&pos).unwrap();
        if !matches!(outcome, Repair::Rebuilt(_)) && hull(&mesh) != before {
            local_hull_changes += 1;
        }
        if let Repair::Rebuilt(r) = outcome {
            // Random points come arbitrarily close, so an independent move can carry one across
            // an edge (or, on the hull, make several changes at once that fold the mesh); flips
            // and single hull updates must handle the rest.
            assert!(
                r == RebuildReason::Inverted || (!periodic && r == RebuildReason::HullChanged),
                "step {s}: {r:?}"
            );
        }
        let fresh = build(&pos);
        assert_eq!(
            mesh.directed_edges(),
            fresh.directed_edges(),
            "step {s}: repaired mesh differs from a fresh build ({:?})",
            mesh.stats()
        );
    }
    if periodic {
        // Positions have wandered out of the box: tiles still match the folded tessellation.
        let t = Tessellation::periodic(&domain, &pos).unwrap();
        let mut total = 0.0;
        for i in 0..n {
            let a = fan_area(&mesh, &pos, i);
            assert!((a - t.area(i).unwrap()).abs() < 1e-10, "cell {i}");
            total += a;
        }
        assert!((total - l * l).abs() < 1e-9 * l * l);
    }
    (
        mesh.stats().flips,
        mesh.stats().rebuilds,
        local_hull_changes,
    )
}

#[test]
fn periodic_random_walk_of_ten_thousand_steps_matches_fresh_builds() {
    let (flips, rebuilds, _) = walk(true, 64, 10_000, 0.02, 1);
    // Flips do nearly all the work: fewer than 1 % of the steps need a rebuild (79 here).
    assert!(flips > 1000, "{flips} flips");
    assert!(rebuilds < 100, "{rebuilds} rebuilds");
}

#[test]
fn open_random_walk_matches_fresh_builds() {
    // The hull of random points changes often; it is followed locally, not rebuilt.
    let (flips, _, hull_changes) = walk(false, 64, 3000, 0.02, 2);
    assert!(flips > 100, "{flips} flips");
    assert!(
        hull_changes > 20,
        "{hull_changes} hull changes followed locally"
    );
    eprintln!("open walk: {hull_changes} hull changes followed locally");
}

#[test]
fn large_steps_rebuild_and_stay_correct() {
    // Steps of a whole spacing invert triangles: every repair is then a rebuild.
    let (_, rebuilds, _) = walk(true, 30, 200, 1.0, 3);
    assert!(rebuilds > 100, "{rebuilds} rebuilds");
}

#[test]
fn folding_positions_is_detected() {
    let domain = PeriodicBox::square(6.0).unwrap();
    let mut rng = Pcg64::seed_from_u64(4);
    let mut pos: Vec<Vec2> = (0..36)
        .map(|_| Vec2::new(rng.random::<f64>() * 6.0, rng.random::<f64>() * 6.0))
        .collect();
    let mut mesh = Mesh::periodic(&domain, &pos).unwrap();
    // Jump one cell by a box length, as a caller folding positions would.
    pos[7].x += 6.0;
    assert!(matches!(mesh.repair(&pos).unwrap(), Repair::Rebuilt(_)));
    assert_eq!(
        mesh.directed_edges(),
        Mesh::periodic(&domain, &pos).unwrap().directed_edges()
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Few cells (down to 3 periodic, 4 open) and random moves of varied size.
    #[test]
    fn repair_equals_fresh_build(
        n in 3usize..24,
        seed in 0u64..1000,
        step in 0.001f64..0.5,
        periodic in proptest::bool::ANY,
    ) {
        let n = if periodic { n } else { n + 1 };
        walk(periodic, n, 30, step, seed);
    }
}
