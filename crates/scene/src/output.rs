//! Writing a run's outputs: every file through a temporary name and a rename, so a killed run
//! never leaves a partial file under a final name.

use std::path::Path;

use swirl_geometry::{Domain, PeriodicBox, Vec2};

use crate::error::SceneError;
use crate::results::{Curve, RunResults};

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
    let tmp = swirl_io::atomic::temporary_name(path);
    let mut f = std::fs::File::create(&tmp).map_err(|e| io_err(&tmp, e))?;
    f.write_all(bytes).map_err(|e| io_err(&tmp, e))?;
    f.sync_all().map_err(|e| io_err(&tmp, e))?;
    crate::pause::at_write(path);
    std::fs::rename(&tmp, path).map_err(|e| io_err(path, e))
}

/// One snapshot as the trajectory writer takes it.
#[derive(Clone, Copy)]
pub(crate) struct Shot<'a> {
    /// Its number among the run's snapshots (0 for the first).
    pub(crate) count: u64,
    /// Its step.
    pub(crate) step: u64,
    /// Its time (time units).
    pub(crate) time: f64,
    /// Positions of every particle (cells, then an open sheet's ring).
    pub(crate) positions: &'a [Vec2],
    /// Velocities.
    pub(crate) velocities: &'a [Vec2],
    /// Headings θ_i (empty when the model has none).
    pub(crate) angles: &'a [f64],
    /// For cells that divide: their ids and radii.
    pub(crate) cells: Option<(&'a [u64], &'a [f64])>,
}

/// The trajectory a scene asks for, gathered snapshot by snapshot: every `every`-th as one
/// frame with positions wrapped into the box (if periodic), velocities, polarities, species `C`
/// for the first `cells` particles and `R` for an open sheet's ring, radii when the model has them;
/// written as `trajectory.xyz`, `trajectory.gsd` or `trajectory/*.vtp` ([`swirl_io::xyz`],
/// [`swirl_io::gsd`], [`swirl_io::vtk`]).
pub(crate) struct TrajectoryOut {
    settings: crate::schema::TrajectorySettings,
    domain: Option<PeriodicBox>,
    cells: usize,
    radii: Option<Vec<f64>>,
    text: String,
    frames: Vec<swirl_io::Frame>,
    steps: Vec<u64>,
}

impl TrajectoryOut {
    pub(crate) fn new(
        settings: crate::schema::TrajectorySettings,
        domain: Option<PeriodicBox>,
        (cells, radii): (usize, Option<Vec<f64>>),
    ) -> Self {
        Self {
            settings,
            domain,
            cells,
            radii,
            text: String::new(),
            frames: Vec::new(),
            steps: Vec::new(),
        }
    }

    /// Snapshot `s`: kept if it is an `every`-th one, with the polarities
    /// `n_i = (cos θ_i, sin θ_i)` of its angles (none if empty), and for cells that divide its
    /// ids and radii.
    pub(crate) fn push(&mut self, s: &Shot<'_>) {
        let Shot {
            count,
            step,
            time,
            positions: pos,
            velocities: vel,
            angles,
            cells,
        } = *s;
        if !count.is_multiple_of(self.settings.every as u64) {
            return;
        }
        let domain = self.domain;
        let frame = swirl_io::Frame {
            time: Some(time),
            domain: domain.map(|b| [b.lx(), b.ly()]),
            species: (0..pos.len())
                .map(|i| if i < self.cells { "C" } else { "R" }.to_string())
                .collect(),
            positions: pos
                .iter()
                .map(|&p| domain.map_or(p, |b| b.wrap(p)))
                .collect(),
            velocities: Some(vel.to_vec()),
            radii: match cells {
                Some((_, r)) => Some(r.to_vec()),
                None => self.radii.clone(),
            },
            ids: cells.map(|(ids, _)| ids.to_vec()),
            polarities: (!angles.is_empty())
                .then(|| angles.iter().map(|a| Vec2::new(a.cos(), a.sin())).collect()),
        };
        match self.settings.format {
            crate::TrajectoryFormat::Xyz => swirl_io::xyz::append_xyz_frame(&mut self.text, &frame),
            crate::TrajectoryFormat::Gsd | crate::TrajectoryFormat::Vtp => {
                self.frames.push(frame);
                self.steps.push(step);
            }
        }
    }

