//! Snapshots streamed to disk during a run, read back for the analysis: the run holds no
//! trajectory in memory, and a restart from a checkpoint truncates the stream to the snapshots the
//! checkpoint had seen, so nothing is counted twice.
//!
//! Layout (little-endian): magic `SWIRLFR1` (or `SWIRLFR2` when the store keeps orientations),
//! `n: u64`, then fixed-size records `step: u64, 2n position coordinates, 2n velocity
//! components[, n orientations θ_i]` (all `f64` bit patterns).
//!
//! A store of cells that divide ([`FrameStore::create_dividing`]; magic `SWIRLFV1`, or
//! `SWIRLFV2` with orientations) has records of their own sizes, `step: u64, n_k: u64`, the same
//! arrays of `n_k` cells, then their `n_k` ids (`u64`) and radii; its header's `n` is the number
//! of cells that are the same in every record and come first in each (the tracers), which
//! [`FrameStore::read_cells`] reads.

use std::fs::{File, OpenOptions};
use std::io::{BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use swirl_geometry::Vec2;

use crate::error::SceneError;

const MAGIC: &[u8; 8] = b"SWIRLFR1";
/// The magic of a store that keeps each snapshot's orientations too.
const MAGIC_ANGLES: &[u8; 8] = b"SWIRLFR2";
/// The magics of a store of dividing cells (without, with orientations).
const MAGIC_DIVIDING: &[u8; 8] = b"SWIRLFV1";
const MAGIC_DIVIDING_ANGLES: &[u8; 8] = b"SWIRLFV2";
const HEADER: u64 = 16;

/// The `k`-th f64 of a record's bytes.
fn word(b: &[u8], k: usize) -> f64 {
    f64::from_bits(u64::from_le_bytes(
        b[8 * k..8 * k + 8].try_into().expect("8 bytes"),
    ))
}

/// Some cells' series over all snapshots, cell-major ([`FrameStore::read_cells`]).
#[derive(Debug, Clone, Default)]
pub struct CellSeries {
    /// Positions (length), as stored (wrapped into the box).
    pub positions: Vec<Vec2>,
    /// Velocities (length/time).
    pub velocities: Vec<Vec2>,
}

/// Bytes per record of `n` cells, with orientations when `angles`.
fn record_len(n: usize, angles: bool) -> u64 {
    8 + (32 + 8 * u64::from(angles)) * n as u64
}

/// An append-only file of snapshots `(step, positions, velocities[, orientations])` of `n`
/// cells.
#[derive(Debug)]
pub struct FrameStore {
    path: PathBuf,
    /// Cells of every record (fixed records), or the tracers that lead every record.
    n: usize,
    /// Whether each record ends with the `n` orientations.
    angles: bool,
    writer: BufWriter<File>,
    count: u64,
    /// Records of their own sizes: where each starts and how many cells it holds.
    dividing: Option<Records>,
}

/// The records of a store of dividing cells.
#[derive(Debug, Default)]
struct Records {
    offsets: Vec<u64>,
    sizes: Vec<usize>,
}

/// Bytes of a dividing store's record of `n` cells (with their ids and radii).
fn dividing_record_len(n: usize, angles: bool) -> u64 {
    8 + record_len(n, angles) + 16 * n as u64
}

/// One snapshot's positions, velocities and orientations (empty unless kept).
pub type Arrays<'a> = (&'a [Vec2], &'a [Vec2], &'a [f64]);

fn magic_of(dividing: bool, angles: bool) -> &'static [u8; 8] {
    match (dividing, angles) {
        (false, false) => MAGIC,
        (false, true) => MAGIC_ANGLES,
        (true, false) => MAGIC_DIVIDING,
        (true, true) => MAGIC_DIVIDING_ANGLES,
    }
}

