//! The CSV reader: `frame,x,y,vx,vy` with a header, units optionally in brackets.

use std::path::Path;

use swirl_geometry::Vec2;

use super::{Axis, PivData, Units, column, grid, number, parse_error, read_text};
use crate::{Error, FieldSeries, VelocityField};

/// Reads a PIV series from CSV text: a header naming the columns `frame`, `x`, `y`, `vx`, `vy`
/// (any order, `ux`/`uy` accepted for `vx`/`vy`, other columns ignored, units optionally in
/// brackets: `x [µm]`, `vx [µm/h]`), then one row per vector. Frame numbers must be consecutive
/// integers; positions must lie on one regular grid shared by all frames, at least
/// [`PIV_MIN_FILL`] of whose points (over all frames) hold a row; a grid point missing from a
/// frame, or a NaN velocity, is masked. Units come from the header or from `units`
/// (needed if the header has none; an error if both are given and differ). `frame_interval` is
/// the time between frames in the time unit.
pub fn parse_piv_csv(
    text: &str,
    file: &str,
    frame_interval: f64,
    units: Option<Units>,
) -> Result<PivData, Error> {
    parse_csv((text, file), frame_interval, units, false)
}

/// [`parse_piv_csv`] with units the header may override: the header's when it names them,
/// `fallback` otherwise (a user's defaults, where a header's units are the file's own word).
pub fn parse_piv_csv_or(
    text: &str,
    file: &str,
    frame_interval: f64,
    fallback: Units,
) -> Result<PivData, Error> {
    parse_csv((text, file), frame_interval, Some(fallback), true)
}

/// [`parse_piv_csv_or`] on a file.
pub fn read_piv_csv_or(
    path: &Path,
    frame_interval: f64,
    fallback: Units,
) -> Result<PivData, Error> {
    let text = read_text(path)?;
    parse_piv_csv_or(&text, &path.display().to_string(), frame_interval, fallback)
}

fn parse_csv(
    (text, file): (&str, &str),
    frame_interval: f64,
    units: Option<Units>,
    header_wins: bool,
) -> Result<PivData, Error> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((hline, header)) = lines.next() else {
        return Err(parse_error(
            file,
            1,
            "the file is empty (a header line is required)",
        ));
    };
    let at = (file, hline);
    let cols: Vec<(String, Option<String>)> = header.split(',').map(column).collect();
    let col = header_columns(&cols, header, at)?;
    let units = header_units(&cols, &col, units, at, header_wins)?;
    // All four columns name a unit or none does (header_units refuses a mix).
    let units_named = cols[col[1]].1.is_some();
    let need = col.iter().max().copied().unwrap_or(0) + 1;
    let mut rows: Vec<Row> = Vec::new();
    for (line, text) in lines {
        rows.push(data_row(text, &col, need, (file, line))?);
    }
    if rows.is_empty() {
        return Err(parse_error(file, hline, "no data rows after the header"));
    }
    let out = fields(&rows, file)?;
    let series = FieldSeries::new(out, frame_interval)?;
    Ok(PivData {
        masked: series.masked_count(),
        series,
        units,
        units_named,
    })
}

/// One data row: frame, x, y, the velocity, and its line.
type Row = (i64, f64, f64, Vec2, usize);

/// The columns of frame, x, y, vx, vy in the header (`vx`/`ux`, `vy`/`uy`).
fn header_columns(
    cols: &[(String, Option<String>)],
    header: &str,
    (file, hline): (&str, usize),
) -> Result<[usize; 5], Error> {
    let find = |names: &[&str]| cols.iter().position(|(c, _)| names.contains(&c.as_str()));
    let idx = [
        find(&["frame"]),
        find(&["x"]),
        find(&["y"]),
        find(&["vx", "ux"]),
        find(&["vy", "uy"]),
    ];
    let names = ["frame", "x", "y", "vx", "vy"];
    let mut col = [0usize; 5];
    for (k, i) in idx.iter().enumerate() {
        match i {
            Some(i) => col[k] = *i,
            None => {
                return Err(parse_error(
                    file,
                    hline,
                    format!(
                        "the header has no '{}' column (need frame,x,y,vx,vy; found: {})",
                        names[k],
                        header.trim()
                    ),
                ));
            }
        }
    }
    Ok(col)
}

