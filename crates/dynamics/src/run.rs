//! The run loop: `n` steps with observers called on their schedule.

use swirl_models::{Potential, Vec2};

use crate::{Error, Integrator, Population, State};

/// What an observer sees of one state: borrowed, never copied.
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    /// Step index.
    pub step: u64,
    /// Time `step · dt`.
    pub time: f64,
    /// Unwrapped positions.
    pub positions: &'a [Vec2],
    /// Velocities `v_i = v0 n_i + F_i/ζ` at this state (length/time); empty unless an observer
    /// due at this step [wants them](Observer::wants_velocities).
    pub velocities: &'a [Vec2],
    /// Orientations `θ_i`.
    pub orientations: &'a [f64],
    /// The cells' ids, tracers and radii when they divide ([`run_population`]); `None` for a
    /// fixed set of cells, whose labels are their identities.
    pub population: Option<&'a Population>,
}

/// Something that looks at the run every `every()` steps.
pub trait Observer {
    /// Observation interval in steps (≥ 1).
    fn every(&self) -> u64;
    /// Looks at a state whose step is a positive multiple of [`Observer::every`].
    fn observe(&mut self, frame: &Frame<'_>) -> Result<(), Error>;
    /// Whether [`Frame::velocities`] must be filled when this observer looks (default: yes). A
    /// checkpoint writer or a progress bar says no, so its steps cost no velocity evaluation.
    fn wants_velocities(&self) -> bool {
        true
    }
}

/// Takes `steps` steps, calling each observer after every step whose index is a multiple of its
/// interval (never at the starting state, so a run resumed from a checkpoint observes no state
/// twice), in the order given. Velocities are computed only at steps where an observer that
/// wants them looks, from the forces the next step needs anyway.
pub fn run(
    integrator: &mut Integrator,
    potential: &mut dyn Potential,
    state: &mut State,
    steps: u64,
    observers: &mut [&mut dyn Observer],
) -> Result<(), Error> {
    check_intervals(observers)?;
    integrator.check_stability(potential, state)?;
    continue_run(integrator, potential, state, steps, observers)
}

fn check_intervals(observers: &[&mut dyn Observer]) -> Result<(), Error> {
    if observers.iter().any(|o| o.every() == 0) {
        return Err(Error::InvalidParameter {
            name: "observer interval",
            value: 0.0,
            expected: "at least 1 step",
        });
    }
    Ok(())
}

/// [`run`] without its stability check: for a run that the caller continues after starting it
/// with [`run`] (or checking it with [`Integrator::check_stability`]) and doing something else
/// in between, such as relaxing a snapshot. The check evaluates the potential, which is not
/// free for a kept mesh; the steps are the same as one [`run`] of all of them.
pub fn continue_run(
    integrator: &mut Integrator,
    potential: &mut dyn Potential,
    state: &mut State,
    steps: u64,
    observers: &mut [&mut dyn Observer],
) -> Result<(), Error> {
    check_intervals(observers)?;
    let stepper = Stepper {
        integrator,
        potential,
        population: None,
    };
    run_loop(stepper, state, steps, observers)
}

/// [`continue_run`] for cells that divide and are extruded: before each step the newborns'
/// phase-in factors are set ([`Population::prepare`]); after each step whose index is a multiple
/// of the rules' interval come the divisions and extrusions ([`Population::attempt`]), and only
/// then the observers, which see the cells as they are after it (with their ids in
/// [`Frame::population`]). The stability of `dt` is the caller's to check, as cells change.
pub fn run_population(
    (integrator, potential): (&mut Integrator, &mut dyn Potential),
    state: &mut State,
    population: &mut Population,
    steps: u64,
    observers: &mut [&mut dyn Observer],
) -> Result<(), Error> {
    check_intervals(observers)?;
    let stepper = Stepper {
        integrator,
        potential,
        population: Some(population),
    };
    run_loop(stepper, state, steps, observers)
}

/// What the run loop steps: the integrator, the potential and, when cells divide, their
/// population.
struct Stepper<'a> {
    integrator: &'a mut Integrator,
    potential: &'a mut dyn Potential,
    population: Option<&'a mut Population>,
}

/// The one run loop.
fn run_loop(
    stepper: Stepper<'_>,
    state: &mut State,
    steps: u64,
    observers: &mut [&mut dyn Observer],
) -> Result<(), Error> {
    let Stepper {
        integrator,
        potential,
        mut population,
    } = stepper;
    let mut velocities = Vec::new();
    for _ in 0..steps {
        if let Some(p) = population.as_deref_mut() {
            p.prepare(state.step, potential)?;
        }
        integrator.step(state, potential)?;
        if let Some(p) = population.as_deref_mut() {
            p.attempt(state, potential, integrator.dt())?;
        }
        let step = state.step;
        let due = |o: &dyn Observer| step.is_multiple_of(o.every());
        if observers.iter().any(|o| due(&**o)) {
            velocities.clear();
            if observers.iter().any(|o| due(&**o) && o.wants_velocities()) {
                if let Some(p) = population.as_deref_mut() {
                    // The phase-in factors of the state observed (after any birth).
                    p.prepare(state.step, potential)?;
                }
                integrator.velocities(potential, state, &mut velocities)?;
            }
            let frame = Frame {
                step: state.step,
                time: state.step as f64 * integrator.dt(),
                positions: &state.positions,
                velocities: &velocities,
                orientations: &state.orientations,
                population: population.as_deref(),
            };
            for o in observers.iter_mut() {
                if state.step.is_multiple_of(o.every()) {
                    o.observe(&frame)?;
                }
            }
        }
    }
    Ok(())
}
