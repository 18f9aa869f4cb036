//! Readers for PIV velocity fields: CSV (`frame,x,y,vx,vy` with a header) and the text output of
//! the ImageJ iterative PIV plugin (one file per frame). Every rejection is an
//! [`Error::Parse`] naming the file and line; missing or NaN vectors are masked and counted.

use std::path::Path;

use swirl_geometry::Vec2;

use crate::{Error, FieldSeries, VelocityField};

mod csv;
mod imagej;

pub use csv::{PIV_MIN_FILL, parse_piv_csv, parse_piv_csv_or, read_piv_csv, read_piv_csv_or};
pub use imagej::{parse_imagej_piv, read_imagej_piv};

/// Units of a PIV series: the length unit of positions and the time unit (velocities are in
/// length/time, the frame interval in time).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Units {
    /// Length unit, e.g. `µm`.
    pub length: String,
    /// Time unit, e.g. `h`.
    pub time: String,
}

impl Units {
    /// Units from two names.
    pub fn new(length: &str, time: &str) -> Self {
        Self {
            length: length.to_string(),
            time: time.to_string(),
        }
    }
}

/// A PIV series as read: the fields, their units, and how many vectors were masked.
#[derive(Debug, Clone, PartialEq)]
pub struct PivData {
    /// The velocity fields.
    pub series: FieldSeries,
    /// Units of positions, velocities and the frame interval.
    pub units: Units,
    /// Grid points without a (finite) vector, over all frames.
    pub masked: usize,
    /// Whether the file named its units itself (a CSV header's `x [µm]`, `vx [µm/h]`);
    /// `false` when they are the caller's (per-frame files, whose values are converted into
    /// them).
    pub units_named: bool,
}

pub(crate) fn parse_error(file: &str, line: usize, what: impl Into<String>) -> Error {
    Error::Parse {
        file: file.to_string(),
        line,
        what: what.into(),
    }
}

fn read_text(path: &Path) -> Result<String, Error> {
    std::fs::read_to_string(path).map_err(|e| Error::Io {
        file: path.display().to_string(),
        message: e.to_string(),
    })
}

/// A regular grid recovered from scattered coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Axis {
    start: f64,
    step: f64,
    count: usize,
}

impl Axis {
    /// The regular axis through the values `(value, line)`; an error names the first value off
    /// the axis.
    fn fit(values: &mut [(f64, usize)], file: &str, name: &str) -> Result<Option<Self>, Error> {
        values.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (lo, hi) = (values[0].0, values[values.len() - 1].0);
        let tol = 1e-6 * (hi - lo).abs().max(lo.abs()).max(1e-300);
        let mut distinct: Vec<(f64, usize)> = Vec::new();
        for &(v, l) in values.iter() {
            if distinct.last().is_none_or(|d| v - d.0 > tol) {
                distinct.push((v, l));
            }
        }
        if distinct.len() == 1 {
            return Ok(None);
        }
        let diffs: Vec<f64> = distinct.windows(2).map(|w| w[1].0 - w[0].0).collect();
        let finest = diffs.iter().cloned().fold(f64::INFINITY, f64::min);
        // The most common spacing (a few missing lines do not change it); the finest one if every
        // value lies on that. A value off both grids is reported against the common one.
        let common = diffs
            .iter()
            .map(|&d| {
                let n = diffs.iter().filter(|&&e| (e - d).abs() <= 1e-6 * d).count();
                (n, std::cmp::Reverse((d / finest * 1e6) as u64), d)
            })
            .max_by(|a, b| (a.0, a.1).cmp(&(b.0, b.1)))
            .map(|x| x.2)
            .unwrap_or(finest);
        let off = |step: f64| {
            distinct.iter().find(|&&(v, _)| {
                let k = (v - lo) / step;
                (k - k.round()).abs() > 1e-4
            })
        };
        let step = if off(finest).is_none() {
            finest
        } else if let Some(&(v, l)) = off(common) {
            return Err(parse_error(
                file,
                l,
                format!(
                    "{name} = {v} is not on the regular grid {lo} + k·{common} of the other \
                     points (ragged or irregular grid)"
                ),
            ));
        } else {
            common
        };
        let count = ((hi - lo) / step).round() as usize + 1;
        if count > 1 << 16 {
            return Err(parse_error(
                file,
                distinct[1].1,
                format!("{name} spacing {step} gives {count} grid lines (more than 65536)"),
            ));
        }
        Ok(Some(Self {
            start: lo,
            step,
            count,
        }))
    }

    fn index(&self, v: f64) -> usize {
        ((v - self.start) / self.step).round() as usize
    }
}

