//! Time correlations over all lags at once: the velocity autocorrelation, the mean square
//! displacement and the self-intermediate scattering function (on unwrapped positions, the
//! centre-of-mass drift removed by default), `τ_α`, and the standard errors from blocks of time
//! origins (see the `blocks` module: cells that move together are not taken as independent).
//!
//! Each correlation is computed cell by cell ([`CellCorrelation`]), so a long trajectory of many
//! cells can be streamed from disk in chunks of cells; [`VelocityAutocorrelation`] and
//! [`Displacements`] are the in-memory forms fed snapshot by snapshot.

use p3_maybe_rayon::prelude::*;
use rustfft::num_complex::Complex64;
use swirl_geometry::{Domain, PeriodicBox, Vec2};

use crate::Error;
use crate::blocks::{BlockSums, reduce};

mod waves;
pub use waves::{Relaxation, WaveShell, isotropic_wave_vectors, relaxation_time, wave_shell};

/// The lags of a time correlation and the blocks of its standard errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lags {
    /// Largest lag, in frames.
    pub max_lag: usize,
    /// Time between frames (time units).
    pub dt: f64,
    /// Blocks of consecutive time origins for the standard errors (≥ 2; choose blocks longer
    /// than the correlation time and the lags of interest).
    pub blocks: usize,
}

impl Lags {
    /// Lags `0 … max_lag` frames `dt` apart, with the default 10 blocks.
    pub fn new(max_lag: usize, dt: f64) -> Self {
        Self {
            max_lag,
            dt,
            blocks: 10,
        }
    }

    /// The same lags with `blocks` blocks of time origins.
    pub fn with_blocks(self, blocks: usize) -> Self {
        Self { blocks, ..self }
    }
}

/// Result of a time correlation: lag times (time units), values averaged over cells and time
/// origins, and standard errors from blocks of time origins.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TimeCorrelation {
    /// Lag times `l · dt` (time units).
    pub lag: Vec<f64>,
    /// The correlation.
    pub value: Vec<f64>,
    /// Standard error from the scatter of the block means (zero at lag 0 of the MSD and `F_s`,
    /// whose values there are identities).
    pub standard_error: Vec<f64>,
    /// Blocks of time origins that hold origins at each lag (the standard error's count; `0`
    /// where the error is not from time blocks, as for PIV fields).
    pub blocks: Vec<usize>,
    /// Time origins at each lag, `T − l`.
    pub origins: Vec<usize>,
    /// Cells (or grid points) averaged over.
    pub cells: usize,
}

impl TimeCorrelation {
    /// Divided by its lag-0 value (`⟨v(t)·v(0)⟩/⟨|v|²⟩`).
    pub fn normalised(&self) -> Vec<f64> {
        let c0 = self.value[0];
        self.value.iter().map(|v| v / c0).collect()
    }
}

fn check_series(what: &'static str, expected: usize, series: &[Vec2]) -> Result<(), Error> {
    if series.len() != expected {
        return Err(Error::LengthMismatch {
            what,
            expected,
            got: series.len(),
        });
    }
    if let Some(i) = series
        .iter()
        .position(|v| !(v.x.is_finite() && v.y.is_finite()))
    {
        return Err(Error::NonFinite { what, index: i });
    }
    Ok(())
}

#[derive(Debug, Clone)]
enum Kind {
    Autocorrelation,
    MeanSquareDisplacement,
    SelfIntermediate(Vec<Vec2>),
}

/// Cells whose sums are added together before joining the total: a fixed grouping, so the bits
/// do not depend on the thread count or on how the caller chunks the cells.
const GROUP: usize = 32;

/// One time correlation accumulated cell by cell (the streaming form): each cell's whole series
/// is added once, and only the per-block sums (`blocks × (max_lag + 1)` numbers) are kept.
#[derive(Debug, Clone)]
pub struct CellCorrelation {
    kind: Kind,
    dt: f64,
    total: BlockSums,
    pending: BlockSums,
    cells: usize,
}

