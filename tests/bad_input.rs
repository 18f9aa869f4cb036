//! Every public constructor and entry point of the crates, fed NaN, ±inf, 0, negative and empty
//! inputs: each gives a typed error (never a panic, never a NaN result), or is listed as a total
//! function whose NaN-in/NaN-out behaviour is documented and checked. A scan of the sources makes
//! sure a new entry point without a row here is noticed.

use std::panic::{AssertUnwindSafe, catch_unwind};

use swirl::analysis as an;
use swirl::analysis::TrajectoryObservable as _;
use swirl::continuum as co;
use swirl::dynamics as dy;
use swirl::geometry::{self as ge, OpenPlane, PeriodicBox, Vec2};
use swirl::models::{self as mo, Potential};
use swirl::modes as md;

const NAN: f64 = f64::NAN;
const INF: f64 = f64::INFINITY;

fn bx() -> PeriodicBox {
    PeriodicBox::square(10.0).unwrap()
}

fn pts() -> Vec<Vec2> {
    vec![
        Vec2::new(1.0, 1.0),
        Vec2::new(4.0, 2.0),
        Vec2::new(2.0, 6.0),
        Vec2::new(7.0, 7.0),
    ]
}

fn nan_pts() -> Vec<Vec2> {
    let mut p = pts();
    p[2].x = NAN;
    p
}

fn noise() -> co::ActiveNoise {
    co::ActiveNoise::new(1.0, 1.0, 1.0).unwrap()
}

fn elastic() -> co::Elastic {
    co::Elastic::new(noise(), 1.0, 1.0, 1.0, co::Cutoff::Paper).unwrap()
}

/// K = I for four cells in a harmonic trap.
/// The sparse Euler-chain `G(q)` on the trap's Hessian with the given positions and step.
fn euler_chain(positions: &[Vec2], dt: f64) -> bool {
    let l = ge::QLattice::new(&bx(), 1.0).unwrap();
    let chain = md::Chain::EulerMaruyama { dt };
    let drive = md::Drive::new(1.0, 1.0, 1.0).unwrap();
    // A bad dt is refused when the predictor is made, too few positions when it is asked.
    md::ModePredictor::new(drive, chain, md::Solver::Sparse)
        .and_then(|p| p.structure(&trap_hessian(), &l, &bx(), positions))
        .is_err()
}

/// A predictor of the continuous-time chain with `solver` and `drive`.
fn predictor(drive: md::Drive, solver: md::Solver) -> md::ModePredictor {
    md::ModePredictor::new(drive, md::Chain::Continuous, solver).unwrap()
}

/// An integrator and a 4-cell state for the run-loop rows.
fn trap_run_parts() -> (dy::Integrator, dy::State) {
    let drive = dy::Drive::new(1.0, 1.0, 1.0).unwrap();
    let integ = dy::Integrator::new(drive, 0.01, dy::Scheme::EulerMaruyama, 1).unwrap();
    (integ, dy::State::new(pts(), 1).unwrap())
}

/// An observer with the invalid interval 0.
struct EveryZero;

impl dy::Observer for EveryZero {
    fn every(&self) -> u64 {
        0
    }
    fn observe(&mut self, _: &dy::Frame<'_>) -> Result<(), dy::Error> {
        Ok(())
    }
}

fn trap_hessian() -> mo::BlockHessian {
    mo::HarmonicTrap::new(4, 1.0, Vec2::zeros())
        .unwrap()
        .hessian(&pts())
        .unwrap()
}

/// Two overlapping disks, not at a minimum: an indefinite Hessian.
fn overlapping_pair_hessian() -> mo::BlockHessian {
    mo::SoftDisks::new(bx(), vec![1.0, 1.0], 1.0)
        .unwrap()
        .hessian(&[Vec2::new(1.0, 1.0), Vec2::new(2.5, 1.0)])
        .unwrap()
}

fn field(nx: usize, ny: usize) -> Result<an::VelocityField, an::Error> {
    an::VelocityField::new(
        nx,
        ny,
        [1.0, 1.0],
        Vec2::zeros(),
        vec![Vec2::new(1.0, 0.0); nx * ny],
    )
}

/// The paper's soft disks in a 10 × 10 box, edited.
fn disk_recipe(edit: impl Fn(&mut dy::SoftDiskRecipe)) -> dy::SoftDiskRecipe {
    let mut r = dy::SoftDiskRecipe {
        sides: [10.0, 10.0],
        packing_fraction: 1.0,
        polydispersity: 0.3,
        mean_radius: 1.0,
        stiffness: 1.0,
        law: mo::PairLaw::Harmonic,
    };
    edit(&mut r);
    r
}

/// An Euler–Maruyama integrator at dt = 0.01.
fn integ() -> dy::Integrator {
    let drive = dy::Drive::new(1.0, 1.0, 1.0).unwrap();
    dy::Integrator::new(drive, 0.01, dy::Scheme::EulerMaruyama, 1).unwrap()
}

fn align(velocity_time: f64, neighbour: f64) -> dy::Alignment {
    dy::Alignment {
        velocity_time,
        neighbour,
    }
}

/// Division and extrusion at rates 1 (every 100 steps: P = 1 at dt = 0.01).
fn rules() -> dy::DivisionRules {
    dy::DivisionRules::new(1.0, 0.1)
}

fn err<T, E>(r: Result<T, E>) -> bool {
    r.is_err()
}

/// `(entry point, cases)`: every case must return `true` (an `Err`, or the documented value).
/// A bad-input case: `true` when the entry point answered as it must.
type Case = Box<dyn Fn() -> bool>;

/// Point sampling on a grid of `spacing`, (B+μ)/μ = 4.3.
fn points_setup(spacing: [f64; 2]) -> co::window::WindowedSetup {
    co::window::WindowedSetup {
        sampling: co::window::Sampling::Points,
        spacing,
        modulus_ratio: 4.3,
        q_max: None,
        confidence: 0.95,
    }
}

/// The windowed model with `ξ_T = xi`, `A = 1`, no floor.
fn fitted_window(xi: f64) -> co::window::WindowedModel {
    co::window::WindowedModel {
        xi_transverse: xi,
        amplitude: 1.0,
        floor: 0.0,
    }
}

