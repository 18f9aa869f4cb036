//! The self-propelled Voronoi (SPV) model (physics §2), periodic and with the paper's open
//! boundary.
//!
//! Each cell is the Voronoi tile of its centre. The energy is
//!
//! ```text
//! V = Σ_i (K/2)(A_i − A0_i)² + (Γ/2)(P_i − P0_i)²
//! ```
//!
//! **with the factor ½** (cellGPU writes `K_A(A−A0)² + K_P(P−P0)²` without it: its forces are twice
//! these for the same numbers; SAMoS-style `(Γ/2)P² + ΛP` with `Λ = −ΓP0` gives the same forces as
//! here and an energy shifted by a constant). Tile vertices are circumcentres `h_t` of Delaunay
//! triangles, and the forces follow from the chain rule through them,
//! `F_c = −Σ_t (∂h_t/∂r_c)ᵀ ∂V/∂h_t`, with `∂A/∂h_k = ½ ẑ×(h_{k−1} − h_{k+1})` and
//! `∂P/∂h_k = ĥ(h_k − h_{k−1}) − ĥ(h_{k+1} − h_k)` (`ĥ` the unit vector).
//!
//! The Delaunay triangulation is a [`Mesh`] kept between evaluations and repaired by edge flips;
//! `spade` rebuilds it only at the start and as a rescue ([`Spv::mesh_stats`]). The Hessian is the
//! exact derivative of the analytic forces (forward-mode dual numbers), assembled column by column
//! from the cells within two Voronoi shells of each cell, so it stays sparse.

use swirl_geometry::{Mesh, MeshStats, NeighbourList, OpenPlane, PeriodicBox, Vec2};

use crate::dual::{M2, Real, V2};
use crate::{BlockHessian, Error, Potential, check_len};

mod cells;
mod hessian;
mod ring;

pub use cells::{PaperBoundary, SpvCells};
use cells::{non_negative, positive};
use ring::{bending, repulsion};

#[derive(Debug, Clone)]
enum Setting {
    Periodic(PeriodicBox),
    Open {
        boundary: PaperBoundary,
        ring: usize,
        list: Box<NeighbourList>,
    },
}

/// Per-triangle workspace: tile vertex relative to each corner, and `∂h/∂r_corner`.
#[derive(Debug, Clone, Copy)]
struct Tri {
    rel: [V2<f64>; 3],
    jac: [M2<f64>; 3],
    grad: V2<f64>,
}

/// The SPV model: `V = Σ_i (K/2)(A_i − A0_i)² + (Γ/2)(P_i − P0_i)²` over the Voronoi tiles of the
/// cells (with the factor ½: cellGPU leaves it out, so its forces are twice these), forces by the
/// chain rule through the tile vertices (circumcentres of Delaunay triangles), the triangulation
/// kept between evaluations and repaired by flips, and an exact sparse Hessian.
///
/// Positions are the caller's unfolded coordinates (a periodic box is handled through the
/// mesh's image shifts, never by folding). With the open boundary the position array holds the
/// `N` cells first, then the `M` boundary particles in counter-clockwise order around the sheet.
#[derive(Debug, Clone)]
pub struct Spv {
    cells: SpvCells,
    setting: Setting,
    mesh: Option<Mesh>,
    tris: Vec<Tri>,
    verts: Vec<V2<f64>>,
    grads: Vec<V2<f64>>,
}

