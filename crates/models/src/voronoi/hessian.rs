//! The SPV Hessian: exact derivatives of the analytic forces by forward-mode dual numbers,
//! column by column over the cells within two Voronoi shells of each cell.

/// A triangle around the differentiated cell: its index, its vertex relative to each corner,
/// and the circumcentre's Jacobian `∂h/∂r` per corner, all carrying the derivative.
use swirl_geometry::details::Image;
use swirl_geometry::{Mesh, Vec2};

use super::ring::{bending, repulsion};
use super::{Setting, Spv, circumcentre_jacobian, tile};
use crate::Error;
use crate::dual::{Dual, M2, Real, V2};

type Star = (u32, [V2<Dual>; 3], [M2<Dual>; 3]);

fn lift(m: M2<f64>) -> M2<Dual> {
    M2 {
        xx: Dual::c(m.xx),
        xy: Dual::c(m.xy),
        yx: Dual::c(m.yx),
        yy: Dual::c(m.yy),
    }
}

fn lift_v(v: V2<f64>) -> V2<Dual> {
    V2::new(Dual::c(v.x), Dual::c(v.y))
}

/// The work space of one Hessian column `−∂F/∂r_iα`: the triangles around cell `i` with the
/// derivative seeded in its component `α`, and the cells those triangles touch.
#[derive(Default)]
struct ColumnScratch {
    star: Vec<Star>,
    cells: Vec<u32>,
    verts: Vec<V2<Dual>>,
    grads: Vec<V2<Dual>>,
}

impl ColumnScratch {
    /// The triangles of `i`'s fan, differentiated with respect to `r_iα`; `n` real cells.
    fn seed_star(&mut self, mesh: &Mesh, positions: &[Vec2], i: usize, alpha: usize, n: usize) {
        self.star.clear();
        self.cells.clear();
        for f in mesh.fan(i) {
            if self.star.iter().any(|s| s.0 == f.triangle) {
                continue;
            }
            let t = mesh.triangles()[f.triangle as usize];
            let p = t.map(|c: Image| {
                let q = mesh.image_position(positions, c);
                let seed = if c.index as usize == i { 1.0 } else { 0.0 };
                V2::new(
                    Dual::new(q.x, if alpha == 0 { seed } else { 0.0 }),
                    Dual::new(q.y, if alpha == 1 { seed } else { 0.0 }),
                )
            });
            let (u, jac) = circumcentre_jacobian(p[0], p[1], p[2]);
            self.star
                .push((f.triangle, [u, u + (p[0] - p[1]), u + (p[0] - p[2])], jac));
            for c in t {
                if (c.index as usize) < n && !self.cells.contains(&c.index) {
                    self.cells.push(c.index);
                }
            }
        }
    }

    /// The tile terms of the column: every touched cell's tile gradient, differentiated, pulled
    /// back through the circumcentres, `K_ci e_α = ∂(Jᵀ g)/∂r_iα`.
    fn tile_terms(&mut self, spv: &Spv, mesh: &Mesh, col: &mut Vec<(u32, [f64; 2])>) {
        let (k, gamma) = (spv.cells.area_stiffness, spv.cells.perimeter_stiffness);
        for &j in &self.cells {
            let fan = mesh.fan(j as usize);
            self.verts.clear();
            for f in fan {
                self.verts
                    .push(match self.star.iter().find(|s| s.0 == f.triangle) {
                        Some(s) => s.1[f.corner as usize],
                        None => lift_v(spv.tris[f.triangle as usize].rel[f.corner as usize]),
                    });
            }
            self.grads.resize(fan.len(), V2::zero());
            let j = j as usize;
            let target = [spv.cells.target_areas[j], spv.cells.target_perimeters[j]];
            tile(&self.verts, target, [k, gamma], &mut self.grads);
            for (f, g) in fan.iter().zip(&self.grads) {
                let t = mesh.triangles()[f.triangle as usize];
                let jac = match self.star.iter().find(|s| s.0 == f.triangle) {
                    Some(s) => s.2,
                    None => spv.tris[f.triangle as usize].jac.map(lift),
                };
                for (c, jc) in t.iter().zip(jac) {
                    add_entry(col, c.index, jc.t_mul(*g));
                }
            }
        }
    }
}

