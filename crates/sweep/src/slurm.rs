//! A sweep as a Slurm job array: one array task per manifest entry, each running
//! `swirl sweep run-one SPEC --out ROOT --index $SLURM_ARRAY_TASK_ID` — the code path of
//! `sweep run --local` — with a time limit from the run's estimated cost and `--requeue`, so a
//! preempted or cancelled task that is resubmitted resumes from its checkpoint.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde::{Deserialize, Serialize};

use crate::error::{SweepError, write_atomic};
use crate::manifest::Manifest;

/// How to submit.
#[derive(Debug, Clone, PartialEq)]
pub struct Submit {
    /// The `swirl` executable the tasks run (its absolute path).
    pub exe: PathBuf,
    /// The spec file (absolute), as the tasks name it.
    pub spec: PathBuf,
    /// `--partition`, if any.
    pub partition: Option<String>,
    /// `--time` as Slurm takes it; default: twice the largest run's estimate plus 10 minutes.
    pub time: Option<String>,
    /// At most this many tasks at once (`--array=…%M`).
    pub throttle: Option<usize>,
    /// Only these manifest indices (all when empty): for resubmitting the unfinished ones.
    pub only: Vec<usize>,
}

/// The job ids a sweep was submitted under (`slurm/jobs.json`), newest last.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Jobs {
    /// Array job ids.
    pub ids: Vec<String>,
}

fn slurm_dir(m: &Manifest) -> PathBuf {
    m.root.join("slurm")
}

/// Whether Slurm's commands are here (`sbatch --version` runs).
pub fn available() -> bool {
    Command::new("sbatch")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Slurm's time limit `D-HH:MM:SS` for `hours` of work: twice it plus ten minutes.
pub fn time_limit(hours: f64) -> String {
    let minutes = (2.0 * hours * 60.0 + 10.0).ceil().max(10.0) as u64;
    let (d, h, m) = (minutes / 1440, minutes / 60 % 24, minutes % 60);
    format!("{d}-{h:02}:{m:02}:00")
}

/// The `--array` ranges of `indices`: `0-4,7,9-10`.
fn array_ranges(indices: &[usize]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut k = 0;
    while k < indices.len() {
        let start = indices[k];
        while k + 1 < indices.len() && indices[k + 1] == indices[k] + 1 {
            k += 1;
        }
        out.push(match indices[k] == start {
            true => start.to_string(),
            false => format!("{start}-{}", indices[k]),
        });
        k += 1;
    }
    out.join(",")
}

/// The `sbatch` script of `m` under `s`.
pub fn script(m: &Manifest, s: &Submit) -> Result<String, SweepError> {
    let all: Vec<usize> = (0..m.entries.len()).collect();
    let indices = if s.only.is_empty() { &all } else { &s.only };
    if indices.is_empty() {
        return Err(SweepError::Slurm(
            "the manifest has no runs to submit".into(),
        ));
    }
    let longest = indices
        .iter()
        .map(|&k| m.entries[k].core_hours)
        .fold(0.0, f64::max);
    let dir = slurm_dir(m);
    let root = std::path::absolute(&m.root).map_err(|e| SweepError::io(&m.root, e))?;
    let cwd = std::env::current_dir().map_err(|e| SweepError::io(Path::new("."), e))?;
    let mut text = format!(
        "#!/bin/bash\n#SBATCH --job-name=swirl-{}\n#SBATCH --array={}{}\n#SBATCH --time={}\n\
         #SBATCH --requeue\n#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n\
         #SBATCH --output={}/task-%A_%a.log\n",
        m.name,
        array_ranges(indices),
        s.throttle.map_or(String::new(), |t| format!("%{t}")),
        s.time.clone().unwrap_or_else(|| time_limit(longest)),
        std::path::absolute(&dir)
            .map_err(|e| SweepError::io(&dir, e))?
            .display(),
    );
    if let Some(p) = &s.partition {
        text.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    text.push_str(&format!(
        "set -euo pipefail\ncd {}\necho \"swirl sweep task $SLURM_ARRAY_TASK_ID of job \
         $SLURM_ARRAY_JOB_ID on $(hostname)\"\nexec {} sweep run-one {} --out {} --index \
         \"$SLURM_ARRAY_TASK_ID\"\n",
        quote(&cwd),
        quote(&s.exe),
        quote(&s.spec),
        quote(&root)
    ));
    Ok(text)
}

fn quote(p: &Path) -> String {
    format!("'{}'", p.display().to_string().replace('\'', "'\\''"))
}

/// Writes the script to `ROOT/slurm/array.sbatch`, submits it with `sbatch --parsable` and
/// records the job id in `ROOT/slurm/jobs.json`.
pub fn submit(m: &Manifest, s: &Submit) -> Result<String, SweepError> {
    let dir = slurm_dir(m);
    std::fs::create_dir_all(&dir).map_err(|e| SweepError::io(&dir, e))?;
    let path = dir.join("array.sbatch");
    write_atomic(&path, script(m, s)?.as_bytes())?;
    let o = Command::new("sbatch")
        .arg("--parsable")
        .arg(&path)
        .output()
        .map_err(|e| {
            SweepError::Slurm(format!(
                "sbatch could not be started ({e}): is Slurm installed? (.ci/slurm.sh sets one up)"
            ))
        })?;
    if !o.status.success() {
        return Err(SweepError::Slurm(format!(
            "sbatch refused {}: {}",
            path.display(),
            String::from_utf8_lossy(&o.stderr).trim()
        )));
    }
    let id = String::from_utf8_lossy(&o.stdout)
        .trim()
        .split(';')
        .next()
        .unwrap_or("")
        .to_string();
    let mut jobs = jobs(m);
    jobs.ids.push(id.clone());
    let text = serde_json::to_string_pretty(&jobs).map_err(|e| SweepError::io(&dir, e))?;
    write_atomic(&dir.join("jobs.json"), text.as_bytes())?;
    Ok(id)
}

/// The job ids recorded for `m` (none if never submitted).
pub fn jobs(m: &Manifest) -> Jobs {
    std::fs::read_to_string(slurm_dir(m).join("jobs.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default()
}

/// Slurm's state of each array task of `m`'s jobs (`RUNNING`, `PENDING`, …), by index, from
/// `squeue` (the newest job's entry wins); empty when Slurm is not there.
pub fn queue(m: &Manifest) -> std::collections::BTreeMap<usize, String> {
    let mut out = std::collections::BTreeMap::new();
    for id in jobs(m).ids {
        let Ok(o) = Command::new("squeue")
            .args(["-h", "-r", "-j", &id, "-o", "%K %T"])
            .output()
        else {
            return out;
        };
        for line in String::from_utf8_lossy(&o.stdout).lines() {
            let mut it = line.split_whitespace();
            if let (Some(Ok(k)), Some(state)) = (it.next().map(str::parse::<usize>), it.next()) {
                out.insert(k, state.to_string());
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_ranges_and_time_limits() {
        assert_eq!(array_ranges(&[0, 1, 2, 3, 4, 7, 9, 10]), "0-4,7,9-10");
        assert_eq!(array_ranges(&[5]), "5");
        // 0 h: the ten-minute floor; 1 h: 2 h + 10 min; 30 h: 2 days 12 h 10 min.
        assert_eq!(time_limit(0.0), "0-00:10:00");
        assert_eq!(time_limit(1.0), "0-02:10:00");
        assert_eq!(time_limit(30.0), "2-12:10:00");
    }
}
