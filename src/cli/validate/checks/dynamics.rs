//! Dynamics checks: the exact results of physics §7, with tolerances of 3 standard errors
//! measured from independent cells, and FIRE's force balance.

use crate::cli::CliError;
use swirl_dynamics::{Drive, Integrator, Scheme, State, soft_disk_packing};
use swirl_models::{Free, HarmonicTrap, Potential, SoftDisks, Vec2};

use crate::cli::validate::{Check, Level, Outcome};

fn mean_se(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// Euler–Maruyama in a trap (k = ζ = τ = v0 = 1, dt = 0.2): stationary <|r|²> against the exact
/// discrete chain v0²dt²(1 + sρ)/((1 − s²)(1 − sρ)), s = 1 − k dt/ζ, ρ = e^{−dt/τ}.
fn trap_chain() -> Result<Outcome, CliError> {
    let (dt, cells, steps) = (0.2f64, 400, 20_000u64);
    let drive = Drive::new(1.0, 1.0, 1.0)?;
    let mut trap = HarmonicTrap::new(cells, 1.0, Vec2::zeros())?;
    let mut state = State::new(vec![Vec2::zeros(); cells], 1)?;
    let mut integ = Integrator::new(drive, dt, Scheme::EulerMaruyama, 1)?;
    for _ in 0..100 {
        integ.step(&mut state, &mut trap)?;
    }
    let mut acc = vec![0.0; cells];
    for _ in 0..steps {
        integ.step(&mut state, &mut trap)?;
        for (a, r) in acc.iter_mut().zip(&state.positions) {
            *a += r.norm_squared();
        }
    }
    let per: Vec<f64> = acc.iter().map(|a| a / steps as f64).collect();
    let (m, se) = mean_se(&per);
    let (s, rho) = (1.0 - dt, (-dt).exp());
    let exact = dt * dt * (1.0 + s * rho) / ((1.0 - s * s) * (1.0 - s * rho));
    Ok(Outcome {
        measured: m,
        reference: exact,
        tolerance: 3.0 * se,
        detail: format!("<|r|²> in a trap, dt = 0.2 (continuum value 0.5; SE {se:.1e})"),
    })
}

/// Free cells: <n(t)·n(0)> = e^{−t/τ} at t = τ.
fn orientation() -> Result<Outcome, CliError> {
    let (n, tau, dt) = (4000, 1.0, 0.01);
    let drive = Drive::new(1.0, 1.0, tau)?;
    let mut free = Free::new(n)?;
    let mut state = State::new(vec![Vec2::zeros(); n], 3)?;
    let theta0 = state.orientations.clone();
    let mut integ = Integrator::new(drive, dt, Scheme::EulerMaruyama, 3)?;
    for _ in 0..100 {
        integ.step(&mut state, &mut free)?;
    }
    let c: Vec<f64> = state
        .orientations
        .iter()
        .zip(&theta0)
        .map(|(a, b)| (a - b).cos())
        .collect();
    let (m, se) = mean_se(&c);
    Ok(Outcome {
        measured: m,
        reference: (-1.0f64).exp(),
        tolerance: 3.0 * se,
        detail: format!("<n(τ)·n(0)> over {n} free cells (SE {se:.1e})"),
    })
}

/// FIRE on the paper's protocol at N = 1002 (box side 56.1, φ = 1): max |F| after relaxation.
fn fire() -> Result<Outcome, CliError> {
    let p = soft_disk_packing(56.1, 1.0, 0.3, 1.0, 3, 1e-12)?;
    let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0)?;
    let mut f = vec![Vec2::zeros(); p.radii.len()];
    disks.forces(&p.positions, &mut f)?;
    let fmax = f.iter().map(|v| v.norm()).fold(0.0, f64::max);
    Ok(Outcome {
        measured: fmax,
        reference: 0.0,
        tolerance: 1e-12,
        detail: format!(
            "max |F| after FIRE, N = {}, {} iterations",
            p.radii.len(),
            p.minimised.iterations
        ),
    })
}

pub fn checks() -> Vec<Check> {
    vec![
        Check {
            name: "trap_euler_chain",
            level: Level::Quick,
            what: "Euler–Maruyama in a harmonic trap equals the exact discrete chain",
            run: trap_chain,
        },
        Check {
            name: "orientation_correlation",
            level: Level::Quick,
            what: "<n(t)·n(0)> = e^{−t/τ} (exact angle update)",
            run: orientation,
        },
        Check {
            name: "fire_soft_disks",
            level: Level::Quick,
            what: "FIRE brings a φ = 1 soft-disk packing to max |F| < 1e-12",
            run: fire,
        },
    ]
}
