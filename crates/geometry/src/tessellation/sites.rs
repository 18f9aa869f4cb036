//! The points spade triangulates: each cell and, in a periodic box, the images of the cells near
//! its edges, and the walk that reads the periodic triangulation back off spade's.

use spade::{DelaunayTriangulation, HasPosition, Point2, Triangulation};

use super::{Image, circumcentre};
use crate::{Error, Vec2};

/// A point handed to spade: its position, the index of the cell it is (an image of), and the
/// image's shift in periods (zero for a real point). 24 bytes, as without the shift.
#[derive(Clone, Copy)]
pub(crate) struct Site {
    p: Point2<f64>,
    pub(crate) id: u32,
    shift: [i16; 2],
}

impl HasPosition for Site {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.p
    }
}

/// spade rejects non-zero coordinates below 2^-142 in magnitude; they are flushed to zero, which
/// moves a point by less than 2e-43 length units.
#[inline]
pub(crate) fn site(p: Vec2, id: u32) -> Site {
    image_site(p, id, [0, 0])
}

/// [`site`] for the image of cell `id` shifted by `shift` periods.
#[inline]
fn image_site(p: Vec2, id: u32, shift: [i16; 2]) -> Site {
    let flush = |x: f64| if x.abs() < 1e-40 { 0.0 } else { x };
    Site {
        p: Point2::new(flush(p.x), flush(p.y)),
        id,
        shift,
    }
}

/// The real sites and their images within a margin `m` of a box `lx × ly` (shifts in 16 bits:
/// a margin of more than 32767 periods, a box some 10⁹ times longer than wide, is refused
/// rather than filled with millions of images).
pub(super) fn periodic_sites(
    lx: f64,
    ly: f64,
    folded: &[Vec2],
    m: f64,
) -> Result<Vec<Site>, Error> {
    let (kx, ky) = ((m / lx).ceil(), (m / ly).ceil());
    if kx.max(ky) > f64::from(i16::MAX) {
        return Err(Error::InvalidParameter {
            name: "box aspect ratio Lx/Ly",
            value: lx / ly,
            expected: "a box whose ghost margin spans at most 32767 periods (sides within a factor ~1e9 of each other)",
        });
    }
    let (kx, ky) = (kx as i16, ky as i16);
    let mut sites: Vec<Site> = folded
        .iter()
        .enumerate()
        .map(|(i, &p)| site(p, i as u32))
        .collect();
    for (i, &p) in folded.iter().enumerate() {
        // Points farther than m from every edge have no image within the margin.
        if m < p.x && p.x < lx - m && m < p.y && p.y < ly - m {
            continue;
        }
        for sy in -ky..=ky {
            let y = p.y + f64::from(sy) * ly;
            if y < -m || y > ly + m {
                continue;
            }
            for sx in -kx..=kx {
                if sx == 0 && sy == 0 {
                    continue;
                }
                let x = p.x + f64::from(sx) * lx;
                if x < -m || x > lx + m {
                    continue;
                }
                sites.push(image_site(Vec2::new(x, y), i as u32, [sx, sy]));
            }
        }
    }
    Ok(sites)
}

/// What the walk over the real vertices of a periodic triangulation found.
pub(super) struct PeriodicWalk {
    pub(super) neighbours: Vec<Image>,
    pub(super) vertices: Vec<Vec2>,
    pub(super) span: Vec<[u32; 2]>,
    pub(super) walk: Vec<u32>,
    /// The margin the circumdisks of the faces touching real cells need (∞ if a real cell
    /// touches the outer face).
    pub(super) needed: f64,
}

