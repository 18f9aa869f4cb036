//! From a scene to the things that run: the model with its relaxed initial packing, the drive,
//! the integrator and the mode predictor.

use swirl_dynamics::{
    Drive, Integrator, Scheme, SpvLayout, SpvRecipe, soft_disk_packing, spv_open_sheet,
    spv_periodic_packing,
};
use swirl_geometry::{PeriodicBox, Vec2};
use swirl_models::{PaperBoundary, Potential, SoftDisks, Spv};
use swirl_modes::{Chain, ModePredictor, Solver};

use super::results::MeshCounts;
use super::{Boundary, IntegratorKind, ModelKind, Scene, SceneError};

/// The potential of a scene.
pub(crate) enum Model {
    Disks(SoftDisks<PeriodicBox>),
    Spv(Spv),
}

impl Model {
    /// The model as a potential.
    pub(crate) fn potential(&mut self) -> &mut dyn Potential {
        match self {
            Model::Disks(d) => d,
            Model::Spv(s) => s,
        }
    }
}

/// The model with its relaxed initial packing.
pub(crate) struct Packing {
    pub(crate) model: Model,
    pub(crate) domain: Option<PeriodicBox>,
    pub(crate) positions: Vec<Vec2>,
    /// Mean cell radius (length unit of F_s's default q) and area per cell.
    pub(crate) area_per_cell: f64,
    pub(crate) cells: usize,
    /// Force tolerance of the relaxations.
    pub(crate) relax_tolerance: f64,
}

/// Builds the model and relaxes its initial packing (the paper's protocol, PHYSICS.md §8).
pub(crate) fn pack(scene: &Scene) -> Result<Packing, SceneError> {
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
        let hint = match m.kind {
            ModelKind::Spv if m.shape_index.unwrap_or(3.6) > 3.81 => {
                " (p0 > 3.81: the SPV sheet is a fluid, with no rigid minimum to relax into)"
            }
            _ => "",
        };
        SceneError::Relax {
            what: "the initial packing",
            source: e,
            hint,
        }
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
                model: Model::Disks(SoftDisks::new(p.domain, p.radii, k)?),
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
            let spv = p.potential(boundary)?;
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

impl Model {
    /// The SPV mesh's counts (none for soft disks).
    pub(crate) fn mesh_counts(&self) -> Option<MeshCounts> {
        match self {
            Model::Spv(s) => {
                let m = s.mesh_stats();
                Some(MeshCounts {
                    repairs: m.repairs,
                    flips: m.flips,
                    rebuilds: m.rebuilds,
                })
            }
            Model::Disks(_) => None,
        }
    }
}

impl Packing {
    /// Energy and max |F| of the initial minimum.
    pub(crate) fn initial_minimum(&mut self) -> Result<(f64, f64), SceneError> {
        let mut f = vec![Vec2::zeros(); self.positions.len()];
        let e = self.model.potential().forces(&self.positions, &mut f)?;
        Ok((e, f.iter().map(|v| v.norm()).fold(0.0, f64::max)))
    }
}

/// The drive of the scene's `[dynamics]`: `v0` given, or from `T_eff`.
pub(crate) fn drive(scene: &Scene) -> Result<Drive, SceneError> {
    let d = &scene.dynamics;
    Ok(match (d.speed, d.effective_temperature) {
        (Some(v), _) => Drive::new(d.friction, v, d.persistence_time)?,
        (None, Some(t)) => Drive::from_effective_temperature(d.friction, t, d.persistence_time)?,
        _ => unreachable!("checked"),
    })
}

/// The integrator of the scene's `[dynamics]`.
pub(crate) fn integrator(scene: &Scene, drive: Drive) -> Result<Integrator, SceneError> {
    let d = &scene.dynamics;
    let scheme = match d.integrator {
        IntegratorKind::EulerMaruyama => Scheme::EulerMaruyama,
        IntegratorKind::Heun => Scheme::Heun,
    };
    Ok(Integrator::new(drive, d.dt, scheme, scene.seed)?)
}

/// The mode predictor for the chain the run integrates: the exact Euler–Maruyama chain, or
/// continuous time for Heun (whose bias is O(dt²)).
pub(crate) fn predictor(scene: &Scene, drive: Drive) -> Result<ModePredictor, SceneError> {
    let d = &scene.dynamics;
    let chain = match d.integrator {
        IntegratorKind::EulerMaruyama => Chain::EulerMaruyama { dt: d.dt },
        IntegratorKind::Heun => Chain::Continuous,
    };
    Ok(ModePredictor::new(drive, chain, Solver::Auto)?)
}
