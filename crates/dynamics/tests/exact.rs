//! The integrators against the exact results of physics §7, within 3 standard errors
//! computed from independent cells.

use swirl_dynamics::{Drive, Integrator, Scheme, State};
use swirl_models::{Free, HarmonicTrap, Vec2};

/// Mean and standard error of independent samples.
fn mean_se(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

#[test]
fn free_cells_msd_and_orientation_correlation() {
    let (n, v0, tau, dt) = (2000, 1.3, 0.5, 5e-4);
    let drive = Drive::new(1.0, v0, tau).unwrap();
    let mut free = Free::new(n).unwrap();
    let mut state = State::new(vec![Vec2::zeros(); n], 7).unwrap();
    let theta0 = state.orientations.clone();
    let mut integ = Integrator::new(drive, dt, Scheme::EulerMaruyama, 7).unwrap();
    // Checkpoint times from 0.1τ to 10τ.
    let checks: Vec<u64> = [0.1, 0.3, 1.0, 3.0, 10.0]
        .iter()
        .map(|f| (f * tau / dt).round() as u64)
        .collect();
    for &target in &checks {
        while state.step < target {
            integ.step(&mut state, &mut free).unwrap();
        }
        let t = state.step as f64 * dt;
        let msd: Vec<f64> = state.positions.iter().map(|r| r.norm_squared()).collect();
        let (m, se) = mean_se(&msd);
        let exact = 2.0 * v0 * v0 * tau * (t - tau * (1.0 - (-t / tau).exp()));
        // Euler–Maruyama sums n at left end points: its O(dt/τ) bias must stay far below 3 SE.
        assert!(
            (m - exact).abs() <= 3.0 * se,
            "t = {t}: MSD {m} ± {se} vs {exact}"
        );
        let c: Vec<f64> = state
            .orientations
            .iter()
            .zip(&theta0)
            .map(|(a, b)| (a - b).cos())
            .collect();
        let (m, se) = mean_se(&c);
        let exact = (-t / tau).exp();
        assert!(
            (m - exact).abs() <= 3.0 * se,
            "t = {t}: <n·n> {m} ± {se} vs {exact}"
        );
    }
}

/// Stationary <|r|²> of independent cells in a trap, from per-cell time averages after a
/// transient of 20 relaxation times.
fn trap_msd(scheme: Scheme, dt: f64, cells: usize, steps: u64, seed: u64) -> (f64, f64) {
    let (k, tau, v0) = (1.0, 1.0, 1.0);
    let drive = Drive::new(1.0, v0, tau).unwrap();
    let mut integ = Integrator::new(drive, dt, scheme, seed).unwrap();
    let mut trap = HarmonicTrap::new(cells, k, Vec2::zeros()).unwrap();
    let mut state = State::new(vec![Vec2::zeros(); cells], seed).unwrap();
    stationary_msd(
        &mut integ,
        (&mut trap, &mut state),
        (20.0 / dt) as u64,
        steps,
    )
}

/// Mean and standard error over cells of each cell's time-averaged `|r|²` over `steps` steps
/// after `burn`.
fn stationary_msd(
    integ: &mut Integrator,
    (trap, state): (&mut HarmonicTrap, &mut State),
    burn: u64,
    steps: u64,
) -> (f64, f64) {
    for _ in 0..burn {
        integ.step(state, trap).unwrap();
    }
    let mut acc = vec![0.0; state.len()];
    for _ in 0..steps {
        integ.step(state, trap).unwrap();
        for (a, r) in acc.iter_mut().zip(&state.positions) {
            *a += r.norm_squared();
        }
    }
    let per_cell: Vec<f64> = acc.iter().map(|a| a / steps as f64).collect();
    mean_se(&per_cell)
}

/// Exact stationary <|r|²> of the Euler–Maruyama chain (physics §7), k = ζ = τ = v0 = 1.
fn euler_exact(dt: f64) -> f64 {
    let (s, rho) = (1.0 - dt, (-dt).exp());
    dt * dt * (1.0 + s * rho) / ((1.0 - s * s) * (1.0 - s * rho))
}

/// Exact stationary <|r|²> of the Heun chain r' = a r + b_n, a = 1 − h + h²/2,
/// b_n = (v0 dt/2)[(1 − h) n_n + n_{n+1}], <n_m·n_l> = ρ^{|m−l|} (derived by summing the
/// geometric series of the b correlations), k = ζ = τ = v0 = 1.
fn heun_exact(dt: f64) -> f64 {
    let (h, rho) = (dt, (-dt).exp());
    let (a, u, c) = (1.0 - h + 0.5 * h * h, 1.0 - h, 0.5 * dt);
    let d = (u * u + 1.0) * rho + u * (rho * rho + 1.0);
    c * c * ((u * u + 1.0 + 2.0 * u * rho) + 2.0 * d * a / (1.0 - a * rho)) / (1.0 - a * a)
}

/// Continuum value ζ v0² τ / (k (1 + kτ/ζ)) = 1/2.
const CONTINUUM: f64 = 0.5;

#[test]
fn euler_maruyama_trap_matches_the_discrete_chain() {
    let dt = 0.2; // h = 0.2: the discrete chain is 6.6 % above the continuum value
    let (m, se) = trap_msd(Scheme::EulerMaruyama, dt, 400, 20_000, 1);
    let exact = euler_exact(dt);
    assert!(
        (m - exact).abs() <= 3.0 * se,
        "EM: {m} ± {se} vs exact chain {exact}"
    );
    assert!(
        (m - CONTINUUM).abs() > 10.0 * se,
        "the dt bias must be resolved"
    );
}

#[test]
fn heun_trap_matches_its_chain_and_is_second_order() {
    let dt = 0.2;
    let (m, se) = trap_msd(Scheme::Heun, dt, 400, 20_000, 2);
    let exact = heun_exact(dt);
    assert!(
        (m - exact).abs() <= 3.0 * se,
        "Heun: {m} ± {se} vs exact chain {exact}"
    );
    // Bias against the continuum: smaller than Euler's at equal dt (here 18× at dt = 0.2), and
    // halving dt divides it by 2 (Euler, first order) and by 4 (Heun, second order) once dt is
    // in the asymptotic range.
    for dt in [0.4, 0.2, 0.1, 0.05, 0.025] {
        let (be, bh) = (euler_exact(dt) - CONTINUUM, heun_exact(dt) - CONTINUUM);
        assert!(
            bh.abs() < 0.1 * be.abs(),
            "dt = {dt}: Heun {bh} vs Euler {be}"
        );
    }
    for dt in [0.1, 0.05, 0.025] {
        let ratio_e = (euler_exact(dt) - CONTINUUM) / (euler_exact(dt / 2.0) - CONTINUUM);
        let ratio_h = (heun_exact(dt) - CONTINUUM) / (heun_exact(dt / 2.0) - CONTINUUM);
        assert!(
            (ratio_e - 2.0).abs() < 0.2,
            "Euler is first order: {ratio_e}"
        );
        assert!(
            (ratio_h - 4.0).abs() < 0.2,
            "Heun is second order: {ratio_h}"
        );
    }
}

/// Passive Brownian cells in a trap of stiffness k at temperature T: the Euler–Maruyama chain
/// `x' = (1 − h) x + √(2T dt/ζ) ξ`, `h = k dt/ζ`, has `⟨x²⟩ = 2T dt/(ζ h(2 − h))` per component,
/// so `⟨|r|²⟩ = 2T/(k(1 − h/2))` (continuum 2T/k, equipartition); at h = 0.4 the chain is 25 %
/// above it, resolved here.
#[test]
fn brownian_trap_matches_the_discrete_chain_and_equipartition() {
    let (k, t, dt, cells, steps) = (2.0, 0.03, 0.2, 400, 20_000u64);
    let mut trap = HarmonicTrap::new(cells, k, Vec2::zeros()).unwrap();
    let mut state = State::new(vec![Vec2::zeros(); cells], 5).unwrap();
    let mut integ = Integrator::thermal(1.0, t, dt, 5).unwrap();
    let theta0 = state.orientations.clone();
    let (m, se) = stationary_msd(&mut integ, (&mut trap, &mut state), 200, steps);
    let h = k * dt;
    let exact = 2.0 * t / (k * (1.0 - h / 2.0));
    assert!(
        (m - exact).abs() <= 3.0 * se,
        "{m} ± {se} vs exact chain {exact}"
    );
    assert!(
        (m - 2.0 * t / k).abs() > 10.0 * se,
        "the dt bias must be resolved"
    );
    // No self-propulsion: the orientations never move, the velocity is the drift F/ζ.
    assert_eq!(state.orientations, theta0);
    let mut v = Vec::new();
    integ.velocities(&mut trap, &state, &mut v).unwrap();
    assert!(
        v.iter()
            .zip(&state.positions)
            .all(|(v, r)| (v + r * k).norm() < 1e-12)
    );
    // Refused: a Brownian scheme without a temperature, and T ≤ 0.
    let drive = Drive::new(1.0, 0.0, 1.0).unwrap();
    assert!(Integrator::new(drive, dt, Scheme::Brownian, 1).is_err());
    assert!(Integrator::thermal(1.0, 0.0, dt, 1).is_err());
}
