//! Delaunay triangulation and Voronoi tessellation (through `spade`), periodic and open.
//!
//! Tile `i` is the Voronoi cell of generator `r_i`. Its neighbours `n_0, n_1, …` are listed
//! counter-clockwise; tile vertex `k` is the circumcentre of the Delaunay triangle
//! `(r_i, n_k, n_{k+1})`, so the three generators of every vertex are implicit in the neighbour
//! order (see [`Tessellation::vertex_generators`]). In a periodic box a neighbour is an
//! [`Image`]: a cell index with the integer shift of the periodic copy that touches tile `i`, and
//! tile vertices are given in the unwrapped frame around the folded position of `r_i`.

use spade::{DelaunayTriangulation, Point2, Triangulation};

use crate::domain::check_finite;
use crate::{Domain, Error, PeriodicBox, Vec2};

mod sites;
pub(crate) use sites::{Site, site};
use sites::{periodic_sites, presort_for_bulk_load, walk_periodic};

/// A periodic image of a cell: the point `r_index + (shift[0]·Lx, shift[1]·Ly)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Image {
    /// Index of the cell.
    pub index: u32,
    /// Integer box shift of the copy (always `[0, 0]` in the open plane).
    pub shift: [i32; 2],
}

/// Voronoi tessellation of a set of generators, with its dual Delaunay triangulation.
///
/// Built by [`Tessellation::periodic`] or [`Tessellation::open`]. Areas are in length², perimeters
/// in length units.
#[derive(Debug, Clone)]
pub struct Tessellation {
    positions: Vec<Vec2>,
    periods: Option<[f64; 2]>,
    /// Cell `i`'s neighbours are `neighbours[a..b]` for `[a, b] = neighbour_spans[i]` (the spans
    /// follow the triangulation's vertex order, not the cells' indices).
    neighbour_spans: Vec<[u32; 2]>,
    neighbours: Vec<Image>,
    /// Cell `i`'s tile vertices are `vertices[a..b]` for `[a, b] = vertex_spans[i]`.
    vertex_spans: Vec<[u32; 2]>,
    vertices: Vec<Vec2>,
    boundary: Vec<bool>,
    ghost_margin: f64,
    ghosts: usize,
}

/// Circumcentre of the triangle `(a, b, c)`, computed relative to `a`, and its squared radius.
/// Returns non-finite values for a collinear triangle.
#[inline]
pub fn circumcentre(a: Vec2, b: Vec2, c: Vec2) -> (Vec2, f64) {
    let (bx, by) = (b.x - a.x, b.y - a.y);
    let (cx, cy) = (c.x - a.x, c.y - a.y);
    let d = 2.0 * (bx * cy - by * cx);
    let b2 = bx * bx + by * by;
    let c2 = cx * cx + cy * cy;
    let ux = (cy * b2 - by * c2) / d;
    let uy = (bx * c2 - cx * b2) / d;
    (Vec2::new(a.x + ux, a.y + uy), ux * ux + uy * uy)
}

fn check_distinct(positions: &[Vec2]) -> Result<(), Error> {
    let mut order: Vec<u32> = (0..positions.len() as u32).collect();
    let key = |i: u32| (positions[i as usize].x, positions[i as usize].y);
    order.sort_unstable_by(|&a, &b| {
        let (ka, kb) = (key(a), key(b));
        ka.0.total_cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
    });
    for w in order.windows(2) {
        let (a, b) = (positions[w[0] as usize], positions[w[1] as usize]);
        // Compare as numbers, so that -0.0 and 0.0 count as the same point.
        if a.x == b.x && a.y == b.y {
            let (first, second) = (w[0].min(w[1]) as usize, w[0].max(w[1]) as usize);
            return Err(Error::DuplicatePoints {
                first,
                second,
                x: a.x,
                y: a.y,
            });
        }
    }
    Ok(())
}

