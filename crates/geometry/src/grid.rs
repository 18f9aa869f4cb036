//! The one cell grid under the neighbour list and the pair visitor: its shape, a point's cell,
//! and the counting sort into cell order.

use crate::Vec2;

/// A grid of `nx × ny` cells of sides `side` from `origin`, row by row.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CellGrid {
    pub(crate) origin: Vec2,
    pub(crate) side: [f64; 2],
    pub(crate) nx: usize,
    pub(crate) ny: usize,
    pub(crate) periodic: bool,
}

impl CellGrid {
    /// Cells of side ≥ `cell`. A periodic box's sides are cut into whole cells, at most `cap` a
    /// side and `most` in all (`None` below `min` a side: the caller's brute-force search). In the open plane: the
    /// points' bounding box, with cells doubled until there are at most ~4 per point, so that a
    /// sparse or very elongated cloud cannot ask for a huge grid.
    pub(crate) fn new(
        periods: Option<[f64; 2]>,
        positions: &[Vec2],
        cell: f64,
        [min, cap, most]: [usize; 3],
    ) -> Option<Self> {
        if let Some([lx, ly]) = periods {
            let mut nx = ((lx / cell).floor() as usize).min(cap);
            let mut ny = ((ly / cell).floor() as usize).min(cap);
            if nx < min || ny < min {
                return None;
            }
            // A sparse box (few points, huge sides): fewer, larger cells, at most `most` in
            // all, so that the grid's memory follows the points and not the box.
            while nx as f64 * ny as f64 > most.max(min * min) as f64 {
                if nx >= ny {
                    nx = (nx / 2).max(min);
                } else {
                    ny = (ny / 2).max(min);
                }
            }
            return Some(Self {
                origin: Vec2::zeros(),
                side: [lx / nx as f64, ly / ny as f64],
                nx,
                ny,
                periodic: true,
            });
        }
        let first = positions.first().copied().unwrap_or_else(Vec2::zeros);
        let (mut lo, mut hi) = (first, first);
        for p in positions {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let ext = hi - lo;
        let mut s = cell;
        let most = 4 * positions.len() + 16;
        let count = |s: f64| {
            let cx = ((ext.x / s).floor() + 1.0).min(1e9);
            let cy = ((ext.y / s).floor() + 1.0).min(1e9);
            (cx, cy)
        };
        while {
            let (cx, cy) = count(s);
            cx * cy > most as f64
        } {
            s *= 2.0;
        }
        let (cx, cy) = count(s);
        Some(Self {
            origin: lo,
            side: [s, s],
            nx: cx as usize,
            ny: cy as usize,
            periodic: false,
        })
    }

    /// The cell of a point (already folded into a periodic box).
    pub(crate) fn cell_of(&self, p: Vec2) -> u32 {
        let q = p - self.origin;
        let cx = ((q.x / self.side[0]) as usize).min(self.nx - 1);
        let cy = ((q.y / self.side[1]) as usize).min(self.ny - 1);
        (cy * self.nx + cx) as u32
    }

    /// Cells in the grid.
    pub(crate) fn len(&self) -> usize {
        self.nx * self.ny
    }
}

/// Counting sort of points by cell: `start[c]..start[c + 1]` are the places of cell `c`'s
/// points, each cell's in index order; `place(slot, i)` puts point `i` at `slot`. `fill` is
/// scratch, kept by the caller so that a rebuild allocates nothing once warm.
pub(crate) fn counting_sort(
    cells: &[u32],
    ncell: usize,
    [start, fill]: [&mut Vec<u32>; 2],
    mut place: impl FnMut(usize, usize),
) {
    start.clear();
    start.resize(ncell + 1, 0);
    for &c in cells {
        start[c as usize + 1] += 1;
    }
    for c in 0..ncell {
        start[c + 1] += start[c];
    }
    fill.clear();
    fill.extend_from_slice(&start[..ncell]);
    for (i, &c) in cells.iter().enumerate() {
        let slot = &mut fill[c as usize];
        place(*slot as usize, i);
        *slot += 1;
    }
}
