//! Initial packings.

use rand::RngExt;
use swirl_geometry::PeriodicBox;
use swirl_models::{PairLaw, PaperBoundary, SoftDisks, Spv, SpvCells, Vec2};

use crate::noise::{Purpose, stream};
use crate::{Error, Minimised, Minimiser, minimise};

/// A relaxed soft-disk packing in a periodic box.
#[derive(Debug, Clone)]
pub struct SoftDiskPacking {
    /// The box.
    pub domain: PeriodicBox,
    /// Radii (mean 1).
    pub radii: Vec<f64>,
    /// Positions at the energy minimum (folded into the box).
    pub positions: Vec<Vec2>,
    /// What the minimiser reached.
    pub minimised: Minimised,
}

/// The paper's protocol (physics §8): a square periodic box of side `l`,
/// `N = round(φ L²/π)` disks with radii uniform in `[1 − p/2, 1 + p/2]` (so the realised
/// `Σπσ²/L²` is `φ(1 + p²/12)`), uniform random positions from `seed`, then FIRE to
/// `max |F| < tolerance`. `φ > 0`, `0 ≤ p < 2`, stiffness `k > 0`.
pub fn soft_disk_packing(
    l: f64,
    phi: f64,
    polydispersity: f64,
    stiffness: f64,
    seed: u64,
    tolerance: f64,
) -> Result<SoftDiskPacking, Error> {
    SoftDiskRecipe {
        sides: [l, l],
        packing_fraction: phi,
        polydispersity,
        mean_radius: 1.0,
        stiffness,
        law: PairLaw::Harmonic,
    }
    .pack(seed, tolerance)
}

/// A soft-disk packing in a rectangular periodic box, in any length unit: the paper's
/// protocol ([`soft_disk_packing`]) with the radii scaled by `mean_radius` and either pair law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoftDiskRecipe {
    /// Box sides `[Lx, Ly]` (length).
    pub sides: [f64; 2],
    /// Packing fraction φ: `N = round(φ Lx Ly/(π σ̄²))`.
    pub packing_fraction: f64,
    /// Polydispersity `p`: radii uniform in `σ̄[1 − p/2, 1 + p/2]`.
    pub polydispersity: f64,
    /// Mean radius `σ̄` (length).
    pub mean_radius: f64,
    /// Stiffness `k` (force/length).
    pub stiffness: f64,
    /// The pair law (harmonic, or with the matched runs' attraction).
    pub law: PairLaw,
}

impl SoftDiskRecipe {
    /// The disks of this recipe, their radii and relaxed positions: uniform random positions
    /// from `seed`, then FIRE to `max |F| < tolerance` (force).
    pub fn pack(&self, seed: u64, tolerance: f64) -> Result<SoftDiskPacking, Error> {
        let [lx, ly] = self.sides;
        let domain = PeriodicBox::new(lx, ly)?;
        let (phi, polydispersity, r) =
            (self.packing_fraction, self.polydispersity, self.mean_radius);
        crate::error::positive("packing fraction", phi)?;
        crate::error::positive("mean radius", r)?;
        if !(polydispersity.is_finite() && (0.0..2.0).contains(&polydispersity)) {
            return Err(Error::InvalidParameter {
                name: "polydispersity",
                value: polydispersity,
                expected: "in [0, 2) (radii uniform in [1 − p/2, 1 + p/2])",
            });
        }
        let n = (phi * lx * ly / (std::f64::consts::PI * r * r)).round() as usize;
        if n == 0 {
            return Err(Error::InvalidParameter {
                name: "box side",
                value: lx.min(ly),
                expected: "large enough to hold one disk at this packing fraction",
            });
        }
        let mut rng = stream(seed, Purpose::Packing, 0, 0);
        let radii: Vec<f64> = (0..n)
            .map(|_| r * (1.0 + polydispersity * (rng.random::<f64>() - 0.5)))
            .collect();
        let mut positions: Vec<Vec2> = (0..n)
            .map(|_| Vec2::new(rng.random::<f64>() * lx, rng.random::<f64>() * ly))
            .collect();
        let mut disks = match self.law {
            PairLaw::Harmonic => SoftDisks::new(domain, radii.clone(), self.stiffness)?,
            PairLaw::Attractive { epsilon } => {
                SoftDisks::attractive(domain, radii.clone(), self.stiffness, epsilon)?
            }
        };
        let minimised = minimise(
            &mut disks,
            &mut positions,
            Minimiser::Fire,
            tolerance,
            2_000_000,
        )?;
        use swirl_geometry::Domain;
        for r in &mut positions {
            *r = domain.wrap(*r);
        }
        Ok(SoftDiskPacking {
            domain,
            radii,
            positions,
            minimised,
        })
    }
}

