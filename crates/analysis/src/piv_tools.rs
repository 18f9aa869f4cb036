//! Readers for the text exports of two PIV programs, one file per frame:
//! PIVlab's ASCII export (its info lines, a header `x [m],y [m],u [m/s],v [m/s],Vector type [-]`,
//! comma, tab or space delimited; units converted) and OpenPIV's `tools.save` output
//! (`# x y u v flags mask`, tab delimited; flags and masks honoured). Every rejection names the
//! file and line.

use std::path::Path;

use swirl_geometry::Vec2;

use crate::piv::{frame_field, number, parse_error, read_series};
use crate::{Error, PivData, Units, VelocityField};

/// Metres per length unit, for the units PIVlab writes and those a user may ask for.
fn metres(unit: &str) -> Option<f64> {
    Some(match unit {
        "m" => 1.0,
        "cm" => 1e-2,
        "mm" => 1e-3,
        "µm" | "μm" | "um" => 1e-6,
        "nm" => 1e-9,
        _ => return None,
    })
}

/// Seconds per time unit.
fn seconds(unit: &str) -> Option<f64> {
    Some(match unit {
        "s" => 1.0,
        "ms" => 1e-3,
        "min" => 60.0,
        "h" => 3600.0,
        _ => return None,
    })
}

/// How many `to` make one `from`, for a unit pair of one kind (`same` units always convert,
/// e.g. `px` to `px` or `frame` to `frame`).
fn factor(from: &str, to: &str, per: fn(&str) -> Option<f64>) -> Option<f64> {
    if from == to {
        return Some(1.0);
    }
    Some(per(from)? / per(to)?)
}

/// The factors that take a file's positions (`length`) and velocities (`velocity`, `L/T`) to
/// `target`; an error names the header line and the unit that does not convert.
fn conversion(
    length: &str,
    velocity: &str,
    target: &Units,
    at: (&str, usize),
) -> Result<[f64; 2], Error> {
    let bad = |what: String| parse_error(at.0, at.1, what);
    let to_len = |u: &str| {
        factor(u, &target.length, metres).ok_or_else(|| {
            bad(format!(
                "length unit [{u}] does not convert to [{}] (known: m, cm, mm, µm, nm; px only to px)",
                target.length
            ))
        })
    };
    let position = to_len(length)?;
    let Some((vl, vt)) = velocity.split_once('/') else {
        return Err(bad(format!(
            "velocity unit [{velocity}] must read length/time, e.g. [m/s]"
        )));
    };
    let time = factor(vt.trim(), &target.time, seconds).ok_or_else(|| {
        bad(format!(
            "time unit [{}] does not convert to [{}] (known: s, ms, min, h; frame only to frame)",
            vt.trim(),
            target.time
        ))
    })?;
    // v [L/T] → v·(L/L_t)/(T/T_t) [L_t/T_t].
    Ok([position, to_len(vl.trim())? / time])
}

/// The `name [unit]` pairs of a header line, whatever the delimiter.
fn header_units(header: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut rest = header;
    while let (Some(a), Some(b)) = (rest.find('['), rest.find(']')) {
        if b < a {
            break;
        }
        let name = rest[..a].trim_matches(|c: char| c == ',' || c == '\t' || c.is_whitespace());
        out.push((name.to_lowercase(), rest[a + 1..b].trim().to_string()));
        rest = &rest[b + 1..];
    }
    out
}

/// A data line's fields: comma separated if it holds a comma, else by tabs or spaces.
fn fields(line: &str) -> Vec<&str> {
    if line.contains(',') {
        line.split(',').map(str::trim).collect()
    } else {
        line.split_whitespace().collect()
    }
}

/// One row `x y u v` with its line, checked: a finite position and a finite or NaN velocity.
fn vector(f: &[&str], at: (&str, usize)) -> Result<(f64, f64, Vec2, usize), Error> {
    if f.len() < 4 {
        return Err(parse_error(
            at.0,
            at.1,
            format!("{} columns, need at least 4 (x y u v)", f.len()),
        ));
    }
    let x = number(f[0], at.0, at.1, "x")?;
    let y = number(f[1], at.0, at.1, "y")?;
    if !(x.is_finite() && y.is_finite() && x.abs() < 1e15 && y.abs() < 1e15) {
        return Err(parse_error(
            at.0,
            at.1,
            format!("position ({x}, {y}) is not finite"),
        ));
    }
    let u = Vec2::new(
        number(f[2], at.0, at.1, "u")?,
        number(f[3], at.0, at.1, "v")?,
    );
    if u.x.is_infinite() || u.y.is_infinite() {
        return Err(parse_error(
            at.0,
            at.1,
            "infinite velocity (NaN marks a missing vector)",
        ));
    }
    Ok((x, y, u, at.1))
}