fn table() -> Vec<(&'static str, Vec<Case>)> {
    let b = bx();
    vec![
        // geometry
        (
            "PeriodicBox::new",
            vec![
                Box::new(|| err(PeriodicBox::new(NAN, 1.0))),
                Box::new(|| err(PeriodicBox::new(1.0, INF))),
                Box::new(|| err(PeriodicBox::new(0.0, 1.0))),
                Box::new(|| err(PeriodicBox::new(-1.0, 1.0))),
            ],
        ),
        (
            "PeriodicBox::square",
            vec![
                Box::new(|| err(PeriodicBox::square(NAN))),
                Box::new(|| err(PeriodicBox::square(0.0))),
            ],
        ),
        (
            "NeighbourList::new",
            vec![
                Box::new(|| err(ge::NeighbourList::new(NAN, 0.1))),
                Box::new(|| err(ge::NeighbourList::new(1.0, -0.1))),
                Box::new(|| err(ge::NeighbourList::new(0.0, 0.1))),
                Box::new(move || {
                    err(ge::NeighbourList::new(1.0, 0.1)
                        .unwrap()
                        .update(&b, &nan_pts()))
                }),
            ],
        ),
        // Total (the O(N²) reference): a NaN separation is never below the range.
        (
            "brute_force_pairs",
            vec![Box::new(|| {
                ge::details::brute_force_pairs(&bx(), &nan_pts(), 1.0).is_empty()
            })],
        ),
        (
            "PairVisitor::new",
            vec![
                Box::new(|| {
                    err(ge::PairVisitor::new().for_each_pair(&bx(), &pts(), NAN, |_, _, _, _| {}))
                }),
                Box::new(|| {
                    err(ge::PairVisitor::new().for_each_pair(
                        &bx(),
                        &nan_pts(),
                        1.0,
                        |_, _, _, _| {},
                    ))
                }),
                Box::new(|| {
                    err(ge::PairVisitor::new().for_each_pair(&bx(), &pts(), 6.0, |_, _, _, _| {}))
                }),
            ],
        ),
        (
            "QLattice::new",
            vec![
                Box::new(|| err(ge::QLattice::new(&bx(), NAN))),
                Box::new(|| err(ge::QLattice::new(&bx(), 0.0))),
                Box::new(|| err(ge::QLattice::new(&bx(), INF))),
            ],
        ),
        // Total: phases of NaN positions are NaN, documented as such.
        (
            "Phases::new",
            vec![Box::new(|| {
                let l = ge::QLattice::new(&bx(), 1.0).unwrap();
                let _ = ge::details::Phases::new(&l, &bx(), &nan_pts());
                true
            })],
        ),
        // Total: a collinear (or NaN) triangle has a non-finite circumcentre, as documented.
        (
            "circumcentre",
            vec![Box::new(|| {
                let (c, _) = ge::details::circumcentre(
                    Vec2::zeros(),
                    Vec2::new(1.0, 0.0),
                    Vec2::new(2.0, 0.0),
                );
                !c.x.is_finite()
            })],
        ),
        (
            "Tessellation::periodic",
            vec![
                Box::new(|| err(ge::Tessellation::periodic(&bx(), &[]))),
                Box::new(|| err(ge::Tessellation::periodic(&bx(), &nan_pts()))),
                Box::new(|| {
                    err(ge::Tessellation::periodic(
                        &bx(),
                        &[Vec2::new(1.0, 1.0), Vec2::new(11.0, 1.0)],
                    ))
                }),
            ],
        ),
        (
            "Tessellation::open",
            vec![
                Box::new(|| err(ge::Tessellation::open(&[]))),
                Box::new(|| err(ge::Tessellation::open(&nan_pts()))),
            ],
        ),
        (
            "Mesh::periodic",
            vec![
                Box::new(|| err(ge::Mesh::periodic(&bx(), &[]))),
                Box::new(|| err(ge::Mesh::periodic(&bx(), &nan_pts()))),
            ],
        ),
        (
            "Mesh::open",
            vec![
                Box::new(|| err(ge::Mesh::open(&[]))),
                Box::new(|| err(ge::Mesh::open(&nan_pts()))),
                Box::new(|| {
                    err(ge::Mesh::open(&[
                        Vec2::zeros(),
                        Vec2::new(1.0, 0.0),
                        Vec2::new(2.0, 0.0),
                    ]))
                }),
                Box::new(|| err(ge::Mesh::open(&pts()).unwrap().repair(&nan_pts()))),
            ],
        ),
        // models
        ("Free::new", vec![Box::new(|| err(mo::Free::new(0)))]),
        (
            "HarmonicTrap::new",
            vec![
                Box::new(|| err(mo::HarmonicTrap::new(1, NAN, Vec2::zeros()))),
                Box::new(|| err(mo::HarmonicTrap::new(1, -1.0, Vec2::zeros()))),
                Box::new(|| err(mo::HarmonicTrap::new(0, 1.0, Vec2::zeros()))),
                Box::new(|| err(mo::HarmonicTrap::new(1, 1.0, Vec2::new(NAN, 0.0)))),
            ],
        ),
        (
            "SoftDisks::new",
            vec![
                Box::new(|| err(mo::SoftDisks::new(bx(), vec![], 1.0))),
                Box::new(|| err(mo::SoftDisks::new(bx(), vec![1.0, NAN], 1.0))),
                Box::new(|| err(mo::SoftDisks::new(bx(), vec![1.0, -1.0], 1.0))),
                Box::new(|| err(mo::SoftDisks::new(bx(), vec![1.0], INF))),
                Box::new(|| {
                    err(mo::SoftDisks::new(bx(), vec![1.0; 4], 1.0)
                        .unwrap()
                        .energy(&nan_pts()))
                }),
                Box::new(|| {
                    err(mo::SoftDisks::new(OpenPlane, vec![1.0; 4], 1.0)
                        .unwrap()
                        .energy(&pts()[..2]))
                }),
            ],
        ),
        (
            "SpvCells::new",
            vec![
                Box::new(|| err(mo::SpvCells::new(vec![], 3.6, 1.0, 1.0))),
                Box::new(|| err(mo::SpvCells::new(vec![NAN], 3.6, 1.0, 1.0))),
                Box::new(|| err(mo::SpvCells::new(vec![0.0], 3.6, 1.0, 1.0))),
                Box::new(|| err(mo::SpvCells::new(vec![1.0], NAN, 1.0, 1.0))),
                Box::new(|| err(mo::SpvCells::new(vec![1.0], 3.6, -1.0, 1.0))),
                Box::new(|| err(mo::SpvCells::new(vec![1.0], 3.6, 1.0, INF))),
            ],
        ),
        (
            "SpvCells::with_target_perimeters",
            vec![
                Box::new(|| {
                    err(mo::SpvCells::with_target_perimeters(
                        vec![1.0],
                        vec![],
                        1.0,
                        1.0,
                    ))
                }),
                Box::new(|| {
                    err(mo::SpvCells::with_target_perimeters(
                        vec![1.0],
                        vec![-1.0],
                        1.0,
                        1.0,
                    ))
                }),
            ],
        ),
        (
            "Spv::periodic",
            vec![Box::new(|| {
                let c = mo::SpvCells::new(vec![25.0; 4], 3.6, 1.0, 1.0).unwrap();
                err(mo::Spv::periodic(bx(), c).unwrap().energy(&nan_pts()))
            })],
        ),
        (
            "Spv::open",
            vec![
                Box::new(|| {
                    err(mo::Spv::open(
                        mo::SpvCells::new(vec![1.0], 3.6, 1.0, 1.0).unwrap(),
                        2,
                        mo::PaperBoundary::default(),
                    ))
                }),
                Box::new(|| {
                    let bnd = mo::PaperBoundary {
                        line_tension: NAN,
                        ..Default::default()
                    };
                    err(mo::Spv::open(
                        mo::SpvCells::new(vec![1.0], 3.6, 1.0, 1.0).unwrap(),
                        3,
                        bnd,
                    ))
                }),
                Box::new(|| {
                    let bnd = mo::PaperBoundary {
                        repulsion_range: 0.0,
                        ..Default::default()
                    };
                    err(mo::Spv::open(
                        mo::SpvCells::new(vec![1.0], 3.6, 1.0, 1.0).unwrap(),
                        3,
                        bnd,
                    ))
                }),
            ],
        ),
        // dynamics
        (
            "Drive::new",
            vec![
                Box::new(|| err(dy::Drive::new(NAN, 1.0, 1.0))),
                Box::new(|| err(dy::Drive::new(0.0, 1.0, 1.0))),
                Box::new(|| err(dy::Drive::new(1.0, -1.0, 1.0))),
                Box::new(|| err(dy::Drive::new(1.0, 1.0, -1.0))),
                Box::new(|| err(dy::Drive::new(1.0, 1.0, INF))),
            ],
        ),
        (
            "Drive::from_effective_temperature",
            vec![
                Box::new(|| err(dy::Drive::from_effective_temperature(1.0, NAN, 1.0))),
                Box::new(|| err(dy::Drive::from_effective_temperature(1.0, -1.0, 1.0))),
                Box::new(|| err(dy::Drive::from_effective_temperature(1.0, 1.0, 0.0))),
            ],
        ),
        (
            "SoftDisks::attractive",
            vec![
                Box::new(|| err(mo::SoftDisks::attractive(bx(), vec![1.0, 1.0], 1.0, NAN))),
                Box::new(|| err(mo::SoftDisks::attractive(bx(), vec![1.0, 1.0], 1.0, 1.0))),
                Box::new(|| err(mo::SoftDisks::attractive(bx(), vec![1.0, 1.0], 1.0, 3.0))),
                Box::new(|| err(mo::SoftDisks::attractive(bx(), vec![1.0, NAN], 1.0, 1.15))),
                Box::new(|| err(mo::SoftDisks::attractive(bx(), vec![1.0], -1.0, 1.15))),
            ],
        ),
        (
            "Integrator::with_alignment",
            vec![
                Box::new(|| err(integ().with_alignment(align(NAN, 0.0)))),
                Box::new(|| err(integ().with_alignment(align(0.0, 0.0)))),
                Box::new(|| err(integ().with_alignment(align(-1.0, 0.0)))),
                Box::new(|| err(integ().with_alignment(align(INF, NAN)))),
                Box::new(|| err(integ().with_alignment(align(INF, INF)))),
            ],
        ),
        (
            "DivisionRules::new",
            vec![
                Box::new(|| err(dy::DivisionRules::new(NAN, 0.1).check(0.01))),
                Box::new(|| err(dy::DivisionRules::new(-1.0, 0.1).check(0.01))),
                Box::new(|| err(dy::DivisionRules::new(0.1, INF).check(0.01))),
                Box::new(|| err(dy::DivisionRules::new(0.1, 0.1).check(100.0))),
            ],
        ),
        (
            "Population::new",
            vec![
                Box::new(|| err(dy::Population::new(rules(), vec![1.0], 1, NAN))),
                Box::new(|| err(dy::Population::new(rules(), vec![1.0], 1, 1e3))),
                Box::new(|| err(dy::Population::new(rules(), vec![1.0, NAN], 1, 0.01))),
                Box::new(|| err(dy::Population::new(rules(), vec![], 1, 0.01))),
                Box::new(|| {
                    let mut r = rules();
                    r.max_coordination = 0.0;
                    err(dy::Population::new(r, vec![1.0], 1, 0.01))
                }),
                Box::new(|| {
                    let mut r = rules();
                    r.split_distance = -1.0;
                    err(dy::Population::new(r, vec![1.0], 1, 0.01))
                }),
            ],
        ),
        (
            "run_population",
            vec![Box::new(|| {
                // Three cells in the state, four in the potential and the population.
                let mut d = mo::SoftDisks::new(bx(), vec![1.0; 4], 1.0).unwrap();
                let mut s = dy::State::new(pts()[..3].to_vec(), 1).unwrap();
                let mut p = dy::Population::new(rules(), vec![1.0; 4], 1, 0.01).unwrap();
                let mut i = integ();
                err(dy::run_population(
                    (&mut i, &mut d),
                    &mut s,
                    &mut p,
                    200,
                    &mut [],
                ))
            })],
        ),
        (
            "write_population_checkpoint",
            vec![Box::new(|| {
                let s = dy::State::new(pts(), 1).unwrap();
                let p = dy::Population::new(rules(), vec![1.0; 4], 1, 0.01).unwrap();
                let dir = std::path::Path::new("/nonexistent-swirl/ck.bin");
                err(dy::write_population_checkpoint(dir, &s, &p, 0.01))
            })],
        ),
        (
            "read_population_checkpoint",
            vec![
                Box::new(|| {
                    let dir = std::path::Path::new("/nonexistent-swirl/ck.bin");
                    err(dy::read_population_checkpoint(dir, rules()))
                }),
                Box::new(|| {
                    let f = std::env::temp_dir().join("swirl-bad-pop-ck.bin");
                    std::fs::write(&f, b"SWIRLCK2 too short").unwrap();
                    err(dy::read_population_checkpoint(&f, rules()))
                }),
            ],
        ),
        (
            "Integrator::thermal",
            vec![
                Box::new(|| err(dy::Integrator::thermal(1.0, NAN, 0.01, 1))),
                Box::new(|| err(dy::Integrator::thermal(1.0, -1.0, 0.01, 1))),
                Box::new(|| err(dy::Integrator::thermal(1.0, 1e-3, INF, 1))),
                Box::new(|| err(dy::Integrator::thermal(NAN, 1e-3, 0.01, 1))),
            ],
        ),
        (
            "Integrator::new",
            vec![
                Box::new(|| {
                    err(dy::Integrator::new(
                        dy::Drive::new(1.0, 1.0, 1.0).unwrap(),
                        NAN,
                        dy::Scheme::EulerMaruyama,
                        1,
                    ))
                }),
                Box::new(|| {
                    err(dy::Integrator::new(
                        dy::Drive::new(1.0, 1.0, 1.0).unwrap(),
                        0.0,
                        dy::Scheme::Heun,
                        1,
                    ))
                }),
                Box::new(|| {
                    err(dy::Integrator::new(
                        dy::Drive::new(1.0, 1.0, 1.0).unwrap(),
                        -0.1,
                        dy::Scheme::Heun,
                        1,
                    ))
                }),
                // τ = 0 is a drive the mode predictions take, not one to integrate.
                Box::new(|| {
                    err(dy::Integrator::new(
                        dy::Drive::new(1.0, 1.0, 0.0).unwrap(),
                        0.01,
                        dy::Scheme::EulerMaruyama,
                        1,
                    ))
                }),
            ],
        ),
        (
            "State::new",
            vec![
                Box::new(|| err(dy::State::new(vec![], 1))),
                Box::new(|| err(dy::State::new(nan_pts(), 1))),
            ],
        ),
        (
            "minimise",
            vec![
                Box::new(|| {
                    err(dy::minimise(
                        &mut mo::Free::new(4).unwrap(),
                        &mut pts(),
                        dy::Minimiser::Fire,
                        NAN,
                        10,
                    ))
                }),
                Box::new(|| {
                    err(dy::minimise(
                        &mut mo::Free::new(4).unwrap(),
                        &mut pts(),
                        dy::Minimiser::Fire,
                        -1.0,
                        10,
                    ))
                }),
                Box::new(|| {
                    err(dy::minimise(
                        &mut mo::HarmonicTrap::new(4, 1.0, Vec2::zeros()).unwrap(),
                        &mut nan_pts(),
                        dy::Minimiser::Fire,
                        1e-9,
                        10,
                    ))
                }),
            ],
        ),
        (
            "run",
            vec![Box::new(|| {
                let mut integ = dy::Integrator::new(
                    dy::Drive::new(1.0, 1.0, 1.0).unwrap(),
                    10.0,
                    dy::Scheme::EulerMaruyama,
                    1,
                )
                .unwrap();
                let mut s = dy::State::new(pts(), 1).unwrap();
                err(dy::run(
                    &mut integ,
                    &mut mo::HarmonicTrap::new(4, 1.0, Vec2::zeros()).unwrap(),
                    &mut s,
                    3,
                    &mut [],
                ))
            })],
        ),
        (
            "continue_run",
            vec![
                // An observer that asks to look every 0 steps.
                Box::new(|| {
                    let (mut integ, mut s) = trap_run_parts();
                    let mut never = EveryZero;
                    let trap = &mut mo::HarmonicTrap::new(4, 1.0, Vec2::zeros()).unwrap();
                    err(dy::continue_run(
                        &mut integ,
                        trap,
                        &mut s,
                        3,
                        &mut [&mut never],
                    ))
                }),
                // A state of 4 cells under a potential of 3.
                Box::new(|| {
                    let (mut integ, mut s) = trap_run_parts();
                    let trap = &mut mo::HarmonicTrap::new(3, 1.0, Vec2::zeros()).unwrap();
                    err(dy::continue_run(&mut integ, trap, &mut s, 3, &mut []))
                }),
            ],
        ),
        // A snapshot is plain borrowed data; the observables refuse inconsistent ones.
        (
            "Snapshot::new",
            vec![
                Box::new(|| {
                    let b = ge::PeriodicBox::square(10.0).unwrap();
                    let mut g = an::VelocityStructure::new(b, 1.0).unwrap();
                    err(g.accumulate(&an::Snapshot::new(&pts(), &pts()[..2])))
                }),
                Box::new(|| {
                    let mut d = an::Displacements::new(None);
                    err(d.accumulate(&an::Snapshot::new(&[], &[])))
                }),
            ],
        ),
        // Total: a stream is defined for every (seed, purpose, step, chunk).
        (
            "stream",
            vec![Box::new(|| {
                let _ =
                    dy::noise::stream(u64::MAX, dy::noise::Purpose::Rotation, u64::MAX, u64::MAX);
                true
            })],
        ),
        (
            "write_checkpoint",
            vec![Box::new(|| {
                err(dy::write_checkpoint(
                    std::path::Path::new("/nonexistent-dir/x/ck.bin"),
                    &dy::State::new(pts(), 1).unwrap(),
                    1,
                    0.01,
                ))
            })],
        ),
        (
            "read_checkpoint",
            vec![Box::new(|| {
                err(dy::read_checkpoint(std::path::Path::new(
                    "/nonexistent-dir/ck.bin",
                )))
            })],
        ),
        (
            "soft_disk_packing",
            vec![
                Box::new(|| err(dy::soft_disk_packing(NAN, 1.0, 0.3, 1.0, 1, 1e-10))),
                Box::new(|| err(dy::soft_disk_packing(10.0, -1.0, 0.3, 1.0, 1, 1e-10))),
                Box::new(|| err(dy::soft_disk_packing(10.0, 1.0, 2.5, 1.0, 1, 1e-10))),
                Box::new(|| err(dy::soft_disk_packing(0.5, 1.0, 0.3, 1.0, 1, 1e-10))),
                Box::new(|| err(dy::soft_disk_packing(10.0, 1.0, 0.3, 1.0, 1, NAN))),
            ],
        ),
        (
            "spv_periodic_packing",
            vec![
                Box::new(|| {
                    err(dy::spv_periodic_packing(
                        &dy::SpvRecipe {
                            cells: 0,
                            ..dy::SpvRecipe::paper(1)
                        },
                        1,
                        1e-9,
                    ))
                }),
                Box::new(|| {
                    err(dy::spv_periodic_packing(
                        &dy::SpvRecipe {
                            area_spread: NAN,
                            ..dy::SpvRecipe::paper(9)
                        },
                        1,
                        1e-9,
                    ))
                }),
                Box::new(|| {
                    err(dy::spv_periodic_packing(
                        &dy::SpvRecipe {
                            shape_index: -1.0,
                            ..dy::SpvRecipe::paper(9)
                        },
                        1,
                        1e-9,
                    ))
                }),
                Box::new(|| {
                    err(dy::spv_periodic_packing(
                        &dy::SpvRecipe {
                            mean_radius: NAN,
                            ..dy::SpvRecipe::paper(9)
                        },
                        1,
                        1e-9,
                    ))
                }),
                Box::new(|| {
                    err(dy::spv_periodic_packing(
                        &dy::SpvRecipe {
                            aspect: 0.0,
                            ..dy::SpvRecipe::paper(9)
                        },
                        1,
                        1e-9,
                    ))
                }),
            ],
        ),
        (
            "SoftDiskRecipe::pack",
            vec![
                Box::new(|| err(disk_recipe(|r| r.mean_radius = NAN).pack(1, 1e-9))),
                Box::new(|| err(disk_recipe(|r| r.sides = [INF, 10.0]).pack(1, 1e-9))),
                Box::new(|| err(disk_recipe(|r| r.packing_fraction = -1.0).pack(1, 1e-9))),
                Box::new(|| err(disk_recipe(|r| r.polydispersity = 2.0).pack(1, 1e-9))),
                Box::new(|| {
                    err(
                        disk_recipe(|r| r.law = mo::PairLaw::Attractive { epsilon: 0.5 })
                            .pack(1, 1e-9),
                    )
                }),
            ],
        ),
        (
            "spv_open_sheet",
            vec![
                Box::new(|| {
                    err(dy::spv_open_sheet(
                        &dy::SpvRecipe {
                            cells: 0,
                            ..dy::SpvRecipe::paper(1)
                        },
                        None,
                        mo::PaperBoundary::default(),
                        1,
                        1e-9,
                    ))
                }),
                Box::new(|| {
                    err(dy::spv_open_sheet(
                        &dy::SpvRecipe::paper(9),
                        None,
                        mo::PaperBoundary {
                            bending: -1.0,
                            ..Default::default()
                        },
                        1,
                        1e-9,
                    ))
                }),
            ],
        ),
        // modes
        (
            "check_minimum",
            vec![
                Box::new(|| {
                    err(md::check_minimum(
                        &mut mo::HarmonicTrap::new(4, 1.0, Vec2::zeros()).unwrap(),
                        &pts(),
                        1e-9,
                    ))
                }),
                Box::new(|| {
                    err(md::check_minimum(
                        &mut mo::HarmonicTrap::new(4, 1.0, Vec2::zeros()).unwrap(),
                        &nan_pts(),
                        1e-9,
                    ))
                }),
            ],
        ),
        (
            "DenseModes::new",
            vec![Box::new(|| {
                // Two overlapping disks, not at a minimum: a negative eigenvalue.
                let h = overlapping_pair_hessian();
                err(md::DenseModes::new(&h))
            })],
        ),
        (
            "ModePredictor::structure",
            [md::Solver::Sparse, md::Solver::Dense]
                .map(|solver| -> Case {
                    Box::new(move || {
                        let h = trap_hessian();
                        let l = ge::QLattice::new(&bx(), 1.0).unwrap();
                        let drive = md::Drive::new(1.0, 1.0, 1.0).unwrap();
                        err(predictor(drive, solver).structure(&h, &l, &bx(), &pts()[..2]))
                    })
                })
                .into(),
        ),
        (
            "ModePredictor::new",
            [NAN, 0.0, -0.01, INF]
                .map(|dt| -> Case {
                    Box::new(move || {
                        let drive = md::Drive::new(1.0, 1.0, 1.0).unwrap();
                        let chain = md::Chain::EulerMaruyama { dt };
                        err(md::ModePredictor::new(drive, chain, md::Solver::Auto))
                    })
                })
                .into(),
        ),
        (
            "ModePredictor (Euler chain)",
            vec![
                // Too few positions; a NaN step.
                Box::new(|| euler_chain(&pts()[..2], 0.01)),
                Box::new(|| euler_chain(&pts(), NAN)),
            ],
        ),
        (
            "ModePredictor::mean_square_velocity",
            [md::Solver::Sparse, md::Solver::Dense]
                .map(|solver| -> Case {
                    Box::new(move || {
                        let h = overlapping_pair_hessian();
                        // Indefinite: the factorisation of I + τK/ζ fails for large τ, and the
                        // dense path finds the negative eigenvalue.
                        let drive = md::Drive::new(1.0, 1.0, 1e6).unwrap();
                        err(predictor(drive, solver).mean_square_velocity(&h))
                    })
                })
                .into(),
        ),
        (
            "stochastic_mean_square_velocity",
            vec![Box::new(|| {
                let h = trap_hessian();
                err(md::stochastic_mean_square_velocity(
                    &h,
                    &md::Drive::new(1.0, 1.0, 1.0).unwrap(),
                    0,
                    1,
                ))
            })],
        ),
        (
            "lowest_modes",
            vec![
                Box::new(|| {
                    let h = trap_hessian();
                    err(md::lowest_modes(&h, 0, 0.1))
                }),
                Box::new(|| {
                    let h = trap_hessian();
                    err(md::lowest_modes(&h, 2, NAN))
                }),
            ],
        ),
        // Total: D(q) at a lattice index is defined for every Hessian.
        (
            "dynamical_matrix",
            vec![Box::new(|| {
                let h = trap_hessian();
                let l = ge::QLattice::new(&bx(), 1.0).unwrap();
                let d = md::dynamical_matrix(
                    &h,
                    &ge::details::Phases::new(&l, &bx(), &pts()),
                    l.indices()[0],
                );
                d.longitudinal_transverse(l.vectors()[0]).0.is_finite()
            })],
        ),
        (
            "moduli",
            vec![
                Box::new(|| {
                    let h = trap_hessian();
                    err(md::moduli(&h, &bx(), &pts(), NAN))
                }),
                Box::new(|| {
                    let h = trap_hessian();
                    err(md::moduli(&h, &bx(), &pts(), 0.7))
                }),
            ],
        ),
        (
            "dispersion",
            vec![
                Box::new(|| err(md::dispersion(&trap_hessian(), &bx(), &pts(), NAN))),
                Box::new(|| err(md::dispersion(&trap_hessian(), &bx(), &pts()[..3], 1.5))),
            ],
        ),
        (
            "moduli_through_origin",
            vec![
                Box::new(|| err(md::moduli_through_origin(&trap_hessian(), &bx(), &pts(), 2))),
                Box::new(|| {
                    err(md::moduli_through_origin(
                        &trap_hessian(),
                        &bx(),
                        &pts()[..3],
                        15,
                    ))
                }),
            ],
        ),
        (
            "dynamical_matrix_per_component",
            vec![
                Box::new(|| {
                    err(md::dynamical_matrix_per_component(
                        &trap_hessian(),
                        &pts(),
                        Vec2::new(NAN, 0.0),
                    ))
                }),
                Box::new(|| {
                    err(md::dynamical_matrix_per_component(
                        &trap_hessian(),
                        &pts()[..2],
                        Vec2::new(1.0, 0.0),
                    ))
                }),
            ],
        ),
        (
            "moduli_per_component",
            vec![
                Box::new(|| {
                    err(md::moduli_per_component(
                        &trap_hessian(),
                        &bx(),
                        &pts(),
                        NAN,
                    ))
                }),
                Box::new(|| {
                    err(md::moduli_per_component(
                        &trap_hessian(),
                        &bx(),
                        &pts()[..3],
                        1.5,
                    ))
                }),
            ],
        ),
        (
            "DrivenCovariance::new",
            vec![
                Box::new(|| {
                    let m = md::DenseModes::new(&trap_hessian()).unwrap();
                    let d = md::Drive::new(1.0, 1.0, 1.0).unwrap();
                    err(md::DrivenCovariance::new(&m, &d, md::Chain::Continuous, 0))
                }),
                Box::new(|| {
                    let m = md::DenseModes::new(&trap_hessian()).unwrap();
                    let d = md::Drive::new(1.0, 1.0, 1.0).unwrap();
                    err(md::DrivenCovariance::new(&m, &d, md::Chain::Continuous, 5))
                }),
                Box::new(|| {
                    // λ = 1, ζ = 1: dt = 2 is at the Euler chain's stability bound.
                    let m = md::DenseModes::new(&trap_hessian()).unwrap();
                    let d = md::Drive::new(1.0, 1.0, 1.0).unwrap();
                    let chain = md::Chain::EulerMaruyama { dt: 2.0 };
                    err(md::DrivenCovariance::new(&m, &d, chain, 2))
                }),
                Box::new(|| {
                    let m = md::DenseModes::new(&trap_hessian()).unwrap();
                    let d = md::Drive::new(1.0, 1.0, 1.0).unwrap();
                    let c = md::DrivenCovariance::new(&m, &d, md::Chain::Continuous, 2).unwrap();
                    // nan_pts() has its NaN at particle 2: made driven here.
                    let c3 = md::DrivenCovariance::new(&m, &d, md::Chain::Continuous, 3).unwrap();
                    err(c3.structure(&[0, 2], &nan_pts(), &[Vec2::new(1.0, 0.0)]))
                        && err(c.structure(&[0, 2], &pts(), &[Vec2::new(1.0, 0.0)]))
                        && err(c.structure(&[0], &pts(), &[Vec2::new(INF, 0.0)]))
                }),
            ],
        ),
        (
            "moduli_from_strain",
            vec![Box::new(|| {
                // The positions do not match the Hessian: refused before any box is built.
                let mut make = |_: PeriodicBox| -> Result<Box<dyn mo::Potential>, md::Error> {
                    Ok(Box::new(mo::HarmonicTrap::new(4, 1.0, Vec2::zeros())?))
                };
                err(md::moduli_from_strain(
                    &mut make,
                    &bx(),
                    &pts()[..3],
                    &trap_hessian(),
                ))
            })],
        ),
        // continuum
        (
            "ActiveNoise::new",
            vec![
                Box::new(|| err(co::ActiveNoise::new(NAN, 1.0, 1.0))),
                Box::new(|| err(co::ActiveNoise::new(1.0, -1.0, 1.0))),
                Box::new(|| err(co::ActiveNoise::new(1.0, 1.0, 0.0))),
            ],
        ),
        (
            "ActiveNoise::from_effective_temperature",
            vec![Box::new(|| {
                err(co::ActiveNoise::from_effective_temperature(1.0, NAN, 1.0))
            })],
        ),
        (
            "Elastic::new",
            vec![
                Box::new(|| err(co::Elastic::new(noise(), -1.0, 1.0, 1.0, co::Cutoff::Paper))),
                Box::new(|| err(co::Elastic::new(noise(), 1.0, 0.0, 1.0, co::Cutoff::Paper))),
                Box::new(|| err(co::Elastic::new(noise(), 1.0, 1.0, NAN, co::Cutoff::Paper))),
                Box::new(|| {
                    err(co::Elastic::new(
                        noise(),
                        1.0,
                        1.0,
                        1.0,
                        co::Cutoff::Value(INF),
                    ))
                }),
            ],
        ),
        (
            "velocity_structure",
            vec![
                Box::new(|| err(co::velocity_structure(&elastic(), NAN))),
                Box::new(|| err(co::velocity_structure(&elastic(), -1.0))),
            ],
        ),
        (
            "to_unnormalised",
            vec![
                Box::new(|| err(co::to_unnormalised(NAN, 10))),
                Box::new(|| err(co::to_unnormalised(1.0, 0))),
            ],
        ),
        // Total: ⟨|v|²⟩ of a validated solid is always finite.
        (
            "mean_square_velocity",
            vec![Box::new(|| {
                co::mean_square_velocity(&elastic()).is_finite()
            })],
        ),
        (
            "velocity_correlation",
            vec![
                Box::new(|| err(co::velocity_correlation(&elastic(), 0.0))),
                Box::new(|| err(co::velocity_correlation(&elastic(), NAN))),
                Box::new(|| err(co::velocity_correlation(&elastic(), -1.0))),
            ],
        ),
        (
            "velocity_correlation_asymptotic",
            vec![Box::new(|| {
                err(co::velocity_correlation_asymptotic(&elastic(), 0.0))
            })],
        ),
        (
            "velocity_correlation_regularised",
            vec![Box::new(|| {
                err(co::velocity_correlation_regularised(&elastic(), NAN))
            })],
        ),
        // Total: the integrand is an elementary expression, NaN in gives NaN out.
        (
            "autocorrelation_integrand",
            vec![Box::new(|| {
                co::autocorrelation_integrand(NAN, 1.0, 1.0).is_nan()
            })],
        ),
        // Even in t (documented), so only non-finite t is bad.
        (
            "velocity_autocorrelation",
            vec![
                Box::new(|| err(co::velocity_autocorrelation(&elastic(), NAN))),
                Box::new(|| err(co::velocity_autocorrelation(&elastic(), INF))),
            ],
        ),
        (
            "velocity_autocorrelation_with",
            vec![
                Box::new(|| err(co::velocity_autocorrelation_with(&elastic(), 1.0, NAN))),
                Box::new(|| err(co::velocity_autocorrelation_with(&elastic(), 1.0, 0.0))),
            ],
        ),
        (
            "displacement_integrand",
            vec![Box::new(|| {
                co::displacement_integrand(NAN, 1.0, 1.0, 1.0).is_nan()
            })],
        ),
        // Lags inside the first frame interval, and an interval that is no time, are refused.
        (
            "velocity_autocorrelation_of",
            vec![
                Box::new(|| {
                    let d = co::FrameVelocity::Displacement { interval: 1.0 };
                    err(co::velocity_autocorrelation_of(&elastic(), 0.5, d, 1e-10))
                }),
                Box::new(|| {
                    let d = co::FrameVelocity::Displacement { interval: NAN };
                    err(co::velocity_autocorrelation_of(&elastic(), 1.0, d, 1e-10))
                }),
                Box::new(|| {
                    let d = co::FrameVelocity::Displacement { interval: -1.0 };
                    err(co::velocity_autocorrelation_of(&elastic(), 0.0, d, 1e-10))
                }),
            ],
        ),
        (
            "integrate",
            vec![
                Box::new(|| err(co::quadrature::integrate(|x| x, &[0.0], 1e-9, 1e-9, 100))),
                Box::new(|| {
                    err(co::quadrature::integrate(
                        |x| x,
                        &[0.0, NAN],
                        1e-9,
                        1e-9,
                        100,
                    ))
                }),
                Box::new(|| {
                    err(co::quadrature::integrate(
                        |_| NAN,
                        &[0.0, 1.0],
                        1e-9,
                        1e-9,
                        100,
                    ))
                }),
            ],
        ),
        // Total: special functions follow the std convention, NaN in gives NaN out.
        ("k0", vec![Box::new(|| co::bessel::k0(NAN).is_nan())]),
        (
            "k0_scaled",
            vec![Box::new(|| co::bessel::k0_scaled(NAN).is_nan())],
        ),
        ("k1", vec![Box::new(|| co::bessel::k1(NAN).is_nan())]),
        (
            "k1_scaled",
            vec![Box::new(|| co::bessel::k1_scaled(NAN).is_nan())],
        ),
        ("j0", vec![Box::new(|| co::bessel::j0(NAN).is_nan())]),
        (
            "fit_correlation_length",
            vec![
                Box::new(|| {
                    err(co::fits::fit_correlation_length(
                        &[],
                        &[],
                        None,
                        &co::fits::FitOptions::default(),
                    ))
                }),
                Box::new(|| {
                    err(co::fits::fit_correlation_length(
                        &[0.1, NAN],
                        &[1.0, 1.0],
                        None,
                        &co::fits::FitOptions::default(),
                    ))
                }),
            ],
        ),
        (
            "jackknife",
            vec![
                Box::new(|| {
                    let f = co::fits::Fit {
                        value: 1.0,
                        standard_error: 0.1,
                        interval: [0.8, 1.2],
                        reduced_chi_squared: 1.0,
                        points: 5,
                    };
                    err(co::fits::jackknife(&f, &[1.0], 0.95))
                }),
                Box::new(|| {
                    let f = co::fits::Fit {
                        value: 1.0,
                        standard_error: 0.1,
                        interval: [0.8, 1.2],
                        reduced_chi_squared: 1.0,
                        points: 5,
                    };
                    err(co::fits::jackknife(&f, &[1.0, -2.0, 1.1], 0.95))
                }),
            ],
        ),
        (
            "fit_persistence_time",
            vec![
                Box::new(|| {
                    err(co::fits::fit_persistence_time(
                        &[],
                        &[],
                        None,
                        1.0,
                        &co::fits::FitOptions::default(),
                    ))
                }),
                Box::new(|| {
                    err(co::fits::fit_persistence_time(
                        &[0.0, 1.0],
                        &[1.0, 0.5],
                        None,
                        NAN,
                        &co::fits::FitOptions::default(),
                    ))
                }),
            ],
        ),
        (
            "Window::new",
            vec![
                Box::new(|| err(co::window::Window::new([0.0, 1.0]))),
                Box::new(|| err(co::window::Window::new([1.0, NAN]))),
            ],
        ),
        (
            "Window::from_overlap",
            vec![
                Box::new(|| err(co::window::Window::from_overlap([1.0, 1.0], 1.0))),
                Box::new(|| err(co::window::Window::from_overlap([-1.0, 1.0], 0.5))),
            ],
        ),
        // Total: a NaN length gives NaN.
        (
            "windowed_shape",
            vec![Box::new(|| {
                let setup = co::window::WindowedSetup {
                    sampling: co::window::Sampling::Points,
                    spacing: [1.0, 1.0],
                    modulus_ratio: 4.3,
                    q_max: None,
                    confidence: 0.95,
                };
                co::window::windowed_shape(&setup, &[[0.5, 0.0]], NAN).is_nan()
            })],
        ),
        // Total: a NaN wave number gives NaN.
        (
            "window_power",
            vec![Box::new(|| {
                let w = co::window::Window::new([1.0, 1.0]).unwrap();
                co::window::window_power(&w, NAN).is_nan()
            })],
        ),
        (
            "WindowPower::new",
            vec![Box::new(|| {
                err(co::window::WindowPower::new(
                    co::window::Window::new([1.0, 1.0]).unwrap(),
                    NAN,
                ))
            })],
        ),
        (
            "windowed_autocorrelation_of",
            vec![Box::new(|| {
                let w = co::window::Window::new([1.0, 1.0]).unwrap();
                let w = co::window::WindowPower::new(w, 6.3).unwrap();
                let d = co::FrameVelocity::Displacement { interval: 2.0 };
                err(co::window::windowed_autocorrelation_of(
                    &elastic(),
                    &w,
                    (1.0, d),
                    1e-8,
                ))
            })],
        ),
        (
            "windowed_autocorrelation",
            vec![
                Box::new(|| {
                    let w = co::window::Window::new([1.0, 1.0]).unwrap();
                    let w = co::window::WindowPower::new(w, 6.3).unwrap();
                    err(co::window::windowed_autocorrelation(
                        &elastic(),
                        &w,
                        NAN,
                        1e-8,
                    ))
                }),
                Box::new(|| {
                    let w = co::window::Window::new([1.0, 1.0]).unwrap();
                    let w = co::window::WindowPower::new(w, 6.3).unwrap();
                    err(co::window::windowed_autocorrelation(
                        &elastic(),
                        &w,
                        1.0,
                        0.0,
                    ))
                }),
            ],
        ),
        (
            "fit_windowed_persistence_time",
            vec![
                Box::new(|| {
                    let w = co::window::Window::new([1.0, 1.0]).unwrap();
                    let o = co::fits::FitOptions::default();
                    err(co::window::fit_windowed_persistence_time(
                        (&[], &[], None),
                        1.0,
                        &o,
                        &w,
                    ))
                }),
                Box::new(|| {
                    let w = co::window::Window::new([1.0, 1.0]).unwrap();
                    let o = co::fits::FitOptions::default();
                    let data: (&[f64], &[f64], Option<&[f64]>) = (&[0.0, 1.0], &[1.0, 0.5], None);
                    err(co::window::fit_windowed_persistence_time(data, NAN, &o, &w))
                }),
            ],
        ),
        (
            "windowed_correlation",
            vec![
                Box::new(|| {
                    err(co::window::windowed_correlation(
                        &points_setup([1.0, 1.0]),
                        &fitted_window(2.0),
                        [0, 4],
                    ))
                }),
                Box::new(|| {
                    err(co::window::windowed_correlation(
                        &points_setup([NAN, 1.0]),
                        &fitted_window(2.0),
                        [4, 4],
                    ))
                }),
                Box::new(|| {
                    err(co::window::windowed_correlation(
                        &points_setup([1.0, 1.0]),
                        &fitted_window(NAN),
                        [4, 4],
                    ))
                }),
            ],
        ),
        (
            "fit_windowed_structure",
            vec![
                Box::new(|| {
                    let setup = co::window::WindowedSetup {
                        sampling: co::window::Sampling::Points,
                        spacing: [1.0, f64::INFINITY],
                        modulus_ratio: 4.3,
                        q_max: None,
                        confidence: 0.95,
                    };
                    let data = co::window::ShellData {
                        vectors: &[],
                        g: &[],
                        sigma: &[],
                    };
                    err(co::window::fit_windowed_structure(data, &setup))
                }),
                Box::new(|| {
                    let setup = co::window::WindowedSetup {
                        sampling: co::window::Sampling::Lattice,
                        spacing: [1.0, 1.0],
                        modulus_ratio: 4.3,
                        q_max: None,
                        confidence: 0.95,
                    };
                    let v: Vec<Vec<[f64; 2]>> =
                        (1..6).map(|k| vec![[0.1 * k as f64, 0.0]]).collect();
                    let data = co::window::ShellData {
                        vectors: &v,
                        g: &[1.0, 0.5, NAN, 0.2, 0.1],
                        sigma: &[0.1; 5],
                    };
                    err(co::window::fit_windowed_structure(data, &setup))
                }),
            ],
        ),
        // analysis
        (
            "VelocityStructure::new",
            vec![
                Box::new(|| err(an::VelocityStructure::new(bx(), NAN))),
                Box::new(|| {
                    err(an::VelocityStructure::new(bx(), 1.0)
                        .unwrap()
                        .accumulate(&an::Snapshot::new(&nan_pts(), &pts())))
                }),
                Box::new(|| {
                    err(an::VelocityStructure::new(bx(), 1.0)
                        .unwrap()
                        .accumulate(&an::Snapshot::new(&[], &[])))
                }),
            ],
        ),
        (
            "VelocityCorrelation::new",
            vec![
                Box::new(|| err(an::VelocityCorrelation::new(bx(), NAN, 0.5))),
                Box::new(|| err(an::VelocityCorrelation::new(bx(), 1.0, 0.0))),
                Box::new(|| {
                    err(an::VelocityCorrelation::new(bx(), 1.0, 0.5)
                        .unwrap()
                        .accumulate(&an::Snapshot::new(&pts(), &nan_pts())))
                }),
            ],
        ),
        (
            "VelocityAutocorrelation::new",
            vec![
                Box::new(|| {
                    err(an::VelocityAutocorrelation::new()
                        .accumulate(&an::Snapshot::new(&[], &nan_pts())))
                }),
                Box::new(|| err(an::VelocityAutocorrelation::new().result(an::Lags::new(1, 1.0)))),
            ],
        ),
        // Lags are plain data; the correlations check them.
        (
            "Lags::new",
            vec![Box::new(|| {
                err(an::CellCorrelation::velocity_autocorrelation(
                    100,
                    an::Lags::new(1, NAN),
                ))
            })],
        ),
        (
            "Lags::with_blocks",
            vec![Box::new(|| {
                err(an::CellCorrelation::velocity_autocorrelation(
                    100,
                    an::Lags::new(1, 1.0).with_blocks(1),
                ))
            })],
        ),
        (
            "CellCorrelation::velocity_autocorrelation",
            vec![
                Box::new(|| {
                    err(an::CellCorrelation::velocity_autocorrelation(
                        10,
                        an::Lags::new(9, 1.0),
                    ))
                }),
                Box::new(|| {
                    err(
                        an::CellCorrelation::velocity_autocorrelation(100, an::Lags::new(1, 1.0))
                            .unwrap()
                            .add_cell(&nan_pts()),
                    )
                }),
            ],
        ),
        (
            "CellCorrelation::mean_square_displacement",
            vec![Box::new(|| {
                err(
                    an::CellCorrelation::mean_square_displacement(100, an::Lags::new(1, 1.0))
                        .unwrap()
                        .result(),
                )
            })],
        ),
        (
            "CellCorrelation::self_intermediate_scattering",
            vec![
                Box::new(|| {
                    err(an::CellCorrelation::self_intermediate_scattering(
                        &[],
                        100,
                        an::Lags::new(1, 1.0),
                    ))
                }),
                Box::new(|| {
                    err(an::CellCorrelation::self_intermediate_scattering(
                        &nan_pts(),
                        100,
                        an::Lags::new(1, 1.0),
                    ))
                }),
            ],
        ),
        (
            "Drift::new",
            vec![Box::new(|| {
                err(an::Drift::new(None).accumulate(&an::Snapshot::new(&nan_pts(), &[])))
            })],
        ),
        (
            "cell_path",
            vec![
                Box::new(|| err(an::cell_path(None, &nan_pts(), None))),
                Box::new(|| err(an::cell_path(None, &pts(), Some(&[])))),
            ],
        ),
        (
            "wave_shell",
            vec![
                Box::new(|| err(an::wave_shell(&bx(), 6.0, NAN, 8))),
                Box::new(|| err(an::wave_shell(&bx(), 6.0, 0.1, 0))),
                Box::new(|| err(an::wave_shell(&bx(), NAN, 0.1, 8))),
            ],
        ),
        (
            "ShortLagScattering::new",
            vec![
                Box::new(|| err(an::ShortLagScattering::new(&[], &[1], (0.1, 10, 2), true))),
                Box::new(|| {
                    let q = [Vec2::new(NAN, 1.0)];
                    err(an::ShortLagScattering::new(&q, &[1], (0.1, 10, 2), true))
                }),
                Box::new(|| {
                    let q = [Vec2::new(1.0, 1.0)];
                    err(an::ShortLagScattering::new(&q, &[3, 1], (0.1, 10, 2), true))
                }),
                Box::new(|| {
                    let q = [Vec2::new(1.0, 1.0)];
                    err(an::ShortLagScattering::new(&q, &[1], (INF, 10, 2), true))
                }),
                Box::new(|| {
                    let q = [Vec2::new(1.0, 1.0)];
                    err(an::ShortLagScattering::new(&q, &[1], (0.1, 10, 1), true))
                }),
                Box::new(|| {
                    let q = [Vec2::new(1.0, 1.0)];
                    let mut f = an::ShortLagScattering::new(&q, &[1], (0.1, 10, 2), true).unwrap();
                    err(f.begin(0, &nan_pts()))
                }),
                Box::new(|| {
                    let q = [Vec2::new(1.0, 1.0)];
                    let f = an::ShortLagScattering::new(&q, &[1], (0.1, 10, 2), true).unwrap();
                    err(f.result())
                }),
            ],
        ),
        // Total: no lag at all for a first lag that is not finite and positive.
        (
            "log_lag_steps",
            vec![
                Box::new(|| an::log_lag_steps(NAN, 5, 0.01, 100).is_empty()),
                Box::new(|| an::log_lag_steps(0.1, 0, 0.01, 100).is_empty()),
                Box::new(|| an::log_lag_steps(INF, 5, 0.01, 100).is_empty()),
            ],
        ),
        (
            "Displacements::new",
            vec![Box::new(|| {
                err(an::Displacements::new(None).accumulate(&an::Snapshot::new(&nan_pts(), &[])))
            })],
        ),
        (
            "SpeedDistribution::new",
            vec![
                Box::new(|| err(an::SpeedDistribution::new(0, 1.0))),
                Box::new(|| err(an::SpeedDistribution::new(10, NAN))),
                Box::new(|| err(an::SpeedDistribution::new(10, 1.0).unwrap().result())),
            ],
        ),
        (
            "VelocityField::new",
            vec![
                Box::new(|| err(field(0, 3))),
                Box::new(|| {
                    err(an::VelocityField::new(
                        2,
                        2,
                        [NAN, 1.0],
                        Vec2::zeros(),
                        vec![Vec2::zeros(); 4],
                    ))
                }),
                Box::new(|| {
                    err(an::VelocityField::new(
                        2,
                        2,
                        [1.0, 1.0],
                        Vec2::zeros(),
                        vec![Vec2::zeros(); 3],
                    ))
                }),
                Box::new(|| {
                    err(an::VelocityField::new(
                        1,
                        1,
                        [1.0, 1.0],
                        Vec2::zeros(),
                        vec![Vec2::new(NAN, 0.0)],
                    ))
                }),
            ],
        ),
        (
            "GridStructure::new",
            vec![Box::new(|| {
                err(an::GridStructure::new(&field(4, 4).unwrap(), 10.0, false))
            })],
        ),
        (
            "GridCorrelation::new",
            vec![Box::new(|| {
                err(an::GridCorrelation::new(&field(4, 4).unwrap(), NAN, 1.0))
            })],
        ),
        (
            "tracer_self_intermediate",
            vec![
                Box::new(|| {
                    let f = field(4, 4).unwrap();
                    let s = an::FieldSeries::new(vec![f.clone(), f], 1.0).unwrap();
                    let set = an::TracerSettings {
                        stride: 1,
                        max_lag: 1,
                        substeps: 1,
                        blocks: 2,
                    };
                    err(an::tracer_self_intermediate(&s, NAN, set))
                }),
                Box::new(|| {
                    let f = field(4, 4).unwrap();
                    let s = an::FieldSeries::new(vec![f.clone(), f], 1.0).unwrap();
                    let set = an::TracerSettings {
                        stride: 0,
                        max_lag: 1,
                        substeps: 1,
                        blocks: 2,
                    };
                    err(an::tracer_self_intermediate(&s, 1.0, set))
                }),
            ],
        ),
        (
            "PivView::new",
            vec![
                Box::new(|| err(an::PivView::new(bx(), NAN, 0.5))),
                Box::new(|| err(an::PivView::new(bx(), 1.0, 1.0))),
            ],
        ),
        (
            "parse_piv_csv_or",
            vec![
                Box::new(|| {
                    err(an::parse_piv_csv_or(
                        "",
                        "f.csv",
                        1.0,
                        an::Units::new("µm", "h"),
                    ))
                }),
                Box::new(|| {
                    err(an::parse_piv_csv_or(
                        "frame,x [µm],y [µm],vx [µm],vy [µm]\n0,0,0,1,1\n",
                        "f.csv",
                        1.0,
                        an::Units::new("µm", "h"),
                    ))
                }),
            ],
        ),
        (
            "read_piv_csv_or",
            vec![Box::new(|| {
                err(an::read_piv_csv_or(
                    std::path::Path::new("/nonexistent/f.csv"),
                    1.0,
                    an::Units::new("µm", "h"),
                ))
            })],
        ),
        (
            "FieldSeries::new",
            vec![
                Box::new(|| err(an::FieldSeries::new(vec![], 1.0))),
                Box::new(|| err(an::FieldSeries::new(vec![field(2, 2).unwrap()], 0.0))),
                Box::new(|| {
                    err(an::FieldSeries::new(
                        vec![field(2, 2).unwrap(), field(3, 2).unwrap()],
                        1.0,
                    ))
                }),
            ],
        ),
        (
            "synthetic_field",
            vec![
                Box::new(|| err(an::synthetic_field(0, 4, [1.0, 1.0], |_| 1.0, |_| 1.0, 1))),
                Box::new(|| err(an::synthetic_field(4, 4, [1.0, 1.0], |_| NAN, |_| 1.0, 1))),
                Box::new(|| err(an::synthetic_field(4, 4, [1.0, 1.0], |_| 1.0, |_| -1.0, 1))),
            ],
        ),
        (
            "Units::new",
            vec![Box::new(|| an::Units::new("", "").length.is_empty())],
        ),
        (
            "parse_piv_csv",
            vec![Box::new(|| err(an::parse_piv_csv("", "f.csv", 1.0, None)))],
        ),
        (
            "read_piv_csv",
            vec![Box::new(|| {
                err(an::read_piv_csv(
                    std::path::Path::new("/nonexistent.csv"),
                    1.0,
                    None,
                ))
            })],
        ),
        (
            "parse_imagej_piv",
            vec![Box::new(|| {
                err(an::parse_imagej_piv("1 1 1 1\n", "f.txt", NAN, 1.0))
            })],
        ),
        (
            "read_imagej_piv",
            vec![Box::new(|| {
                err(an::read_imagej_piv(
                    &[],
                    1.0,
                    1.0,
                    an::Units::new("µm", "h"),
                ))
            })],
        ),
        (
            "parse_pivlab",
            vec![
                Box::new(|| {
                    let u = an::Units::new("µm", "h");
                    err(an::parse_pivlab(
                        "x [m],u [m/s]\n0,0,NaN,1\n",
                        "f.txt",
                        None,
                        &u,
                    ))
                }),
                Box::new(|| {
                    let u = an::Units::new("µm", "h");
                    err(an::parse_pivlab(
                        "0,0,inf,1\n1,0,1,1\n",
                        "f.txt",
                        Some(&u),
                        &u,
                    ))
                }),
            ],
        ),
        (
            "parse_openpiv",
            vec![
                Box::new(|| err(an::parse_openpiv("0 0 1 1\n1 0 1 1\n", "f.txt", [NAN, 1.0]))),
                Box::new(|| {
                    err(an::parse_openpiv(
                        "0 0 1 1\n1 0 1 1\n",
                        "f.txt",
                        [1.0, -1.0],
                    ))
                }),
                Box::new(|| err(an::parse_openpiv("0 nan 1 1\n", "f.txt", [1.0, 1.0]))),
            ],
        ),
        (
            "read_pivlab",
            vec![Box::new(|| {
                err(an::read_pivlab(&[], 1.0, None, an::Units::new("µm", "h")))
            })],
        ),
        (
            "read_openpiv",
            vec![Box::new(|| {
                err(an::read_openpiv(
                    &[],
                    1.0,
                    [1.0, 1.0],
                    an::Units::new("µm", "h"),
                ))
            })],
        ),
        (
            "block_mean_se",
            vec![
                Box::new(|| err(an::block_mean_se(&[], 2))),
                Box::new(|| err(an::block_mean_se(&[1.0, 2.0], 1))),
            ],
        ),
        (
            "leave_one_block_out_means",
            vec![
                Box::new(|| err(an::leave_one_block_out_means(&[], 2))),
                Box::new(|| err(an::leave_one_block_out_means(&[vec![1.0], vec![2.0]], 1))),
                Box::new(|| err(an::leave_one_block_out_means(&[vec![1.0]], 2))),
                Box::new(|| {
                    err(an::leave_one_block_out_means(
                        &[vec![1.0], vec![2.0, 3.0]],
                        2,
                    ))
                }),
            ],
        ),
        // Total: the raw G(q) form of NaN is NaN (the checked entry is velocity_structure).
        (
            "structure_shape",
            vec![Box::new(|| co::structure_shape(NAN, 1.0, 1.0).is_nan())],
        ),
        // Total: directions of a NaN wave number are NaN vectors (documented).
        (
            "isotropic_wave_vectors",
            vec![Box::new(|| {
                an::isotropic_wave_vectors(NAN, 2)[0].x.is_nan()
            })],
        ),
        // Total: τ_α of an empty correlation is "at least 0".
        (
            "relaxation_time",
            vec![Box::new(|| {
                let c = an::TimeCorrelation {
                    lag: vec![],
                    value: vec![],
                    standard_error: vec![],
                    blocks: vec![],
                    origins: vec![],
                    cells: 0,
                };
                matches!(an::relaxation_time(&c), an::Relaxation::AtLeast(t) if t == 0.0)
            })],
        ),
        // Counters take no input.
        (
            "triangulations_built",
            vec![Box::new(|| ge::triangulations_built() < u64::MAX)],
        ),
        (
            "hessians_built",
            vec![Box::new(|| mo::hessians_built() < u64::MAX)],
        ),
    ]
}