fn io(path: &Path, e: std::io::Error) -> SceneError {
    SceneError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

impl FrameStore {
    /// Where record `s` starts, where its arrays start, and how many cells it holds.
    fn record(&self, s: usize) -> (u64, u64, usize) {
        match &self.dividing {
            None => {
                let at = HEADER + s as u64 * record_len(self.n, self.angles);
                (at, at + 8, self.n)
            }
            Some(r) => (r.offsets[s], r.offsets[s] + 16, r.sizes[s]),
        }
    }

    /// A new, empty store (an existing file is replaced); `angles`: each snapshot keeps the
    /// orientations too.
    pub fn create(path: &Path, n: usize, angles: bool) -> Result<Self, SceneError> {
        Self::create_as(path, n, angles, None)
    }

    /// A new, empty store of cells that divide: each record holds the cells of its snapshot,
    /// the `tracers` that never divide nor die first and in the same order every time.
    pub fn create_dividing(path: &Path, tracers: usize, angles: bool) -> Result<Self, SceneError> {
        Self::create_as(path, tracers, angles, Some(Records::default()))
    }

    fn create_as(
        path: &Path,
        n: usize,
        angles: bool,
        dividing: Option<Records>,
    ) -> Result<Self, SceneError> {
        let mut f = File::create(path).map_err(|e| io(path, e))?;
        let magic = magic_of(dividing.is_some(), angles);
        f.write_all(magic).map_err(|e| io(path, e))?;
        f.write_all(&(n as u64).to_le_bytes())
            .map_err(|e| io(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            n,
            angles,
            writer: BufWriter::new(f),
            count: 0,
            dividing,
        })
    }

    /// Reopens a store of `n` cells (with orientations when `angles`), keeping its first `keep`
    /// records and dropping any after them (written after the checkpoint being resumed). Fewer
    /// than `keep` records is an error.
    pub fn resume(path: &Path, n: usize, angles: bool, keep: u64) -> Result<Self, SceneError> {
        Self::resume_as(path, (n, angles, false), keep)
    }

    /// [`FrameStore::resume`] of a store of dividing cells led by `tracers` tracers.
    pub fn resume_dividing(
        path: &Path,
        tracers: usize,
        angles: bool,
        keep: u64,
    ) -> Result<Self, SceneError> {
        Self::resume_as(path, (tracers, angles, true), keep)
    }

    fn resume_as(
        path: &Path,
        (n, angles, dividing): (usize, bool, bool),
        keep: u64,
    ) -> Result<Self, SceneError> {
        let mut f = OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
            .map_err(|e| io(path, e))?;
        let mut head = [0u8; 16];
        f.read_exact(&mut head).map_err(|e| io(path, e))?;
        if &head[..8] != magic_of(dividing, angles)
            || u64::from_le_bytes(head[8..].try_into().expect("8 bytes")) != n as u64
        {
            return Err(SceneError::Resume(format!(
                "{}: not a snapshot file of {n} {}{}; delete the output directory to start over",
                path.display(),
                if dividing { "tracers" } else { "cells" },
                if angles { " with orientations" } else { "" }
            )));
        }
        let len = f.metadata().map_err(|e| io(path, e))?.len();
        let too_few = |have: u64| {
            SceneError::Resume(format!(
                "{}: {have} snapshots on disk but the checkpoint expects {keep}; delete the \
                 output directory to start over",
                path.display()
            ))
        };
        let (end, records) = if dividing {
            let r = scan_records(&mut f, (len, angles), keep, path)?;
            let end = match (r.offsets.last(), r.sizes.last()) {
                (Some(o), Some(&k)) => o + dividing_record_len(k, angles),
                _ => HEADER,
            };
            if (r.offsets.len() as u64) < keep {
                return Err(too_few(r.offsets.len() as u64));
            }
            (end, Some(r))
        } else {
            let have = (len.saturating_sub(HEADER)) / record_len(n, angles);
            if have < keep {
                return Err(too_few(have));
            }
            (HEADER + keep * record_len(n, angles), None)
        };
        f.set_len(end).map_err(|e| io(path, e))?;
        f.seek(SeekFrom::Start(end)).map_err(|e| io(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            n,
            angles,
            writer: BufWriter::new(f),
            count: keep,
            dividing: records,
        })
    }

    /// Appends one snapshot; `angles` (the orientations) are kept when the store keeps them
    /// (and must then hold `n` values), else ignored.
    pub fn push(
        &mut self,
        step: u64,
        positions: &[Vec2],
        velocities: &[Vec2],
        angles: &[f64],
    ) -> Result<(), SceneError> {
        self.push_cells(step, (positions, velocities, angles), None)
    }

    /// [`FrameStore::push`] with the cells' `(ids, radii)`, which a store of dividing cells keeps
    /// (and needs).
    pub fn push_cells(
        &mut self,
        step: u64,
        (positions, velocities, angles): Arrays<'_>,
        cells: Option<(&[u64], &[f64])>,
    ) -> Result<(), SceneError> {
        let k = positions.len();
        let mut buf = Vec::with_capacity(dividing_record_len(k, self.angles) as usize);
        buf.extend_from_slice(&step.to_le_bytes());
        if let Some(r) = &mut self.dividing {
            assert!(k >= self.n, "every record holds the tracers");
            let at = match (r.offsets.last(), r.sizes.last()) {
                (Some(o), Some(&m)) => o + dividing_record_len(m, self.angles),
                _ => HEADER,
            };
            r.offsets.push(at);
            r.sizes.push(k);
            buf.extend_from_slice(&(k as u64).to_le_bytes());
        } else {
            assert_eq!(k, self.n, "one position per cell");
        }
        for v in positions.iter().chain(velocities) {
            buf.extend_from_slice(&v.x.to_bits().to_le_bytes());
            buf.extend_from_slice(&v.y.to_bits().to_le_bytes());
        }
        if self.angles {
            assert_eq!(angles.len(), k, "one orientation per cell");
            for a in angles {
                buf.extend_from_slice(&a.to_bits().to_le_bytes());
            }
        }
        if self.dividing.is_some() {
            let (ids, radii) = cells.expect("a store of dividing cells keeps their ids and radii");
            assert!(
                ids.len() == k && radii.len() == k,
                "one id and radius per cell"
            );
            for id in ids {
                buf.extend_from_slice(&id.to_le_bytes());
            }
            for r in radii {
                buf.extend_from_slice(&r.to_bits().to_le_bytes());
            }
        }
        self.writer.write_all(&buf).map_err(|e| io(&self.path, e))?;
        self.count += 1;
        Ok(())
    }

    /// Snapshots written.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// Flushes and fsyncs (before a checkpoint is written).
    pub fn sync(&mut self) -> Result<(), SceneError> {
        self.writer.flush().map_err(|e| io(&self.path, e))?;
        self.writer
            .get_ref()
            .sync_all()
            .map_err(|e| io(&self.path, e))
    }

    /// The positions and velocities of cells `cells` in every snapshot, cell-major
    /// (`series[j · count + t]` for the `j`-th cell of the range at snapshot `t`), reading only
    /// those cells' bytes of each record; `positions`/`velocities` say which to read (the other
    /// comes back empty).
    pub fn read_cells(
        &mut self,
        cells: std::ops::Range<usize>,
        positions: bool,
        velocities: bool,
    ) -> Result<CellSeries, SceneError> {
        self.sync()?;
        let mut f = File::open(&self.path).map_err(|e| io(&self.path, e))?;
        let (t, k) = (self.count as usize, cells.len());
        let mut out = CellSeries::default();
        let mut buf = vec![0u8; 16 * k];
        assert!(cells.end <= self.n, "the cells read are in every record");
        for (want, velocity, dest) in [
            (positions, false, &mut out.positions),
            (velocities, true, &mut out.velocities),
        ] {
            if !want {
                continue;
            }
            dest.resize(k * t, Vec2::zeros());
            for s in 0..t {
                let (_, body, size) = self.record(s);
                let offset = if velocity { size } else { 0 };
                let at = body + 16 * (offset + cells.start) as u64;
                f.seek(SeekFrom::Start(at)).map_err(|e| io(&self.path, e))?;
                f.read_exact(&mut buf).map_err(|e| io(&self.path, e))?;
                for (j, b) in buf.chunks_exact(16).enumerate() {
                    dest[j * t + s] = Vec2::new(word(b, 0), word(b, 1));
                }
            }
        }
        Ok(out)
    }

    /// Reads every snapshot back in order, calling `each(step, positions, velocities, angles)`
    /// (`angles` empty unless the store keeps orientations).
    pub fn for_each(
        &mut self,
        mut each: impl FnMut(u64, &[Vec2], &[Vec2], &[f64]) -> Result<(), SceneError>,
    ) -> Result<(), SceneError> {
        self.for_each_cells(|step, (p, v, a), _| each(step, p, v, a))
    }

    /// [`FrameStore::for_each`], with each snapshot's `(ids, radii)` in a store of dividing
    /// cells (`None` otherwise).
    pub fn for_each_cells(
        &mut self,
        mut each: impl FnMut(u64, Arrays<'_>, Option<(&[u64], &[f64])>) -> Result<(), SceneError>,
    ) -> Result<(), SceneError> {
        self.sync()?;
        let f = File::open(&self.path).map_err(|e| io(&self.path, e))?;
        let mut r = BufReader::new(f);
        r.seek(SeekFrom::Start(HEADER))
            .map_err(|e| io(&self.path, e))?;
        let (mut buf, mut pos, mut vel, mut angles) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let (mut ids, mut radii) = (Vec::new(), Vec::new());
        for s in 0..self.count as usize {
            let (start, body, n) = self.record(s);
            let extra = if self.dividing.is_some() { 16 * n } else { 0 };
            let len = (body - start) as usize + (record_len(n, self.angles) - 8) as usize + extra;
            buf.resize(len, 0);
            r.read_exact(&mut buf).map_err(|e| io(&self.path, e))?;
            let step = u64::from_le_bytes(buf[..8].try_into().expect("8 bytes"));
            let body = &buf[(body - start) as usize..];
            pos.clear();
            pos.extend((0..n).map(|i| Vec2::new(word(body, 2 * i), word(body, 2 * i + 1))));
            let off = 2 * n;
            vel.clear();
            vel.extend(
                (0..n).map(|i| Vec2::new(word(body, off + 2 * i), word(body, off + 2 * i + 1))),
            );
            angles.clear();
            if self.angles {
                angles.extend((0..n).map(|i| word(body, 4 * n + i)));
            }
            let cells = if self.dividing.is_some() {
                let at = 4 * n + if self.angles { n } else { 0 };
                ids.clear();
                ids.extend((0..n).map(|i| {
                    let b = &body[8 * (at + i)..8 * (at + i) + 8];
                    u64::from_le_bytes(b.try_into().expect("8 bytes"))
                }));
                radii.clear();
                radii.extend((0..n).map(|i| word(body, at + n + i)));
                Some((&ids[..], &radii[..]))
            } else {
                None
            };
            each(step, (&pos, &vel, &angles), cells)?;
        }
        Ok(())
    }
}

/// The offsets and sizes of a dividing store's first `keep` records (fewer if the file ends
/// before them; a record cut short by a kill is not counted).
fn scan_records(
    f: &mut File,
    (len, angles): (u64, bool),
    keep: u64,
    path: &Path,
) -> Result<Records, SceneError> {
    let mut r = Records::default();
    let mut at = HEADER;
    let mut head = [0u8; 16];
    while (r.offsets.len() as u64) < keep && at + 16 <= len {
        f.seek(SeekFrom::Start(at)).map_err(|e| io(path, e))?;
        f.read_exact(&mut head).map_err(|e| io(path, e))?;
        let k = u64::from_le_bytes(head[8..].try_into().expect("8 bytes")) as usize;
        let next = at + dividing_record_len(k, angles);
        if next > len {
            break;
        }
        r.offsets.push(at);
        r.sizes.push(k);
        at = next;
    }
    Ok(r)
}
