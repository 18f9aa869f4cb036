//! Property tests of the geometry crate against independent references: the O(N²) pair search,
//! the box area, Euler's relation on the torus, the defining property of circumcentres, and
//! invariance under translation and relabelling.

use proptest::prelude::*;
use swirl_geometry::details::brute_force_pairs;
use swirl_geometry::{Domain, Error, NeighbourList, OpenPlane, PeriodicBox, Tessellation, Vec2};

fn sorted(mut p: Vec<[u32; 2]>) -> Vec<[u32; 2]> {
    p.sort_unstable();
    p
}

/// Points uniform in `[0, lx) × [0, ly)` from unit-square samples.
fn scale(unit: &[(f64, f64)], lx: f64, ly: f64) -> Vec<Vec2> {
    unit.iter()
        .map(|&(x, y)| Vec2::new(x * lx, y * ly))
        .collect()
}

fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Checks the invariants of one tile: counter-clockwise and convex, and every vertex equidistant
/// from its three generators.
fn check_tile(t: &Tessellation, i: usize, scale: f64) -> Result<(), TestCaseError> {
    let v = t.vertices(i);
    let d = v.len();
    if d == 0 {
        return Ok(());
    }
    for k in 0..d {
        let g = t.vertex_generators(i, k).map(|im| t.image_position(im));
        let r: Vec<f64> = g.iter().map(|p| (v[k] - p).norm()).collect();
        let tol = 1e-9 * scale;
        prop_assert!(
            (r[0] - r[1]).abs() <= tol && (r[0] - r[2]).abs() <= tol,
            "vertex {k} of cell {i} not equidistant: {r:?}"
        );
        if !t.is_boundary(i) {
            // Turning left (or straight, for zero-length edges) at every vertex.
            let a = v[(k + 1) % d] - v[k];
            let b = v[(k + 2) % d] - v[(k + 1) % d];
            prop_assert!(
                cross(a, b) >= -1e-12 * scale * scale,
                "cell {i} not convex/CCW at vertex {k}"
            );
        }
    }
    Ok(())
}

fn check_symmetric(t: &Tessellation) -> Result<(), TestCaseError> {
    for i in 0..t.len() {
        for nb in t.neighbours(i) {
            let back = swirl_geometry::details::Image {
                index: i as u32,
                shift: [-nb.shift[0], -nb.shift[1]],
            };
            prop_assert!(
                t.neighbours(nb.index as usize).contains(&back),
                "{i} lists {nb:?} but not back"
            );
        }
    }
    Ok(())
}

/// Neighbours of cell `i` across Voronoi edges of positive length. In exactly cocircular
/// configurations the Delaunay triangulation is not unique and may add zero-length edges; the
/// neighbours across edges of positive length are unique.
fn edge_neighbours(t: &Tessellation, i: usize, scale: f64) -> Vec<usize> {
    let (nb, v) = (t.neighbours(i), t.vertices(i));
    let d = v.len();
    (0..nb.len())
        .filter(|&k| (v[k] - v[(k + d - 1) % d]).norm() > 1e-9 * scale)
        .map(|k| nb[k].index as usize)
        .collect()
}