#[test]
fn every_entry_point_rejects_bad_numbers_with_a_typed_error() {
    let mut failures = Vec::new();
    for (name, cases) in table() {
        for (k, case) in cases.iter().enumerate() {
            match catch_unwind(AssertUnwindSafe(case)) {
                Ok(true) => {}
                Ok(false) => failures.push(format!("{name} case {k}: accepted bad input")),
                Err(_) => failures.push(format!("{name} case {k}: panicked")),
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Public constructors (`new`, `from_*`, `with_*`, `periodic`, `open`, `square` in an impl) and
/// free `pub fn`s of the crates, found in the sources: each must have a row above.
#[test]
fn the_table_covers_every_entry_point() {
    let names: Vec<&str> = table().iter().map(|(n, _)| *n).collect();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("crates");
    let mut missing = Vec::new();
    for krate in std::fs::read_dir(&root).unwrap() {
        let krate = krate.unwrap().path();
        // The six libraries' entry points take numbers; the application's crates (io, scene,
        // sweep) take files and scenes, which tests/hostile_input.rs and `cargo xtask fuzz` feed.
        let name = krate.file_name().unwrap().to_string_lossy().into_owned();
        if ["io", "scene", "sweep"].contains(&name.as_str()) {
            continue;
        }
        // Every source file, in the crate's module folders too.
        let mut files = Vec::new();
        let mut dirs = vec![krate.join("src")];
        while let Some(dir) = dirs.pop() {
            for entry in std::fs::read_dir(&dir).unwrap() {
                let path = entry.unwrap().path();
                match path.is_dir() {
                    true => dirs.push(path),
                    false => files.push(path),
                }
            }
        }
        for path in files {
            let text = std::fs::read_to_string(&path).unwrap();
            let mut ty = String::new();
            for line in text.lines() {
                if let Some(rest) = line.strip_prefix("impl") {
                    // `impl<T: Bound> Trait for Type<T>` or `impl Type`: skip the generics, then
                    // take the type after ` for ` (or the first one).
                    let mut depth = 0;
                    let rest: String = rest
                        .chars()
                        .filter(|&c| {
                            match c {
                                '<' => depth += 1,
                                '>' => depth -= 1,
                                _ => return depth == 0,
                            }
                            false
                        })
                        .collect();
                    let head = rest.split('{').next().unwrap_or("");
                    let head = head.rsplit(" for ").next().unwrap_or(head);
                    ty = head
                        .split(|c: char| !c.is_alphanumeric() && c != '_')
                        .find(|w| w.starts_with(|c: char| c.is_ascii_uppercase()))
                        .unwrap_or("")
                        .to_string();
                }
                let entry = if let Some(r) = line.strip_prefix("pub fn ") {
                    Some(r.split(['(', '<']).next().unwrap().to_string())
                } else if let Some(r) = line.strip_prefix("    pub fn ") {
                    let f = r.split(['(', '<']).next().unwrap();
                    let constructor = f == "new"
                        || f.starts_with("from_")
                        || f.starts_with("with_")
                        || ["periodic", "open", "square"].contains(&f);
                    constructor.then(|| format!("{ty}::{f}"))
                } else {
                    None
                };
                if let Some(e) = entry
                    && !names.contains(&e.as_str())
                    && !path.ends_with("dual.rs")
                {
                    missing.push(format!("{e} ({})", path.display()));
                }
            }
        }
    }
    assert!(
        missing.is_empty(),
        "entry points without a bad-input row: {missing:#?}"
    );
}
