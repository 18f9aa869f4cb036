//! Running a scene: packing, optional predictions, the active run with checkpoints and streamed
//! snapshots, then the analysis of the stream. Outputs are written to temporary names and renamed.

use std::path::{Path, PathBuf};

use serde::Serialize;

use swirl_analysis::{
    Displacements, Relaxation, SpeedDistribution, TimeCorrelation, VelocityAutocorrelation,
    VelocityCorrelation, VelocityStructure, isotropic_wave_vectors, relaxation_time,
};
use swirl_continuum::{
    ActiveNoise, Cutoff, Elastic, mean_square_velocity, velocity_autocorrelation,
    velocity_correlation, velocity_structure,
};
use swirl_dynamics::{
    Drive, Integrator, Minimiser, Scheme, SpvLayout, SpvRecipe, State, minimise, read_checkpoint,
    soft_disk_packing, spv_open_sheet, spv_periodic_packing, write_checkpoint,
};
use swirl_geometry::{Domain, OpenPlane, PeriodicBox, QLattice, Vec2};
use swirl_models::{PaperBoundary, Potential, SoftDisks, Spv};
use swirl_modes::{Chain, ModePredictor, Moduli, Solver, check_minimum, moduli};

use super::{Boundary, FrameStore, IntegratorKind, ModelKind, Scene, SceneError};

/// A measured curve with its standard errors and the predictions drawn beside it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Curve {
    /// File stem and plot title, e.g. `velocity_structure`.
    pub name: String,
    /// Axis labels with units.
    pub x_label: String,
    /// Axis labels with units.
    pub y_label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Measured values.
    pub y: Vec<f64>,
    /// Their standard errors (zero where not estimated).
    pub se: Vec<f64>,
    /// Predictions `(label, values at x)`.
    pub predictions: Vec<(String, Vec<f64>)>,
}

/// Everything a run produced (also written as `results.json`; run times go to `timing.json` so
/// that two runs of one scene give byte-identical result files).
#[derive(Debug, Clone, Serialize)]
pub struct RunResults {
    /// The scene as run.
    pub scene: Scene,
    /// Number of particles (cells, plus boundary particles of an open sheet).
    pub particles: usize,
    /// Self-propulsion speed `v0` used.
    pub speed: f64,
    /// Effective temperature `ζ v0² τ/2`.
    pub effective_temperature: f64,
    /// Max |F| and energy of the initial minimum.
    pub initial_max_force: f64,
    /// Energy of the initial minimum.
    pub initial_energy: f64,
    /// `B`, `μ` and their standard errors, when asked for.
    pub moduli: Option<[f64; 4]>,
    /// Measured `⟨|v|²⟩` over all snapshots.
    pub mean_square_velocity: f64,
    /// Its standard error (block averaging in 20 blocks of snapshots, or fewer if short).
    pub mean_square_velocity_se: f64,
    /// Continuum `⟨|v|²⟩` with the two cut-offs `(2π/a, 2√π/a)`, when asked for.
    pub continuum_mean_square_velocity: Option<[f64; 2]>,
    /// `τ_α` and whether it was reached (`false`: at least this long).
    pub tau_alpha: Option<(f64, bool)>,
    /// Snapshots analysed.
    pub snapshots: u64,
    /// Whether a Hessian was assembled (only when modes or moduli were asked for).
    pub built_hessian: bool,
    /// Flip/rebuild counts of an SPV triangulation.
    pub mesh: Option<[u64; 3]>,
    /// Whether the run resumed from a checkpoint.
    pub resumed_from_step: Option<u64>,
    /// The curves.
    pub curves: Vec<Curve>,
    /// Wall-clock seconds of the stages (kept out of `results.json`).
    #[serde(skip)]
    pub seconds: Vec<(String, f64)>,
}

fn run_err(e: impl std::fmt::Display) -> SceneError {
    SceneError::Run(e.to_string())
}

fn io_err(path: &Path, e: std::io::Error) -> SceneError {
    SceneError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes `bytes` to `path` through a temporary file (fsynced) and a rename, so that a crash
/// never leaves a partial file under the final name.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SceneError> {
    use std::io::Write;
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let mut f = std::fs::File::create(&tmp).map_err(|e| io_err(&tmp, e))?;
    f.write_all(bytes).map_err(|e| io_err(&tmp, e))?;
    f.sync_all().map_err(|e| io_err(&tmp, e))?;
    super::pause::at_write(path);
    std::fs::rename(&tmp, path).map_err(|e| io_err(path, e))
}

