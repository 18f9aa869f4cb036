//! Polar alignment: the velocity alignment of a single cell and the neighbour alignment of a
//! pair against the exact solutions of their angle equations, one step against the equation,
//! and no alignment giving the unaligned bits.

use swirl_dynamics::{Alignment, Drive, Integrator, Scheme, State, run};
use swirl_geometry::PeriodicBox;
use swirl_models::{HarmonicTrap, SoftDisks, Vec2};

/// A drive with no rotational noise to speak of: τ = 1e30 gives √(2dt/τ) ~ 1e-17.
fn quiet(v0: f64) -> Drive {
    Drive::new(1.0, v0, 1e30).unwrap()
}

/// A cell with v0 = 0 in a trap centred at the origin, starting at (1, 0), moves along −x: its
/// velocity points at φ = π for ever, so `dθ/dt = (1/τ_v) sin(π − θ)` has the exact solution
/// `tan((π − θ)/2) = tan((π − θ0)/2) e^{−t/τ_v}`. Euler's error is first order in dt: the model's
/// accuracy, not statistics, so the check is that it halves with dt and is below 2·dt/τ_v.
#[test]
fn a_cell_relaxes_its_angle_towards_its_velocity_as_the_equation_says() {
    let (tv, theta0, t_end): (f64, f64, f64) = (0.5, 0.3, 1.5);
    let pi = std::f64::consts::PI;
    let exact = pi - 2.0 * (((pi - theta0) / 2.0).tan() * (-t_end / tv).exp()).atan();
    let error = |dt: f64| {
        let mut trap = HarmonicTrap::new(1, 0.1, Vec2::zeros()).unwrap();
        let mut s = State::new(vec![Vec2::new(1.0, 0.0)], 1).unwrap();
        s.orientations[0] = theta0;
        let mut i = Integrator::new(quiet(0.0), dt, Scheme::EulerMaruyama, 1)
            .unwrap()
            .with_alignment(Alignment {
                velocity_time: tv,
                neighbour: 0.0,
            })
            .unwrap();
        let steps = (t_end / dt).round() as u64;
        run(&mut i, &mut trap, &mut s, steps, &mut []).unwrap();
        assert!(s.positions[0].y.abs() < 1e-12 && s.positions[0].x > 0.0);
        (s.orientations[0] - exact).abs()
    };
    let (e1, e2) = (error(1e-3), error(5e-4));
    assert!(e1 < 2.0 * 1e-3 / tv, "error {e1:e} at dt = 1e-3");
    assert!(
        (e1 / e2 - 2.0).abs() < 0.1,
        "first order: {e1:e} then {e2:e}"
    );
}

/// Two overlapping disks at rest (v0 = 0) stay in contact while they separate; with `J` their
/// angle difference obeys `dΔ/dt = −2J sin Δ`, `tan(Δ/2) = tan(Δ0/2) e^{−2Jt}`, and the sum of
/// the angles is conserved (exactly, up to rounding, by the Euler update).
#[test]
fn two_aligned_neighbours_turn_towards_each_other() {
    let (j, t_end, dt) = (0.8, 1.0, 1e-4);
    let b = PeriodicBox::square(20.0).unwrap();
    let mut disks = SoftDisks::new(b, vec![1.0, 1.0], 0.2).unwrap();
    let mut s = State::new(vec![Vec2::new(5.0, 5.0), Vec2::new(6.5, 5.0)], 2).unwrap();
    s.orientations = vec![0.2, 1.7];
    let mut i = Integrator::new(quiet(0.0), dt, Scheme::EulerMaruyama, 2)
        .unwrap()
        .with_alignment(Alignment {
            velocity_time: f64::INFINITY,
            neighbour: j,
        })
        .unwrap();
    run(&mut i, &mut disks, &mut s, (t_end / dt) as u64, &mut []).unwrap();
    let d = (s.positions[1] - s.positions[0]).norm();
    assert!(d < 2.0, "still in contact at distance {d}");
    let delta = s.orientations[1] - s.orientations[0];
    let exact = 2.0 * ((1.5_f64 / 2.0).tan() * (-2.0 * j * t_end).exp()).atan();
    assert!((delta - exact).abs() < 2.0 * j * dt, "{delta} vs {exact}");
    assert!((s.orientations[0] + s.orientations[1] - 1.9).abs() < 1e-12);
}

