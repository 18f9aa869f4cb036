//! Real-space velocity correlations from pair binning, and the speed distribution.

use swirl_geometry::{Domain, PairVisitor, Vec2};

use crate::Error;

/// A radially binned result: bin centres `r` (length), the mean over snapshots and its standard
/// error, raw and normalised by each snapshot's `⟨|v|²⟩`.
#[derive(Debug, Clone, PartialEq)]
pub struct RadialResult {
    /// Bin centres (only bins that hold pairs in every block).
    pub r: Vec<f64>,
    /// `C_vv(r)` (velocity² units).
    pub mean: Vec<f64>,
    /// Its standard error (block averaging over snapshots).
    pub standard_error: Vec<f64>,
    /// `C_vv(r)/⟨|v|²⟩`, each snapshot normalised by its own mean square velocity.
    pub normalised: Vec<f64>,
    /// Its standard error.
    pub normalised_standard_error: Vec<f64>,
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
    /// bin; bins without pairs in some block are left out.
    pub fn result(&self, centres: &[f64], blocks: usize) -> Result<RadialResult, Error> {
        let t = self.sums.len();
        if blocks < 2 || t < blocks {
            return Err(Error::NotEnoughData {
                what: "snapshots for block averaging",
                have: t,
                need: blocks.max(2),
            });
        }
        let size = t / blocks;
        let mut out = RadialResult {
            r: Vec::new(),
            mean: Vec::new(),
            standard_error: Vec::new(),
            normalised: Vec::new(),
            normalised_standard_error: Vec::new(),
            mean_square_velocity: self.mean_square.iter().sum::<f64>() / t as f64,
            snapshots: t,
        };
        'bins: for (b, &r) in centres.iter().enumerate() {
            let mut raw = Vec::with_capacity(blocks);
            let mut norm = Vec::with_capacity(blocks);
            for k in 0..blocks {
                let range = k * size..(k + 1) * size;
                let c: f64 = self.counts[range.clone()].iter().map(|x| x[b]).sum();
                if c == 0.0 {
                    continue 'bins;
                }
                raw.push(self.sums[range.clone()].iter().map(|x| x[b]).sum::<f64>() / c);
                norm.push(self.normalised[range].iter().map(|x| x[b]).sum::<f64>() / c);
            }
            let stats = |v: &[f64]| {
                let m = v.iter().sum::<f64>() / v.len() as f64;
                let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64;
                (m, (var / v.len() as f64).sqrt())
            };
            let (m, e) = stats(&raw);
            let (mn, en) = stats(&norm);
            out.r.push(r);
            out.mean.push(m);
            out.standard_error.push(e);
            out.normalised.push(mn);
            out.normalised_standard_error.push(en);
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

/// `C_vv(r) = ⟨v_i·v_j⟩` over pairs `i ≠ j` at separation `r` (minimum image), binned in shells of
/// width `bin_width` up to `r_max`, accumulated over snapshots (PHYSICS.md §6). Pairs are found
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

/// Bins of `r` found from `r²` without a square root: a table over `r²` fine enough that each of
/// its cells holds at most one bin edge gives the bin up to one, and one comparison with the
/// squared edge settles it. Bin `bins` is the overflow (`r ≥ r_max`).
#[derive(Debug, Clone)]
struct SquaredBins {
    table: Vec<u32>,
    scale: f64,
    edges2: Vec<f64>,
}

impl SquaredBins {
    fn new(r_max: f64, width: f64, bins: usize) -> Self {
        let r2max = r_max * r_max;
        // Consecutive squared edges are at least width² apart.
        let cells = (2.0 * r2max / (width * width)).ceil() as usize + 2;
        let scale = cells as f64 / r2max;
        let mut table: Vec<u32> = (0..cells)
            .map(|k| (((k as f64 / scale).sqrt() / width) as usize).min(bins - 1) as u32)
            .collect();
        table.push(bins as u32);
        let mut edges2: Vec<f64> = (0..=bins).map(|b| (b as f64 * width).powi(2)).collect();
        edges2[bins] = r2max;
        edges2.push(f64::INFINITY);
        Self {
            table,
            scale,
            edges2,
        }
    }

    #[inline]
    fn bin(&self, r2: f64) -> usize {
        let k = ((r2 * self.scale) as usize).min(self.table.len() - 1);
        let b = self.table[k] as usize;
        b + usize::from(r2 >= self.edges2[b + 1])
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

    /// Adds one snapshot.
    pub fn accumulate(&mut self, positions: &[Vec2], velocities: &[Vec2]) -> Result<(), Error> {
        check_snapshot(positions, velocities)?;
        // One overflow bin takes the candidate pairs beyond r_max, and four interleaved copies of
        // the histogram keep successive additions to one bin (the overflow bin, above all) from
        // waiting on each other. The closure owns copies of everything it reads.
        const COPIES: usize = 4;
        let bins = self.bins;
        let stride = bins + 1;
        let mut acc = vec![[0.0; 2]; COPIES * stride];
        let binning = &self.binning;
        let r2max = self.r_max * self.r_max;
        let out = &mut acc;
        let mut copy = 0;
        self.visitor.for_each_candidate_with(
            &self.domain,
            positions,
            velocities,
            self.r_max,
            move |vi, vj, _, r2| {
                if r2 < r2max {
                    copy = (copy + 1) % COPIES;
                    let a = &mut out[copy * stride + binning.bin(r2)];
                    a[0] += vi.dot(&vj);
                    a[1] += 1.0;
                }
            },
        )?;
        let mut sums = vec![0.0; bins];
        let mut counts = vec![0.0; bins];
        for c in 0..COPIES {
            for b in 0..bins {
                sums[b] += acc[c * stride + b][0];
                counts[b] += acc[c * stride + b][1];
            }
        }
        let msv =
            velocities.iter().map(|v| v.norm_squared()).sum::<f64>() / velocities.len() as f64;
        self.series.push(sums, counts, msv);
        Ok(())
    }

    /// Mean and standard error per bin from `blocks` blocks of consecutive snapshots.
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
    pub fn accumulate(&mut self, velocities: &[Vec2]) -> Result<(), Error> {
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
