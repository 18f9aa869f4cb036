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

    /// Candidate pairs `[i, j]` with `i < j`, from the last build.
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
        self.builds += 1;
        Ok(())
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
        let (pos, idx) = (&self.sorted_pos[..], &self.sorted[..]);
        let pairs = &mut self.pairs;
        for cy in 0..ny {
            for cx in 0..nx {
                let own = span(cy * nx + cx);
                push_within(pairs, &pos[own.clone()], &idx[own.clone()], range2);
                for (ox, oy) in STENCIL {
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
                        continue;
                    }
                    let other = span(ty as usize * nx + tx as usize);
                    push_between(
                        pairs,
                        (&pos[own.clone()], &idx[own.clone()]),
                        (&pos[other.clone()], &idx[other.clone()]),
                        shift,
                        range2,
                    );
                }
            }
        }
    }
}

/// Appends `[min(i, j), max(i, j)]` for every pair within one cell closer than `sqrt(range2)`.
#[inline]
fn push_within(pairs: &mut Vec<[u32; 2]>, pos: &[[f64; 2]], idx: &[u32], range2: f64) {
    for a in 0..pos.len() {
        push_between(
            pairs,
            (&pos[a..a + 1], &idx[a..a + 1]),
            (&pos[a + 1..], &idx[a + 1..]),
            [0.0, 0.0],
            range2,
        );
    }
}

/// Appends every close pair between the points of two cells, the second shifted by `shift`
/// (a period, across a periodic edge). Branch-free: each candidate is written and the length
/// advanced only if it is close.
#[inline]
fn push_between(
    pairs: &mut Vec<[u32; 2]>,
    (pa, ia): (&[[f64; 2]], &[u32]),
    (pb, ib): (&[[f64; 2]], &[u32]),
    shift: [f64; 2],
    range2: f64,
) {
    let mut len = pairs.len();
    pairs.resize(len + pa.len() * pb.len(), [0, 0]);
    let buf = &mut pairs[..];
    for (p, &i) in pa.iter().zip(ia) {
        let (x, y) = (p[0] - shift[0], p[1] - shift[1]);
        for (q, &j) in pb.iter().zip(ib) {
            let (dx, dy) = (q[0] - x, q[1] - y);
            buf[len] = [i.min(j), i.max(j)];
            len += usize::from(dx * dx + dy * dy < range2);
        }
    }
    pairs.truncate(len);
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
