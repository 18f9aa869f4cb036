//! Running a scene: packing, the active run (the loop is `swirl_dynamics::run`; snapshots,
//! checkpoints, progress and the predictions after the transient are its observers), then the
//! analysis of the snapshot stream. Outputs are written to temporary names and renamed.

use std::path::{Path, PathBuf};

use swirl_dynamics::{
    Integrator, Observer, Population, State, continue_run, read_checkpoint,
    read_population_checkpoint, run, run_population,
};
use swirl_geometry::QLattice;
use swirl_models::Potential;

use crate::build;
use crate::error::SceneError;
use crate::frames::FrameStore;
use crate::observe::{Observables, Progress, Recorder, Schedule};
use crate::output::{io_err, write_atomic, write_outputs};
use crate::predict::{self, Predicted, Predictor};
use crate::results::FittedModuli;
use crate::results::{ContinuumMeanSquareVelocity, PopulationReport, RunResults};
use crate::schema::Scene;
use crate::short_lags::ShortLagObserver;
use crate::timestep::TimeStepCost;

/// The working files of a run in `out/.work`: checkpoint, snapshot stream, relaxed snapshot, and
/// the scene they belong to.
struct WorkFiles {
    work: PathBuf,
    checkpoint: PathBuf,
    stream: PathBuf,
    relaxed: PathBuf,
}

impl WorkFiles {
    /// Creates `out/.work`; if it holds another scene's files (or an edited one's), they are
    /// dropped with that run's outputs ([`crate::output::remove_stale_outputs`]) and the run starts over.
    fn open(out: &Path, scene: &Scene) -> Result<Self, SceneError> {
        let work = out.join(".work");
        let earlier = work.join("scene.json").exists();
        std::fs::create_dir_all(&work).map_err(|e| io_err(&work, e))?;
        for d in [out, &work, &out.join("plots")] {
            swirl_io::atomic::remove_orphans(d);
        }
        let files = Self {
            work: work.clone(),
            checkpoint: work.join("checkpoint.bin"),
            stream: work.join("frames.bin"),
            relaxed: work.join("relaxed.bin"),
        };
        let fingerprint = work.join("scene.json");
        let this = serde_json::to_string(scene)?;
        if std::fs::read_to_string(&fingerprint).ok().as_deref() != Some(this.as_str()) {
            for f in [&files.checkpoint, &files.stream, &files.relaxed] {
                let _ = std::fs::remove_file(f);
            }
            crate::short_lags::remove_kept(&work);
            if earlier {
                crate::output::remove_stale_outputs(out)?;
            }
            write_atomic(&fingerprint, this.as_bytes())?;
        }
        Ok(files)
    }

    /// The state to start from: the checkpoint of this scene with the stream cut back to its
    /// snapshots (and the step it resumes from), or a fresh start from the packing (and, for
    /// cells that divide, its cells' population).
    fn start(
        &self,
        scene: &Scene,
        packing: &build::Packing,
        plan: &Schedule,
    ) -> Result<Start, SceneError> {
        let positions = &packing.positions;
        if let Some(fresh) = build::population(scene, packing)? {
            return self.start_dividing(scene, positions, plan, fresh);
        }
        let n = positions.len();
        // Orientations are kept only for a trajectory file (its polarities).
        let angles = scene.observables.trajectory.is_some();
        let mut start = match read_checkpoint(&self.checkpoint) {
            Ok((s, seed, dt))
                if seed == scene.seed
                    && dt == scene.dynamics.dt
                    && s.len() == n
                    && s.step <= plan.total =>
            {
                let f = FrameStore::resume(&self.stream, n, angles, plan.snapshots_at(s.step))?;
                let step = s.step;
                Start::fixed(s, f, Some(step))
            }
            _ => {
                // A fresh start: no snapshot of an earlier attempt may stand in for this run's.
                let _ = std::fs::remove_file(&self.relaxed);
                let s = State::new(positions.to_vec(), scene.seed)?;
                Start::fixed(s, FrameStore::create(&self.stream, n, angles)?, None)
            }
        };
        let at = (packing.cells, packing.domain);
        start.short_lags = ShortLagObserver::of(scene, at, *plan, &self.work)?;
        if let (Some(o), Some(step)) = (&mut start.short_lags, start.resumed) {
            o.resume(step, &start.state.positions)?;
        }
        Ok(start)
    }