impl CellCorrelation {
    fn new(kind: Kind, frames: usize, lags: Lags) -> Result<Self, Error> {
        if !(lags.dt.is_finite() && lags.dt > 0.0) {
            return Err(Error::InvalidParameter {
                name: "time between frames",
                value: lags.dt,
                expected: "finite and positive",
            });
        }
        let total = BlockSums::new(frames, lags.max_lag, lags.blocks)?;
        Ok(Self {
            kind,
            dt: lags.dt,
            pending: total.empty_like(),
            total,
            cells: 0,
        })
    }

    /// `⟨v_i(t0 + t)·v_i(t0)⟩` over cells and time origins; series are velocities
    /// (length/time), `frames` per cell.
    pub fn velocity_autocorrelation(frames: usize, lags: Lags) -> Result<Self, Error> {
        Self::new(Kind::Autocorrelation, frames, lags)
    }

    /// `⟨|r_i(t0 + t) − r_i(t0)|²⟩` (length²); series are unwrapped paths (length), e.g. from
    /// [`cell_path`].
    pub fn mean_square_displacement(frames: usize, lags: Lags) -> Result<Self, Error> {
        Self::new(Kind::MeanSquareDisplacement, frames, lags)
    }

    /// `F_s(q, t) = ⟨cos q·(r_i(t0 + t) − r_i(t0))⟩` averaged over the wave vectors `q`
    /// (1/length) too; series are unwrapped paths.
    pub fn self_intermediate_scattering(
        q: &[Vec2],
        frames: usize,
        lags: Lags,
    ) -> Result<Self, Error> {
        if q.is_empty() {
            return Err(Error::NotEnoughData {
                what: "wave vectors",
                have: 0,
                need: 1,
            });
        }
        if let Some(i) = q.iter().position(|v| !(v.x.is_finite() && v.y.is_finite())) {
            return Err(Error::NonFinite {
                what: "wave vectors",
                index: i,
            });
        }
        Self::new(Kind::SelfIntermediate(q.to_vec()), frames, lags)
    }

    /// Frames per cell series.
    pub fn frames(&self) -> usize {
        self.total.frames()
    }

    /// Cells added so far.
    pub fn cells(&self) -> usize {
        self.cells
    }

    /// Adds one cell's series (`frames` values).
    pub fn add_cell(&mut self, series: &[Vec2]) -> Result<(), Error> {
        self.add_cells(series)
    }

    /// Adds consecutive cells' series laid end to end (`k · frames` values, cell-major), in
    /// parallel over whole groups of cells; the result does not depend on the thread count.
    pub fn add_cells(&mut self, series: &[Vec2]) -> Result<(), Error> {
        let t = self.frames();
        if !series.len().is_multiple_of(t) {
            return Err(Error::LengthMismatch {
                what: "cell series (a whole number of cells × frames)",
                expected: series.len().div_ceil(t) * t,
                got: series.len(),
            });
        }
        for (j, s) in series.chunks(t).enumerate() {
            check_series("cell series", t, s).map_err(|e| shift_index(e, j * t))?;
        }
        let mut rest = series;
        // Fill the open group first, cell by cell.
        while !rest.is_empty() && !self.cells.is_multiple_of(GROUP) {
            let (one, tail) = rest.split_at(t);
            add_one(&self.kind, &mut self.pending, one);
            self.cells += 1;
            rest = tail;
            self.close_group();
        }
        let whole = rest.len() / (t * GROUP) * (t * GROUP);
        let groups: Vec<BlockSums> = rest[..whole]
            .par_chunks(t * GROUP)
            .map(|g| {
                let mut s = self.total.empty_like();
                for one in g.chunks(t) {
                    add_one(&self.kind, &mut s, one);
                }
                s
            })
            .collect();
        for g in &groups {
            self.total.merge(g);
        }
        self.cells += whole / t;
        for one in rest[whole..].chunks(t) {
            add_one(&self.kind, &mut self.pending, one);
            self.cells += 1;
        }
        Ok(())
    }

    fn close_group(&mut self) {
        if self.cells.is_multiple_of(GROUP) {
            self.total.merge(&self.pending);
            self.pending = self.total.empty_like();
        }
    }