/// Circumcentre of `(a, b, c)` relative to `a`, and its Jacobians `∂h/∂a, ∂h/∂b, ∂h/∂c`.
///
/// With `b, c` relative to `a`, `d = 2 b×c`, `h − a = (c_y|b|² − b_y|c|², b_x|c|² − c_x|b|²)/d`.
#[inline]
fn circumcentre_jacobian<T: Real>(a: V2<T>, b: V2<T>, c: V2<T>) -> (V2<T>, [M2<T>; 3]) {
    let b = b - a;
    let c = c - a;
    let two = T::c(2.0);
    let d = two * b.cross(c);
    let b2 = b.dot(b);
    let c2 = c.dot(c);
    let ux = (c.y * b2 - b.y * c2) / d;
    let uy = (b.x * c2 - c.x * b2) / d;
    // ∂(ux, uy)/∂s = (∂n/∂s − u ∂d/∂s)/d for s ∈ {b_x, b_y, c_x, c_y}.
    let col = |dnx: T, dny: T, dd: T| ((dnx - ux * dd) / d, (dny - uy * dd) / d);
    let (xbx, ybx) = col(two * b.x * c.y, c2 - two * b.x * c.x, two * c.y);
    let (xby, yby) = col(two * b.y * c.y - c2, -two * b.y * c.x, -two * c.x);
    let (xcx, ycx) = col(-two * b.y * c.x, two * b.x * c.x - b2, -two * b.y);
    let (xcy, ycy) = col(b2 - two * b.y * c.y, two * b.x * c.y, two * b.x);
    let jb = M2 {
        xx: xbx,
        xy: xby,
        yx: ybx,
        yy: yby,
    };
    let jc = M2 {
        xx: xcx,
        xy: xcy,
        yx: ycx,
        yy: ycy,
    };
    let one = T::c(1.0);
    let ja = M2 {
        xx: one - xbx - xcx,
        xy: -(xby + xcy),
        yx: -(ybx + ycx),
        yy: one - yby - ycy,
    };
    (V2::new(ux, uy), [ja, jb, jc])
}

/// A tile's `(energy, area, perimeter)`.
type EnergyAreaPerimeter<T> = (T, T, T);

/// Area, perimeter and energy of one tile from its vertices (relative to the generator, counter-
/// clockwise), with `∂e/∂h_k` written into `grad`: targets `[A0, P0]`, stiffnesses `[K, Γ]`.
#[inline]
fn tile<T: Real>(
    v: &[V2<T>],
    target: [f64; 2],
    stiffness: [f64; 2],
    grad: &mut [V2<T>],
) -> EnergyAreaPerimeter<T> {
    let ([a0, p0], [k, gamma]) = (target, stiffness);
    let d = v.len();
    let mut area = T::c(0.0);
    let mut perimeter = T::c(0.0);
    // First pass: area, perimeter, and the unit vector of each edge v_m → v_{m+1} kept in `grad`.
    // A zero-length edge (cocircular generators) has no direction: its subgradient is 0.
    for m in 0..d {
        let (p, q) = (v[m], v[if m + 1 == d { 0 } else { m + 1 }]);
        area += p.cross(q);
        let e = q - p;
        let l = e.norm();
        perimeter += l;
        grad[m] = if l.value() > 0.0 {
            e.scale(T::c(1.0) / l)
        } else {
            V2::zero()
        };
    }
    area = area * T::c(0.5);
    let da = T::c(k) * (area - T::c(a0));
    let dp = T::c(gamma) * (perimeter - T::c(p0));
    let energy = T::c(0.5) * (da * (area - T::c(a0)) + dp * (perimeter - T::c(p0)));
    let half_da = T::c(0.5) * da;
    let mut unit_prev = grad[d - 1];
    for m in 0..d {
        let prev = v[if m == 0 { d - 1 } else { m - 1 }];
        let next = v[if m + 1 == d { 0 } else { m + 1 }];
        let unit = grad[m];
        grad[m] =
            V2::new(next.y - prev.y, prev.x - next.x).scale(half_da) + (unit_prev - unit).scale(dp);
        unit_prev = unit;
    }
    (energy, area, perimeter)
}

impl Spv {
    /// SPV cells in a periodic box.
    pub fn periodic(domain: PeriodicBox, cells: SpvCells) -> Result<Self, Error> {
        Ok(Self::with_setting(cells, Setting::Periodic(domain)))
    }

    /// An open sheet of `cells.len()` cells ringed by `boundary_particles` particles with the
    /// paper's boundary (see [`PaperBoundary`]). Needs at least 3 boundary particles.
    pub fn open(
        cells: SpvCells,
        boundary_particles: usize,
        boundary: PaperBoundary,
    ) -> Result<Self, Error> {
        if boundary_particles < 3 {
            return Err(Error::InvalidParameter {
                name: "number of boundary particles",
                value: boundary_particles as f64,
                expected: "at least 3",
            });
        }
        non_negative("line tension λ", boundary.line_tension)?;
        non_negative("bending stiffness κ", boundary.bending)?;
        non_negative("repulsion stiffness", boundary.repulsion_stiffness)?;
        let range = positive("repulsion range", boundary.repulsion_range)?;
        let list = Box::new(NeighbourList::new(range, 0.5 * range)?);
        Ok(Self::with_setting(
            cells,
            Setting::Open {
                boundary,
                ring: boundary_particles,
                list,
            },
        ))
    }

