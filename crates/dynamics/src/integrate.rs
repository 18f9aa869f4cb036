//! Integrators of the overdamped active Brownian dynamics (physics §1):
//! `ζ dr_i/dt = ζ v0 n_i − ∂V/∂r_i`, `dθ_i = sqrt(2/τ) dW_i`, `n_i = (cos θ_i, sin θ_i)`.
//!
//! The angle update `θ += sqrt(2 dt/τ) ξ`, `ξ ~ N(0, 1)`, is exact for any `dt`; only the
//! positions carry time-step error.

use rand_distr::{Distribution, StandardNormal};
use swirl_models::{Potential, Vec2};

use crate::headings::Headings;
use crate::noise::{CHUNK, Purpose, stream};
use crate::{Drive, Error, State};

/// Time-stepping scheme for the positions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scheme {
    /// First-order Euler–Maruyama, the paper's scheme:
    /// `r_{n+1} = r_n + dt (v0 n(θ_n) + F(r_n)/ζ)`.
    #[default]
    EulerMaruyama,
    /// Stochastic Heun predictor–corrector on the positions (angles still exact):
    /// `r̃ = r_n + dt u_n`, `r_{n+1} = r_n + (dt/2)(u_n + ũ)` with `u = v0 n(θ) + F(r)/ζ`,
    /// `ũ` at `(r̃, θ_{n+1})`. Two force evaluations per step; its stationary bias is `O(dt²)`.
    Heun,
    /// Passive overdamped Brownian motion at temperature `T` ([`Integrator::thermal`]), by
    /// Euler–Maruyama: `r_{n+1} = r_n + dt F(r_n)/ζ + √(2T dt/ζ) ξ_n`, `ξ_n` standard normal
    /// per component (no self-propulsion; the orientations are left as they are).
    Brownian,
}

/// Polar alignment of the orientations (physics §1), added to the angle update by Euler:
/// `θ_i ← θ_i + dt [(1/τ_v) sin(θ_{v_i} − θ_i) + J Σ_{j∈contacts} sin(θ_j − θ_i)] + √(2dt/τ) ξ_i`,
/// with `θ_{v_i}` the direction of the cell's velocity `v_i = v0 n_i + F_i/ζ` at the start of the
/// step (Henkes, Fily & Marchetti, PRE 84, 040301 (2011)) and the contacts those of the
/// potential. With `τ_v = ∞` and `J = 0` nothing is added and the angle update stays exact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Alignment {
    /// Self-alignment time `τ_v` to one's own velocity (time; `f64::INFINITY`: off).
    pub velocity_time: f64,
    /// Neighbour polar alignment strength `J` (1/time; 0: off).
    pub neighbour: f64,
}

impl Alignment {
    /// No alignment.
    pub const NONE: Alignment = Alignment {
        velocity_time: f64::INFINITY,
        neighbour: 0.0,
    };

    /// Whether anything is added to the angle update.
    pub fn is_on(&self) -> bool {
        self.velocity_time.is_finite() || self.neighbour != 0.0
    }
}

/// Fraction of the smallest cell size that one step may move a cell before it is flagged.
pub const MAX_STEP_FRACTION: f64 = 0.5;

/// Advances a [`State`] under a [`Potential`] with a fixed time step.
#[derive(Debug, Clone)]
pub struct Integrator {
    drive: Drive,
    dt: f64,
    scheme: Scheme,
    /// Temperature of the translational noise (energy; 0 unless [`Scheme::Brownian`]).
    temperature: f64,
    seed: u64,
    forces: Vec<Vec2>,
    /// Step index and positions for which `forces` holds F(r) (None: stale). The positions are
    /// compared too, so editing `State::positions` between steps can never reuse stale forces.
    forces_at: Option<u64>,
    forces_positions: Vec<Vec2>,
    predicted: Vec<Vec2>,
    predicted_forces: Vec<Vec2>,
    /// Heun's `u_n = v0 n(θ_n) + F(r_n)/ζ` of every cell, kept from the predictor for the
    /// corrector.
    drift: Vec<Vec2>,
    alignment: Alignment,
    /// `dθ_i/dt` of the alignment at the start of the step (empty when it is off).
    torques: Vec<f64>,
    /// Heun's corrector headings `n(θ_{n+1})`, kept for the next step's predictor, which needs
    /// the same ones; valid at the step and orientations of `headings_at` (None: stale).
    headings: (Vec<f64>, Vec<f64>),
    headings_at: Option<u64>,
    headings_theta: Vec<f64>,
}

