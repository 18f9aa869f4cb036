//! Geometry checks: the periodic Voronoi tessellation tiles the box exactly, satisfies Euler's
//! relation on the torus, and the cell-list neighbour search equals the O(N²) search — on random
//! points and on a triangular lattice.

use crate::cli::CliError;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use swirl_geometry::details::brute_force_pairs;
use swirl_geometry::{NeighbourList, PeriodicBox, Tessellation, Vec2};

use crate::cli::validate::{Check, Level, Outcome};

const N_RANDOM: usize = 3000;

/// 3000 uniform random points at unit density, seed fixed.
fn random_points() -> (PeriodicBox, Vec<Vec2>) {
    let l = (N_RANDOM as f64).sqrt();
    let mut rng = Pcg64::seed_from_u64(20261213);
    let pts = (0..N_RANDOM)
        .map(|_| Vec2::new(rng.random::<f64>() * l, rng.random::<f64>() * l))
        .collect();
    (PeriodicBox::square(l).expect("valid box"), pts)
}

/// A 60 × 50 triangular lattice of spacing 1 filling its periodic box.
fn lattice() -> (PeriodicBox, Vec<Vec2>) {
    let (nx, ny) = (60, 50);
    let h = 3f64.sqrt() / 2.0;
    let b = PeriodicBox::new(nx as f64, ny as f64 * h).expect("valid box");
    let mut pts = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            pts.push(Vec2::new(
                i as f64 + 0.5 * (j % 2) as f64,
                (j as f64 + 0.5) * h,
            ));
        }
    }
    (b, pts)
}

fn area_sum((b, pts): (PeriodicBox, Vec<Vec2>)) -> Result<Outcome, CliError> {
    let t = Tessellation::periodic(&b, &pts)?;
    let mut total = 0.0;
    for i in 0..t.len() {
        total += t.area(i).ok_or("periodic tile without area")?;
    }
    let box_area = b.lx() * b.ly();
    Ok(Outcome {
        measured: (total - box_area) / box_area,
        reference: 0.0,
        tolerance: 1e-12,
        detail: format!(
            "(Σ A_i − LxLy)/LxLy, N = {}, {} ghosts",
            t.len(),
            t.ghost_count()
        ),
    })
}

fn euler((b, pts): (PeriodicBox, Vec<Vec2>)) -> Result<Outcome, CliError> {
    let t = Tessellation::periodic(&b, &pts)?;
    let (e, f) = t.euler_counts();
    Ok(Outcome {
        measured: t.len() as f64 - e as f64 + f as f64,
        reference: 0.0,
        tolerance: 0.0,
        detail: format!("V − E + F with V = {}, E = {e}, F = {f}", t.len()),
    })
}

fn neighbours((b, pts): (PeriodicBox, Vec<Vec2>), cutoff: f64) -> Result<Outcome, CliError> {
    let mut list = NeighbourList::new(cutoff, 0.3)?;
    list.update(&b, &pts)?;
    let mut got = list.pairs().to_vec();
    got.sort_unstable();
    let mut want = brute_force_pairs(&b, &pts, list.range());
    want.sort_unstable();
    let missing = want
        .iter()
        .filter(|p| got.binary_search(p).is_err())
        .count();
    let extra = got.len() - (want.len() - missing);
    Ok(Outcome {
        measured: (missing + extra) as f64,
        reference: 0.0,
        tolerance: 0.0,
        detail: format!(
            "pairs differing from O(N²) search ({} pairs within {:.2})",
            want.len(),
            list.range()
        ),
    })
}

pub fn checks() -> Vec<Check> {
    vec![
        Check {
            name: "voronoi_area_sum_random",
            level: Level::Quick,
            what: "periodic Voronoi areas of 3000 random points sum to the box area",
            run: || area_sum(random_points()),
        },
        Check {
            name: "voronoi_area_sum_lattice",
            level: Level::Quick,
            what: "periodic Voronoi areas of a triangular lattice sum to the box area",
            run: || area_sum(lattice()),
        },
        Check {
            name: "euler_torus_random",
            level: Level::Quick,
            what: "V − E + F = 0 on the torus, 3000 random points",
            run: || euler(random_points()),
        },
        Check {
            name: "euler_torus_lattice",
            level: Level::Quick,
            what: "V − E + F = 0 on the torus, triangular lattice",
            run: || euler(lattice()),
        },
        Check {
            name: "neighbour_list_random",
            level: Level::Quick,
            what: "cell-list pairs equal brute force, 3000 random points",
            run: || neighbours(random_points(), 2.0),
        },
        Check {
            name: "neighbour_list_lattice",
            level: Level::Quick,
            what: "cell-list pairs equal brute force, triangular lattice",
            run: || neighbours(lattice(), 1.2),
        },
    ]
}
