//! Visiting every pair of points closer than a range, with a cell list (for pair binning: radial
//! distribution and velocity correlation functions).

use crate::domain::check_finite;
use crate::{Domain, Error, Vec2};

/// Visits all pairs `i < j` (in no particular order) closer than `r_max`, with a cell list of side
/// `≈ r_max/2` and a half stencil: each pair once, in O(N · density · r_max²). Owns its workspace, so
/// repeated calls allocate nothing once warm.
#[derive(Debug, Clone, Default)]
pub struct PairVisitor {
    start: Vec<u32>,
    order: Vec<u32>,
    sorted: Vec<[f64; 2]>,
    cell: Vec<u32>,
}

/// Cells per range of the visitor (the stencil spans `±SUB` cells).
const SUB: usize = 2;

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
    /// most once, in either order — and leaves the test `r² < r_max²` to the caller. Accumulators
    /// that can discard far pairs without a branch (an overflow bin) run faster this way.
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
        let n = positions.len();
        let periods = domain.periods();
        if let Some([lx, ly]) = periods
            && 2.0 * r_max > lx.min(ly)
        {
            return Err(Error::RangeTooLarge {
                range: r_max,
                limit: 0.5 * lx.min(ly),
            });
        }
        if n < 2 {
            return Ok(());
        }
        let folded: Vec<Vec2>;
        let pts: &[Vec2] = if periods.is_some() {
            folded = positions.iter().map(|p| domain.wrap(*p)).collect();
            &folded
        } else {
            positions
        };
        let (lo, extent) = match periods {
            Some([lx, ly]) => (Vec2::zeros(), Vec2::new(lx, ly)),
            None => {
                let (mut lo, mut hi) = (pts[0], pts[0]);
                for p in pts {
                    lo = lo.inf(p);
                    hi = hi.sup(p);
                }
                (lo, hi - lo)
            }
        };
        let side = r_max / SUB as f64;
        let cells_along = |e: f64| ((e / side).floor() as usize).clamp(1, 1 << 12);
        let (nx, ny) = (cells_along(extent.x), cells_along(extent.y));
        if periods.is_some() && (nx < 2 * SUB + 1 || ny < 2 * SUB + 1) {
            // Too few cells for a stencil without repeats: all pairs, minimum image.
            for i in 0..n {
                for j in i + 1..n {
                    let d = domain.displacement(pts[i], pts[j]);
                    each(payload[i], payload[j], d, d.norm_squared());
                }
            }
            return Ok(());
        }
        let (sx, sy) = (
            nx as f64 / extent.x.max(1e-300),
            ny as f64 / extent.y.max(1e-300),
        );
        self.cell.clear();
        self.cell.extend(pts.iter().map(|p| {
            let cx = (((p.x - lo.x) * sx) as usize).min(nx - 1);
            let cy = (((p.y - lo.y) * sy) as usize).min(ny - 1);
            (cy * nx + cx) as u32
        }));
        self.start.clear();
        self.start.resize(nx * ny + 1, 0);
        for &c in &self.cell {
            self.start[c as usize + 1] += 1;
        }
        for c in 0..nx * ny {
            self.start[c + 1] += self.start[c];
        }
        self.order.resize(n, 0);
        let mut fill = self.start.clone();
        for (i, &c) in self.cell.iter().enumerate() {
            self.order[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
        self.sorted.clear();
        self.sorted.extend(
            self.order
                .iter()
                .map(|&i| [pts[i as usize].x, pts[i as usize].y]),
        );
        let load: Vec<P> = self.order.iter().map(|&i| payload[i as usize]).collect();
        let k = SUB as i64;
        for cy in 0..ny as i64 {
            for cx in 0..nx as i64 {
                let a = (cy as usize) * nx + cx as usize;
                let (a0, a1) = (self.start[a] as usize, self.start[a + 1] as usize);
                if a0 == a1 {
                    continue;
                }
                for dy in 0..=k {
                    for dx in -k..=k {
                        if dy == 0 && dx < 0 {
                            continue;
                        }
                        let (mut bx, mut by) = (cx + dx, cy + dy);
                        let mut shift = [0.0, 0.0];
                        match periods {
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
                        let b = (by as usize) * nx + bx as usize;
                        let (b0, b1) = (self.start[b] as usize, self.start[b + 1] as usize);
                        let same = dx == 0 && dy == 0;
                        for s in a0..a1 {
                            let pi = self.sorted[s];
                            let i = load[s];
                            let first = if same { s + 1 } else { b0 };
                            for (pj, &j) in self.sorted[first..b1].iter().zip(&load[first..b1]) {
                                let d =
                                    Vec2::new(pj[0] + shift[0] - pi[0], pj[1] + shift[1] - pi[1]);
                                each(i, j, d, d.x * d.x + d.y * d.y);
                            }
                        }
                    }
                }
            }
        }
        Ok(())
    }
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
