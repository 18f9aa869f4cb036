//! Parameter sweeps that run the same way on a laptop and on a Slurm cluster: a spec
//! ([`SweepSpec`]) expands into a manifest of independent runs ([`plan`]), each a full scene with
//! a content hash, an output folder and an estimated cost; [`run_local`] runs them here (resuming,
//! retrying, one copy at a time under a lock), [`slurm`] submits them as a job array whose tasks
//! run [`run_one`], the same code path; [`status`] and [`merge()`] read the output folders.

mod lock;
mod merge;
mod run;
pub mod slurm;
mod spec;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::scene::{Scene, SceneError, step_cost};

pub use merge::{MergeReport, merge};
pub use run::{RunOutcome, RunState, label, run_local, run_one, status};
pub use spec::{Axis, AxisValue, SweepSpec};

/// What went wrong with a sweep: its spec, one of its runs, or a file.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The spec is malformed: the file, the key and what is wrong.
    #[error("{file}: `{key}`: {what}")]
    Spec {
        /// The spec file.
        file: String,
        /// The key.
        key: String,
        /// What is wrong and how to fix it.
        what: String,
    },
    /// A run's scene is refused (a swept value out of range, an unknown key).
    #[error("{file}, run {index} ({axes}): {source}")]
    Scene {
        /// The spec file.
        file: String,
        /// The run.
        index: usize,
        /// Its axis values.
        axes: String,
        /// The scene's error (naming the key).
        #[source]
        source: Box<SceneError>,
    },
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The system's message.
        message: String,
    },
    /// Slurm refused or is missing (the command and its message).
    #[error("slurm: {0}")]
    Slurm(String),
}

impl SweepError {
    pub(crate) fn io(path: &Path, e: impl std::fmt::Display) -> Self {
        Self::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}

/// One independent run of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// Its index in the manifest (a Slurm array task's `SLURM_ARRAY_TASK_ID`).
    pub index: usize,
    /// The axis values' labels, by key, and `seed`.
    pub axes: BTreeMap<String, String>,
    /// The full scene (TOML).
    pub scene: String,
    /// SHA-256 of `scene` (hex): a run's outputs are complete only for this hash.
    pub hash: String,
    /// Its output folder.
    pub out: PathBuf,
    /// Estimated cost (core-hours): steps × the measured time per step of its model and size.
    pub core_hours: f64,
}

/// Every run of a sweep (`manifest.json` in the sweep's folder).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The sweep's name.
    pub name: String,
    /// The spec file it was planned from.
    pub spec: PathBuf,
    /// The sweep's folder.
    pub root: PathBuf,
    /// Attempts after the first when a run fails.
    pub retries: u32,
    /// Columns of `results.json` to merge.
    pub columns: Vec<String>,
    /// The axis keys in order (with `seed` last when there are replicas).
    pub keys: Vec<String>,
    /// The runs.
    pub entries: Vec<Entry>,
}

impl Manifest {
    /// Total estimated cost (core-hours).
    pub fn core_hours(&self) -> f64 {
        self.entries.iter().map(|e| e.core_hours).sum()
    }

    /// Reads `root/manifest.json`.
    pub fn read(root: &Path) -> Result<Self, SweepError> {
        let path = root.join("manifest.json");
        let text = std::fs::read_to_string(&path)
            .map_err(|e| SweepError::io(&path, format!("{e} (run `sweep plan` first)")))?;
        serde_json::from_str(&text).map_err(|e| SweepError::io(&path, e))
    }

    /// Writes `root/manifest.json` (through a temporary name and a rename).
    pub fn write(&self) -> Result<(), SweepError> {
        std::fs::create_dir_all(&self.root).map_err(|e| SweepError::io(&self.root, e))?;
        let path = self.root.join("manifest.json");
        let json = serde_json::to_string_pretty(self).map_err(|e| SweepError::io(&path, e))?;
        run::write_atomic(&path, json.as_bytes())
    }
}

/// The default folder of a sweep named `name`: `runs/sweeps/NAME`.
pub fn default_root(name: &str) -> PathBuf {
    PathBuf::from("runs").join("sweeps").join(name)
}

