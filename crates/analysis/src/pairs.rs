//! Real-space velocity correlations from pair binning, and the speed distribution.

use swirl_geometry::{CellBlock, Domain, PairVisitor, Vec2};

use crate::Error;

/// A radially binned result: bin centres `r` (length), the mean over snapshots and its standard
/// error, raw and normalised by each snapshot's `⟨|v|²⟩`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RadialResult {
    /// Bin centres (length), every bin up to `r_max`.
    pub r: Vec<f64>,
    /// `C_vv(r)` (velocity² units): the mean over the blocks of snapshots whose bin holds pairs;
    /// NaN for a bin without pairs (closer than any two cells come).
    pub mean: Vec<f64>,
    /// Its standard error (block averaging over snapshots; NaN with fewer than two blocks).
    pub standard_error: Vec<f64>,
    /// `C_vv(r)/⟨|v|²⟩`, each snapshot normalised by its own mean square velocity.
    pub normalised: Vec<f64>,
    /// Its standard error.
    pub normalised_standard_error: Vec<f64>,
    /// Pairs counted in each bin over all snapshots used (`0` for an empty bin).
    pub pairs: Vec<f64>,
    /// Blocks of snapshots whose bin holds pairs (the standard error's count).
    pub blocks: Vec<usize>,
    /// `⟨|v|²⟩` over all snapshots.
    pub mean_square_velocity: f64,
    /// Snapshots used.
    pub snapshots: usize,
}

/// Per-snapshot binned sums and counts, reduced at the end by blocks of snapshots.
#[derive(Debug, Clone, Default)]
pub(crate) struct BinnedSeries {
    pub sums: Vec<Vec<f64>>,
    pub normalised: Vec<Vec<f64>>,
    pub counts: Vec<Vec<f64>>,
    pub mean_square: Vec<f64>,
}

impl BinnedSeries {
    pub fn push(&mut self, sums: Vec<f64>, counts: Vec<f64>, mean_square: f64) {
        let inv = if mean_square > 0.0 {
            1.0 / mean_square
        } else {
            0.0
        };
        self.normalised.push(sums.iter().map(|s| s * inv).collect());
        self.sums.push(sums);
        self.counts.push(counts);
        self.mean_square.push(mean_square);
    }

    /// Ratio estimates `Σ sums / Σ counts` per block of consecutive snapshots → mean and SE per
    /// bin; bins without pairs in some block are left out. One block gives the mean with NaN
    /// errors.
    pub fn result(&self, centres: &[f64], blocks: usize) -> Result<RadialResult, Error> {
        let t = self.sums.len();
        if blocks == 0 || t < blocks {
            return Err(Error::NotEnoughData {
                what: "snapshots for block averaging",
                have: t,
                need: blocks.max(1),
            });
        }
        let size = t / blocks;
        let mut out = RadialResult {
            r: Vec::new(),
            mean: Vec::new(),
            standard_error: Vec::new(),
            normalised: Vec::new(),
            normalised_standard_error: Vec::new(),
            pairs: Vec::new(),
            blocks: Vec::new(),
            mean_square_velocity: self.mean_square.iter().sum::<f64>() / t as f64,
            snapshots: t,
        };
        for (b, &r) in centres.iter().enumerate() {
            let mut raw = Vec::with_capacity(blocks);
            let mut norm = Vec::with_capacity(blocks);
            let mut pairs = 0.0;
            for k in 0..blocks {
                let range = k * size..(k + 1) * size;
                let c: f64 = self.counts[range.clone()].iter().map(|x| x[b]).sum();
                pairs += c;
                if c == 0.0 {
                    continue;
                }
                raw.push(self.sums[range.clone()].iter().map(|x| x[b]).sum::<f64>() / c);
                norm.push(self.normalised[range].iter().map(|x| x[b]).sum::<f64>() / c);
            }
            // A bin without pairs has no value (NaN), one with pairs in a single block no error.
            let stats = |v: &[f64]| {
                let k = v.len() as f64;
                let m = v.iter().sum::<f64>() / k;
                let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (k - 1.0);
                match v.len() {
                    0 => (f64::NAN, f64::NAN),
                    1 => (m, f64::NAN),
                    _ => (m, (var / k).sqrt()),
                }
            };
            let (m, e) = stats(&raw);
            let (mn, en) = stats(&norm);
            out.r.push(r);
            out.mean.push(m);
            out.standard_error.push(e);
            out.normalised.push(mn);
            out.normalised_standard_error.push(en);
            out.pairs.push(pairs);
            out.blocks.push(raw.len());
        }
        Ok(out)
    }
}

