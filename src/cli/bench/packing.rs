//! Integrator error against run time on real packings (physics §7): Euler–Maruyama and
//! stochastic Heun on a soft-disk and an SPV packing in the linear regime, at the paper's τ,
//! `dt` from 0.002 to just below the stability bound `2ζ/λ_max`.
//!
//! Each setting has three numbers for `⟨|v|²⟩` and for `G(q)` at the lowest shell, all from the
//! relaxed packing's dense modes or a simulation from it:
//! * the continuous-time mode sum: the true answer of the linearised dynamics;
//! * the scheme's exact chain ([`Chain::velocity_variance`]): what an infinitely long run at
//!   this `dt` measures, so `chain/continuous − 1` is the scheme's bias, free of statistics;
//! * the measured value with its block standard error, which must agree with the chain (the
//!   `z` column) and shows what statistics a run of the given length adds.

use crate::cli::CliError;
use std::time::Instant;

use serde::Serialize;

use crate::analysis::{Snapshot, TrajectoryObservable as _, VelocityStructure, block_mean_se};
use crate::dynamics::{
    Drive, Integrator, Scheme, SpvRecipe, State, soft_disk_packing, spv_periodic_packing,
};
use crate::geometry::{PeriodicBox, QLattice, Vec2};
use crate::models::{PaperBoundary, Potential};
use crate::modes::{Chain, DenseModes};

/// The effective temperature of the runs: the linear regime, where a run measures the chain
/// within its standard error (the validation's soft-disk G(q) checks run there too).
const T_EFF: f64 = 5e-5;
/// Blocks of consecutive snapshots for the standard errors: 5 τ long in the full runs (40 τ),
/// so that block means are nearly independent.
const BLOCKS: usize = 8;
/// Time between snapshots (time units), or every step when `dt` is longer.
const SNAPSHOT: f64 = 0.5;

/// One packing, relaxed, with its exact modes.
struct System {
    name: &'static str,
    potential: Box<dyn Potential>,
    domain: PeriodicBox,
    positions: Vec<Vec2>,
    modes: DenseModes,
    lattice: QLattice,
}

impl System {
    fn new(
        name: &'static str,
        mut potential: Box<dyn Potential>,
        domain: PeriodicBox,
        positions: Vec<Vec2>,
    ) -> Result<Self, CliError> {
        let h = potential.hessian(&positions).map_err(|e| e.to_string())?;
        let modes = DenseModes::new(&h).map_err(|e| e.to_string())?;
        // Just the lowest shell, |q| = 2π/L.
        let q_min = 2.0 * std::f64::consts::PI / domain.lx().max(domain.ly());
        let lattice = QLattice::new(&domain, 1.001 * q_min).map_err(|e| e.to_string())?;
        Ok(Self {
            name,
            potential,
            domain,
            positions,
            modes,
            lattice,
        })
    }

    /// The stability bound `2ζ/λ_max` of explicit steps, from the exact largest eigenvalue.
    fn stability_bound(&self, drive: &Drive) -> f64 {
        let lmax = self.modes.eigenvalues().last().copied().unwrap_or(0.0);
        2.0 * drive.friction() / lmax
    }

    /// `ζ/λ_min` over the non-zero modes.
    fn slowest_time(&self, drive: &Drive) -> f64 {
        let e = self.modes.eigenvalues();
        let lmax = e.last().copied().unwrap_or(0.0);
        e.iter()
            .find(|&&l| l > 1e-9 * lmax)
            .map_or(0.0, |l| drive.friction() / l)
    }

