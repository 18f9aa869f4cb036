//! Soft disks: harmonic, `V = Σ_{i<j} (k/2)(σ_i + σ_j − r_ij)²` for `r_ij < σ_i + σ_j`, or with
//! the short-range attraction of the paper's experiment-matched runs ([`PairLaw::Attractive`]).

use swirl_geometry::{Domain, NeighbourList};

use crate::{BlockHessian, Error, Potential, Vec2, check_len};

mod pair_loop;
use pair_loop::{Harmonic, pair_loop};

/// Soft harmonic disks of radii `σ_i` (length) and stiffness `k` (force/length), in domain `D`.
///
/// For a contact at separation `r < σ_i + σ_j` with unit normal `n = (r_j − r_i)/r` the force
/// magnitude is `f = k(σ_i + σ_j − r)`, `F_i = −f n`, `F_j = +f n`, and the off-diagonal Hessian
/// block is `K_ij = −k n⊗n + (f/r) t⊗t` (`t ⊥ n`), `K_ii = −Σ_j K_ij`. The potential keeps a Verlet
/// neighbour list of range `2 max σ` plus a skin (default `0.3·mean σ`), rebuilt only when a disk
/// has moved more than half the skin; it never builds a tessellation.
#[derive(Debug, Clone)]
pub struct SoftDisks<D: Domain> {
    pub(crate) domain: D,
    pub(crate) radii: Vec<f64>,
    /// `min σ_i`, kept as the radii change (the integrator asks for it every step).
    pub(crate) smallest_radius: f64,
    stiffness: f64,
    law: PairLaw,
    pub(crate) list: NeighbourList,
    parallel: Parallel,
    /// Phase-in factors `α_i ∈ [½, 1]` of every cell ([`crate::Resizable::set_phase_in`]), 1
    /// for the mature ones; empty when every pair has the full stiffness.
    pub(crate) phase: Vec<f64>,
    /// The labels given a factor at the last [`crate::Resizable::set_phase_in`].
    pub(crate) young: Vec<usize>,
    /// Incremented whenever the set of cells with `α < 1` may have changed.
    pub(crate) young_epoch: u64,
    /// Incremented whenever `list` is replaced (its build counter starts again).
    pub(crate) list_epoch: u64,
    /// Indices into the list's pairs of those that touch a young cell, for the key
    /// `(list_epoch, list builds, young_epoch)` they were found at.
    young_pairs: Vec<u32>,
    young_pairs_key: Option<(u64, u64, u64)>,
}

/// The force law between two disks at separation `r`, with `a = σ_i + σ_j` and `F > 0`
/// repulsive (force).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum PairLaw {
    /// `F = k(a − r)` for `r < a`, zero beyond: `V = (k/2)(a − r)²`.
    #[default]
    Harmonic,
    /// The soft attractive law of SAMoS's matched runs: `F = k(a − r)` for `r ≤ r_t = εa`,
    /// `F = −k(r_f − r)` for `r_t < r < r_f = (2ε − 1)a`, zero beyond; continuous at `r_t` and
    /// `r_f`. `V = (k/2)(a − r)² − k(ε − 1)²a²` inside `r_t`, `−(k/2)(r_f − r)²` between.
    Attractive {
        /// `ε > 1` (the paper's 1.15).
        epsilon: f64,
    },
}

impl PairLaw {
    /// The range `r_f / a`: 1 (harmonic) or `2ε − 1`.
    pub fn range_factor(&self) -> f64 {
        match *self {
            PairLaw::Harmonic => 1.0,
            PairLaw::Attractive { epsilon } => 2.0 * epsilon - 1.0,
        }
    }