/// One frame of PIVlab's ASCII export: optional info lines (`PIVlab…`, `FRAME: …`), an
/// optional header naming the columns with units (`x [m]`, `u [m/s]`, `Vector type [-]`,
/// further derived columns ignored), then `x y u v [w] type …` per vector, comma, tab or space
/// delimited. Positions and velocities are converted from the header's units (or `file_units`
/// when the file has no header) to `units`; a vector of type 0 (masked) or with a NaN component
/// is masked.
pub fn parse_pivlab(
    text: &str,
    file: &str,
    file_units: Option<&Units>,
    units: &Units,
) -> Result<VelocityField, Error> {
    let mut rows = Vec::new();
    let mut scale: Option<[f64; 2]> = None;
    let mut type_column = 4;
    for (k, raw) in text.lines().enumerate() {
        let (line, t) = (k + 1, raw.trim());
        if t.is_empty() || t.starts_with("PIVlab") || t.starts_with("FRAME:") {
            continue;
        }
        let f = fields(t);
        if rows.is_empty() && scale.is_none() && f[0].parse::<f64>().is_err() {
            let named = header_units(t);
            let unit = |n: &str| named.iter().find(|(c, _)| c == n).map(|(_, u)| u.clone());
            let (Some(l), Some(v)) = (unit("x"), unit("u")) else {
                return Err(parse_error(
                    file,
                    line,
                    format!("header '{t}' names no 'x [unit]' and 'u [unit]' columns"),
                ));
            };
            if named.iter().any(|(c, _)| c == "w") {
                type_column = 5;
            }
            scale = Some(conversion(&l, &v, units, (file, line))?);
            continue;
        }
        let (x, y, mut u, line) = vector(&f, (file, line))?;
        if let Some(kind) = f.get(type_column)
            && number(kind, file, line, "vector type")? == 0.0
        {
            u = Vec2::new(f64::NAN, f64::NAN);
        }
        rows.push((x, y, u, line));
    }
    let scale = match (scale, file_units) {
        (Some(s), _) => s,
        (None, Some(fu)) => {
            let velocity = format!("{}/{}", fu.length, fu.time);
            conversion(&fu.length, &velocity, units, (file, 1))?
        }
        (None, None) => {
            return Err(parse_error(
                file,
                1,
                "no header with units: export with the header, or pass the file's units",
            ));
        }
    };
    frame_field(&rows, file, scale)
}

/// One frame of OpenPIV's `tools.save` output: `#` comment lines (its header
/// `# x y u v flags mask`), then whitespace-separated `x y u v [flags mask]`. A vector whose
/// mask is non-zero (an image-masked region) or whose flag is 1 (invalid) is masked; flag 2
/// (interpolated) is kept. Positions become `x·scale[0]`, velocities `u·scale[1]` (OpenPIV
/// writes no units: pixels and pixels per time, or whatever its scaling made them).
pub fn parse_openpiv(text: &str, file: &str, scale: [f64; 2]) -> Result<VelocityField, Error> {
    for (name, v) in [("length scale", scale[0]), ("velocity scale", scale[1])] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::InvalidParameter {
                name,
                value: v,
                expected: "finite and positive",
            });
        }
    }
    let mut rows = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let (line, t) = (k + 1, raw.trim());
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = t.split_whitespace().collect();
        let (x, y, mut u, line) = vector(&f, (file, line))?;
        if f.len() >= 6 {
            let flag = number(f[4], file, line, "flags")?;
            let mask = number(f[5], file, line, "mask")?;
            if mask != 0.0 || flag == 1.0 {
                u = Vec2::new(f64::NAN, f64::NAN);
            }
        }
        rows.push((x, y, u, line));
    }
    frame_field(&rows, file, scale)
}

/// Reads one PIVlab ASCII file per frame, in the order given (see [`parse_pivlab`]); all frames
/// must share one grid. `frame_interval` is in `units.time`.
pub fn read_pivlab(
    paths: &[&Path],
    frame_interval: f64,
    file_units: Option<&Units>,
    units: Units,
) -> Result<PivData, Error> {
    let parse = |t: &str, f: &str| parse_pivlab(t, f, file_units, &units);
    read_series(paths, frame_interval, units.clone(), &parse)
}

/// Reads one OpenPIV text file per frame, in the order given (see [`parse_openpiv`]), in
/// `units` after `scale`.
pub fn read_openpiv(
    paths: &[&Path],
    frame_interval: f64,
    scale: [f64; 2],
    units: Units,
) -> Result<PivData, Error> {
    read_series(paths, frame_interval, units, &|t, f| {
        parse_openpiv(t, f, scale)
    })
}