impl Integrator {
    /// An integrator with time step `dt > 0` and the random streams of `seed`. The drive's `τ`
    /// must be positive (a [`Drive`] with `τ = 0` is the uncorrelated limit of the mode
    /// predictions, not something to integrate).
    pub fn new(drive: Drive, dt: f64, scheme: Scheme, seed: u64) -> Result<Self, Error> {
        crate::error::positive("dt", dt)?;
        if scheme == Scheme::Brownian {
            return Err(Error::InvalidParameter {
                name: "scheme",
                value: f64::NAN,
                expected: "EulerMaruyama or Heun: Brownian motion is built by Integrator::thermal",
            });
        }
        crate::error::positive("persistence_time", drive.persistence_time())?;
        Ok(Self {
            drive,
            dt,
            scheme,
            temperature: 0.0,
            seed,
            forces: Vec::new(),
            forces_at: None,
            forces_positions: Vec::new(),
            predicted: Vec::new(),
            predicted_forces: Vec::new(),
            drift: Vec::new(),
            alignment: Alignment::NONE,
            torques: Vec::new(),
            headings: (Vec::new(), Vec::new()),
            headings_at: None,
            headings_theta: Vec::new(),
        })
    }

    /// Passive overdamped Brownian motion `ζ ṙ = F + √(2ζT) ξ` at temperature `temperature`
    /// (energy) with friction `friction`, by [`Scheme::Brownian`] with step `dt`: the stationary
    /// state of a harmonic trap of stiffness `k` is `⟨|r|²⟩ = 2T/(k(1 − k dt/(2ζ)))` exactly.
    pub fn thermal(friction: f64, temperature: f64, dt: f64, seed: u64) -> Result<Self, Error> {
        crate::error::positive("temperature", temperature)?;
        let drive = Drive::new(friction, 0.0, 1.0)?;
        let mut i = Self::new(drive, dt, Scheme::EulerMaruyama, seed)?;
        i.scheme = Scheme::Brownian;
        i.temperature = temperature;
        Ok(i)
    }

    /// This integrator with polar alignment of the orientations. `τ_v` must be positive (∞:
    /// off) and `J` finite (0: off, negative anti-aligns); refused for passive Brownian motion,
    /// which has no orientations to align.
    pub fn with_alignment(mut self, alignment: Alignment) -> Result<Self, Error> {
        let Alignment {
            velocity_time,
            neighbour,
        } = alignment;
        if velocity_time.is_nan() || velocity_time <= 0.0 {
            return Err(Error::InvalidParameter {
                name: "velocity_alignment_time",
                value: velocity_time,
                expected: "positive (time), or infinite for none",
            });
        }
        if !neighbour.is_finite() {
            return Err(Error::InvalidParameter {
                name: "neighbour_alignment",
                value: neighbour,
                expected: "finite (1/time), 0 for none",
            });
        }
        if self.scheme == Scheme::Brownian && alignment.is_on() {
            return Err(Error::InvalidParameter {
                name: "alignment",
                value: f64::NAN,
                expected: "an active integrator: thermal Brownian motion has no orientations",
            });
        }
        self.alignment = alignment;
        Ok(self)
    }

    /// The alignment.
    pub fn alignment(&self) -> Alignment {
        self.alignment
    }

    /// The time step.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The drive.
    pub fn drive(&self) -> &Drive {
        &self.drive
    }

    /// The scheme.
    pub fn scheme(&self) -> Scheme {
        self.scheme
    }