/// Walks the real vertices in spade's order, recording each cell's span. spade lists a vertex's
/// out-edges counter-clockwise, so the face left of out-edge k is the triangle
/// (cell, n_k, n_{k+1}); its circumcentre is computed once, on the first visit, from the sites'
/// coordinates (faces of ghosts alone are never needed). A face touching a real cell whose
/// circumdisk leaves the ghost region (or the outer face) means the margin is too small.
pub(super) fn walk_periodic(
    dt: &DelaunayTriangulation<Site>,
    n: usize,
    [lx, ly]: [f64; 2],
) -> PeriodicWalk {
    let mut around: Vec<Vec2> = Vec::with_capacity(16);
    let mut centres = vec![Vec2::new(f64::NAN, f64::NAN); dt.num_all_faces()];
    let mut nbs: Vec<Image> = Vec::with_capacity(6 * n + 6);
    let mut verts: Vec<Vec2> = Vec::with_capacity(6 * n + 6);
    let mut faces: Vec<usize> = Vec::with_capacity(16);
    let mut span = vec![[0u32, 0u32]; n];
    let mut walk: Vec<u32> = Vec::with_capacity(n);
    let mut needed = 0.0_f64;
    let at = |s: &Site| Vec2::new(s.p.x, s.p.y);
    for v in dt.vertices() {
        let own = *v.data();
        if own.shift != [0, 0] {
            continue;
        }
        let id = own.id as usize;
        let start = nbs.len();
        faces.clear();
        around.clear();
        for e in v.out_edges() {
            let face = e.face();
            if face.is_outer() {
                needed = f64::INFINITY;
            }
            faces.push(face.index());
            let to = *e.to().data();
            nbs.push(Image {
                index: to.id,
                shift: to.shift.map(i32::from),
            });
            around.push(at(&to));
        }
        let d = faces.len();
        let r = at(&own);
        for (k, &f) in faces.iter().enumerate() {
            if centres[f].x.is_nan() && needed.is_finite() {
                let (cc, r2) = circumcentre(r, around[k], around[(k + 1) % d]);
                let rad = r2.sqrt();
                let o = (rad - cc.x)
                    .max(cc.x + rad - lx)
                    .max(rad - cc.y)
                    .max(cc.y + rad - ly);
                needed = needed.max(if o.is_finite() { o } else { f64::INFINITY });
                centres[f] = cc;
            }
            verts.push(centres[f]);
        }
        span[id] = [start as u32, nbs.len() as u32];
        walk.push(id as u32);
    }
    PeriodicWalk {
        neighbours: nbs,
        vertices: verts,
        span,
        walk,
        needed,
    }
}

/// spade's bulk load begins by sorting its input by (squared distance from the input's mean,
/// descending; then x; then y), computing the distance afresh in every comparison. Handing it the
/// sites already in that order, with each key computed once, lets its sort find the input sorted
/// in one pass; the triangulation does not depend on the input order. (The mean spade computes
/// from the new order can differ from ours in the last bit; should that reorder a near tie,
/// spade just sorts as before.)
pub(super) fn presort_for_bulk_load(sites: &mut Vec<Site>) {
    // As spade: the sum of positions in input order times 1/n; distance² = (c − p)·(c − p).
    let (mut cx, mut cy) = (0.0, 0.0);
    for e in sites.iter() {
        (cx, cy) = (cx + e.p.x, cy + e.p.y);
    }
    let inv = 1.0 / sites.len() as f64;
    let (cx, cy) = (cx * inv, cy * inv);
    // Descending distance² (≥ 0, so ordered as its bits), then ascending x, then y.
    let mut order: Vec<(u64, u32)> = sites
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let (dx, dy) = (cx - e.p.x, cy - e.p.y);
            (!(dx * dx + dy * dy).to_bits(), k as u32)
        })
        .collect();
    order.sort_unstable_by(|a, b| {
        let (pa, pb) = (sites[a.1 as usize].p, sites[b.1 as usize].p);
        a.0.cmp(&b.0)
            .then(pa.x.total_cmp(&pb.x))
            .then(pa.y.total_cmp(&pb.y))
    });
    *sites = order.iter().map(|&(_, k)| sites[k as usize]).collect();
}
