//! Verlet neighbour lists built with a cell list.

use crate::domain::check_finite;
use crate::{Domain, Error, Vec2};

/// Verlet neighbour list for pair interactions of range `cutoff`, padded by a `skin`.
///
/// After [`NeighbourList::update`], [`NeighbourList::pairs`] holds every pair `(i, j)`, `i < j`,
/// whose (minimum-image) separation was below `cutoff + skin` when the list was last built. Because
/// the list is rebuilt as soon as any point has moved more than `skin / 2` since then, every pair
/// that is now closer than `cutoff` is in it. Building uses a cell list of side `≥ cutoff + skin`
/// (cost O(N)); boxes too small for three cells per side fall back to the O(N²) search.
///
/// Lengths are in simulation units. The list owns its buffers and reuses them: an update that does
/// not rebuild allocates nothing.
#[derive(Debug, Clone)]
pub struct NeighbourList {
    cutoff: f64,
    skin: f64,
    pairs: Vec<[u32; 2]>,
    reference: Vec<Vec2>,
    builds: u64,
    // Cell-list workspace (counting sort of the points by cell).
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    cell_fill: Vec<u32>,
    sorted: Vec<u32>,
    sorted_pos: Vec<[f64; 2]>,
    scratch: Vec<[u32; 2]>,
    gather_pos: Vec<[f64; 2]>,
    gather_idx: Vec<u32>,
}

