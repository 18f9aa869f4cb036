//! Lawson's flips of a kept [`Mesh`]: every interior edge whose opposite corner lies strictly
//! inside the other triangle's circumcircle is flipped until none does, and in the open plane
//! the convex hull followed as cells join and leave it.

use robust::{incircle, orient2d};

use super::{FanEntry, Mesh, NONE, RebuildReason, add, coord, sub};
use crate::Vec2;
use crate::details::Image;

impl Mesh {
    /// Lawson's flip algorithm; the number of flips, or why it cannot be used.
    pub(super) fn flip_to_delaunay(&mut self, positions: &[Vec2]) -> Result<usize, RebuildReason> {
        self.update_corners(positions);
        let changes = if self.domain.is_none() {
            self.repair_hull(positions)?
        } else {
            0
        };
        for c in &self.corners {
            if orient2d(coord(c[0]), coord(c[1]), coord(c[2])) <= 0.0 {
                return Err(RebuildReason::Inverted);
            }
        }
        let mut stack = std::mem::take(&mut self.stack);
        stack.clear();
        for (t, adj) in self.adjacent.iter().enumerate() {
            for (e, &(u, _)) in adj.iter().enumerate() {
                if u != NONE && (t as u32) < u {
                    stack.push((t as u32, e as u8));
                }
            }
        }
        let limit = 10 * self.triangles.len() + 100;
        let mut flips = 0;
        let result = loop {
            let Some((t, e)) = stack.pop() else {
                break Ok(flips + changes);
            };
            match self.flip_if_illegal(positions, t as usize, e as usize, &mut stack) {
                Ok(false) => {}
                Ok(true) => {
                    flips += 1;
                    if flips > limit {
                        break Err(RebuildReason::Degenerate);
                    }
                }
                Err(r) => break Err(r),
            }
        };
        self.stack = stack;
        result
    }

    /// Open meshes only: follows changes of the convex hull. A triangle on the hull whose apex has
    /// crossed the hull edge is removed (the apex joins the hull); wherever the hull turns concave
    /// at a cell, the triangle closing the dent is added (the cell leaves the hull). Returns the
    /// number of such changes; anything else is left to the orientation check.
    fn repair_hull(&mut self, positions: &[Vec2]) -> Result<usize, RebuildReason> {
        let mut changes = 0;
        let mut remove = vec![false; self.triangles.len()];
        let mut any = false;
        for (t, c) in self.corners.iter().enumerate() {
            if orient2d(coord(c[0]), coord(c[1]), coord(c[2])) > 0.0 {
                continue;
            }
            let hull: Vec<usize> = (0..3).filter(|&e| self.adjacent[t][e].0 == NONE).collect();
            if hull.len() == 1 && self.closed[self.triangles[t][hull[0]].index as usize] {
                remove[t] = true;
                any = true;
                changes += 1;
            } else {
                return Err(RebuildReason::Inverted);
            }
        }
        // A fan that no longer links up means the hull changed in a way the local updates do not
        // follow (in a handful of cells, removing one hull triangle can split a fan).
        if any {
            self.remove_triangles(&remove);
            self.build_fans().map_err(|_| RebuildReason::HullChanged)?;
        }
        for _pass in 0..16 {
            let mut touched = vec![false; self.n];
            let mut added = 0;
            for b in 0..self.n {
                if self.closed[b] || touched[b] || self.fan(b).is_empty() {
                    continue;
                }
                let fan = self.fan(b);
                let (first, last) = (fan[0], fan[fan.len() - 1]);
                let (t0, k0) = (first.triangle as usize, first.corner as usize);
                let (t1, k1) = (last.triangle as usize, last.corner as usize);
                let a = self.triangles[t0][(k0 + 1) % 3];
                let c = self.triangles[t1][(k1 + 2) % 3];
                if touched[a.index as usize] || touched[c.index as usize] {
                    continue;
                }
                let (pa, pb, pc) = (
                    positions[a.index as usize],
                    positions[b],
                    positions[c.index as usize],
                );
                if orient2d(coord(pb), coord(pa), coord(pc)) >= 0.0 {
                    continue;
                }
                // b's fan spans more than π: close it with the triangle (b, c, a). Its edge a→b is
                // the twin of b's clockwise hull edge, b→c of its counter-clockwise one.
                let t = self.triangles.len() as u32;
                let me = Image {
                    index: b as u32,
                    shift: [0, 0],
                };
                self.triangles.push([me, c, a]);
                self.corners.push([pb, pc, pa]);
                let e0 = (k0 + 2) % 3;
                let e1 = (k1 + 1) % 3;
                self.adjacent
                    .push([(NONE, 0), (t0 as u32, e0 as u8), (t1 as u32, e1 as u8)]);
                self.adjacent[t0][e0] = (t, 1);
                self.adjacent[t1][e1] = (t, 2);
                for x in [a.index as usize, b, c.index as usize] {
                    touched[x] = true;
                }
                added += 1;
            }
            if added == 0 {
                // Each change was local and plausible, but several together (a hull edge that
                // turned over, close points swapping) can fold the mesh: accept only an embedding.
                if changes > 0 && !self.is_embedded(positions) {
                    return Err(RebuildReason::HullChanged);
                }
                return Ok(changes);
            }
            changes += added;
            self.build_fans().map_err(|_| RebuildReason::HullChanged)?;
        }
        Err(RebuildReason::HullChanged)
    }