    /// `(V, F, dF/dr)` of a pair at `r` (inside the range) for `a` and stiffness `k`.
    #[inline]
    pub fn pair(&self, a: f64, r: f64, k: f64) -> (f64, f64, f64) {
        match *self {
            PairLaw::Harmonic => (0.5 * k * (a - r) * (a - r), k * (a - r), -k),
            PairLaw::Attractive { epsilon } => {
                let (rt, rf) = (epsilon * a, (2.0 * epsilon - 1.0) * a);
                if r <= rt {
                    let well = k * (epsilon - 1.0) * (epsilon - 1.0) * a * a;
                    (0.5 * k * (a - r) * (a - r) - well, k * (a - r), -k)
                } else {
                    (-0.5 * k * (rf - r) * (rf - r), -k * (rf - r), k)
                }
            }
        }
    }
}

/// Workspace of the parallel force path: the pair list is cut into [`FORCE_BLOCKS`] fixed
/// blocks, each summed into its own force buffer; the buffers are then added in block order. The
/// blocks do not depend on the thread count, so neither do the bits.
#[derive(Debug, Clone, Default)]
struct Parallel {
    buffers: Vec<Vec<Vec2>>,
    energy: Vec<f64>,
}

/// `min σ_i` (∞ for no radii).
pub(crate) fn smallest(radii: &[f64]) -> f64 {
    radii.iter().cloned().fold(f64::INFINITY, f64::min)
}

/// Disks from which forces are computed by the blocked (parallel) path. Below it the plain pair
/// loop; the choice depends on N only, never on the thread count.
pub const PARALLEL_DISKS: usize = 20_000;

/// Fixed number of pair blocks of the parallel path (so at most this many threads share it).
const FORCE_BLOCKS: usize = 2;

/// The neighbour list's skin, in units of the mean radius.
pub const SKIN_FRACTION: f64 = 0.3;

impl SoftDisks<swirl_geometry::PeriodicBox> {
    /// The smallest side of a square periodic box that disks of largest radius `max_radius` and
    /// mean radius `mean_radius` (length) accept: twice the neighbour list's range
    /// `2 max σ + 0.3·mean σ`, so that no disk meets two images of another. A box must exceed it.
    pub fn smallest_box_side(max_radius: f64, mean_radius: f64) -> f64 {
        2.0 * (2.0 * max_radius + SKIN_FRACTION * mean_radius)
    }
}

impl<D: Domain> SoftDisks<D> {
    /// Disks with the given radii (finite, > 0) and stiffness `k` (finite, > 0) in `domain`.
    pub fn new(domain: D, radii: Vec<f64>, stiffness: f64) -> Result<Self, Error> {
        if radii.is_empty() {
            return Err(Error::InvalidParameter {
                name: "number of disks",
                value: 0.0,
                expected: "at least 1",
            });
        }
        if let Some((index, &value)) = radii
            .iter()
            .enumerate()
            .find(|(_, r)| !(r.is_finite() && **r > 0.0))
        {
            return Err(Error::InvalidCellParameter {
                name: "radius",
                index,
                value,
                expected: "finite and positive",
            });
        }
        if !(stiffness.is_finite() && stiffness > 0.0) {
            return Err(Error::InvalidParameter {
                name: "stiffness",
                value: stiffness,
                expected: "finite and positive",
            });
        }
        let max = radii.iter().cloned().fold(0.0, f64::max);
        let mean = radii.iter().sum::<f64>() / radii.len() as f64;
        let mut list = NeighbourList::new(2.0 * max, SKIN_FRACTION * mean)?;
        list.set_reaches(&radii)?;
        Ok(Self {
            domain,
            smallest_radius: smallest(&radii),
            radii,
            stiffness,
            law: PairLaw::Harmonic,
            list,
            parallel: Parallel::default(),
            phase: Vec::new(),
            young: Vec::new(),
            young_epoch: 0,
            list_epoch: 0,
            young_pairs: Vec::new(),
            young_pairs_key: None,
        })
    }

    /// Disks with the soft attractive law ([`PairLaw::Attractive`]) of parameter `epsilon`
    /// (finite, in (1, 2]); the neighbour list reaches `(2ε − 1)·2 max σ`.
    pub fn attractive(
        domain: D,
        radii: Vec<f64>,
        stiffness: f64,
        epsilon: f64,
    ) -> Result<Self, Error> {
        if !(epsilon.is_finite() && epsilon > 1.0 && epsilon <= 2.0) {
            return Err(Error::InvalidParameter {
                name: "epsilon",
                value: epsilon,
                expected: "in (1, 2]: the attraction reaches (2ε − 1)(σ_i + σ_j)",
            });
        }
        let mut d = Self::new(domain, radii, stiffness)?;
        d.law = PairLaw::Attractive { epsilon };
        d.list = d.fresh_list()?;
        Ok(d)
    }