    /// [`WorkFiles::start`] for cells that divide: the checkpoint carries the population.
    fn start_dividing(
        &self,
        scene: &Scene,
        positions: &[swirl_geometry::Vec2],
        plan: &Schedule,
        fresh: Population,
    ) -> Result<Start, SceneError> {
        let tracers = fresh.tracer_count();
        let rules = fresh.rules().clone();
        // Orientations are kept only for a trajectory file (its polarities).
        let angles = scene.observables.trajectory.is_some();
        match read_population_checkpoint(&self.checkpoint, rules) {
            Ok((s, p, dt))
                if p.seed() == scene.seed && dt == scene.dynamics.dt && s.step <= plan.total =>
            {
                let keep = plan.snapshots_at(s.step);
                let f = FrameStore::resume_dividing(&self.stream, tracers, angles, keep)?;
                let step = s.step;
                Ok(Start {
                    state: s,
                    frames: f,
                    resumed: Some(step),
                    population: Some(p),
                    // The checker refuses short lags for cells that divide.
                    short_lags: None,
                })
            }
            _ => {
                let s = State::new(positions.to_vec(), scene.seed)?;
                Ok(Start {
                    state: s,
                    frames: FrameStore::create_dividing(&self.stream, tracers, angles)?,
                    resumed: None,
                    population: Some(fresh),
                    short_lags: None,
                })
            }
        }
    }
}

/// Where a run starts: its state, its snapshot stream, the step it resumed from, and the
/// population of cells that divide.
struct Start {
    state: State,
    frames: FrameStore,
    resumed: Option<u64>,
    population: Option<Population>,
    /// `F_s` at lags below the snapshot interval, with the sums kept at the checkpoint.
    short_lags: Option<ShortLagObserver>,
}

impl Start {
    fn fixed(state: State, frames: FrameStore, resumed: Option<u64>) -> Self {
        Self {
            state,
            frames,
            resumed,
            population: None,
            short_lags: None,
        }
    }
}

/// Wall-clock seconds of the stages, for `timing.json`.
struct Stages {
    clock: std::time::Instant,
    seconds: Vec<(String, f64)>,
}

impl Stages {
    fn new() -> Self {
        Self {
            clock: std::time::Instant::now(),
            seconds: Vec::new(),
        }
    }
    fn lap(&mut self, name: &str) {
        self.seconds
            .push((name.to_string(), self.clock.elapsed().as_secs_f64()));
        self.clock = std::time::Instant::now();
    }
}

/// The run loop's error, with an observer's own error taken back out.
fn from_run(e: swirl_dynamics::Error) -> SceneError {
    match e {
        swirl_dynamics::Error::Observer(inner) => match inner.downcast::<SceneError>() {
            Ok(scene) => *scene,
            Err(other) => SceneError::Dynamics(swirl_dynamics::Error::Observer(other)),
        },
        e => SceneError::Dynamics(e),
    }
}

/// What stepping needs besides the potential: the integrator, the working files, the plan.
struct Stepper<'a> {
    scene: &'a Scene,
    integrator: Integrator,
    /// The cells' division and extrusion, when the scene has them.
    population: Option<Population>,
    files: &'a WorkFiles,
    plan: Schedule,
    monitor: &'a mut dyn RunMonitor,
    /// `F_s` at lags below the snapshot interval, when the scene asks for them.
    short_lags: Option<ShortLagObserver>,
}

/// What a running scene tells its caller besides its results: progress, and notes worth saying
/// as soon as they are known (the time step's cost before the run, and again from the modes
/// after the transient; a run found too short for its slowest mode).
pub trait RunMonitor {
    /// `done` of `total` steps.
    fn progress(&mut self, done: u64, total: u64);
    /// A note for the user, one line.
    fn note(&mut self, text: &str);
}

/// A monitor that reports progress through a closure and drops the notes.
struct ProgressOnly<'a>(&'a mut dyn FnMut(u64, u64));

impl RunMonitor for ProgressOnly<'_> {
    fn progress(&mut self, done: u64, total: u64) {
        (self.0)(done, total)
    }
    fn note(&mut self, _: &str) {}
}