    fn with_setting(cells: SpvCells, setting: Setting) -> Self {
        Self {
            cells,
            setting,
            mesh: None,
            tris: Vec::new(),
            verts: Vec::new(),
            grads: Vec::new(),
        }
    }

    /// The cell parameters.
    pub fn cells(&self) -> &SpvCells {
        &self.cells
    }

    /// Number of cells with area/perimeter energy (all particles but the boundary ring).
    pub fn cell_count(&self) -> usize {
        self.cells.len()
    }

    /// The periodic box, or `None` for the open sheet.
    pub fn domain(&self) -> Option<&PeriodicBox> {
        match &self.setting {
            Setting::Periodic(b) => Some(b),
            Setting::Open { .. } => None,
        }
    }

    /// The open boundary's parameters, or `None` in a periodic box.
    pub fn boundary(&self) -> Option<&PaperBoundary> {
        match &self.setting {
            Setting::Periodic(_) => None,
            Setting::Open { boundary, .. } => Some(boundary),
        }
    }

    /// The triangulation, once built by an evaluation.
    pub fn mesh(&self) -> Option<&Mesh> {
        self.mesh.as_ref()
    }

    /// Flip and rebuild counts of the kept triangulation (all zero before the first evaluation).
    pub fn mesh_stats(&self) -> MeshStats {
        self.mesh.as_ref().map(Mesh::stats).unwrap_or_default()
    }

    fn total(&self) -> usize {
        match &self.setting {
            Setting::Periodic(_) => self.cells.len(),
            Setting::Open { ring, .. } => self.cells.len() + ring,
        }
    }

    /// Brings the triangulation up to date and the per-triangle circumcentres and Jacobians.
    fn prepare(&mut self, positions: &[Vec2]) -> Result<(), Error> {
        check_len("positions", self.total(), positions.len())?;
        match &mut self.mesh {
            Some(m) => {
                m.repair(positions)?;
            }
            None => {
                let m = match &self.setting {
                    Setting::Periodic(b) => Mesh::periodic(b, positions)?,
                    Setting::Open { ring, .. } => {
                        let n = self.cells.len();
                        let ring_area: f64 = (0..*ring)
                            .map(|k| {
                                let p = positions[n + k];
                                let q = positions[n + (k + 1) % ring];
                                p.x * q.y - p.y * q.x
                            })
                            .sum();
                        if ring_area.is_nan() || ring_area <= 0.0 {
                            return Err(Error::Model(format!(
                                "the boundary particles (positions {n}..{}) must run \
                                 counter-clockwise around the sheet (signed area {})",
                                n + ring,
                                0.5 * ring_area
                            )));
                        }
                        Mesh::open(positions)?
                    }
                };
                self.mesh = Some(m);
            }
        }
        if let Setting::Open { list, .. } = &mut self.setting {
            list.update(&OpenPlane, positions)?;
        }
        let mesh = self.mesh.as_ref().expect("built above");
        let n = self.cells.len();
        for i in 0..n {
            if !mesh.is_closed(i) {
                return Err(Error::Model(format!(
                    "cell {i} lies on the outer hull of the sheet, so its tile is unbounded: the \
                     boundary ring must enclose every cell"
                )));
            }
        }
        let tris = mesh.triangles();
        self.tris.resize(
            tris.len(),
            Tri {
                rel: [V2::zero(); 3],
                jac: [M2 {
                    xx: 0.0,
                    xy: 0.0,
                    yx: 0.0,
                    yy: 0.0,
                }; 3],
                grad: V2::zero(),
            },
        );
        for (c, tri) in mesh.corner_positions().iter().zip(self.tris.iter_mut()) {
            let p = c.map(V2::from_f64);
            let (u, jac) = circumcentre_jacobian(p[0], p[1], p[2]);
            tri.rel = [u, u + (p[0] - p[1]), u + (p[0] - p[2])];
            tri.jac = jac;
            tri.grad = V2::zero();
        }
        Ok(())
    }

