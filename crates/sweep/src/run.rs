//! Running a sweep's runs: one at a time per folder (a lock), skipped when done for their hash,
//! resumed from their checkpoint when killed (the scene runner's own resumption), retried when
//! they fail with every error kept in `error.txt` beside the outputs.

use std::io::Write;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use serde::{Deserialize, Serialize};

use crate::error::{SweepError, write_atomic};
use crate::lock::RunLock;
use crate::manifest::{Entry, Manifest};
use swirl_scene::{Scene, run_scene};

/// What one call of [`run_one`] did with a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum RunOutcome {
    /// Its outputs were already complete for its hash.
    Skipped,
    /// It ran to the end (after `attempts` tries).
    Done {
        /// Tries, the successful one included.
        attempts: u32,
    },
    /// Every try failed; the last error.
    Failed(String),
    /// Another live process holds its lock.
    Busy,
}

/// Where a run stands, from its folder (and Slurm's queue when asked).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum RunState {
    /// Outputs complete for its hash.
    Done,
    /// A live process holds its lock, or Slurm runs its task.
    Running,
    /// Slurm holds its task in the queue.
    Pending,
    /// Its last tries failed: the error kept beside its outputs.
    Failed(String),
    /// Started and stopped before it finished (killed, or its node lost): its checkpoint
    /// resumes it.
    Interrupted,
    /// Not run.
    Missing,
}

impl RunState {
    /// The state in one word, as `sweep status` and the merged tables show it.
    pub fn word(&self) -> &'static str {
        match self {
            RunState::Done => "done",
            RunState::Running => "running",
            RunState::Pending => "pending",
            RunState::Failed(_) => "failed",
            RunState::Interrupted => "interrupted",
            RunState::Missing => "missing",
        }
    }
}

/// `done.json`: the hash the outputs belong to.
#[derive(Serialize, Deserialize)]
struct Done {
    hash: String,
    attempts: u32,
}

/// `failed.json`: the hash whose tries all failed, and the last error.
#[derive(Serialize, Deserialize)]
struct Failed {
    hash: String,
    attempts: u32,
    error: String,
}

fn json<T: Serialize>(path: &Path, value: &T) -> Result<(), SweepError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| SweepError::io(path, e))?;
    write_atomic(path, text.as_bytes())
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Option<T> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

/// Whether `e`'s outputs are complete for its hash.
pub(crate) fn is_done(e: &Entry) -> bool {
    read_json::<Done>(&e.out.join("done.json")).is_some_and(|d| d.hash == e.hash)
        && e.out.join("results.json").exists()
}

/// The error of `e`'s last failed tries, if they were for its hash.
fn failure(e: &Entry) -> Option<String> {
    read_json::<Failed>(&e.out.join("failed.json"))
        .filter(|f| f.hash == e.hash)
        .map(|f| format!("failed {} times: {}", f.attempts, f.error))
}

