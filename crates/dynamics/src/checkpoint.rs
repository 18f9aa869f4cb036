//! Checkpoints: the whole state of a run in one binary file, written atomically.
//!
//! Layout (little-endian): magic `SWIRLCK1`, `n: u64`, `step: u64`, `seed: u64`, `dt: f64`,
//! `2n` position coordinates, `n` orientations (all `f64` bit patterns), then an FNV-1a 64
//! checksum of everything before it. The random streams are fixed by `(seed, step)`, so this is
//! all a restart needs to continue the run bit for bit.

use std::io::Write;
use std::path::Path;

use swirl_models::Vec2;

use crate::population::PopulationRecord;
use crate::{DivisionRules, Error, Ledger, Population, State};

const MAGIC: &[u8; 8] = b"SWIRLCK1";
/// The magic of a checkpoint that carries a dividing population.
const MAGIC_POPULATION: &[u8; 8] = b"SWIRLCK2";

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Writes `state` (with the run's `seed` and `dt`) to `path` atomically: a temporary file beside
/// it, fsync, rename.
pub fn write_checkpoint(path: &Path, state: &State, seed: u64, dt: f64) -> Result<(), Error> {
    write_bytes(path, encode(MAGIC, state, seed, dt, &[]))
}

/// [`write_checkpoint`] of a run whose cells divide (magic `SWIRLCK2`): after the orientations
/// come the population's next id and [`Ledger`] (8 words), then per cell its id, birth step
/// (`u64::MAX`: present from the start), tracer flag and radius. The population's random draws
/// are fixed by `(seed, step)`, so nothing more is needed to continue bit for bit.
pub fn write_population_checkpoint(
    path: &Path,
    state: &State,
    population: &Population,
    dt: f64,
) -> Result<(), Error> {
    let (next_id, l) = (population.next_id(), population.ledger());
    let mut extra = vec![
        next_id,
        l.attempts,
        l.division_trials,
        l.expected_divisions.to_bits(),
        l.division_variance.to_bits(),
        l.divisions,
        l.coordination_sum.to_bits(),
        l.death_trials,
        l.deaths,
    ];
    for i in 0..population.len() {
        extra.push(population.ids()[i]);
        extra.push(population.born()[i].unwrap_or(u64::MAX));
        extra.push(u64::from(population.tracers()[i]));
        extra.push(population.radii()[i].to_bits());
    }
    write_bytes(
        path,
        encode(MAGIC_POPULATION, state, population.seed(), dt, &extra),
    )
}

fn encode(magic: &[u8; 8], state: &State, seed: u64, dt: f64, extra: &[u64]) -> Vec<u8> {
    let n = state.len();
    let mut buf = Vec::with_capacity(48 + 24 * n + 8 * extra.len());
    buf.extend_from_slice(magic);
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
    for x in extra {
        buf.extend_from_slice(&x.to_le_bytes());
    }
    let sum = fnv1a(&buf);
    buf.extend_from_slice(&sum.to_le_bytes());
    buf
}

fn write_bytes(path: &Path, buf: Vec<u8>) -> Result<(), Error> {
    let io = |source| Error::Io {
        path: path.display().to_string(),
        source,
    };
    let mut tmp = path.as_os_str().to_owned();
    // Unique per process: two runs of one scene into one folder never share a temporary.
    tmp.push(format!(".{}.tmp", std::process::id()));
    let tmp = std::path::PathBuf::from(tmp);
    {
        let mut f = std::fs::File::create(&tmp).map_err(io)?;
        f.write_all(&buf).map_err(io)?;
        f.sync_all().map_err(io)?;
    }
    std::fs::rename(&tmp, path).map_err(io)
}

/// A checkpoint's bytes, checked for length and checksum, with its cell count and magic.
struct Decoded {
    bytes: Vec<u8>,
    n: usize,
    magic: [u8; 8],
}

impl Decoded {
    fn word(&self, k: usize) -> u64 {
        u64::from_le_bytes(self.bytes[8 * k..8 * k + 8].try_into().expect("8 bytes"))
    }

    fn state(&self) -> (State, u64, f64) {
        let n = self.n;
        let positions = (0..n)
            .map(|i| {
                Vec2::new(
                    f64::from_bits(self.word(5 + 2 * i)),
                    f64::from_bits(self.word(6 + 2 * i)),
                )
            })
            .collect();
        let orientations = (0..n)
            .map(|i| f64::from_bits(self.word(5 + 2 * n + i)))
            .collect();
        let state = State {
            positions,
            orientations,
            step: self.word(2),
        };
        (state, self.word(3), f64::from_bits(self.word(4)))
    }
}

fn decode(path: &Path) -> Result<Decoded, Error> {
    let name = path.display().to_string();
    let bad = |reason: &str| Error::Checkpoint {
        path: name.clone(),
        reason: reason.to_string(),
    };
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: name.clone(),
        source,
    })?;
    let magic: [u8; 8] = match bytes.get(..8) {
        Some(m) if bytes.len() >= 48 && (m == MAGIC || m == MAGIC_POPULATION) => {
            m.try_into().expect("8 bytes")
        }
        _ => return Err(bad("not a swirl checkpoint (bad magic or too short)")),
    };
    let n = u64::from_le_bytes(bytes[8..16].try_into().expect("8 bytes")) as usize;
    // Words per cell: 3 (position, orientation), plus 4 (id, birth, tracer, radius) and 9 fixed
    // words with a population.
    let (per_cell, fixed) = if &magic == MAGIC { (24, 48) } else { (56, 120) };
    let expected = n
        .checked_mul(per_cell)
        .and_then(|x| x.checked_add(fixed))
        .ok_or_else(|| bad("cell count overflows"))?;
    if bytes.len() != expected {
        return Err(bad(&format!(
            "{} bytes, expected {expected} for {n} cells (truncated?)",
            bytes.len()
        )));
    }
    let sum = u64::from_le_bytes(bytes[expected - 8..].try_into().expect("8 bytes"));
    if fnv1a(&bytes[..expected - 8]) != sum {
        return Err(bad("checksum mismatch (corrupted)"));
    }
    Ok(Decoded { bytes, n, magic })
}