    /// `(⟨|v|²⟩, G(q_min))` of `chain` from the modes (length²/time²).
    fn exact(&self, chain: Chain, drive: &Drive) -> Result<[f64; 2], CliError> {
        let w = |l: f64| chain.velocity_variance(drive, l.max(0.0));
        let e = self.modes.eigenvalues();
        let mut mean = 0.0;
        for &l in e {
            mean += w(l).map_err(|x| x.to_string())?;
        }
        // Checked above for every eigenvalue, so the weight cannot fail here.
        let per = self
            .modes
            .weighted(&self.lattice, &self.domain, &self.positions, |l| {
                w(l).unwrap_or(f64::NAN)
            })
            .map_err(|x| x.to_string())?;
        Ok([
            mean / (e.len() / 2) as f64,
            self.lattice.radial_average(&per)[0],
        ])
    }
}

/// The packings: soft disks at φ = 1 with 30 % polydispersity (box side 20, or 10 when quick)
/// and the paper's SPV cells (p0 = 3.6, 64 cells, or 36 when quick), both relaxed to 1e-12.
fn systems(quick: bool) -> Result<Vec<System>, CliError> {
    let side = if quick { 10.0 } else { 20.0 };
    let p = soft_disk_packing(side, 1.0, 0.3, 1.0, 5, 1e-12)?;
    let disks =
        crate::models::SoftDisks::new(p.domain, p.radii.clone(), 1.0).map_err(|x| x.to_string())?;
    let mut out = vec![System::new(
        "soft disks",
        Box::new(disks),
        p.domain,
        p.positions,
    )?];
    if !quick {
        let s = spv_periodic_packing(&SpvRecipe::paper(64), 5, 1e-12)?;
        let domain = s.domain.ok_or("the periodic SPV packing has no box")?;
        let spv = s.potential(PaperBoundary::default())?;
        out.push(System::new("SPV", Box::new(spv), domain, s.positions)?);
    }
    Ok(out)
}

/// A value against continuous time and the scheme's own chain.
#[derive(Debug, Clone, Copy, Serialize)]
pub(super) struct Compared {
    /// The continuous-time mode sum.
    pub continuous: f64,
    /// The scheme's exact chain at this dt.
    pub chain: f64,
    /// The run's value and its standard error.
    pub measured: f64,
    pub standard_error: f64,
}

impl Compared {
    /// `chain/continuous − 1`: the scheme's bias.
    pub(super) fn bias(&self) -> f64 {
        self.chain / self.continuous - 1.0
    }
    /// `measured/continuous − 1` and its standard error.
    pub(super) fn error(&self) -> (f64, f64) {
        (
            self.measured / self.continuous - 1.0,
            self.standard_error / self.continuous,
        )
    }
    /// `(measured − chain)/SE`.
    pub(super) fn z(&self) -> f64 {
        (self.measured - self.chain) / self.standard_error
    }
}

/// One (packing, τ, scheme, dt) setting.
#[derive(Debug, Clone, Serialize)]
pub(super) struct Setting {
    pub system: &'static str,
    pub cells: usize,
    pub tau: f64,
    pub scheme: &'static str,
    pub dt: f64,
    /// `dt` over the stability bound `2ζ/λ_max`.
    pub dt_over_bound: f64,
    /// Wall seconds per simulated time unit (one thread).
    pub seconds_per_time: f64,
    /// Simulated time measured, 40 τ (at least 200; 20 τ when quick), after a burn-in of
    /// 3 max(τ, ζ/λ_min).
    pub duration: f64,
    pub mean_square_velocity: Compared,
    pub lowest_shell: Compared,
}

/// The time steps: from 0.002 up to 0.9 of the stability bound `bound`.
fn time_steps(quick: bool, bound: f64) -> Vec<f64> {
    let grid: &[f64] = if quick {
        &[0.01]
    } else {
        &[0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0]
    };
    let mut dts: Vec<f64> = grid.iter().copied().filter(|&d| d < 0.75 * bound).collect();
    dts.push(0.9 * bound);
    dts
}