    /// A neighbour list for the current radii: range `2 max σ` times the law's reach, skin
    /// `0.3·mean σ`, each disk reaching `σ_i` times the law's reach ([`Self::sync_reaches`]).
    pub(crate) fn fresh_list(&self) -> Result<NeighbourList, Error> {
        let max = self.radii.iter().cloned().fold(0.0, f64::max);
        let mean = self.radii.iter().sum::<f64>() / self.radii.len() as f64;
        let mut list =
            NeighbourList::new(2.0 * max * self.law.range_factor(), SKIN_FRACTION * mean)?;
        list.set_reaches(&self.reaches())?;
        Ok(list)
    }

    /// Each disk's reach `ρ_i = σ_i` times the law's reach: a pair can interact only closer than
    /// `ρ_i + ρ_j`, so the list keeps only the pairs within `ρ_i + ρ_j + skin` (the paper's
    /// φ = 1 packing: 9157 of the 9535 within `2 max σ + skin`; random positions with radii in
    /// [0.5, 1.5]: half). Pairs left out would add exact zeros: the forces' bits are those of the
    /// uniform range.
    fn reaches(&self) -> Vec<f64> {
        let f = self.law.range_factor();
        self.radii.iter().map(|s| s * f).collect()
    }

    /// Gives the list the current radii's reaches (after cells were added or removed); the
    /// list is rebuilt at its next update.
    pub(crate) fn sync_reaches(&mut self) -> Result<(), Error> {
        let reaches = self.reaches();
        Ok(self.list.set_reaches(&reaches)?)
    }

    /// The stiffness of pair `(i, j)`: `k`, or `k α_ij` while a cell is phasing in, with
    /// `α_ij = α_i + α_j − 1` when both are young (two sisters start at 0) and `α_i α_j`
    /// otherwise (SAMoS's rule).
    #[inline]
    fn pair_stiffness(phase: &[f64], k: f64, i: usize, j: usize) -> f64 {
        if phase.is_empty() {
            return k;
        }
        let (a, b) = (phase[i], phase[j]);
        if a < 1.0 && b < 1.0 {
            k * (a + b - 1.0)
        } else {
            k * (a * b)
        }
    }

    /// The pair law.
    pub fn law(&self) -> PairLaw {
        self.law
    }

    /// The domain.
    pub fn domain(&self) -> &D {
        &self.domain
    }

    /// Radii `σ_i`.
    pub fn radii(&self) -> &[f64] {
        &self.radii
    }

    /// Stiffness `k`.
    pub fn stiffness(&self) -> f64 {
        self.stiffness
    }

    /// How many times the neighbour list has been built.
    pub fn list_builds(&self) -> u64 {
        self.list.builds()
    }

    /// How many pairs the neighbour list holds (those within `ρ_i + ρ_j + skin` at its last
    /// build), each visited by every force evaluation.
    pub fn list_len(&self) -> usize {
        self.list.pairs().len()
    }

    /// Packing fraction `φ = Σ π σ_i² / (Lx Ly)` (overlaps counted twice); `None` in the open plane.
    pub fn packing_fraction(&self) -> Option<f64> {
        let a = self.domain.area()?;
        Some(
            self.radii
                .iter()
                .map(|r| std::f64::consts::PI * r * r)
                .sum::<f64>()
                / a,
        )
    }

