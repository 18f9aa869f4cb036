//! Trajectories in and out as extended XYZ (read by OVITO, ASE and HOOMD's tools): every frame
//! with its box, time, species, positions and, when present, velocities, radii and polarities.
//! Numbers are written in the shortest form that reads back to the same bits, so a trajectory
//! written by swirl and read again is the same trajectory. Every rejection is a [`ConfigError`]
//! naming the file and the line.

use swirl_geometry::Vec2;

use crate::Frame;
use crate::error::{ConfigError, err, num};

/// `key=value` pairs of an extended-XYZ comment line (values may be quoted).
fn xyz_fields(comment: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut rest = comment.trim();
    while !rest.is_empty() {
        let Some(eq) = rest.find('=') else { break };
        let key = rest[..eq].trim().to_string();
        let after = &rest[eq + 1..];
        let (value, tail) = if let Some(stripped) = after.strip_prefix('"') {
            match stripped.find('"') {
                Some(end) => (stripped[..end].to_string(), &stripped[end + 1..]),
                None => (stripped.to_string(), ""),
            }
        } else {
            let end = after.find(char::is_whitespace).unwrap_or(after.len());
            (after[..end].to_string(), &after[end..])
        };
        out.push((key.to_lowercase(), value));
        rest = tail.trim_start();
    }
    out
}

/// The box of an extended-XYZ `Lattice="Lx 0 0 0 Ly 0 0 0 Lz"` (rectangular only) on `line`.
fn xyz_lattice(l: &str, file: &str, line: usize) -> Result<[f64; 2], ConfigError> {
    let v: Vec<&str> = l.split_whitespace().collect();
    if v.len() != 9 {
        return Err(err(file, line, "Lattice needs 9 numbers"));
    }
    let lx = num(v[0], file, line, "Lattice")?;
    let ly = num(v[4], file, line, "Lattice")?;
    let off: f64 = [v[1], v[3]]
        .iter()
        .map(|s| num(s, file, line, "Lattice").map(f64::abs))
        .sum::<Result<f64, _>>()?;
    if off != 0.0 || lx <= 0.0 || ly <= 0.0 {
        return Err(err(
            file,
            line,
            "only rectangular boxes (Lattice=\"Lx 0 0 0 Ly 0 0 0 Lz\") are supported",
        ));
    }
    Ok([lx, ly])
}

/// Where each known property starts in a row (from `Properties`), and the row's width.
#[derive(Debug, Clone, Copy, Default)]
struct Columns {
    width: usize,
    species: Option<usize>,
    pos: usize,
    velo: Option<usize>,
    radius: Option<usize>,
    polarity: Option<usize>,
    id: Option<usize>,
}

/// From `Properties` on `line`: the columns of species, pos, velo (also `vel`, `velocities`),
/// radius and polarity; vector properties need at least two components.
fn xyz_columns(props: &str, file: &str, line: usize) -> Result<Columns, ConfigError> {
    let p: Vec<&str> = props.split(':').collect();
    let malformed = || err(file, line, format!("malformed Properties '{props}'"));
    if !p.len().is_multiple_of(3) {
        return Err(malformed());
    }
    let (mut c, mut pos) = (Columns::default(), None);
    for t in p.chunks(3) {
        let width: usize = t[2].parse().map_err(|_| malformed())?;
        let start = Some(c.width);
        let vector = |name: &str| match width {
            2 | 3 => Ok(start),
            _ => Err(err(
                file,
                line,
                format!("Properties: `{name}` has {width} components, need 2 or 3"),
            )),
        };
        match t[0].to_lowercase().as_str() {
            "species" => c.species = start,
            "pos" => pos = vector("pos")?,
            "velo" | "vel" | "velocities" => c.velo = vector("velo")?,
            "polarity" => c.polarity = vector("polarity")?,
            "radius" => c.radius = start,
            "id" => c.id = start,
            _ => {}
        }
        c.width += width.max(1);
    }
    c.pos = pos.ok_or_else(|| err(file, line, "Properties has no `pos` column"))?;
    Ok(c)
}

/// One particle row on line `ln` into `frame`.
fn particle(
    f: &[&str],
    c: &Columns,
    frame: &mut Frame,
    (file, ln): (&str, usize),
) -> Result<(), ConfigError> {
    if f.len() < c.width.max(c.pos + 2) {
        return Err(err(
            file,
            ln,
            format!("{} columns, Properties needs {}", f.len(), c.width),
        ));
    }
    let pair = |k: usize, what: &str| -> Result<Vec2, ConfigError> {
        Ok(Vec2::new(
            num(f[k], file, ln, what)?,
            num(f[k + 1], file, ln, what)?,
        ))
    };
    frame.positions.push(pair(c.pos, "position")?);
    frame
        .species
        .push(c.species.map_or("C", |k| f[k]).to_string());
    if let (Some(k), Some(v)) = (c.velo, frame.velocities.as_mut()) {
        v.push(pair(k, "velocity")?);
    }
    if let (Some(k), Some(r)) = (c.radius, frame.radii.as_mut()) {
        r.push(num(f[k], file, ln, "radius")?);
    }
    if let (Some(k), Some(n)) = (c.polarity, frame.polarities.as_mut()) {
        n.push(pair(k, "polarity")?);
    }
    if let (Some(k), Some(ids)) = (c.id, frame.ids.as_mut()) {
        let id = f[k]
            .parse()
            .map_err(|_| err(file, ln, format!("id '{}' is not a whole number ≥ 0", f[k])))?;
        ids.push(id);
    }
    Ok(())
}

