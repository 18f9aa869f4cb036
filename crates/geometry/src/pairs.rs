//! Visiting every pair of points closer than a range, with a cell list (for pair binning: radial
//! distribution and velocity correlation functions).

use crate::domain::check_finite;
use crate::grid::{CellGrid, counting_sort};
use crate::{Domain, Error, Vec2};

/// Visits all pairs `i < j` (in no particular order) closer than `r_max`, with a cell list of side
/// `≈ r_max/SUB` and a half stencil from which the cell pairs that cannot hold a close pair are
/// dropped: each pair once, in O(N · density · r_max²). Owns its workspace, so repeated calls
/// allocate little once warm.
#[derive(Debug, Clone, Default)]
pub struct PairVisitor {
    start: Vec<u32>,
    order: Vec<u32>,
    fill: Vec<u32>,
    sorted: Vec<[f64; 2]>,
    cell: Vec<u32>,
}

/// Cells per range of the visitor (the stencil spans `±SUB` cells).
const SUB: usize = 4;

/// One stencil offset between two cells.
#[derive(Debug, Clone, Copy)]
struct Offset {
    dx: i64,
    dy: i64,
}

/// A block of candidate pairs handed out by [`CellBlocks::for_each_block`]: the points of one cell
/// (`a`) against those of another or the same cell (`b`), positions in cell order with their
/// payloads. `b`'s positions plus `shift` are in `a`'s frame, so `b[t] + shift − a[s]` is the
/// separation (the minimum image in a periodic box). With `same`, `a` and `b` are one cell and
/// only the pairs `t > s` belong to the block.
#[derive(Debug, Clone, Copy)]
pub struct CellBlock<'a, P> {
    /// Positions of the first cell's points.
    pub a: &'a [[f64; 2]],
    /// Their payloads.
    pub a_payload: &'a [P],
    /// Positions of the second cell's points.
    pub b: &'a [[f64; 2]],
    /// Their payloads.
    pub b_payload: &'a [P],
    /// Added to `b`'s positions to bring them into `a`'s frame.
    pub shift: [f64; 2],
    /// `a` and `b` are the same cell: only pairs `t > s`.
    pub same: bool,
}

/// Points sorted into a cell list, ready to be visited block by block
/// ([`PairVisitor::blocks`]). Rows `0..len()` partition the pairs: every pair closer than `r_max`
/// lies in exactly one block of exactly one row, so rows may be visited in any order or in
/// parallel and their results combined in row order.
#[derive(Debug)]
pub struct CellBlocks<'a, P> {
    sorted: &'a [[f64; 2]],
    start: &'a [u32],
    load: Vec<P>,
    nx: usize,
    ny: usize,
    periods: Option<[f64; 2]>,
    stencil: Vec<Offset>,
    /// Small periodic boxes: one row per point, pairs by minimum image.
    brute: Option<Vec<[f64; 2]>>,
}