    /// Refuses a `dt` at or above the stability bound `2ζ/λ_max` of explicit position updates,
    /// with `λ_max` bounded from the potential's contact network at `state`. Returns the bound.
    pub fn check_stability(
        &self,
        potential: &mut dyn Potential,
        state: &State,
    ) -> Result<f64, Error> {
        let lambda_max = potential.max_stiffness_bound(&state.positions)?;
        let bound = 2.0 * self.drive.friction() / lambda_max;
        if self.dt >= bound {
            return Err(Error::TimeStepTooLarge {
                dt: self.dt,
                bound,
                lambda_max,
            });
        }
        Ok(bound)
    }

    /// Forces `F(r)` at the current state. Computed here for an observer, they are reused by the
    /// next step as long as the positions have not been touched in between.
    pub fn forces(
        &mut self,
        potential: &mut dyn Potential,
        state: &State,
    ) -> Result<&[Vec2], Error> {
        if !self.cached(state) {
            self.compute_forces(potential, state)?;
            self.forces_at = Some(state.step);
            self.forces_positions.clone_from(&state.positions);
        }
        Ok(&self.forces)
    }

    fn cached(&self, state: &State) -> bool {
        self.forces_at == Some(state.step) && self.forces_positions == state.positions
    }

    fn compute_forces(
        &mut self,
        potential: &mut dyn Potential,
        state: &State,
    ) -> Result<(), Error> {
        self.forces.resize(state.len(), Vec2::zeros());
        potential.forces_only(&state.positions, &mut self.forces)?;
        Ok(())
    }

    /// Cell velocities `v_i = v0 n_i + F_i/ζ` at the current state, written into `out`.
    pub fn velocities(
        &mut self,
        potential: &mut dyn Potential,
        state: &State,
        out: &mut Vec<Vec2>,
    ) -> Result<(), Error> {
        let (v0, inv_zeta) = (self.drive.speed(), 1.0 / self.drive.friction());
        let active = potential.active_count();
        let forces = self.forces(potential, state)?;
        out.clear();
        for (c, (fs, ths)) in forces
            .chunks(CHUNK)
            .zip(state.orientations.chunks(CHUNK))
            .enumerate()
        {
            let h = Headings::of(ths);
            out.extend(
                fs.iter()
                    .enumerate()
                    .map(|(k, f)| h.get(k) * speed(c * CHUNK + k, active, v0) + f * inv_zeta),
            );
        }
        Ok(())
    }

