//! Verlet neighbour lists built with a cell list.

use crate::domain::check_finite;
use crate::grid::{CellGrid, counting_sort};
use crate::{Domain, Error, Vec2};

/// Verlet neighbour list for pair interactions of range `cutoff`, padded by a `skin`.
///
/// After [`NeighbourList::update`], [`NeighbourList::pairs`] holds every pair `(i, j)`, `i < j`,
/// whose (minimum-image) separation was below `cutoff + skin` when the list was last built. Because
/// the list is rebuilt as soon as any point has moved more than `skin / 2` since then, every pair
/// that is now closer than `cutoff` is in it. With per-point reaches `ρ_i ≤ cutoff/2`
/// ([`NeighbourList::set_reaches`]) the pair range is `ρ_i + ρ_j + skin` instead, and every pair
/// now closer than `ρ_i + ρ_j` is in the list (for polydisperse disks, `ρ_i = σ_i`: the pairs
/// that can touch, not all those within `2 max σ`). Building uses a cell list of side `≥ cutoff + skin`
/// (cost O(N)); boxes too small for three cells per side fall back to the O(N²) search.
///
/// Lengths are in simulation units. The list owns its buffers and reuses them: an update that does
/// not rebuild allocates nothing.
#[derive(Debug, Clone)]
pub struct NeighbourList {
    cutoff: f64,
    skin: f64,
    /// Per-point reaches `ρ_i` (empty: `cutoff / 2` for every point).
    reaches: Vec<f64>,
    pairs: Vec<[u32; 2]>,
    reference: Vec<Vec2>,
    builds: u64,
    /// Whether `pairs` belongs to the points as they are labelled now (false before the first
    /// build and after [`NeighbourList::invalidate`]).
    builds_valid: bool,
    // Cell-list workspace (counting sort of the points by cell).
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    cell_fill: Vec<u32>,
    sorted: Vec<Point>,
    /// Candidate pairs as found (before sorting); only its first `found` entries are valid.
    scratch: Vec<[u32; 2]>,
    found: usize,
    /// The partners `j` of each `i`, grouped by `i` (in the order found).
    partners: Vec<u32>,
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
            reaches: Vec::new(),
            pairs: Vec::new(),
            reference: Vec::new(),
            builds: 0,
            builds_valid: false,
            cell_of: Vec::new(),
            cell_start: Vec::new(),
            cell_fill: Vec::new(),
            sorted: Vec::new(),
            scratch: Vec::new(),
            found: 0,
            partners: Vec::new(),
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

    /// Gives each point `i` its own reach `ρ_i` (length, finite, in `[0, cutoff/2]`): from the
    /// next build on, the list keeps the pairs closer than `ρ_i + ρ_j + skin` (with every
    /// `ρ_i = cutoff/2` this is the uniform range `cutoff + skin`, decision for decision). An
    /// empty slice goes back to the uniform range. The list is rebuilt at the next update, which
    /// fails if the number of points is not the number of reaches.
    pub fn set_reaches(&mut self, reaches: &[f64]) -> Result<(), Error> {
        let half = 0.5 * self.cutoff;
        if let Some(&value) = reaches
            .iter()
            .find(|r| !(r.is_finite() && **r >= 0.0 && **r <= half))
        {
            return Err(Error::InvalidParameter {
                name: "reach",
                value,
                expected: "finite, in [0, cutoff/2]",
            });
        }
        self.reaches.clear();
        self.reaches.extend_from_slice(reaches);
        self.invalidate();
        Ok(())
    }

    /// Candidate pairs `[i, j]` with `i < j`, from the last build, sorted by `(i, j)`.
    pub fn pairs(&self) -> &[[u32; 2]] {
        &self.pairs
    }

    /// How many times the list has been built.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// Forgets the list, so that the next [`NeighbourList::update`] rebuilds it: for when the
    /// points were relabelled (a cell added and another removed leave the count unchanged).
    pub fn invalidate(&mut self) {
        self.reference.clear();
        self.builds_valid = false;
    }

