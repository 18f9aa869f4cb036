//! Reading single configurations brought from swirl or other codes: extended XYZ (as written by
//! swirl, OVITO, HOOMD's exporters), SAMoS text output, and plain `x y [size]` tables. Every
//! rejection is a [`ConfigError`] naming the file, the line and what is wrong.

use swirl_geometry::Vec2;

use crate::error::{ConfigError, err, num};

/// Which format a configuration came in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Format {
    /// Extended XYZ (the last frame of the file).
    ExtendedXyz,
    /// SAMoS text output (`# id type radius x y z vx vy vz nx ny nz omega`).
    Samos,
    /// Whitespace-separated `x y` or `x y size` rows.
    Table,
}

/// One configuration: positions, optional per-particle sizes (radius, or target area for SPV
/// tables), optional box from the file, and the format read.
#[derive(Debug, Clone, PartialEq)]
pub struct Configuration {
    /// Positions (length units of the file).
    pub positions: Vec<Vec2>,
    /// Per-particle size column if the file has one (radius in XYZ/SAMoS, third column of a table).
    pub sizes: Option<Vec<f64>>,
    /// Box `(Lx, Ly)` if the file states one (XYZ `Lattice`).
    pub domain: Option<[f64; 2]>,
    /// The format.
    pub format: Format,
}

/// Parses a configuration, guessing the format from its first line: an integer alone (XYZ), a
/// `#` header naming at least four columns among them `x` and `y` (SAMoS), else numbers (a table,
/// `#` comments allowed).
pub fn parse_configuration(text: &str, file: &str) -> Result<Configuration, ConfigError> {
    let first = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .ok_or_else(|| err(file, 0, "the file is empty"))?;
    if first.parse::<u64>().is_ok() {
        parse_xyz(text, file)
    } else if first.starts_with('#') && {
        let names: Vec<&str> = first.trim_start_matches('#').split_whitespace().collect();
        names.len() >= 4 && names.contains(&"x") && names.contains(&"y")
    } {
        parse_samos(text, file)
    } else {
        parse_table(text, file)
    }
}

/// Reads a configuration file ([`parse_configuration`]).
pub fn read_configuration(path: &std::path::Path) -> Result<Configuration, ConfigError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| err(&name, 0, e.to_string()))?;
    parse_configuration(&text, &name)
}

fn finish(
    positions: Vec<Vec2>,
    sizes: Option<Vec<f64>>,
    domain: Option<[f64; 2]>,
    format: Format,
    file: &str,
) -> Result<Configuration, ConfigError> {
    if positions.is_empty() {
        return Err(err(file, 0, "no particles in the file"));
    }
    if let Some(s) = &sizes
        && let Some(k) = s.iter().position(|&r| r <= 0.0)
    {
        return Err(err(
            file,
            0,
            format!("particle {k} has size {} (must be > 0)", s[k]),
        ));
    }
    Ok(Configuration {
        positions,
        sizes,
        domain,
        format,
    })
}

fn parse_table(text: &str, file: &str) -> Result<Configuration, ConfigError> {
    let mut pos = Vec::new();
    let mut sizes = Vec::new();
    let mut columns = None;
    for (k, l) in text.lines().enumerate() {
        let line = k + 1;
        let t = l.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = t
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|s| !s.is_empty())
            .collect();
        if !(2..=3).contains(&f.len()) {
            return Err(err(
                file,
                line,
                format!("{} columns: a table has `x y` or `x y size`", f.len()),
            ));
        }
        match columns {
            None => columns = Some(f.len()),
            Some(c) if c != f.len() => {
                return Err(err(
                    file,
                    line,
                    format!("{} columns where earlier rows have {c}", f.len()),
                ));
            }
            _ => {}
        }
        pos.push(Vec2::new(
            num(f[0], file, line, "x")?,
            num(f[1], file, line, "y")?,
        ));
        if f.len() == 3 {
            sizes.push(num(f[2], file, line, "size")?);
        }
    }
    let sizes = (columns == Some(3)).then_some(sizes);
    finish(pos, sizes, None, Format::Table, file)
}

fn parse_samos(text: &str, file: &str) -> Result<Configuration, ConfigError> {
    let f = crate::samos::parse_samos_frame(text, file)?;
    finish(f.positions, f.radii, None, Format::Samos, file)
}

/// The last frame of an extended-XYZ file, as a configuration.
fn parse_xyz(text: &str, file: &str) -> Result<Configuration, ConfigError> {
    let mut frames = crate::xyz::parse_xyz_frames(text, file)?;
    let last = frames
        .pop()
        .ok_or_else(|| err(file, 0, "no frame in the file"))?;
    finish(
        last.positions,
        last.radii,
        last.domain,
        Format::ExtendedXyz,
        file,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_three_formats() {
        let xyz = "2\nLattice=\"10 0 0 0 8 0 0 0 1\" Properties=species:S:1:pos:R:2:radius:R:1 pbc=\"T T F\"\nA 1 2 0.5\nB 3 4 0.6\n";
        let c = parse_configuration(xyz, "a.xyz").unwrap();
        assert_eq!(c.format, Format::ExtendedXyz);
        assert_eq!(c.domain, Some([10.0, 8.0]));
        assert_eq!(c.positions[1], Vec2::new(3.0, 4.0));
        assert_eq!(c.sizes, Some(vec![0.5, 0.6]));
        // Two frames: the last is read.
        let two = format!("{xyz}1\nProperties=species:S:1:pos:R:2\nC 7 7\n");
        assert_eq!(
            parse_configuration(&two, "b.xyz").unwrap().positions,
            vec![Vec2::new(7.0, 7.0)]
        );
        let samos = "# id type radius x y z vx vy vz nx ny nz omega\n0 1 1.1 0.5 0.25 0 0 0 0 1 0 0 0\n1 1 0.9 2.0 1.0 0 0 0 0 1 0 0 0\n";
        let c = parse_configuration(samos, "s.dat").unwrap();
        assert_eq!(c.format, Format::Samos);
        assert_eq!(c.sizes, Some(vec![1.1, 0.9]));
        assert_eq!(c.positions[0], Vec2::new(0.5, 0.25));
        let table = "# x y\n1 2\n3 4\n";
        let c = parse_configuration(table, "t.txt").unwrap();
        assert_eq!((c.format, c.sizes), (Format::Table, None));
    }

    #[test]
    fn errors_name_file_and_line() {
        let cases = [
            ("", 0),
            ("1 2\n3 x\n", 2),
            ("1 2\n3 4 5\n", 2),
            ("1 2 -1\n", 0),
            ("3\ncomment\nA 1 2\n", 1),
            ("2\nProperties=species:S:1:pos:R:2\nA 1 2\nB 1\n", 4),
            ("# id type x y\n0 1\n", 2),
            ("1 nan\n", 1),
            ("2\nLattice=\"1 1 0 0 1 0 0 0 1\"\nA 0 0\nB 1 1\n", 2),
        ];
        for (text, line) in cases {
            let e = parse_configuration(text, "f").unwrap_err();
            assert_eq!((e.file.as_str(), e.line), ("f", line), "{text:?}: {e}");
        }
    }
}