/// The units: the header's (`x [µm]`, `vx [µm/h]`), those given, or both when they agree.
fn header_units(
    cols: &[(String, Option<String>)],
    col: &[usize; 5],
    units: Option<Units>,
    (file, hline): (&str, usize),
    header_wins: bool,
) -> Result<Units, Error> {
    let unit = |k: usize| cols[col[k]].1.clone();
    let header_units = match (unit(1), unit(2), unit(3), unit(4)) {
        (None, None, None, None) => None,
        (Some(lx), Some(ly), Some(vx), Some(vy)) => {
            if lx != ly || vx != vy {
                return Err(parse_error(
                    file,
                    hline,
                    format!(
                        "x and y, and vx and vy, must share units (got [{lx}], [{ly}], [{vx}], [{vy}])"
                    ),
                ));
            }
            let Some((vl, vt)) = vx.split_once('/') else {
                return Err(parse_error(
                    file,
                    hline,
                    format!("velocity unit [{vx}] must read length/time, e.g. [µm/h]"),
                ));
            };
            if vl.trim() != lx {
                return Err(parse_error(
                    file,
                    hline,
                    format!("velocity unit [{vx}] does not use the position unit [{lx}]"),
                ));
            }
            Some(Units::new(&lx, vt.trim()))
        }
        _ => {
            return Err(parse_error(
                file,
                hline,
                "units must be given for all of x, y, vx, vy or for none",
            ));
        }
    };
    match (header_units, units) {
        (Some(h), Some(u)) if h != u && !header_wins => Err(parse_error(
            file,
            hline,
            format!(
                "the header's units ({}, {}) differ from those given ({}, {})",
                h.length, h.time, u.length, u.time
            ),
        )),
        (Some(h), _) => Ok(h),
        (None, Some(u)) => Ok(u),
        (None, None) => Err(parse_error(
            file,
            hline,
            "no units: name them in the header (x [µm], vx [µm/h]) or pass them",
        )),
    }
}

/// One data row at `line`, checked: a frame number, a finite position, a velocity that is
/// finite or NaN (a missing vector).
fn data_row(
    text: &str,
    col: &[usize; 5],
    need: usize,
    (file, line): (&str, usize),
) -> Result<Row, Error> {
    let fields: Vec<&str> = text.split(',').collect();
    if fields.len() < need {
        return Err(parse_error(
            file,
            line,
            format!("{} columns, the header needs {need}", fields.len()),
        ));
    }
    let frame = number(fields[col[0]], file, line, "frame")?;
    if !(frame.is_finite() && frame >= 0.0 && frame.fract() == 0.0 && frame < 1e9) {
        return Err(parse_error(
            file,
            line,
            format!("frame {frame} is not a non-negative integer"),
        ));
    }
    let x = number(fields[col[1]], file, line, "x")?;
    let y = number(fields[col[2]], file, line, "y")?;
    if !(x.is_finite() && y.is_finite() && x.abs() < 1e15 && y.abs() < 1e15) {
        return Err(parse_error(
            file,
            line,
            format!("position ({x}, {y}) is not finite"),
        ));
    }
    let vx = number(fields[col[3]], file, line, "vx")?;
    let vy = number(fields[col[4]], file, line, "vy")?;
    if vx.is_infinite() || vy.is_infinite() {
        return Err(parse_error(
            file,
            line,
            format!("velocity ({vx}, {vy}) is infinite (NaN marks a missing vector)"),
        ));
    }
    Ok((frame as i64, x, y, Vec2::new(vx, vy), line))
}

