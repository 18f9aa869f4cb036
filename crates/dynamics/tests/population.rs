//! Division and extrusion: the placement and radius rules, the rates against the rule's
//! expectation, the homeostatic density, restarts and thread counts, the phase-in, bad input.

use rand::RngExt;
use swirl_dynamics::noise::{Purpose, stream};
use swirl_dynamics::{
    DivisionRules, Drive, Error, Integrator, Population, Scheme, State, read_population_checkpoint,
    run_population, soft_disk_packing, write_population_checkpoint,
};
use swirl_geometry::PeriodicBox;
use swirl_models::{Potential, Resizable, SoftDisks, Vec2};

/// Four unit disks far apart (no neighbours: z = 0) in a box of side 40.
fn isolated() -> (SoftDisks<PeriodicBox>, State) {
    let b = PeriodicBox::square(40.0).unwrap();
    let pos = vec![
        Vec2::new(5.0, 5.0),
        Vec2::new(25.0, 5.0),
        Vec2::new(5.0, 25.0),
        Vec2::new(25.0, 25.0),
    ];
    let disks = SoftDisks::new(b, vec![1.0; 4], 1.0).unwrap();
    let mut state = State::new(pos, 3).unwrap();
    state.step = 100;
    (disks, state)
}

#[test]
fn a_division_places_the_sisters_and_draws_the_radius_by_the_rule() {
    let (mut disks, mut state) = isolated();
    let before = state.clone();
    let mut rules = DivisionRules::new(10.0, 0.0); // d·every·dt = 10·100·0.001 = 1: P = 1 at z = 0
    rules.split_fraction = 0.3;
    rules.new_radius = Some(0.8);
    rules.polydispersity = 0.2;
    rules.tracer_fraction = 0.0;
    let mut pop = Population::new(rules, vec![1.0; 4], 11, 0.001).unwrap();
    assert!(pop.attempt(&mut state, &mut disks, 0.001).unwrap());
    assert_eq!(state.len(), 8);
    // The documented draw order: per cell one uniform for division, one for the radius.
    let mut rng = stream(11, Purpose::Population, 100, 0);
    for i in 0..4 {
        let (u_div, u_r): (f64, f64) = (rng.random(), rng.random());
        assert!(u_div < 1.0);
        let th = before.orientations[i];
        let n = Vec2::new(th.cos(), th.sin());
        // s R = 0.5: the daughter 0.3·0.5 ahead, the mother 0.7·0.5 behind.
        let mother = before.positions[i] - n * 0.35;
        let daughter = before.positions[i] + n * 0.15;
        assert!((state.positions[i] - mother).norm() < 1e-14);
        assert!((state.positions[4 + i] - daughter).norm() < 1e-14);
        // Coordinates near 25: rounding of a few ulps of 25 (4e-15).
        assert!(((state.positions[4 + i] - state.positions[i]).norm() - 0.5).abs() < 2e-14);
        assert_eq!(state.orientations[4 + i].to_bits(), th.to_bits());
        let r = 0.8 * (1.0 + 0.2 * (u_r - 0.5));
        assert_eq!(pop.radii()[4 + i].to_bits(), r.to_bits());
        assert_eq!(disks.radii()[4 + i].to_bits(), r.to_bits());
        assert!((0.72..=0.88).contains(&r));
        assert_eq!(pop.ids()[4 + i], 4 + i as u64);
        assert_eq!(pop.born()[i], Some(100));
        assert_eq!(pop.born()[4 + i], Some(100));
    }
    let l = pop.ledger();
    assert_eq!((l.divisions, l.division_trials), (4, 4));
    assert_eq!(l.expected_divisions, 4.0);
    // Not at a multiple of `every`: nothing happens.
    state.step = 150;
    assert!(!pop.attempt(&mut state, &mut disks, 0.001).unwrap());
}