/// How SPV cell centres are placed before minimisation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum SpvLayout {
    /// Uniform random centres (Poisson points: many small and many-sided tiles at first).
    Random,
    /// A triangular lattice of the mean cell area with every centre displaced uniformly within
    /// ±0.3 lattice spacings in x and y (the default: relaxes much faster than random points).
    #[default]
    JitteredLattice,
}

/// A relaxed SPV configuration: the cells, their positions at the energy minimum, and (for an
/// open sheet) the number of boundary particles that follow the cells in `positions`.
#[derive(Debug, Clone)]
pub struct SpvPacking {
    /// The periodic box, or `None` for an open sheet.
    pub domain: Option<PeriodicBox>,
    /// Target areas and perimeters, stiffnesses.
    pub cells: SpvCells,
    /// Number of boundary particles (0 in a periodic box); they follow the cells in `positions`,
    /// counter-clockwise.
    pub boundary_particles: usize,
    /// Positions at the energy minimum (unfolded: use them as they are).
    pub positions: Vec<Vec2>,
    /// What the minimiser reached.
    pub minimised: Minimised,
}

impl SpvPacking {
    /// The SPV potential of this packing (`boundary` is used only for an open sheet).
    pub fn potential(&self, boundary: PaperBoundary) -> Result<Spv, Error> {
        Ok(match self.domain {
            Some(b) => Spv::periodic(b, self.cells.clone())?,
            None => Spv::open(self.cells.clone(), self.boundary_particles, boundary)?,
        })
    }
}

/// Parameters shared by the SPV packings: `n` cells with target areas `A0_i = π·U[1 − s/2,
/// 1 + s/2]` (mean cell radius 1; the paper's `s = 0.3`), shape index `p0`, stiffnesses `K`, `Γ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpvRecipe {
    /// Number of cells `N`.
    pub cells: usize,
    /// Shape index `p0 = P0/√A0`.
    pub shape_index: f64,
    /// Relative spread `s` of the target areas, in `[0, 2)`.
    pub area_spread: f64,
    /// Area stiffness `K`.
    pub area_stiffness: f64,
    /// Perimeter stiffness `Γ`.
    pub perimeter_stiffness: f64,
    /// Initial placement of the centres.
    pub layout: SpvLayout,
    /// Mean cell radius `r̄` (length): target areas `π r̄² U[1 − s/2, 1 + s/2]` (1: the paper's).
    pub mean_radius: f64,
    /// `Ly/Lx` of the periodic box of area `Σ A0_i` (1: square).
    pub aspect: f64,
}

impl SpvRecipe {
    /// The paper's SPV cells (physics §8): `p0 = 3.6`, 30 % spread, `K = Γ = 1`.
    pub fn paper(cells: usize) -> Self {
        Self {
            cells,
            shape_index: 3.6,
            area_spread: 0.3,
            area_stiffness: 1.0,
            perimeter_stiffness: 1.0,
            layout: SpvLayout::JitteredLattice,
            mean_radius: 1.0,
            aspect: 1.0,
        }
    }

    fn cells(&self, target_areas: Vec<f64>) -> Result<SpvCells, Error> {
        Ok(SpvCells::new(
            target_areas,
            self.shape_index,
            self.area_stiffness,
            self.perimeter_stiffness,
        )?)
    }