    /// Advances `state` by one step.
    pub fn step(&mut self, state: &mut State, potential: &mut dyn Potential) -> Result<(), Error> {
        if potential.len() != state.len() {
            return Err(Error::LengthMismatch {
                what: "state vs potential",
                expected: potential.len(),
                got: state.len(),
            });
        }
        let n = state.len();
        let (v0, inv_zeta, dt) = (self.drive.speed(), 1.0 / self.drive.friction(), self.dt);
        if !self.cached(state) {
            self.compute_forces(potential, state)?;
        }
        let limit = MAX_STEP_FRACTION * potential.smallest_size();
        let active = potential.active_count();
        if self.alignment.is_on() {
            self.align(state, potential)?;
        }
        match self.scheme {
            Scheme::EulerMaruyama => {
                // r_i += (v n(θ_i) + F_i/ζ) dt, then θ_i's update, a chunk of cells at a time
                // (their headings together). Every cell's update is independent: the same bits
                // on any number of threads.
                type Chunk<'a> = (usize, ((&'a mut [Vec2], &'a [Vec2]), &'a mut [f64]));
                let turn = self.turn(state.step);
                let update = |(c, ((rs, fs), ths)): Chunk<'_>| {
                    let h = Headings::of(ths);
                    for (k, (r, f)) in rs.iter_mut().zip(fs).enumerate() {
                        let v = speed(c * CHUNK + k, active, v0);
                        *r += (h.get(k) * v + f * inv_zeta) * dt;
                    }
                    turn.chunk(c, ths);
                };
                if n >= PARALLEL_CELLS {
                    use p3_maybe_rayon::prelude::*;
                    state
                        .positions
                        .par_chunks_mut(CHUNK)
                        .zip(self.forces.par_chunks(CHUNK))
                        .zip(state.orientations.par_chunks_mut(CHUNK))
                        .enumerate()
                        .for_each(update);
                } else {
                    state
                        .positions
                        .chunks_mut(CHUNK)
                        .zip(self.forces.chunks(CHUNK))
                        .zip(state.orientations.chunks_mut(CHUNK))
                        .enumerate()
                        .for_each(update);
                }
            }
            Scheme::Heun => self.heun(state, potential, (active, v0, inv_zeta))?,
            Scheme::Brownian => self.kick(state, inv_zeta),
        }
        state.step += 1;
        self.forces_at = None;
        self.check_step(state, limit)
    }

    /// The stochastic Heun step ([`Scheme::Heun`]) from the forces at the current positions:
    /// the predictor with the headings at `θ_n`, the angle update, the forces at the predicted
    /// positions, then the corrector with the headings at `θ_n` and `θ_{n+1}`.
    fn heun(
        &mut self,
        state: &mut State,
        potential: &mut dyn Potential,
        (active, v0, inv_zeta): (usize, f64, f64),
    ) -> Result<(), Error> {
        let (n, dt) = (state.len(), self.dt);
        // Per chunk: u_n with the headings at θ_n, the predictor r̃ = r_n + dt u_n, then the
        // chunk's angle update (as the Euler–Maruyama step does).
        let (mut drift, mut predicted) = (
            std::mem::take(&mut self.drift),
            std::mem::take(&mut self.predicted),
        );
        drift.resize(n, Vec2::zeros());
        predicted.resize(n, Vec2::zeros());
        let turn = self.turn(state.step);
        let kept =
            self.headings_at == Some(state.step) && self.headings_theta == state.orientations;
        let (cos, sin) = &self.headings;
        for (c, (((us, ps), (rs, fs)), ths)) in drift
            .chunks_mut(CHUNK)
            .zip(predicted.chunks_mut(CHUNK))
            .zip(state.positions.chunks(CHUNK).zip(self.forces.chunks(CHUNK)))
            .zip(state.orientations.chunks_mut(CHUNK))
            .enumerate()
        {
            let h = if kept {
                let at = c * CHUNK..c * CHUNK + ths.len();
                Headings::copied(&cos[at.clone()], &sin[at])
            } else {
                Headings::of(ths)
            };
            for (k, ((u, p), (r, f))) in us
                .iter_mut()
                .zip(ps.iter_mut())
                .zip(rs.iter().zip(fs))
                .enumerate()
            {
                *u = h.get(k) * speed(c * CHUNK + k, active, v0) + f * inv_zeta;
                *p = r + *u * dt;
            }
            turn.chunk(c, ths);
        }
        (self.drift, self.predicted) = (drift, predicted);
        self.predicted_forces.resize(n, Vec2::zeros());
        potential.forces_only(&self.predicted, &mut self.predicted_forces)?;
        let half = 0.5 * dt;
        let (cos, sin) = &mut self.headings;
        cos.resize(n, 0.0);
        sin.resize(n, 0.0);
        for (c, ((rs, (u0s, fs)), (ths, (cs, ss)))) in state
            .positions
            .chunks_mut(CHUNK)
            .zip(
                self.drift
                    .chunks(CHUNK)
                    .zip(self.predicted_forces.chunks(CHUNK)),
            )
            .zip(
                state
                    .orientations
                    .chunks(CHUNK)
                    .zip(cos.chunks_mut(CHUNK).zip(sin.chunks_mut(CHUNK))),
            )
            .enumerate()
        {
            let h1 = Headings::of(ths);
            for (k, ((r, u0), f)) in rs.iter_mut().zip(u0s).zip(fs).enumerate() {
                let u1 = h1.get(k) * speed(c * CHUNK + k, active, v0) + f * inv_zeta;
                *r += (u0 + u1) * half;
            }
            h1.keep(cs, ss);
        }
        // The next step starts from θ_{n+1}: its predictor's headings are these.
        self.headings_at = Some(state.step + 1);
        self.headings_theta.clone_from(&state.orientations);
        Ok(())
    }

    /// The Brownian update: drift `dt F/ζ` plus `√(2T dt/ζ) ξ`, two normals (x, y) per cell
    /// from one stream per chunk of [`CHUNK`] cells (the same bits on any thread count).
    fn kick(&self, state: &mut State, inv_zeta: f64) {
        let (dt, seed, step) = (self.dt, self.seed, state.step);
        let amplitude = (2.0 * self.temperature * dt * inv_zeta).sqrt();
        let forces = &self.forces;
        let push = |(c, chunk): (usize, &mut [Vec2])| {
            let mut rng = stream(seed, Purpose::Translation, step, c as u64);
            for (k, r) in chunk.iter_mut().enumerate() {
                let (x, y): (f64, f64) = (
                    StandardNormal.sample(&mut rng),
                    StandardNormal.sample(&mut rng),
                );
                *r += forces[c * CHUNK + k] * (inv_zeta * dt) + Vec2::new(x, y) * amplitude;
            }
        };
        if state.positions.len() >= PARALLEL_CELLS {
            use p3_maybe_rayon::prelude::*;
            state
                .positions
                .par_chunks_mut(CHUNK)
                .enumerate()
                .for_each(push);
        } else {
            state.positions.chunks_mut(CHUNK).enumerate().for_each(push);
        }
    }

    /// The alignment's `dθ_i/dt` at the start of the step, from the forces there (into
    /// `torques`): `sin(θ_v − θ) = (n × v)/|v|`, zero for a cell at rest.
    fn align(&mut self, state: &State, potential: &mut dyn Potential) -> Result<(), Error> {
        let Alignment {
            velocity_time,
            neighbour,
        } = self.alignment;
        let (v0, inv_zeta) = (self.drive.speed(), 1.0 / self.drive.friction());
        let active = potential.active_count();
        self.torques.clear();
        self.torques.resize(state.len(), 0.0);
        if velocity_time.is_finite() {
            let rate = 1.0 / velocity_time;
            for (i, (t, (f, &th))) in self
                .torques
                .iter_mut()
                .zip(self.forces.iter().zip(&state.orientations))
                .enumerate()
            {
                let (sin, cos) = crate::trig::sin_cos(th);
                let n = Vec2::new(cos, sin);
                let v = n * speed(i, active, v0) + f * inv_zeta;
                let norm = v.norm();
                if norm > 0.0 {
                    *t += rate * (n.x * v.y - n.y * v.x) / norm;
                }
            }
        }
        if neighbour != 0.0 {
            for [i, j] in potential.contacts(&state.positions)? {
                let (i, j) = (i as usize, j as usize);
                let s = (state.orientations[j] - state.orientations[i]).sin();
                self.torques[i] += neighbour * s;
                self.torques[j] -= neighbour * s;
            }
        }
        Ok(())
    }

    /// The angle update of step `step` ([`Turn`]).
    fn turn(&self, step: u64) -> Turn<'_> {
        Turn {
            seed: self.seed,
            step,
            dt: self.dt,
            amplitude: (2.0 * self.dt / self.drive.persistence_time()).sqrt(),
            torques: self.alignment.is_on().then_some(&self.torques[..]),
        }
    }

    /// Non-finite positions, or a displacement beyond `limit` in one step, are errors.
    fn check_step(&self, state: &State, limit: f64) -> Result<(), Error> {
        let (v0, dt) = (self.drive.speed(), self.dt);
        // The common case first, in loops without an early exit (they vectorise): every
        // position finite and the largest force within the limit; the cell at fault is looked
        // for only when one is not.
        let (finite, largest) = finite_and_largest(&state.positions, &self.forces);
        let inv_zeta = 1.0 / self.drive.friction();
        if finite && !(limit.is_finite() && dt * (v0 + largest.sqrt() * inv_zeta) > limit) {
            return Ok(());
        }
        for (i, r) in state.positions.iter().enumerate() {
            if !(r.x.is_finite() && r.y.is_finite()) {
                return Err(Error::Unstable {
                    step: state.step,
                    cell: i,
                    what: format!("reached a non-finite position ({}, {})", r.x, r.y),
                    dt,
                });
            }
        }
        if limit.is_finite() {
            // |Δr| ≤ dt (v0 + |F|/ζ) for Euler; checked on the forces that drove the step.
            let inv_zeta = 1.0 / self.drive.friction();
            for (i, f) in self.forces.iter().enumerate() {
                let moved = dt * (v0 + f.norm() * inv_zeta);
                if moved > limit {
                    return Err(Error::Unstable {
                        step: state.step,
                        cell: i,
                        what: format!(
                            "moved {moved:.3e} in one step, more than {MAX_STEP_FRACTION} of the smallest cell size"
                        ),
                        dt,
                    });
                }
            }
        }
        Ok(())
    }
}

