//! Cell division and extrusion at confluence (physics §1): SAMoS's "population density" rules
//! (Matoz-Fernandez et al., Soft Matter 13, 3205 (2017)), with stable cell ids, phase-in of
//! newborn stiffness and tracer cells.
//!
//! Every [`DivisionRules::every`] steps each non-tracer cell divides with probability
//! `P_i = d·every·dt·(1 − z_i/z_max)` (none when `z_i ≥ z_max`), `z_i` its coordination, and then
//! each non-tracer cell (newborns included) is extruded with probability `a·every·dt`. The
//! random numbers of an attempt come from the stream `(seed, Population, step, 0)`, drawn in
//! label order (one uniform per cell for division, one more for a daughter's radius when
//! polydisperse, then one per cell for extrusion), so the stream's state is the step itself: a
//! checkpoint carries the ids, birth steps, tracer flags and radii, never a generator.

use rand::RngExt;
use swirl_models::{Potential, Resizable, Vec2};

use crate::noise::{Purpose, stream};
use crate::{Error, State};

/// The rules of division and extrusion. Rates are per unit time; lengths in units of the
/// mother's radius where said.
#[derive(Debug, Clone, PartialEq)]
pub struct DivisionRules {
    /// Steps between attempts (SAMoS `freq`, default 100).
    pub every: u64,
    /// Division rate `d` (1/time) of a cell with no neighbours.
    pub division_rate: f64,
    /// Extrusion (death) rate `a` (1/time).
    pub death_rate: f64,
    /// Coordination `z_max` at which division stops (SAMoS `rho_max`, default 8).
    pub max_coordination: f64,
    /// Split distance `s` (mother's radii, SAMoS default 0.5): the sisters end `s R` apart.
    pub split_distance: f64,
    /// Split fraction `α` (SAMoS `move_split`, default ½): the daughter goes to `r + α s R n̂`,
    /// the mother to `r − (1 − α) s R n̂`.
    pub split_fraction: f64,
    /// A daughter's radius `r_new` (length); `None`: the mother's.
    pub new_radius: Option<f64>,
    /// Polydispersity `p` of daughters: radius `r_new (1 + p (U − ½))`, `U` uniform in [0, 1).
    pub polydispersity: f64,
    /// Steps over which a newborn's stiffness factor rises from ½ to 1 (0: no phase-in).
    pub phase_in_steps: u64,
    /// Fraction of the initial cells that are tracers: they never divide nor die (default 5 %).
    pub tracer_fraction: f64,
}

impl DivisionRules {
    /// SAMoS's defaults (every 100 steps, `z_max = 8`, `s = 0.5`, `α = ½`, daughters of the
    /// mother's radius) with phase-in over 1000 steps, 5 % tracers, and the given rates.
    pub fn new(division_rate: f64, death_rate: f64) -> Self {
        Self {
            every: 100,
            division_rate,
            death_rate,
            max_coordination: 8.0,
            split_distance: 0.5,
            split_fraction: 0.5,
            new_radius: None,
            polydispersity: 0.0,
            phase_in_steps: 1000,
            tracer_fraction: 0.05,
        }
    }

    /// Checks every rule, and that an attempt's probabilities `d·every·dt` and `a·every·dt` do
    /// not exceed 1 at time step `dt`; the error names the offending key.
    pub fn check(&self, dt: f64) -> Result<(), Error> {
        let bad = |name, value, expected| {
            Err(Error::InvalidParameter {
                name,
                value,
                expected,
            })
        };
        let rate = "finite and non-negative (1/time)";
        if !(self.division_rate.is_finite() && self.division_rate >= 0.0) {
            return bad("division_rate", self.division_rate, rate);
        }
        if !(self.death_rate.is_finite() && self.death_rate >= 0.0) {
            return bad("death_rate", self.death_rate, rate);
        }
        if self.every == 0 {
            return bad("every", 0.0, "at least 1 step between attempts");
        }
        if !(self.max_coordination.is_finite() && self.max_coordination > 0.0) {
            return bad("max_coordination", self.max_coordination, "finite and > 0");
        }
        if !(self.split_distance.is_finite()
            && self.split_distance > 0.0
            && self.split_distance <= 2.0)
        {
            return bad(
                "split_distance",
                self.split_distance,
                "in (0, 2] mother's radii: at 2 the sisters just touch, beyond it the daughter \
                 lands among other cells",
            );
        }
        if !(self.split_fraction.is_finite() && (0.0..=1.0).contains(&self.split_fraction)) {
            return bad("split_fraction", self.split_fraction, "in [0, 1]");
        }
        if let Some(r) = self.new_radius
            && !(r.is_finite() && r > 0.0)
        {
            return bad("new_radius", r, "finite and > 0 (length)");
        }
        if !(self.polydispersity.is_finite() && (0.0..2.0).contains(&self.polydispersity)) {
            return bad("polydispersity", self.polydispersity, "in [0, 2)");
        }
        if !(self.tracer_fraction.is_finite() && (0.0..=1.0).contains(&self.tracer_fraction)) {
            return bad("tracer_fraction", self.tracer_fraction, "in [0, 1]");
        }
        crate::error::positive("dt", dt)?;
        let window = self.every as f64 * dt;
        if self.division_rate * window > 1.0 {
            return bad(
                "division_rate",
                self.division_rate * window,
                "d·every·dt ≤ 1: a probability per attempt (lower division_rate, every or dt)",
            );
        }
        if self.death_rate * window > 1.0 {
            return bad(
                "death_rate",
                self.death_rate * window,
                "a·every·dt ≤ 1: a probability per attempt (lower death_rate, every or dt)",
            );
        }
        Ok(())
    }
}