    fn target_areas(&self, rng: &mut impl rand::Rng) -> Result<Vec<f64>, Error> {
        if self.cells == 0 {
            return Err(Error::InvalidParameter {
                name: "number of cells",
                value: 0.0,
                expected: "at least 1",
            });
        }
        let s = self.area_spread;
        if !(s.is_finite() && (0.0..2.0).contains(&s)) {
            return Err(Error::InvalidParameter {
                name: "area spread",
                value: s,
                expected: "in [0, 2) (A0 = π·U[1 − s/2, 1 + s/2])",
            });
        }
        let r = self.mean_radius;
        if !(r.is_finite() && r > 0.0) {
            return Err(Error::InvalidParameter {
                name: "mean radius",
                value: r,
                expected: "finite and positive (length)",
            });
        }
        Ok((0..self.cells)
            .map(|_| std::f64::consts::PI * (r * r) * (1.0 + s * (rng.random::<f64>() - 0.5)))
            .collect())
    }
}

/// Centres for `n` cells of mean area `a` around the origin: the `n` triangular-lattice sites
/// nearest to it (open sheet) or a lattice filling a square box of side `l` (periodic), displaced
/// as `layout` says.
fn centres(
    n: usize,
    a: f64,
    layout: SpvLayout,
    box_sides: Option<[f64; 2]>,
    rng: &mut impl rand::Rng,
) -> Vec<Vec2> {
    let spacing = (2.0 * a / 3f64.sqrt()).sqrt();
    let jitter =
        |rng: &mut dyn FnMut() -> f64| Vec2::new(rng() - 0.5, rng() - 0.5) * (0.6 * spacing);
    let mut uniform = || rng.random::<f64>();
    match (layout, box_sides) {
        (SpvLayout::Random, Some([lx, ly])) => (0..n)
            .map(|_| Vec2::new(uniform() * lx, uniform() * ly))
            .collect(),
        (SpvLayout::JitteredLattice, Some([lx, ly])) if lx != ly => {
            // Columns and rows in the box's proportions, each site in a cell of dx × dy.
            let cols = ((n as f64 * lx / ly).sqrt().ceil() as usize).max(1);
            let rows = n.div_ceil(cols);
            let (dx, dy) = (lx / cols as f64, ly / rows as f64);
            let scale = (dx * dy).sqrt() / spacing;
            (0..n)
                .map(|i| {
                    let (x, y) = ((i % cols) as f64, (i / cols) as f64);
                    let offset = 0.5 * (i / cols % 2) as f64;
                    Vec2::new((x + offset + 0.25) * dx, (y + 0.5) * dy)
                        + jitter(&mut uniform) * scale
                })
                .collect()
        }
        (SpvLayout::JitteredLattice, Some([l, _])) => {
            // As many rows as columns of a square grid of n sites; offset rows make it
            // triangular-like in a square box.
            let side = (n as f64).sqrt().ceil() as usize;
            let d = l / side as f64;
            (0..n)
                .map(|i| {
                    let (x, y) = ((i % side) as f64, (i / side) as f64);
                    let offset = 0.5 * (i / side % 2) as f64;
                    Vec2::new((x + offset + 0.25) * d, (y + 0.5) * d)
                        + jitter(&mut uniform) * (d / spacing)
                })
                .collect()
        }
        (layout, None) => {
            let radius = (n as f64 * a / std::f64::consts::PI).sqrt();
            let h = spacing * 3f64.sqrt() / 2.0;
            let rows = (radius / h).ceil() as i64 + 2;
            let cols = (radius / spacing).ceil() as i64 + 2;
            let mut sites: Vec<Vec2> = (-rows..=rows)
                .flat_map(|j| {
                    (-cols..=cols).map(move |i| {
                        Vec2::new(
                            (i as f64 + 0.5 * (j.rem_euclid(2)) as f64) * spacing,
                            j as f64 * h,
                        )
                    })
                })
                .collect();
            sites.sort_by(|p, q| p.norm_squared().total_cmp(&q.norm_squared()));
            sites.truncate(n);
            for s in &mut sites {
                *s += match layout {
                    SpvLayout::JitteredLattice => jitter(&mut uniform),
                    // Random: a strong displacement of the lattice, so the sheet stays compact.
                    SpvLayout::Random => jitter(&mut uniform) * 1.6,
                };
            }
            sites
        }
    }
}

