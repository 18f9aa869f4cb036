//! Energy minimisers: FIRE (default) and steepest descent, stopping on `max_i |F_i|`.

use swirl_models::{Potential, Vec2};

use crate::Error;

/// The minimisation algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Minimiser {
    /// FIRE 2.0 (Guénolé et al. 2020): damped dynamics with unit masses, semi-implicit Euler,
    /// time step between `dt_start` and `10·dt_start`; `dt_start = 0.1 / sqrt(λ_bound)` from the
    /// potential's stiffness bound.
    #[default]
    Fire,
    /// Steepest descent `r ← r + F/λ_bound` (always stable, slow near jamming).
    SteepestDescent,
}

/// What a minimisation reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Minimised {
    /// Final energy.
    pub energy: f64,
    /// Final `max_i |F_i|` (force units).
    pub max_force: f64,
    /// Iterations used (force evaluations).
    pub iterations: u64,
}

fn max_norm(f: &[Vec2]) -> f64 {
    f.iter()
        .map(|v| v.norm_squared())
        .fold(0.0, f64::max)
        .sqrt()
}

/// Minimises the energy of `positions` in place until `max |F| < tolerance`, or returns
/// [`Error::Stalled`] after `max_iterations`.
pub fn minimise(
    potential: &mut dyn Potential,
    positions: &mut [Vec2],
    method: Minimiser,
    tolerance: f64,
    max_iterations: u64,
) -> Result<Minimised, Error> {
    crate::error::positive("tolerance", tolerance)?;
    let mut f = vec![Vec2::zeros(); positions.len()];
    let energy = potential.forces(positions, &mut f)?;
    let lambda = potential.max_stiffness_bound(positions)?.max(1e-300);
    let mut d = Descent {
        potential,
        positions,
        fmax: max_norm(&f),
        f,
        energy,
        iterations: 0,
        tolerance,
        max_iterations,
    };
    match method {
        Minimiser::SteepestDescent => d.steepest(lambda)?,
        Minimiser::Fire => d.fire(lambda)?,
    }
    let (fmax, iterations) = (d.fmax, d.iterations);
    if fmax >= tolerance || !fmax.is_finite() {
        return Err(Error::Stalled {
            max_force: fmax,
            iterations,
            tolerance,
        });
    }
    Ok(Minimised {
        energy: d.energy,
        max_force: fmax,
        iterations,
    })
}

/// A minimisation under way: the positions, their forces, energy and `max |F|`.
struct Descent<'a> {
    potential: &'a mut dyn Potential,
    positions: &'a mut [Vec2],
    f: Vec<Vec2>,
    energy: f64,
    fmax: f64,
    iterations: u64,
    tolerance: f64,
    max_iterations: u64,
}

impl Descent<'_> {
    fn going(&self) -> bool {
        self.fmax >= self.tolerance && self.iterations < self.max_iterations
    }

    /// New forces at the moved positions; one iteration.
    fn evaluate(&mut self) -> Result<(), Error> {
        self.energy = self.potential.forces(self.positions, &mut self.f)?;
        self.fmax = max_norm(&self.f);
        self.iterations += 1;
        Ok(())
    }

    /// `r ← r + F/λ_bound`.
    fn steepest(&mut self, lambda: f64) -> Result<(), Error> {
        let step = 1.0 / lambda;
        while self.going() {
            for (r, fi) in self.positions.iter_mut().zip(&self.f) {
                *r += fi * step;
            }
            self.evaluate()?;
        }
        Ok(())
    }

    /// FIRE 2.0 with `dt_start = 0.1/sqrt(λ_bound)`.
    fn fire(&mut self, lambda: f64) -> Result<(), Error> {
        let (n_min, f_inc, f_dec, alpha0, f_alpha) = (5, 1.1, 0.5, 0.1, 0.99);
        let dt0 = 0.1 / lambda.sqrt();
        let (dt_max, dt_min) = (10.0 * dt0, 0.02 * dt0);
        let (mut dt, mut alpha, mut positive) = (dt0, alpha0, 0u64);
        let mut v = vec![Vec2::zeros(); self.f.len()];
        while self.going() {
            let power: f64 = self.f.iter().zip(&v).map(|(a, b)| a.dot(b)).sum();
            if power > 0.0 {
                positive += 1;
                if positive > n_min {
                    dt = (dt * f_inc).min(dt_max);
                    alpha *= f_alpha;
                }
            } else {
                positive = 0;
                dt = (dt * f_dec).max(dt_min);
                alpha = alpha0;
                // FIRE 2.0: step back half a step and stop.
                for (r, vi) in self.positions.iter_mut().zip(&v) {
                    *r -= vi * (0.5 * dt);
                }
                v.fill(Vec2::zeros());
            }
            for (vi, fi) in v.iter_mut().zip(&self.f) {
                *vi += fi * dt;
            }
            let vnorm = v.iter().map(|x| x.norm_squared()).sum::<f64>().sqrt();
            let fnorm = self.f.iter().map(|x| x.norm_squared()).sum::<f64>().sqrt();
            if fnorm > 0.0 {
                let mix = alpha * vnorm / fnorm;
                for (vi, fi) in v.iter_mut().zip(&self.f) {
                    *vi = *vi * (1.0 - alpha) + fi * mix;
                }
            }
            for (r, vi) in self.positions.iter_mut().zip(&v) {
                *r += vi * dt;
            }
            self.evaluate()?;
        }
        Ok(())
    }
}
