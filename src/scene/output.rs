//! Writing a run's outputs: every file through a temporary name and a rename, so a killed run
//! never leaves a partial file under a final name.

use std::path::{Path, PathBuf};

use swirl_geometry::{Domain, PeriodicBox, Vec2};

use super::{Curve, RunResults, SceneError};

pub(crate) fn io_err(path: &Path, e: std::io::Error) -> SceneError {
    SceneError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes `bytes` to `path` through a temporary file (fsynced) and a rename, so that a crash
/// never leaves a partial file under the final name.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SceneError> {
    use std::io::Write;
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let mut f = std::fs::File::create(&tmp).map_err(|e| io_err(&tmp, e))?;
    f.write_all(bytes).map_err(|e| io_err(&tmp, e))?;
    f.sync_all().map_err(|e| io_err(&tmp, e))?;
    super::pause::at_write(path);
    std::fs::rename(&tmp, path).map_err(|e| io_err(path, e))
}

/// Appends one snapshot to an extended-XYZ trajectory: positions wrapped into the box (if
/// periodic), velocities, species `C` for the first `cells` particles and `R` for an open
/// sheet's ring, radii when the model has them; every number exact ([`crate::trajectory`]).
pub(crate) fn append_xyz(
    text: &mut String,
    (time, pos, vel): (f64, &[Vec2], &[Vec2]),
    domain: Option<&PeriodicBox>,
    (cells, radii): (usize, Option<&[f64]>),
) {
    let frame = crate::trajectory::Frame {
        time: Some(time),
        domain: domain.map(|b| [b.lx(), b.ly()]),
        species: (0..pos.len())
            .map(|i| if i < cells { "C" } else { "R" }.to_string())
            .collect(),
        positions: pos
            .iter()
            .map(|&p| domain.map_or(p, |b| b.wrap(p)))
            .collect(),
        velocities: Some(vel.to_vec()),
        radii: radii.map(<[f64]>::to_vec),
        polarities: None,
    };
    crate::trajectory::append_xyz_frame(text, &frame);
}

/// `results.json`, `timing.json` and the curves' CSVs.
pub(crate) fn write_outputs(res: &RunResults, out: &Path) -> Result<(), SceneError> {
    let json = serde_json::to_string_pretty(res)?;
    write_atomic(&out.join("results.json"), json.as_bytes())?;
    let timing: serde_json::Map<String, serde_json::Value> = res
        .seconds
        .iter()
        .map(|(k, v)| (k.clone(), serde_json::json!(v)))
        .collect();
    write_atomic(
        &out.join("timing.json"),
        serde_json::to_string_pretty(&timing)?.as_bytes(),
    )?;
    write_curves(&res.curves, out)?;
    Ok(())
}

/// One CSV per curve, written atomically: the notes as `# ` lines (numpy's and pandas'
/// `comment='#'`), then `x, y, standard_error, columns…, predictions…`; a value that does not
/// exist (an empty bin) is `NaN`.
pub(crate) fn write_curves(curves: &[Curve], out: &Path) -> Result<(), SceneError> {
    for c in curves {
        let mut csv = String::new();
        for note in &c.notes {
            csv.push_str(&format!("# {note}\n"));
        }
        csv.push_str(&format!("{},{},standard_error", c.x_label, c.y_label));
        let extra: Vec<&(String, Vec<f64>)> = c.columns.iter().chain(&c.predictions).collect();
        for (label, _) in &extra {
            csv.push_str(&format!(",{label}"));
        }
        csv.push('\n');
        for k in 0..c.x.len() {
            csv.push_str(&format!("{:e},{:e},{:e}", c.x[k], c.y[k], c.se[k]));
            for (_, p) in &extra {
                csv.push_str(&format!(",{:e}", p[k]));
            }
            csv.push('\n');
        }
        write_atomic(&out.join(format!("{}.csv", c.name)), csv.as_bytes())?;
    }
    Ok(())
}