/// The smallest share of the grid's points (over every frame) a CSV's rows must fill: below it
/// the positions are not one grid (a frame on another grid, scattered points), and the masked
/// grid would also cost memory out of proportion to the file (at most 1/`PIV_MIN_FILL` slots of
/// 24 B per row).
pub const PIV_MIN_FILL: f64 = 0.25;

/// Refuses rows that fill less than [`PIV_MIN_FILL`] of the grid's points over `frames`.
fn check_fill(
    rows: &[Row],
    frames: usize,
    (ax, ay): (&Axis, &Axis),
    file: &str,
) -> Result<(), Error> {
    let slots = frames as f64 * ax.count as f64 * ay.count as f64;
    if (rows.len() as f64) < PIV_MIN_FILL * slots {
        return Err(parse_error(
            file,
            rows[0].4,
            format!(
                "{} vectors fill {:.2} % of the {} × {} grid (steps {:.6}, {:.6}) over {frames} \
                 frames: the positions are not one regular grid shared by all frames (a frame \
                 on another grid, or scattered points); at least {:.0} % must hold a vector",
                rows.len(),
                100.0 * rows.len() as f64 / slots,
                ax.count,
                ay.count,
                ax.step,
                ay.step,
                100.0 * PIV_MIN_FILL
            ),
        ));
    }
    Ok(())
}

/// The rows on their grid, one field per frame (missing vectors NaN); every frame from the
/// first to the last present, no vector given twice.
fn fields(rows: &[Row], file: &str) -> Result<Vec<VelocityField>, Error> {
    let points: Vec<(f64, f64, usize)> = rows.iter().map(|r| (r.1, r.2, r.4)).collect();
    let (ax, ay) = grid(&points, file)?;
    let first = rows.iter().map(|r| r.0).min().unwrap_or(0);
    let last = rows.iter().map(|r| r.0).max().unwrap_or(0);
    let frames = (last - first + 1) as usize;
    if frames > rows.len() {
        return Err(parse_error(
            file,
            rows[0].4,
            format!(
                "frames {first} to {last} but only {} rows: frames are missing",
                rows.len()
            ),
        ));
    }
    check_fill(rows, frames, (&ax, &ay), file)?;
    let cells = ax.count * ay.count;
    let mut data = vec![Vec2::new(f64::NAN, f64::NAN); frames * cells];
    let mut seen = vec![0usize; frames * cells];
    let mut present = vec![false; frames];
    for &(f, x, y, v, line) in rows {
        let k = (f - first) as usize * cells + ay.index(y) * ax.count + ax.index(x);
        if seen[k] != 0 {
            return Err(parse_error(
                file,
                line,
                format!(
                    "a second vector for frame {f} at ({x}, {y}) (first at line {})",
                    seen[k]
                ),
            ));
        }
        seen[k] = line;
        data[k] = v;
        present[(f - first) as usize] = true;
    }
    if let Some(k) = present.iter().position(|p| !p) {
        return Err(parse_error(
            file,
            rows[0].4,
            format!(
                "frame {} is missing: frame numbers must be consecutive",
                first + k as i64
            ),
        ));
    }
    let mut out = Vec::with_capacity(frames);
    for f in 0..frames {
        let v = data[f * cells..(f + 1) * cells].to_vec();
        match VelocityField::new(
            ax.count,
            ay.count,
            [ax.step, ay.step],
            Vec2::new(ax.start, ay.start),
            v,
        ) {
            Ok(field) => out.push(field),
            Err(e) => {
                return Err(parse_error(
                    file,
                    rows[0].4,
                    format!("frame {}: {e}", first + f as i64),
                ));
            }
        }
    }
    Ok(out)
}
/// [`parse_piv_csv`] on a file.
pub fn read_piv_csv(
    path: &Path,
    frame_interval: f64,
    units: Option<Units>,
) -> Result<PivData, Error> {
    let text = read_text(path)?;
    parse_piv_csv(&text, &path.display().to_string(), frame_interval, units)
}