/// What the attempts so far did, for measured rates: births against the rule's expectation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Ledger {
    /// Attempts made.
    pub attempts: u64,
    /// Cells that were given a chance to divide, summed over attempts.
    pub division_trials: u64,
    /// `Σ P_i` over those chances: the expected number of divisions.
    pub expected_divisions: f64,
    /// `Σ P_i (1 − P_i)`: the variance of the number of divisions.
    pub division_variance: f64,
    /// Divisions that happened.
    pub divisions: u64,
    /// `Σ z_i` over the division chances (for the mean coordination `⟨z⟩`).
    pub coordination_sum: f64,
    /// Cells that were given a chance to be extruded, summed over attempts.
    pub death_trials: u64,
    /// Extrusions that happened.
    pub deaths: u64,
}

/// A population as a checkpoint stores it.
pub(crate) struct PopulationRecord {
    pub(crate) ids: Vec<u64>,
    pub(crate) born: Vec<Option<u64>>,
    pub(crate) tracers: Vec<bool>,
    pub(crate) radii: Vec<f64>,
    pub(crate) next_id: u64,
    pub(crate) ledger: Ledger,
}

/// The cells of a run whose number changes: stable ids, birth steps, tracer flags and radii,
/// in the labels of the [`State`] (label `i` is row `i` of the positions). Two populations are
/// equal when their rules, seed, cells and ledger are (workspaces aside).
#[derive(Debug, Clone)]
pub struct Population {
    rules: DivisionRules,
    seed: u64,
    /// Stable id of each cell (never reused).
    ids: Vec<u64>,
    /// Step at which each cell was last born (a division renews both sisters); `None` for the
    /// cells present at the start, which are mature.
    born: Vec<Option<u64>>,
    tracer: Vec<bool>,
    radii: Vec<f64>,
    next_id: u64,
    ledger: Ledger,
    /// Workspaces.
    coordination: Vec<u32>,
    /// Labels of the cells phasing in, increasing.
    young: Vec<usize>,
    phase: Vec<(usize, f64)>,
}

impl PartialEq for Population {
    fn eq(&self, o: &Self) -> bool {
        self.rules == o.rules
            && self.seed == o.seed
            && self.ids == o.ids
            && self.born == o.born
            && self.tracer == o.tracer
            && self.radii == o.radii
            && self.next_id == o.next_id
            && self.ledger == o.ledger
    }
}

impl Population {
    /// The population of `n` initial cells of radii `radii` (ids `0..n`, all mature), with
    /// `round(f·n)` tracers drawn from the stream `(seed, Tracers, 0, 0)`; the rules are checked
    /// at time step `dt`.
    pub fn new(rules: DivisionRules, radii: Vec<f64>, seed: u64, dt: f64) -> Result<Self, Error> {
        rules.check(dt)?;
        if let Some(&r) = radii.iter().find(|r| !(r.is_finite() && **r > 0.0)) {
            return Err(Error::InvalidParameter {
                name: "radius",
                value: r,
                expected: "finite and positive for every cell (length)",
            });
        }
        if radii.is_empty() {
            return Err(Error::InvalidParameter {
                name: "number of cells",
                value: 0.0,
                expected: "at least 1",
            });
        }
        let n = radii.len();
        let mut tracer = vec![false; n];
        let k = (rules.tracer_fraction * n as f64).round() as usize;
        // A partial Fisher–Yates shuffle: the first k of a uniform permutation.
        let mut order: Vec<usize> = (0..n).collect();
        let mut rng = stream(seed, Purpose::Tracers, 0, 0);
        for j in 0..k.min(n) {
            let pick = j + rng.random_range(0..n - j);
            order.swap(j, pick);
            tracer[order[j]] = true;
        }
        Ok(Self {
            rules,
            seed,
            ids: (0..n as u64).collect(),
            born: vec![None; n],
            tracer,
            radii,
            next_id: n as u64,
            ledger: Ledger::default(),
            coordination: Vec::new(),
            young: Vec::new(),
            phase: Vec::new(),
        })
    }