pub(crate) fn validate(positions: &[Vec2], what: &'static str) -> Result<(), Error> {
    if positions.is_empty() {
        return Err(Error::Empty { what });
    }
    if positions.len() >= u32::MAX as usize / 16 {
        return Err(Error::TooManyPoints { n: positions.len() });
    }
    check_finite(positions)
}

impl Tessellation {
    /// Periodic Voronoi tessellation of `positions` in `domain` (positions are folded into the box
    /// first). Works for any number of points ≥ 1.
    ///
    /// Ghost images of the points within a margin `m` of the box edges are added, starting from
    /// `m = 3·sqrt(Lx·Ly/N)` (three mean spacings, enough for random points in practice); the result is accepted only when every Delaunay triangle touching a
    /// real cell has its circumdisk inside `[−m, Lx+m] × [−m, Ly+m]`, which proves that the triangle
    /// is Delaunay for the infinite periodic point set. Otherwise the margin grows and the
    /// triangulation is rebuilt. Exactly cocircular quadruples (a square lattice) have no unique
    /// triangulation: the tiles and their areas are still unique, but a Voronoi edge of zero length
    /// may appear in the neighbour lists. Where two periodic copies of such a quadruple are split
    /// differently, the one-sided zero-length edges are merged, so that the neighbour relation is
    /// always symmetric.
    pub fn periodic(domain: &PeriodicBox, positions: &[Vec2]) -> Result<Self, Error> {
        validate(positions, "a periodic tessellation")?;
        crate::count_triangulation();
        let folded: Vec<Vec2> = positions.iter().map(|p| domain.wrap(*p)).collect();
        let (lx, ly) = (domain.lx(), domain.ly());
        let n = folded.len();
        if n == 1 {
            return Ok(Self::single(lx, ly, folded[0]));
        }
        let mut margin = 3.0 * (lx * ly / n as f64).sqrt();
        // The margin never needs to exceed the box diagonal by much: with all images within it,
        // every circumdisk of a real triangle (radius ≤ half the diagonal) fits.
        let max_margin = 4.0 * (lx * lx + ly * ly).sqrt() + margin;
        loop {
            match Self::try_periodic(lx, ly, &folded, margin)? {
                Ok(t) => return Ok(t),
                Err(needed) => {
                    if margin >= max_margin {
                        return Err(Error::Incomplete { margin, lx, ly });
                    }
                    // An infinite `needed` (a real cell on the outer face) only says "more".
                    let hint = if needed.is_finite() {
                        1.05 * needed
                    } else {
                        0.0
                    };
                    margin = (1.5 * margin).max(hint).min(max_margin);
                }
            }
        }
    }

    /// One cell in a periodic box: its images form a rectangular lattice (every quadruple
    /// cocircular, so no triangulation is unique); the tile is the box, with the four images
    /// `±x, ±y` as neighbours, counter-clockwise, and the corners `(±Lx/2, ±Ly/2)` as vertices.
    fn single(lx: f64, ly: f64, p: Vec2) -> Self {
        let img = |sx: i32, sy: i32| Image {
            index: 0,
            shift: [sx, sy],
        };
        let (hx, hy) = (0.5 * lx, 0.5 * ly);
        Tessellation {
            positions: vec![p],
            periods: Some([lx, ly]),
            neighbour_spans: vec![[0, 4]],
            neighbours: vec![img(1, 0), img(0, 1), img(-1, 0), img(0, -1)],
            vertex_spans: vec![[0, 4]],
            vertices: vec![
                p + Vec2::new(hx, hy),
                p + Vec2::new(-hx, hy),
                p + Vec2::new(-hx, -hy),
                p + Vec2::new(hx, -hy),
            ],
            boundary: vec![false],
            ghost_margin: 0.0,
            ghosts: 0,
        }
    }