    /// Tile energies, accumulating `∂V/∂h_t` per triangle; returns the total tile energy.
    fn tile_pass(&mut self, mut each: impl FnMut(usize, f64, f64)) -> f64 {
        let mesh = self.mesh.as_ref().expect("prepared");
        let (k, gamma) = (self.cells.area_stiffness, self.cells.perimeter_stiffness);
        let mut energy = 0.0;
        for i in 0..self.cells.len() {
            let fan = mesh.fan(i);
            self.verts.clear();
            self.verts.extend(
                fan.iter()
                    .map(|f| self.tris[f.triangle as usize].rel[f.corner as usize]),
            );
            self.grads.resize(fan.len(), V2::zero());
            let target = [self.cells.target_areas[i], self.cells.target_perimeters[i]];
            let (e, a, p) = tile(&self.verts, target, [k, gamma], &mut self.grads);
            each(i, a, p);
            energy += e;
            for (f, g) in fan.iter().zip(&self.grads) {
                self.tris[f.triangle as usize].grad += *g;
            }
        }
        energy
    }

    /// Areas `A_i` and perimeters `P_i` of the cells' tiles (length², length).
    pub fn areas_perimeters(&mut self, positions: &[Vec2]) -> Result<Vec<[f64; 2]>, Error> {
        self.prepare(positions)?;
        let mut out = vec![[0.0; 2]; self.cells.len()];
        self.tile_pass(|i, a, p| out[i] = [a, p]);
        Ok(out)
    }

    /// Shape indices `P_i/√A_i` of the cells' tiles.
    pub fn shape_indices(&mut self, positions: &[Vec2]) -> Result<Vec<f64>, Error> {
        Ok(self
            .areas_perimeters(positions)?
            .into_iter()
            .map(|[a, p]| p / a.sqrt())
            .collect())
    }

    /// Calls `each(i, j, d)` for the boundary springs (`j` follows `i` on the ring, `d = r_j − r_i`).
    fn ring_pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let n = self.cells.len();
        let ring = match &self.setting {
            Setting::Open { ring, .. } => *ring,
            Setting::Periodic(_) => 0,
        };
        (0..ring).map(move |k| (n + k, n + (k + 1) % ring))
    }

    /// Energy and forces of the open boundary's springs, bending and repulsion.
    fn boundary_forces(&mut self, positions: &[Vec2], forces: &mut [Vec2]) -> Result<f64, Error> {
        let Setting::Open { boundary, list, .. } = &self.setting else {
            return Ok(0.0);
        };
        let b = *boundary;
        let mut e = 0.0;
        for &[i, j] in list.pairs() {
            let (i, j) = (i as usize, j as usize);
            let (ei, fi) = repulsion(
                V2::from_f64(positions[i]),
                V2::from_f64(positions[j]),
                b.repulsion_stiffness,
                b.repulsion_range,
            );
            e += ei;
            forces[i] += Vec2::new(fi.x, fi.y);
            forces[j] -= Vec2::new(fi.x, fi.y);
        }
        let n = self.cells.len();
        let ring: Vec<(usize, usize)> = self.ring_pairs().collect();
        let m = ring.len();
        for (k, &(i, j)) in ring.iter().enumerate() {
            let d = positions[j] - positions[i];
            e += 0.5 * b.line_tension * d.norm_squared();
            forces[i] += b.line_tension * d;
            forces[j] -= b.line_tension * d;
            // Bending at j, between i and the next one.
            let l = n + (k + 2) % m;
            let p = [i, j, l].map(|c| V2::from_f64(positions[c]));
            let (eb, f) = bending(p[0], p[1], p[2], b.bending);
            e += eb;
            for (c, fc) in [i, j, l].into_iter().zip(f) {
                forces[c] += Vec2::new(fc.x, fc.y);
            }
        }
        Ok(e)
    }
}
impl Potential for Spv {
    fn len(&self) -> usize {
        self.total()
    }

    fn active_count(&self) -> usize {
        self.cells.len()
    }

    fn energy(&mut self, positions: &[Vec2]) -> Result<f64, Error> {
        let mut scratch = vec![Vec2::zeros(); self.total()];
        self.forces(positions, &mut scratch)
    }