impl<P: Copy> CellBlocks<'_, P> {
    /// Number of rows (cells, or points in a box too small for a cell list).
    pub fn len(&self) -> usize {
        match &self.brute {
            Some(p) => p.len(),
            None => self.nx * self.ny,
        }
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Calls `each` for every block of row `row`.
    pub fn for_each_block(&self, row: usize, mut each: impl FnMut(CellBlock<'_, P>)) {
        if let Some(pts) = &self.brute {
            // Box too small for the stencil: point `row` against each later point, by minimum
            // image, one pair per block.
            let [lx, ly] = self.periods.unwrap_or([0.0, 0.0]);
            let p = pts[row];
            for (t, q) in pts.iter().enumerate().skip(row + 1) {
                let fold = |d: f64, l: f64| d - l * (d / l).round();
                let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
                each(CellBlock {
                    a: &pts[row..row + 1],
                    a_payload: &self.load[row..row + 1],
                    b: &pts[t..t + 1],
                    b_payload: &self.load[t..t + 1],
                    shift: [fold(dx, lx) - dx, fold(dy, ly) - dy],
                    same: false,
                });
            }
            return;
        }
        let (nx, ny) = (self.nx, self.ny);
        let (cx, cy) = ((row % nx) as i64, (row / nx) as i64);
        let span = |c: usize| self.start[c] as usize..self.start[c + 1] as usize;
        let own = span(row);
        if own.is_empty() {
            return;
        }
        for o in &self.stencil {
            let (mut bx, mut by) = (cx + o.dx, cy + o.dy);
            let mut shift = [0.0, 0.0];
            match self.periods {
                Some([lx, ly]) => {
                    if bx < 0 {
                        bx += nx as i64;
                        shift[0] = -lx;
                    } else if bx >= nx as i64 {
                        bx -= nx as i64;
                        shift[0] = lx;
                    }
                    if by >= ny as i64 {
                        by -= ny as i64;
                        shift[1] = ly;
                    }
                }
                None => {
                    if bx < 0 || bx >= nx as i64 || by >= ny as i64 {
                        continue;
                    }
                }
            }
            let other = span(by as usize * nx + bx as usize);
            if other.is_empty() {
                continue;
            }
            each(CellBlock {
                a: &self.sorted[own.clone()],
                a_payload: &self.load[own.clone()],
                b: &self.sorted[other.clone()],
                b_payload: &self.load[other],
                shift,
                same: o.dx == 0 && o.dy == 0,
            });
        }
    }
}

impl PairVisitor {
    /// An empty visitor.
    pub fn new() -> Self {
        Self::default()
    }

    /// Calls `each(i, j, d, r²)` for every pair with `|d| < r_max`, `i < j`, where `d = r_j − r_i`
    /// is the minimum-image separation in a periodic domain. A periodic domain needs
    /// `r_max ≤ L/2` along both axes (else a pair would be seen through several images): an error
    /// otherwise.
    pub fn for_each_pair<D: Domain + ?Sized>(
        &mut self,
        domain: &D,
        positions: &[Vec2],
        r_max: f64,
        mut each: impl FnMut(usize, usize, Vec2, f64),
    ) -> Result<(), Error> {
        let r2max = r_max * r_max;
        self.for_each_candidate(domain, positions, r_max, |i, j, d, r2| {
            if r2 < r2max {
                if i < j {
                    each(i, j, d, r2)
                } else {
                    each(j, i, -d, r2)
                }
            }
        })
    }

    /// Like [`PairVisitor::for_each_pair`], but calls `each(i, j, d, r²)` for every *candidate*
    /// pair of the cell stencil — a superset of the pairs within `r_max`, each unordered pair at
    /// most once, in either order — and leaves the test `r² < r_max²` to the caller.
    pub fn for_each_candidate<D: Domain + ?Sized>(
        &mut self,
        domain: &D,
        positions: &[Vec2],
        r_max: f64,
        mut each: impl FnMut(usize, usize, Vec2, f64),
    ) -> Result<(), Error> {
        let index: Vec<u32> = (0..positions.len() as u32).collect();
        self.for_each_candidate_with(domain, positions, &index, r_max, |i, j, d, r2| {
            each(i as usize, j as usize, d, r2)
        })
    }

    /// Like [`PairVisitor::for_each_candidate`], but hands the callback each point's `payload`
    /// (its velocity, say) instead of its index. The payload is sorted into cell order with the
    /// positions, so the inner loop reads memory in sequence.
    pub fn for_each_candidate_with<D: Domain + ?Sized, P: Copy>(
        &mut self,
        domain: &D,
        positions: &[Vec2],
        payload: &[P],
        r_max: f64,
        mut each: impl FnMut(P, P, Vec2, f64),
    ) -> Result<(), Error> {
        let blocks = self.blocks(domain, positions, payload, r_max)?;
        for row in 0..blocks.len() {
            blocks.for_each_block(row, |b| {
                for (s, (pi, &i)) in b.a.iter().zip(b.a_payload).enumerate() {
                    let first = if b.same { s + 1 } else { 0 };
                    for (pj, &j) in b.b[first..].iter().zip(&b.b_payload[first..]) {
                        let d = Vec2::new(pj[0] + b.shift[0] - pi[0], pj[1] + b.shift[1] - pi[1]);
                        each(i, j, d, d.x * d.x + d.y * d.y);
                    }
                }
            });
        }
        Ok(())
    }

    /// Counting sort of the points (and their payload, returned in cell order) into the cells
    /// of `g`, row by row.
    fn sort_into_cells<P: Copy>(&mut self, pts: &[Vec2], payload: &[P], g: &CellGrid) -> Vec<P> {
        self.cell.clear();
        self.cell.extend(pts.iter().map(|p| g.cell_of(*p)));
        self.order.resize(pts.len(), 0);
        let (start, fill, order) = (&mut self.start, &mut self.fill, &mut self.order);
        counting_sort(&self.cell, g.len(), [start, fill], |slot, i| {
            order[slot] = i as u32
        });
        self.sorted.clear();
        self.sorted.extend(
            self.order
                .iter()
                .map(|&i| [pts[i as usize].x, pts[i as usize].y]),
        );
        self.order.iter().map(|&i| payload[i as usize]).collect()
    }

    /// Sorts the points (with their `payload`) into a cell list for pairs closer than `r_max`
    /// (finite, positive; at most half of each period in a periodic box), to be visited block by
    /// block, row by row ([`CellBlocks`]): the form for tight kernels and for splitting the work
    /// into fixed parts.
    pub fn blocks<D: Domain + ?Sized, P: Copy>(
        &mut self,
        domain: &D,
        positions: &[Vec2],
        payload: &[P],
        r_max: f64,
    ) -> Result<CellBlocks<'_, P>, Error> {
        if payload.len() != positions.len() {
            return Err(Error::InvalidParameter {
                name: "payload length",
                value: payload.len() as f64,
                expected: "equal to the number of positions",
            });
        }
        if !(r_max.is_finite() && r_max > 0.0) {
            return Err(Error::InvalidParameter {
                name: "pair range",
                value: r_max,
                expected: "finite and positive",
            });
        }
        check_finite(positions)?;
        let periods = domain.periods();
        if let Some([lx, ly]) = periods
            && 2.0 * r_max > lx.min(ly)
        {
            return Err(Error::RangeTooLarge {
                range: r_max,
                limit: 0.5 * lx.min(ly),
            });
        }
        let pts: Vec<Vec2> = positions.iter().map(|p| domain.wrap(*p)).collect();
        // Cells of side ≥ r_max/SUB (at most 4096 a side), at least 2·SUB + 1 a side in a
        // periodic box (else one row per point, by minimum image).
        let cell = r_max / SUB as f64;
        let Some(g) = CellGrid::new(periods, &pts, cell, [2 * SUB + 1, 1 << 12, usize::MAX]) else {
            return Ok(CellBlocks {
                sorted: &[],
                start: &[],
                load: payload.to_vec(),
                nx: 0,
                ny: 0,
                periods,
                stencil: Vec::new(),
                brute: Some(pts.iter().map(|p| [p.x, p.y]).collect()),
            });
        };
        let load = self.sort_into_cells(&pts, payload, &g);
        let stencil = half_stencil(&g, r_max);
        let (nx, ny) = (g.nx, g.ny);
        Ok(CellBlocks {
            sorted: &self.sorted,
            start: &self.start,
            load,
            nx,
            ny,
            periods,
            stencil,
            brute: None,
        })
    }
}

