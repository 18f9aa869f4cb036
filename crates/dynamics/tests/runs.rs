//! Minimisation, reproducibility, checkpoints and the stability guards.

use swirl_dynamics::{
    Drive, Error, Frame, Integrator, Minimiser, Observer, Scheme, State, continue_run, minimise,
    read_checkpoint, run, soft_disk_packing, write_checkpoint,
};
use swirl_geometry::PeriodicBox;
use swirl_models::{HarmonicTrap, Potential, SoftDisks, Vec2};

#[test]
fn fire_relaxes_a_jammed_packing_to_1e12() {
    // φ = 1 in a box of side 56.1: N = round(φL²/π) = 1002 disks, radii in [0.85, 1.15].
    let p = soft_disk_packing(56.1, 1.0, 0.3, 1.0, 3, 1e-12).unwrap();
    assert_eq!(p.radii.len(), 1002);
    let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0).unwrap();
    let mut f = vec![Vec2::zeros(); p.radii.len()];
    disks.forces(&p.positions, &mut f).unwrap();
    let fmax = f.iter().map(|v| v.norm()).fold(0.0, f64::max);
    assert!(fmax < 1e-12, "max |F| = {fmax:e}");
    assert!(
        p.minimised.energy > 0.0,
        "φ = 1 is jammed: the minimum has overlaps"
    );
    let phi = disks.packing_fraction().unwrap();
    assert!((phi - 1.0 * (1.0 + 0.09 / 12.0)).abs() < 0.02, "φ = {phi}");
}

#[test]
fn steepest_descent_reaches_the_trap_minimum() {
    let mut trap = HarmonicTrap::new(3, 2.0, Vec2::new(1.0, -1.0)).unwrap();
    let mut r = vec![Vec2::new(5.0, 5.0), Vec2::zeros(), Vec2::new(-3.0, 2.0)];
    let m = minimise(&mut trap, &mut r, Minimiser::SteepestDescent, 1e-12, 1000).unwrap();
    assert!(m.max_force < 1e-12);
    assert!(r.iter().all(|x| (x - Vec2::new(1.0, -1.0)).norm() < 1e-12));
    let mut r = vec![Vec2::new(5.0, 5.0)];
    let mut trap = HarmonicTrap::new(1, 2.0, Vec2::zeros()).unwrap();
    assert!(matches!(
        minimise(&mut trap, &mut r, Minimiser::Fire, 1e-12, 2),
        Err(Error::Stalled { iterations: 2, .. })
    ));
}

fn small_packing() -> (PeriodicBox, Vec<f64>, Vec<Vec2>) {
    let p = soft_disk_packing(20.0, 1.0, 0.3, 1.0, 5, 1e-10).unwrap();
    (p.domain, p.radii, p.positions)
}

struct Recorder {
    every: u64,
    frames: Vec<(u64, Vec<Vec2>, Vec<Vec2>)>,
}

impl Observer for Recorder {
    fn every(&self) -> u64 {
        self.every
    }
    fn observe(&mut self, f: &Frame<'_>) -> Result<(), Error> {
        self.frames
            .push((f.step, f.positions.to_vec(), f.velocities.to_vec()));
        Ok(())
    }
}

fn trajectory(seed: u64, steps: u64, scheme: Scheme) -> (State, Recorder) {
    let (b, radii, pos) = small_packing();
    let mut disks = SoftDisks::new(b, radii, 1.0).unwrap();
    let drive = Drive::from_effective_temperature(1.0, 0.02, 2.0).unwrap();
    let mut integ = Integrator::new(drive, 0.01, scheme, seed).unwrap();
    let mut state = State::new(pos, seed).unwrap();
    let mut rec = Recorder {
        every: 25,
        frames: Vec::new(),
    };
    run(&mut integ, &mut disks, &mut state, steps, &mut [&mut rec]).unwrap();
    (state, rec)
}