    fn forces(&mut self, positions: &[Vec2], forces: &mut [Vec2]) -> Result<f64, Error> {
        check_len("forces", self.total(), forces.len())?;
        self.prepare(positions)?;
        let mut energy = self.tile_pass(|_, _, _| {});
        forces.fill(Vec2::zeros());
        let mesh = self.mesh.as_ref().expect("prepared");
        for (t, tri) in mesh.triangles().iter().zip(&self.tris) {
            for (c, j) in t.iter().zip(&tri.jac) {
                let f = j.t_mul(tri.grad);
                forces[c.index as usize] -= Vec2::new(f.x, f.y);
            }
        }
        energy += self.boundary_forces(positions, forces)?;
        Ok(energy)
    }

    fn hessian(&mut self, positions: &[Vec2]) -> Result<BlockHessian, Error> {
        let mut h = BlockHessian::zeros(self.total());
        for (r, c, b) in self.hessian_blocks(positions)? {
            let (r, c) = (r as usize, c as usize);
            if r == c {
                h.add_diagonal(r, b);
            } else {
                // Each off-diagonal pair is computed twice (as K_rc and K_crᵀ): take the mean.
                h.add_pair(r, c, b.map(|x| 0.5 * x));
            }
        }
        h.compress();
        Ok(h)
    }

    fn contacts(&mut self, positions: &[Vec2]) -> Result<Vec<[u32; 2]>, Error> {
        self.prepare(positions)?;
        Ok(self.mesh.as_ref().expect("prepared").edges())
    }

    fn max_stiffness_bound(&mut self, positions: &[Vec2]) -> Result<f64, Error> {
        // Gershgorin: |λ| ≤ max_row Σ_col |K_row,col|, summed block by block as the exact
        // entries are computed; no Hessian is stored or counted (the cost of one evaluation).
        let mut rows = vec![0.0_f64; 2 * self.total()];
        self.visit_hessian_blocks(positions, |r, _, b| {
            let r = r as usize;
            rows[2 * r] += b[0].abs() + b[1].abs();
            rows[2 * r + 1] += b[2].abs() + b[3].abs();
        })?;
        Ok(rows.into_iter().fold(0.0, f64::max))
    }

    fn smallest_size(&self) -> f64 {
        let a = self
            .cells
            .target_areas
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min);
        (a / std::f64::consts::PI).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both halves of the Hessian are computed (column `c` holds `K_rc`, column `r` holds
    /// `K_cr`): they agree to rounding, periodic and open.
    #[test]
    fn hessian_halves_agree_to_rounding() {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = 40;
        let l = (n as f64).sqrt();
        let pos: Vec<Vec2> = (0..n)
            .map(|_| Vec2::new(uniform() * l, uniform() * l))
            .collect();
        let a0: Vec<f64> = (0..n).map(|_| 0.85 + 0.3 * uniform()).collect();
        let cells = SpvCells::new(a0.clone(), 3.6, 1.0, 1.0).unwrap();
        let mut periodic = Spv::periodic(PeriodicBox::square(l).unwrap(), cells).unwrap();
        let m = 24;
        let mut open_pos: Vec<Vec2> = pos.iter().map(|p| p * 0.8 - Vec2::new(2.5, 2.5)).collect();
        for k in 0..m {
            let th = 2.0 * std::f64::consts::PI * k as f64 / m as f64;
            open_pos.push(Vec2::new(5.0 * th.cos(), 5.0 * th.sin()));
        }
        let cells = SpvCells::new(a0, 3.6, 1.0, 1.0).unwrap();
        let mut open = Spv::open(cells, m, PaperBoundary::default()).unwrap();
        for (spv, p) in [(&mut periodic, &pos), (&mut open, &open_pos)] {
            let blocks = spv.hessian_blocks(p).unwrap();
            let scale = blocks
                .iter()
                .flat_map(|b| b.2)
                .fold(0.0_f64, |m, x| m.max(x.abs()));
            let mut worst = 0.0_f64;
            for &(r, c, b) in &blocks {
                let t = blocks
                    .iter()
                    .find(|e| e.0 == c && e.1 == r)
                    .map_or([0.0; 4], |e| e.2);
                for (x, y) in b.iter().zip([t[0], t[2], t[1], t[3]]) {
                    worst = worst.max((x - y).abs());
                }
            }
            assert!(worst <= 1e-12 * scale, "asymmetry {worst} of {scale}");
        }
    }
}
