//! Predictions beside the measurements: the normal modes and moduli from the Hessian of the
//! snapshot at the end of the transient, relaxed at `v0 = 0` (the paper's protocol), and the
//! continuum theory with those moduli.

use std::path::Path;

use swirl_continuum::{
    ActiveNoise, Cutoff, Elastic, mean_square_velocity, velocity_autocorrelation,
    velocity_correlation, velocity_structure,
};
use swirl_dynamics::{Drive, Minimiser, State, minimise, read_checkpoint, write_checkpoint};
use swirl_geometry::{PeriodicBox, QLattice, Vec2};
use swirl_models::{BlockHessian, Potential};
use swirl_modes::{DenseModes, DrivenCovariance, ModePredictor, Moduli, check_minimum, moduli};

use crate::build::{Shape, Window};
use crate::error::SceneError;
use crate::results::{ContinuumMeanSquareVelocity, Observable, PredictedCurve, Prediction};
use crate::results::{Curve, Stationarity};
use crate::schema::Scene;
use crate::timestep::TimeStepCost;

/// The most cells for which the sparse path's exact trace gives the modes' `⟨|v|²⟩`.
const EXACT_TRACE_MAX: usize = 20_000;

/// Where and how the predictions are made.
pub(crate) struct Predictor<'a> {
    pub(crate) scene: &'a Scene,
    /// The relaxed snapshot, kept so that a resumed run predicts from the same one.
    pub(crate) relaxed: &'a Path,
    /// The step at which the transient ends.
    pub(crate) transient: u64,
    /// The box or window, the driven cells and the relaxation's force tolerance.
    pub(crate) shape: Shape,
    pub(crate) lattice: Option<&'a QLattice>,
    pub(crate) modes: ModePredictor,
    /// The time step's trap bound, to which the modes add their own estimate.
    pub(crate) time_step: TimeStepCost,
}

/// A mode prediction per lattice vector, before the shell average.
struct ModesPredicted {
    structure: Vec<f64>,
    eigenvalues: Option<Vec<f64>>,
    mean_square_velocity: Option<f64>,
}

/// What the Hessian of the relaxed snapshot predicts.
#[derive(Default)]
pub(crate) struct Predicted {
    /// Shell-averaged mode `G(q)`.
    pub(crate) structure: Option<Vec<f64>>,
    pub(crate) moduli: Option<Moduli>,
    /// The time step's cost with the modes' estimate (when the dense modes were computed).
    pub(crate) time_step: Option<TimeStepCost>,
    /// Stationarity with the slowest mode's relaxation time (when the dense modes were computed).
    pub(crate) stationarity: Option<Stationarity>,
    /// The mode sum `⟨|v|²⟩` of the chain the run integrates (when the modes were asked for).
    pub(crate) mean_square_velocity: Option<f64>,
}