    /// Calls `each(i, j, d, r, a, k_ij)` for every pair within the law's reach (`d = r_j − r_i`
    /// minimum image, `a = σ_i + σ_j`, the overlap is `a − r`; `k_ij` the pair's stiffness).
    pub(crate) fn for_contacts(
        &mut self,
        positions: &[Vec2],
        mut each: impl FnMut(usize, usize, Vec2, f64, f64, f64),
    ) -> Result<(), Error> {
        check_len("positions", self.radii.len(), positions.len())?;
        self.list.update(&self.domain, positions)?;
        for &[i, j] in self.list.pairs() {
            let (i, j) = (i as usize, j as usize);
            let d = self.domain.displacement(positions[i], positions[j]);
            let sigma = self.radii[i] + self.radii[j];
            let r2 = d.norm_squared();
            let reach = sigma * self.law.range_factor();
            if r2 < reach * reach {
                let r = r2.sqrt();
                each(
                    i,
                    j,
                    d,
                    r,
                    sigma,
                    Self::pair_stiffness(&self.phase, self.stiffness, i, j),
                );
            }
        }
        Ok(())
    }
}

impl<D: Domain> SoftDisks<D> {
    /// `(d, r, a)` of pair `(i, j)` (`d = r_j − r_i` minimum image, `a = σ_i + σ_j`) when it is
    /// within the law's reach and apart: the same reach test as `for_contacts`
    /// (`r² < (a·reach)²`), so both see the same pairs.
    #[inline]
    fn within_reach(&self, positions: &[Vec2], i: usize, j: usize) -> Option<(Vec2, f64, f64)> {
        let d = self.domain.displacement(positions[i], positions[j]);
        let a = self.radii[i] + self.radii[j];
        let r2 = d.norm_squared();
        let reach = self.law.range_factor();
        if r2 >= (a * reach) * (a * reach) || r2 == 0.0 {
            return None;
        }
        Some((d, r2.sqrt(), a))
    }

    /// The forces of the attractive law at full stiffness (serial; every pair of the list within
    /// reach), returning the energy.
    fn general_forces(&self, positions: &[Vec2], forces: &mut [Vec2]) -> f64 {
        forces.fill(Vec2::zeros());
        let (law, k) = (self.law, self.stiffness);
        let mut e = 0.0;
        for &[i, j] in self.list.pairs() {
            let (i, j) = (i as usize, j as usize);
            let Some((d, r, a)) = self.within_reach(positions, i, j) else {
                continue;
            };
            let (v, f, _) = law.pair(a, r, k);
            e += v;
            // F_j = F·d/r, F_i = −F_j (F > 0 pushes the pair apart).
            let fj = d * (f / r);
            forces[i] -= fj;
            forces[j] += fj;
        }
        e
    }
}

impl<D: Domain + Sync> SoftDisks<D> {
    /// The force loop for large N: [`FORCE_BLOCKS`] fixed blocks of the pair list, each into its
    /// own buffer (in parallel), then the buffers added in order. Same bits on any thread count.
    fn forces_parallel(&mut self, positions: &[Vec2], forces: &mut [Vec2], energy: bool) -> f64 {
        use p3_maybe_rayon::prelude::*;
        let n = self.radii.len();
        let pairs = self.list.pairs();
        let par = &mut self.parallel;
        par.buffers.resize(FORCE_BLOCKS, Vec::new());
        par.energy.resize(FORCE_BLOCKS, 0.0);
        // Blocks by the first disk of each pair (the list is sorted by (i, j)), not by position in
        // the list: which pairs are in the list beyond the cut-off depends on when it was last
        // rebuilt, and such pairs contribute exact zeros, so this split gives bits that depend on
        // the positions alone (a restarted run, with a fresh list, repeats them).
        // A pair belongs to its smaller index, so with labels in random order (as packings give
        // them) a fraction 1 − (1 − i/N)² of the pairs has its first disk below i: the block
        // edges sit where that fraction is b/B, which balances the blocks without looking at the
        // list (whose extra pairs depend on history).
        let bounds: Vec<usize> = (0..=FORCE_BLOCKS)
            .map(|b| {
                let share = b as f64 / FORCE_BLOCKS as f64;
                let first = ((1.0 - (1.0 - share).sqrt()) * n as f64).round() as u32;
                pairs.partition_point(|p| p[0] < first)
            })
            .collect();
        let (domain, radii, k) = (&self.domain, &self.radii, self.stiffness);
        par.buffers
            .par_iter_mut()
            .zip(par.energy.par_iter_mut())
            .enumerate()
            .for_each(|(b, (buf, e))| {
                buf.clear();
                buf.resize(n, Vec2::zeros());
                let disks = Harmonic { domain, radii, k };
                *e = pair_loop(
                    disks,
                    positions,
                    &pairs[bounds[b]..bounds[b + 1]],
                    energy,
                    buf,
                );
            });
        let buffers = &par.buffers;
        forces
            .par_chunks_mut(4096)
            .enumerate()
            .for_each(|(c, out)| {
                let off = c * 4096;
                for (i, f) in out.iter_mut().enumerate() {
                    let mut s = buffers[0][off + i];
                    for b in &buffers[1..] {
                        s += b[off + i];
                    }
                    *f = s;
                }
            });
        0.5 * k * par.energy.iter().sum::<f64>()
    }
}