    /// One attempt at a periodic tessellation with ghost margin `m`. `Ok(Err(needed))` asks for a
    /// larger margin, `needed` being the smallest one this attempt has shown to be necessary.
    fn try_periodic(lx: f64, ly: f64, folded: &[Vec2], m: f64) -> Result<Result<Self, f64>, Error> {
        let n = folded.len();
        let mut sites = periodic_sites(lx, ly, folded, m)?;
        let total = sites.len();
        let ghosts = total - n;
        presort_for_bulk_load(&mut sites);
        let dt: DelaunayTriangulation<Site> = DelaunayTriangulation::bulk_load(sites)
            .map_err(|e| Error::Triangulation(format!("{e:?}")))?;
        if dt.num_vertices() != total {
            // spade merged coincident points. Name them if they coincide in the box; otherwise
            // the coordinates are so large that adding a box length does not change them.
            check_distinct(folded)?;
            return Err(Error::Triangulation(format!(
                "spade merged {} of {total} points (coordinates too large for the box size?)",
                total - dt.num_vertices()
            )));
        }
        let w = walk_periodic(&dt, n, [lx, ly]);
        if w.needed > m {
            return Ok(Err(w.needed));
        }
        // Kept in the walk's order: each cell's span says where its entries are.
        let mut t = Tessellation {
            positions: folded.to_vec(),
            periods: Some([lx, ly]),
            neighbour_spans: w.span.clone(),
            neighbours: w.neighbours,
            vertex_spans: w.span,
            vertices: w.vertices,
            boundary: vec![false; n],
            ghost_margin: m,
            ghosts,
        };
        t.merge_one_sided_edges(&w.walk);
        Ok(Ok(t))
    }

    /// Removes neighbour entries that are not reciprocated. This happens only across Voronoi edges
    /// of zero length (an exactly cocircular quadruple split one way in one periodic copy and the
    /// other way in another); removing the entry merges the two coincident tile vertices.
    /// `order` lists the cells in the order their entries are stored, so that the scan reads
    /// memory in sequence.
    fn merge_one_sided_edges(&mut self, order: &[u32]) {
        let n = self.len();
        let scale = self.periods.map_or(1.0, |[lx, ly]| lx.max(ly));
        let tiny2 = (1e-9 * scale).powi(2);
        // An edge whose Voronoi edge has positive length is a unique Delaunay edge, present in
        // both fans (every fan was verified to be Delaunay for the periodic set), so only
        // zero-length edges need the reciprocity look-up.
        let mut drop_entry: Vec<bool> = Vec::new();
        for i in order.iter().map(|&i| i as usize) {
            let verts = self.vertices(i);
            let d = verts.len();
            for (k, nb) in self.neighbours(i).iter().enumerate() {
                // The edge shared with neighbour k joins vertex k−1 and vertex k.
                let previous = if k == 0 { d - 1 } else { k - 1 };
                if (verts[k] - verts[previous]).norm_squared() > tiny2 {
                    continue;
                }
                let back = Image {
                    index: i as u32,
                    shift: [-nb.shift[0], -nb.shift[1]],
                };
                if !self.neighbours(nb.index as usize).contains(&back) {
                    if drop_entry.is_empty() {
                        drop_entry = vec![false; self.neighbours.len()];
                    }
                    drop_entry[self.neighbour_spans[i][0] as usize + k] = true;
                }
            }
        }
        if drop_entry.is_empty() {
            return;
        }
        // Rebuild the arrays (in index order) without the dropped entries. Neighbour k and vertex
        // k−1 go together: vertex k−1 is (i, n_{k−1}, n_k) and coincides with vertex
        // k = (i, n_k, n_{k+1}), whose generators become (i, n_{k−1}, n_{k+1}) once n_k is gone.
        let mut neighbours = Vec::with_capacity(self.neighbours.len());
        let mut vertices = Vec::with_capacity(self.vertices.len());
        let mut spans = Vec::with_capacity(n);
        for i in 0..n {
            let base = self.neighbour_spans[i][0] as usize;
            let first = neighbours.len() as u32;
            let nbs = self.neighbours(i);
            let verts = self.vertices(i);
            let d = nbs.len();
            for k in 0..d {
                if !drop_entry[base + k] {
                    neighbours.push(nbs[k]);
                }
                if !drop_entry[base + (k + 1) % d] {
                    vertices.push(verts[k]);
                }
            }
            spans.push([first, neighbours.len() as u32]);
        }
        self.neighbours = neighbours;
        self.vertices = vertices;
        self.vertex_spans = spans.clone();
        self.neighbour_spans = spans;
    }