    /// The correlation over the cells added.
    pub fn result(&self) -> Result<TimeCorrelation, Error> {
        if self.cells == 0 {
            return Err(Error::NotEnoughData {
                what: "cells",
                have: 0,
                need: 1,
            });
        }
        let mut all = self.total.clone();
        all.merge(&self.pending);
        let (mut value, mut standard_error, blocks) = reduce(&all, self.cells);
        let exact = match self.kind {
            Kind::Autocorrelation => None,
            // The identities at lag 0: no displacement, and |e^{iθ}|² = 1.
            Kind::MeanSquareDisplacement => {
                value.iter_mut().for_each(|v| *v = v.max(0.0));
                Some(0.0)
            }
            Kind::SelfIntermediate(_) => Some(1.0),
        };
        if let Some(v0) = exact {
            value[0] = v0;
            standard_error[0] = 0.0;
        }
        let t = self.frames();
        Ok(TimeCorrelation {
            lag: (0..value.len()).map(|l| l as f64 * self.dt).collect(),
            origins: (0..value.len()).map(|l| t - l).collect(),
            value,
            standard_error,
            blocks,
            cells: self.cells,
        })
    }
}

fn shift_index(e: Error, by: usize) -> Error {
    match e {
        Error::NonFinite { what, index } => Error::NonFinite {
            what,
            index: index + by,
        },
        e => e,
    }
}

/// One cell's contribution to the per-block sums.
fn add_one(kind: &Kind, sums: &mut BlockSums, series: &[Vec2]) {
    let as_complex = |v: &Vec2| Complex64::new(v.x, v.y);
    match kind {
        // Re[(x + iy)(t+l) (x − iy)(t)] = v(t+l)·v(t): both components in one transform.
        Kind::Autocorrelation => {
            let x: Vec<Complex64> = series.iter().map(as_complex).collect();
            sums.add_correlation(&x, 1.0);
        }
        // |r(t+l) − r(t)|² = |r(t+l)|² + |r(t)|² − 2 r(t+l)·r(t), relative to the first frame.
        Kind::MeanSquareDisplacement => {
            let r: Vec<Vec2> = series.iter().map(|p| p - series[0]).collect();
            let sq: Vec<f64> = r.iter().map(|v| v.norm_squared()).collect();
            sums.add_end_sums(&sq, 1.0);
            let x: Vec<Complex64> = r.iter().map(as_complex).collect();
            sums.add_correlation(&x, -2.0);
        }
        Kind::SelfIntermediate(q) => {
            let weight = 1.0 / q.len() as f64;
            for k in q {
                let x: Vec<Complex64> = series
                    .iter()
                    .map(|p| {
                        let (s, c) = k.dot(&(p - series[0])).sin_cos();
                        Complex64::new(c, s)
                    })
                    .collect();
                sums.add_correlation(&x, weight);
            }
        }
    }
}

/// The minimum-image step from `a` to `b` (or the plain difference in the open plane).
fn step(domain: Option<&PeriodicBox>, a: Vec2, b: Vec2) -> Vec2 {
    match domain {
        Some(d) => d.displacement(a, b),
        None => b - a,
    }
}

/// One cell's path from its wrapped positions: unwrapped by minimum-image steps (valid while no
/// cell moves more than half a box between frames), relative to its first position, with the
/// centre-of-mass drift `R(t)` ([`Drift::path`]) subtracted when given:
/// `p(t) = u(t) − u(0) − R(t)` (length).
pub fn cell_path(
    domain: Option<&PeriodicBox>,
    wrapped: &[Vec2],
    drift: Option<&[Vec2]>,
) -> Result<Vec<Vec2>, Error> {
    check_series("positions", wrapped.len(), wrapped)?;
    if let Some(r) = drift {
        check_series("drift", wrapped.len(), r)?;
    }
    let mut u = wrapped.first().copied().unwrap_or_else(Vec2::zeros);
    let u0 = u;
    let mut out = Vec::with_capacity(wrapped.len());
    for (t, p) in wrapped.iter().enumerate() {
        if t > 0 {
            u += step(domain, wrapped[t - 1], *p);
        }
        out.push(match drift {
            Some(r) => (u - u0) - r[t],
            None => u - u0,
        });
    }
    Ok(out)
}