/// Whether every position is finite, and the largest `|F_i|²`, each in a pass without an early
/// exit; in chunks on rayon's threads from [`PARALLEL_CELLS`] cells (AND and max are exact:
/// the same answer on any number of threads).
fn finite_and_largest(positions: &[Vec2], forces: &[Vec2]) -> (bool, f64) {
    const PART: usize = 4096;
    let part = |(rs, fs): (&[Vec2], &[Vec2])| {
        let finite = rs
            .iter()
            .fold(true, |ok, r| ok & (r.x.is_finite() & r.y.is_finite()));
        let largest = fs.iter().fold(0.0_f64, |m, f| m.max(f.x * f.x + f.y * f.y));
        (finite, largest)
    };
    if positions.len() < PARALLEL_CELLS {
        return part((positions, forces));
    }
    use p3_maybe_rayon::prelude::*;
    let parts: Vec<(bool, f64)> = positions
        .par_chunks(PART)
        .zip(forces.par_chunks(PART))
        .map(part)
        .collect();
    parts
        .into_iter()
        .fold((true, 0.0), |(ok, m), (f, l)| (ok & f, m.max(l)))
}

/// The exact angle update of one step, `θ_i += dt·dθ_i/dt|_align + √(2dt/τ) ξ_i`, chunk by
/// chunk: chunk `c` (cells `CHUNK·c …`) draws its normals from its own stream, so chunks can
/// turn in any order or in parallel with the same bits. Passive particles turn too, so every
/// cell's stream is the same whatever the model; the alignment's term comes first, when it is on.
struct Turn<'a> {
    seed: u64,
    step: u64,
    dt: f64,
    /// `√(2dt/τ)`.
    amplitude: f64,
    /// The alignment's `dθ_i/dt` when it is on.
    torques: Option<&'a [f64]>,
}

impl Turn<'_> {
    /// Turns the angles of chunk `c`.
    #[inline]
    fn chunk(&self, c: usize, chunk: &mut [f64]) {
        let mut rng = stream(self.seed, Purpose::Rotation, self.step, c as u64);
        for (k, th) in chunk.iter_mut().enumerate() {
            let xi: f64 = StandardNormal.sample(&mut rng);
            if let Some(t) = self.torques {
                *th += self.dt * t[c * CHUNK + k];
            }
            *th += self.amplitude * xi;
        }
    }
}

/// Cells from which the Euler–Maruyama update and the angle update run in parallel (rayon); the
/// work per cell is independent, so the bits never depend on the thread count.
pub const PARALLEL_CELLS: usize = 20_000;

/// Self-propulsion speed of particle `i`: `v0` for the first `active` particles (cells), 0 for
/// the passive rest (the boundary ring of an open SPV sheet).
#[inline]
fn speed(i: usize, active: usize, v0: f64) -> f64 {
    if i < active { v0 } else { 0.0 }
}
