//! Simulation vs normal modes vs continuum, for a small soft-disk packing (physics §3–§5).
//!
//! 1. The simulated G(q) agrees with the mode prediction within 3 standard errors. The mode
//!    prediction is taken for the Euler–Maruyama chain actually simulated (its continuous-time
//!    value differs by ≤ 0.7 % here), at T_eff = 5e-5, deep in the linear regime: at T_eff =
//!    5e-4 and 5e-3 the simulated G(q) of this 509-disk packing lies 1–3 % and 3–4.5 % above the
//!    harmonic prediction (anharmonic contacts), which this test would rightly flag.
//! 2. Modes and continuum agree at the lowest q to first order in τ, where both reduce to
//!    `1 − G/v0² = (τ/2ζ)(λ_L + λ_T)` (exactly `e†Ke/N = tr D(q)` for the modes), within the fit
//!    error of B and μ. At finite τ they differ by the non-affine spread of the plane wave over
//!    modes (Jensen: 1/(1+τλ) averaged over the spread exceeds its value at the mean), 16 % at
//!    the lowest shell for τ = 20 here: physics of the disordered packing, not a numerical error.

use swirl::analysis::{Snapshot, TrajectoryObservable, VelocityStructure};
use swirl::compare::low_q_first_order;
use swirl::dynamics::{
    Drive, Error, Frame, Integrator, Observer, Scheme, State, run, soft_disk_packing,
};
use swirl::models::{Potential, SoftDisks};
use swirl::modes::{Chain, ModePredictor, Solver, check_minimum};

struct Snapshots<'a>(&'a mut VelocityStructure, u64);

impl Observer for Snapshots<'_> {
    fn every(&self) -> u64 {
        self.1
    }
    fn observe(&mut self, f: &Frame<'_>) -> Result<(), Error> {
        self.0
            .accumulate(&Snapshot::new(f.positions, f.velocities))
            .expect("valid snapshot");
        Ok(())
    }
}

#[test]
fn simulation_modes_and_continuum_agree() {
    let (tau, t_eff, dt, q_max) = (20.0, 5e-5, 0.01, 1.2);
    let p = soft_disk_packing(40.0, 1.0, 0.3, 1.0, 21, 1e-12).unwrap();
    let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0).unwrap();
    check_minimum(&mut disks, &p.positions, 1e-10).unwrap();
    let h = disks.hessian(&p.positions).unwrap();
    let drive = Drive::from_effective_temperature(1.0, t_eff, tau).unwrap();
    let v0 = drive.speed();

    // Simulation: 400 τ after a transient of 50 τ, a snapshot every time unit, 40 blocks.
    let mut g = VelocityStructure::new(p.domain, q_max).unwrap();
    let mut integ = Integrator::new(drive, dt, Scheme::EulerMaruyama, 5).unwrap();
    let mut state = State::new(p.positions.clone(), 5).unwrap();
    run(
        &mut integ,
        &mut disks,
        &mut state,
        (50.0 * tau / dt) as u64,
        &mut [],
    )
    .unwrap();
    let mut obs = Snapshots(&mut g, (1.0 / dt) as u64);
    run(
        &mut integ,
        &mut disks,
        &mut state,
        (400.0 * tau / dt) as u64,
        &mut [&mut obs],
    )
    .unwrap();
    let measured = g.result(40).unwrap();

    let lattice = g.lattice().clone();
    let drive = Drive::new(1.0, v0, tau).unwrap();
    let euler = ModePredictor::new(drive, Chain::EulerMaruyama { dt }, Solver::Dense)
        .unwrap()
        .structure(&h, &lattice, &p.domain, &p.positions)
        .unwrap();
    let predicted = lattice.radial_average(&euler);
    let mut worst: f64 = 0.0;
    for (s, &pred) in predicted.iter().enumerate() {
        let z = (measured.mean[s] - pred) / measured.standard_error[s];
        worst = worst.max(z.abs());
        assert!(
            z.abs() <= 3.0,
            "shell q = {:.3}: simulated {:.4e} ± {:.1e} vs modes {:.4e}",
            measured.q[s],
            measured.mean[s],
            measured.standard_error[s],
            pred
        );
    }
    eprintln!(
        "simulation vs modes: worst |z| = {worst:.2} over {} shells",
        predicted.len()
    );

    // First order in τ at the lowest shell, continuum with the packing's own moduli.
    // The continuum is averaged over the shell's vectors exactly like the modes (a shell mixes
    // |q| = Δ and √2Δ; evaluating at the mean |q| instead would be off by 3 %).
    let low = low_q_first_order(&h, &p.domain, &p.positions, &lattice, 1.5).unwrap();
    let (m, d_modes, c0, spread) = (&low.moduli, low.modes, low.continuum, low.spread);
    eprintln!(
        "B = {:.3} ± {:.3}, μ = {:.3} ± {:.3}; (1 − G/v0²)/τ at q₁: modes {d_modes:.5}, continuum {c0:.5} ± {spread:.5}",
        m.bulk, m.bulk_se, m.shear, m.shear_se
    );
    assert!(
        (d_modes - c0).abs() <= 3.0 * spread,
        "modes {d_modes} vs continuum {c0} ± {spread}"
    );
}
