//! From a PIV scene's TOML to a checked [`PivScene`]: every key named in an error.

use super::schema::{PivFit, PivFormat, PivScene, PivSource, Synthetic};
use crate::checker::{Checker, syntax_message};
use crate::error::SceneError;

impl PivScene {
    /// Parses and checks a PIV scene.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, SceneError> {
        let s: PivScene = toml::from_str(text).map_err(|e| SceneError::Syntax {
            file: file.into(),
            message: syntax_message(&e),
        })?;
        s.checked(file)
    }

    /// Checks a PIV scene built in code exactly as [`PivScene::from_toml`] checks a file's, each
    /// value out of range named by its key; `file` names the scene in errors.
    pub fn checked(self, file: &str) -> Result<Self, SceneError> {
        let s = self;
        let c = Checker { file };
        c.file_name("name", &s.name)?;
        let p = &s.piv;
        check_source(p, &c)?;
        if let Some(g) = &p.synthetic {
            check_synthetic(g, &c)?;
        }
        if !(p.frame_interval.is_finite() && p.frame_interval > 0.0) {
            return Err(c.fail("piv.frame_interval", p.frame_interval, "must be > 0"));
        }
        check_fit(&s.fit, &c)?;
        Ok(s)
    }
}

/// The `[piv.synthetic]` table's values, each named by its key when out of range.
pub(super) fn check_synthetic(g: &Synthetic, c: &Checker<'_>) -> Result<(), SceneError> {
    if g.nx < 4 || g.ny < 4 || g.nx.checked_mul(g.ny).is_none_or(|n| n > 1 << 22) {
        return Err(c.fail("piv.synthetic.nx", g.nx, "nx, ny ≥ 4 and nx·ny ≤ 2^22"));
    }
    if !(g.spacing.is_finite() && g.spacing > 0.0) {
        return Err(c.fail("piv.synthetic.spacing", g.spacing, "must be > 0"));
    }
    if !(2..=100_000).contains(&g.frames) {
        return Err(c.fail("piv.synthetic.frames", g.frames, "must be in [2, 100000]"));
    }
    // The series is held whole: 16 B per vector and frame.
    let bytes = 16.0 * g.frames as f64 * (g.nx * g.ny) as f64;
    crate::memory::check(bytes).map_err(|e| {
        let what = format!("{} frames of {} × {}", g.frames, g.nx, g.ny);
        c.fail("piv.synthetic.frames", what, &format!("the series {e}"))
    })?;
    if !(g.xi_transverse.is_finite() && g.xi_transverse > 0.0) {
        return Err(c.fail(
            "piv.synthetic.xi_transverse",
            g.xi_transverse,
            "must be > 0",
        ));
    }
    if let Some(tc) = g.correlation_time
        && !(tc.is_finite() && tc > 0.0)
    {
        return Err(c.fail("piv.synthetic.correlation_time", tc, "must be > 0"));
    }
    if let Some(r) = g.modulus_ratio
        && !(r.is_finite() && r >= 1.0)
    {
        return Err(c.fail("piv.synthetic.modulus_ratio", r, "must be ≥ 1 ((B+μ)/μ)"));
    }
    Ok(())
}

/// The `[fit]` table's values, each named by its key when out of range.
pub(super) fn check_fit(f: &PivFit, c: &Checker<'_>) -> Result<(), SceneError> {
    if !(f.modulus_ratio.is_finite() && f.modulus_ratio >= 1.0) {
        return Err(c.fail(
            "fit.modulus_ratio",
            f.modulus_ratio,
            "must be ≥ 1 ((B+μ)/μ)",
        ));
    }
    if let Some(a) = f.cell_size
        && !(a.is_finite() && a > 0.0)
    {
        return Err(c.fail("fit.cell_size", a, "must be > 0"));
    }
    if let Some(b) = f.blocks
        && b < 2
    {
        return Err(c.fail("fit.blocks", b, "must be at least 2"));
    }
    for (key, v) in [
        ("fit.window", f.window),
        ("fit.q_max", f.q_max),
        ("fit.cell_area", f.cell_area),
    ] {
        if let Some(v) = v
            && !(v.is_finite() && v > 0.0)
        {
            return Err(c.fail(key, v, "must be > 0"));
        }
    }
    if let Some(o) = f.overlap
        && !(o.is_finite() && (0.0..1.0).contains(&o))
    {
        return Err(c.fail("fit.overlap", o, "must be a fraction in [0, 1)"));
    }
    if f.window.is_some() && f.overlap.is_some() {
        return Err(c.fail(
            "fit.overlap",
            "window and overlap",
            "give the window's side or the overlap, not both",
        ));
    }
    Ok(())
}

/// Checks the source keys: exactly one of `synthetic`, `csv` and `frames`; `format` with
/// `frames` only; `pixel_size` where the format is in pixels and nowhere else.
pub(crate) fn check_source(p: &PivSource, c: &Checker<'_>) -> Result<(), SceneError> {
    let given = [p.synthetic.is_some(), p.csv.is_some(), p.frames.is_some()];
    if given.iter().filter(|&&g| g).count() != 1 {
        return Err(c.fail(
            "piv",
            "synthetic/csv/frames",
            "give exactly one of `synthetic`, `csv` and `frames`",
        ));
    }
    match (&p.frames, p.format) {
        (Some(_), None) => {
            return Err(c.fail(
                "piv.format",
                "missing",
                "a folder of frames needs the program that wrote them: imagej, pivlab or openpiv",
            ));
        }
        (None, Some(f)) => {
            return Err(c.fail(
                "piv.format",
                f.name(),
                "only a folder of frames (`frames`) has a format; a `csv` file is swirl's CSV",
            ));
        }
        _ => {}
    }
    let in_pixels = matches!(p.format, Some(PivFormat::Imagej | PivFormat::Openpiv));
    match (p.pixel_size, in_pixels) {
        (None, true) => Err(c.fail(
            "piv.pixel_size",
            "missing",
            "ImageJ and OpenPIV write pixels: give the length of one pixel (e.g. 0.65 for µm)",
        )),
        (Some(s), true) => c.positive("piv.pixel_size", s),
        (Some(s), false) => Err(c.fail(
            "piv.pixel_size",
            s,
            "only for ImageJ and OpenPIV frames (CSV and PIVlab files name their units)",
        )),
        (None, false) => Ok(()),
    }
}