enum Model {
    Disks(SoftDisks<PeriodicBox>),
    Spv(Spv),
}

impl Model {
    fn potential(&mut self) -> &mut dyn Potential {
        match self {
            Model::Disks(d) => d,
            Model::Spv(s) => s,
        }
    }
}

struct Packing {
    model: Model,
    domain: Option<PeriodicBox>,
    positions: Vec<Vec2>,
    /// Mean cell radius (length unit of F_s's default q) and area per cell.
    area_per_cell: f64,
    cells: usize,
    /// Force tolerance of the relaxations.
    relax_tolerance: f64,
}

fn pack(scene: &Scene) -> Result<Packing, SceneError> {
    let m = &scene.model;
    // Default: 1e-10 of the force scale (k, or the larger SPV stiffness), above the rounding
    // floor of the forces however stiff the model.
    let scale = match m.kind {
        ModelKind::SoftDisks => m.stiffness.unwrap_or(1.0),
        ModelKind::Spv => m
            .area_stiffness
            .unwrap_or(1.0)
            .max(m.perimeter_stiffness.unwrap_or(1.0))
            .max(1e-300),
    };
    let tol = m.relax_tolerance.unwrap_or(1e-10 * scale);
    let context = |e: swirl_dynamics::Error| {
        SceneError::Run(format!(
            "relaxing the initial packing: {e}{}",
            match m.kind {
                ModelKind::Spv if m.shape_index.unwrap_or(3.6) > 3.81 => {
                    " (p0 > 3.81: the SPV sheet is a fluid, with no rigid minimum to relax into)"
                }
                _ => "",
            }
        ))
    };
    match m.kind {
        ModelKind::SoftDisks => {
            let l = m.box_side.expect("checked");
            let k = m.stiffness.unwrap_or(1.0);
            let p = soft_disk_packing(
                l,
                m.packing_fraction.unwrap_or(1.0),
                m.polydispersity.unwrap_or(0.3),
                k,
                scene.seed,
                tol,
            )
            .map_err(context)?;
            let n = p.radii.len();
            Ok(Packing {
                model: Model::Disks(SoftDisks::new(p.domain, p.radii, k).map_err(run_err)?),
                domain: Some(p.domain),
                positions: p.positions,
                area_per_cell: l * l / n as f64,
                cells: n,
                relax_tolerance: tol,
            })
        }
        ModelKind::Spv => {
            let recipe = SpvRecipe {
                cells: m.cells.expect("checked"),
                shape_index: m.shape_index.unwrap_or(3.6),
                area_spread: m.area_spread.unwrap_or(0.3),
                area_stiffness: m.area_stiffness.unwrap_or(1.0),
                perimeter_stiffness: m.perimeter_stiffness.unwrap_or(1.0),
                layout: SpvLayout::JitteredLattice,
            };
            let boundary = PaperBoundary {
                line_tension: m.line_tension.unwrap_or(0.3),
                bending: m.bending.unwrap_or(0.5),
                ..PaperBoundary::default()
            };
            let p = match m.boundary.unwrap_or(Boundary::Periodic) {
                Boundary::Periodic => spv_periodic_packing(&recipe, scene.seed, tol),
                Boundary::Open => {
                    spv_open_sheet(&recipe, m.boundary_particles, boundary, scene.seed, tol)
                }
            }
            .map_err(context)?;
            let spv = p.potential(boundary).map_err(run_err)?;
            let area = p.cells.target_areas().iter().sum::<f64>() / p.cells.len() as f64;
            Ok(Packing {
                cells: p.cells.len(),
                model: Model::Spv(spv),
                domain: p.domain,
                positions: p.positions,
                area_per_cell: area,
                relax_tolerance: tol,
            })
        }
    }
}

fn time_correlation_curve(name: &str, y_label: &str, c: &TimeCorrelation) -> Curve {
    Curve {
        name: name.to_string(),
        x_label: "t".to_string(),
        y_label: y_label.to_string(),
        x: c.lag.clone(),
        y: c.value.clone(),
        se: c.standard_error.clone(),
        predictions: Vec::new(),
    }
}