    /// A population read back from a checkpoint.
    pub(crate) fn restore(
        rules: DivisionRules,
        seed: u64,
        dt: f64,
        r: PopulationRecord,
    ) -> Result<Self, Error> {
        rules.check(dt)?;
        Ok(Self {
            rules,
            seed,
            ids: r.ids,
            born: r.born,
            tracer: r.tracers,
            radii: r.radii,
            next_id: r.next_id,
            ledger: r.ledger,
            coordination: Vec::new(),
            young: Vec::new(),
            phase: Vec::new(),
        })
    }

    /// The seed of the population's streams.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The id the next cell born will get.
    pub fn next_id(&self) -> u64 {
        self.next_id
    }

    /// The rules.
    pub fn rules(&self) -> &DivisionRules {
        &self.rules
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// Whether there are no cells (never, for a population that has run).
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// Stable ids, by label.
    pub fn ids(&self) -> &[u64] {
        &self.ids
    }

    /// Whether each cell is a tracer, by label.
    pub fn tracers(&self) -> &[bool] {
        &self.tracer
    }

    /// How many cells are tracers.
    pub fn tracer_count(&self) -> usize {
        self.tracer.iter().filter(|t| **t).count()
    }

    /// Radii (length), by label.
    pub fn radii(&self) -> &[f64] {
        &self.radii
    }

    /// Birth steps, by label (`None`: present from the start).
    pub fn born(&self) -> &[Option<u64>] {
        &self.born
    }

    /// What the attempts so far did.
    pub fn ledger(&self) -> &Ledger {
        &self.ledger
    }

    /// The phase-in factor `α_i = ½(1 + age/T)` of a cell of age `age` steps, 1 from `T` on.
    pub fn phase_factor(&self, age: u64) -> f64 {
        phase_factor(age, self.rules.phase_in_steps)
    }

    /// Sets the potential's phase-in factors for the step about to be taken from `step` (none
    /// when no cell is younger than the phase-in time). Costs O(young cells): births happen only
    /// at attempts, which list the young cells again.
    pub fn prepare(&mut self, step: u64, potential: &mut dyn Potential) -> Result<(), Error> {
        let target = resizable(potential)?;
        let t = self.rules.phase_in_steps;
        let born = &self.born;
        self.young
            .retain(|&i| born[i].is_some_and(|b| step - b < t));
        self.phase.clear();
        for &i in &self.young {
            let age = step - born[i].expect("young cells were born");
            self.phase.push((i, phase_factor(age, t)));
        }
        target.set_phase_in(&self.phase)?;
        Ok(())
    }

    /// Lists the cells still phasing in at `step` (after the labels changed, or a restart).
    pub(crate) fn list_young(&mut self, step: u64) {
        let t = self.rules.phase_in_steps;
        self.young.clear();
        self.young.extend(
            self.born
                .iter()
                .enumerate()
                .filter(|(_, b)| b.is_some_and(|b| step - b < t))
                .map(|(i, _)| i),
        );
    }

    /// Puts this population's radii into `potential` (a restart), checking the cell counts.
    pub fn install(&self, state: &State, potential: &mut dyn Potential) -> Result<(), Error> {
        crate::error::same_len("population vs state", self.len(), state.len())?;
        resizable(potential)?.set_radii(self.radii.clone())?;
        Ok(())
    }

    /// At a step that is a multiple of [`DivisionRules::every`]: the divisions, then the
    /// extrusions, applied to `state` and `potential` alike. Returns whether the cells changed.
    pub fn attempt(
        &mut self,
        state: &mut State,
        potential: &mut dyn Potential,
        dt: f64,
    ) -> Result<bool, Error> {
        let step = state.step;
        if !step.is_multiple_of(self.rules.every) {
            return Ok(false);
        }
        crate::error::same_len("population vs state", self.len(), state.len())?;
        let target = resizable(potential)?;
        crate::error::same_len("population vs potential", self.len(), target.radii().len())?;
        let mut rng = stream(self.seed, Purpose::Population, step, 0);
        let before = self.ledger;
        self.ledger.attempts += 1;
        if self.rules.division_rate > 0.0 {
            let mut z = std::mem::take(&mut self.coordination);
            target.coordination(&state.positions, &mut z)?;
            self.divisions(state, target, &z, (&mut rng, dt))?;
            self.coordination = z;
        }
        if self.rules.death_rate > 0.0 {
            self.extrusions(state, target, (&mut rng, dt))?;
        }
        self.list_young(step);
        Ok(self.ledger.divisions != before.divisions || self.ledger.deaths != before.deaths)
    }

    fn divisions(
        &mut self,
        state: &mut State,
        target: &mut dyn Resizable,
        z: &[u32],
        (rng, dt): (&mut rand_pcg::Pcg64, f64),
    ) -> Result<(), Error> {
        let r = &self.rules;
        let p_attempt = r.division_rate * r.every as f64 * dt;
        let n0 = self.len();
        for (i, &zi) in z.iter().enumerate().take(n0) {
            if self.tracer[i] {
                continue;
            }
            let p = (p_attempt * (1.0 - zi as f64 / self.rules.max_coordination)).max(0.0);
            let l = &mut self.ledger;
            l.division_trials += 1;
            l.expected_divisions += p;
            l.division_variance += p * (1.0 - p);
            l.coordination_sum += zi as f64;
            if rng.random::<f64>() < p {
                self.divide(i, state, target, rng)?;
            }
        }
        Ok(())
    }

    /// Splits cell `i` along its polarity: the daughter (a new label at the end, a new id) at
    /// `r + α s R n̂` with the mother's orientation, the mother moved to `r − (1 − α) s R n̂`.
    fn divide(
        &mut self,
        i: usize,
        state: &mut State,
        target: &mut dyn Resizable,
        rng: &mut rand_pcg::Pcg64,
    ) -> Result<(), Error> {
        let r = &self.rules;
        let (radius, theta) = (self.radii[i], state.orientations[i]);
        let n = Vec2::new(theta.cos(), theta.sin());
        let split = r.split_distance * radius;
        let mother = state.positions[i];
        let daughter = mother + n * (r.split_fraction * split);
        state.positions[i] = mother - n * ((1.0 - r.split_fraction) * split);
        let new_radius = match r.new_radius {
            None => radius,
            Some(r0) if r.polydispersity == 0.0 => r0,
            Some(r0) => r0 * (1.0 + r.polydispersity * (rng.random::<f64>() - 0.5)),
        };
        target.push_cell(new_radius)?;
        state.positions.push(daughter);
        state.orientations.push(theta);
        self.ids.push(self.next_id);
        self.next_id += 1;
        self.born[i] = Some(state.step);
        self.born.push(Some(state.step));
        self.tracer.push(false);
        self.radii.push(new_radius);
        self.ledger.divisions += 1;
        Ok(())
    }

    fn extrusions(
        &mut self,
        state: &mut State,
        target: &mut dyn Resizable,
        (rng, dt): (&mut rand_pcg::Pcg64, f64),
    ) -> Result<(), Error> {
        let p = self.rules.death_rate * self.rules.every as f64 * dt;
        let mut dead = Vec::new();
        for i in 0..self.len() {
            if self.tracer[i] {
                continue;
            }
            self.ledger.death_trials += 1;
            if rng.random::<f64>() < p {
                dead.push(i);
            }
        }
        if dead.len() == self.len() {
            return Err(Error::InvalidParameter {
                name: "death_rate",
                value: self.rules.death_rate,
                expected: "low enough that some cells survive: every cell was extruded at once",
            });
        }
        for &i in dead.iter().rev() {
            target.remove_cell(i)?;
            state.positions.remove(i);
            state.orientations.remove(i);
            self.ids.remove(i);
            self.born.remove(i);
            self.tracer.remove(i);
            self.radii.remove(i);
        }
        self.ledger.deaths += dead.len() as u64;
        Ok(())
    }
}

/// `½(1 + age/T)` below `T` steps, 1 from then on.
fn phase_factor(age: u64, t: u64) -> f64 {
    if age >= t {
        1.0
    } else {
        0.5 * (1.0 + age as f64 / t as f64)
    }
}

fn resizable(potential: &mut dyn Potential) -> Result<&mut dyn Resizable, Error> {
    potential.resizable().ok_or(Error::InvalidParameter {
        name: "population",
        value: f64::NAN,
        expected: "a model whose cells can divide (soft disks); this one has a fixed set of cells",
    })
}