    /// Voronoi tessellation of points in the open plane, restricted to the Delaunay triangulation
    /// of their convex hull. Cells on the hull are flagged [`Tessellation::is_boundary`]: their
    /// tiles are open (unbounded), so they list only the vertices of the Delaunay triangles they
    /// belong to, `n_0 … n_{d−1}` run counter-clockwise from one hull neighbour to the other, and
    /// [`Tessellation::area`] and [`Tessellation::perimeter`] return `None` for them. Collinear
    /// input yields no triangles: every cell is a boundary cell with no tile vertices.
    pub fn open(positions: &[Vec2]) -> Result<Self, Error> {
        validate(positions, "an open tessellation")?;
        crate::count_triangulation();
        let n = positions.len();
        let sites: Vec<Site> = positions
            .iter()
            .enumerate()
            .map(|(i, &p)| site(p, i as u32))
            .collect();
        let dt: DelaunayTriangulation<Site> = DelaunayTriangulation::bulk_load_stable(sites)
            .map_err(|e| Error::Triangulation(format!("{e:?}")))?;
        if dt.num_vertices() != n {
            check_distinct(positions)?;
            return Err(Error::Triangulation(format!(
                "spade merged {} of {n} points",
                n - dt.num_vertices()
            )));
        }
        let mut t = Tessellation {
            positions: positions.to_vec(),
            periods: None,
            neighbour_spans: Vec::with_capacity(n),
            neighbours: Vec::with_capacity(6 * n),
            vertex_spans: Vec::with_capacity(n),
            vertices: Vec::with_capacity(6 * n),
            boundary: vec![false; n],
            ghost_margin: 0.0,
            ghosts: 0,
        };
        for v in dt.vertices() {
            let id = v.data().id as usize;
            debug_assert_eq!(id, t.neighbour_spans.len(), "bulk_load_stable keeps order");
            let edges: Vec<_> = v.out_edges().collect();
            let d = edges.len();
            // Start right after an outer face, if there is one, so the open gap comes last.
            let start = edges
                .iter()
                .position(|e| e.face().is_outer())
                .map_or(0, |k| (k + 1) % d.max(1));
            t.boundary[id] = edges.iter().any(|e| e.face().is_outer()) || d == 0;
            let (first_nb, first_vertex) = (t.neighbours.len() as u32, t.vertices.len() as u32);
            for s in 0..d {
                let e = edges[(start + s) % d];
                t.neighbours.push(Image {
                    index: e.to().data().id,
                    shift: [0, 0],
                });
                if let Some(f) = e.face().as_inner() {
                    let [a, b, c] = f.positions();
                    let p = |q: Point2<f64>| Vec2::new(q.x, q.y);
                    t.vertices.push(circumcentre(p(a), p(b), p(c)).0);
                }
            }
            t.neighbour_spans
                .push([first_nb, t.neighbours.len() as u32]);
            t.vertex_spans.push([first_vertex, t.vertices.len() as u32]);
        }
        Ok(t)
    }

    /// Number of cells (generators).
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether the tessellation has no cells (never true for a constructed one).
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Generator positions (folded into the box when periodic).
    pub fn positions(&self) -> &[Vec2] {
        &self.positions
    }

    /// Box periods `(Lx, Ly)`, or `None` in the open plane.
    pub fn periods(&self) -> Option<[f64; 2]> {
        self.periods
    }

