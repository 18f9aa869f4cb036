//! `cargo xtask criterion [--baseline FILE] [--write-baseline]`: runs every criterion benchmark
//! of the workspace briefly, writes their medians with the machine's core count to
//! `target/ci/criterion.{md,json}`, and compares them with the table kept in the repository
//! (`.ci/criterion-baseline.json`): the ratio new/old per benchmark, and a flag on any more than
//! [`SLOWER`] times slower. A report, not a failure, since the host's speed drifts; a benchmark
//! that errors fails the command.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::SystemTime;

use serde::{Deserialize, Serialize};

use crate::report::{target_dir, write_atomic};

/// A benchmark this many times slower than the baseline is flagged.
pub const SLOWER: f64 = 1.5;

/// Criterion's settings for the brief run: the whole set in a few minutes.
const CRITERION_ARGS: [&str; 5] = [
    "--warm-up-time",
    "0.3",
    "--measurement-time",
    "1",
    "--noplot",
];

/// A table of medians.
#[derive(Debug, Serialize, Deserialize)]
struct Table {
    /// `available_parallelism` of the machine that measured it.
    cores: usize,
    /// Benchmark id (`group/function/parameter`) → median time per iteration, nanoseconds.
    medians_ns: BTreeMap<String, f64>,
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

/// Runs the command; see the module docs.
pub fn run(args: &[String]) -> ExitCode {
    match measure(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

fn measure(args: &[String]) -> Result<(), String> {
    let root = workspace_root();
    let mut baseline = root.join(".ci/criterion-baseline.json");
    let mut write_baseline = false;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--baseline" => {
                baseline = PathBuf::from(it.next().ok_or("--baseline needs a FILE")?);
            }
            "--write-baseline" => write_baseline = true,
            other => {
                return Err(format!(
                    "unknown argument `{other}`; usage: cargo xtask criterion [--baseline FILE] [--write-baseline]"
                ));
            }
        }
    }
    let started = SystemTime::now();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .current_dir(&root)
        .args(["bench", "--workspace", "--bench", "*", "--"])
        .args(CRITERION_ARGS)
        .status()
        .map_err(|e| format!("could not run cargo bench: {e}"))?;
    if !status.success() {
        return Err(format!(
            "cargo bench failed ({status}): a benchmark errored"
        ));
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let table = Table {
        cores,
        medians_ns: read_estimates(&target_dir().join("criterion"), started)?,
    };
    if table.medians_ns.is_empty() {
        return Err("cargo bench ran but criterion wrote no estimates".into());
    }
    let old = std::fs::read(&baseline)
        .ok()
        .map(|b| serde_json::from_slice::<Table>(&b))
        .transpose()
        .map_err(|e| format!("{}: {e}", baseline.display()))?;
    let md = markdown(&table, old.as_ref(), &baseline);
    print!("{md}");
    let dir = target_dir().join("ci");
    let json = serde_json::to_string_pretty(&table).map_err(|e| e.to_string())?;
    write_atomic(&dir.join("criterion.md"), md.as_bytes())
        .and_then(|_| write_atomic(&dir.join("criterion.json"), json.as_bytes()))
        .map_err(|e| format!("writing {}: {e}", dir.display()))?;
    if write_baseline {
        write_atomic(&baseline, json.as_bytes())
            .map_err(|e| format!("writing {}: {e}", baseline.display()))?;
    }
    Ok(())
}

/// Every `…/new/estimates.json` under `dir` written since `since`, keyed by the benchmark's
/// full id from the `benchmark.json` beside it; the median's point estimate in ns.
fn read_estimates(dir: &Path, since: SystemTime) -> Result<BTreeMap<String, f64>, String> {
    #[derive(Deserialize)]
    struct Estimate {
        point_estimate: f64,
    }
    #[derive(Deserialize)]
    struct Estimates {
        median: Estimate,
    }
    #[derive(Deserialize)]
    struct Id {
        full_id: String,
    }
    let mut out = BTreeMap::new();
    for entry in walkdir::WalkDir::new(dir)
        .into_iter()
        .filter_map(Result::ok)
    {
        let path = entry.path();
        let fresh = entry
            .metadata()
            .ok()
            .and_then(|m| m.modified().ok())
            .is_some_and(|t| t >= since);
        if !(fresh && path.ends_with("new/estimates.json")) {
            continue;
        }
        let read = |p: &Path| std::fs::read(p).map_err(|e| format!("{}: {e}", p.display()));
        let est: Estimates =
            serde_json::from_slice(&read(path)?).map_err(|e| format!("{}: {e}", path.display()))?;
        let id_path = path.with_file_name("benchmark.json");
        let id: Id = serde_json::from_slice(&read(&id_path)?)
            .map_err(|e| format!("{}: {e}", id_path.display()))?;
        out.insert(id.full_id, est.median.point_estimate);
    }
    Ok(out)
}

/// A time in ns to three figures with its unit.
fn human(ns: f64) -> String {
    match ns {
        x if x >= 1e9 => format!("{:.3} s", x / 1e9),
        x if x >= 1e6 => format!("{:.3} ms", x / 1e6),
        x if x >= 1e3 => format!("{:.3} µs", x / 1e3),
        x => format!("{x:.1} ns"),
    }
}

/// The table, with ratios against `old` when there is one.
fn markdown(new: &Table, old: Option<&Table>, baseline: &Path) -> String {
    let mut md = format!(
        "# Criterion medians\n\nMachine: {} cores. Brief runs (warm-up 0.3 s, measurement 1 s, \
         at least 10 samples).\n\n",
        new.cores
    );
    match old {
        Some(o) => md.push_str(&format!(
            "Against {} (measured on {} cores); ⚠ marks a benchmark more than {SLOWER}× slower \
             (a report: host speed drifts).\n\n| benchmark | median | baseline | ratio |\n|---|---|---|---|\n",
            baseline.display(),
            o.cores
        )),
        None => md.push_str(&format!(
            "No baseline at {} (`cargo xtask criterion --write-baseline` keeps this table).\n\n\
             | benchmark | median |\n|---|---|\n",
            baseline.display()
        )),
    }
    let mut flagged = 0;
    for (id, &ns) in &new.medians_ns {
        let Some(o) = old else {
            md.push_str(&format!("| {id} | {} |\n", human(ns)));
            continue;
        };
        match o.medians_ns.get(id) {
            Some(&was) => {
                let ratio = ns / was;
                let flag = if ratio > SLOWER { " ⚠" } else { "" };
                flagged += usize::from(ratio > SLOWER);
                md.push_str(&format!(
                    "| {id} | {} | {} | {ratio:.2}{flag} |\n",
                    human(ns),
                    human(was)
                ));
            }
            None => md.push_str(&format!("| {id} | {} | (new) | |\n", human(ns))),
        }
    }
    if old.is_some() {
        md.push_str(&format!(
            "\n{flagged} of {} benchmarks more than {SLOWER}× slower than the baseline.\n",
            new.medians_ns.len()
        ));
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratios_flag_only_what_is_more_than_one_and_a_half_times_slower() {
        let t = |pairs: &[(&str, f64)]| Table {
            cores: 2,
            medians_ns: pairs.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
        };
        let old = t(&[("a", 100.0), ("b", 100.0), ("c", 100.0)]);
        let new = t(&[("a", 151.0), ("b", 149.0), ("c", 50.0), ("d", 1.0)]);
        let md = markdown(&new, Some(&old), Path::new("base.json"));
        assert!(md.contains("| a | 151.0 ns | 100.0 ns | 1.51 ⚠ |"), "{md}");
        assert!(md.contains("| b | 149.0 ns | 100.0 ns | 1.49 |"), "{md}");
        assert!(md.contains("| c | 50.0 ns | 100.0 ns | 0.50 |"), "{md}");
        assert!(md.contains("| d | 1.0 ns | (new) | |"), "{md}");
        assert!(
            md.contains("1 of 4 benchmarks more than 1.5× slower"),
            "{md}"
        );
    }
}