impl Stepper<'_> {
    /// Steps `state` to `until`, streaming snapshots (only after the transient) and writing
    /// checkpoints; the time step's stability is checked first only when `check`.
    fn advance(
        &mut self,
        (potential, state): (&mut dyn Potential, &mut State),
        frames: &mut FrameStore,
        until: u64,
        check: bool,
    ) -> Result<(), SceneError> {
        let plan = self.plan;
        let mut recorder = Recorder {
            frames,
            checkpoint: &self.files.checkpoint,
            schedule: plan,
            snapshots: until > plan.transient,
            seed: self.scene.seed,
            dt: self.scene.dynamics.dt,
        };
        let monitor = &mut *self.monitor;
        let mut report = |done, total| monitor.progress(done, total);
        let mut progress = Progress {
            every: (plan.total / 200).max(1),
            total: plan.total,
            report: &mut report,
        };
        let mut pause = crate::pause::step_observer();
        let mut observers: Vec<&mut dyn Observer> = Vec::new();
        if let Some(p) = &mut pause {
            observers.push(p);
        }
        // Before the recorder: its sums are kept before the checkpoint they belong to.
        if let Some(s) = &mut self.short_lags {
            observers.push(s);
        }
        observers.push(&mut recorder);
        observers.push(&mut progress);
        let steps = until.saturating_sub(state.step);
        if let Some(pop) = &mut self.population {
            if check {
                self.integrator
                    .check_stability(potential, state)
                    .map_err(from_run)?;
            }
            let system = (&mut self.integrator, potential);
            return run_population(system, state, pop, steps, &mut observers).map_err(from_run);
        }
        let go = if check { run } else { continue_run };
        go(
            &mut self.integrator,
            potential,
            state,
            steps,
            &mut observers,
        )
        .map_err(from_run)
    }
}

impl Stepper<'_> {
    /// Gives a resumed run's potential the radii its checkpoint's population recorded.
    fn install(
        &self,
        potential: &mut dyn Potential,
        state: &State,
        resumed: Option<u64>,
    ) -> Result<(), SceneError> {
        if let (Some(p), Some(_)) = (&self.population, resumed) {
            p.install(state, potential)?;
        }
        Ok(())
    }

    /// How many tracers lead each snapshot, for cells that divide.
    fn tracers(&self) -> Option<usize> {
        let p = self.population.as_ref()?;
        Some(p.tracer_count())
    }

    /// What division and extrusion did, for cells that divide (`initial` cells at the start).
    fn report(&self, initial: usize, halves: [f64; 2]) -> Option<PopulationReport> {
        let p = self.population.as_ref()?;
        let window = p.rules().every as f64 * self.scene.dynamics.dt;
        Some(PopulationReport::new((initial, p), halves, window))
    }

    /// The transient; the predictions from its last snapshot relaxed (when asked for); the
    /// measured run, its snapshots synced to disk.
    fn simulate(
        &mut self,
        (potential, state): (&mut dyn Potential, &mut State),
        frames: &mut FrameStore,
        predictor: &Predictor<'_>,
        stages: &mut Stages,
    ) -> Result<Predicted, SceneError> {
        let plan = self.plan;
        self.advance((potential, state), frames, plan.transient, true)?;
        let predicted = if predictor.wanted() {
            let p = predictor.compute(potential, state)?;
            stages.lap("predictions");
            p
        } else {
            Predicted::default()
        };
        if let Some(cost) = &predicted.time_step {
            self.monitor.note(&cost.summary());
        }
        // Said before the run when τ alone is too long; here when the slowest mode is.
        if let Some(s) = &predicted.stationarity
            && !s.stationary
            && self.scene.stationarity().stationary
        {
            let reason = s.reason.as_deref().unwrap_or_default();
            self.monitor.note(&format!("warning: {reason}"));
        }
        self.advance((potential, state), frames, plan.total, false)?;
        frames.sync()?;
        self.monitor.progress(plan.total, plan.total);
        stages.lap("run");
        Ok(predicted)
    }
}

/// The time step's cost before anything has run: the trap bound with the stability check's
/// `λ_max` bound at the initial packing.
fn time_step_bound(
    scene: &Scene,
    drive: swirl_dynamics::Drive,
    packing: &mut build::Packing,
) -> Result<TimeStepCost, SceneError> {
    let positions = &packing.positions;
    let lambda_max = packing.model.potential().max_stiffness_bound(positions)?;
    let d = &scene.dynamics;
    TimeStepCost::new(d.integrator, drive, d.dt, lambda_max)
}

