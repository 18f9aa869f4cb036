//! From a scene to the things that run: the model with its relaxed initial packing, the drive,
//! the integrator and the mode predictor.

use swirl_dynamics::{
    Drive, Integrator, Scheme, SoftDiskRecipe, SpvLayout, SpvRecipe, spv_open_sheet,
    spv_periodic_packing,
};
use swirl_geometry::{PeriodicBox, Vec2};
use swirl_models::{PairLaw, PaperBoundary, Potential, SoftDisks, Spv};
use swirl_modes::{Chain, ModePredictor, Solver};

use crate::error::SceneError;
use crate::results::MeshCounts;
use crate::schema::{self, SoftDiskModel, SpvBoundary, SpvModel};
use crate::schema::{IntegratorKind, Scene};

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
    /// The Fourier window of an open sheet whose `G(q)` is asked for.
    pub(crate) window: Option<Window>,
}

/// Builds the model and relaxes its initial packing (the paper's protocol, physics §8).
pub(crate) fn pack(scene: &Scene) -> Result<Packing, SceneError> {
    let tol = scene.model.relax_tolerance();
    let mut p = match &scene.model {
        schema::Model::SoftDisks(m) => pack_soft_disks(m, scene.seed, tol),
        schema::Model::Spv(m) => pack_spv(m, scene.seed, tol),
    }?;
    p.window = p.fourier_window(scene)?;
    Ok(p)
}

fn relaxing_failed(hint: &'static str) -> impl Fn(swirl_dynamics::Error) -> SceneError {
    move |e| SceneError::Relax {
        what: "the initial packing",
        source: e,
        hint,
    }
}

fn pack_soft_disks(m: &SoftDiskModel, seed: u64, tol: f64) -> Result<Packing, SceneError> {
    let ([lx, ly], k) = (m.sides(), m.stiffness);
    let recipe = SoftDiskRecipe {
        sides: [lx, ly],
        packing_fraction: m.packing_fraction,
        polydispersity: m.polydispersity,
        mean_radius: m.mean_radius(),
        stiffness: k,
        law: m.law(),
    };
    let p = recipe.pack(seed, tol).map_err(relaxing_failed(""))?;
    let n = p.radii.len();
    let disks = match m.law() {
        PairLaw::Harmonic => SoftDisks::new(p.domain, p.radii, k)?,
        PairLaw::Attractive { epsilon } => SoftDisks::attractive(p.domain, p.radii, k, epsilon)?,
    };
    Ok(Packing {
        model: Model::Disks(disks),
        domain: Some(p.domain),
        positions: p.positions,
        area_per_cell: lx * ly / n as f64,
        cells: n,
        relax_tolerance: tol,
        window: None,
    })
}

