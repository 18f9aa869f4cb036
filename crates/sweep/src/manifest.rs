//! A planned sweep: its runs, each a whole scene with its content hash, folder and cost.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::SweepError;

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
        crate::error::write_atomic(&path, json.as_bytes())
    }
}
