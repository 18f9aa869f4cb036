//! `swirl reproduce --verify DIR`: the committed reproduction (`docs/reproduction`) derived again
//! from its committed runs. Every run in `DIR/runs/NAME/` must carry its results, its scene and
//! its provenance (the scene's SHA-256 matching its `scene.json`); every figure in
//! `DIR/figures/FIGURE/` is made again from those runs without a single step (si-moduli, which
//! has no runs, is recomputed at paper scale), and its section of `report.json`, its CSVs and its
//! SVGs must be the committed bytes; each SVG has its PNG beside it. Every committed sweep run in
//! `DIR/sweeps/SWEEP/runs/NNNN-HASH/` must carry its results, `scene.toml` (whose SHA-256 is the
//! folder's hash, `done.json`'s and the provenance's), `done.json` and its provenance with the
//! run's axes; fig2 is made from those runs.

use crate::cli::CliError;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use sha2::{Digest, Sha256};

use super::{Figure, Scale, Writer};
use crate::scene::{RunResults, Scene};

/// The fields every run's `provenance.json` carries.
pub(super) const PROVENANCE_FIELDS: [&str; 9] = [
    "commit",
    "swirl_version",
    "scene_name",
    "scene_sha256",
    "seed",
    "seconds_on_one_core",
    "threads",
    "machine_cores",
    "particles",
];

/// Runs the verification; exit code 0 when everything matches, 1 on any mismatch or missing
/// piece, 2 when `dir` is not a reproduction folder.
pub(super) fn run(dir: &Path, all: &[Figure]) -> ExitCode {
    let (runs, figures) = (dir.join("runs"), dir.join("figures"));
    if !runs.is_dir() || !figures.is_dir() {
        eprintln!(
            "error: {}: not a reproduction folder (it needs runs/ and figures/, as \
             docs/reproduction has)",
            dir.display()
        );
        return ExitCode::from(2);
    }
    let mut problems = match check_runs(&runs) {
        Ok(p) => p,
        Err(e) => vec![e.to_string()],
    };
    problems.extend(check_sweeps(&dir.join("sweeps")));
    let scratch = std::env::temp_dir().join(format!("swirl-verify-{}", std::process::id()));
    match folders(&figures) {
        Ok(names) => {
            for name in names {
                problems.extend(check_figure(
                    all,
                    &name,
                    (&figures.join(&name), &runs),
                    &scratch,
                ));
            }
        }
        Err(e) => problems.push(e.to_string()),
    }
    let _ = std::fs::remove_dir_all(&scratch);
    for p in &problems {
        eprintln!("verify: {p}");
    }
    if problems.is_empty() {
        eprintln!("verify: {} matches its runs", dir.display());
        ExitCode::SUCCESS
    } else {
        eprintln!("verify: {} problem(s) in {}", problems.len(), dir.display());
        ExitCode::from(1)
    }
}

/// The sub-folders of `dir`, sorted.
fn folders(dir: &Path) -> Result<Vec<String>, CliError> {
    let mut names = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| CliError::file(dir, e))? {
        let entry = entry.map_err(|e| CliError::file(dir, e))?;
        if entry.path().is_dir() {
            names.push(entry.file_name().to_string_lossy().into_owned());
        }
    }
    names.sort();
    Ok(names)
}

/// Every run's results, scene and provenance, and whether they agree.
fn check_runs(runs: &Path) -> Result<Vec<String>, CliError> {
    let mut problems = Vec::new();
    let names = folders(runs)?;
    if names.is_empty() {
        problems.push(format!("{}: no run", runs.display()));
    }
    for name in names {
        if let Err(e) = check_run(&runs.join(&name), &name) {
            problems.push(e.to_string());
        }
    }
    Ok(problems)
}

