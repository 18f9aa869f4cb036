//! The series of one `swirl experiment`: their output names, their checked PIV scenes (each
//! read once before anything is written), and the output folder claimed for them.

use crate::cli::CliError;
use std::path::{Path, PathBuf};

use super::experiment_args::ExperimentArgs;
use crate::scene::{PivFit, PivScene, PivSource};

/// One output name per series: the file's stem, or, where two series share it, enough of their
/// folders to tell them apart (`a/piv.csv`, `b/piv.csv` → `a-piv`, `b-piv`); the same file
/// given twice is refused.
pub(super) fn series_names(files: &[PathBuf]) -> Result<Vec<String>, CliError> {
    let paths: Vec<PathBuf> = files
        .iter()
        .map(|f| std::fs::canonicalize(f).map_err(|e| CliError::file(f, e)))
        .collect::<Result<_, _>>()?;
    for (i, p) in paths.iter().enumerate() {
        if let Some(j) = paths[..i].iter().position(|q| q == p) {
            return Err(format!(
                "{} and {} are the same series: give each once",
                files[j].display(),
                files[i].display()
            )
            .into());
        }
    }
    // Components from the last (the stem, without extension) backwards.
    let parts = |p: &Path| -> Vec<String> {
        let stem = p.file_stem().map(|s| s.to_string_lossy().into_owned());
        let up = p.parent().into_iter().flat_map(|d| {
            d.components().rev().filter_map(|c| match c {
                std::path::Component::Normal(s) => Some(s.to_string_lossy().into_owned()),
                _ => None,
            })
        });
        stem.into_iter().chain(up).collect()
    };
    let all: Vec<Vec<String>> = paths.iter().map(|p| parts(p)).collect();
    let suffix = |v: &[String], k: usize| v[..k.min(v.len())].to_vec();
    Ok(all
        .iter()
        .enumerate()
        .map(|(i, v)| {
            // The fewest trailing components no other series ends with.
            let k = (1..=v.len())
                .find(|&k| {
                    let mine = suffix(v, k);
                    all.iter()
                        .enumerate()
                        .all(|(j, w)| j == i || suffix(w, k) != mine)
                })
                .unwrap_or(v.len());
            let mut n = suffix(v, k);
            n.reverse();
            if n.is_empty() {
                "series".to_string()
            } else {
                n.join("-")
            }
        })
        .collect())
}

/// Makes `out` hold this run's series only: the series folders an earlier `experiment` listed
/// in `out/series.json` and this one does not write are removed (nothing it did not write is
/// touched), and `series.json` lists `names`.
pub(super) fn claim_folder(out: &Path, names: &[String]) -> Result<(), CliError> {
    let list = out.join("series.json");
    let earlier: Vec<String> = std::fs::read_to_string(&list)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default();
    for old in earlier.iter().filter(|o| !names.contains(o)) {
        // A listed name is one path component (series_names), never `..` or absolute.
        if Path::new(old).components().count() == 1 && !old.starts_with('.') {
            let _ = std::fs::remove_dir_all(out.join(old));
        }
    }
    let text = serde_json::to_string_pretty(names)?;
    super::report::write_atomic(&list, text.as_bytes()).map_err(|e| CliError::file(&list, e))
}

/// The checked scene of every series, read once to refuse a bad one before anything is
/// written.
pub(super) fn plan(a: &ExperimentArgs) -> Result<Vec<(String, PivScene)>, CliError> {
    let names = series_names(&a.files)?;
    let mut out = Vec::new();
    for (file, name) in a.files.iter().zip(names) {
        let (_, mut s) = scene(a, file, a.modulus_ratio)?;
        s.name = name.clone();
        crate::scene::load_piv_series(&s, Path::new("/"))?;
        out.push((name, s));
    }
    Ok(out)
}

/// The PIV scene of one series, checked as a scene file would be.
pub(super) fn scene(
    a: &ExperimentArgs,
    file: &Path,
    modulus_ratio: f64,
) -> Result<(String, PivScene), CliError> {
    let stem = file
        .file_stem()
        .map_or("series".into(), |s| s.to_string_lossy().into_owned());
    let path = std::fs::canonicalize(file).map_err(|e| CliError::file(file, e))?;
    let s = PivScene {
        name: stem.clone(),
        description: format!("experiment {}", file.display()),
        seed: 0,
        piv: source(a, &path)?,
        fit: PivFit {
            modulus_ratio,
            cell_size: a.cell_size,
            max_lag: None,
            blocks: a.blocks,
            window: a.window,
            overlap: a.overlap,
            q_max: a.q_max,
            cell_area: a.cell_area,
        },
    };
    // The same checks, with the keys named, as a scene file gets.
    s.checked(&format!("{} (command line)", file.display()))
        .map(|s| (stem, s))
        .map_err(CliError::from)
}

/// The source of one series: a CSV file, or a folder of frames in `--format`.
pub(super) fn source(a: &ExperimentArgs, path: &Path) -> Result<PivSource, CliError> {
    let folder = path.is_dir();
    if folder && a.format.is_none() {
        return Err(format!(
            "{} is a folder of per-frame files: say which program wrote them with \
             --format imagej|pivlab|openpiv",
            path.display()
        )
        .into());
    }
    let name = Some(path.display().to_string());
    Ok(PivSource {
        synthetic: None,
        csv: if folder { None } else { name.clone() },
        frames: if folder { name } else { None },
        format: a.format.filter(|_| folder),
        pixel_size: a.pixel_size.filter(|_| folder),
        frame_interval: a.frame_interval,
        length_unit: a.length_unit.clone(),
        time_unit: a.time_unit.clone(),
        velocity: Some(a.velocity),
    })
}
