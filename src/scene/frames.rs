//! Snapshots streamed to disk during a run, read back for the analysis: the run holds no
//! trajectory in memory, and a restart from a checkpoint truncates the stream to the snapshots the
//! checkpoint had seen, so nothing is counted twice.
//!
//! Layout (little-endian): magic `SWIRLFR1` (or `SWIRLFR2` when the store keeps orientations),
//! `n: u64`, then fixed-size records `step: u64, 2n position coordinates, 2n velocity
//! components[, n orientations θ_i]` (all `f64` bit patterns).

use std::fs::{File, OpenOptions};
use std::io::{BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use swirl_geometry::Vec2;

use super::SceneError;

const MAGIC: &[u8; 8] = b"SWIRLFR1";
/// The magic of a store that keeps each snapshot's orientations too.
const MAGIC_ANGLES: &[u8; 8] = b"SWIRLFR2";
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
    n: usize,
    /// Whether each record ends with the `n` orientations.
    angles: bool,
    writer: BufWriter<File>,
    count: u64,
}

fn io(path: &Path, e: std::io::Error) -> SceneError {
    SceneError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

impl FrameStore {
    fn record_len(&self) -> u64 {
        record_len(self.n, self.angles)
    }

    /// A new, empty store (an existing file is replaced); `angles`: each snapshot keeps the
    /// orientations too.
    pub fn create(path: &Path, n: usize, angles: bool) -> Result<Self, SceneError> {
        let mut f = File::create(path).map_err(|e| io(path, e))?;
        let magic = if angles { MAGIC_ANGLES } else { MAGIC };
        f.write_all(magic).map_err(|e| io(path, e))?;
        f.write_all(&(n as u64).to_le_bytes())
            .map_err(|e| io(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            n,
            angles,
            writer: BufWriter::new(f),
            count: 0,
        })
    }

    /// Reopens a store of `n` cells (with orientations when `angles`), keeping its first `keep`
    /// records and dropping any after them (written after the checkpoint being resumed). Fewer
    /// than `keep` records is an error.
    pub fn resume(path: &Path, n: usize, angles: bool, keep: u64) -> Result<Self, SceneError> {
        let mut f = OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
            .map_err(|e| io(path, e))?;
        let mut head = [0u8; 16];
        f.read_exact(&mut head).map_err(|e| io(path, e))?;
        let magic = if angles { MAGIC_ANGLES } else { MAGIC };
        if &head[..8] != magic
            || u64::from_le_bytes(head[8..].try_into().expect("8 bytes")) != n as u64
        {
            return Err(SceneError::Resume(format!(
                "{}: not a snapshot file of {n} cells{}; delete the output directory to start over",
                path.display(),
                if angles { " with orientations" } else { "" }
            )));
        }
        let len = f.metadata().map_err(|e| io(path, e))?.len();
        let have = (len.saturating_sub(HEADER)) / record_len(n, angles);
        if have < keep {
            return Err(SceneError::Resume(format!(
                "{}: {have} snapshots on disk but the checkpoint expects {keep}; delete the \
                 output directory to start over",
                path.display()
            )));
        }
        let end = HEADER + keep * record_len(n, angles);
        f.set_len(end).map_err(|e| io(path, e))?;
        f.seek(SeekFrom::Start(end)).map_err(|e| io(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            n,
            angles,
            writer: BufWriter::new(f),
            count: keep,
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
        let mut buf = Vec::with_capacity(self.record_len() as usize);
        buf.extend_from_slice(&step.to_le_bytes());
        for v in positions.iter().chain(velocities) {
            buf.extend_from_slice(&v.x.to_bits().to_le_bytes());
            buf.extend_from_slice(&v.y.to_bits().to_le_bytes());
        }
        if self.angles {
            assert_eq!(angles.len(), self.n, "one orientation per cell");
            for a in angles {
                buf.extend_from_slice(&a.to_bits().to_le_bytes());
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
        for (want, offset, dest) in [
            (positions, 0, &mut out.positions),
            (velocities, self.n, &mut out.velocities),
        ] {
            if !want {
                continue;
            }
            dest.resize(k * t, Vec2::zeros());
            for s in 0..t {
                let at = HEADER + s as u64 * self.record_len() + 8;
                let at = at + 16 * (offset + cells.start) as u64;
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
        self.sync()?;
        let f = File::open(&self.path).map_err(|e| io(&self.path, e))?;
        let mut r = BufReader::new(f);
        r.seek(SeekFrom::Start(HEADER))
            .map_err(|e| io(&self.path, e))?;
        let mut buf = vec![0u8; self.record_len() as usize];
        let mut pos = vec![Vec2::zeros(); self.n];
        let mut vel = vec![Vec2::zeros(); self.n];
        let mut angles = vec![0.0; if self.angles { self.n } else { 0 }];
        for _ in 0..self.count {
            r.read_exact(&mut buf).map_err(|e| io(&self.path, e))?;
            let step = u64::from_le_bytes(buf[..8].try_into().expect("8 bytes"));
            let body = &buf[8..];
            for (i, p) in pos.iter_mut().enumerate() {
                *p = Vec2::new(word(body, 2 * i), word(body, 2 * i + 1));
            }
            let off = 2 * self.n;
            for (i, v) in vel.iter_mut().enumerate() {
                *v = Vec2::new(word(body, off + 2 * i), word(body, off + 2 * i + 1));
            }
            for (i, a) in angles.iter_mut().enumerate() {
                *a = word(body, 4 * self.n + i);
            }
            each(step, &pos, &vel, &angles)?;
        }
        Ok(())
    }
}