#[test]
fn the_daughter_takes_the_mothers_radius_when_none_is_set() {
    let (mut disks, mut state) = isolated();
    let mut rules = DivisionRules::new(10.0, 0.0);
    rules.tracer_fraction = 0.0;
    let radii = vec![0.9, 1.0, 1.1, 1.2];
    disks.set_radii(radii.clone()).unwrap();
    let mut pop = Population::new(rules, radii.clone(), 1, 0.001).unwrap();
    pop.attempt(&mut state, &mut disks, 0.001).unwrap();
    assert_eq!(&pop.radii()[4..], &radii[..]);
    assert_eq!(&disks.radii()[4..], &radii[..]);
}

#[test]
fn extrusion_removes_all_but_the_tracers_and_keeps_the_order() {
    let b = PeriodicBox::square(40.0).unwrap();
    let pos: Vec<Vec2> = (0..20)
        .map(|i| Vec2::new(2.0 * (i % 5) as f64 * 3.0, 6.0 * (i / 5) as f64))
        .collect();
    let mut disks = SoftDisks::new(b, vec![1.0; 20], 1.0).unwrap();
    let mut state = State::new(pos.clone(), 2).unwrap();
    state.step = 100;
    let mut rules = DivisionRules::new(0.0, 10.0); // a·every·dt = 1: every non-tracer goes
    rules.tracer_fraction = 0.25;
    let mut pop = Population::new(rules, vec![1.0; 20], 4, 0.001).unwrap();
    let tracers: Vec<u64> = (0..20).filter(|&i| pop.tracers()[i as usize]).collect();
    assert_eq!(tracers.len(), 5);
    pop.attempt(&mut state, &mut disks, 0.001).unwrap();
    assert_eq!(pop.ids(), &tracers[..]);
    assert_eq!(disks.radii().len(), 5);
    for (k, &id) in tracers.iter().enumerate() {
        assert_eq!(state.positions[k], pos[id as usize]);
    }
    assert_eq!(pop.ledger().deaths, 15);
    // With no tracer every cell would go: refused, naming the rate.
    let mut rules = DivisionRules::new(0.0, 10.0);
    rules.tracer_fraction = 0.0;
    let mut pop = Population::new(rules, vec![1.0; 5], 4, 0.001).unwrap();
    let e = pop.attempt(&mut state, &mut disks, 0.001).unwrap_err();
    assert!(e.to_string().contains("death_rate"), "{e}");
}

/// A confluent packing of soft disks (φ = 0.95, 30 % polydisperse) under the given rules.
fn confluent(
    rules: DivisionRules,
    l: f64,
    seed: u64,
) -> (SoftDisks<PeriodicBox>, State, Population) {
    let p = soft_disk_packing(l, 0.95, 0.3, 1.0, seed, 1e-8).unwrap();
    let disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0).unwrap();
    let state = State::new(p.positions, seed).unwrap();
    let pop = Population::new(rules, p.radii, seed, 0.01).unwrap();
    (disks, state, pop)
}

fn integrator(seed: u64) -> Integrator {
    let drive = Drive::new(1.0, 0.05, 10.0).unwrap();
    Integrator::new(drive, 0.01, Scheme::EulerMaruyama, seed).unwrap()
}