    /// Whether an open mesh whose triangles are all counter-clockwise is a proper triangulation of
    /// a convex region: every closed fan winds once around its cell, and the hull is one convex
    /// loop that winds once. Winding numbers are counted as crossings of the +x direction by
    /// vectors that turn counter-clockwise by less than π per step, so no trigonometry is needed.
    fn is_embedded(&self, positions: &[Vec2]) -> bool {
        let turns = |dirs: &mut dyn Iterator<Item = Vec2>| {
            let v: Vec<Vec2> = dirs.collect();
            let d = v.len();
            let mut w = 0;
            for k in 0..d {
                let (p, q) = (v[k], v[(k + 1) % d]);
                if p.x * q.y - p.y * q.x < 0.0 {
                    return 0;
                }
                if p.y < 0.0 && q.y >= 0.0 {
                    w += 1;
                }
            }
            w
        };
        let mut next = vec![NONE; self.n];
        let mut hull = 0;
        for i in 0..self.n {
            let fan = self.fan(i);
            if fan.is_empty() {
                return false;
            }
            let r = positions[i];
            let nb = |f: &FanEntry, o: usize| {
                self.triangles[f.triangle as usize][(f.corner as usize + o) % 3].index
            };
            if self.closed[i] {
                let mut dirs = fan.iter().map(|f| positions[nb(f, 1) as usize] - r);
                if turns(&mut dirs) != 1 {
                    return false;
                }
            } else {
                next[i] = nb(&fan[0], 1);
                hull += 1;
            }
        }
        // The hull loop, b → first neighbour of b, visits every hull cell once.
        let Some(start) = (0..self.n).find(|&i| next[i] != NONE) else {
            return false;
        };
        let mut chain = vec![start];
        let mut b = next[start] as usize;
        while b != start {
            if next[b] == NONE || chain.len() > hull {
                return false;
            }
            chain.push(b);
            b = next[b] as usize;
        }
        if chain.len() != hull {
            return false;
        }
        let m = chain.len();
        let mut edges = (0..m).map(|k| positions[chain[(k + 1) % m]] - positions[chain[k]]);
        turns(&mut edges) == 1
    }

    /// Drops the flagged triangles; their neighbours' edges become hull edges.
    fn remove_triangles(&mut self, remove: &[bool]) {
        let mut map = vec![NONE; remove.len()];
        let mut k = 0;
        for (t, &r) in remove.iter().enumerate() {
            if !r {
                map[t] = k;
                k += 1;
            }
        }
        fn keep<T>(v: &mut Vec<T>, remove: &[bool]) {
            let mut t = 0;
            v.retain(|_| {
                t += 1;
                !remove[t - 1]
            });
        }
        keep(&mut self.triangles, remove);
        keep(&mut self.corners, remove);
        keep(&mut self.adjacent, remove);
        for adj in &mut self.adjacent {
            for slot in adj.iter_mut() {
                if slot.0 != NONE {
                    *slot = if remove[slot.0 as usize] {
                        (NONE, 0)
                    } else {
                        (map[slot.0 as usize], slot.1)
                    };
                }
            }
        }
    }

    /// Flips edge `e` of triangle `t` if the opposite corner of its neighbour lies strictly inside
    /// `t`'s circumcircle; pushes the four outer edges when it does.
    fn flip_if_illegal(
        &mut self,
        positions: &[Vec2],
        t: usize,
        e: usize,
        stack: &mut Vec<(u32, u8)>,
    ) -> Result<bool, RebuildReason> {
        let (u, f) = self.adjacent[t][e];
        if u == NONE {
            return Ok(false);
        }
        let (u, f) = (u as usize, f as usize);
        if u == t {
            return Err(RebuildReason::Degenerate);
        }
        let tt = self.triangles[t];
        let tu = self.triangles[u];
        // t = (a, b, c) from corner e; u's corners f+2 ≡ b and f+1 ≡ c; d = u's corner f.
        let (a, b, c) = (tt[e], tt[(e + 1) % 3], tt[(e + 2) % 3]);
        let offset = sub(b.shift, tu[(f + 2) % 3].shift);
        let d = Image {
            index: tu[f].index,
            shift: add(tu[f].shift, offset),
        };
        let ct = self.corners[t];
        let (pa, pb, pc) = (ct[e], ct[(e + 1) % 3], ct[(e + 2) % 3]);
        let pd = self.image_position(positions, d);
        if incircle(coord(pa), coord(pb), coord(pc), coord(pd)) <= 0.0 {
            return Ok(false);
        }
        // Outer edges before the flip, and their slots after it:
        //   t's edge opposite c (a→b) → t' edge 2;  t's edge opposite b (c→a) → u' edge 1;
        //   u's edge opposite c (b→d) → t' edge 0;  u's edge opposite b (d→c) → u' edge 0.
        let old = [
            ((t, (e + 2) % 3), (t, 2)),
            ((t, (e + 1) % 3), (u, 1)),
            ((u, (f + 1) % 3), (t, 0)),
            ((u, (f + 2) % 3), (u, 0)),
        ];
        let outer = old.map(|((x, g), _)| self.adjacent[x][g]);
        self.triangles[t] = [a, b, d];
        self.triangles[u] = [a, d, c];
        self.corners[t] = [pa, pb, pd];
        self.corners[u] = [pa, pd, pc];
        self.adjacent[t][1] = (u as u32, 2);
        self.adjacent[u][2] = (t as u32, 1);
        for (k, &(_, (x, g))) in old.iter().enumerate() {
            let (y, h) = outer[k];
            // A neighbour that was itself one of the flipped edges moves with it.
            let target = old
                .iter()
                .find(|((ox, og), _)| (*ox as u32, *og as u8) == (y, h))
                .map_or((y, h), |(_, (nx, ng))| (*nx as u32, *ng as u8));
            self.adjacent[x][g] = target;
            if target.0 != NONE {
                self.adjacent[target.0 as usize][target.1 as usize] = (x as u32, g as u8);
            }
            stack.push((x as u32, g as u8));
        }
        Ok(true)
    }
}