fn unit_points(max: usize) -> impl Strategy<Value = Vec<(f64, f64)>> {
    prop::collection::vec((0.0..1.0f64, 0.0..1.0f64), 1..max)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn periodic_neighbour_list_equals_brute_force(
        unit in unit_points(400),
        lx in 3.0..30.0f64,
        aspect in 0.5..2.0f64,
        frac in 0.01..0.999f64,
        skin_frac in 0.0..0.5f64,
    ) {
        let ly = lx * aspect;
        let b = PeriodicBox::new(lx, ly).unwrap();
        let pts = scale(&unit, lx, ly);
        // Range up to just below half the smallest side: the small-box regime included.
        let range = frac * 0.5 * lx.min(ly);
        let skin = skin_frac * range;
        let mut list = NeighbourList::new(range - skin, skin).unwrap();
        prop_assert!(list.update(&b, &pts).unwrap());
        let reference = brute_force_pairs(&b, &pts, list.range());
        // Already in canonical (i, j) order.
        prop_assert_eq!(list.pairs().to_vec(), sorted(reference));
    }

    #[test]
    fn open_neighbour_list_equals_brute_force(
        unit in unit_points(400),
        extent in 0.1..1e3f64,
        range in 0.05..5.0f64,
    ) {
        let pts = scale(&unit, extent, extent * 0.3);
        let mut list = NeighbourList::new(range, 0.0).unwrap();
        list.update(&OpenPlane, &pts).unwrap();
        // Already in canonical (i, j) order.
        prop_assert_eq!(
            list.pairs().to_vec(),
            sorted(brute_force_pairs(&OpenPlane, &pts, range))
        );
    }

    #[test]
    fn per_point_reaches_keep_exactly_the_pairs_within_their_sum(
        unit in unit_points(300),
        reach_fracs in prop::collection::vec(0.0..=1.0f64, 300),
        lx in 6.0..30.0f64,
        skin in 0.0..0.5f64,
        periodic in any::<bool>(),
    ) {
        // The independent reference: every pair, its own range ρ_i + ρ_j + skin.
        let cutoff = 2.0;
        let pts = scale(&unit, lx, lx);
        let reaches: Vec<f64> = reach_fracs[..pts.len()].iter().map(|f| f * 0.5 * cutoff).collect();
        let mut list = NeighbourList::new(cutoff, skin).unwrap();
        list.set_reaches(&reaches).unwrap();
        let b = PeriodicBox::square(lx).unwrap();
        let d = |i: usize, j: usize| if periodic {
            b.displacement(pts[i], pts[j]).norm()
        } else {
            (pts[j] - pts[i]).norm()
        };
        if periodic {
            list.update(&b, &pts).unwrap();
        } else {
            list.update(&OpenPlane, &pts).unwrap();
        }
        let mut want = Vec::new();
        for i in 0..pts.len() {
            for j in i + 1..pts.len() {
                let range = reaches[i] + reaches[j] + skin;
                if d(i, j) * d(i, j) < range * range {
                    want.push([i as u32, j as u32]);
                }
            }
        }
        prop_assert_eq!(list.pairs().to_vec(), want);
    }

    #[test]
    fn verlet_list_keeps_every_close_pair(
        unit in unit_points(300),
        moves in prop::collection::vec((-1.0..1.0f64, -1.0..1.0f64), 300),
        reach_fracs in prop::collection::vec(0.0..=1.0f64, 300),
        steps in 1usize..20,
        with_reaches in any::<bool>(),
    ) {
        let l = 12.0;
        let b = PeriodicBox::square(l).unwrap();
        let mut pts = scale(&unit, l, l);
        let (cutoff, skin) = (1.5, 0.4);
        let mut list = NeighbourList::new(cutoff, skin).unwrap();
        // Each pair interacts within ρ_i + ρ_j (uniform: the cut-off).
        let reaches: Vec<f64> = if with_reaches {
            reach_fracs[..pts.len()].iter().map(|f| f * 0.5 * cutoff).collect()
        } else {
            vec![0.5 * cutoff; pts.len()]
        };
        if with_reaches {
            list.set_reaches(&reaches).unwrap();
        }
        list.update(&b, &pts).unwrap();
        for s in 0..steps {
            for (p, m) in pts.iter_mut().zip(&moves) {
                *p += Vec2::new(m.0, m.1) * 0.07 * (1.0 + s as f64 % 3.0);
            }
            list.update(&b, &pts).unwrap();
            let listed = sorted(list.pairs().to_vec());
            for pair in brute_force_pairs(&b, &pts, cutoff) {
                let [i, j] = pair.map(|k| k as usize);
                if b.displacement(pts[i], pts[j]).norm() >= reaches[i] + reaches[j] {
                    continue;
                }
                prop_assert!(listed.binary_search(&pair).is_ok(), "pair {pair:?} missing");
            }
        }
    }

    #[test]
    fn periodic_tessellation_invariants(
        unit in unit_points(300),
        lx in 0.5..50.0f64,
        aspect in 0.3..3.0f64,
    ) {
        let ly = lx * aspect;
        let b = PeriodicBox::new(lx, ly).unwrap();
        let pts = scale(&unit, lx, ly);
        let t = match Tessellation::periodic(&b, &pts) {
            Err(Error::DuplicatePoints { first, second, .. }) => {
                prop_assert_eq!(b.wrap(pts[first]), b.wrap(pts[second]));
                return Ok(());
            }
            other => other.unwrap(),
        };
        let total: f64 = (0..t.len()).map(|i| t.area(i).unwrap()).sum();
        prop_assert!(((total - lx * ly) / (lx * ly)).abs() < 1e-12, "Σ A = {total} vs {}", lx * ly);
        let (e, f) = t.euler_counts();
        prop_assert_eq!(t.len() as i64 - e as i64 + f as i64, 0, "V − E + F on the torus");
        check_symmetric(&t)?;
        for i in 0..t.len() {
            check_tile(&t, i, lx.max(ly))?;
        }
    }

    #[test]
    fn periodic_tessellation_invariant_under_translation_and_relabelling(
        unit in unit_points(200),
        shift in (-100.0..100.0f64, -100.0..100.0f64),
        seed in any::<u64>(),
    ) {
        let (lx, ly) = (9.0, 7.0);
        let b = PeriodicBox::new(lx, ly).unwrap();
        let pts = scale(&unit, lx, ly);
        let Ok(t) = Tessellation::periodic(&b, &pts) else { return Ok(()); };
        // A permutation from the seed (Fisher–Yates with a small LCG).
        let n = pts.len();
        let mut perm: Vec<usize> = (0..n).collect();
        let mut s = seed | 1;
        for i in (1..n).rev() {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            perm.swap(i, (s >> 33) as usize % (i + 1));
        }
        let moved: Vec<Vec2> = perm.iter().map(|&j| pts[j] + Vec2::new(shift.0, shift.1)).collect();
        let u = Tessellation::periodic(&b, &moved).unwrap();
        let mean = lx * ly / n as f64;
        for (i, &j) in perm.iter().enumerate() {
            let (a, a2) = (t.area(j).unwrap(), u.area(i).unwrap());
            prop_assert!((a - a2).abs() < 1e-9 * mean, "area of cell {j}: {a} vs {a2}");
            let (p, p2) = (t.perimeter(j).unwrap(), u.perimeter(i).unwrap());
            prop_assert!((p - p2).abs() < 1e-9 * mean.sqrt());
            let mut nb = edge_neighbours(&t, j, lx);
            let mut nb2: Vec<usize> = edge_neighbours(&u, i, lx).iter().map(|&x| perm[x]).collect();
            nb.sort_unstable();
            nb2.sort_unstable();
            prop_assert_eq!(nb, nb2);
        }
    }

    #[test]
    fn open_tessellation_invariants(unit in unit_points(200), extent in 1e-3..1e3f64) {
        let pts = scale(&unit, extent, extent);
        let Ok(t) = Tessellation::open(&pts) else { return Ok(()); };
        check_symmetric(&t)?;
        for i in 0..t.len() {
            check_tile(&t, i, extent)?;
            if !t.is_boundary(i) {
                prop_assert!(t.area(i).unwrap() > 0.0);
                prop_assert_eq!(t.vertices(i).len(), t.neighbours(i).len());
            } else if !t.vertices(i).is_empty() {
                prop_assert_eq!(t.vertices(i).len() + 1, t.neighbours(i).len());
            }
        }
    }
}