    /// Writes the file into `out` (atomically).
    pub(crate) fn write(&self, out: &Path) -> Result<(), SceneError> {
        match self.settings.format {
            crate::TrajectoryFormat::Xyz => {
                write_atomic(&out.join("trajectory.xyz"), self.text.as_bytes())
            }
            crate::TrajectoryFormat::Gsd => {
                let path = out.join("trajectory.gsd");
                swirl_io::gsd::write_gsd(&path, &self.frames, &self.steps).map_err(|e| {
                    SceneError::Io {
                        path: path.display().to_string(),
                        message: e.to_string(),
                    }
                })
            }
            crate::TrajectoryFormat::Vtp => {
                let shapes = match self.radii {
                    Some(_) => swirl_io::vtk::Shapes::Points,
                    None => swirl_io::vtk::Shapes::Tiles,
                };
                let dir = out.join("trajectory");
                swirl_io::vtk::write_vtp_series(&dir, &self.frames, shapes).map_err(|e| {
                    SceneError::Io {
                        path: e.file,
                        message: e.what,
                    }
                })
            }
        }
    }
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
pub fn write_curves(curves: &[Curve], out: &Path) -> Result<(), SceneError> {
    for c in curves {
        let mut csv = String::new();
        for note in &c.notes {
            csv.push_str(&format!("# {note}\n"));
        }
        csv.push_str(&format!(
            "{},{},standard_error",
            csv_field(&c.x_label),
            csv_field(&c.y_label)
        ));
        let extra: Vec<(&str, &[f64])> = c
            .columns
            .iter()
            .map(|(l, v)| (l.as_str(), v.as_slice()))
            .chain(
                c.predictions
                    .iter()
                    .map(|p| (p.label.as_str(), p.values.as_slice())),
            )
            .collect();
        for (label, _) in &extra {
            csv.push_str(&format!(",{}", csv_field(label)));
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

/// A header field as RFC 4180 writes it: in double quotes (inner quotes doubled) when it holds a
/// comma, a quote or a line break, so that a label such as `continuum (B = 2.5, μ = 0.9)` stays
/// one column for numpy, pandas and Python's `csv`; as it is otherwise.
fn csv_field(label: &str) -> std::borrow::Cow<'_, str> {
    if label.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", label.replace('"', "\"\"")).into()
    } else {
        label.into()
    }
}

/// Removes the outputs an earlier run of another scene (or an edited one) left in its folder
/// `out`, which held its `.work/scene.json`, so that the folder holds exactly the run that
/// writes it: `results.json`, `timing.json`, every `.csv` and `.xyz` at the top and every `.svg`
/// in `plots/` (the names a run writes; nothing else is touched).
pub(crate) fn remove_stale_outputs(out: &Path) -> Result<(), SceneError> {
    let sweep = |dir: &Path, exts: &[&str]| -> Result<(), SceneError> {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return Ok(());
        };
        for e in entries.flatten() {
            let p = e.path();
            let ext = p.extension().and_then(|x| x.to_str()).unwrap_or("");
            let name = p.file_name().and_then(|x| x.to_str()).unwrap_or("");
            let ours = exts.contains(&ext) || name == "results.json" || name == "timing.json";
            if ours && p.is_file() {
                std::fs::remove_file(&p).map_err(|e| io_err(&p, e))?;
            }
        }
        Ok(())
    };
    sweep(out, &["csv", "xyz"])?;
    sweep(&out.join("plots"), &["svg"])
}

/// After a run that failed (not one that was killed, and not a file error, whose checkpoint a
/// retry resumes from): its working files are dropped, and `out` too when nothing else is in
/// it, so that a refused run leaves nothing behind.
pub(crate) fn clean_after_failure(out: &Path, error: &SceneError) {
    if matches!(error, SceneError::Io { .. }) {
        return;
    }
    let _ = std::fs::remove_dir_all(out.join(".work"));
    let _ = std::fs::remove_dir(out);
}

#[cfg(test)]
mod tests {
    use super::csv_field;

    #[test]
    fn header_fields_are_quoted_as_rfc_4180_says() {
        // RFC 4180 §2.6–2.7: a field with a comma, quote or line break is enclosed in double
        // quotes and an inner quote is written twice; any other field is left bare.
        assert_eq!(csv_field("q"), "q");
        assert_eq!(
            csv_field("continuum (q_m = 2π/a; B = 2.521, μ = 0.920 from D(q))"),
            "\"continuum (q_m = 2π/a; B = 2.521, μ = 0.920 from D(q))\""
        );
        assert_eq!(csv_field("a \"b\""), "\"a \"\"b\"\"\"");
        assert_eq!(csv_field("two\nlines"), "\"two\nlines\"");
    }
}