fn pack_spv(m: &SpvModel, seed: u64, tol: f64) -> Result<Packing, SceneError> {
    let recipe = SpvRecipe {
        cells: m.cells,
        shape_index: m.shape_index,
        area_spread: m.area_spread,
        area_stiffness: m.area_stiffness,
        perimeter_stiffness: m.perimeter_stiffness,
        layout: SpvLayout::JitteredLattice,
        mean_radius: m.radius.unwrap_or(1.0),
        aspect: m.box_aspect.unwrap_or(1.0),
    };
    let hint = if m.shape_index > 3.81 {
        " (p0 > 3.81: the SPV sheet is a fluid, with no rigid minimum to relax into)"
    } else {
        ""
    };
    let (p, boundary) = match &m.boundary {
        SpvBoundary::Periodic => {
            let boundary = PaperBoundary::default();
            (spv_periodic_packing(&recipe, seed, tol), boundary)
        }
        SpvBoundary::Open(sheet) => {
            let boundary = PaperBoundary {
                line_tension: sheet.line_tension,
                bending: sheet.bending,
                ..PaperBoundary::default()
            };
            let ring = sheet.boundary_particles;
            (spv_open_sheet(&recipe, ring, boundary, seed, tol), boundary)
        }
    };
    let p = p.map_err(relaxing_failed(hint))?;
    let spv = p.potential(boundary)?;
    let area = p.cells.target_areas().iter().sum::<f64>() / p.cells.len() as f64;
    Ok(Packing {
        cells: p.cells.len(),
        model: Model::Spv(spv),
        domain: p.domain,
        positions: p.positions,
        area_per_cell: area,
        relax_tolerance: tol,
        window: None,
    })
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

/// The Fourier window of an open sheet (physics §4): `v(q) = |W|^{-1/2} Σ_{j∈W} e^{iq·r_j} v_j`
/// at the wave vectors `2π(m, n)/L` of the square box of side `L` that holds it.
#[derive(Debug, Clone)]
pub(crate) struct Window {
    /// Side `L = 2 max_j |r_j − c|` over every particle (ring included) of the initial packing,
    /// `c` the cells' centroid.
    pub(crate) holding: PeriodicBox,
    /// The cells of `W`, by index (all cells, or those within the interior cut).
    pub(crate) cells: Vec<usize>,
    /// The ring's mean distance `R` from `c` (length).
    pub(crate) ring_radius: f64,
}

/// What the predictions need of the packing besides its potential.
#[derive(Debug, Clone)]
pub(crate) struct Shape {
    pub(crate) domain: Option<PeriodicBox>,
    /// An open sheet's Fourier window.
    pub(crate) window: Option<Window>,
    /// The self-propelled particles (the first `cells`; an open sheet's ring is passive).
    pub(crate) cells: usize,
    /// Force tolerance of the relaxations.
    pub(crate) tolerance: f64,
}

impl Packing {
    /// Its [`Shape`].
    pub(crate) fn shape(&self) -> Shape {
        Shape {
            domain: self.domain,
            window: self.window.clone(),
            cells: self.cells,
            tolerance: self.relax_tolerance,
        }
    }

    /// The Fourier window of an open sheet when `scene` asks for `G(q)`: the cells within
    /// `interior × R` of the centroid of the initial packing (every cell without `interior`);
    /// `None` for a periodic packing or without `G(q)`.
    fn fourier_window(&self, scene: &Scene) -> Result<Option<Window>, SceneError> {
        let Some(settings) = &scene.observables.velocity_structure else {
            return Ok(None);
        };
        if self.domain.is_some() {
            return Ok(None);
        }
        let interior = settings.interior;
        let (cells, ring) = self.positions.split_at(self.cells);
        let c = cells.iter().fold(Vec2::zeros(), |a, r| a + r) / cells.len() as f64;
        let dist = |r: &Vec2| (r - c).norm();
        let reach = self.positions.iter().map(dist).fold(0.0, f64::max);
        let ring_radius = ring.iter().map(dist).sum::<f64>() / ring.len().max(1) as f64;
        let cut = interior.map_or(f64::INFINITY, |f| f * ring_radius);
        let inside: Vec<usize> = (0..cells.len())
            .filter(|&j| dist(&cells[j]) <= cut)
            .collect();
        if inside.is_empty() {
            return Err(SceneError::Value {
                file: format!("scene `{}`", scene.name),
                key: "observables.velocity_structure.interior".into(),
                value: format!("{}", interior.unwrap_or(1.0)),
                allowed: "leaves no cell of the initial packing in the Fourier window: raise it"
                    .into(),
            });
        }
        Ok(Some(Window {
            holding: PeriodicBox::square(2.0 * reach)?,
            cells: inside,
            ring_radius,
        }))
    }

    /// Energy and max |F| of the initial minimum.
    pub(crate) fn initial_minimum(&mut self) -> Result<(f64, f64), SceneError> {
        let mut f = vec![Vec2::zeros(); self.positions.len()];
        let e = self.model.potential().forces(&self.positions, &mut f)?;
        Ok((e, f.iter().map(|v| v.norm()).fold(0.0, f64::max)))
    }
}

/// The drive of the scene's `[dynamics]`: `v0` given, or from `T_eff`.
pub(crate) fn drive(scene: &Scene) -> Result<Drive, SceneError> {
    Ok(scene.dynamics.drive()?)
}

/// The population of a scene with `[population]`: the packing's cells, all mature, with the
/// scene's tracers drawn from its seed.
pub(crate) fn population(
    scene: &Scene,
    packing: &Packing,
) -> Result<Option<swirl_dynamics::Population>, SceneError> {
    let (Some(p), Model::Disks(d)) = (&scene.population, &packing.model) else {
        return Ok(None);
    };
    let radii = d.radii().to_vec();
    let pop = swirl_dynamics::Population::new(p.rules(), radii, scene.seed, scene.dynamics.dt)?;
    Ok(Some(pop))
}

/// The integrator of the scene's `[dynamics]`.
pub(crate) fn integrator(scene: &Scene, drive: Drive) -> Result<Integrator, SceneError> {
    let d = &scene.dynamics;
    let scheme = match d.integrator {
        IntegratorKind::EulerMaruyama => Scheme::EulerMaruyama,
        IntegratorKind::Heun => Scheme::Heun,
        IntegratorKind::Thermal => {
            let t = drive.effective_temperature();
            return Ok(Integrator::thermal(d.friction, t, d.dt, scene.seed)?);
        }
    };
    Ok(Integrator::new(drive, d.dt, scheme, scene.seed)?.with_alignment(d.alignment())?)
}

/// The mode predictor for the chain the run integrates: the exact Euler–Maruyama or Heun chain
/// at the scene's `dt` (Heun's only on the dense path, up to [`ModePredictor::AUTO_DENSE_MAX`]
/// cells, and always for an open sheet; above, continuous time, from which Heun is `O(dt²)`
/// away).
pub(crate) fn predictor(
    scene: &Scene,
    drive: Drive,
    cells: usize,
) -> Result<ModePredictor, SceneError> {
    let d = &scene.dynamics;
    let chain = match d.integrator {
        // Thermal scenes have no mode predictions (the checker refuses them): the chain is
        // never used.
        IntegratorKind::EulerMaruyama | IntegratorKind::Thermal => {
            Chain::EulerMaruyama { dt: d.dt }
        }
        // An open sheet's modes are always dense.
        IntegratorKind::Heun
            if cells <= ModePredictor::AUTO_DENSE_MAX || !scene.model.is_periodic() =>
        {
            Chain::Heun { dt: d.dt }
        }
        IntegratorKind::Heun => Chain::Continuous,
    };
    Ok(ModePredictor::new(drive, chain, Solver::Auto)?)
}