/// One run folder: `results.json`, `scene.json` and `provenance.json`, consistent.
fn check_run(dir: &Path, name: &str) -> Result<(), CliError> {
    let at = |f: &str| dir.join(f);
    let read = |f: &str| std::fs::read(at(f)).map_err(|e| CliError::file(&at(f), e));
    let res = RunResults::read(&at("results.json"))?;
    let scene_bytes = read("scene.json")?;
    let scene: Scene = serde_json::from_slice(&scene_bytes)
        .map_err(|e| format!("{}: {e}", at("scene.json").display()))?;
    let prov: serde_json::Value = serde_json::from_slice(&read("provenance.json")?)
        .map_err(|e| format!("{}: {e}", at("provenance.json").display()))?;
    let p = at("provenance.json").display().to_string();
    for field in PROVENANCE_FIELDS {
        if prov.get(field).is_none_or(|v| v.is_null()) {
            return Err(format!("{p}: no `{field}`").into());
        }
    }
    let sha: String = Sha256::digest(&scene_bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let expect = [
        (
            "scene_sha256",
            serde_json::json!(sha),
            "the SHA-256 of scene.json",
        ),
        ("scene_name", serde_json::json!(name), "the run's folder"),
        (
            "seed",
            serde_json::json!(res.scene.seed),
            "results.json's seed",
        ),
        (
            "particles",
            serde_json::json!(res.particles),
            "results.json's particles",
        ),
    ];
    for (field, want, what) in expect {
        if prov[field] != want {
            return Err(format!("{p}: `{field}` = {} is not {what}, {want}", prov[field]).into());
        }
    }
    if scene != res.scene {
        return Err(format!(
            "{}: its scene is not the one in scene.json",
            at("results.json").display()
        )
        .into());
    }
    Ok(())
}

/// Every committed sweep run (`sweeps/SWEEP/runs/NNNN-HASH/`): its results, its `scene.toml`
/// (whose SHA-256, the sweep's hash, names the folder and is in `done.json` and the provenance)
/// and the provenance's fields.
fn check_sweeps(sweeps: &Path) -> Vec<String> {
    let Ok(names) = folders(sweeps) else {
        return Vec::new();
    };
    let mut problems = Vec::new();
    for sweep in names {
        let runs = sweeps.join(&sweep).join("runs");
        match folders(&runs) {
            Ok(list) => {
                for run in list {
                    if let Err(e) = check_sweep_run(&runs.join(&run), &run) {
                        problems.push(e.to_string());
                    }
                }
            }
            Err(e) => problems.push(e.to_string()),
        }
    }
    problems
}

/// One sweep run folder `NNNN-HASH`: consistent results, scene, `done.json` and provenance.
fn check_sweep_run(dir: &Path, folder: &str) -> Result<(), CliError> {
    let at = |f: &str| dir.join(f);
    let read = |f: &str| std::fs::read(at(f)).map_err(|e| CliError::file(&at(f), e));
    let res = RunResults::read(&at("results.json"))?;
    let text = read("scene.toml")?;
    let sha: String = Sha256::digest(&text)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let json = |f: &str| -> Result<serde_json::Value, CliError> {
        serde_json::from_slice(&read(f)?).map_err(|e| format!("{}: {e}", at(f).display()).into())
    };
    let (prov, done) = (json("provenance.json")?, json("done.json")?);
    let p = at("provenance.json").display().to_string();
    for field in PROVENANCE_FIELDS.iter().chain(&["axes"]) {
        if prov.get(field).is_none_or(|v| v.is_null()) {
            return Err(format!("{p}: no `{field}`").into());
        }
    }
    let short = folder.split_once('-').map_or("", |(_, h)| h);
    if prov["scene_sha256"] != sha
        || done["hash"] != sha
        || !sha.starts_with(short)
        || short.is_empty()
    {
        return Err(format!(
            "{}: its SHA-256 {sha} is not the folder's, done.json's and the provenance's hash",
            at("scene.toml").display()
        )
        .into());
    }
    let text = String::from_utf8_lossy(&text);
    let scene = Scene::from_toml(&text, &at("scene.toml").display().to_string())?;
    if scene != res.scene || prov["seed"] != serde_json::json!(res.scene.seed) {
        return Err(format!(
            "{}: its scene or seed is not the one in scene.toml",
            at("results.json").display()
        )
        .into());
    }
    Ok(())
}

/// One committed figure made again from the committed runs, file by file.
fn check_figure(
    all: &[Figure],
    name: &str,
    (committed, runs): (&Path, &Path),
    scratch: &Path,
) -> Vec<String> {
    let Some(fig) = all.iter().find(|f| f.name == name) else {
        return vec![format!(
            "figures/{name}: no such figure (swirl reproduce --list)"
        )];
    };
    let Ok(make) = fig.run else {
        return vec![format!("figures/{name}: the figure is not reproduced yet")];
    };
    let out = scratch.join(name);
    if let Err(e) = std::fs::create_dir_all(&out) {
        return vec![format!("{}: {e}", out.display())];
    }
    let w = Writer {
        dir: out.clone(),
        runs: runs.to_path_buf(),
        read_only: true,
        piv: None,
    };
    let section = match make(Scale::Paper, &w) {
        Ok(s) => s,
        Err(e) => return vec![format!("figures/{name}: {e}")],
    };
    let mut problems = compare_section(name, committed, &section);
    problems.extend(compare_files(name, committed, &out));
    problems.extend(compare_listed(name, (committed, &out), &section.files));
    if problems.is_empty() {
        eprintln!(
            "verify: {name}: {} rows and every panel as committed",
            section.rows.len()
        );
    }
    problems
}

/// The figure's section of the committed `report.json` against the one made again.
fn compare_section(name: &str, committed: &Path, section: &super::report::Section) -> Vec<String> {
    let path = committed.join("report.json");
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) => return vec![format!("{}: {e}", path.display())],
    };
    let json: serde_json::Value = match serde_json::from_str(&text) {
        Ok(j) => j,
        Err(e) => return vec![format!("{}: {e}", path.display())],
    };
    let Some(old) = json["sections"]
        .as_array()
        .and_then(|s| s.iter().find(|s| s["figure"] == name))
    else {
        return vec![format!("{}: no section `{name}`", path.display())];
    };
    let new = match serde_json::to_value(section) {
        Ok(v) => v,
        Err(e) => return vec![e.to_string()],
    };
    let mut problems = Vec::new();
    for key in ["title", "protocol", "rows", "notes", "files"] {
        if old[key] != new[key] {
            problems.push(format!(
                "{}: `{key}` differs from the one made again from the runs",
                path.display()
            ));
        }
    }
    problems
}