    /// Position of a periodic image, `r_index + shift·L`.
    #[inline]
    pub fn image_position(&self, image: Image) -> Vec2 {
        let p = self.positions[image.index as usize];
        match self.periods {
            Some([lx, ly]) => Vec2::new(
                p.x + image.shift[0] as f64 * lx,
                p.y + image.shift[1] as f64 * ly,
            ),
            None => p,
        }
    }

    /// Voronoi neighbours of cell `i` (Delaunay edges), counter-clockwise.
    #[inline]
    pub fn neighbours(&self, i: usize) -> &[Image] {
        let [a, b] = self.neighbour_spans[i];
        &self.neighbours[a as usize..b as usize]
    }

    /// Tile vertices of cell `i`, counter-clockwise; vertex `k` is the circumcentre of
    /// `(r_i, n_k, n_{k+1})` (indices modulo the neighbour count).
    #[inline]
    pub fn vertices(&self, i: usize) -> &[Vec2] {
        let [a, b] = self.vertex_spans[i];
        &self.vertices[a as usize..b as usize]
    }

    /// The three generators `[i, n_k, n_{k+1}]` whose circumcentre is tile vertex `k` of cell `i`,
    /// in counter-clockwise order.
    pub fn vertex_generators(&self, i: usize, k: usize) -> [Image; 3] {
        let nb = self.neighbours(i);
        [
            Image {
                index: i as u32,
                shift: [0, 0],
            },
            nb[k],
            nb[(k + 1) % nb.len()],
        ]
    }

    /// Whether cell `i` lies on the convex hull of an open tessellation (its tile is unbounded).
    #[inline]
    pub fn is_boundary(&self, i: usize) -> bool {
        self.boundary[i]
    }

    /// Area of tile `i` (length²) by the shoelace formula
    /// `A = ½ Σ_k (h_k − r_i) × (h_{k+1} − r_i)`; `None` for an open boundary tile.
    pub fn area(&self, i: usize) -> Option<f64> {
        if self.boundary[i] {
            return None;
        }
        let r = self.positions[i];
        let v = self.vertices(i);
        let mut a = 0.0;
        for k in 0..v.len() {
            let p = v[k] - r;
            let q = v[(k + 1) % v.len()] - r;
            a += p.x * q.y - p.y * q.x;
        }
        Some(0.5 * a)
    }

    /// Perimeter of tile `i` (length), `P = Σ_k |h_{k+1} − h_k|`; `None` for an open boundary tile.
    pub fn perimeter(&self, i: usize) -> Option<f64> {
        if self.boundary[i] {
            return None;
        }
        let v = self.vertices(i);
        Some(
            (0..v.len())
                .map(|k| (v[(k + 1) % v.len()] - v[k]).norm())
                .sum(),
        )
    }

    /// Ghost margin that the periodic construction settled on (0 in the open plane).
    pub fn ghost_margin(&self) -> f64 {
        self.ghost_margin
    }

    /// Number of ghost images the periodic construction used (0 in the open plane).
    pub fn ghost_count(&self) -> usize {
        self.ghosts
    }