pub(crate) fn check_snapshot(positions: &[Vec2], velocities: &[Vec2]) -> Result<(), Error> {
    if velocities.len() != positions.len() {
        return Err(Error::LengthMismatch {
            what: "velocities",
            expected: positions.len(),
            got: velocities.len(),
        });
    }
    if positions.is_empty() {
        return Err(Error::NotEnoughData {
            what: "cells in the snapshot",
            have: 0,
            need: 1,
        });
    }
    for (i, (r, v)) in positions.iter().zip(velocities).enumerate() {
        if !(r.x.is_finite() && r.y.is_finite() && v.x.is_finite() && v.y.is_finite()) {
            return Err(Error::NonFinite {
                what: "position or velocity",
                index: i,
            });
        }
    }
    Ok(())
}

pub(crate) fn check_bins(r_max: f64, bin_width: f64) -> Result<usize, Error> {
    if !(r_max.is_finite() && r_max > 0.0 && bin_width.is_finite() && bin_width > 0.0) {
        return Err(Error::InvalidParameter {
            name: "r_max and bin width",
            value: if r_max.is_finite() && r_max > 0.0 {
                bin_width
            } else {
                r_max
            },
            expected: "finite and positive",
        });
    }
    let bins = (r_max / bin_width).ceil() as usize;
    if bins > 1 << 20 {
        return Err(Error::InvalidParameter {
            name: "bin width",
            value: bin_width,
            expected: "at most 2^20 bins up to r_max",
        });
    }
    Ok(bins)
}

/// Fixed parts of a [`VelocityCorrelation`] snapshot (independent of the thread count).
const PARTS: usize = 8;

/// Bins the pairs of one block: `v_i·v_j` and a count into the bin of their separation, the
/// overflow bin for candidates at or beyond `r_max`.
#[inline]
fn bin_block(b: &CellBlock<'_, Vec2>, binning: &SquaredBins, acc: &mut [[f64; 2]]) {
    for (s, (pi, vi)) in b.a.iter().zip(b.a_payload).enumerate() {
        let first = if b.same { s + 1 } else { 0 };
        let (xi, yi) = (pi[0] - b.shift[0], pi[1] - b.shift[1]);
        for (pj, vj) in b.b[first..].iter().zip(&b.b_payload[first..]) {
            let (dx, dy) = (pj[0] - xi, pj[1] - yi);
            let a = &mut acc[binning.bin(dx * dx + dy * dy)];
            a[0] += vi.x * vj.x + vi.y * vj.y;
            a[1] += 1.0;
        }
    }
}

/// `C_vv(r) = ⟨v_i·v_j⟩` over pairs `i ≠ j` at separation `r` (minimum image), binned in shells of
/// width `bin_width` up to `r_max`, accumulated over snapshots (physics §6). Pairs are found
/// with a cell list ([`PairVisitor`]): O(N · density · r_max²) per snapshot, not O(N²).
#[derive(Debug, Clone)]
pub struct VelocityCorrelation<D: Domain> {
    domain: D,
    r_max: f64,
    bin_width: f64,
    bins: usize,
    visitor: PairVisitor,
    series: BinnedSeries,
    binning: SquaredBins,
}

/// Bins of `r` found from `r²`. Bin `b` holds `edge_b ≤ r² < edge_{b+1}` with
/// `edge_b = (b·Δr)²` and `edge_bins = r_max²`; bin `bins` is the overflow (`r ≥ r_max`).
/// Up to a few hundred bins, no square root: a table over `r²`, with cells narrower than the
/// smallest gap between squared edges, holds for each cell the bin of its lowest `r²` and the edge
/// above it, so one look-up and one comparison settle any `r²`. With more bins (the table would
/// grow as bins²) the bin comes from `√r²/Δr`, corrected against the squared edges.
#[derive(Debug, Clone)]
struct SquaredBins {
    /// Per cell: (the next squared edge above the cell's lowest bin, that bin); empty when the
    /// square-root path is used.
    table: Vec<(f64, u32)>,
    scale: f64,
    last: f64,
    edges2: Vec<f64>,
    inv_width: f64,
}

/// `2^52`: adding it to `0 ≤ x < 2^52` leaves `round(x)` in the low mantissa bits.
const ROUND: f64 = 4_503_599_627_370_496.0;

/// Largest table of [`SquaredBins`] (entries).
const TABLE_CELLS: usize = 1 << 17;