/// Triangular lattice of spacing `d` filling a periodic box exactly.
fn triangular(nx: usize, ny: usize, d: f64) -> (PeriodicBox, Vec<Vec2>) {
    let h = d * 3f64.sqrt() / 2.0;
    let b = PeriodicBox::new(nx as f64 * d, ny as f64 * h).unwrap();
    let mut pts = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let x = (i as f64 + 0.5 * (j % 2) as f64 + 0.25) * d;
            pts.push(Vec2::new(x, (j as f64 + 0.5) * h));
        }
    }
    (b, pts)
}

#[test]
fn triangular_lattice_tiles_are_regular_hexagons() {
    let d = 1.3;
    let (b, pts) = triangular(8, 10, d);
    let t = Tessellation::periodic(&b, &pts).unwrap();
    // Regular hexagon of inradius d/2: area (√3/2) d², perimeter 6 · d/√3.
    for i in 0..t.len() {
        assert_eq!(t.neighbours(i).len(), 6);
        assert!((t.area(i).unwrap() - 3f64.sqrt() / 2.0 * d * d).abs() < 1e-12);
        assert!((t.perimeter(i).unwrap() - 6.0 * d / 3f64.sqrt()).abs() < 1e-12);
    }
    let mut list = NeighbourList::new(1.05 * d, 0.0).unwrap();
    list.update(&b, &pts).unwrap();
    assert_eq!(list.pairs().len(), 3 * pts.len(), "six contacts per cell");
}

#[test]
fn square_lattice_is_cocircular_but_valid() {
    // Every Delaunay quad is cocircular: spade may split copies differently; the tessellation
    // must still give unit squares with a symmetric neighbour relation.
    for (n, shift) in [(5, 0.5), (6, 0.0), (4, 0.25)] {
        let b = PeriodicBox::square(n as f64).unwrap();
        let pts: Vec<Vec2> = (0..n * n)
            .map(|k| Vec2::new((k % n) as f64 + shift, (k / n) as f64 + shift))
            .collect();
        let t = Tessellation::periodic(&b, &pts).unwrap();
        for i in 0..t.len() {
            assert!((t.area(i).unwrap() - 1.0).abs() < 1e-12, "cell {i}");
            assert!((t.perimeter(i).unwrap() - 4.0).abs() < 1e-12, "cell {i}");
        }
        check_symmetric(&t).unwrap();
    }
}

