//! The harmonic pair loop of [`SoftDisks`](super::SoftDisks): the forces of a sorted pair list
//! in batches whose square roots and divisions the compiler vectorises, the same bits as one
//! pair after another.

use swirl_geometry::Domain;

use crate::Vec2;

/// Pairs whose forces are computed together before any is added (see [`pair_loop`]).
const PAIR_BATCH: usize = 64;

/// Forces of `pairs` added into `forces` (branch-free: a pair that does not touch contributes
/// exactly zero, its overlap clamped at 0); returns `Σ overlap²` when `energy` is asked for (0
/// otherwise).
///
/// The pairs go in batches of [`PAIR_BATCH`]: the batch's differences are gathered, reduced to
/// minimum images and turned into pair forces in loops without calls or stores to shared
/// places, which the compiler vectorises (the square roots and divisions, which bound this
/// loop, go two or four at a time); then the forces are added in list order, with `F_i` held
/// in a register across a run of pairs with the same `i` (the list is sorted by `(i, j)` and
/// `j > i`, so no store can alias it). Every operation is the one a plain pair-by-pair loop
/// does, and each force receives the same terms in the same order: the bits do not depend on
/// the batching.
///
/// With AVX2 where the processor has it: the same operations in the same order, four at a time
/// instead of two (no fused multiply–add, so the same bits).
pub(super) fn pair_loop<D: Domain>(
    disks: Harmonic<'_, D>,
    positions: &[Vec2],
    pairs: &[[u32; 2]],
    energy: bool,
    forces: &mut [Vec2],
) -> f64 {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor supports AVX2, checked on the line above.
        return unsafe { pair_loop_avx2(disks, positions, pairs, energy, forces) };
    }
    pair_loop_portable(disks, positions, pairs, energy, forces)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn pair_loop_avx2<D: Domain>(
    disks: Harmonic<'_, D>,
    positions: &[Vec2],
    pairs: &[[u32; 2]],
    energy: bool,
    forces: &mut [Vec2],
) -> f64 {
    pair_loop_portable(disks, positions, pairs, energy, forces)
}

/// What the harmonic pair loop reads of the disks: the domain, the radii `σ_i` and `k`.
#[derive(Clone, Copy)]
pub(super) struct Harmonic<'a, D> {
    pub(super) domain: &'a D,
    pub(super) radii: &'a [f64],
    pub(super) k: f64,
}

#[inline(always)]
fn pair_loop_portable<D: Domain>(
    Harmonic { domain, radii, k }: Harmonic<'_, D>,
    positions: &[Vec2],
    pairs: &[[u32; 2]],
    energy: bool,
    forces: &mut [Vec2],
) -> f64 {
    let mut e = 0.0;
    let mut b = PairBatch::default();
    for block in pairs.chunks(PAIR_BATCH) {
        let m = block.len();
        for (s, &[i, j]) in block.iter().enumerate() {
            let (pi, pj) = (positions[i as usize], positions[j as usize]);
            b.dx[s] = pj.x - pi.x;
            b.dy[s] = pj.y - pi.y;
            b.a[s] = radii[i as usize] + radii[j as usize];
        }
        domain.reduce_differences(&mut b.dx[..m], &mut b.dy[..m]);
        b.forces(k, m);
        if energy {
            e = b.overlap2[..m].iter().fold(e, |e, o| e + o);
        }
        add_pair_forces(block, &b, forces);
    }
    e
}

/// One batch of [`pair_loop`]: per pair the displacement `d`, `a = σ_i + σ_j`, then the squared
/// overlap and the force on `j`, `f = k·overlap·d/r`.
struct PairBatch {
    dx: [f64; PAIR_BATCH],
    dy: [f64; PAIR_BATCH],
    a: [f64; PAIR_BATCH],
    overlap2: [f64; PAIR_BATCH],
}

impl Default for PairBatch {
    fn default() -> Self {
        Self {
            dx: [0.0; PAIR_BATCH],
            dy: [0.0; PAIR_BATCH],
            a: [0.0; PAIR_BATCH],
            overlap2: [0.0; PAIR_BATCH],
        }
    }
}

impl PairBatch {
    /// The first `m` pairs' squared overlaps, and their forces in place of `dx`, `dy`.
    #[inline(always)]
    fn forces(&mut self, k: f64, m: usize) {
        let (dx, dy) = (&mut self.dx[..m], &mut self.dy[..m]);
        let (a, o2) = (&self.a[..m], &mut self.overlap2[..m]);
        for (((x, y), a), o2) in dx.iter_mut().zip(dy.iter_mut()).zip(a).zip(o2) {
            let r = (*x * *x + *y * *y).sqrt();
            let overlap = (a - r).max(0.0);
            *o2 = overlap * overlap;
            // F_j = k·overlap·d/r, F_i = −F_j (r = 0 with overlap > 0 has no direction: skipped).
            let c = if r > 0.0 { k * overlap / r } else { 0.0 };
            (*x, *y) = (*x * c, *y * c);
        }
    }
}

/// `F_i −= f`, `F_j += f` for each pair `[i, j]` of `block` (sorted by `i`, `j > i`) and its
/// force `f`, in order; `F_i` is kept in a register while `i` repeats.
#[inline(always)]
fn add_pair_forces(block: &[[u32; 2]], batch: &PairBatch, forces: &mut [Vec2]) {
    let Some(&[first, _]) = block.first() else {
        return;
    };
    let (mut held, mut fi) = (first as usize, forces[first as usize]);
    for ((&[i, j], &x), &y) in block.iter().zip(&batch.dx).zip(&batch.dy) {
        let (i, j) = (i as usize, j as usize);
        if i != held {
            forces[held] = fi;
            (held, fi) = (i, forces[i]);
        }
        let f = Vec2::new(x, y);
        fi -= f;
        forces[j] += f;
    }
    forces[held] = fi;
}