impl SquaredBins {
    fn new(r_max: f64, width: f64, bins: usize) -> Self {
        let r2max = r_max * r_max;
        let mut edges2: Vec<f64> = (0..=bins).map(|b| (b as f64 * width).powi(2)).collect();
        edges2[bins] = r2max;
        edges2.push(f64::INFINITY);
        // Consecutive squared edges are at least width² apart; cells are half that.
        let cells = (2.0 * (r_max / width).powi(2)).ceil() + 2.0;
        let mut table = Vec::new();
        let mut scale = 0.0;
        if cells <= TABLE_CELLS as f64 {
            let cells = cells as usize;
            scale = cells as f64 / r2max;
            let mut b = 0;
            for k in 0..cells + 3 {
                // Every r² that lands in cell k (k = round(r²·scale), rounding included) is at
                // least `lo`.
                let lo = ((k as f64 - 0.5) / scale * (1.0 - 1e-12)).max(0.0);
                while edges2[b + 1] <= lo {
                    b += 1;
                }
                table.push((edges2[b + 1], b as u32));
            }
        }
        Self {
            last: table.len().saturating_sub(1) as f64,
            table,
            scale,
            edges2,
            inv_width: 1.0 / width,
        }
    }

    /// The bin of `r²` (finite, ≥ 0).
    #[inline]
    fn bin(&self, r2: f64) -> usize {
        if self.table.is_empty() {
            return self.bin_by_root(r2);
        }
        let x = (r2 * self.scale).min(self.last) + ROUND;
        let (edge, b) = self.table[(x.to_bits() & ((1 << 52) - 1)) as usize];
        b as usize + usize::from(r2 >= edge)
    }

    fn bin_by_root(&self, r2: f64) -> usize {
        let bins = self.edges2.len() - 2;
        let mut b = ((r2.sqrt() * self.inv_width) as usize).min(bins);
        while self.edges2[b] > r2 {
            b -= 1;
        }
        while self.edges2[b + 1] <= r2 {
            b += 1;
        }
        b
    }
}

impl<D: Domain> VelocityCorrelation<D> {
    /// Bins of width `bin_width` (length) up to `r_max` (length; at most half the box).
    pub fn new(domain: D, r_max: f64, bin_width: f64) -> Result<Self, Error> {
        let bins = check_bins(r_max, bin_width)?;
        if let Some([lx, ly]) = domain.periods()
            && 2.0 * r_max > lx.min(ly)
        {
            return Err(Error::InvalidParameter {
                name: "r_max",
                value: r_max,
                expected: "at most half the smallest box side",
            });
        }
        Ok(Self {
            domain,
            r_max,
            bin_width,
            bins,
            visitor: PairVisitor::new(),
            series: BinnedSeries::default(),
            binning: SquaredBins::new(r_max, bin_width, bins),
        })
    }

    /// Bin centres `(k + ½)·Δr`.
    pub fn centres(&self) -> Vec<f64> {
        (0..self.bins)
            .map(|k| (k as f64 + 0.5) * self.bin_width)
            .collect()
    }

    /// Adds one snapshot. The cell rows are split into [`PARTS`] fixed parts, each binned into its
    /// own histogram (in parallel where rayon has threads) and the histograms summed in part
    /// order: the same bits whatever the thread count.
    fn add(&mut self, positions: &[Vec2], velocities: &[Vec2]) -> Result<(), Error> {
        use p3_maybe_rayon::prelude::*;
        check_snapshot(positions, velocities)?;
        let bins = self.bins;
        let binning = &self.binning;
        let blocks = self
            .visitor
            .blocks(&self.domain, positions, velocities, self.r_max)?;
        let rows = blocks.len();
        let per = rows.div_ceil(PARTS).max(1);
        let parts: Vec<Vec<[f64; 2]>> = (0..PARTS)
            .into_par_iter()
            .map(|part| {
                // Sum and count per bin; one overflow bin (index `bins`) takes the candidates
                // beyond r_max, so the inner loop has no branch. Counts are exact in f64.
                let mut acc = vec![[0.0; 2]; bins + 1];
                for row in (part * per).min(rows)..((part + 1) * per).min(rows) {
                    blocks.for_each_block(row, |b| bin_block(&b, binning, &mut acc));
                }
                acc
            })
            .collect();
        let mut sums = vec![0.0; bins];
        let mut counts = vec![0.0; bins];
        for acc in &parts {
            for b in 0..bins {
                sums[b] += acc[b][0];
                counts[b] += acc[b][1];
            }
        }
        let msv =
            velocities.iter().map(|v| v.norm_squared()).sum::<f64>() / velocities.len() as f64;
        self.series.push(sums, counts, msv);
        Ok(())
    }

    /// Mean and standard error per bin from `blocks` blocks of `⌊T/blocks⌋` consecutive
    /// snapshots (the last `T mod blocks` left out); one block gives NaN errors.
    pub fn result(&self, blocks: usize) -> Result<RadialResult, Error> {
        self.series.result(&self.centres(), blocks)
    }
}

/// Normalised histogram of `|v|/sqrt⟨|v|²⟩`, each snapshot scaled by its own mean square velocity.
#[derive(Debug, Clone)]
pub struct SpeedDistribution {
    bin_width: f64,
    counts: Vec<u64>,
    beyond: u64,
    total: u64,
}