/// Every setting of the table.
pub(super) fn settings(quick: bool) -> Result<Vec<Setting>, CliError> {
    let taus: &[f64] = if quick { &[20.0] } else { &[2.0, 20.0, 200.0] };
    let mut rows = Vec::new();
    for mut system in systems(quick)? {
        for &tau in taus {
            let drive =
                Drive::from_effective_temperature(1.0, T_EFF, tau).map_err(|e| e.to_string())?;
            let bound = system.stability_bound(&drive);
            let burn = 3.0 * tau.max(system.slowest_time(&drive));
            let duration = if quick {
                20.0 * tau
            } else {
                (40.0 * tau).max(200.0)
            };
            let continuous = system.exact(Chain::Continuous, &drive)?;
            let euler = |dt| Chain::EulerMaruyama { dt };
            let heun = |dt| Chain::Heun { dt };
            let schemes: [SchemeChain<'_>; 2] = [
                (Scheme::EulerMaruyama, "Euler–Maruyama", &euler),
                (Scheme::Heun, "Heun", &heun),
            ];
            for (scheme, name, chain_of) in schemes {
                for dt in time_steps(quick, bound) {
                    let chain = chain_of(dt);
                    let exact = system.exact(chain, &drive)?;
                    let run = Run {
                        drive,
                        dt,
                        scheme,
                        burn,
                        duration,
                    };
                    let (measured, seconds) = run.measure(&mut system)?;
                    eprintln!(
                        "bench: {} τ = {tau} {name} dt = {dt:.4}: {seconds:.1} s",
                        system.name
                    );
                    let compare = |k: usize| Compared {
                        continuous: continuous[k],
                        chain: exact[k],
                        measured: measured[k].0,
                        standard_error: measured[k].1,
                    };
                    rows.push(Setting {
                        system: system.name,
                        cells: system.positions.len(),
                        tau,
                        scheme: name,
                        dt,
                        dt_over_bound: dt / bound,
                        seconds_per_time: seconds / duration,
                        duration,
                        mean_square_velocity: compare(0),
                        lowest_shell: compare(1),
                    });
                }
            }
        }
    }
    Ok(rows)
}

/// One simulation of a setting.
struct Run {
    drive: Drive,
    dt: f64,
    scheme: Scheme,
    burn: f64,
    duration: f64,
}

impl Run {
    /// `⟨|v|²⟩` and `G(q_min)` with their standard errors, and the wall seconds of the measured
    /// part, from a run started at the relaxed packing.
    fn measure(&self, system: &mut System) -> Result<([(f64, f64); 2], f64), CliError> {
        let mut integ = Integrator::new(self.drive, self.dt, self.scheme, 17)?;
        let mut state = State::new(system.positions.clone(), 17)?;
        let potential = system.potential.as_mut();
        let steps = |t: f64| (t / self.dt).ceil() as u64;
        for _ in 0..steps(self.burn) {
            integ.step(&mut state, potential)?;
        }
        let every = steps(SNAPSHOT).max(1);
        let mut g = VelocityStructure::new(system.domain, system.lattice.shells()[0].q * 1.001)
            .map_err(|x| x.to_string())?;
        let (mut v2, mut gq, mut v) = (Vec::new(), Vec::new(), Vec::new());
        let t0 = Instant::now();
        for k in 1..=steps(self.duration) {
            integ.step(&mut state, potential)?;
            if k % every == 0 {
                integ.velocities(potential, &state, &mut v)?;
                v2.push(v.iter().map(|u| u.norm_squared()).sum::<f64>() / v.len() as f64);
                g.accumulate(&Snapshot::new(&state.positions, &v))
                    .map_err(|x| x.to_string())?;
                gq.push(g.last().ok_or("no G(q)")?[0]);
            }
        }
        let seconds = t0.elapsed().as_secs_f64();
        let stat = |s: &[f64]| block_mean_se(s, BLOCKS).map_err(|x| x.to_string());
        Ok(([stat(&v2)?, stat(&gq)?], seconds))
    }
}

/// A scheme, its name, and the exact chain it integrates at a given `dt`.
type SchemeChain<'a> = (Scheme, &'static str, &'a dyn Fn(f64) -> Chain);