    /// Rebuilds the list if it has never been built, if the number of points changed, or if some
    /// point moved more than `skin / 2` since the last build. Returns whether it rebuilt.
    pub fn update<D: Domain + ?Sized>(
        &mut self,
        domain: &D,
        positions: &[Vec2],
    ) -> Result<bool, Error> {
        if self.builds_valid && self.reference.len() == positions.len() {
            let limit = 0.25 * self.skin * self.skin;
            if !moved_far(domain, &self.reference, positions, limit) {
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
        if !self.reaches.is_empty() && self.reaches.len() != positions.len() {
            return Err(Error::InvalidParameter {
                name: "number of points (one per reach)",
                value: positions.len() as f64,
                expected: "the number of reaches given to set_reaches",
            });
        }
        self.pairs.clear();
        self.reference.clear();
        self.reference.extend_from_slice(positions);
        self.build_cells(domain, positions);
        self.sort_pairs(positions.len());
        self.builds += 1;
        self.builds_valid = true;
        Ok(())
    }

    /// Puts the pairs in canonical `(i, j)` order, so that sums over them do not depend on when
    /// the list was built: a counting sort on `i`, then each `i`'s few partners sorted by
    /// [`sort_run`].
    fn sort_pairs(&mut self, n: usize) {
        let found = &self.scratch[..self.found];
        let counts = &mut self.cell_fill;
        counts.clear();
        counts.resize(n + 1, 0);
        for p in found {
            counts[p[0] as usize + 1] += 1;
        }
        for i in 0..n {
            counts[i + 1] += counts[i];
        }
        let partners = &mut self.partners;
        partners.clear();
        partners.resize(found.len(), 0);
        // Two halves of the list interleaved: runs of pairs with the same `i` would otherwise
        // make each slot update wait for the previous one. The order within a run is arbitrary.
        let mut place = |p: &[u32; 2]| {
            let slot = &mut counts[p[0] as usize];
            partners[*slot as usize] = p[1];
            *slot += 1;
        };
        let (a, b) = found.split_at(found.len() / 2);
        for (p, q) in a.iter().zip(b) {
            place(p);
            place(q);
        }
        if let Some(p) = b.get(a.len()) {
            place(p);
        }
        // counts[i] is now the end of i's run (and the start of i + 1's).
        let to = &mut self.pairs;
        to.clear();
        to.resize(found.len(), [0, 0]);
        let mut start = 0;
        for (i, &end) in counts[..n].iter().enumerate() {
            let end = end as usize;
            sort_run(i as u32, &partners[start..end], &mut to[start..end]);
            start = end;
        }
    }

    fn build_cells<D: Domain + ?Sized>(&mut self, domain: &D, positions: &[Vec2]) {
        self.found = 0;
        if positions.len() < 2 {
            return;
        }
        let range = self.range();
        // Cells of side ≥ the range, at least 3 a side in a periodic box.
        let Some(g) = CellGrid::new(
            domain.periods(),
            positions,
            range,
            // At most ~4 cells a point: a sparse box's grid follows its points, not its area.
            [3, usize::MAX, 4 * positions.len() + 16],
        ) else {
            self.scratch.clear();
            let (half, reaches) = (0.5 * self.cutoff, &self.reaches);
            let reach = |i: usize| reaches.get(i).copied().unwrap_or(half);
            push_brute_force(domain, positions, (reach, self.skin), &mut self.scratch);
            self.found = self.scratch.len();
            return;
        };
        self.sort_into_cells(domain, positions, &g);
        let periods = domain.periods().unwrap_or([0.0, 0.0]);
        self.found = self.pairs_in_cells(&g, self.skin, periods);
    }

    /// Counting sort into cell order (row by row): folded coordinates with the index, so the
    /// pair loop reads one contiguous array.
    fn sort_into_cells<D: Domain + ?Sized>(
        &mut self,
        domain: &D,
        positions: &[Vec2],
        g: &CellGrid,
    ) {
        self.cell_of.clear();
        self.cell_of
            .extend(positions.iter().map(|p| g.cell_of(domain.wrap(*p))));
        self.sorted.clear();
        self.sorted.resize(positions.len(), Point::default());
        let (start, fill, sorted) = (&mut self.cell_start, &mut self.cell_fill, &mut self.sorted);
        let (half, reaches) = (0.5 * self.cutoff, &self.reaches);
        counting_sort(&self.cell_of, g.len(), [start, fill], |slot, i| {
            let q = domain.wrap(positions[i]);
            sorted[slot] = Point {
                x: q.x,
                y: q.y,
                reach: reaches.get(i).copied().unwrap_or(half),
                index: i as u32,
            };
        });
    }

    /// The candidate pairs closer than `ρ_i + ρ_j + skin` into `scratch`; returns how many.
    ///
    /// Half stencil: the cell itself, its right neighbour and the three cells above. Cells are
    /// sorted row by row, so a cell and its right neighbour are one contiguous run, and so are
    /// the three cells above, except where a periodic edge cuts a run in two: then the far part
    /// is its own run, shifted by a period. Distances need no minimum image (the range is below
    /// half the box and there are ≥ 3 cells a side).
    fn pairs_in_cells(&mut self, g: &CellGrid, skin: f64, [lx, ly]: [f64; 2]) -> usize {
        let (nx, ny, periodic) = (g.nx, g.ny, g.periodic);
        let start = &self.cell_start;
        let at = |cx: usize, cy: usize| start[cy * nx + cx] as usize;
        let len_of = |cx: usize, cy: usize| cell_len(start, nx, cx, cy);
        let cell = |cx: usize, cy: usize| at(cx, cy)..at(cx, cy) + len_of(cx, cy);
        // The runs of cell (cx, cy), the first of them beginning with the cell itself.
        let runs_of = |cx: usize, cy: usize, runs: &mut Vec<(std::ops::Range<usize>, [f64; 2])>| {
            runs.clear();
            if cx + 1 < nx {
                runs.push((at(cx, cy)..at(cx + 1, cy) + len_of(cx + 1, cy), [0.0, 0.0]));
            } else {
                runs.push((cell(cx, cy), [0.0, 0.0]));
                if periodic {
                    runs.push((cell(0, cy), [lx, 0.0]));
                }
            }
            let above = if cy + 1 < ny {
                Some((cy + 1, 0.0))
            } else if periodic {
                Some((0, ly))
            } else {
                None
            };
            if let Some((ay, sy)) = above {
                let (lo, hi) = (cx.saturating_sub(1), (cx + 1).min(nx - 1));
                runs.push((at(lo, ay)..at(hi, ay) + len_of(hi, ay), [0.0, sy]));
                if periodic && cx == 0 {
                    runs.push((cell(nx - 1, ay), [-lx, sy]));
                }
                if periodic && cx == nx - 1 {
                    runs.push((cell(0, ay), [lx, sy]));
                }
            }
        };
        let mut runs = Vec::with_capacity(4);
        let pts = &self.sorted[..];
        // Candidates go to `scratch`, which only ever grows: room for a cell's candidates is
        // made before its loops, which then only write.
        let buf = &mut self.scratch;
        let mut len = 0;
        for cy in 0..ny {
            for cx in 0..nx {
                let own = cell(cx, cy);
                let m = own.len();
                if m == 0 {
                    continue;
                }
                runs_of(cx, cy, &mut runs);
                let need =
                    m * runs[0].0.len() + runs[1..].iter().map(|r| m * r.0.len()).sum::<usize>();
                if buf.len() < len + need {
                    buf.resize((len + need).max(2 * buf.len()), [0, 0]);
                }
                for a in own {
                    let p = pts[a];
                    // The first run starts with this cell: only the points after `a`.
                    let first = &pts[a + 1..runs[0].0.end];
                    push_close(buf, &mut len, p, [0.0, 0.0], first, skin);
                    for (r, shift) in &runs[1..] {
                        push_close(buf, &mut len, p, *shift, &pts[r.clone()], skin);
                    }
                }
            }
        }
        len
    }
}

/// Whether some point of `now` is more than `√limit` (minimum image) from where it was in
/// `then`, or at a NaN displacement (which forces the rebuild, whose finiteness check reports
/// it). Positions are normally unwrapped, so the plain difference is the minimum image: when
/// no plain difference is too long (it is never shorter than the minimum image), no point has
/// moved far, found in one pass without an early exit (it vectorises). Otherwise in blocks of
/// 64, the differences reduced together ([`Domain::reduce_differences`]).
fn moved_far<D: Domain + ?Sized>(domain: &D, then: &[Vec2], now: &[Vec2], limit: f64) -> bool {
    const BLOCK: usize = 64;
    let plain_far = then.iter().zip(now).fold(false, |far, (a, b)| {
        let (x, y) = (b.x - a.x, b.y - a.y);
        let d2 = x * x + y * y;
        far | d2.is_nan() | (d2 > limit)
    });
    if !plain_far {
        return false;
    }
    let (mut dx, mut dy) = ([0.0; BLOCK], [0.0; BLOCK]);
    for (a, b) in then.chunks(BLOCK).zip(now.chunks(BLOCK)) {
        let m = a.len();
        for (k, (r0, r)) in a.iter().zip(b).enumerate() {
            dx[k] = r.x - r0.x;
            dy[k] = r.y - r0.y;
        }
        domain.reduce_differences(&mut dx[..m], &mut dy[..m]);
        let far = dx[..m].iter().zip(&dy[..m]).fold(false, |far, (x, y)| {
            let d2 = x * x + y * y;
            far | d2.is_nan() | (d2 > limit)
        });
        if far {
            return true;
        }
    }
    false
}

/// A point in cell order: folded coordinates, its reach and its index.
#[derive(Debug, Clone, Copy, Default)]
struct Point {
    x: f64,
    y: f64,
    reach: f64,
    index: u32,
}

/// Writes `[i, j]` for the partners `js` of `i` into `out` in increasing `j`. The partners are
/// distinct, so each one's place is the number of partners below it: counted without branches
/// over a padded block of 8 or 16 for the usual few partners (insertion sorts mispredicted).
#[inline]
fn sort_run(i: u32, js: &[u32], out: &mut [[u32; 2]]) {
    match js.len() {
        0 => {}
        1 => out[0] = [i, js[0]],
        m if m <= 8 => rank_sort::<8>(i, js, out),
        m if m <= 16 => rank_sort::<16>(i, js, out),
        _ => {
            for (o, &j) in out.iter_mut().zip(js) {
                *o = [i, j];
            }
            out.sort_unstable_by_key(|p| p[1]);
        }
    }
}

/// [`sort_run`] for `js.len() ≤ B`, by ranks counted over a block padded with `u32::MAX`.
#[inline]
fn rank_sort<const B: usize>(i: u32, js: &[u32], out: &mut [[u32; 2]]) {
    let mut pad = [u32::MAX; B];
    pad[..js.len()].copy_from_slice(js);
    for &j in js {
        let rank: u32 = pad.iter().map(|&u| u32::from(u < j)).sum();
        out[rank as usize] = [i, j];
    }
}

/// Number of points in cell `(cx, cy)`.
#[inline]
fn cell_len(start: &[u32], nx: usize, cx: usize, cy: usize) -> usize {
    (start[cy * nx + cx + 1] - start[cy * nx + cx]) as usize
}

/// Writes `[min(i, j), max(i, j)]` at `buf[*len]` for every `q` in `others` with `q + shift`
/// closer than `ρ_p + ρ_q + skin` to `p`. Branch-free: each candidate is written and `len` advanced
/// only if it is close.
#[inline]
fn push_close(
    buf: &mut [[u32; 2]],
    len: &mut usize,
    p: Point,
    shift: [f64; 2],
    others: &[Point],
    skin: f64,
) {
    let (x, y, i) = (p.x - shift[0], p.y - shift[1], p.index);
    let mut n = *len;
    for q in others {
        let (dx, dy) = (q.x - x, q.y - y);
        buf[n] = [i.min(q.index), i.max(q.index)];
        let range = p.reach + q.reach + skin;
        n += usize::from(dx * dx + dy * dy < range * range);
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
    push_brute_force(domain, positions, (|_| 0.5 * range, 0.0), &mut out);
    out
}

/// The pairs closer than `reach(i) + reach(j) + skin`, by the O(N²) search.
fn push_brute_force<D: Domain + ?Sized>(
    domain: &D,
    positions: &[Vec2],
    (reach, skin): (impl Fn(usize) -> f64, f64),
    out: &mut Vec<[u32; 2]>,
) {
    for (i, &ri) in positions.iter().enumerate() {
        for (j, &rj) in positions.iter().enumerate().skip(i + 1) {
            let range = reach(i) + reach(j) + skin;
            if domain.displacement(ri, rj).norm_squared() < range * range {
                out.push([i as u32, j as u32]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::sort_run;

    #[test]
    fn runs_of_every_length_come_out_sorted() {
        // Every branch of `sort_run` (1, ≤ 8, ≤ 16, longer), partners in scrambled order and
        // including u32::MAX − 1 next to the padding value.
        for m in 0..40u32 {
            let js: Vec<u32> = (0..m)
                .map(|k| {
                    if k == 0 {
                        u32::MAX - 1
                    } else {
                        (k * 7919) % 1009 + 3 * k
                    }
                })
                .collect();
            let mut out = vec![[0, 0]; js.len()];
            sort_run(5, &js, &mut out);
            let mut want: Vec<[u32; 2]> = js.iter().map(|&j| [5, j]).collect();
            want.sort_unstable();
            assert_eq!(out, want, "run of {m}");
        }
    }
}
