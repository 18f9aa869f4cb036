//! The self-propulsion of one step for a handful of cells up to a few chunks of them: each
//! active cell moves by `v0 dt n(θ)` (Euler–Maruyama) or `v0 (dt/2)(n(θ_n) + n(θ_{n+1}))`
//! (Heun), with `n(θ) = (cos θ, sin θ)` from the platform's `sin_cos` to rounding, and a
//! passive cell (an open sheet's ring) not at all, wherever the chunk boundaries fall.

use swirl_dynamics::{Drive, Integrator, Scheme, State};
use swirl_models::{BlockHessian, Error, Free, Potential, Vec2};

/// Free cells of which only the first `active` propel themselves.
struct PartlyActive {
    free: Free,
    active: usize,
}

impl Potential for PartlyActive {
    fn len(&self) -> usize {
        self.free.len()
    }
    fn energy(&mut self, positions: &[Vec2]) -> Result<f64, Error> {
        self.free.energy(positions)
    }
    fn forces(&mut self, positions: &[Vec2], forces: &mut [Vec2]) -> Result<f64, Error> {
        self.free.forces(positions, forces)
    }
    fn hessian(&mut self, positions: &[Vec2]) -> Result<BlockHessian, Error> {
        self.free.hessian(positions)
    }
    fn contacts(&mut self, positions: &[Vec2]) -> Result<Vec<[u32; 2]>, Error> {
        self.free.contacts(positions)
    }
    fn max_stiffness_bound(&mut self, positions: &[Vec2]) -> Result<f64, Error> {
        self.free.max_stiffness_bound(positions)
    }
    fn active_count(&self) -> usize {
        self.active
    }
    fn smallest_size(&self) -> f64 {
        f64::INFINITY
    }
}

#[test]
fn every_active_cell_moves_by_its_heading_and_no_passive_one_moves() {
    let (v0, dt) = (0.7, 0.01);
    let drive = Drive::new(1.0, v0, 3.0).unwrap();
    for (n, active) in [
        (1, 1),
        (2, 1),
        (3, 3),
        (255, 200),
        (256, 256),
        (257, 256),
        (600, 300),
    ] {
        for scheme in [Scheme::EulerMaruyama, Scheme::Heun] {
            let mut cells = PartlyActive {
                free: Free::new(n).unwrap(),
                active,
            };
            let start: Vec<Vec2> = (0..n)
                .map(|i| Vec2::new(i as f64, 0.5 * i as f64))
                .collect();
            let mut state = State::new(start.clone(), 5).unwrap();
            // Headings far from the origin too (a long run's random walk).
            for (i, th) in state.orientations.iter_mut().enumerate() {
                *th += 37.0 * (i % 7) as f64 - 100.0;
            }
            let theta0 = state.orientations.clone();
            let mut integ = Integrator::new(drive, dt, scheme, 5).unwrap();
            integ.step(&mut state, &mut cells).unwrap();
            for i in 0..n {
                let moved = state.positions[i] - start[i];
                if i >= active {
                    assert_eq!(moved, Vec2::zeros(), "passive cell {i} of {n} ({scheme:?})");
                    continue;
                }
                let heading = |t: f64| Vec2::new(t.cos(), t.sin());
                let want = match scheme {
                    Scheme::Heun => {
                        (heading(theta0[i]) + heading(state.orientations[i])) * (0.5 * v0 * dt)
                    }
                    _ => heading(theta0[i]) * (v0 * dt),
                };
                // Rounding only: the headings within 1 ulp of the platform's, and r + Δr − r
                // within a few ulp of |r|.
                let rounding = 4.0 * f64::EPSILON * (start[i].norm() + 1.0);
                assert!(
                    (moved - want).norm() <= rounding,
                    "cell {i} of {n} ({scheme:?}): moved {moved:?}, want {want:?}"
                );
            }
        }
    }
}

/// Heun keeps its corrector's headings `n(θ_{n+1})` for the next step's predictor: a second
/// step of one integrator gives the bits of a fresh integrator (same seed) taking that step
/// from the same state, also when the orientations were edited in between (the kept headings
/// are then not used: with them the edited cell would move along its old heading).
#[test]
fn heun_reuses_its_headings_only_for_the_orientations_they_belong_to() {
    let drive = Drive::new(1.0, 0.7, 3.0).unwrap();
    let n = 300;
    for edit in [false, true] {
        let mut cells = Free::new(n).unwrap();
        let start: Vec<Vec2> = (0..n).map(|i| Vec2::new(i as f64, 0.0)).collect();
        let mut state = State::new(start, 9).unwrap();
        let mut integ = Integrator::new(drive, 0.01, Scheme::Heun, 9).unwrap();
        integ.step(&mut state, &mut cells).unwrap();
        if edit {
            state.orientations[7] += 1.5;
            state.orientations[299] -= 0.5;
        }
        let mut fresh_state = state.clone();
        let mut fresh = Integrator::new(drive, 0.01, Scheme::Heun, 9).unwrap();
        integ.step(&mut state, &mut cells).unwrap();
        fresh.step(&mut fresh_state, &mut cells).unwrap();
        for (a, b) in state.positions.iter().zip(&fresh_state.positions) {
            assert_eq!(
                (a.x.to_bits(), a.y.to_bits()),
                (b.x.to_bits(), b.y.to_bits())
            );
        }
        assert_eq!(state.orientations, fresh_state.orientations);
    }
}
