//! Checkpoints: the whole state of a run in one binary file, written atomically.
//!
//! Layout (little-endian): magic `SWIRLCK1`, `n: u64`, `step: u64`, `seed: u64`, `dt: f64`,
//! `2n` position coordinates, `n` orientations (all `f64` bit patterns), then an FNV-1a 64
//! checksum of everything before it. The random streams are fixed by `(seed, step)`, so this is
//! all a restart needs to continue the run bit for bit.

use std::io::Write;
use std::path::Path;

use swirl_models::Vec2;

use crate::{Error, State};

const MAGIC: &[u8; 8] = b"SWIRLCK1";

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Writes `state` (with the run's `seed` and `dt`) to `path` atomically: a temporary file beside
/// it, fsync, rename.
pub fn write_checkpoint(path: &Path, state: &State, seed: u64, dt: f64) -> Result<(), Error> {
    let io = |source| Error::Io {
        path: path.display().to_string(),
        source,
    };
    let n = state.len();
    let mut buf = Vec::with_capacity(48 + 24 * n);
    buf.extend_from_slice(MAGIC);
    for x in [n as u64, state.step, seed, dt.to_bits()] {
        buf.extend_from_slice(&x.to_le_bytes());
    }
    for r in &state.positions {
        buf.extend_from_slice(&r.x.to_bits().to_le_bytes());
        buf.extend_from_slice(&r.y.to_bits().to_le_bytes());
    }
    for th in &state.orientations {
        buf.extend_from_slice(&th.to_bits().to_le_bytes());
    }
    let sum = fnv1a(&buf);
    buf.extend_from_slice(&sum.to_le_bytes());
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = std::path::PathBuf::from(tmp);
    {
        let mut f = std::fs::File::create(&tmp).map_err(io)?;
        f.write_all(&buf).map_err(io)?;
        f.sync_all().map_err(io)?;
    }
    std::fs::rename(&tmp, path).map_err(io)
}

/// Reads a checkpoint: `(state, seed, dt)`. A truncated, corrupted or foreign file is an
/// [`Error::Checkpoint`] that says which.
pub fn read_checkpoint(path: &Path) -> Result<(State, u64, f64), Error> {
    let name = path.display().to_string();
    let bad = |reason: &str| Error::Checkpoint {
        path: name.clone(),
        reason: reason.to_string(),
    };
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: name.clone(),
        source,
    })?;
    if bytes.len() < 48 || &bytes[..8] != MAGIC {
        return Err(bad("not a swirl checkpoint (bad magic or too short)"));
    }
    let word = |k: usize| u64::from_le_bytes(bytes[8 * k..8 * k + 8].try_into().expect("8 bytes"));
    let n = word(1) as usize;
    let expected = n
        .checked_mul(24)
        .and_then(|x| x.checked_add(48))
        .ok_or_else(|| bad("cell count overflows"))?;
    if bytes.len() != expected {
        return Err(bad(&format!(
            "{} bytes, expected {expected} for {n} cells (truncated?)",
            bytes.len()
        )));
    }
    if fnv1a(&bytes[..expected - 8]) != word(expected / 8 - 1) {
        return Err(bad("checksum mismatch (corrupted)"));
    }
    let (step, seed, dt) = (word(2), word(3), f64::from_bits(word(4)));
    let positions = (0..n)
        .map(|i| {
            Vec2::new(
                f64::from_bits(word(5 + 2 * i)),
                f64::from_bits(word(6 + 2 * i)),
            )
        })
        .collect();
    let orientations = (0..n)
        .map(|i| f64::from_bits(word(5 + 2 * n + i)))
        .collect();
    Ok((
        State {
            positions,
            orientations,
            step,
        },
        seed,
        dt,
    ))
}