impl<D: Domain + Sync> SoftDisks<D> {
    /// Forces and energy (0 unless `energy`, for the harmonic law) with every pair at the full
    /// stiffness `k` (the list is up to date).
    fn full_stiffness_forces(
        &mut self,
        positions: &[Vec2],
        forces: &mut [Vec2],
        energy: bool,
    ) -> f64 {
        if self.law != PairLaw::Harmonic {
            return self.general_forces(positions, forces);
        }
        if self.radii.len() >= PARALLEL_DISKS {
            return self.forces_parallel(positions, forces, energy);
        }
        forces.fill(Vec2::zeros());
        let disks = Harmonic {
            domain: &self.domain,
            radii: &self.radii,
            k: self.stiffness,
        };
        let e = pair_loop(disks, positions, self.list.pairs(), energy, forces);
        0.5 * self.stiffness * e
    }

    /// Adds to `forces` the pairs with a newborn cell at stiffness `k(α_ij − 1)`, turning their
    /// full-stiffness forces into `k α_ij` ones (the law is linear in `k`); returns the energy
    /// added. Only the pairs that touch a cell with `α < 1` are visited: their indices in the
    /// list are found again only when the list or the set of young cells has changed.
    fn phase_correction(&mut self, positions: &[Vec2], forces: &mut [Vec2]) -> f64 {
        let key = (self.list_epoch, self.list.builds(), self.young_epoch);
        if self.young_pairs_key != Some(key) {
            let phase = &self.phase;
            self.young_pairs.clear();
            self.young_pairs.extend(
                self.list
                    .pairs()
                    .iter()
                    .enumerate()
                    .filter(|(_, [i, j])| phase[*i as usize] < 1.0 || phase[*j as usize] < 1.0)
                    .map(|(p, _)| p as u32),
            );
            self.young_pairs_key = Some(key);
        }
        let (law, k) = (self.law, self.stiffness);
        let pairs = self.list.pairs();
        let mut e = 0.0;
        for &p in &self.young_pairs {
            let [i, j] = pairs[p as usize];
            let (i, j) = (i as usize, j as usize);
            let Some((d, r, a)) = self.within_reach(positions, i, j) else {
                continue;
            };
            let dk = Self::pair_stiffness(&self.phase, k, i, j) - k;
            let (v, f, _) = law.pair(a, r, dk);
            e += v;
            let fj = d * (f / r);
            forces[i] -= fj;
            forces[j] += fj;
        }
        e
    }
}

impl<D: Domain + Sync> SoftDisks<D> {
    /// [`Potential::forces`], the energy summed only if `energy` (0 otherwise).
    fn forces_with(
        &mut self,
        positions: &[Vec2],
        forces: &mut [Vec2],
        energy: bool,
    ) -> Result<f64, Error> {
        check_len("forces", self.radii.len(), forces.len())?;
        check_len("positions", self.radii.len(), positions.len())?;
        self.list.update(&self.domain, positions)?;
        let e = self.full_stiffness_forces(positions, forces, energy);
        if self.phase.is_empty() {
            return Ok(e);
        }
        Ok(e + self.phase_correction(positions, forces))
    }
}

