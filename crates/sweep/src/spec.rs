//! A sweep spec (TOML): a base scene, axes of scene keys with their values, replica seeds and
//! what to merge; expanded into one scene per run. Every rejection names the spec file and the
//! key.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::SweepError;

/// A parsed and checked sweep spec.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// Name (the output folder `runs/sweeps/NAME` by default).
    pub name: String,
    /// Free text.
    pub description: String,
    /// The base scene as a TOML table (from `base = "FILE"` or an inline `[scene]`).
    pub base: toml::Table,
    /// The axes, in order (the last varies fastest).
    pub axes: Vec<Axis>,
    /// Replica seeds (`scene.seed` of each replica); the base's seed alone when absent.
    pub seeds: Vec<u64>,
    /// Attempts after the first when a run fails (2).
    pub retries: u32,
    /// The columns of `results.json` to merge, as dotted paths (e.g. `tau_alpha.value`); a path
    /// ending in `?` is a value only some runs have ([`crate::column_path`]).
    pub columns: Vec<String>,
    /// The spec file, for errors and relative paths.
    pub file: PathBuf,
}

/// One axis: a scene key and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The dotted scene key, e.g. `dynamics.persistence_time`.
    pub key: String,
    /// The values, in order; each may also set other keys (`{ value = …, set = { … } }`).
    pub values: Vec<AxisValue>,
}

/// One value of an axis.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisValue {
    /// The value of the axis key (also its label in the merged table); `None` leaves the key
    /// unset, as for the thermal column's persistence time.
    pub value: Option<toml::Value>,
    /// Further keys this value sets (dotted key → value).
    pub set: Vec<(String, toml::Value)>,
    /// Its label in tables and plots.
    pub label: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    name: String,
    #[serde(default)]
    description: String,
    base: Option<String>,
    scene: Option<toml::Table>,
    #[serde(default)]
    axis: Vec<RawAxis>,
    seeds: Option<Vec<u64>>,
    retries: Option<u32>,
    #[serde(default)]
    merge: RawMerge,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawMerge {
    #[serde(default)]
    columns: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAxis {
    key: String,
    values: Option<Vec<toml::Value>>,
    range: Option<RawRange>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRange {
    from: f64,
    to: f64,
    points: usize,
    #[serde(default)]
    scale: Scale,
}

#[derive(Deserialize, Default, Clone, Copy, PartialEq)]
#[serde(rename_all = "lowercase")]
enum Scale {
    #[default]
    Linear,
    Log,
}

impl SweepSpec {
    /// Reads and checks a spec file (its `base` is relative to the spec's folder).
    pub fn read(path: &Path) -> Result<Self, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|e| SweepError::io(path, e))?;
        Self::from_toml(&text, path)
    }

    /// Parses and checks a spec; `path` names it in errors and anchors a relative `base`.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, SweepError> {
        let file = path.display().to_string();
        let raw: RawSpec = toml::from_str(text).map_err(|e| SweepError::Spec {
            file: file.clone(),
            key: "(syntax)".into(),
            what: swirl_scene::syntax_message(&e),
        })?;
        let bad = |key: &str, what: String| SweepError::Spec {
            file: file.clone(),
            key: key.to_string(),
            what,
        };
        let base =
            match (&raw.base, raw.scene) {
                (Some(b), None) => {
                    let at = path.parent().unwrap_or(Path::new(".")).join(b);
                    let t = std::fs::read_to_string(&at)
                        .map_err(|e| bad("base", format!("{}: {e}", at.display())))?;
                    toml::from_str(&t).map_err(|e| bad("base", format!("{}: {e}", at.display())))?
                }
                (None, Some(t)) => t,
                _ => return Err(bad(
                    "base",
                    "give the base scene as base = \"FILE\" or as a [scene] table, one of the two"
                        .into(),
                )),
            };
        let seeds = match raw.seeds {
            Some(s) if s.is_empty() => {
                return Err(bad(
                    "seeds",
                    "is empty: give at least one seed, or leave it out".into(),
                ));
            }
            s => s.unwrap_or_default(),
        };
        let mut axes = Vec::new();
        for (k, a) in raw.axis.into_iter().enumerate() {
            axes.push(axis(a, &format!("axis[{k}]"), &bad)?);
        }
        check_axes(&axes, &seeds, &bad)?;
        Ok(Self {
            name: raw.name,
            description: raw.description,
            base,
            axes,
            seeds,
            retries: raw.retries.unwrap_or(2),
            columns: raw.merge.columns,
            file: path.to_path_buf(),
        })
    }
}

/// The most runs a sweep may plan (the product of its axes' lengths and its seeds).
pub const MAX_RUNS: usize = 100_000;

/// Every scene key set by one axis only (an axis's own key, or one its values `set`), `seed`
/// on no axis when `seeds` is given, and at most [`MAX_RUNS`] runs.
fn check_axes(
    axes: &[Axis],
    seeds: &[u64],
    bad: &dyn Fn(&str, String) -> SweepError,
) -> Result<(), SweepError> {
    let mut owner: std::collections::BTreeMap<&str, usize> = Default::default();
    for (k, a) in axes.iter().enumerate() {
        let mut keys: Vec<&str> = vec![a.key.as_str()];
        for v in &a.values {
            keys.extend(v.set.iter().map(|(key, _)| key.as_str()));
        }
        keys.sort_unstable();
        keys.dedup();
        for key in keys {
            if let Some(j) = owner.insert(key, k)
                && j != k
            {
                return Err(bad(
                    &format!("axis[{k}].key"),
                    format!("'{key}' is set by axis[{j}] too: one key, one axis (combine them)"),
                ));
            }
        }
    }
    if !seeds.is_empty()
        && let Some(&k) = owner.get("seed")
    {
        return Err(bad(
            &format!("axis[{k}].key"),
            "'seed' is an axis and `seeds` are given: replicas come from `seeds`, leave one out"
                .into(),
        ));
    }
    let runs =
        axes.iter().map(|a| a.values.len() as f64).product::<f64>() * seeds.len().max(1) as f64;
    if runs > MAX_RUNS as f64 {
        return Err(bad(
            "axis",
            format!(
                "the axes and seeds make {runs:.3e} runs, more than the {MAX_RUNS} a sweep may \
                 plan: use fewer points or split the sweep"
            ),
        ));
    }
    Ok(())
}

