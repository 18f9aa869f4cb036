//! The ImageJ iterative PIV plugin's text output, one file per frame.

use std::path::Path;

use swirl_geometry::Vec2;

use super::{PivData, Units, frame_field, number, parse_error, read_series};
use crate::{Error, VelocityField};

/// One frame of the ImageJ iterative PIV plugin's text output: whitespace-separated rows whose
/// first four columns are `x y ux uy` (pixels; `ux, uy` the displacement over one frame
/// interval), `#` comments allowed. Velocities become `u·pixel_size/frame_interval`, positions
/// `x·pixel_size`. NaN vectors are masked.
pub fn parse_imagej_piv(
    text: &str,
    file: &str,
    pixel_size: f64,
    frame_interval: f64,
) -> Result<VelocityField, Error> {
    for (name, v) in [
        ("pixel size", pixel_size),
        ("frame interval", frame_interval),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::InvalidParameter {
                name,
                value: v,
                expected: "finite and positive",
            });
        }
    }
    let mut rows: Vec<(f64, f64, Vec2, usize)> = Vec::new();
    for (k, l) in text.lines().enumerate() {
        let line = k + 1;
        let t = l.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = t.split_whitespace().collect();
        if f.len() < 4 {
            return Err(parse_error(
                file,
                line,
                format!("{} columns, need at least 4 (x y ux uy)", f.len()),
            ));
        }
        let x = number(f[0], file, line, "x")?;
        let y = number(f[1], file, line, "y")?;
        if !(x.is_finite() && y.is_finite() && x.abs() < 1e15 && y.abs() < 1e15) {
            return Err(parse_error(
                file,
                line,
                format!("position ({x}, {y}) is not finite"),
            ));
        }
        let ux = number(f[2], file, line, "ux")?;
        let uy = number(f[3], file, line, "uy")?;
        if ux.is_infinite() || uy.is_infinite() {
            return Err(parse_error(file, line, "infinite displacement"));
        }
        rows.push((x, y, Vec2::new(ux, uy), line));
    }
    let scale = [pixel_size, pixel_size / frame_interval];
    frame_field(&rows, file, scale)
}

/// Reads one ImageJ PIV file per frame, in the order given (see [`parse_imagej_piv`]); all
/// frames must share one grid.
pub fn read_imagej_piv(
    paths: &[&Path],
    pixel_size: f64,
    frame_interval: f64,
    units: Units,
) -> Result<PivData, Error> {
    let parse = |t: &str, f: &str| parse_imagej_piv(t, f, pixel_size, frame_interval);
    read_series(paths, frame_interval, units, &parse)
}