/// Runs manifest entry `index` (what a Slurm array task runs): skipped when done, busy when a
/// live process holds it, else run — resuming from its checkpoint if an earlier try was killed —
/// and tried again on failure up to the manifest's `retries`. `note` hears each try's start and
/// end.
pub fn run_one(
    m: &Manifest,
    index: usize,
    note: &(dyn Fn(&str) + Sync),
) -> Result<RunOutcome, SweepError> {
    let e = m.entries.get(index).ok_or_else(|| SweepError::Spec {
        file: m.spec.display().to_string(),
        key: "index".into(),
        what: format!(
            "{index} is beyond the {} runs of the manifest",
            m.entries.len()
        ),
    })?;
    if is_done(e) {
        return Ok(RunOutcome::Skipped);
    }
    std::fs::create_dir_all(&e.out).map_err(|err| SweepError::io(&e.out, err))?;
    let Some(_lock) = RunLock::acquire(&e.out)? else {
        return Ok(RunOutcome::Busy);
    };
    if is_done(e) {
        return Ok(RunOutcome::Skipped); // finished by the holder just before we took the lock
    }
    write_atomic(&e.out.join("scene.toml"), e.scene.as_bytes())?;
    let _ = std::fs::remove_file(e.out.join("failed.json"));
    let scene = Scene::from_toml(&e.scene, &e.out.join("scene.toml").display().to_string())
        .map_err(|err| SweepError::io(&e.out.join("scene.toml"), err))?;
    let mut last = String::new();
    for attempt in 1..=m.retries + 1 {
        note(&format!("run {index:04} ({}): try {attempt}", label(e)));
        match run_scene(&scene, &e.out, &mut |_, _| {}) {
            Ok(_) => {
                json(
                    &e.out.join("done.json"),
                    &Done {
                        hash: e.hash.clone(),
                        attempts: attempt,
                    },
                )?;
                return Ok(RunOutcome::Done { attempts: attempt });
            }
            Err(err) => {
                last = err.to_string();
                let mut log = std::fs::OpenOptions::new()
                    .create(true)
                    .append(true)
                    .open(e.out.join("error.txt"))
                    .map_err(|x| SweepError::io(&e.out.join("error.txt"), x))?;
                let _ = writeln!(log, "try {attempt}: {last}");
                note(&format!("run {index:04}: try {attempt} failed: {last}"));
            }
        }
    }
    let attempts = m.retries + 1;
    let failed = Failed {
        hash: e.hash.clone(),
        attempts,
        error: last.clone(),
    };
    json(&e.out.join("failed.json"), &failed)?;
    Ok(RunOutcome::Failed(last))
}

/// The axis values of a run, for messages: `persistence_time = 20, seed = 1`.
pub fn label(e: &Entry) -> String {
    e.axes
        .iter()
        .map(|(k, v)| format!("{} = {v}", k.rsplit('.').next().unwrap_or(k)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Runs every entry of `m` on this machine, `jobs` at a time (each run single-copy under its
/// lock, so two sweeps over the same folder never run one run twice), in index order.
pub fn run_local(
    m: &Manifest,
    jobs: usize,
    note: &(dyn Fn(&str) + Sync),
) -> Result<Vec<RunOutcome>, SweepError> {
    let next = AtomicUsize::new(0);
    let out = Mutex::new(vec![RunOutcome::Skipped; m.entries.len()]);
    let first_error = Mutex::new(None);
    std::thread::scope(|s| {
        for _ in 0..jobs.clamp(1, m.entries.len().max(1)) {
            s.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    if k >= m.entries.len() {
                        break;
                    }
                    match run_one(m, k, note) {
                        Ok(o) => out.lock().expect("not poisoned")[k] = o,
                        Err(e) => {
                            first_error.lock().expect("not poisoned").get_or_insert(e);
                            break;
                        }
                    }
                }
            });
        }
    });
    match first_error.into_inner().expect("not poisoned") {
        Some(e) => Err(e),
        None => Ok(out.into_inner().expect("not poisoned")),
    }
}

/// Where each run of `m` stands, from its folder; `queue` gives Slurm's state of an array task
/// by index (`RUNNING`, `PENDING`, …) when the sweep was submitted and Slurm is there.
pub fn status(m: &Manifest, queue: &dyn Fn(usize) -> Option<String>) -> Vec<RunState> {
    m.entries
        .iter()
        .map(|e| {
            if is_done(e) {
                return RunState::Done;
            }
            match queue(e.index).as_deref() {
                Some("RUNNING" | "COMPLETING" | "CONFIGURING") => return RunState::Running,
                Some("PENDING" | "REQUEUED" | "SUSPENDED") => return RunState::Pending,
                _ => {}
            }
            if RunLock::held(&e.out) {
                RunState::Running
            } else if let Some(f) = failure(e) {
                RunState::Failed(f)
            } else if e.out.join(".work").join("checkpoint.bin").exists() {
                RunState::Interrupted
            } else {
                RunState::Missing
            }
        })
        .collect()
}