fn axis(
    a: RawAxis,
    at: &str,
    bad: &dyn Fn(&str, String) -> SweepError,
) -> Result<Axis, SweepError> {
    let values = match (a.values, a.range) {
        (Some(v), None) => v
            .into_iter()
            .enumerate()
            .map(|(k, v)| axis_value(v, &format!("{at}.values[{k}]"), bad))
            .collect::<Result<Vec<_>, _>>()?,
        (None, Some(r)) => range(&r, &format!("{at}.range"), bad)?
            .into_iter()
            .map(|x| AxisValue {
                label: format!("{x:e}"),
                value: Some(toml::Value::Float(x)),
                set: Vec::new(),
            })
            .collect(),
        _ => {
            return Err(bad(
                at,
                "give `values = [...]` or `range = { from, to, points }`, one of the two".into(),
            ));
        }
    };
    if values.is_empty() {
        return Err(bad(&format!("{at}.values"), "is empty".into()));
    }
    if a.key.is_empty() || a.key.split('.').any(str::is_empty) {
        return Err(bad(
            &format!("{at}.key"),
            format!("'{}' is not a dotted scene key", a.key),
        ));
    }
    Ok(Axis { key: a.key, values })
}

/// A plain value, or `{ value = …, set = { "key" = … }, label = "…" }`.
fn axis_value(
    v: toml::Value,
    at: &str,
    bad: &dyn Fn(&str, String) -> SweepError,
) -> Result<AxisValue, SweepError> {
    let toml::Value::Table(t) = v else {
        let label = match &v {
            toml::Value::String(s) => s.clone(),
            other => other.to_string(),
        };
        return Ok(AxisValue {
            value: Some(v),
            set: Vec::new(),
            label,
        });
    };
    for key in t.keys() {
        if !["value", "set", "label"].contains(&key.as_str()) {
            return Err(bad(
                &format!("{at}.{key}"),
                "unknown: a value table has value, set and label".into(),
            ));
        }
    }
    let set = match t.get("set") {
        Some(toml::Value::Table(s)) => s.iter().map(|(k, v)| (k.clone(), v.clone())).collect(),
        Some(_) => {
            return Err(bad(
                &format!("{at}.set"),
                "must be a table of dotted keys".into(),
            ));
        }
        None => Vec::new(),
    };
    let value = t.get("value").cloned();
    let label = match (t.get("label"), &value) {
        (Some(toml::Value::String(s)), _) => s.clone(),
        (Some(_), _) => return Err(bad(&format!("{at}.label"), "must be a string".into())),
        (None, Some(v)) => v.to_string(),
        (None, None) => {
            return Err(bad(
                &format!("{at}.label"),
                "a value table without `value` needs a label".into(),
            ));
        }
    };
    Ok(AxisValue { value, set, label })
}

/// `points` values from `from` to `to` (both included), evenly or logarithmically spaced.
fn range(
    r: &RawRange,
    at: &str,
    bad: &dyn Fn(&str, String) -> SweepError,
) -> Result<Vec<f64>, SweepError> {
    if !(r.from.is_finite() && r.to.is_finite()) {
        return Err(bad(
            &format!("{at}.from"),
            "from and to must be finite".into(),
        ));
    }
    if !(2..=100_000).contains(&r.points) {
        return Err(bad(
            &format!("{at}.points"),
            format!("{} must be in [2, 100000]", r.points),
        ));
    }
    if r.scale == Scale::Log && !(r.from > 0.0 && r.to > 0.0) {
        return Err(bad(
            &format!("{at}.from"),
            format!("a log range needs from, to > 0 (got {}, {})", r.from, r.to),
        ));
    }
    let m = (r.points - 1) as f64;
    Ok((0..r.points)
        .map(|k| {
            let s = k as f64 / m;
            match (r.scale, k) {
                (_, 0) => r.from,
                (_, k) if k == r.points - 1 => r.to,
                (Scale::Linear, _) => r.from + (r.to - r.from) * s,
                // Rounded to 12 significant digits, so 10^-2 reads back as 1e-2.
                (Scale::Log, _) => round12((r.from.ln() + (r.to / r.from).ln() * s).exp()),
            }
        })
        .collect())
}

fn round12(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}

/// Sets the dotted `key` of `table` to `value`, creating tables on the way.
pub(crate) fn set_key(
    table: &mut toml::Table,
    key: &str,
    value: toml::Value,
) -> Result<(), String> {
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts.pop().expect("a non-empty key");
    let mut t = table;
    for p in parts {
        let entry = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = match entry {
            toml::Value::Table(inner) => inner,
            _ => return Err(format!("`{p}` in `{key}` is not a table")),
        };
    }
    t.insert(last.to_string(), value);
    Ok(())
}
