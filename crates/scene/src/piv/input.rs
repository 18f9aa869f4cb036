//! Where a PIV scene's frames come from: one CSV file (`frame,x,y,vx,vy`), or a folder of one
//! file per frame as ImageJ's iterative PIV plugin, PIVlab or OpenPIV write them. The folder's
//! files are taken in natural order (`frame_2` before `frame_10`); when every name ends in a
//! number, a jump in the numbering is an error (a missing frame), not a silent gap.

use std::path::{Path, PathBuf};

use swirl_analysis::{PivData, Units, read_imagej_piv, read_openpiv, read_piv_csv_or, read_pivlab};

use super::schema::{PivFormat, PivSource};
use crate::error::SceneError;

/// The units a source is read in unless its files name their own: the scene's
/// `length_unit`/`time_unit`, by default µm and h.
pub(crate) fn given_units(p: &PivSource) -> Units {
    Units::new(
        p.length_unit.as_deref().unwrap_or("µm"),
        p.time_unit.as_deref().unwrap_or("h"),
    )
}

/// Why a source's units are only assumed, if they are: a CSV whose header names none, or
/// ImageJ and OpenPIV frames (pixels and frames), without the scene's `length_unit` and
/// `time_unit` (`--length-unit`, `--time-unit`). A generated field and PIVlab's exports (whose
/// header names its units, or whose units the scene must give) have none assumed.
pub(crate) fn assumed_units(p: &PivSource, named: bool) -> Option<String> {
    let pixels = matches!(p.format, Some(PivFormat::Imagej | PivFormat::Openpiv));
    let csv = p.csv.is_some() && !named;
    if p.synthetic.is_some() || !(csv || pixels) {
        return None;
    }
    let given = given_units(p);
    let mut missing = Vec::new();
    if p.length_unit.is_none() {
        missing.push(format!("lengths in {}", given.length));
    }
    if p.time_unit.is_none() {
        missing.push(format!("times in {}", given.time));
    }
    if missing.is_empty() {
        return None;
    }
    let what = if pixels {
        "the pixel size and frame interval name no unit"
    } else {
        "the CSV header names no units (x [µm], vx [µm/h])"
    };
    Some(format!(
        "assumed {}: {what} and none was given (--length-unit, --time-unit, or the scene's          piv.length_unit, piv.time_unit)",
        missing.join(" and ")
    ))
}

/// Reads the series of a `csv` or `frames` source relative to `base`: in the units the file's
/// header names (CSV, PIVlab), else in the scene's (`length_unit`, `time_unit`; default µm and
/// h), pixels converted by `pixel_size` and displacements per frame by `frame_interval`. A
/// synthetic source has no file and is an error.
pub fn read_piv_source(p: &PivSource, base: &Path) -> Result<PivData, SceneError> {
    let (fi, given) = (p.frame_interval, given_units(p));
    if p.synthetic.is_some() {
        return Err(SceneError::Value {
            file: base.display().to_string(),
            key: "piv.synthetic".into(),
            value: "a generated field".into(),
            allowed: "a `csv` file or a folder of `frames` to read".into(),
        });
    }
    if let Some(csv) = &p.csv {
        let path = base.join(csv);
        let data = read_piv_csv_or(&path, fi, given)?;
        header_agrees(p, &data.units, &path)?;
        return Ok(data);
    }
    let folder = base.join(p.frames.as_ref().expect("checked: one source"));
    let files = frame_files(&folder)?;
    let paths: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    let pixel = p.pixel_size.unwrap_or(1.0);
    let data = match p.format.expect("checked: frames have a format") {
        PivFormat::Imagej => read_imagej_piv(&paths, pixel, fi, given)?,
        PivFormat::Openpiv => read_openpiv(&paths, fi, [pixel, pixel / fi], given)?,
        PivFormat::Pivlab => {
            // A header-less export is in the units the scene names, if it names both.
            let own = match (&p.length_unit, &p.time_unit) {
                (Some(_), Some(_)) => Some(given.clone()),
                _ => None,
            };
            read_pivlab(&paths, fi, own.as_ref(), given)?
        }
    };
    Ok(data)
}