/// Runs `scene`, writing into `out` (created if missing): `results.json`, `timing.json`, one CSV
/// per curve, `trajectory.xyz` if asked; working files (checkpoint, snapshot stream) in
/// `out/.work`. If `out/.work` holds a checkpoint of this scene, the run resumes from it and
/// produces the same bits as an uninterrupted one. `progress(done, total)` is called as steps
/// advance.
pub fn run_scene(
    scene: &Scene,
    out: &Path,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<RunResults, SceneError> {
    let mut clock = std::time::Instant::now();
    let mut seconds = Vec::new();
    let mut lap = |name: &str, clock: &mut std::time::Instant| {
        seconds.push((name.to_string(), clock.elapsed().as_secs_f64()));
        *clock = std::time::Instant::now();
    };
    let work = out.join(".work");
    std::fs::create_dir_all(&work).map_err(|e| io_err(&work, e))?;
    let d = &scene.dynamics;
    let o = &scene.observables;
    let pr = &scene.predictions;

    let mut packing = pack(scene)?;
    let n = packing.positions.len();
    let (initial_energy, initial_max_force) = {
        let mut f = vec![Vec2::zeros(); n];
        let e = packing
            .model
            .potential()
            .forces(&packing.positions, &mut f)
            .map_err(run_err)?;
        (e, f.iter().map(|v| v.norm()).fold(0.0, f64::max))
    };
    lap("packing", &mut clock);

    let drive = match (d.speed, d.effective_temperature) {
        (Some(v), _) => Drive::new(d.friction, v, d.persistence_time),
        (None, Some(t)) => Drive::from_effective_temperature(d.friction, t, d.persistence_time),
        _ => unreachable!("checked"),
    }
    .map_err(run_err)?;
    let v0 = drive.speed();
    // The prediction is for the chain the run integrates: the exact Euler–Maruyama chain, or
    // continuous time for Heun (whose bias is O(dt²)).
    let chain = match d.integrator {
        IntegratorKind::EulerMaruyama => Chain::EulerMaruyama { dt: d.dt },
        IntegratorKind::Heun => Chain::Continuous,
    };
    let predictor = ModePredictor::new(drive, chain, Solver::Auto).map_err(run_err)?;

    // Predictions (modes, moduli) come from the Hessian of the snapshot at the end of the
    // transient, relaxed at v0 = 0 (the paper's protocol), and only when asked for.
    let built_hessian = pr.modes || pr.moduli || pr.continuum;
    let lattice = match (&o.velocity_structure, packing.domain) {
        (Some(s), Some(b)) => Some(QLattice::new(&b, s.q_max).map_err(run_err)?),
        _ => None,
    };
    // The run.
    let scheme = match d.integrator {
        IntegratorKind::EulerMaruyama => Scheme::EulerMaruyama,
        IntegratorKind::Heun => Scheme::Heun,
    };
    let mut integ = Integrator::new(drive, d.dt, scheme, scene.seed).map_err(run_err)?;
    let every = (d.snapshot_interval / d.dt).round() as u64;
    let transient = (d.transient / d.dt / every as f64).round() as u64 * every;
    let production = (d.duration / d.dt / every as f64).floor() as u64 * every;
    let total = transient + production;
    let ck_every = {
        let want = d.checkpoint_interval.unwrap_or(d.duration / 10.0);
        ((want / d.dt / every as f64).round() as u64).max(1) * every
    };
    let checkpoint = work.join("checkpoint.bin");
    let stream = work.join("frames.bin");
    let relaxed = work.join("relaxed.bin");
    // The working files belong to one scene: if the directory holds another's (or an edited
    // one's), they are dropped and the run starts over.
    let fingerprint = work.join("scene.json");
    let this = serde_json::to_string(scene).map_err(run_err)?;
    if std::fs::read_to_string(&fingerprint).ok().as_deref() != Some(this.as_str()) {
        for f in [&checkpoint, &stream, &relaxed] {
            let _ = std::fs::remove_file(f);
        }
        write_atomic(&fingerprint, this.as_bytes())?;
    }
    let snapshots_at = |step: u64| step.saturating_sub(transient) / every;
    let (mut state, mut frames, resumed) = match read_checkpoint(&checkpoint) {
        Ok((s, seed, dt))
            if seed == scene.seed && dt == d.dt && s.len() == n && s.step <= total =>
        {
            let keep = snapshots_at(s.step);
            let f = FrameStore::resume(&stream, n, keep)?;
            let step = s.step;
            (s, f, Some(step))
        }
        _ => {
            // A fresh start: no snapshot of an earlier attempt may stand in for this run's.
            let _ = std::fs::remove_file(&relaxed);
            (
                State::new(packing.positions.clone(), scene.seed).map_err(run_err)?,
                FrameStore::create(&stream, n)?,
                None,
            )
        }
    };
    let tolerance = packing.relax_tolerance;
    let (domain, area_per_cell) = (packing.domain, packing.area_per_cell);
    let potential = packing.model.potential();
    integ.check_stability(potential, &state).map_err(run_err)?;
    let mut velocities = Vec::new();
    let tick = (total / 200).max(1);
    let mut predictions: Option<Predicted> = None;
    loop {
        if built_hessian && predictions.is_none() && state.step >= transient {
            predictions = Some(predict(
                potential,
                &state,
                transient,
                &relaxed,
                tolerance,
                scene,
                domain,
                lattice.as_ref(),
                &predictor,
            )?);
            lap("predictions", &mut clock);
        }
        if state.step >= total {
            break;
        }
        integ.step(&mut state, potential).map_err(run_err)?;
        let s = state.step;
        super::pause::at_step(s);
        if s > transient && (s - transient).is_multiple_of(every) {
            integ
                .velocities(potential, &state, &mut velocities)
                .map_err(run_err)?;
            frames.push(s, &state.positions, &velocities)?;
        }
        if s.is_multiple_of(ck_every) && s < total {
            frames.sync()?;
            write_checkpoint(&checkpoint, &state, scene.seed, d.dt).map_err(run_err)?;
            super::pause::at_checkpoint(s);
        }
        if s.is_multiple_of(tick) {
            progress(s, total);
        }
    }
    frames.sync()?;
    progress(total, total);
    let (predicted_g, fitted) = predictions.map_or((None, None), |p| (p.structure, p.moduli));
    let a = area_per_cell.sqrt();
    let continuum = match (&fitted, pr.continuum) {
        (Some(m), true) => {
            let noise = ActiveNoise::try_from(drive).map_err(run_err)?;
            let e = |cut| Elastic::new(noise, m.bulk.max(0.0), m.shear, a, cut).map_err(run_err);
            Some((e(Cutoff::Paper)?, e(Cutoff::ModeCount)?))
        }
        _ => None,
    };

    let mesh = match &packing.model {
        Model::Spv(s) => {
            let m = s.mesh_stats();
            Some([m.repairs, m.flips, m.rebuilds])
        }
        Model::Disks(_) => None,
    };
    lap("run", &mut clock);

    // Analysis of the stream.
    let results = analyse(scene, &packing, &mut frames, out, lattice.as_ref())?;
    let (mut curves, msv, tau_alpha) = results;
    if let (Some(g), Some(c)) = (
        &predicted_g,
        curves.iter_mut().find(|c| c.name == "velocity_structure"),
    ) {
        c.predictions.push(("modes".to_string(), g.clone()));
    }
    let mut continuum_msv = None;
    if let Some((paper, count)) = &continuum {
        continuum_msv = Some([mean_square_velocity(paper), mean_square_velocity(count)]);
        for c in curves.iter_mut() {
            let pred: Result<Vec<f64>, _> = match c.name.as_str() {
                "velocity_structure" => {
                    // Averaged over each shell's vectors, not taken at the shell's mean |q|.
                    let lat = lattice.as_ref().expect("velocity_structure has a lattice");
                    let per: Result<Vec<f64>, _> = lat
                        .vectors()
                        .iter()
                        .map(|q| velocity_structure(paper, q.norm()))
                        .collect();
                    per.map(|p| lat.radial_average(&p))
                }
                "velocity_correlation" => {
                    c.x.iter()
                        .map(|&r| velocity_correlation(paper, r))
                        .collect()
                }
                "velocity_autocorrelation" => {
                    c.x.iter()
                        .map(|&t| velocity_autocorrelation(paper, t).map(|e| e.value))
                        .collect()
                }
                _ => continue,
            };
            c.predictions
                .push(("continuum (q_m = 2π/a)".to_string(), pred.map_err(run_err)?));
        }
    }
    lap("analysis", &mut clock);

    let res = RunResults {
        scene: scene.clone(),
        particles: n,
        speed: v0,
        effective_temperature: drive.effective_temperature(),
        initial_max_force,
        initial_energy,
        moduli: fitted.map(|m| [m.bulk, m.bulk_se, m.shear, m.shear_se]),
        mean_square_velocity: msv.0,
        mean_square_velocity_se: msv.1,
        continuum_mean_square_velocity: continuum_msv,
        tau_alpha,
        snapshots: frames.count(),
        built_hessian,
        mesh,
        resumed_from_step: resumed,
        curves,
        seconds,
    };
    write_outputs(&res, out)?;
    super::pause::at_finish();
    Ok(res)
}

/// What the Hessian of the relaxed snapshot predicts.
struct Predicted {
    structure: Option<Vec<f64>>,
    moduli: Option<Moduli>,
}

/// Relaxes the snapshot at the end of the transient (kept in `relaxed` so that a resumed run
/// uses the same one) and computes the requested predictions from its Hessian.
#[allow(clippy::too_many_arguments)]
fn predict(
    potential: &mut dyn Potential,
    state: &State,
    transient: u64,
    relaxed: &Path,
    tolerance: f64,
    scene: &Scene,
    domain: Option<PeriodicBox>,
    lattice: Option<&QLattice>,
    predictor: &ModePredictor,
) -> Result<Predicted, SceneError> {
    let (pr, d) = (&scene.predictions, &scene.dynamics);
    let positions = match read_checkpoint(relaxed) {
        Ok((s, seed, dt)) if seed == scene.seed && dt == d.dt && s.len() == state.len() => {
            s.positions
        }
        _ if state.step == transient => {
            let mut p = state.positions.clone();
            minimise(potential, &mut p, Minimiser::Fire, tolerance, 2_000_000).map_err(|e| {
                SceneError::Run(format!("relaxing the snapshot for the normal modes: {e}"))
            })?;
            let snap = State::new(p.clone(), scene.seed).map_err(run_err)?;
            write_checkpoint(relaxed, &snap, scene.seed, d.dt).map_err(run_err)?;
            p
        }
        _ => {
            return Err(SceneError::Run(format!(
                "{} is missing or foreign, so the resumed run cannot repeat its normal modes; \
                 delete the output directory to start over",
                relaxed.display()
            )));
        }
    };
    let b = domain.expect("checked: periodic");
    check_minimum(potential, &positions, 1e-6 + 10.0 * tolerance).map_err(run_err)?;
    let h = potential.hessian(&positions).map_err(run_err)?;
    let structure = match (pr.modes, lattice) {
        (true, Some(lat)) => {
            let per_vector = predictor
                .structure(&h, lat, &b, &positions)
                .map_err(run_err)?;
            Some(lat.radial_average(&per_vector))
        }
        _ => None,
    };
    let fitted = if pr.moduli || pr.continuum {
        Some(moduli(&h, &b, &positions, pr.q_fit).map_err(run_err)?)
    } else {
        None
    };
    Ok(Predicted {
        structure,
        moduli: fitted,
    })
}

type Analysis = (Vec<Curve>, (f64, f64), Option<(f64, bool)>);

/// Every requested observable, in one pass over the snapshot stream.
fn analyse(
    scene: &Scene,
    packing: &Packing,
    frames: &mut FrameStore,
    out: &Path,
    lattice: Option<&QLattice>,
) -> Result<Analysis, SceneError> {
    let o = &scene.observables;
    let d = &scene.dynamics;
    let cells = packing.cells;
    let mut g = match (&o.velocity_structure, packing.domain, lattice) {
        (Some(s), Some(b), Some(_)) => Some(VelocityStructure::new(b, s.q_max).map_err(run_err)?),
        _ => None,
    };
    enum Pairs {
        Periodic(VelocityCorrelation<PeriodicBox>),
        Open(VelocityCorrelation<OpenPlane>),
    }
    let mut cvv = match (&o.velocity_correlation, packing.domain) {
        (Some(s), Some(b)) => Some(Pairs::Periodic(
            VelocityCorrelation::new(b, s.r_max, s.bin_width).map_err(run_err)?,
        )),
        (Some(s), None) => Some(Pairs::Open(
            VelocityCorrelation::new(OpenPlane, s.r_max, s.bin_width).map_err(run_err)?,
        )),
        _ => None,
    };
    let mut auto = o
        .velocity_autocorrelation
        .as_ref()
        .map(|_| VelocityAutocorrelation::new());
    let mut disp = (o.self_intermediate_scattering.is_some()
        || o.mean_square_displacement.is_some())
    .then(|| Displacements::new(packing.domain));
    let mut speeds = match &o.speed_distribution {
        Some(h) => Some(SpeedDistribution::new(h.bins, h.s_max).map_err(run_err)?),
        None => None,
    };
    let mut xyz = o.trajectory.as_ref().map(|t| (t.every, String::new()));
    let mut msv_series = Vec::new();
    let mut count = 0u64;
    frames.for_each(|step, pos, vel| {
        // Cells only: the boundary ring of an open sheet is not measured.
        let (p, v) = (&pos[..cells], &vel[..cells]);
        msv_series.push(v.iter().map(|x| x.norm_squared()).sum::<f64>() / cells as f64);
        if let Some(g) = &mut g {
            g.accumulate(p, v).map_err(run_err)?;
        }
        match &mut cvv {
            Some(Pairs::Periodic(c)) => c.accumulate(p, v).map_err(run_err)?,
            Some(Pairs::Open(c)) => c.accumulate(p, v).map_err(run_err)?,
            None => {}
        }
        if let Some(a) = &mut auto {
            a.accumulate(v).map_err(run_err)?;
        }
        if let Some(x) = &mut disp {
            x.accumulate(p).map_err(run_err)?;
        }
        if let Some(h) = &mut speeds {
            h.accumulate(v).map_err(run_err)?;
        }
        if let Some((k, text)) = &mut xyz
            && count.is_multiple_of(*k as u64)
        {
            append_xyz(text, step as f64 * d.dt, pos, vel, packing.domain.as_ref());
        }
        count += 1;
        Ok(())
    })?;
    let t = count as usize;
    let lag_of = |max_lag: Option<f64>| {
        let l = max_lag.unwrap_or(d.duration / 10.0);
        ((l / d.snapshot_interval).round() as usize).clamp(1, t.saturating_sub(1).max(1))
    };
    let mut curves = Vec::new();
    if let (Some(g), Some(s)) = (&g, &o.velocity_structure) {
        let r = g.result(s.blocks).map_err(run_err)?;
        curves.push(Curve {
            name: "velocity_structure".into(),
            x_label: "q".into(),
            y_label: "G(q)".into(),
            x: r.q,
            y: r.mean,
            se: r.standard_error,
            predictions: Vec::new(),
        });
    }
    let blocks_c = o.velocity_correlation.as_ref().map_or(10, |s| s.blocks);
    let radial = match &cvv {
        Some(Pairs::Periodic(c)) => Some(c.result(blocks_c).map_err(run_err)?),
        Some(Pairs::Open(c)) => Some(c.result(blocks_c).map_err(run_err)?),
        None => None,
    };
    if let Some(r) = radial {
        curves.push(Curve {
            name: "velocity_correlation".into(),
            x_label: "r".into(),
            y_label: "C_vv(r)".into(),
            x: r.r,
            y: r.mean,
            se: r.standard_error,
            predictions: Vec::new(),
        });
    }
    if let (Some(a), Some(s)) = (&auto, &o.velocity_autocorrelation) {
        let c = a
            .result(lag_of(s.max_lag), d.snapshot_interval)
            .map_err(run_err)?;
        curves.push(time_correlation_curve(
            "velocity_autocorrelation",
            "<v(t)·v(0)>",
            &c,
        ));
    }
    let mut tau_alpha = None;
    if let Some(x) = &disp {
        if let Some(s) = &o.self_intermediate_scattering {
            let q = s.q.unwrap_or(std::f64::consts::TAU);
            let fs = x
                .self_intermediate_scattering(
                    &isotropic_wave_vectors(q, 8),
                    lag_of(s.max_lag),
                    d.snapshot_interval,
                )
                .map_err(run_err)?;
            tau_alpha = Some(match relaxation_time(&fs) {
                Relaxation::Reached(t) => (t, true),
                Relaxation::AtLeast(t) => (t, false),
            });
            curves.push(time_correlation_curve(
                "self_intermediate_scattering",
                "F_s(q, t)",
                &fs,
            ));
        }
        if let Some(s) = &o.mean_square_displacement {
            let m = x
                .mean_square_displacement(lag_of(s.max_lag), d.snapshot_interval)
                .map_err(run_err)?;
            curves.push(time_correlation_curve(
                "mean_square_displacement",
                "<|Δr|²>",
                &m,
            ));
        }
    }
    if let Some(h) = &speeds {
        let r = h.result().map_err(run_err)?;
        curves.push(Curve {
            name: "speed_distribution".into(),
            x_label: "|v|/sqrt<|v|²>".into(),
            y_label: "density".into(),
            se: vec![0.0; r.s.len()],
            x: r.s,
            y: r.density,
            predictions: Vec::new(),
        });
    }
    if let Some((_, text)) = &xyz {
        write_atomic(&out.join("trajectory.xyz"), text.as_bytes())?;
    }
    let msv =
        swirl_analysis::block_mean_se(&msv_series, 20.min(msv_series.len())).map_err(run_err)?;
    Ok((curves, msv, tau_alpha))
}

/// One extended-XYZ frame (OVITO reads `Lattice`, `Properties` and `pbc`).
fn append_xyz(
    text: &mut String,
    time: f64,
    pos: &[Vec2],
    vel: &[Vec2],
    domain: Option<&PeriodicBox>,
) {
    use std::fmt::Write;
    let _ = writeln!(text, "{}", pos.len());
    match domain {
        Some(b) => {
            let _ = writeln!(
                text,
                "Lattice=\"{} 0 0 0 {} 0 0 0 1\" Properties=species:S:1:pos:R:2:velo:R:2 Time={time} pbc=\"T T F\"",
                b.lx(),
                b.ly()
            );
        }
        None => {
            let _ = writeln!(
                text,
                "Properties=species:S:1:pos:R:2:velo:R:2 Time={time} pbc=\"F F F\""
            );
        }
    }
    for (p, v) in pos.iter().zip(vel) {
        let p = domain.map_or(*p, |b| b.wrap(*p));
        let _ = writeln!(text, "C {:.10} {:.10} {:.10e} {:.10e}", p.x, p.y, v.x, v.y);
    }
}

fn write_outputs(res: &RunResults, out: &Path) -> Result<(), SceneError> {
    let json = serde_json::to_string_pretty(res).map_err(run_err)?;
    write_atomic(&out.join("results.json"), json.as_bytes())?;
    let timing: serde_json::Map<String, serde_json::Value> = res
        .seconds
        .iter()
        .map(|(k, v)| (k.clone(), serde_json::json!(v)))
        .collect();
    write_atomic(
        &out.join("timing.json"),
        serde_json::to_string_pretty(&timing)
            .map_err(run_err)?
            .as_bytes(),
    )?;
    write_curves(&res.curves, out)?;
    Ok(())
}

/// One CSV per curve: `x, y, standard_error, predictions…`, written atomically.
pub(crate) fn write_curves(curves: &[Curve], out: &Path) -> Result<(), SceneError> {
    for c in curves {
        let mut csv = format!("{},{},standard_error", c.x_label, c.y_label);
        for (label, _) in &c.predictions {
            csv.push_str(&format!(",{label}"));
        }
        csv.push('\n');
        for k in 0..c.x.len() {
            csv.push_str(&format!("{:e},{:e},{:e}", c.x[k], c.y[k], c.se[k]));
            for (_, p) in &c.predictions {
                csv.push_str(&format!(",{:e}", p[k]));
            }
            csv.push('\n');
        }
        write_atomic(&out.join(format!("{}.csv", c.name)), csv.as_bytes())?;
    }
    Ok(())
}
