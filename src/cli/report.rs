//! Where the commands write, and how: every report through a temporary name and a rename.

use std::path::{Path, PathBuf};

/// The folder under which the commands write (`runs/` in the working directory): `runs/NAME`
/// for a scene, `runs/validate`, `runs/bench`, `runs/inspect`.
pub fn output_root() -> PathBuf {
    PathBuf::from("runs")
}

/// Writes `contents` to `path` atomically (temporary file, fsync, rename), creating the folder.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    swirl_io::atomic::write(path, contents)
}

/// A value as a physicist writes it: with its standard error to two significant digits and the
/// value to the same decimal (`0.0579 ± 0.0013`, `(5.630 ± 0.010)e-6` in scientific form below
/// 10⁻³ or from 10⁵), or, with no error (an exact prediction), to four significant digits and
/// no `±`; an error that could not be estimated (NaN, infinite, negative) is said to be unknown.
pub(crate) fn value_with_error(x: f64, se: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if !se.is_finite() || se < 0.0 {
        // An SE that could not be estimated is not an exact value: say so.
        return format!("{} (SE unknown)", value_with_error(x, 0.0));
    }
    let scientific = x != 0.0 && !(1e-3..1e5).contains(&x.abs());
    let exp = if scientific {
        x.abs().log10().floor() as i32
    } else {
        0
    };
    let scale = 10f64.powi(exp);
    let (m, s) = (x / scale, se / scale);
    let decimals = if se > 0.0 && se.is_finite() {
        (1 - s.log10().floor() as i32).clamp(0, 12) as usize
    } else {
        let lead = if m == 0.0 {
            0
        } else {
            m.abs().log10().floor() as i32
        };
        (3 - lead).clamp(0, 12) as usize
    };
    let body = if se > 0.0 && se.is_finite() {
        format!("{m:.decimals$} ± {s:.decimals$}")
    } else {
        format!("{m:.decimals$}")
    };
    match (scientific, se > 0.0 && se.is_finite()) {
        (false, _) => body,
        (true, true) => format!("({body})e{exp}"),
        (true, false) => format!("{body}e{exp}"),
    }
}