/// Grid of points `(x, y, line)`; one line along an axis takes the other axis's spacing.
fn grid(points: &[(f64, f64, usize)], file: &str) -> Result<(Axis, Axis), Error> {
    let mut xs: Vec<(f64, usize)> = points.iter().map(|p| (p.0, p.2)).collect();
    let mut ys: Vec<(f64, usize)> = points.iter().map(|p| (p.1, p.2)).collect();
    let ax = Axis::fit(&mut xs, file, "x")?;
    let ay = Axis::fit(&mut ys, file, "y")?;
    let single = |v: f64, step: f64| Axis {
        start: v,
        step,
        count: 1,
    };
    match (ax, ay) {
        (Some(x), Some(y)) => Ok((x, y)),
        (Some(x), None) => Ok((x, single(points[0].1, x.step))),
        (None, Some(y)) => Ok((single(points[0].0, y.step), y)),
        (None, None) => Err(parse_error(
            file,
            points[0].2,
            "all vectors sit at one point: a grid needs at least two distinct positions",
        )),
    }
}

pub(crate) fn number(tok: &str, file: &str, line: usize, what: &str) -> Result<f64, Error> {
    tok.trim().parse::<f64>().map_err(|_| {
        parse_error(
            file,
            line,
            format!("{what}: '{}' is not a number", tok.trim()),
        )
    })
}

/// Splits `name [unit]` or `name (unit)` into lower-case name and unit.
fn column(header: &str) -> (String, Option<String>) {
    let h = header.trim();
    for (open, close) in [('[', ']'), ('(', ')')] {
        if let (Some(a), Some(b)) = (h.find(open), h.rfind(close))
            && a < b
        {
            let unit = h[a + 1..b].trim().to_string();
            return (h[..a].trim().to_lowercase(), Some(unit));
        }
    }
    (h.to_lowercase(), None)
}

/// One frame's vectors `(x, y, v, line)` on their regular grid (missing points masked), with
/// positions multiplied by `scale[0]` and velocities by `scale[1]`; an error names the line of
/// a vector given twice or off the grid.
pub(crate) fn frame_field(
    rows: &[(f64, f64, Vec2, usize)],
    file: &str,
    [pos_scale, vel_scale]: [f64; 2],
) -> Result<VelocityField, Error> {
    if rows.is_empty() {
        return Err(parse_error(file, 1, "no vectors in the file"));
    }
    let points: Vec<(f64, f64, usize)> = rows.iter().map(|r| (r.0, r.1, r.3)).collect();
    let (ax, ay) = grid(&points, file)?;
    let mut v = vec![Vec2::new(f64::NAN, f64::NAN); ax.count * ay.count];
    let mut seen = vec![0usize; v.len()];
    for &(x, y, u, line) in rows {
        let k = ay.index(y) * ax.count + ax.index(x);
        if seen[k] != 0 {
            return Err(parse_error(
                file,
                line,
                format!("a second vector at ({x}, {y}) (first at line {})", seen[k]),
            ));
        }
        seen[k] = line;
        v[k] = u * vel_scale;
    }
    VelocityField::new(
        ax.count,
        ay.count,
        [ax.step * pos_scale, ay.step * pos_scale],
        Vec2::new(ax.start, ay.start) * pos_scale,
        v,
    )
    .map_err(|e| parse_error(file, rows[0].3, e.to_string()))
}

/// One file per frame, each read by `parse(text, file name)`, in the order given; every frame
/// must have the first one's grid.
pub(crate) fn read_series(
    paths: &[&Path],
    frame_interval: f64,
    units: Units,
    parse: &dyn Fn(&str, &str) -> Result<VelocityField, Error>,
) -> Result<PivData, Error> {
    let mut frames: Vec<VelocityField> = Vec::with_capacity(paths.len());
    for path in paths {
        let name = path.display().to_string();
        let f = parse(&read_text(path)?, &name)?;
        if let Some(first) = frames.first()
            && (first.shape() != f.shape() || first.spacing() != f.spacing())
        {
            return Err(parse_error(
                &name,
                1,
                format!(
                    "grid {:?} with spacing {:?} differs from the first frame's {:?}, {:?}",
                    f.shape(),
                    f.spacing(),
                    first.shape(),
                    first.spacing()
                ),
            ));
        }
        frames.push(f);
    }
    let series = FieldSeries::new(frames, frame_interval)?;
    Ok(PivData {
        masked: series.masked_count(),
        series,
        units,
        // Per-frame files are converted into the caller's units.
        units_named: false,
    })
}