/// The CSVs the section lists in sub-folders of the figure (fig2's merged tables, fig4's fits),
/// made again against the committed ones, byte for byte.
fn compare_listed(name: &str, (committed, made): (&Path, &Path), files: &[String]) -> Vec<String> {
    let mut problems = Vec::new();
    for f in files
        .iter()
        .filter(|f| f.contains('/') && f.ends_with(".csv"))
    {
        match (
            std::fs::read(committed.join(f)),
            std::fs::read(made.join(f)),
        ) {
            (Ok(a), Ok(b)) if a == b => {}
            (Ok(_), Ok(_)) => problems.push(format!(
                "figures/{name}/{f}: differs from the one made again"
            )),
            (Err(_), _) => problems.push(format!("figures/{name}/{f}: missing")),
            (_, Err(e)) => problems.push(format!("{}: {e}", made.join(f).display())),
        }
    }
    problems
}

/// The CSVs and SVGs made again against the committed ones, byte for byte; a PNG beside each
/// committed SVG.
fn compare_files(name: &str, committed: &Path, made: &Path) -> Vec<String> {
    let mut problems = Vec::new();
    let list = |dir: &Path| -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
            .map(|r| r.filter_map(|e| e.ok().map(|e| e.path())).collect())
            .unwrap_or_default();
        v.sort();
        v
    };
    for path in list(made) {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        if !matches!(ext, "csv" | "svg") {
            continue;
        }
        let file = path
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default();
        let old = committed.join(&file);
        match (std::fs::read(&old), std::fs::read(&path)) {
            (Ok(a), Ok(b)) if a == b => {}
            (Ok(_), Ok(_)) => problems.push(format!(
                "figures/{name}/{file}: differs from the one made again"
            )),
            (Err(_), _) => problems.push(format!("figures/{name}/{file}: missing")),
            (_, Err(e)) => problems.push(format!("{}: {e}", path.display())),
        }
        if ext == "svg" && !old.with_extension("png").exists() {
            problems.push(format!("figures/{name}/{file}: no PNG beside it"));
        }
    }
    for path in list(committed) {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        let file = path
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default();
        if matches!(ext, "csv" | "svg") && !made.join(&file).exists() {
            problems.push(format!(
                "figures/{name}/{file}: the figure no longer makes it"
            ));
        }
    }
    problems
}