/// The centre-of-mass displacement since the first snapshot, `R(t) = N⁻¹ Σ_j (u_j(t) − u_j(0))`
/// over unwrapped positions `u` (length): the drift that the MSD and `F_s` remove (the paper's
/// analysis does; an active periodic system's centre of mass wanders since `Σ n̂_i ≠ 0`). Fed
/// snapshots in order; keeps `O(N)` numbers.
#[derive(Debug, Clone)]
pub struct Drift {
    domain: Option<PeriodicBox>,
    first: Vec<Vec2>,
    last: Vec<Vec2>,
    unwrapped: Vec<Vec2>,
    path: Vec<Vec2>,
}

impl Drift {
    /// For positions in `domain` (`None`: the open plane).
    pub fn new(domain: Option<PeriodicBox>) -> Self {
        Self {
            domain,
            first: Vec::new(),
            last: Vec::new(),
            unwrapped: Vec::new(),
            path: Vec::new(),
        }
    }

    /// `R(t)` for every snapshot fed (`R(0) = 0`).
    pub fn path(&self) -> &[Vec2] {
        &self.path
    }

    /// Adds one frame of positions; returns the frame unwrapped.
    fn add(&mut self, positions: &[Vec2]) -> Result<&[Vec2], Error> {
        if self.path.is_empty() {
            if positions.is_empty() {
                return Err(Error::NotEnoughData {
                    what: "cells",
                    have: 0,
                    need: 1,
                });
            }
            check_series("positions", positions.len(), positions)?;
            self.first = positions.to_vec();
            self.last = positions.to_vec();
            self.unwrapped = positions.to_vec();
            self.path.push(Vec2::zeros());
            return Ok(&self.unwrapped);
        }
        check_series("positions", self.last.len(), positions)?;
        let d = self.domain.as_ref();
        let mut sum = Vec2::zeros();
        for ((u, a), (b, u0)) in self
            .unwrapped
            .iter_mut()
            .zip(&self.last)
            .zip(positions.iter().zip(&self.first))
        {
            *u += step(d, *a, *b);
            sum += *u - u0;
        }
        self.last.copy_from_slice(positions);
        self.path.push(sum / positions.len() as f64);
        Ok(&self.unwrapped)
    }
}

impl crate::TrajectoryObservable for Drift {
    fn accumulate(&mut self, snapshot: &crate::Snapshot<'_>) -> Result<(), Error> {
        crate::snapshot::refuse_ids(snapshot)?;
        self.add(snapshot.positions).map(|_| ())
    }
}

/// Cells per chunk when an in-memory trajectory is handed to [`CellCorrelation`].
const CHUNK: usize = 256;

/// Feeds frame-major series to `c` in chunks of cells, each cell's series made by `series`.
fn feed_cells(
    c: &mut CellCorrelation,
    cells: usize,
    mut series: impl FnMut(usize) -> Result<Vec<Vec2>, Error>,
) -> Result<(), Error> {
    let mut buf = Vec::new();
    for start in (0..cells).step_by(CHUNK) {
        buf.clear();
        for j in start..(start + CHUNK).min(cells) {
            buf.extend(series(j)?);
        }
        c.add_cells(&buf)?;
    }
    Ok(())
}

/// Velocity autocorrelation `⟨v_i(t0 + t)·v_i(t0)⟩` averaged over cells and all time origins, for
/// every lag up to `max_lag` frames. Keeps the velocity series (16 bytes per cell and frame); for
/// trajectories too large for memory, stream cells into [`CellCorrelation`].
#[derive(Debug, Clone, Default)]
pub struct VelocityAutocorrelation {
    frames: Vec<Vec<Vec2>>,
}

impl VelocityAutocorrelation {
    /// An empty accumulator.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds the velocities of one frame (all frames equally spaced in time).
    fn add(&mut self, velocities: &[Vec2]) -> Result<(), Error> {
        let n = self.frames.first().map_or(velocities.len(), Vec::len);
        if n == 0 {
            return Err(Error::NotEnoughData {
                what: "cells",
                have: 0,
                need: 1,
            });
        }
        check_series("velocities", n, velocities)?;
        self.frames.push(velocities.to_vec());
        Ok(())
    }