#[test]
fn same_seed_same_bits_and_velocities_are_consistent() {
    let (a, ra) = trajectory(9, 300, Scheme::EulerMaruyama);
    let (b, _) = trajectory(9, 300, Scheme::EulerMaruyama);
    assert_eq!(a, b);
    let (c, _) = trajectory(10, 300, Scheme::EulerMaruyama);
    assert_ne!(a.positions, c.positions);
    assert_eq!(ra.frames.len(), 12);
    assert_eq!(ra.frames[0].0, 25);
    // Euler: r_{n+1} − r_n = dt · v_n, with v_n the velocity the observer saw at step n.
    let (s26, rec) = trajectory(9, 26, Scheme::EulerMaruyama);
    let (s25, v25) = (&rec.frames[0].1, &rec.frames[0].2);
    for i in 0..s25.len() {
        let step = s26.positions[i] - s25[i];
        assert!((step - v25[i] * 0.01).norm() <= 1e-14 * (1.0 + s25[i].norm()));
    }
}

/// Counts its calls and records whether it was handed velocities; it declines them.
struct Ticker {
    every: u64,
    calls: u64,
    saw_velocities: bool,
}

impl Observer for Ticker {
    fn every(&self) -> u64 {
        self.every
    }
    fn wants_velocities(&self) -> bool {
        false
    }
    fn observe(&mut self, f: &Frame<'_>) -> Result<(), Error> {
        self.calls += 1;
        self.saw_velocities |= !f.velocities.is_empty();
        Ok(())
    }
}

/// `run` for 120 steps then `continue_run` for 180 gives the bits of one `run` of 300, and an
/// observer that declines velocities gets none unless another one due at the same step wants
/// them.
#[test]
fn a_run_continued_equals_one_run_and_velocities_only_when_wanted() {
    let (straight, rec) = trajectory(9, 300, Scheme::EulerMaruyama);
    let (b, radii, pos) = small_packing();
    let mut disks = SoftDisks::new(b, radii, 1.0).unwrap();
    let drive = Drive::from_effective_temperature(1.0, 0.02, 2.0).unwrap();
    let mut integ = Integrator::new(drive, 0.01, Scheme::EulerMaruyama, 9).unwrap();
    let mut state = State::new(pos, 9).unwrap();
    let mut alone = Ticker {
        every: 7,
        calls: 0,
        saw_velocities: false,
    };
    run(&mut integ, &mut disks, &mut state, 120, &mut [&mut alone]).unwrap();
    assert_eq!((alone.calls, alone.saw_velocities), (17, false));
    let mut again = Recorder {
        every: 25,
        frames: Vec::new(),
    };
    let mut beside = Ticker {
        every: 25,
        calls: 0,
        saw_velocities: false,
    };
    let obs: &mut [&mut dyn Observer] = &mut [&mut beside, &mut again];
    continue_run(&mut integ, &mut disks, &mut state, 180, obs).unwrap();
    assert_eq!(state, straight);
    // Steps 125 … 300 of the straight run's frames, velocities included.
    assert_eq!(again.frames[..], rec.frames[4..]);
    assert_eq!((beside.calls, beside.saw_velocities), (8, true));
}