/// The speed distribution: bin centres `s`, probability density `p(s)` (`Σ p Δs` = fraction of
/// cells inside the range), and the fraction beyond the last bin.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Distribution {
    /// Bin centres of `s = |v|/sqrt⟨|v|²⟩`.
    pub s: Vec<f64>,
    /// Probability density.
    pub density: Vec<f64>,
    /// Fraction of samples with `s` beyond the range.
    pub beyond: f64,
    /// Number of samples.
    pub samples: u64,
}

impl SpeedDistribution {
    /// `bins` bins over `[0, s_max)`.
    pub fn new(bins: usize, s_max: f64) -> Result<Self, Error> {
        let width = s_max / bins as f64;
        if bins == 0 || !(width.is_finite() && width > 0.0) {
            return Err(Error::InvalidParameter {
                name: "speed histogram range",
                value: s_max,
                expected: "finite and positive, with at least one bin",
            });
        }
        Ok(Self {
            bin_width: width,
            counts: vec![0; bins],
            beyond: 0,
            total: 0,
        })
    }

    /// Adds one snapshot of velocities (all zero: an error, there is no scale).
    fn add(&mut self, velocities: &[Vec2]) -> Result<(), Error> {
        check_snapshot(velocities, velocities)?;
        let msv =
            velocities.iter().map(|v| v.norm_squared()).sum::<f64>() / velocities.len() as f64;
        if msv <= 0.0 {
            return Err(Error::NotEnoughData {
                what: "moving cells (all velocities are zero)",
                have: 0,
                need: 1,
            });
        }
        let scale = 1.0 / (msv.sqrt() * self.bin_width);
        for v in velocities {
            let b = (v.norm() * scale) as usize;
            match self.counts.get_mut(b) {
                Some(c) => *c += 1,
                None => self.beyond += 1,
            }
        }
        self.total += velocities.len() as u64;
        Ok(())
    }

    /// The normalised histogram.
    pub fn result(&self) -> Result<Distribution, Error> {
        if self.total == 0 {
            return Err(Error::NotEnoughData {
                what: "snapshots",
                have: 0,
                need: 1,
            });
        }
        let t = self.total as f64;
        Ok(Distribution {
            s: (0..self.counts.len())
                .map(|k| (k as f64 + 0.5) * self.bin_width)
                .collect(),
            density: self
                .counts
                .iter()
                .map(|&c| c as f64 / (t * self.bin_width))
                .collect(),
            beyond: self.beyond as f64 / t,
            samples: self.total,
        })
    }
}

impl<D: Domain> crate::TrajectoryObservable for VelocityCorrelation<D> {
    fn accumulate(&mut self, snapshot: &crate::Snapshot<'_>) -> Result<(), Error> {
        self.add(snapshot.positions, snapshot.velocities)
    }
}

impl crate::TrajectoryObservable for SpeedDistribution {
    fn accumulate(&mut self, snapshot: &crate::Snapshot<'_>) -> Result<(), Error> {
        self.add(snapshot.velocities)
    }
}

#[cfg(test)]
mod tests {
    use super::SquaredBins;

    /// The table look-up equals the definition (the largest `b` with `edge_b ≤ r²`, overflow at
    /// `r_max²`) everywhere, above all at the edges and one rounding step either side of them.
    #[test]
    fn squared_bins_match_their_definition() {
        for &(r_max, width) in &[
            (25.0_f64, 0.5_f64),
            (6.0, 0.73),
            (1.0, 1.0),
            (3e4, 0.37),
            (1e-3, 1e-4),
            (50.0, 0.01),
        ] {
            let bins = (r_max / width).ceil() as usize;
            let t = SquaredBins::new(r_max, width, bins);
            let mut edges: Vec<f64> = (0..=bins).map(|b| (b as f64 * width).powi(2)).collect();
            edges[bins] = r_max * r_max;
            let exact = |r2: f64| edges.partition_point(|&e| e <= r2) - 1;
            let mut probes = vec![0.0, f64::MIN_POSITIVE, 1e300, f64::MAX];
            for &e in &edges {
                probes.extend([e, e.next_up(), e.next_down().max(0.0), 1.5 * e, 0.999 * e]);
            }
            let mut s = 1u64;
            for _ in 0..20000 {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                probes.push((s >> 11) as f64 / (1u64 << 53) as f64 * 1.2 * r_max * r_max);
            }
            assert_eq!(t.table.is_empty(), bins > 250, "{bins} bins");
            for r2 in probes {
                assert_eq!(
                    t.bin(r2),
                    exact(r2),
                    "r² = {r2:e}, r_max {r_max}, width {width}"
                );
            }
        }
    }
}