/// The q-lattice of `G(q)`, when the scene asks for it: of the periodic box, or of the box that
/// holds an open sheet.
fn lattice_of(scene: &Scene, packing: &build::Packing) -> Result<Option<QLattice>, SceneError> {
    let holding = packing.window.as_ref().map(|w| w.holding);
    Ok(
        match (
            &scene.observables.velocity_structure,
            packing.domain.or(holding),
        ) {
            (Some(s), Some(b)) => Some(QLattice::new(&b, s.q_max)?),
            _ => None,
        },
    )
}

/// The measured curves and the continuum `⟨|v|²⟩`.
type Analysed = (
    crate::observe::Measured,
    Option<ContinuumMeanSquareVelocity>,
);

/// The observables of the snapshot stream (led by the stepper's tracers when cells divide,
/// with its short lags spliced into `F_s`), with the predictions drawn beside them; the
/// continuum `⟨|v|²⟩`.
fn analyse(
    p: &Predictor<'_>,
    (packing, stepper): (&build::Packing, &Stepper<'_>),
    frames: &mut FrameStore,
    out: &Path,
    predicted: &Predicted,
) -> Result<Analysed, SceneError> {
    let (scene, lattice) = (p.scene, p.lattice);
    let drive = build::drive(scene)?;
    let mut sample = packing.sample();
    sample.tracers = stepper.tracers();
    let mut observables = Observables::new(scene, sample, lattice)?;
    observables.feed(frames)?;
    let mut measured = observables.results(out)?;
    if let Some(s) = &stepper.short_lags {
        crate::short_lags::splice(&mut measured, s, scene.dynamics.snapshot_interval)?;
    }
    let area = packing.area_per_cell;
    let continuum = predict::continuum(scene, drive, predicted.moduli.as_ref(), area)?;
    let chain = p.modes.chain();
    let continuum_msv = predict::attach(
        &mut measured.curves,
        (predicted.structure.as_ref(), &predict::chain_label(chain)),
        continuum.as_ref(),
        lattice,
    )?;
    Ok((measured, continuum_msv))
}

/// Runs `scene`, writing into `out` (created if missing): `results.json`, `timing.json`, one CSV
/// per curve, `trajectory.xyz` if asked; working files (checkpoint, snapshot stream) in
/// `out/.work`. If `out/.work` holds a checkpoint of this scene, the run resumes from it and
/// produces the same bits as an uninterrupted one. `progress(done, total)` is called as steps
/// advance; [`run_scene_with`] also passes on the notes.
pub fn run_scene(
    scene: &Scene,
    out: &Path,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<RunResults, SceneError> {
    run_scene_with(scene, out, &mut ProgressOnly(progress))
}

/// The scene's relaxed initial packing, with the energy and max |F| of its minimum.
fn packed(scene: &Scene, stages: &mut Stages) -> Result<(build::Packing, (f64, f64)), SceneError> {
    let mut packing = build::pack(scene)?;
    let minimum = packing.initial_minimum()?;
    stages.lap("packing");
    Ok((packing, minimum))
}

/// [`run_scene`], telling `monitor` its progress and its notes as they are known. A run that
/// fails leaves no working files (a file error keeps them, so that a retry resumes).
pub fn run_scene_with(
    scene: &Scene,
    out: &Path,
    monitor: &mut dyn RunMonitor,
) -> Result<RunResults, SceneError> {
    let r = run_scene_in(scene, out, monitor);
    if let Err(e) = &r {
        crate::output::clean_after_failure(out, e);
    }
    r
}

fn run_scene_in(
    scene: &Scene,
    out: &Path,
    monitor: &mut dyn RunMonitor,
) -> Result<RunResults, SceneError> {
    let mut stages = Stages::new();
    let files = WorkFiles::open(out, scene)?;
    let (mut packing, (initial_energy, initial_max_force)) = packed(scene, &mut stages)?;
    let drive = build::drive(scene)?;
    let trap = time_step_bound(scene, drive, &mut packing)?;
    monitor.note(&trap.summary());
    let lattice = lattice_of(scene, &packing)?;
    let plan = Schedule::new(scene);
    let start = files.start(scene, &packing, &plan)?;
    let (mut state, mut frames, resumed) = (start.state, start.frames, start.resumed);
    let predictor = Predictor {
        scene,
        relaxed: &files.relaxed,
        transient: plan.transient,
        shape: packing.shape(),
        lattice: lattice.as_ref(),
        modes: build::predictor(scene, drive, packing.positions.len())?,
        time_step: trap.clone(),
    };
    let mut stepper = Stepper {
        scene,
        integrator: build::integrator(scene, drive)?,
        population: start.population,
        files: &files,
        plan,
        monitor,
        short_lags: start.short_lags,
    };
    let potential = packing.model.potential();
    stepper.install(potential, &state, resumed)?;
    let predicted = stepper.simulate(
        (potential, &mut state),
        &mut frames,
        &predictor,
        &mut stages,
    )?;
    let (measured, continuum_msv) = analyse(
        &predictor,
        (&packing, &stepper),
        &mut frames,
        out,
        &predicted,
    )?;
    stages.lap("analysis");
    let res = RunResults {
        scene: scene.clone(),
        particles: packing.positions.len(),
        speed: self_propulsion(scene, drive),
        effective_temperature: drive.effective_temperature(),
        initial_max_force,
        initial_energy,
        moduli: predicted.moduli.map(FittedModuli::from),
        mean_square_velocity: measured.mean_square_velocity.0,
        mean_square_velocity_se: measured.mean_square_velocity.1,
        modes_mean_square_velocity: predicted.mean_square_velocity,
        continuum_mean_square_velocity: continuum_msv,
        tau_alpha: measured.tau_alpha,
        snapshots: frames.count(),
        first_snapshot_time: measured.first_time,
        snapshot_interval: scene.dynamics.snapshot_interval,
        stationarity: predicted
            .stationarity
            .unwrap_or_else(|| scene.stationarity()),
        time_step: predicted.time_step.unwrap_or(trap),
        built_hessian: predictor.wanted(),
        mesh: packing.model.mesh_counts(),
        resumed_from_step: resumed,
        population: stepper.report(packing.cells, measured.cells_halves),
        curves: measured.curves,
        seconds: stages.seconds,
    };
    write_outputs(&res, out)?;
    crate::pause::at_finish();
    Ok(res)
}

impl Scene {
    /// Steps of the whole run: the transient rounded and the duration floored to whole snapshot
    /// intervals.
    pub fn steps(&self) -> u64 {
        Schedule::new(self).total
    }
}

/// What a scene's stepping will cost on this machine, measured before it runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepCost {
    /// Steps of the whole run: transient and production, in whole snapshot intervals.
    pub steps: u64,
    /// Wall time per step of a short trial run from the relaxed packing (seconds).
    pub seconds_per_step: f64,
    /// Particles stepped (cells and any ring).
    pub particles: usize,
}

impl StepCost {
    /// `steps × seconds_per_step` (seconds): the stepping alone, without the packing, the
    /// predictions and the analysis.
    pub fn seconds(&self) -> f64 {
        self.steps as f64 * self.seconds_per_step
    }
}

/// Builds `scene`'s packing and times `trial` steps of its integrator from it (nothing is
/// written), to say before a long run what its stepping will cost.
pub fn step_cost(scene: &Scene, trial: u64) -> Result<StepCost, SceneError> {
    let mut packing = build::pack(scene)?;
    let drive = build::drive(scene)?;
    let mut integrator = build::integrator(scene, drive)?;
    let mut state = State::new(packing.positions.clone(), scene.seed)?;
    let potential = packing.model.potential();
    let trial = trial.max(1);
    let t0 = std::time::Instant::now();
    run(&mut integrator, potential, &mut state, trial, &mut []).map_err(from_run)?;
    Ok(StepCost {
        steps: scene.steps(),
        seconds_per_step: t0.elapsed().as_secs_f64() / trial as f64,
        particles: packing.positions.len(),
    })
}

/// The self-propulsion speed `v0` a scene runs at: the drive's, or 0 for a thermal scene (whose
/// `T_eff` is the temperature of its passive Brownian motion).
fn self_propulsion(scene: &Scene, drive: swirl_dynamics::Drive) -> f64 {
    if scene.dynamics.integrator.is_thermal() {
        0.0
    } else {
        drive.speed()
    }
}