/// Accumulates `(cell, derivative)` entries of one Hessian column.
fn add_entry(col: &mut Vec<(u32, [f64; 2])>, c: u32, d: V2<Dual>) {
    let v = [d.x.d, d.y.d];
    match col.iter_mut().find(|(k, _)| *k == c) {
        Some((_, x)) => {
            x[0] += v[0];
            x[1] += v[1];
        }
        None => col.push((c, v)),
    }
}

impl Spv {
    /// Full (unsymmetrised) Hessian columns `(row cell, column cell, K_rc)`: column `c` is
    /// `−∂F/∂r_c`, differentiated exactly through the analytic forces. Each block is handed to
    /// `each` as it is computed and nothing is stored, so a caller that needs only sums of the
    /// entries (the stiffness bound) builds no Hessian.
    pub(crate) fn visit_hessian_blocks(
        &mut self,
        positions: &[Vec2],
        mut each: impl FnMut(u32, u32, [f64; 4]),
    ) -> Result<(), Error> {
        self.prepare(positions)?;
        let mesh = self.mesh.as_ref().expect("prepared");
        let mut scratch = ColumnScratch::default();
        let mut cols: [Vec<(u32, [f64; 2])>; 2] = [Vec::new(), Vec::new()];
        for i in 0..self.total() {
            for (alpha, col) in cols.iter_mut().enumerate() {
                col.clear();
                scratch.seed_star(mesh, positions, i, alpha, self.cells.len());
                scratch.tile_terms(self, mesh, col);
            }
            self.boundary_columns(positions, i, &mut cols);
            for (c, x) in &cols[0] {
                let y = cols[1]
                    .iter()
                    .find(|(k, _)| k == c)
                    .map_or([0.0; 2], |e| e.1);
                each(*c, i as u32, [x[0], y[0], x[1], y[1]]);
            }
            for (c, y) in &cols[1] {
                if !cols[0].iter().any(|(k, _)| k == c) {
                    each(*c, i as u32, [0.0, y[0], 0.0, y[1]]);
                }
            }
        }
        Ok(())
    }

    /// The blocks of [`Self::visit_hessian_blocks`], collected (a Hessian built: counted).
    pub(crate) fn hessian_blocks(
        &mut self,
        positions: &[Vec2],
    ) -> Result<Vec<(u32, u32, [f64; 4])>, Error> {
        crate::count_hessian();
        let mut out = Vec::new();
        self.visit_hessian_blocks(positions, |r, c, b| out.push((r, c, b)))?;
        Ok(out)
    }

    /// Adds the open boundary's terms to the Hessian columns of particle `i`.
    fn boundary_columns(&self, positions: &[Vec2], i: usize, cols: &mut [Vec<(u32, [f64; 2])>; 2]) {
        let Setting::Open { boundary, list, .. } = &self.setting else {
            return;
        };
        let b = *boundary;
        let seeded = |c: usize, alpha: usize| {
            let q = positions[c];
            let s = if c == i { 1.0 } else { 0.0 };
            V2::new(
                Dual::new(q.x, if alpha == 0 { s } else { 0.0 }),
                Dual::new(q.y, if alpha == 1 { s } else { 0.0 }),
            )
        };
        let neg = |v: V2<Dual>| V2::new(-v.x, -v.y);
        for (alpha, col) in cols.iter_mut().enumerate() {
            for &[p, q] in list.pairs() {
                let (p, q) = (p as usize, q as usize);
                if p != i && q != i {
                    continue;
                }
                let (_, f) = repulsion(
                    seeded(p, alpha),
                    seeded(q, alpha),
                    b.repulsion_stiffness,
                    b.repulsion_range,
                );
                // K e_α = −∂F/∂r_iα.
                add_entry(col, p as u32, neg(f));
                add_entry(col, q as u32, f);
            }
            let n = self.cells.len();
            let ring: Vec<(usize, usize)> = self.ring_pairs().collect();
            let m = ring.len();
            for (k, &(p, q)) in ring.iter().enumerate() {
                let l = n + (k + 2) % m;
                if p == i || q == i {
                    let d = seeded(q, alpha) - seeded(p, alpha);
                    let f = d.scale(Dual::c(b.line_tension));
                    add_entry(col, p as u32, neg(f));
                    add_entry(col, q as u32, f);
                }
                if p == i || q == i || l == i {
                    let (_, f) = bending(
                        seeded(p, alpha),
                        seeded(q, alpha),
                        seeded(l, alpha),
                        b.bending,
                    );
                    for (c, fc) in [p, q, l].into_iter().zip(f) {
                        add_entry(col, c as u32, neg(fc));
                    }
                }
            }
        }
    }
}