    /// The correlation for `lags` (frames `lags.dt` apart).
    pub fn result(&self, lags: Lags) -> Result<TimeCorrelation, Error> {
        let t = self.frames.len();
        let mut c = CellCorrelation::velocity_autocorrelation(t, lags)?;
        let n = self.frames[0].len();
        feed_cells(&mut c, n, |j| {
            Ok(self.frames.iter().map(|f| f[j]).collect())
        })?;
        c.result()
    }
}

/// Unwrapped trajectories for the mean square displacement and the self-intermediate scattering
/// function. Positions may come folded into a periodic box: each step is taken as the minimum
/// image of the change since the previous frame (valid while no cell moves more than half a box
/// between frames), so a cell crossing the box is followed correctly. The centre-of-mass drift
/// is removed unless [`Displacements::keep_drift`] says otherwise.
#[derive(Debug, Clone)]
pub struct Displacements {
    drift: Drift,
    remove_drift: bool,
    unwrapped: Vec<Vec<Vec2>>,
}

impl Displacements {
    /// For positions in `domain` (`None`: the open plane), drift removed.
    pub fn new(domain: Option<PeriodicBox>) -> Self {
        Self {
            drift: Drift::new(domain),
            remove_drift: true,
            unwrapped: Vec::new(),
        }
    }

    /// The same accumulator, keeping (`true`) or removing (`false`) the centre-of-mass drift.
    pub fn keep_drift(self, keep: bool) -> Self {
        Self {
            remove_drift: !keep,
            ..self
        }
    }

    /// Adds one frame of positions (wrapped or not).
    fn add(&mut self, positions: &[Vec2]) -> Result<(), Error> {
        let u = self.drift.add(positions)?;
        self.unwrapped.push(u.to_vec());
        Ok(())
    }

    /// The unwrapped trajectory (frame-major), drift included.
    pub fn unwrapped(&self) -> &[Vec<Vec2>] {
        &self.unwrapped
    }

    /// The centre-of-mass drift `R(t)` (see [`Drift`]).
    pub fn drift(&self) -> &[Vec2] {
        self.drift.path()
    }

    fn feed(&self, mut c: CellCorrelation) -> Result<TimeCorrelation, Error> {
        let n = self.unwrapped.first().map_or(0, Vec::len);
        let drift = self.remove_drift.then(|| self.drift.path());
        feed_cells(&mut c, n, |j| {
            let u0 = self.unwrapped[0][j];
            Ok(self
                .unwrapped
                .iter()
                .zip(0..)
                .map(|(f, t)| match drift {
                    Some(r) => (f[j] - u0) - r[t],
                    None => f[j] - u0,
                })
                .collect())
        })?;
        c.result()
    }

    /// Mean square displacement `⟨|r(t0 + t) − r(t0)|²⟩` (length²) over cells and time origins.
    pub fn mean_square_displacement(&self, lags: Lags) -> Result<TimeCorrelation, Error> {
        let t = self.unwrapped.len();
        self.feed(CellCorrelation::mean_square_displacement(t, lags)?)
    }

    /// Self-intermediate scattering `F_s(q, t) = ⟨N⁻¹ Σ_j e^{iq·(r_j(t0+t) − r_j(t0))}⟩` averaged
    /// over time origins and over the given wave vectors (those of one shell, [`wave_shell`], or
    /// a set of directions of the same |q|); real part.
    pub fn self_intermediate_scattering(
        &self,
        q: &[Vec2],
        lags: Lags,
    ) -> Result<TimeCorrelation, Error> {
        let t = self.unwrapped.len();
        self.feed(CellCorrelation::self_intermediate_scattering(q, t, lags)?)
    }
}

impl crate::TrajectoryObservable for VelocityAutocorrelation {
    fn accumulate(&mut self, snapshot: &crate::Snapshot<'_>) -> Result<(), Error> {
        crate::snapshot::refuse_ids(snapshot)?;
        self.add(snapshot.velocities)
    }
}

impl crate::TrajectoryObservable for Displacements {
    fn accumulate(&mut self, snapshot: &crate::Snapshot<'_>) -> Result<(), Error> {
        crate::snapshot::refuse_ids(snapshot)?;
        self.add(snapshot.positions)
    }
}