#[test]
fn two_and_three_points_in_a_periodic_box() {
    let b = PeriodicBox::new(2.0, 1.0).unwrap();
    let t = Tessellation::periodic(&b, &[Vec2::new(0.5, 0.5), Vec2::new(1.5, 0.5)]).unwrap();
    for i in 0..2 {
        assert!((t.area(i).unwrap() - 1.0).abs() < 1e-12);
    }
    let b = PeriodicBox::new(3.0, 1.0).unwrap();
    let pts = [
        Vec2::new(0.5, 0.2),
        Vec2::new(1.5, 0.7),
        Vec2::new(2.5, 0.4),
    ];
    let t = Tessellation::periodic(&b, &pts).unwrap();
    let total: f64 = (0..3).map(|i| t.area(i).unwrap()).sum();
    assert!((total - 3.0).abs() < 1e-12);
}

#[test]
fn collinear_open_points_are_all_boundary() {
    let pts: Vec<Vec2> = (0..5)
        .map(|i| Vec2::new(i as f64, 2.0 * i as f64))
        .collect();
    let t = Tessellation::open(&pts).unwrap();
    for i in 0..5 {
        assert!(t.is_boundary(i));
        assert!(t.vertices(i).is_empty());
        assert_eq!(t.area(i), None);
    }
    assert_eq!(t.neighbours(0).len(), 1);
    assert_eq!(t.neighbours(2).len(), 2);
}

#[test]
fn range_at_half_box_is_an_error() {
    let b = PeriodicBox::new(10.0, 4.0).unwrap();
    let mut list = NeighbourList::new(1.9, 0.1).unwrap();
    let pts = [Vec2::new(1.0, 1.0), Vec2::new(2.0, 2.0)];
    assert!(matches!(
        list.update(&b, &pts),
        Err(Error::RangeTooLarge { range, limit }) if range == 2.0 && limit == 2.0
    ));
    assert!(NeighbourList::new(-1.0, 0.1).is_err());
    assert!(NeighbourList::new(1.0, f64::NAN).is_err());
}

#[test]
fn reaches_of_half_the_cutoff_are_the_uniform_list_and_bad_reaches_are_refused() {
    let (b, pts) = triangular(12, 12, 1.0);
    let mut uniform = NeighbourList::new(1.05, 0.3).unwrap();
    uniform.update(&b, &pts).unwrap();
    let mut per_point = NeighbourList::new(1.05, 0.3).unwrap();
    per_point.set_reaches(&vec![0.525; pts.len()]).unwrap();
    per_point.update(&b, &pts).unwrap();
    // 144 points with 6 neighbours each at 1 (the next shell, √3, is beyond 1.35).
    assert_eq!(uniform.pairs().len(), 144 * 3);
    assert_eq!(per_point.pairs(), uniform.pairs());
    // One reach per point, each in [0, cutoff/2].
    assert!(per_point.set_reaches(&[0.6]).is_err());
    assert!(per_point.set_reaches(&[f64::NAN]).is_err());
    assert!(per_point.set_reaches(&[-0.1]).is_err());
    per_point.set_reaches(&[0.5; 3]).unwrap();
    assert!(per_point.update(&b, &pts).is_err());
    // Back to the uniform range.
    per_point.set_reaches(&[]).unwrap();
    per_point.update(&b, &pts).unwrap();
    assert_eq!(per_point.pairs(), uniform.pairs());
}

#[test]
fn rebuild_only_after_half_skin() {
    let b = PeriodicBox::square(10.0).unwrap();
    let mut pts = vec![Vec2::new(1.0, 1.0), Vec2::new(5.0, 5.0)];
    let mut list = NeighbourList::new(1.0, 0.4).unwrap();
    assert!(list.update(&b, &pts).unwrap());
    pts[0].x += 0.19;
    assert!(!list.update(&b, &pts).unwrap());
    pts[0].x += 0.02; // now 0.21 > skin / 2 from the reference
    assert!(list.update(&b, &pts).unwrap());
    assert_eq!(list.builds(), 2);
    pts[1].y = f64::NAN;
    assert!(matches!(
        list.update(&b, &pts),
        Err(Error::NonFinitePosition { index: 1, .. })
    ));
}