#[test]
fn checkpoint_restart_is_bit_identical() {
    for scheme in [Scheme::EulerMaruyama, Scheme::Heun] {
        let (straight, _) = trajectory(11, 400, scheme);
        let (b, radii, pos) = small_packing();
        let drive = Drive::from_effective_temperature(1.0, 0.02, 2.0).unwrap();
        let dir = std::env::temp_dir().join(format!("swirl-ck-{}-{scheme:?}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("state.ck");
        {
            let mut disks = SoftDisks::new(b, radii.clone(), 1.0).unwrap();
            let mut integ = Integrator::new(drive, 0.01, scheme, 11).unwrap();
            let mut state = State::new(pos, 11).unwrap();
            run(&mut integ, &mut disks, &mut state, 157, &mut []).unwrap();
            write_checkpoint(&path, &state, 11, 0.01).unwrap();
        }
        // A fresh potential and integrator, as after a crash.
        let (mut state, seed, dt) = read_checkpoint(&path).unwrap();
        assert_eq!((state.step, seed, dt), (157, 11, 0.01));
        let mut disks = SoftDisks::new(b, radii, 1.0).unwrap();
        let mut integ = Integrator::new(drive, dt, scheme, seed).unwrap();
        run(&mut integ, &mut disks, &mut state, 400 - 157, &mut []).unwrap();
        assert_eq!(state, straight, "{scheme:?}");
        // A damaged file is refused with a reason.
        let mut bytes = std::fs::read(&path).unwrap();
        bytes[40] ^= 1;
        std::fs::write(&path, &bytes).unwrap();
        assert!(matches!(
            read_checkpoint(&path),
            Err(Error::Checkpoint { .. })
        ));
        std::fs::write(&path, &bytes[..30]).unwrap();
        assert!(matches!(
            read_checkpoint(&path),
            Err(Error::Checkpoint { .. })
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

#[test]
fn stiff_springs_and_large_steps_are_refused_before_any_nan() {
    let (b, radii, pos) = small_packing();
    // k = 1e6 at dt = 0.01: the bound 2ζ/λ_max ~ 1e-7.
    let mut stiff = SoftDisks::new(b, radii.clone(), 1e6).unwrap();
    let drive = Drive::new(1.0, 0.1, 2.0).unwrap();
    let mut integ = Integrator::new(drive, 0.01, Scheme::EulerMaruyama, 1).unwrap();
    let mut state = State::new(pos.clone(), 1).unwrap();
    let err = run(&mut integ, &mut stiff, &mut state, 10, &mut []).unwrap_err();
    match err {
        Error::TimeStepTooLarge { dt, bound, .. } => assert!(dt == 0.01 && bound < 1e-6),
        other => panic!("{other}"),
    }
    assert_eq!(state.positions, pos, "nothing moved");
    // dt just above the bound for k = 1 is refused; just below it is accepted.
    let mut disks = SoftDisks::new(b, radii, 1.0).unwrap();
    let bound = 2.0 / disks.max_stiffness_bound(&pos).unwrap();
    for (dt, ok) in [(1.01 * bound, false), (0.99 * bound, true)] {
        let integ = Integrator::new(drive, dt, Scheme::EulerMaruyama, 1).unwrap();
        assert_eq!(integ.check_stability(&mut disks, &state).is_ok(), ok);
    }
    assert!(Integrator::new(drive, -0.1, Scheme::Heun, 1).is_err());
    assert!(Integrator::new(drive, f64::NAN, Scheme::Heun, 1).is_err());
}

/// A step that moves a cell beyond the limit is an error naming that cell, below and above
/// `PARALLEL_CELLS` (where the check's passes run in chunks on rayon's threads).
#[test]
fn a_step_too_far_names_its_cell_on_both_paths() {
    for n in [400usize, swirl_dynamics::PARALLEL_CELLS + 600] {
        let side = (n as f64).sqrt().ceil() as usize;
        let b = PeriodicBox::square(2.0 * side as f64).unwrap();
        // Disks of radius 0.5 two apart (no contact), but the last one 0.2 from its neighbour.
        let mut pos: Vec<Vec2> = (0..n)
            .map(|i| Vec2::new(2.0 * (i % side) as f64 + 0.5, 2.0 * (i / side) as f64 + 0.5))
            .collect();
        pos[n - 1] = pos[n - 2] + Vec2::new(0.2, 0.0);
        let mut disks = SoftDisks::new(b, vec![0.5; n], 1e4).unwrap();
        let drive = Drive::new(1.0, 0.1, 2.0).unwrap();
        let mut integ = Integrator::new(drive, 0.01, Scheme::EulerMaruyama, 1).unwrap();
        let mut state = State::new(pos, 1).unwrap();
        match integ.step(&mut state, &mut disks) {
            // |Δr| = dt(v0 + k·0.8/ζ) = 80 for the pair: the first of them is named.
            Err(Error::Unstable { cell, .. }) => assert_eq!(cell, n - 2, "n = {n}"),
            other => panic!("n = {n}: {other:?}"),
        }
    }
}

#[test]
fn positions_edited_between_steps_never_reuse_stale_forces() {
    let (b, radii, pos) = small_packing();
    let drive = Drive::new(1.0, 0.1, 2.0).unwrap();
    let mut disks = SoftDisks::new(b, radii.clone(), 1.0).unwrap();
    let mut integ = Integrator::new(drive, 0.01, Scheme::EulerMaruyama, 4).unwrap();
    let mut state = State::new(pos.clone(), 4).unwrap();
    let mut v = Vec::new();
    integ.velocities(&mut disks, &state, &mut v).unwrap(); // caches F(r) at step 0
    state.positions[0] += Vec2::new(0.3, -0.2); // edited without stepping
    integ.step(&mut state, &mut disks).unwrap();
    // Reference: a fresh integrator from the edited state.
    let mut disks2 = SoftDisks::new(b, radii, 1.0).unwrap();
    let mut fresh = Integrator::new(drive, 0.01, Scheme::EulerMaruyama, 4).unwrap();
    let mut edited = State::new(pos, 4).unwrap();
    edited.positions[0] += Vec2::new(0.3, -0.2);
    fresh.step(&mut edited, &mut disks2).unwrap();
    assert_eq!(state, edited);
}

#[test]
fn drive_from_effective_temperature_names_the_bad_parameter() {
    for (zeta, t, tau, name) in [
        (0.0, 0.01, 1.0, "friction"),
        (1.0, 0.01, 0.0, "persistence_time"),
        (1.0, -1.0, 1.0, "effective_temperature"),
        (1.0, 0.01, f64::INFINITY, "persistence_time"),
    ] {
        match Drive::from_effective_temperature(zeta, t, tau) {
            Err(swirl_models::Error::InvalidParameter { name: got, .. }) => assert_eq!(got, name),
            other => panic!("{other:?}"),
        }
    }
    let d = Drive::from_effective_temperature(2.0, 0.005, 20.0).unwrap();
    assert!((d.effective_temperature() - 0.005).abs() < 1e-18);
}

/// Above the parallel threshold (2·10⁴ disks) forces, updates and angle turns run on rayon: one
/// thread and two give the same bits.
#[test]
#[cfg_attr(
    not(feature = "rayon"),
    ignore = "serial build: run with --features rayon (cargo test --workspace has it)"
)]
fn one_and_two_threads_give_the_same_trajectory() {
    use rand::{RngExt, SeedableRng};
    let l = 260.0;
    let b = PeriodicBox::square(l).unwrap();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(8);
    let n = 21_000;
    assert!(n >= swirl_dynamics::PARALLEL_CELLS && n >= swirl_models::PARALLEL_DISKS);
    let pos: Vec<Vec2> = (0..n)
        .map(|_| Vec2::new(rng.random::<f64>() * l, rng.random::<f64>() * l))
        .collect();
    let radii: Vec<f64> = (0..n).map(|_| 0.85 + 0.3 * rng.random::<f64>()).collect();
    let run_on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut disks = SoftDisks::new(b, radii.clone(), 1.0).unwrap();
            let drive = Drive::new(1.0, 0.1, 1.0).unwrap();
            let mut integ = Integrator::new(drive, 0.01, Scheme::EulerMaruyama, 3).unwrap();
            let mut state = State::new(pos.clone(), 3).unwrap();
            for _ in 0..30 {
                integ.step(&mut state, &mut disks).unwrap();
            }
            let mut f = vec![Vec2::zeros(); n];
            let e = disks.forces(&state.positions, &mut f).unwrap();
            (state.positions, state.orientations, f, e)
        })
    };
    let (a, b2) = (run_on(1), run_on(2));
    assert!(a.0 == b2.0 && a.1 == b2.1 && a.2 == b2.2 && a.3.to_bits() == b2.3.to_bits());
}