/// A unit the scene sets must agree with the one the CSV header names.
pub(super) fn header_agrees(p: &PivSource, units: &Units, path: &Path) -> Result<(), SceneError> {
    let set = [
        (&p.length_unit, &units.length, "length_unit"),
        (&p.time_unit, &units.time, "time_unit"),
    ];
    for (mine, header, key) in set {
        if let Some(m) = mine
            && m != header
        {
            return Err(SceneError::Value {
                file: path.display().to_string(),
                key: format!("piv.{key}"),
                value: m.clone(),
                allowed: format!("the CSV header names [{header}]: drop the key or make it agree"),
            });
        }
    }
    Ok(())
}

/// The regular, non-hidden files of `folder` in natural order; an empty folder, or numbered
/// names whose numbers jump, is an error naming the files.
pub(crate) fn frame_files(folder: &Path) -> Result<Vec<PathBuf>, SceneError> {
    let io = |e: std::io::Error| SceneError::Io {
        path: folder.display().to_string(),
        message: e.to_string(),
    };
    let mut names: Vec<String> = Vec::new();
    for entry in std::fs::read_dir(folder).map_err(io)? {
        let entry = entry.map_err(io)?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if !name.starts_with('.') && entry.file_type().map_err(io)?.is_file() {
            names.push(name);
        }
    }
    // natord: the numeric-aware order that file browsers use, so frame_10 follows frame_9.
    names.sort_by(|a, b| natord::compare(a, b));
    if names.is_empty() {
        return Err(SceneError::Io {
            path: folder.display().to_string(),
            message: "no frame files in the folder".into(),
        });
    }
    numbering_is_even(&names).map_err(|message| SceneError::Io {
        path: folder.display().to_string(),
        message,
    })?;
    Ok(names.into_iter().map(|n| folder.join(n)).collect())
}

/// The number at the end of a file's stem (`piv_0012.txt` → 12), if it has one.
pub(super) fn trailing_number(name: &str) -> Option<u64> {
    let stem = name.rsplit_once('.').map_or(name, |(s, _)| s);
    let digits = stem.len() - stem.trim_end_matches(|c: char| c.is_ascii_digit()).len();
    stem[stem.len() - digits..].parse().ok()
}

/// When every name ends in a number, successive numbers must step evenly; the first uneven
/// step names the two files (a frame missing between them, or one given twice).
pub(super) fn numbering_is_even(names: &[String]) -> Result<(), String> {
    let numbers: Option<Vec<u64>> = names.iter().map(|n| trailing_number(n)).collect();
    let Some(numbers) = numbers else {
        return Ok(());
    };
    let step = match numbers.as_slice() {
        [a, b, ..] => b.checked_sub(*a).unwrap_or(0),
        _ => return Ok(()),
    };
    for (k, w) in numbers.windows(2).enumerate() {
        if w[1].checked_sub(w[0]) != Some(step) || step == 0 {
            return Err(format!(
                "the frames' numbers step by {step} from {} but go from {} to {} ({} to {}): \
                 a frame is missing or numbered twice; remove the odd file or fill the gap",
                names[0],
                w[0],
                w[1],
                names[k],
                names[k + 1]
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn numbers_are_read_from_the_stem_end() {
        assert_eq!(trailing_number("piv_0012.txt"), Some(12));
        assert_eq!(trailing_number("frame7"), Some(7));
        assert_eq!(trailing_number("a.b"), None);
    }

    #[test]
    fn a_gap_or_a_repeat_is_named() {
        assert!(numbering_is_even(&names(&["f1.txt", "f2.txt", "f3.txt"])).is_ok());
        assert!(numbering_is_even(&names(&["f0", "f5", "f10"])).is_ok());
        let e = numbering_is_even(&names(&["f1", "f2", "f4"])).unwrap_err();
        assert!(e.contains("from 2 to 4") && e.contains("f2 to f4"), "{e}");
        assert!(numbering_is_even(&names(&["a1", "b1"])).is_err());
        // Names without numbers carry no numbering to check.
        assert!(numbering_is_even(&names(&["first", "second"])).is_ok());
    }
}