/// Expands `spec` into its runs (the axes' product, the last axis fastest, then the seeds),
/// each scene checked as a scene file is, with its hash, its folder under `root` and its cost
/// from one timed trial per distinct model (`trial` steps; 0 skips the timing and leaves the
/// cost 0).
pub fn plan(spec: &SweepSpec, root: &Path, trial: u64) -> Result<Manifest, SweepError> {
    let combos = product(&spec.axes);
    let seeds: Vec<Option<u64>> = match spec.seeds.is_empty() {
        true => vec![None],
        false => spec.seeds.iter().copied().map(Some).collect(),
    };
    let mut keys: Vec<String> = spec.axes.iter().map(|a| a.key.clone()).collect();
    if !spec.seeds.is_empty() {
        keys.push("seed".into());
    }
    let mut entries = Vec::new();
    let mut timing: BTreeMap<String, f64> = BTreeMap::new();
    for combo in &combos {
        for seed in &seeds {
            let index = entries.len();
            let (scene, axes) = resolve(spec, combo, *seed, index)?;
            let text = toml::to_string(&scene).map_err(|e| SweepError::io(&spec.file, e))?;
            let label = axes_label(&axes);
            let checked = Scene::from_toml(&text, &format!("{}, run {index}", spec.file.display()))
                .map_err(|source| SweepError::Scene {
                    file: spec.file.display().to_string(),
                    index,
                    axes: label.clone(),
                    source: Box::new(source),
                })?;
            let hash = hex(&Sha256::digest(text.as_bytes()));
            let per_step =
                seconds_per_step(&checked, &scene, trial, &mut timing).map_err(|source| {
                    SweepError::Scene {
                        file: spec.file.display().to_string(),
                        index,
                        axes: label,
                        source: Box::new(source),
                    }
                })?;
            entries.push(Entry {
                index,
                out: root
                    .join("runs")
                    .join(format!("{index:04}-{}", &hash[..12])),
                core_hours: checked.steps() as f64 * per_step / 3600.0,
                axes,
                scene: text,
                hash,
            });
        }
    }
    Ok(Manifest {
        name: spec.name.clone(),
        spec: spec.file.clone(),
        root: root.to_path_buf(),
        retries: spec.retries,
        columns: spec.columns.clone(),
        keys,
        entries,
    })
}

/// Every combination of one value per axis, the last axis fastest.
fn product(axes: &[Axis]) -> Vec<Vec<&AxisValue>> {
    let mut out: Vec<Vec<&AxisValue>> = vec![Vec::new()];
    for a in axes {
        out = out
            .into_iter()
            .flat_map(|c| {
                a.values.iter().map(move |v| {
                    let mut c = c.clone();
                    c.push(v);
                    c
                })
            })
            .collect();
    }
    out
}

/// The base scene with one combination's keys and the seed set; its axis labels.
fn resolve(
    spec: &SweepSpec,
    combo: &[&AxisValue],
    seed: Option<u64>,
    index: usize,
) -> Result<(toml::Table, BTreeMap<String, String>), SweepError> {
    let mut scene = spec.base.clone();
    let mut axes = BTreeMap::new();
    let fail = |key: &str, what: String| SweepError::Spec {
        file: spec.file.display().to_string(),
        key: key.to_string(),
        what: format!("run {index}: {what}"),
    };
    for (a, v) in spec.axes.iter().zip(combo) {
        if let Some(x) = &v.value {
            spec::set_key(&mut scene, &a.key, x.clone()).map_err(|e| fail(&a.key, e))?;
        }
        for (k, x) in &v.set {
            spec::set_key(&mut scene, k, x.clone()).map_err(|e| fail(k, e))?;
        }
        axes.insert(a.key.clone(), v.label.clone());
    }
    if let Some(s) = seed {
        let s = i64::try_from(s).map_err(|_| fail("seeds", format!("{s} is beyond 2^63")))?;
        scene.insert("seed".into(), toml::Value::Integer(s));
        axes.insert("seed".into(), s.to_string());
    }
    Ok((scene, axes))
}

fn axes_label(axes: &BTreeMap<String, String>) -> String {
    axes.iter()
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The measured seconds per step of `scene`'s model (one trial per distinct `[model]` and
/// integrator, kept in `timing`).
fn seconds_per_step(
    scene: &Scene,
    table: &toml::Table,
    trial: u64,
    timing: &mut BTreeMap<String, f64>,
) -> Result<f64, SceneError> {
    if trial == 0 {
        return Ok(0.0);
    }
    let key = format!(
        "{:?}|{:?}",
        table.get("model"),
        table.get("dynamics").and_then(|d| d.get("integrator"))
    );
    if let Some(&s) = timing.get(&key) {
        return Ok(s);
    }
    let s = step_cost(scene, trial)?.seconds_per_step;
    timing.insert(key, s);
    Ok(s)
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}