/// Homeostasis: d = 0.04, a = 0.01, z_max = 8 balance at ⟨z⟩ = z_max (1 − a/d) = 6. The rates
/// measured over 4·10⁴ steps equal the rule's expectation within 3 SE, and the number of
/// cells is steady (its mean over two successive quarters agrees within 4 of its fluctuation
/// scale).
#[test]
fn measured_rates_follow_the_rule_and_the_density_is_steady() {
    let mut rules = DivisionRules::new(0.04, 0.01);
    rules.every = 10;
    let (mut disks, mut state, mut pop) = confluent(rules, 24.0, 7);
    let mut integ = integrator(7);
    let mut counts = Vec::new();
    for _ in 0..40 {
        run_population(
            (&mut integ, &mut disks),
            &mut state,
            &mut pop,
            1000,
            &mut [],
        )
        .unwrap();
        counts.push(state.len() as f64);
    }
    let l = *pop.ledger();
    let z_mean = l.coordination_sum / l.division_trials as f64;
    // Divisions: Σ P_i expected, variance Σ P_i(1 − P_i).
    let se_div = l.division_variance.sqrt();
    assert!(
        (l.divisions as f64 - l.expected_divisions).abs() < 3.0 * se_div,
        "{} divisions against {:.1} ± {se_div:.1}",
        l.divisions,
        l.expected_divisions
    );
    // Per cell and time: d(1 − ⟨z⟩/z_max) when no cell exceeds z_max (P is linear in z).
    let exposure = l.division_trials as f64 * 10.0 * 0.01;
    let rate = l.divisions as f64 / exposure;
    let rule = 0.04 * (1.0 - z_mean / 8.0);
    assert!(
        (rate - rule).abs() < 3.0 * se_div / exposure + 1e-3 * rule,
        "division rate {rate:.5} against d(1 − ⟨z⟩/z_max) = {rule:.5}"
    );
    // Deaths: binomial with p = a·every·dt.
    let p = 0.01 * 10.0 * 0.01;
    let n = l.death_trials as f64;
    let se = (n * p * (1.0 - p)).sqrt();
    assert!(
        (l.deaths as f64 - n * p).abs() < 3.0 * se,
        "{} deaths against {:.1} ± {se:.1}",
        l.deaths,
        n * p
    );
    // The density is steady over the second half.
    let q = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let (a, b) = (q(&counts[20..30]), q(&counts[30..40]));
    let spread = counts[20..]
        .iter()
        .map(|c| (c - q(&counts[20..])).powi(2))
        .sum::<f64>()
        / (counts.len() - 20) as f64;
    assert!(
        (a - b).abs() < 4.0 * spread.sqrt().max(1.0),
        "N: {a:.1} then {b:.1} (spread {:.1})",
        spread.sqrt()
    );
    assert!(l.divisions > 50 && l.deaths > 50, "{l:?}");
    eprintln!(
        "N {} → {a:.1}, {b:.1}; ⟨z⟩ = {z_mean:.3}; divisions {} (expected {:.1} ± {se_div:.1}), rate {rate:.5} vs {rule:.5}; deaths {} (expected {:.1} ± {se:.1})",
        counts[0],
        l.divisions,
        l.expected_divisions,
        l.deaths,
        n * p
    );
}

fn dividing_rules() -> DivisionRules {
    let mut rules = DivisionRules::new(1.0, 0.5);
    rules.every = 20;
    rules.phase_in_steps = 200;
    rules.new_radius = Some(1.0);
    rules.polydispersity = 0.3;
    rules
}