impl Predictor<'_> {
    /// Whether the scene asks for anything that needs the Hessian.
    pub(crate) fn wanted(&self) -> bool {
        let pr = &self.scene.predictions;
        pr.modes || pr.moduli || pr.continuum
    }

    /// Relaxes the snapshot `state` (at the end of the transient) or reads it back, and computes
    /// the requested predictions from its Hessian.
    pub(crate) fn compute(
        &self,
        potential: &mut dyn Potential,
        state: &State,
    ) -> Result<Predicted, SceneError> {
        let pr = &self.scene.predictions;
        let positions = self.relaxed_snapshot(potential, state)?;
        check_minimum(potential, &positions, 1e-6 + 10.0 * self.shape.tolerance)?;
        let h = potential.hessian(&positions)?;
        let (mut structure, mut time_step, mut stationarity) = (None, None, None);
        let mut mean_square_velocity = None;
        if let (true, Some(lat)) = (pr.modes, self.lattice) {
            let m = match (self.shape.domain, &self.shape.window) {
                (Some(b), _) => self.periodic_modes(&h, lat, &b, &positions)?,
                (None, Some(w)) => self.open_modes(&h, lat, w, &positions)?,
                (None, None) => unreachable!("a lattice needs a box or a window"),
            };
            structure = Some(lat.radial_average(&m.structure));
            mean_square_velocity = m.mean_square_velocity;
            if let Some(eigenvalues) = &m.eigenvalues {
                let drive = *self.modes.drive();
                time_step = Some(self.time_step.clone().with_modes(drive, eigenvalues)?);
                stationarity = slowest_mode_time(eigenvalues, drive.friction())
                    .map(|t| self.scene.stationarity().with_slowest_mode(self.scene, t));
            }
        }
        let fitted = match (pr.moduli || pr.continuum, self.shape.domain) {
            (true, Some(b)) => Some(moduli(&h, &b, &positions, pr.q_fit)?),
            _ => None,
        };
        Ok(Predicted {
            structure,
            moduli: fitted,
            time_step,
            stationarity,
            mean_square_velocity,
        })
    }

    /// The mode `G(q)` per lattice vector of a periodic packing (dense or sparse), with the
    /// spectrum when the dense path computed it, and the mode sum `⟨|v|²⟩`.
    fn periodic_modes(
        &self,
        h: &BlockHessian,
        lat: &QLattice,
        b: &PeriodicBox,
        positions: &[Vec2],
    ) -> Result<ModesPredicted, SceneError> {
        let m = self.modes.structure_and_spectrum(h, lat, b, positions)?;
        let mean_square_velocity = match &m.eigenvalues {
            Some(e) => Some(mode_sum(&self.modes, e)?),
            // The exact sparse trace costs ~N² (3 s at N = 10⁴ on one core): left out above.
            None if positions.len() <= EXACT_TRACE_MAX => Some(self.modes.mean_square_velocity(h)?),
            None => None,
        };
        Ok(ModesPredicted {
            structure: m.structure,
            eigenvalues: m.eigenvalues,
            mean_square_velocity,
        })
    }

    /// The mode `G(q)` of an open sheet over its window (physics §4): the dense modes of the
    /// whole sheet, ring included, with the drive on the cells only (the ring is passive), by
    /// the exact chain the run integrates; `⟨|v|²⟩` over every cell.
    fn open_modes(
        &self,
        h: &BlockHessian,
        lat: &QLattice,
        window: &Window,
        positions: &[Vec2],
    ) -> Result<ModesPredicted, SceneError> {
        let dense = DenseModes::new(h)?;
        let (drive, chain) = (self.modes.drive(), self.modes.chain());
        let cov = DrivenCovariance::new(&dense, drive, chain, self.shape.cells)?;
        Ok(ModesPredicted {
            structure: cov.structure(&window.cells, positions, lat.vectors())?,
            eigenvalues: Some(dense.eigenvalues().to_vec()),
            mean_square_velocity: Some(cov.mean_square_velocity()),
        })
    }

    fn relaxed_snapshot(
        &self,
        potential: &mut dyn Potential,
        state: &State,
    ) -> Result<Vec<Vec2>, SceneError> {
        let (seed, dt) = (self.scene.seed, self.scene.dynamics.dt);
        match read_checkpoint(self.relaxed) {
            Ok((s, s_seed, s_dt)) if s_seed == seed && s_dt == dt && s.len() == state.len() => {
                Ok(s.positions)
            }
            _ if state.step == self.transient => {
                let mut p = state.positions.clone();
                minimise(
                    potential,
                    &mut p,
                    Minimiser::Fire,
                    self.shape.tolerance,
                    2_000_000,
                )
                .map_err(|e| SceneError::Relax {
                    what: "the snapshot for the normal modes",
                    source: e,
                    hint: "",
                })?;
                let snap = State::new(p.clone(), seed)?;
                write_checkpoint(self.relaxed, &snap, seed, dt)?;
                Ok(p)
            }
            _ => Err(SceneError::Resume(format!(
                "{} is missing or foreign, so the resumed run cannot repeat its normal modes; \
                 delete the output directory to start over",
                self.relaxed.display()
            ))),
        }
    }
}

/// `⟨|v|²⟩ = N⁻¹ Σ_ν w(λ_ν)` (length²/time²) over the dense eigenvalues, `w` the predictor's
/// chain (negative rounding-level eigenvalues taken as 0).
fn mode_sum(modes: &ModePredictor, eigenvalues: &[f64]) -> Result<f64, SceneError> {
    let (chain, drive) = (modes.chain(), modes.drive());
    let mut sum = 0.0;
    for &l in eigenvalues {
        sum += chain.velocity_variance(drive, l.max(0.0))?;
    }
    Ok(sum / (eigenvalues.len() / 2) as f64)
}

/// `ζ/λ_min` (time units) over the non-zero eigenvalues (`λ > 10⁻⁹ λ_max`, the dense path's
/// zero-mode threshold: translations and rattlers do not relax), if any.
fn slowest_mode_time(eigenvalues: &[f64], friction: f64) -> Option<f64> {
    let lmax = eigenvalues.iter().copied().fold(0.0, f64::max);
    eigenvalues
        .iter()
        .copied()
        .find(|&l| l > 1e-9 * lmax)
        .map(|l| friction / l)
}