/// One step of an aligned run differs from the unaligned step from the same state by exactly
/// `dt·[(1/τ_v) sin(θ_v − θ) + J Σ sin(θ_j − θ)]`, the noise being the same draw.
#[test]
fn one_step_adds_the_alignment_torque_to_the_same_noise() {
    let p = swirl_dynamics::soft_disk_packing(12.0, 0.9, 0.3, 1.0, 4, 1e-8).unwrap();
    let drive = Drive::new(1.0, 0.3, 2.0).unwrap();
    let (tv, j, dt) = (0.7, 0.4, 0.01);
    let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0).unwrap();
    let mut s0 = State::new(p.positions.clone(), 4).unwrap();
    // Forces at the start, so the expected torque is built independently.
    for _ in 0..5 {
        Integrator::new(drive, dt, Scheme::EulerMaruyama, 4)
            .unwrap()
            .step(&mut s0, &mut disks)
            .unwrap();
    }
    use swirl_models::Potential;
    let mut f = vec![Vec2::zeros(); s0.len()];
    disks.forces(&s0.positions, &mut f).unwrap();
    let contacts = disks.contacts(&s0.positions).unwrap();
    let mut expected = vec![0.0; s0.len()];
    for (k, t) in expected.iter_mut().enumerate() {
        let v = Vec2::new(s0.orientations[k].cos(), s0.orientations[k].sin()) * 0.3 + f[k];
        *t += (v.y.atan2(v.x) - s0.orientations[k]).sin() / tv;
    }
    for [a, b] in contacts {
        let (a, b) = (a as usize, b as usize);
        expected[a] += j * (s0.orientations[b] - s0.orientations[a]).sin();
        expected[b] += j * (s0.orientations[a] - s0.orientations[b]).sin();
    }
    let mut step = |alignment: Alignment| {
        let mut s = s0.clone();
        let mut i = Integrator::new(drive, dt, Scheme::EulerMaruyama, 4)
            .unwrap()
            .with_alignment(alignment)
            .unwrap();
        i.step(&mut s, &mut disks).unwrap();
        s
    };
    let plain = step(Alignment::NONE);
    let aligned = step(Alignment {
        velocity_time: tv,
        neighbour: j,
    });
    for (k, t) in expected.iter().enumerate() {
        let got = aligned.orientations[k] - plain.orientations[k];
        assert!((got - dt * t).abs() < 1e-13, "{k}: {got} vs {}", dt * t);
    }
    // The positions moved with the orientations of the start: the same for both.
    assert_eq!(aligned.positions, plain.positions);
}

/// τ_v = ∞ and J = 0 give the unaligned bits exactly, with either scheme.
#[test]
fn no_alignment_gives_the_unaligned_bits() {
    let p = swirl_dynamics::soft_disk_packing(12.0, 0.9, 0.3, 1.0, 4, 1e-8).unwrap();
    let drive = Drive::new(1.0, 0.3, 2.0).unwrap();
    for scheme in [Scheme::EulerMaruyama, Scheme::Heun] {
        let go = |aligned: bool| {
            let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0).unwrap();
            let mut s = State::new(p.positions.clone(), 4).unwrap();
            let mut i = Integrator::new(drive, 0.01, scheme, 4).unwrap();
            if aligned {
                i = i.with_alignment(Alignment::NONE).unwrap();
            }
            run(&mut i, &mut disks, &mut s, 200, &mut []).unwrap();
            s
        };
        assert_eq!(go(true), go(false));
    }
}

#[test]
fn bad_alignment_is_refused_naming_the_key() {
    let i = || Integrator::new(quiet(1.0), 0.01, Scheme::EulerMaruyama, 1).unwrap();
    let e = i()
        .with_alignment(Alignment {
            velocity_time: 0.0,
            neighbour: 0.0,
        })
        .unwrap_err();
    assert!(e.to_string().contains("velocity_alignment_time"), "{e}");
    let e = i()
        .with_alignment(Alignment {
            velocity_time: f64::INFINITY,
            neighbour: f64::NAN,
        })
        .unwrap_err();
    assert!(e.to_string().contains("neighbour_alignment"), "{e}");
    let thermal = Integrator::thermal(1.0, 0.1, 0.01, 1).unwrap();
    let e = thermal
        .with_alignment(Alignment {
            velocity_time: 1.0,
            neighbour: 0.0,
        })
        .unwrap_err();
    assert!(e.to_string().contains("thermal"), "{e}");
}
