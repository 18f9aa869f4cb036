//! SAMoS text frames (one file per frame, a `#` header naming the columns).

use swirl_geometry::Vec2;

use crate::Frame;
use crate::error::{ConfigError, err, num};

/// One SAMoS text frame (its `#`-header names the columns; `x` and `y` required; `vx vy`,
/// `nx ny` and `radius` read when named): the positions, and as present the velocities,
/// polarities and radii. SAMoS states no box or time in a frame.
pub fn parse_samos_frame(text: &str, file: &str) -> Result<Frame, ConfigError> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines
        .next()
        .ok_or_else(|| err(file, 0, "the file is empty"))?;
    let names: Vec<&str> = header.trim_start_matches('#').split_whitespace().collect();
    let col = |n: &str| names.iter().position(|&c| c == n);
    let (Some(cx), Some(cy)) = (col("x"), col("y")) else {
        return Err(err(
            file,
            1,
            "the SAMoS header must name `x` and `y` columns",
        ));
    };
    let pair = |a: &str, b: &str| col(a).zip(col(b));
    let (cv, cn, cr) = (pair("vx", "vy"), pair("nx", "ny"), col("radius"));
    let widest = [cv.map(|p| p.0.max(p.1)), cn.map(|p| p.0.max(p.1)), cr];
    let need = widest.into_iter().flatten().fold(cx.max(cy), usize::max) + 1;
    let mut f = Frame {
        velocities: cv.map(|_| Vec::new()),
        polarities: cn.map(|_| Vec::new()),
        radii: cr.map(|_| Vec::new()),
        ..Frame::default()
    };
    for (k, l) in lines {
        let line = k + 1;
        let t = l.trim();
        if t.starts_with('#') {
            continue;
        }
        let r: Vec<&str> = t.split_whitespace().collect();
        if r.len() < need {
            let what = format!("{} columns, the header needs at least {need}", r.len());
            return Err(err(file, line, what));
        }
        let v2 = |(a, b): (usize, usize), what: &str| -> Result<Vec2, ConfigError> {
            Ok(Vec2::new(
                num(r[a], file, line, what)?,
                num(r[b], file, line, what)?,
            ))
        };
        f.positions.push(v2((cx, cy), "position")?);
        if let (Some(c), Some(v)) = (cv, f.velocities.as_mut()) {
            v.push(v2(c, "velocity")?);
        }
        if let (Some(c), Some(n)) = (cn, f.polarities.as_mut()) {
            n.push(v2(c, "polarity")?);
        }
        if let (Some(c), Some(radii)) = (cr, f.radii.as_mut()) {
            radii.push(num(r[c], file, line, "radius")?);
        }
    }
    Ok(f)
}