/// Reads a checkpoint: `(state, seed, dt)`. A truncated, corrupted or foreign file is an
/// [`Error::Checkpoint`] that says which; so is one of a dividing run (read it with
/// [`read_population_checkpoint`]).
pub fn read_checkpoint(path: &Path) -> Result<(State, u64, f64), Error> {
    let d = decode(path)?;
    if &d.magic != MAGIC {
        return Err(Error::Checkpoint {
            path: path.display().to_string(),
            reason: "holds a dividing population: read it with read_population_checkpoint".into(),
        });
    }
    Ok(d.state())
}

/// Reads a checkpoint of a dividing run: `(state, population, dt)`, the population under
/// `rules` (checked at the recorded `dt`). A checkpoint without a population is an
/// [`Error::Checkpoint`].
pub fn read_population_checkpoint(
    path: &Path,
    rules: DivisionRules,
) -> Result<(State, Population, f64), Error> {
    let d = decode(path)?;
    if &d.magic != MAGIC_POPULATION {
        return Err(Error::Checkpoint {
            path: path.display().to_string(),
            reason: "holds no population (a run with a fixed number of cells)".into(),
        });
    }
    let (state, seed, dt) = d.state();
    let n = d.n;
    let base = 5 + 3 * n;
    let w = |k: usize| d.word(base + k);
    let ledger = Ledger {
        attempts: w(1),
        division_trials: w(2),
        expected_divisions: f64::from_bits(w(3)),
        division_variance: f64::from_bits(w(4)),
        divisions: w(5),
        coordination_sum: f64::from_bits(w(6)),
        death_trials: w(7),
        deaths: w(8),
    };
    let cell = |i: usize, k: usize| w(9 + 4 * i + k);
    let record = PopulationRecord {
        ids: (0..n).map(|i| cell(i, 0)).collect(),
        born: (0..n)
            .map(|i| Some(cell(i, 1)).filter(|&b| b != u64::MAX))
            .collect(),
        tracers: (0..n).map(|i| cell(i, 2) != 0).collect(),
        radii: (0..n).map(|i| f64::from_bits(cell(i, 3))).collect(),
        next_id: w(0),
        ledger,
    };
    if let Some((i, r)) = record
        .radii
        .iter()
        .enumerate()
        .find(|(_, r)| !(r.is_finite() && **r > 0.0))
    {
        return Err(Error::Checkpoint {
            path: path.display().to_string(),
            reason: format!("cell {i} has radius {r}"),
        });
    }
    let mut population = Population::restore(rules, seed, dt, record)?;
    population.list_young(state.step);
    Ok((state, population, dt))
}
