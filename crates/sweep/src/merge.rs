//! Gathering a sweep's finished runs into one table: `runs.csv`/`runs.json`, a row per run
//! (its axes, its state, the asked-for columns of its `results.json`), and `merged.csv`/`.json`,
//! a row per point of the axes with the mean over its replicas and the standard error of that
//! mean. A table with a run missing or failed says so (`incomplete`) and lists them.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::Serialize;

use crate::error::{SweepError, write_atomic};
use crate::manifest::Manifest;
use crate::run::{RunState, is_done};

/// What [`merge`] wrote and found.
#[derive(Debug, Clone, Serialize)]
pub struct MergeReport {
    /// Whether any run is missing or failed.
    pub incomplete: bool,
    /// The runs not finished, by index, with their state.
    pub missing: Vec<(usize, String)>,
    /// One row per run: index, axis labels, the columns (NaN where absent).
    pub runs: Vec<RunRow>,
    /// One row per axis point (replicas averaged).
    pub points: Vec<PointRow>,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// One run of the table.
#[derive(Debug, Clone, Serialize)]
pub struct RunRow {
    /// Manifest index.
    pub index: usize,
    /// Axis labels by key (with `seed`).
    pub axes: BTreeMap<String, String>,
    /// `done`, `failed`, `missing`, `running`, `pending`.
    pub state: String,
    /// The merged columns, in the manifest's order (NaN when the run has none).
    pub values: Vec<f64>,
}

/// One point of the axes (every key but `seed`), over its finished replicas.
#[derive(Debug, Clone, Serialize)]
pub struct PointRow {
    /// Axis labels by key.
    pub axes: BTreeMap<String, String>,
    /// Finished replicas.
    pub replicas: usize,
    /// Mean of each column over them.
    pub mean: Vec<f64>,
    /// Standard error of that mean, `s/√n` (NaN with fewer than two replicas).
    pub standard_error: Vec<f64>,
}

/// A merged column's dotted path, and whether it is optional: written `path?`, a value only
/// some runs have (absent from every finished run, it is no error but a column of NaN).
pub fn column_path(column: &str) -> (&str, bool) {
    match column.strip_suffix('?') {
        Some(p) => (p, true),
        None => (column, false),
    }
}

/// The columns' paths, as the tables name them.
fn paths(m: &Manifest) -> Vec<&str> {
    m.columns.iter().map(|c| column_path(c).0).collect()
}

/// The value at dotted `path` of a JSON document (a bool as 0/1; NaN when absent or null).
fn pick(v: &serde_json::Value, path: &str) -> f64 {
    let mut at = v;
    for p in path.split('.') {
        match at.get(p) {
            Some(x) => at = x,
            None => return f64::NAN,
        }
    }
    match at {
        serde_json::Value::Bool(b) => f64::from(u8::from(*b)),
        x => x.as_f64().unwrap_or(f64::NAN),
    }
}

/// Merges the finished runs of `m` (their states from `states`, as [`crate::status`] gives
/// them) into `m.root`: `runs.csv`, `runs.json`, `merged.csv`, `merged.json`.
pub fn merge(m: &Manifest, states: &[RunState]) -> Result<MergeReport, SweepError> {
    let mut runs = Vec::new();
    let mut missing = Vec::new();
    // Per column, whether any finished run's results have it.
    let mut found = vec![false; m.columns.len()];
    let mut done_doc: Option<serde_json::Value> = None;
    for (e, s) in m.entries.iter().zip(states) {
        let values = match (s, is_done(e)) {
            (RunState::Done, true) => {
                let path = e.out.join("results.json");
                let text = std::fs::read_to_string(&path).map_err(|x| SweepError::io(&path, x))?;
                let doc: serde_json::Value =
                    serde_json::from_str(&text).map_err(|x| SweepError::io(&path, x))?;
                for (f, c) in found.iter_mut().zip(&m.columns) {
                    let (path, optional) = column_path(c);
                    *f |= optional || path.split('.').try_fold(&doc, |at, p| at.get(p)).is_some();
                }
                let v = paths(m).iter().map(|c| pick(&doc, c)).collect();
                done_doc.get_or_insert(doc);
                v
            }
            _ => {
                let why = match s {
                    RunState::Failed(f) => format!("failed: {f}"),
                    other => other.word().to_string(),
                };
                missing.push((e.index, why));
                vec![f64::NAN; m.columns.len()]
            }
        };
        runs.push(RunRow {
            index: e.index,
            axes: e.axes.clone(),
            state: s.word().to_string(),
            values,
        });
    }
    if let Some(doc) = &done_doc
        && let Some(k) = found.iter().position(|f| !f)
    {
        return Err(absent_column(m, &m.columns[k], doc));
    }
    let points = points(&runs, m.columns.len());
    let mut report = MergeReport {
        incomplete: !missing.is_empty(),
        missing,
        runs,
        points,
        files: Vec::new(),
    };
    write_tables(m, &mut report)?;
    Ok(report)
}

/// A merged column that no finished run's `results.json` has, with the keys it does have at
/// the level where the path stops.
fn absent_column(m: &Manifest, column: &str, doc: &serde_json::Value) -> SweepError {
    let mut at = doc;
    let mut path = Vec::new();
    for p in column.split('.') {
        match at.get(p) {
            Some(x) => {
                at = x;
                path.push(p);
            }
            None => break,
        }
    }
    let keys: Vec<&str> = at
        .as_object()
        .map(|o| o.keys().map(String::as_str).collect())
        .unwrap_or_default();
    SweepError::Spec {
        file: m.root.join("manifest.json").display().to_string(),
        key: "merge.columns".into(),
        what: format!(
            "'{column}' is in no finished run's results.json; at '{}' it has: {}",
            if path.is_empty() {
                "(top)".to_string()
            } else {
                path.join(".")
            },
            keys.join(", ")
        ),
    }
}

/// The runs grouped by their axes without `seed`, in manifest order.
fn points(runs: &[RunRow], columns: usize) -> Vec<PointRow> {
    let mut order: Vec<BTreeMap<String, String>> = Vec::new();
    let mut groups: BTreeMap<Vec<(String, String)>, Vec<&RunRow>> = BTreeMap::new();
    for r in runs {
        let mut axes = r.axes.clone();
        axes.remove("seed");
        let key: Vec<(String, String)> = axes.clone().into_iter().collect();
        if !groups.contains_key(&key) {
            order.push(axes);
        }
        groups.entry(key).or_default().push(r);
    }
    order
        .into_iter()
        .map(|axes| {
            let key: Vec<(String, String)> = axes.clone().into_iter().collect();
            let done: Vec<&&RunRow> = groups[&key].iter().filter(|r| r.state == "done").collect();
            let n = done.len();
            let (mut mean, mut se) = (vec![f64::NAN; columns], vec![f64::NAN; columns]);
            for c in 0..columns {
                if n == 0 {
                    continue;
                }
                let m = done.iter().map(|r| r.values[c]).sum::<f64>() / n as f64;
                mean[c] = m;
                if n >= 2 {
                    let var = done.iter().map(|r| (r.values[c] - m).powi(2)).sum::<f64>()
                        / (n - 1) as f64;
                    se[c] = (var / n as f64).sqrt();
                }
            }
            PointRow {
                axes,
                replicas: n,
                mean,
                standard_error: se,
            }
        })
        .collect()
}

/// The `# INCOMPLETE: …` line of an incomplete table (empty otherwise).
fn incomplete_note(m: &Manifest, r: &MergeReport) -> String {
    if !r.incomplete {
        return String::new();
    }
    let which: Vec<String> = r
        .missing
        .iter()
        .map(|(k, w)| format!("{k} ({w})"))
        .collect();
    format!(
        "# INCOMPLETE: {} of {} runs not finished: {}\n",
        r.missing.len(),
        m.entries.len(),
        which.join("; ")
    )
}

/// `runs.csv`: a row per run.
fn runs_csv(m: &Manifest, r: &MergeReport, note: &str) -> String {
    let keys = &m.keys;
    let mut csv = format!(
        "{note}index,{},state,{}\n",
        keys.join(","),
        paths(m).join(",")
    );
    for row in &r.runs {
        let axes: Vec<&str> = keys
            .iter()
            .map(|k| row.axes.get(k).map_or("", String::as_str))
            .collect();
        let vals: Vec<String> = row.values.iter().map(|v| format!("{v:e}")).collect();
        let (i, s) = (row.index, &row.state);
        csv.push_str(&format!("{i},{},{s},{}\n", axes.join(","), vals.join(",")));
    }
    csv
}

/// `merged.csv`: a row per axis point, the replicas' means then their standard errors.
fn merged_csv(m: &Manifest, r: &MergeReport, note: &str) -> String {
    let keys: Vec<&str> = m
        .keys
        .iter()
        .map(String::as_str)
        .filter(|k| *k != "seed")
        .collect();
    let ses: Vec<String> = paths(m).iter().map(|c| format!("{c}_se")).collect();
    let mut csv = format!(
        "{note}{},replicas,{},{}\n",
        keys.join(","),
        paths(m).join(","),
        ses.join(",")
    );
    for p in &r.points {
        let axes: Vec<&str> = keys
            .iter()
            .map(|k| p.axes.get(*k).map_or("", String::as_str))
            .collect();
        let vals: Vec<String> = p
            .mean
            .iter()
            .chain(&p.standard_error)
            .map(|v| format!("{v:e}"))
            .collect();
        csv.push_str(&format!(
            "{},{},{}\n",
            axes.join(","),
            p.replicas,
            vals.join(",")
        ));
    }
    csv
}

fn write_tables(m: &Manifest, r: &mut MergeReport) -> Result<(), SweepError> {
    let note = incomplete_note(m, r);
    let files = [
        ("runs.csv", runs_csv(m, r, &note).into_bytes()),
        ("merged.csv", merged_csv(m, r, &note).into_bytes()),
        ("runs.json", json(&(r.incomplete, &r.missing, &r.runs))?),
        (
            "merged.json",
            json(&(r.incomplete, &r.missing, &paths(m), &r.points))?,
        ),
    ];
    for (name, bytes) in files {
        let path = m.root.join(name);
        write_atomic(&path, &bytes)?;
        r.files.push(path);
    }
    Ok(())
}

fn json<T: Serialize>(v: &T) -> Result<Vec<u8>, SweepError> {
    serde_json::to_vec_pretty(v).map_err(|e| SweepError::Io {
        path: "merge".into(),
        message: e.to_string(),
    })
}
