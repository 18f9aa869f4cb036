//! Parameter sweeps that run the same way on a laptop and on a Slurm cluster: a spec
//! ([`SweepSpec`]) expands into a manifest of independent runs ([`plan`]), each a full scene with
//! a content hash, an output folder and an estimated cost; [`run_local`] runs them here (resuming,
//! retrying, one copy at a time under a lock), [`slurm`] submits them as a job array whose tasks
//! run [`run_one`], the same code path; [`status`] and [`merge()`] read the output folders.
//!
//! ```
//! use swirl_sweep::{SweepSpec, plan};
//! let text = r#"
//! name = "tiny"
//! seeds = [1, 2]
//! [scene]
//! name = "tiny"
//! seed = 1
//! [scene.model]
//! kind = "soft_disks"
//! box_side = 12.0
//! [scene.dynamics]
//! effective_temperature = 5e-4
//! persistence_time = 20.0
//! dt = 0.01
//! duration = 10.0
//! snapshot_interval = 1.0
//! [[axis]]
//! key = "dynamics.persistence_time"
//! values = [2.0, 20.0, 200.0]
//! "#;
//! let spec = SweepSpec::from_toml(text, "tiny.toml".as_ref())?;
//! let root = std::env::temp_dir().join(format!("swirl-sweep-doc-{}", std::process::id()));
//! // Three persistence times × two seeds; a trial of 0 steps plans without a cost estimate.
//! let m = plan(&spec, &root, 0)?;
//! assert_eq!(m.entries.len(), 6);
//! assert_eq!(m.entries[0].axes["dynamics.persistence_time"], "2.0");
//! assert_eq!(m.entries[5].axes["seed"], "2");
//! std::fs::remove_dir_all(&root).ok();
//! # Ok::<(), swirl_sweep::SweepError>(())
//! ```

mod error;
mod lock;
mod manifest;
mod merge;
mod run;
pub mod slurm;
mod spec;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use swirl_scene::{Scene, SceneError, step_cost};

pub use error::SweepError;
pub use manifest::{Entry, Manifest};
pub use merge::{MergeReport, PointRow, RunRow, column_path, merge};
pub use run::{RunOutcome, RunState, label, run_local, run_one, status};
pub use spec::{Axis, AxisValue, SweepSpec};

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