/// A relaxed periodic SPV packing: `recipe.cells` cells in a box of area `Σ A0_i` (square, or of
/// `Ly/Lx = recipe.aspect`)
/// (confluent), centres placed by `recipe.layout`, then FIRE to `max |F| < tolerance`.
pub fn spv_periodic_packing(
    recipe: &SpvRecipe,
    seed: u64,
    tolerance: f64,
) -> Result<SpvPacking, Error> {
    let mut rng = stream(seed, Purpose::Packing, 0, 0);
    let a0 = recipe.target_areas(&mut rng)?;
    let area: f64 = a0.iter().sum();
    let aspect = crate::error::positive("aspect", recipe.aspect)?;
    // Square: Lx = Ly = √(Σ A0); otherwise Lx = √(Σ A0/aspect), Ly = aspect·Lx.
    let (lx, domain) = if aspect == 1.0 {
        let l = area.sqrt();
        (l, PeriodicBox::square(l)?)
    } else {
        let lx = (area / aspect).sqrt();
        (lx, PeriodicBox::new(lx, aspect * lx)?)
    };
    let cells = recipe.cells(a0)?;
    let sides = [lx, domain.ly()];
    let mut positions = centres(
        recipe.cells,
        area / recipe.cells as f64,
        recipe.layout,
        Some(sides),
        &mut rng,
    );
    let mut spv = Spv::periodic(domain, cells.clone())?;
    let minimised = minimise(
        &mut spv,
        &mut positions,
        Minimiser::Fire,
        tolerance,
        2_000_000,
    )?;
    Ok(SpvPacking {
        domain: Some(domain),
        cells,
        boundary_particles: 0,
        positions,
        minimised,
    })
}

/// A relaxed open SPV sheet: `recipe.cells` cells in a disk-shaped cluster of area `Σ A0_i`,
/// ringed by `boundary_particles` particles on a circle half a spacing outside the outermost
/// cell (`None`: one per cell diameter `2√(Ā0/π)` of circumference — 177 for the paper's
/// N = 3183), then FIRE with the paper's boundary `boundary` to `max |F| < tolerance`.
pub fn spv_open_sheet(
    recipe: &SpvRecipe,
    boundary_particles: Option<usize>,
    boundary: PaperBoundary,
    seed: u64,
    tolerance: f64,
) -> Result<SpvPacking, Error> {
    let mut rng = stream(seed, Purpose::Packing, 0, 0);
    let a0 = recipe.target_areas(&mut rng)?;
    let mean = a0.iter().sum::<f64>() / a0.len() as f64;
    let cells = recipe.cells(a0)?;
    let mut positions = centres(recipe.cells, mean, recipe.layout, None, &mut rng);
    let outer = positions.iter().map(|p| p.norm()).fold(0.0, f64::max);
    let diameter = 2.0 * (mean / std::f64::consts::PI).sqrt();
    let radius = outer + 0.5 * diameter;
    let m = boundary_particles
        .unwrap_or_else(|| {
            (2.0 * std::f64::consts::PI * (outer + 0.5 * diameter) / diameter).round() as usize
        })
        .max(3);
    positions.extend((0..m).map(|k| {
        let th = 2.0 * std::f64::consts::PI * k as f64 / m as f64;
        Vec2::new(radius * th.cos(), radius * th.sin())
    }));
    let mut spv = Spv::open(cells.clone(), m, boundary)?;
    let minimised = minimise(
        &mut spv,
        &mut positions,
        Minimiser::Fire,
        tolerance,
        2_000_000,
    )?;
    Ok(SpvPacking {
        domain: None,
        cells,
        boundary_particles: m,
        positions,
        minimised,
    })
}