/// Every frame of an extended-XYZ text, in order: a particle count, a comment line with
/// `key=value` pairs (`Lattice`, `Properties`, default `species:S:1:pos:R:3`, `Time`), then
/// one row per particle. A truncated frame, a bad count or number, or a malformed `Properties`
/// is an error naming the file and line.
pub fn parse_xyz_frames(text: &str, file: &str) -> Result<Vec<Frame>, ConfigError> {
    let lines: Vec<&str> = text.lines().collect();
    let (mut k, mut frames) = (0, Vec::new());
    while k < lines.len() {
        if lines[k].trim().is_empty() {
            k += 1;
            continue;
        }
        let line = k + 1;
        let n: usize = lines[k].trim().parse().map_err(|_| {
            err(
                file,
                line,
                format!("expected a particle count, found '{}'", lines[k].trim()),
            )
        })?;
        if n == 0 || n > 50_000_000 {
            return Err(err(
                file,
                line,
                format!("particle count {n} out of range [1, 5·10⁷]"),
            ));
        }
        if k + 2 + n > lines.len() {
            return Err(err(
                file,
                line,
                format!("frame of {n} particles is truncated"),
            ));
        }
        frames.push(frame(&lines[k + 1..k + 2 + n], file, line + 1)?);
        k += 2 + n;
    }
    if frames.is_empty() {
        return Err(err(file, 0, "no frame in the file"));
    }
    Ok(frames)
}

/// One frame from its comment line (on `line`) and its particle rows.
fn frame(rows: &[&str], file: &str, line: usize) -> Result<Frame, ConfigError> {
    let fields = xyz_fields(rows[0]);
    let get = |key: &str| {
        fields
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    };
    let c = xyz_columns(
        get("properties").unwrap_or("species:S:1:pos:R:3"),
        file,
        line,
    )?;
    let n = rows.len() - 1;
    let mut f = Frame {
        time: get("time")
            .map(|t| num(t, file, line, "Time"))
            .transpose()?,
        domain: get("lattice")
            .map(|l| xyz_lattice(l, file, line))
            .transpose()?,
        species: Vec::with_capacity(n),
        positions: Vec::with_capacity(n),
        velocities: c.velo.map(|_| Vec::with_capacity(n)),
        radii: c.radius.map(|_| Vec::with_capacity(n)),
        polarities: c.polarity.map(|_| Vec::with_capacity(n)),
        ids: c.id.map(|_| Vec::with_capacity(n)),
    };
    for (j, row) in rows[1..].iter().enumerate() {
        let r: Vec<&str> = row.split_whitespace().collect();
        particle(&r, &c, &mut f, (file, line + 1 + j))?;
    }
    Ok(f)
}

/// Every frame of an extended-XYZ file ([`parse_xyz_frames`]).
pub fn read_xyz_frames(path: &std::path::Path) -> Result<Vec<Frame>, ConfigError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| err(&name, 0, e.to_string()))?;
    parse_xyz_frames(&text, &name)
}

/// Appends `frame` to `text` as extended XYZ: `Properties=species:S:1:pos:R:2` and, as present,
/// `velo:R:2`, `radius:R:1`, `polarity:R:2`; `Lattice` and `pbc="T T F"` for a box
/// (`pbc="F F F"` without), `Time` if known. Every number in its shortest exact form (`{:e}`),
/// so that [`parse_xyz_frames`] gives back the same bits.
pub fn append_xyz_frame(text: &mut String, frame: &Frame) {
    use std::fmt::Write;
    let mut props = String::from("species:S:1:pos:R:2");
    for (has, p) in [
        (frame.velocities.is_some(), ":velo:R:2"),
        (frame.radii.is_some(), ":radius:R:1"),
        (frame.polarities.is_some(), ":polarity:R:2"),
        (frame.ids.is_some(), ":id:I:1"),
    ] {
        if has {
            props.push_str(p);
        }
    }
    let _ = writeln!(text, "{}", frame.positions.len());
    if let Some([lx, ly]) = frame.domain {
        let _ = write!(text, "Lattice=\"{lx:e} 0 0 0 {ly:e} 0 0 0 1\" ");
    }
    let _ = write!(text, "Properties={props}");
    if let Some(t) = frame.time {
        let _ = write!(text, " Time={t:e}");
    }
    let pbc = if frame.domain.is_some() {
        "T T F"
    } else {
        "F F F"
    };
    let _ = writeln!(text, " pbc=\"{pbc}\"");
    for (i, p) in frame.positions.iter().enumerate() {
        let s = frame.species.get(i).map_or("C", String::as_str);
        let _ = write!(text, "{s} {:e} {:e}", p.x, p.y);
        if let Some(v) = &frame.velocities {
            let _ = write!(text, " {:e} {:e}", v[i].x, v[i].y);
        }
        if let Some(r) = &frame.radii {
            let _ = write!(text, " {:e}", r[i]);
        }
        if let Some(n) = &frame.polarities {
            let _ = write!(text, " {:e} {:e}", n[i].x, n[i].y);
        }
        if let Some(ids) = &frame.ids {
            let _ = write!(text, " {}", ids[i]);
        }
        text.push('\n');
    }
}
