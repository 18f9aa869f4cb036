//! A Delaunay triangulation kept between time steps and repaired locally by edge flips.
//!
//! [`Mesh`] stores the triangles of the Delaunay triangulation (periodic or open) as triples of
//! [`Image`]s whose shifts refer to the caller's *unfolded* positions: corner `c` of a triangle
//! sits at `r_c + shift·L`. Nothing is ever folded back into the box, so cells may wander out of
//! it freely while the topology stays valid. [`Mesh::repair`] brings the triangulation up to date
//! after the positions have moved: it checks every triangle's orientation (and, in the open plane,
//! the convexity of the hull) with Shewchuk's robust predicates, then runs Lawson's algorithm —
//! every interior edge whose opposite corner lies strictly inside the circumcircle of the other
//! triangle is flipped, until none does. A triangulation that every edge test passes is the
//! Delaunay triangulation. Where flips cannot fix the topology (an inverted triangle, a change of
//! the convex hull, a tiny periodic system whose triangle borders itself) the mesh is rebuilt from
//! scratch with `spade`; [`Mesh::stats`] counts flips and rebuilds.

use std::collections::HashMap;

use robust::{Coord, orient2d};
use spade::{DelaunayTriangulation, Triangulation};

use crate::details::Image;
use crate::domain::check_finite;
use crate::tessellation::{site, validate};
use crate::{Error, PeriodicBox, Tessellation, Vec2};

mod flips;

const NONE: u32 = u32::MAX;

/// One corner of one triangle: an entry of a cell's fan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FanEntry {
    /// Triangle index into [`Mesh::triangles`].
    pub triangle: u32,
    /// Which corner (0, 1, 2) of the triangle is the cell.
    pub corner: u8,
}

/// What [`Mesh`] has done since it was built.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MeshStats {
    /// Calls to [`Mesh::repair`].
    pub repairs: u64,
    /// Edge flips performed by those calls.
    pub flips: u64,
    /// Rebuilds from scratch (the construction itself not counted).
    pub rebuilds: u64,
}

/// What one call to [`Mesh::repair`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Repair {
    /// The triangulation was still Delaunay.
    Unchanged,
    /// This many edge flips restored it.
    Flipped(usize),
    /// It was rebuilt from scratch, for the reason given.
    Rebuilt(RebuildReason),
}

/// Why [`Mesh::repair`] had to rebuild.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RebuildReason {
    /// A triangle turned clockwise or degenerate (a cell crossed an edge within one step, or
    /// positions were folded into the box by the caller).
    Inverted,
    /// The convex hull of an open point set changed.
    HullChanged,
    /// A configuration flips cannot handle (a periodic system so small that a triangle borders
    /// itself, or more flips than any valid repair needs).
    Degenerate,
}

/// Delaunay triangulation of `N` cells (periodic or open) that survives between steps: corners
/// are images of the caller's unfolded positions, [`Mesh::repair`] restores the Delaunay property
/// after the cells move (Lawson flips with robust predicates, local hull updates in the open
/// plane) and rebuilds with `spade` only where flips cannot work.
///
/// Triangles are counter-clockwise. Edge `e` of a triangle joins its corners `e+1` and `e+2`
/// (mod 3). The fan of a cell lists the triangles around it counter-clockwise; for a cell on the
/// hull of an open mesh it runs from one hull edge to the other.
#[derive(Debug, Clone)]
pub struct Mesh {
    domain: Option<PeriodicBox>,
    n: usize,
    triangles: Vec<[Image; 3]>,
    corners: Vec<[Vec2; 3]>,
    adjacent: Vec<[(u32, u8); 3]>,
    fan_offsets: Vec<u32>,
    fans: Vec<FanEntry>,
    closed: Vec<bool>,
    stats: MeshStats,
    stack: Vec<(u32, u8)>,
}