/// The half stencil, without the offsets whose cells are too far apart to hold a close pair.
/// Cell sides are `(wx, wy)`; a point's cell may be off by one rounding step, which the margin
/// covers.
fn half_stencil(g: &CellGrid, r_max: f64) -> Vec<Offset> {
    let [wx, wy] = g.side;
    let margin = 1e-9 * (wx * g.nx as f64 + wy * g.ny as f64 + r_max);
    let k = SUB as i64;
    let mut stencil = Vec::new();
    for dy in 0..=k {
        for dx in -k..=k {
            if dy == 0 && dx < 0 {
                continue;
            }
            let gap = |d: i64, w: f64| (d.abs() - 1).max(0) as f64 * w;
            if gap(dx, wx).hypot(gap(dy, wy)) - margin < r_max {
                stencil.push(Offset { dx, dy });
            }
        }
    }
    stencil
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{OpenPlane, PeriodicBox};

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Two clusters far apart in the open plane: the grid stays small (cells grow) and the pairs
    /// are still those of the O(N²) search.
    #[test]
    fn sparse_open_clouds_keep_a_small_grid() {
        let mut s = 3;
        let pos: Vec<Vec2> = (0..200)
            .map(|k| {
                let far = if k % 2 == 0 { 0.0 } else { 1e6 };
                Vec2::new(far + 5.0 * lcg(&mut s), far + 5.0 * lcg(&mut s))
            })
            .collect();
        let mut v = PairVisitor::new();
        let mut got = Vec::new();
        v.for_each_pair(&OpenPlane, &pos, 1.0, |i, j, _, _| got.push((i, j)))
            .unwrap();
        assert!(
            v.start.len() <= 4 * pos.len() + 17,
            "{} cells",
            v.start.len() - 1
        );
        got.sort();
        let mut want = Vec::new();
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                if (pos[j] - pos[i]).norm_squared() < 1.0 {
                    want.push((i, j));
                }
            }
        }
        assert!(!want.is_empty());
        assert_eq!(got, want);
    }

    #[test]
    fn pairs_equal_brute_force_periodic_and_open() {
        let mut s = 7;
        for &(n, l, r) in &[
            (300usize, 20.0, 3.3),
            (50, 6.0, 2.9),
            (200, 30.0, 7.0),
            (3, 4.0, 1.9),
        ] {
            let b = PeriodicBox::square(l).unwrap();
            let pos: Vec<Vec2> = (0..n)
                .map(|_| Vec2::new(lcg(&mut s) * l * 1.5 - 0.2 * l, lcg(&mut s) * l))
                .collect();
            for periodic in [true, false] {
                let mut got = Vec::new();
                let mut v = PairVisitor::new();
                if periodic {
                    v.for_each_pair(&b, &pos, r, |i, j, d, r2| got.push((i, j, d, r2)))
                        .unwrap();
                } else {
                    v.for_each_pair(&OpenPlane, &pos, r, |i, j, d, r2| got.push((i, j, d, r2)))
                        .unwrap();
                }
                got.sort_by_key(|x| (x.0, x.1));
                let mut want = Vec::new();
                for i in 0..n {
                    for j in i + 1..n {
                        let d = if periodic {
                            b.displacement(pos[i], pos[j])
                        } else {
                            pos[j] - pos[i]
                        };
                        if d.norm_squared() < r * r {
                            want.push((i, j, d));
                        }
                    }
                }
                assert_eq!(got.len(), want.len(), "n {n} periodic {periodic}");
                for (g, w) in got.iter().zip(&want) {
                    assert_eq!((g.0, g.1), (w.0, w.1));
                    assert!((g.2 - w.2).norm() < 1e-12 * l);
                    assert!((g.3 - w.2.norm_squared()).abs() < 1e-11 * l * l);
                }
            }
        }
        let b = PeriodicBox::square(4.0).unwrap();
        assert!(matches!(
            PairVisitor::new().for_each_pair(&b, &[Vec2::zeros(); 2], 2.5, |_, _, _, _| {}),
            Err(Error::RangeTooLarge { .. })
        ));
    }
}