/// The continuum solid with the fitted moduli, with the paper's cut-off and with the mode-count
/// one, when the scene asks for the continuum.
pub(crate) fn continuum(
    scene: &Scene,
    drive: Drive,
    fitted: Option<&Moduli>,
    area_per_cell: f64,
) -> Result<Option<(Elastic, Elastic)>, SceneError> {
    let (Some(m), true) = (fitted, scene.predictions.continuum) else {
        return Ok(None);
    };
    let a = area_per_cell.sqrt();
    let noise = ActiveNoise::try_from(drive)?;
    let e = |cut| Elastic::new(noise, m.bulk.max(0.0), m.shear, a, cut);
    Ok(Some((e(Cutoff::Paper)?, e(Cutoff::ModeCount)?)))
}

/// What a mode prediction predicts, for its legend: the chain and its step.
pub(crate) fn chain_label(chain: swirl_modes::Chain) -> String {
    match chain {
        swirl_modes::Chain::Continuous => "continuous time".into(),
        swirl_modes::Chain::EulerMaruyama { dt } => {
            format!("exact Euler–Maruyama chain, dt = {dt}")
        }
        swirl_modes::Chain::Heun { dt } => format!("exact Heun chain, dt = {dt}"),
    }
}

/// Draws the predictions beside the curves they belong to: the modes' `G(q)` (labelled with the
/// chain they predict), and the continuum's `G(q)`, `C_vv(r)` and `⟨v(t)·v(0)⟩` (paper cut-off,
/// labelled with its moduli). Returns the continuum `⟨|v|²⟩` with both cut-offs.
pub(crate) fn attach(
    curves: &mut [Curve],
    (modes_structure, chain): (Option<&Vec<f64>>, &str),
    continuum: Option<&(Elastic, Elastic)>,
    lattice: Option<&QLattice>,
) -> Result<Option<ContinuumMeanSquareVelocity>, SceneError> {
    let is = |c: &Curve, o: Observable| c.name.observable() == Some(o);
    if let (Some(g), Some(c)) = (
        modes_structure,
        curves
            .iter_mut()
            .find(|c| is(c, Observable::VelocityStructure)),
    ) {
        c.predictions
            .push(PredictedCurve::of(Prediction::Modes, chain, g.clone()));
    }
    let Some((paper, count)) = continuum else {
        return Ok(None);
    };
    for c in curves.iter_mut() {
        let pred: Result<Vec<f64>, _> = if is(c, Observable::VelocityStructure) {
            // Averaged over each shell's vectors, not taken at the shell's mean |q|.
            let lat = lattice.expect("velocity_structure has a lattice");
            let per: Result<Vec<f64>, _> = lat
                .vectors()
                .iter()
                .map(|q| velocity_structure(paper, q.norm()))
                .collect();
            per.map(|p| lat.radial_average(&p))
        } else if is(c, Observable::VelocityCorrelation) {
            c.x.iter()
                .map(|&r| velocity_correlation(paper, r))
                .collect()
        } else if is(c, Observable::VelocityAutocorrelation) {
            c.x.iter()
                .map(|&t| velocity_autocorrelation(paper, t).map(|e| e.value))
                .collect()
        } else {
            continue;
        };
        let inputs = format!(
            "q_m = 2π/a; B = {:.3}, μ = {:.3} from D(q)",
            paper.bulk_modulus(),
            paper.shear_modulus()
        );
        c.predictions
            .push(PredictedCurve::of(Prediction::Continuum, &inputs, pred?));
    }
    Ok(Some(ContinuumMeanSquareVelocity {
        paper_cutoff: mean_square_velocity(paper),
        mode_count_cutoff: mean_square_velocity(count),
    }))
}

/// The moduli `B`, `μ` (force/length, physics §5) of `scene`'s relaxed initial packing at
/// `v0 = 0`, fitted to its `D(q)` over `|q| ≤ predictions.q_fit`, the way a run's `[predictions]
/// moduli` are but without running it. An open sheet has no periodic `D(q)` and is refused.
pub fn packing_moduli(scene: &Scene) -> Result<crate::results::FittedModuli, SceneError> {
    let mut p = crate::build::pack(scene)?;
    let Some(b) = p.domain else {
        return Err(SceneError::Value {
            file: scene.name.clone(),
            key: "model.boundary".into(),
            value: "open".into(),
            allowed: "a periodic packing (the moduli come from its D(q))".into(),
        });
    };
    let tolerance = p.shape().tolerance;
    let potential = p.model.potential();
    check_minimum(potential, &p.positions, 1e-6 + 10.0 * tolerance)?;
    let h = potential.hessian(&p.positions)?;
    Ok(moduli(&h, &b, &p.positions, scene.predictions.q_fit)?.into())
}