#[test]
fn a_restart_with_divisions_in_flight_is_bit_identical() {
    let dir = std::env::temp_dir().join(format!("swirl-pop-ck-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ck = dir.join("ck.bin");
    let (mut d1, mut s1, mut p1) = confluent(dividing_rules(), 16.0, 3);
    let (mut d2, mut s2, mut p2) = (d1.clone(), s1.clone(), p1.clone());
    let mut i1 = integrator(3);
    run_population((&mut i1, &mut d1), &mut s1, &mut p1, 1200, &mut []).unwrap();
    let mut i2 = integrator(3);
    run_population((&mut i2, &mut d2), &mut s2, &mut p2, 600, &mut []).unwrap();
    // Cells are phasing in at the checkpoint.
    assert!(p2.born().iter().any(|b| b.is_some_and(|b| 600 - b < 200)));
    assert!(p2.ledger().divisions > 0 && p2.ledger().deaths > 0);
    write_population_checkpoint(&ck, &s2, &p2, 0.01).unwrap();
    let (mut s3, mut p3, dt) = read_population_checkpoint(&ck, dividing_rules()).unwrap();
    assert_eq!((s3.step, dt), (600, 0.01));
    assert_eq!(p3, p2);
    let mut d3 = SoftDisks::new(*d2.domain(), vec![1.0; s3.len()], 1.0).unwrap();
    p3.install(&s3, &mut d3).unwrap();
    let mut i3 = integrator(3);
    run_population((&mut i3, &mut d3), &mut s3, &mut p3, 600, &mut []).unwrap();
    assert!(p1.ledger().divisions > p2.ledger().divisions);
    assert_eq!(s3, s1);
    assert_eq!(p3, p1);
    assert_eq!(d3.radii(), d1.radii());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_checkpoint_with_a_bad_radius_or_no_population_is_refused() {
    let dir = std::env::temp_dir().join(format!("swirl-pop-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ck = dir.join("ck.bin");
    let (_, s, p) = confluent(dividing_rules(), 16.0, 3);
    swirl_dynamics::write_checkpoint(&ck, &s, 3, 0.01).unwrap();
    let e = read_population_checkpoint(&ck, dividing_rules()).unwrap_err();
    assert!(e.to_string().contains("no population"), "{e}");
    write_population_checkpoint(&ck, &s, &p, 0.01).unwrap();
    let e = swirl_dynamics::read_checkpoint(&ck).unwrap_err();
    assert!(e.to_string().contains("read_population_checkpoint"), "{e}");
    // A flipped byte in the last radius: the checksum catches it.
    let mut bytes = std::fs::read(&ck).unwrap();
    let k = bytes.len() - 12;
    bytes[k] ^= 1;
    std::fs::write(&ck, &bytes).unwrap();
    let e = read_population_checkpoint(&ck, dividing_rules()).unwrap_err();
    assert!(e.to_string().contains("checksum"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// 21 000 cells (above both parallel thresholds) dividing and dying: one thread and two give
/// the same bits.
#[test]
#[cfg_attr(
    not(feature = "rayon"),
    ignore = "serial build: run with --features rayon (cargo test --workspace has it)"
)]
fn one_and_two_threads_give_the_same_dividing_run() {
    let l = 260.0;
    let b = PeriodicBox::square(l).unwrap();
    let mut rng = stream(8, Purpose::Packing, 0, 0);
    let n = 21_000;
    assert!(n >= swirl_dynamics::PARALLEL_CELLS && n >= swirl_models::PARALLEL_DISKS);
    let pos: Vec<Vec2> = (0..n)
        .map(|_| Vec2::new(rng.random::<f64>() * l, rng.random::<f64>() * l))
        .collect();
    let radii: Vec<f64> = (0..n).map(|_| 0.85 + 0.3 * rng.random::<f64>()).collect();
    let mut rules = DivisionRules::new(2.0, 1.0);
    rules.every = 10;
    rules.phase_in_steps = 15;
    let run_on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut disks = SoftDisks::new(b, radii.clone(), 1.0).unwrap();
            let mut pop = Population::new(rules.clone(), radii.clone(), 3, 0.01).unwrap();
            let mut integ = integrator(3);
            let mut state = State::new(pos.clone(), 3).unwrap();
            run_population((&mut integ, &mut disks), &mut state, &mut pop, 40, &mut []).unwrap();
            (state, pop)
        })
    };
    let (a, b2) = (run_on(1), run_on(2));
    assert!(a.1.ledger().divisions > 100 && a.1.ledger().deaths > 100);
    assert_eq!(a.0, b2.0);
    assert_eq!(a.1, b2.1);
}

/// The largest cell speed `|v_i|` in the frame of each division attempt.
struct FastestAfterDivision(Vec<f64>);

impl swirl_dynamics::Observer for FastestAfterDivision {
    fn every(&self) -> u64 {
        10
    }
    fn observe(&mut self, f: &swirl_dynamics::Frame<'_>) -> Result<(), Error> {
        self.0
            .push(f.velocities.iter().map(|v| v.norm()).fold(0.0, f64::max));
        Ok(())
    }
}

/// Nearly every cell of a jammed packing divides at once with split distance 0.2, the sisters
/// overlapping by 1.8 radii. At full stiffness each sister is pushed at `k(2 − 0.2)R ≥ 1.5`
/// (radii ≥ 0.85, k = ζ = 1): thirty times v0, the neighbours launched. With phase-in the
/// sisters' pair starts at zero stiffness and each sister meets the neighbours at half of it, so
/// nothing moves much faster than before the division.
#[test]
fn phase_in_prevents_the_launch_of_a_crowded_division() {
    let run = |phase_in_steps: u64| {
        let mut rules = DivisionRules::new(1.0, 0.0); // d·every·dt = 1: P = 1 below z_max
        rules.every = 10;
        rules.split_distance = 0.2;
        rules.max_coordination = 100.0;
        rules.tracer_fraction = 0.0;
        rules.phase_in_steps = phase_in_steps;
        let p = soft_disk_packing(14.0, 0.95, 0.3, 1.0, 5, 1e-8).unwrap();
        let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0).unwrap();
        let mut state = State::new(p.positions, 5).unwrap();
        let mut pop = Population::new(rules, p.radii, 5, 0.1).unwrap();
        let drive = Drive::new(1.0, 0.05, 10.0).unwrap();
        let mut integ = Integrator::new(drive, 0.1, Scheme::EulerMaruyama, 5).unwrap();
        let n0 = state.len();
        let mut fastest = FastestAfterDivision(Vec::new());
        run_population(
            (&mut integ, &mut disks),
            &mut state,
            &mut pop,
            10,
            &mut [&mut fastest],
        )
        .unwrap();
        // P = 1 − z_i/100 ≥ 0.9: nearly every cell divides.
        assert!(
            state.len() > n0 * 9 / 5,
            "{} of {n0} divided",
            state.len() - n0
        );
        eprintln!(
            "phase-in over {phase_in_steps} steps: fastest {:?}",
            fastest.0
        );
        assert!(
            state
                .positions
                .iter()
                .all(|r| r.x.is_finite() && r.y.is_finite())
        );
        fastest.0[0]
    };
    let (without, with) = (run(0), run(1000));
    assert!(
        without > 1.5,
        "without phase-in the fastest cell moves at {without}"
    );
    assert!(with < 0.3, "with phase-in the fastest cell moves at {with}");
}

#[test]
fn bad_rules_are_refused_naming_the_key() {
    type Edit = fn(&mut DivisionRules);
    let cases: [(&str, Edit); 9] = [
        ("division_rate", |r| r.division_rate = -1.0),
        ("division_rate", |r| r.division_rate = f64::NAN),
        ("death_rate", |r| r.death_rate = f64::INFINITY),
        ("max_coordination", |r| r.max_coordination = 0.0),
        ("split_distance", |r| r.split_distance = 0.0),
        ("split_fraction", |r| r.split_fraction = 1.5),
        ("every", |r| r.every = 0),
        ("division_rate", |r| r.division_rate = 20.0), // 20·100·0.001 = 2 > 1
        ("death_rate", |r| r.death_rate = 11.0),
    ];
    for (key, edit) in cases {
        let mut rules = DivisionRules::new(0.1, 0.1);
        edit(&mut rules);
        let e = rules.check(0.001).unwrap_err();
        assert!(e.to_string().contains(key), "{key}: {e}");
    }
    // A model whose cells cannot divide.
    let mut trap = swirl_models::HarmonicTrap::new(2, 1.0, Vec2::zeros()).unwrap();
    let mut pop = Population::new(DivisionRules::new(0.1, 0.1), vec![1.0; 2], 1, 0.001).unwrap();
    let mut s = State::new(vec![Vec2::zeros(), Vec2::new(1.0, 0.0)], 1).unwrap();
    s.step = 100;
    let e = pop.attempt(&mut s, &mut trap, 0.001).unwrap_err();
    assert!(e.to_string().contains("fixed set of cells"), "{e}");
    assert!(trap.resizable().is_none());
}