    /// Number of Delaunay edges `E` and triangles `F` of the tessellation, counted from the tiles:
    /// `E = Σ_i deg_i / 2`, `F = Σ_i (#vertices_i) / 3` (periodic, or with every cell interior).
    /// On the torus Euler's relation reads `N − E + F = 0`.
    pub fn euler_counts(&self) -> (usize, usize) {
        (self.neighbours.len() / 2, self.vertices.len() / 3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circumcentre_of_right_triangle_is_hypotenuse_midpoint() {
        let (c, r2) = circumcentre(
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(0.0, 4.0),
        );
        assert_eq!(c, Vec2::new(1.0, 2.0));
        assert_eq!(r2, 5.0);
    }

    #[test]
    fn open_square_with_centre() {
        // Four corners of a square and its centre: the centre's tile is the square rotated by 45°
        // with vertices at the edge midpoints... of the Delaunay triangles' circumcentres, i.e.
        // (±1, 0), (0, ±1) for corners at (±1, ±1): area 2, perimeter 4√2.
        let pts = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(-1.0, 1.0),
            Vec2::new(-1.0, -1.0),
            Vec2::new(1.0, -1.0),
        ];
        let t = Tessellation::open(&pts).unwrap();
        assert!(!t.is_boundary(0));
        assert!((1..5).all(|i| t.is_boundary(i)));
        assert!((t.area(0).unwrap() - 2.0).abs() < 1e-15);
        assert!((t.perimeter(0).unwrap() - 4.0 * 2f64.sqrt()).abs() < 1e-15);
        assert_eq!(t.area(1), None);
        // A corner touches two triangles, so its open tile has two vertices and three neighbours.
        assert_eq!(t.neighbours(1).len(), 3);
        assert_eq!(t.vertices(1).len(), 2);
    }

    #[test]
    fn duplicates_are_named() {
        let pts = [
            Vec2::new(0.5, 0.5),
            Vec2::new(1.5, 0.5),
            Vec2::new(0.5, 0.5),
        ];
        let b = PeriodicBox::square(3.0).unwrap();
        assert!(matches!(
            Tessellation::periodic(&b, &pts),
            Err(Error::DuplicatePoints {
                first: 0,
                second: 2,
                ..
            })
        ));
        // Equal modulo the box counts as a duplicate too.
        let pts = [Vec2::new(0.5, 0.5), Vec2::new(3.5, -2.5)];
        assert!(matches!(
            Tessellation::periodic(&b, &pts),
            Err(Error::DuplicatePoints { .. })
        ));
        assert!(matches!(
            Tessellation::open(&[Vec2::new(1.0, 2.0), Vec2::new(1.0, 2.0)]),
            Err(Error::DuplicatePoints { .. })
        ));
    }

    #[test]
    fn single_point_in_periodic_box_fills_it() {
        // One cell's images form a rectangular lattice: its tile is the box itself.
        let b = PeriodicBox::new(2.0, 3.0).unwrap();
        let t = Tessellation::periodic(&b, &[Vec2::new(0.3, 0.4)]).unwrap();
        assert!((t.area(0).unwrap() - 6.0).abs() < 1e-13);
        assert!((t.perimeter(0).unwrap() - 10.0).abs() < 1e-13);
        assert!(t.neighbours(0).iter().all(|nb| nb.index == 0));
        // Four edges of positive length (the lattice is cocircular, so a diagonal of length zero
        // may be listed as well).
        let v = t.vertices(0);
        let d = v.len();
        let edges = (0..d)
            .filter(|&k| (v[k] - v[(k + d - 1) % d]).norm() > 1e-12)
            .count();
        assert_eq!(edges, 4, "{:?}", t.neighbours(0));
    }

    #[test]
    fn needle_boxes_are_refused() {
        // The ghost margin, three mean spacings, is 2e5 periods of the short side.
        let b = PeriodicBox::new(1e-10, 1.0).unwrap();
        let pts = [Vec2::new(0.0, 0.1), Vec2::new(0.0, 0.6)];
        assert!(matches!(
            Tessellation::periodic(&b, &pts),
            Err(Error::InvalidParameter {
                name: "box aspect ratio Lx/Ly",
                ..
            })
        ));
    }

    #[test]
    fn non_finite_and_empty_are_errors() {
        let b = PeriodicBox::square(3.0).unwrap();
        assert!(matches!(
            Tessellation::periodic(&b, &[]),
            Err(Error::Empty { .. })
        ));
        assert!(matches!(
            Tessellation::open(&[Vec2::new(f64::NAN, 0.0)]),
            Err(Error::NonFinitePosition { index: 0, .. })
        ));
        assert!(matches!(
            Tessellation::periodic(&b, &[Vec2::new(0.0, 0.0), Vec2::new(1.0, f64::INFINITY)]),
            Err(Error::NonFinitePosition { index: 1, .. })
        ));
    }
}