impl NeighbourList {
    /// A list for interactions of range `cutoff > 0` with a Verlet `skin ≥ 0` (both finite).
    pub fn new(cutoff: f64, skin: f64) -> Result<Self, Error> {
        if !(cutoff.is_finite() && cutoff > 0.0) {
            return Err(Error::InvalidParameter {
                name: "cutoff",
                value: cutoff,
                expected: "finite and positive",
            });
        }
        if !(skin.is_finite() && skin >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "skin",
                value: skin,
                expected: "finite and non-negative",
            });
        }
        Ok(Self {
            cutoff,
            skin,
            pairs: Vec::new(),
            reference: Vec::new(),
            builds: 0,
            cell_of: Vec::new(),
            cell_start: Vec::new(),
            cell_fill: Vec::new(),
            sorted: Vec::new(),
            sorted_pos: Vec::new(),
            scratch: Vec::new(),
            gather_pos: Vec::new(),
            gather_idx: Vec::new(),
        })
    }

    /// Interaction cut-off.
    pub fn cutoff(&self) -> f64 {
        self.cutoff
    }

    /// Verlet skin.
    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// Pair range `cutoff + skin` used when building.
    pub fn range(&self) -> f64 {
        self.cutoff + self.skin
    }

    /// Candidate pairs `[i, j]` with `i < j`, from the last build, sorted by `(i, j)`.
    pub fn pairs(&self) -> &[[u32; 2]] {
        &self.pairs
    }

    /// How many times the list has been built.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// Rebuilds the list if it has never been built, if the number of points changed, or if some
    /// point moved more than `skin / 2` since the last build. Returns whether it rebuilt.
    pub fn update<D: Domain + ?Sized>(
        &mut self,
        domain: &D,
        positions: &[Vec2],
    ) -> Result<bool, Error> {
        if self.builds > 0 && self.reference.len() == positions.len() {
            let limit = 0.25 * self.skin * self.skin;
            // A NaN displacement also forces the rebuild, whose finiteness check reports it.
            let moved_far = self.reference.iter().zip(positions).any(|(r0, r)| {
                let d2 = domain.displacement(*r0, *r).norm_squared();
                d2.is_nan() || d2 > limit
            });
            if !moved_far {
                return Ok(false);
            }
        }
        self.rebuild(domain, positions)?;
        Ok(true)
    }

    /// Builds the list now, whatever the displacements.
    pub fn rebuild<D: Domain + ?Sized>(
        &mut self,
        domain: &D,
        positions: &[Vec2],
    ) -> Result<(), Error> {
        check_finite(positions)?;
        if positions.len() > u32::MAX as usize {
            return Err(Error::TooManyPoints { n: positions.len() });
        }
        let range = self.range();
        if let Some([lx, ly]) = domain.periods() {
            let limit = 0.5 * lx.min(ly);
            if range >= limit {
                return Err(Error::RangeTooLarge { range, limit });
            }
        }
        self.pairs.clear();
        self.reference.clear();
        self.reference.extend_from_slice(positions);
        self.build_cells(domain, positions);
        self.sort_pairs(positions.len());
        self.builds += 1;
        Ok(())
    }

    /// Puts the pairs in canonical `(i, j)` order by a two-pass stable radix sort (on `j`, then
    /// on `i`), so that sums over them do not depend on when the list was built.
    fn sort_pairs(&mut self, n: usize) {
        let mut counts = std::mem::take(&mut self.cell_fill);
        let mut pass = |from: &[[u32; 2]], to: &mut Vec<[u32; 2]>, key: usize| {
            counts.clear();
            counts.resize(n + 1, 0);
            for p in from {
                counts[p[key] as usize + 1] += 1;
            }
            for i in 0..n {
                counts[i + 1] += counts[i];
            }
            to.clear();
            to.resize(from.len(), [0, 0]);
            for p in from {
                let slot = &mut counts[p[key] as usize];
                to[*slot as usize] = *p;
                *slot += 1;
            }
        };
        pass(&self.pairs, &mut self.scratch, 1);
        pass(&self.scratch, &mut self.pairs, 0);
        self.cell_fill = counts;
    }

    fn build_cells<D: Domain + ?Sized>(&mut self, domain: &D, positions: &[Vec2]) {
        let n = positions.len();
        if n < 2 {
            return;
        }
        let range = self.range();
        let range2 = range * range;
        // Grid geometry: origin, cell side and counts per direction.
        let (origin, side, nx, ny, periodic) = match domain.periods() {
            Some([lx, ly]) => {
                let nx = (lx / range).floor() as usize;
                let ny = (ly / range).floor() as usize;
                if nx < 3 || ny < 3 {
                    push_brute_force(domain, positions, range, &mut self.pairs);
                    return;
                }
                (
                    Vec2::zeros(),
                    [lx / nx as f64, ly / ny as f64],
                    nx,
                    ny,
                    true,
                )
            }
            None => {
                let (mut lo, mut hi) = (positions[0], positions[0]);
                for p in positions {
                    lo = lo.inf(p);
                    hi = hi.sup(p);
                }
                let ext = hi - lo;
                // Cells of side `range`, doubled until there are at most ~4 cells per point so
                // that a sparse or very elongated cloud cannot ask for a huge grid.
                let mut s = range;
                let cap = 4 * n + 16;
                let count = |s: f64| {
                    let cx = ((ext.x / s).floor() + 1.0).min(1e9);
                    let cy = ((ext.y / s).floor() + 1.0).min(1e9);
                    (cx, cy)
                };
                while {
                    let (cx, cy) = count(s);
                    cx * cy > cap as f64
                } {
                    s *= 2.0;
                }
                let (cx, cy) = count(s);
                (lo, [s, s], cx as usize, cy as usize, false)
            }
        };
        let ncell = nx * ny;
        self.cell_of.clear();
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        for p in positions {
            let q = domain.wrap(*p) - origin;
            let cx = ((q.x / side[0]) as usize).min(nx - 1);
            let cy = ((q.y / side[1]) as usize).min(ny - 1);
            let c = (cy * nx + cx) as u32;
            self.cell_of.push(c);
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..ncell {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        // Counting sort into cell order: indices and folded coordinates side by side, so the pair
        // loop below reads contiguous memory.
        self.sorted.clear();
        self.sorted.resize(n, 0);
        self.sorted_pos.clear();
        self.sorted_pos.resize(n, [0.0; 2]);
        self.cell_fill.clear();
        self.cell_fill.extend_from_slice(&self.cell_start[..ncell]);
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.cell_fill[c as usize];
            let q = domain.wrap(positions[i]);
            self.sorted[*slot as usize] = i as u32;
            self.sorted_pos[*slot as usize] = [q.x, q.y];
            *slot += 1;
        }
        let periods = domain.periods().unwrap_or([0.0, 0.0]);
        // Half stencil: the cell itself and four of its eight neighbours. Across a periodic edge
        // the neighbour cell's points are shifted by one period, so distances need no minimum
        // image (valid because the range is below half the box and there are ≥ 3 cells a side).
        const STENCIL: [(isize, isize); 4] = [(1, 0), (-1, 1), (0, 1), (1, 1)];
        let start = &self.cell_start;
        let span = |c: usize| start[c] as usize..start[c + 1] as usize;
        // The neighbour cell of (cx, cy) at stencil offset (ox, oy), with the period shift its
        // points need, or None past an open edge.
        let target = |cx: usize, cy: usize, (ox, oy): (isize, isize)| {
            let (mut tx, mut ty) = (cx as isize + ox, cy as isize + oy);
            let mut shift = [0.0, 0.0];
            if periodic {
                if tx < 0 {
                    tx += nx as isize;
                    shift[0] = -periods[0];
                } else if tx >= nx as isize {
                    tx -= nx as isize;
                    shift[0] = periods[0];
                }
                if ty >= ny as isize {
                    ty -= ny as isize;
                    shift[1] = periods[1];
                }
            } else if tx < 0 || tx >= nx as isize || ty >= ny as isize {
                return None;
            }
            Some((ty as usize * nx + tx as usize, shift))
        };
        // Room for every candidate at once, so that the pair loops below only write.
        let mut candidates = 0;
        for cy in 0..ny {
            for cx in 0..nx {
                let m = span(cy * nx + cx).len();
                candidates += m * m.saturating_sub(1) / 2;
                for o in STENCIL {
                    if let Some((t, _)) = target(cx, cy, o) {
                        candidates += m * span(t).len();
                    }
                }
            }
        }
        self.pairs.resize(candidates, [0, 0]);
        let (pos, idx) = (&self.sorted_pos[..], &self.sorted[..]);
        let buf = &mut self.pairs[..];
        let (gather_pos, gather_idx) = (&mut self.gather_pos, &mut self.gather_idx);
        let mut len = 0;
        for cy in 0..ny {
            for cx in 0..nx {
                let own = span(cy * nx + cx);
                // The four stencil cells' points, shifted into this cell's frame, side by side.
                gather_pos.clear();
                gather_idx.clear();
                for o in STENCIL {
                    if let Some((t, shift)) = target(cx, cy, o) {
                        gather_pos.extend(
                            pos[span(t)]
                                .iter()
                                .map(|q| [q[0] + shift[0], q[1] + shift[1]]),
                        );
                        gather_idx.extend_from_slice(&idx[span(t)]);
                    }
                }
                for a in own.clone() {
                    let rest = a + 1..own.end;
                    push_close(
                        buf,
                        &mut len,
                        (pos[a], idx[a]),
                        (&pos[rest.clone()], &idx[rest]),
                        range2,
                    );
                    push_close(
                        buf,
                        &mut len,
                        (pos[a], idx[a]),
                        (gather_pos, gather_idx),
                        range2,
                    );
                }
            }
        }
        self.pairs.truncate(len);
    }
}