#[inline]
fn coord(p: Vec2) -> Coord<f64> {
    Coord { x: p.x, y: p.y }
}

#[inline]
fn sub(a: [i32; 2], b: [i32; 2]) -> [i32; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

#[inline]
fn add(a: [i32; 2], b: [i32; 2]) -> [i32; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

/// `r_index + shift·L` (just `r_index` in the open plane).
#[inline]
fn image(domain: Option<&PeriodicBox>, positions: &[Vec2], c: Image) -> Vec2 {
    let p = positions[c.index as usize];
    match domain {
        Some(b) => Vec2::new(
            p.x + c.shift[0] as f64 * b.lx(),
            p.y + c.shift[1] as f64 * b.ly(),
        ),
        None => p,
    }
}

fn degenerate(what: &str) -> Error {
    Error::Triangulation(format!(
        "the Delaunay triangulation is not unique here ({what}): four or more points are exactly \
         cocircular; displace the positions by a tiny random amount (1e-9 of the spacing)"
    ))
}

impl Mesh {
    /// Periodic Delaunay triangulation of `positions` (any values: they are not folded; corner
    /// shifts refer to them as given) in `domain`, built with `spade` through
    /// [`Tessellation::periodic`].
    ///
    /// Exactly cocircular configurations whose periodic copies `spade` splits differently have no
    /// consistent triangulation and are an error.
    pub fn periodic(domain: &PeriodicBox, positions: &[Vec2]) -> Result<Self, Error> {
        let tess = Tessellation::periodic(domain, positions)?;
        let (lx, ly) = (domain.lx(), domain.ly());
        // folded_c = r_c + o_c·L exactly up to rounding.
        let fold: Vec<[i32; 2]> = positions
            .iter()
            .zip(tess.positions())
            .map(|(r, f)| {
                [
                    ((f.x - r.x) / lx).round() as i32,
                    ((f.y - r.y) / ly).round() as i32,
                ]
            })
            .collect();
        let raw = |img: Image| Image {
            index: img.index,
            shift: add(img.shift, fold[img.index as usize]),
        };
        let mut tris: Vec<[Image; 3]> = Vec::with_capacity(6 * positions.len());
        for i in 0..positions.len() {
            let nb = tess.neighbours(i);
            if nb.len() < 3 || tess.vertices(i).len() != nb.len() {
                return Err(degenerate("a tile with fewer than three edges"));
            }
            let me = raw(Image {
                index: i as u32,
                shift: [0, 0],
            });
            for k in 0..nb.len() {
                tris.push(canonical([me, raw(nb[k]), raw(nb[(k + 1) % nb.len()])]));
            }
        }
        tris.sort_unstable();
        tris.dedup();
        if tris.len() != 2 * positions.len() {
            return Err(degenerate("triangle count differs from 2N"));
        }
        Self::from_triangles(Some(*domain), positions, tris)
    }

    /// Delaunay triangulation of `positions` in the open plane (their convex hull), built with
    /// `spade`. Needs at least three points that are not all collinear.
    pub fn open(positions: &[Vec2]) -> Result<Self, Error> {
        validate(positions, "an open mesh")?;
        crate::count_triangulation();
        let n = positions.len();
        let sites = positions
            .iter()
            .enumerate()
            .map(|(i, &p)| site(p, i as u32))
            .collect();
        let dt: DelaunayTriangulation<crate::tessellation::Site> =
            DelaunayTriangulation::bulk_load_stable(sites)
                .map_err(|e| Error::Triangulation(format!("{e:?}")))?;
        if dt.num_vertices() != n {
            return Err(Error::Triangulation(format!(
                "spade merged {} of {n} points (duplicates?)",
                n - dt.num_vertices()
            )));
        }
        if dt.num_inner_faces() == 0 {
            return Err(Error::Triangulation(
                "all points are collinear: there is no triangle".into(),
            ));
        }
        let mut tris = Vec::with_capacity(dt.num_inner_faces());
        for f in dt.inner_faces() {
            let v = f.vertices();
            let img = |k: usize| Image {
                index: v[k].data().id,
                shift: [0, 0],
            };
            let mut t = [img(0), img(1), img(2)];
            let p = |c: Image| coord(positions[c.index as usize]);
            if orient2d(p(t[0]), p(t[1]), p(t[2])) < 0.0 {
                t.swap(1, 2);
            }
            tris.push(t);
        }
        Self::from_triangles(None, positions, tris)
    }

    fn from_triangles(
        domain: Option<PeriodicBox>,
        positions: &[Vec2],
        triangles: Vec<[Image; 3]>,
    ) -> Result<Self, Error> {
        let n = positions.len();
        // Directed edge a → b, keyed by (a, b, shift of b relative to a).
        let mut edges: HashMap<(u32, u32, [i32; 2]), (u32, u8)> =
            HashMap::with_capacity(3 * triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            for e in 0..3 {
                let (a, b) = (tri[(e + 1) % 3], tri[(e + 2) % 3]);
                let key = (a.index, b.index, sub(b.shift, a.shift));
                if edges.insert(key, (t as u32, e as u8)).is_some() {
                    return Err(degenerate("an edge with three triangles"));
                }
            }
        }
        let mut adjacent = vec![[(NONE, 0u8); 3]; triangles.len()];
        for (t, tri) in triangles.iter().enumerate() {
            for e in 0..3 {
                let (a, b) = (tri[(e + 1) % 3], tri[(e + 2) % 3]);
                match edges.get(&(b.index, a.index, sub(a.shift, b.shift))) {
                    Some(&twin) => adjacent[t][e] = twin,
                    None if domain.is_some() => return Err(degenerate("an edge without twin")),
                    None => {}
                }
            }
        }
        let mut mesh = Mesh {
            domain,
            n,
            triangles,
            corners: Vec::new(),
            adjacent,
            fan_offsets: Vec::new(),
            fans: Vec::new(),
            closed: Vec::new(),
            stats: MeshStats::default(),
            stack: Vec::new(),
        };
        mesh.build_fans()?;
        mesh.update_corners(positions);
        Ok(mesh)
    }

    fn update_corners(&mut self, positions: &[Vec2]) {
        let domain = self.domain;
        self.corners.clear();
        self.corners.extend(
            self.triangles
                .iter()
                .map(|t| t.map(|c| image(domain.as_ref(), positions, c))),
        );
    }

    /// Orders the corners of every cell counter-clockwise around it.
    fn build_fans(&mut self) -> Result<(), Error> {
        let n = self.n;
        let mut count = vec![0u32; n + 1];
        for tri in &self.triangles {
            for c in tri {
                count[c.index as usize + 1] += 1;
            }
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        // A starting corner per cell: on the hull, the one whose clockwise edge (edge k+2) is a
        // hull edge, so the walk covers the whole open fan.
        let mut start = vec![(NONE, 0u8); n];
        for (t, tri) in self.triangles.iter().enumerate() {
            for (k, c) in tri.iter().enumerate() {
                let s = &mut start[c.index as usize];
                let on_hull = self.adjacent[t][(k + 2) % 3].0 == NONE;
                if s.0 == NONE || on_hull {
                    *s = (t as u32, k as u8);
                }
            }
        }
        self.fans.clear();
        self.fans.resize(
            count[n] as usize,
            FanEntry {
                triangle: NONE,
                corner: 0,
            },
        );
        self.closed.clear();
        self.closed.resize(n, true);
        for i in 0..n {
            let (lo, hi) = (count[i] as usize, count[i + 1] as usize);
            let (t0, k0) = start[i];
            if lo == hi {
                self.closed[i] = false;
                continue;
            }
            let (mut t, mut k) = (t0, k0);
            let mut m = lo;
            loop {
                if m == hi {
                    return Err(degenerate("a fan that does not close"));
                }
                self.fans[m] = FanEntry {
                    triangle: t,
                    corner: k,
                };
                m += 1;
                let (u, f) = self.adjacent[t as usize][(k as usize + 1) % 3];
                if u == NONE {
                    self.closed[i] = false;
                    break;
                }
                // t's corner k is u's corner f+1.
                (t, k) = (u, ((f + 1) % 3));
                if (t, k) == (t0, k0) {
                    break;
                }
            }
            if m != hi {
                return Err(degenerate("a cell whose triangles form two fans"));
            }
        }
        self.fan_offsets = count;
        Ok(())
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether the mesh has no cells (never true for a constructed one).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The periodic box, or `None` in the open plane.
    pub fn domain(&self) -> Option<&PeriodicBox> {
        self.domain.as_ref()
    }

    /// Triangles, counter-clockwise; corner `c` sits at `r_c + shift·L`.
    pub fn triangles(&self) -> &[[Image; 3]] {
        &self.triangles
    }

    /// The triangles around cell `i`, counter-clockwise. In the fan's entry `m = (t, k)`, the
    /// corners `k+1` and `k+2` of triangle `t` are the cell's neighbours `n_m` and `n_{m+1}`.
    #[inline]
    pub fn fan(&self, i: usize) -> &[FanEntry] {
        &self.fans[self.fan_offsets[i] as usize..self.fan_offsets[i + 1] as usize]
    }

    /// Whether the fan of cell `i` closes around it (always in a periodic mesh; in the open plane
    /// for cells not on the hull).
    #[inline]
    pub fn is_closed(&self, i: usize) -> bool {
        self.closed[i]
    }

    /// Corner positions `r_index + shift·L` of every triangle, at the positions of the last build
    /// or [`Mesh::repair`].
    pub fn corner_positions(&self) -> &[[Vec2; 3]] {
        &self.corners
    }

    /// Position of a corner, `r_index + shift·L`.
    #[inline]
    pub fn image_position(&self, positions: &[Vec2], c: Image) -> Vec2 {
        image(self.domain.as_ref(), positions, c)
    }

    /// Directed edges `(a, b, shift_b − shift_a)` of all triangles, sorted. They do not depend on
    /// the frame of each triangle, so two meshes of the same positions have equal lists exactly
    /// when their triangulations are equal.
    pub fn directed_edges(&self) -> Vec<(u32, u32, [i32; 2])> {
        let mut out: Vec<_> = self
            .triangles
            .iter()
            .flat_map(|t| {
                (0..3).map(move |e| {
                    let (a, b) = (t[(e + 1) % 3], t[(e + 2) % 3]);
                    (a.index, b.index, sub(b.shift, a.shift))
                })
            })
            .collect();
        out.sort_unstable();
        out
    }

    /// Delaunay edges as sorted, distinct index pairs `[i, j]`, `i < j` (edges between two images
    /// of one cell are left out).
    pub fn edges(&self) -> Vec<[u32; 2]> {
        let mut out: Vec<[u32; 2]> = self
            .triangles
            .iter()
            .flat_map(|t| {
                (0..3).filter_map(move |e| {
                    let (a, b) = (t[(e + 1) % 3].index, t[(e + 2) % 3].index);
                    (a != b).then_some([a.min(b), a.max(b)])
                })
            })
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Counters of repairs, flips and rebuilds.
    pub fn stats(&self) -> MeshStats {
        self.stats
    }

    /// Brings the triangulation up to date with `positions` (the same cells, moved continuously
    /// since the last call): flips where possible, rebuilds where not. Afterwards it is the
    /// Delaunay triangulation of `positions`.
    pub fn repair(&mut self, positions: &[Vec2]) -> Result<Repair, Error> {
        if positions.len() != self.n {
            return Err(Error::InvalidParameter {
                name: "number of positions",
                value: positions.len() as f64,
                expected: "equal to the number of cells of the mesh",
            });
        }
        check_finite(positions)?;
        self.stats.repairs += 1;
        let outcome = match self.flip_to_delaunay(positions) {
            Ok(0) => return Ok(Repair::Unchanged),
            Ok(flips) => {
                self.stats.flips += flips as u64;
                match self.build_fans() {
                    Ok(()) => return Ok(Repair::Flipped(flips)),
                    Err(_) => RebuildReason::Degenerate,
                }
            }
            Err(reason) => reason,
        };
        let stats = self.stats;
        *self = match &self.domain {
            Some(b) => Mesh::periodic(b, positions)?,
            None => Mesh::open(positions)?,
        };
        self.stats = MeshStats {
            rebuilds: stats.rebuilds + 1,
            ..stats
        };
        Ok(Repair::Rebuilt(outcome))
    }
}

/// The representative of a periodic triangle: rotated and translated so that the smallest
/// `(index, shift)` tuple comes first with shift zero.
fn canonical(t: [Image; 3]) -> [Image; 3] {
    (0..3)
        .map(|r| {
            let s = t[r].shift;
            [t[r], t[(r + 1) % 3], t[(r + 2) % 3]].map(|c| Image {
                index: c.index,
                shift: sub(c.shift, s),
            })
        })
        .min()
        .expect("three rotations")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_with_centre_has_four_triangles_and_flips_back() {
        let mut pts = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(-1.0, 1.0),
            Vec2::new(-1.0, -1.0),
            Vec2::new(1.0, -1.0),
        ];
        let mut m = Mesh::open(&pts).unwrap();
        assert_eq!(m.triangles().len(), 4);
        assert!(m.is_closed(0));
        assert_eq!(m.fan(0).len(), 4);
        assert!((1..5).all(|i| !m.is_closed(i)));
        // Moving the centre a little keeps the topology.
        pts[0] = Vec2::new(0.1, -0.05);
        assert_eq!(m.repair(&pts).unwrap(), Repair::Unchanged);
        // Moving it just out of the square, across the edge between (1, 1) and (1, −1), changes
        // the hull: the crossed triangle goes, the centre joins the hull, no rebuild.
        pts[0] = Vec2::new(1.2, 0.0);
        assert!(matches!(m.repair(&pts).unwrap(), Repair::Flipped(_)));
        assert_eq!(m.stats().rebuilds, 0);
        assert!(!m.is_closed(0));
        assert_eq!(m.edges(), Mesh::open(&pts).unwrap().edges());
        // Back inside, then far out (several changes at once): still the fresh triangulation.
        for p in [
            Vec2::new(0.1, 0.1),
            Vec2::new(5.0, 0.3),
            Vec2::new(-0.2, 0.0),
        ] {
            pts[0] = p;
            m.repair(&pts).unwrap();
            assert_eq!(m.edges(), Mesh::open(&pts).unwrap().edges(), "{p:?}");
        }
    }

    #[test]
    fn quadrilateral_flip() {
        // The circumcircle of (0,0), (2,0), (1,1) is centred at (1,0) with radius 1: with the
        // fourth point at (1,−3) the diagonal is 0–1; moving it to (1,−0.5), inside the circle,
        // requires the flip to 2–3.
        let mut pts = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, -3.0),
        ];
        let mut m = Mesh::open(&pts).unwrap();
        assert_eq!(m.edges(), vec![[0, 1], [0, 2], [0, 3], [1, 2], [1, 3]]);
        pts[3] = Vec2::new(1.0, -0.5);
        assert_eq!(m.repair(&pts).unwrap(), Repair::Flipped(1));
        assert_eq!(m.edges(), vec![[0, 2], [0, 3], [1, 2], [1, 3], [2, 3]]);
        assert_eq!(m.edges(), Mesh::open(&pts).unwrap().edges());
    }
}