impl<D: Domain + Sync> Potential for SoftDisks<D> {
    fn len(&self) -> usize {
        self.radii.len()
    }

    fn energy(&mut self, positions: &[Vec2]) -> Result<f64, Error> {
        let mut e = 0.0;
        if self.law != PairLaw::Harmonic || !self.phase.is_empty() {
            let law = self.law;
            self.for_contacts(positions, |_, _, _, r, a, k| e += law.pair(a, r, k).0)?;
            return Ok(e);
        }
        self.for_contacts(positions, |_, _, _, r, a, _| e += (a - r) * (a - r))?;
        Ok(0.5 * self.stiffness * e)
    }

    fn forces(&mut self, positions: &[Vec2], forces: &mut [Vec2]) -> Result<f64, Error> {
        self.forces_with(positions, forces, true)
    }

    fn forces_only(&mut self, positions: &[Vec2], forces: &mut [Vec2]) -> Result<(), Error> {
        self.forces_with(positions, forces, false).map(|_| ())
    }

    fn hessian(&mut self, positions: &[Vec2]) -> Result<BlockHessian, Error> {
        crate::count_hessian();
        let mut h = BlockHessian::zeros(self.radii.len());
        let law = self.law;
        self.for_contacts(positions, |i, j, d, r, a, k| {
            if r == 0.0 {
                return;
            }
            let overlap = a - r;
            let n = d / r;
            // K_ij = F'(r) n⊗n + (F/r) t⊗t with t⊗t = I − n⊗n; harmonic: F' = −k, F = k·overlap.
            let (f_over_r, slope) = match law {
                PairLaw::Harmonic => (k * overlap / r, -k),
                PairLaw::Attractive { .. } => {
                    let (_, f, df) = law.pair(a, r, k);
                    (f / r, df)
                }
            };
            let b = [
                slope * n.x * n.x + f_over_r * (1.0 - n.x * n.x),
                (slope - f_over_r) * n.x * n.y,
                (slope - f_over_r) * n.x * n.y,
                slope * n.y * n.y + f_over_r * (1.0 - n.y * n.y),
            ];
            h.add_pair(i, j, b);
            let minus = b.map(|x| -x);
            h.add_diagonal(i, minus);
            h.add_diagonal(j, minus);
        })?;
        h.compress();
        Ok(h)
    }

    fn contacts(&mut self, positions: &[Vec2]) -> Result<Vec<[u32; 2]>, Error> {
        let mut out = Vec::new();
        self.for_contacts(positions, |i, j, _, _, _, _| out.push([i as u32, j as u32]))?;
        out.sort_unstable();
        Ok(out)
    }

    fn max_stiffness_bound(&mut self, positions: &[Vec2]) -> Result<f64, Error> {
        // K = Σ_c (e_i − e_j)(e_i − e_j)ᵀ ⊗ B_c with ‖B_c‖ = max(k, f/r), so
        // xᵀKx ≤ Σ_c ‖B_c‖ |x_i − x_j|² ≤ 2 max_i Σ_{c∋i} ‖B_c‖ |x|²  (= 2k·z_max at small f/r).
        let k = self.stiffness;
        let mut row = vec![0.0_f64; self.radii.len()];
        let law = self.law;
        self.for_contacts(positions, |i, j, _, r, a, _| {
            // ‖B_c‖ = max(|F'|, |F|/r) = max(k, |F|/r).
            let f = match law {
                PairLaw::Harmonic => k * (a - r),
                PairLaw::Attractive { .. } => law.pair(a, r, k).1.abs(),
            };
            let w = k.max(f / r.max(f64::MIN_POSITIVE));
            row[i] += w;
            row[j] += w;
        })?;
        Ok(2.0 * row.into_iter().fold(0.0, f64::max))
    }

    fn smallest_size(&self) -> f64 {
        self.smallest_radius
    }

    fn resizable(&mut self) -> Option<&mut dyn crate::Resizable> {
        Some(self)
    }
}