/// Writes `[min(i, j), max(i, j)]` at `buf[*len]` for every `j` closer than `sqrt(range2)` to
/// `p`. Branch-free: each candidate is written and `len` advanced only if it is close.
#[inline]
fn push_close(
    buf: &mut [[u32; 2]],
    len: &mut usize,
    (p, i): ([f64; 2], u32),
    (others, other_idx): (&[[f64; 2]], &[u32]),
    range2: f64,
) {
    let (x, y) = (p[0], p[1]);
    let mut n = *len;
    for (q, &j) in others.iter().zip(other_idx) {
        let (dx, dy) = (q[0] - x, q[1] - y);
        buf[n] = [i.min(j), i.max(j)];
        n += usize::from(dx * dx + dy * dy < range2);
    }
    *len = n;
}

/// All pairs `[i, j]`, `i < j`, with minimum-image separation below `range`, by the O(N²) search.
/// The reference that [`NeighbourList`] is tested against; use it only for small systems.
pub fn brute_force_pairs<D: Domain + ?Sized>(
    domain: &D,
    positions: &[Vec2],
    range: f64,
) -> Vec<[u32; 2]> {
    let mut out = Vec::new();
    push_brute_force(domain, positions, range, &mut out);
    out
}

fn push_brute_force<D: Domain + ?Sized>(
    domain: &D,
    positions: &[Vec2],
    range: f64,
    out: &mut Vec<[u32; 2]>,
) {
    for (i, &ri) in positions.iter().enumerate() {
        for (j, &rj) in positions.iter().enumerate().skip(i + 1) {
            if domain.displacement(ri, rj).norm_squared() < range * range {
                out.push([i as u32, j as u32]);
            }
        }
    }
}
