//! `swirl.scene`: a scene run from Python, the checked way the command runs it (the same
//! checks, the same files, the same bits), with a progress bar; its results handed back as
//! `results.json`'s text, which the Python side turns into arrays.

use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use swirl_scene::{RunMonitor, Scene, SceneError, run_scene_with};

/// swirl's scene error as Python's: `OSError` for a file that could not be read or written,
/// `ValueError` for everything else (the message names the key and its line).
pub(crate) fn scene_error(e: SceneError) -> PyErr {
    match e {
        SceneError::Io { .. } | SceneError::Analysis(swirl_analysis::Error::Io { .. }) => {
            PyOSError::new_err(e.to_string())
        }
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// How a run shows its progress: the command's bar on stderr (drawn when it is a terminal), a
/// Python callable `progress(done, total)` (steps; for a notebook's bar), or nothing.
enum Progress {
    Bar,
    Callback(Py<PyAny>),
    Silent,
}

impl Progress {
    /// `True`, `False`, or a callable.
    fn of(p: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(if p.is_callable() {
            Progress::Callback(p.clone().unbind())
        } else if p.is_truthy()? {
            Progress::Bar
        } else {
            Progress::Silent
        })
    }
}

/// Calls between which a callback waits at least this long (the last step is always reported).
const CALLBACK_INTERVAL: std::time::Duration = std::time::Duration::from_millis(100);

/// The run's monitor: the bar, or the callback (with the GIL, at most every
/// [`CALLBACK_INTERVAL`]; its first exception is kept and raised when the run returns).
struct Monitor {
    bar: Option<ProgressBar>,
    callback: Option<Py<PyAny>>,
    last: Option<std::time::Instant>,
    error: Option<PyErr>,
}

impl RunMonitor for Monitor {
    fn progress(&mut self, done: u64, total: u64) {
        if let Some(b) = &self.bar {
            b.set_length(total);
            b.set_position(done);
        }
        let Some(cb) = &self.callback else { return };
        let now = std::time::Instant::now();
        let due = done == total || self.last.is_none_or(|t| now - t >= CALLBACK_INTERVAL);
        if self.error.is_none() && due {
            self.last = Some(now);
            if let Err(e) = Python::with_gil(|py| cb.call1(py, (done, total)).map(|_| ())) {
                self.error = Some(e);
            }
        }
    }
    fn note(&mut self, text: &str) {
        if let Some(b) = &self.bar {
            b.println(text);
        }
    }
}

/// Runs the checked `scene` into `out` (the command's default `runs/NAME`) without the GIL;
/// `(results.json's text, the folder)`.
fn run(
    py: Python<'_>,
    scene: Scene,
    out: Option<PathBuf>,
    progress: &Bound<'_, PyAny>,
) -> PyResult<(String, PathBuf)> {
    let out = out.unwrap_or_else(|| Path::new("runs").join(&scene.name));
    let progress = Progress::of(progress)?;
    let bar = matches!(progress, Progress::Bar).then(|| {
        let b = ProgressBar::new(1);
        b.set_style(
            ProgressStyle::with_template("{msg} [{bar:40}] {percent}% eta {eta}")
                .expect("a valid template")
                .progress_chars("=> "),
        );
        b.set_message(scene.name.clone());
        b
    });
    let callback = match progress {
        Progress::Callback(cb) => Some(cb),
        _ => None,
    };
    let (result, error) = py.allow_threads(|| {
        let mut monitor = Monitor {
            bar,
            callback,
            last: None,
            error: None,
        };
        let r = run_scene_with(&scene, &out, &mut monitor);
        if let Some(b) = monitor.bar {
            b.finish_and_clear();
        }
        (r, monitor.error)
    });
    let results = result.map_err(scene_error)?;
    if let Some(e) = error {
        return Err(e);
    }
    let text = serde_json::to_string(&results).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok((text, out))
}

/// Runs the scene file at `path` (TOML) into `out`; returns `(results.json's text, the folder)`.
#[pyfunction]
#[pyo3(signature = (path, out, progress))]
pub(crate) fn run_scene_file(
    py: Python<'_>,
    path: PathBuf,
    out: Option<PathBuf>,
    progress: &Bound<'_, PyAny>,
) -> PyResult<(String, PathBuf)> {
    let scene = Scene::read(&path).map_err(scene_error)?;
    run(py, scene, out, progress)
}

/// Runs the scene given as JSON text (a Python dict, `json.dumps`'d), checked as the TOML file
/// of the same tables would be (`name` names it in errors); returns `(results.json's text, the folder)`.
#[pyfunction]
#[pyo3(signature = (json, name, out, progress))]
pub(crate) fn run_scene_json(
    py: Python<'_>,
    json: &str,
    name: &str,
    out: Option<PathBuf>,
    progress: &Bound<'_, PyAny>,
) -> PyResult<(String, PathBuf)> {
    let scene = Scene::from_toml(&toml_text(json, name)?, name).map_err(scene_error)?;
    run(py, scene, out, progress)
}

/// A dict's tables (`json.dumps`'d) as TOML text, so that the one checked path reads them (its
/// messages name keys and lines of this text).
pub(crate) fn toml_text(json: &str, name: &str) -> PyResult<String> {
    let value: toml::Value = serde_json::from_str(json).map_err(|e| {
        PyValueError::new_err(format!(
            "{name}: not a scene's tables (TOML has no null; numbers, strings, booleans, lists \
             and dicts only): {e}"
        ))
    })?;
    toml::to_string(&value).map_err(|e| PyValueError::new_err(e.to_string()))
}
