//! GSD trajectories (HOOMD-blue's format, read by freud, OVITO and GSD's Python package), in
//! and out, through the GSD authors' `hoomd-gsd` crate (its file layer: the HOOMD builder has no
//! velocities).
//!
//! Written per frame with the HOOMD schema: `configuration/step`, `dimensions` = 2, `box`
//! (`[Lx, Ly, 1, 0, 0, 0]`), `particles/N`, `position` and `velocity` (z = 0), `orientation`
//! (the polarity angle θ as the quaternion `(cos θ/2, 0, 0, sin θ/2)`), `diameter` (2 × radius),
//! `typeid` and `types` (`C` cells, `R` an open sheet's ring). The schema stores float32; so that
//! a trajectory reads back to the same bits, swirl also logs its f64 values
//! (`log/particles/position_f64`, `velocity_f64`, `polarity_f64`, `radius_f64`,
//! `log/configuration/box_f64`, `log/time`),
//! which it prefers when reading. A chunk absent from a frame takes frame 0's value (the
//! schema's rule). An open sheet (no box) is written in the smallest square box about the origin
//! that holds it, with `log/periodic` = 0.

use std::path::Path;

use hoomd_gsd::file_layer::{GsdFile, Mode};
use swirl_geometry::Vec2;

use crate::Frame;

/// A GSD file that could not be read or written, with the file and the frame.
#[derive(Debug, thiserror::Error)]
#[error("{file}, frame {frame}: {what}")]
pub struct GsdError {
    /// The file.
    pub file: String,
    /// The frame (0-based).
    pub frame: u64,
    /// What went wrong.
    pub what: String,
}

fn error(file: &Path, frame: u64, what: impl std::fmt::Display) -> GsdError {
    GsdError {
        file: file.display().to_string(),
        frame,
        what: what.to_string(),
    }
}

/// The longest type name the schema's `particles/types` holds here.
const TYPE_WIDTH: usize = 8;

/// Writes `frames` to `path` (replaced atomically: written to a temporary name, then renamed),
/// frame `k` at `configuration/step` = `steps[k]`.
pub fn write_gsd(path: &Path, frames: &[Frame], steps: &[u64]) -> Result<(), GsdError> {
    if frames.len() != steps.len() {
        return Err(error(
            path,
            0,
            format!("{} frames but {} steps", frames.len(), steps.len()),
        ));
    }
    let tmp = crate::atomic::temporary_name(path);
    {
        let mut f =
            GsdFile::create(&tmp, "swirl", "hoomd", (1, 4)).map_err(|e| error(path, 0, e))?;
        for (k, (frame, &step)) in frames.iter().zip(steps).enumerate() {
            write_frame(&mut f, frame, step).map_err(|e| error(path, k as u64, e))?;
        }
        f.sync_all()
            .map_err(|e| error(path, frames.len() as u64, e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| error(path, 0, e))
}

/// One frame's chunks (see the module docs).
fn write_frame(
    f: &mut GsdFile,
    frame: &Frame,
    step: u64,
) -> Result<(), Box<dyn std::error::Error>> {
    let n = frame.positions.len();
    let side = match frame.domain {
        Some(d) => d,
        None => {
            let reach = frame
                .positions
                .iter()
                .map(|p| p.x.abs().max(p.y.abs()))
                .fold(0.0, f64::max);
            [2.0 * reach + 1.0; 2]
        }
    };
    f.write_scalars("configuration/step", [step])?;
    f.write_scalars("configuration/dimensions", [2u8])?;
    f.write_scalars(
        "configuration/box",
        [side[0] as f32, side[1] as f32, 1.0, 0.0, 0.0, 0.0],
    )?;
    f.write_scalars("log/configuration/box_f64", side)?;
    f.write_scalars("particles/N", [n as u32])?;
    let xyz = |v: &[Vec2]| {
        v.iter()
            .map(|p| [p.x as f32, p.y as f32, 0.0])
            .collect::<Vec<_>>()
    };
    let exact = |v: &[Vec2]| v.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>();
    f.write_arrays("particles/position", xyz(&frame.positions))?;
    f.write_arrays("log/particles/position_f64", exact(&frame.positions))?;
    if let Some(v) = &frame.velocities {
        f.write_arrays("particles/velocity", xyz(v))?;
        f.write_arrays("log/particles/velocity_f64", exact(v))?;
    }
    if let Some(p) = &frame.polarities {
        let q = p.iter().map(|n| {
            let half = 0.5 * n.y.atan2(n.x);
            [half.cos() as f32, 0.0, 0.0, half.sin() as f32]
        });
        f.write_arrays("particles/orientation", q.collect::<Vec<_>>())?;
        f.write_arrays("log/particles/polarity_f64", exact(p))?;
    }
    if let Some(r) = &frame.radii {
        f.write_scalars(
            "particles/diameter",
            r.iter().map(|r| (2.0 * r) as f32).collect::<Vec<_>>(),
        )?;
        f.write_scalars("log/particles/radius_f64", r.clone())?;
    }
    if let Some(ids) = &frame.ids {
        f.write_scalars("log/particles/swirl_id", ids.clone())?;
    }
    let (types, ids) = type_table(&frame.species)?;
    f.write_arrays("particles/types", types)?;
    f.write_scalars("particles/typeid", ids)?;
    if let Some(t) = frame.time {
        f.write_scalars("log/time", [t])?;
    }
    f.write_scalars("log/periodic", [u8::from(frame.domain.is_some())])?;
    f.end_frame()?;
    Ok(())
}

/// The distinct species in order of appearance, as NUL-padded names, and each particle's id.
fn type_table(species: &[String]) -> Result<(Vec<[i8; TYPE_WIDTH]>, Vec<u32>), String> {
    let mut names: Vec<&str> = Vec::new();
    let mut ids = Vec::with_capacity(species.len());
    for s in species {
        if s.len() >= TYPE_WIDTH {
            return Err(format!(
                "type name '{s}' longer than {} bytes",
                TYPE_WIDTH - 1
            ));
        }
        let id = names.iter().position(|n| n == s).unwrap_or_else(|| {
            names.push(s);
            names.len() - 1
        });
        ids.push(id as u32);
    }
    let padded = names
        .iter()
        .map(|s| std::array::from_fn(|i| s.as_bytes().get(i).map_or(0, |&b| b as i8)))
        .collect();
    Ok((padded, ids))
}

/// Every frame of a GSD file with the HOOMD schema (see the module docs), with each frame's
/// `configuration/step`.
pub fn read_gsd(path: &Path) -> Result<(Vec<Frame>, Vec<u64>), GsdError> {
    // hoomd-gsd 1.4.0 asserts an index entry's bounds before it checks them (file_layer.rs,
    // `is_entry_valid`), so a damaged file panics inside it instead of being refused; swirl
    // turns that into the error it should have been (fuzzing found 12 % of mutated files).
    std::panic::catch_unwind(|| read_frames(path)).unwrap_or_else(|_| {
        Err(error(
            path,
            0,
            "the file is damaged: its index points outside the file",
        ))
    })
}

fn read_frames(path: &Path) -> Result<(Vec<Frame>, Vec<u64>), GsdError> {
    let f = GsdFile::open(path, Mode::Read).map_err(|e| {
        let len = std::fs::metadata(path).map_or(0, |m| m.len());
        error(
            path,
            0,
            format!(
                "is not a complete GSD file ({len} bytes: truncated, still being written, or \
                 another format): {e}"
            ),
        )
    })?;
    let mut frames = Vec::new();
    let mut steps = Vec::new();
    for k in 0..f.n_frames() {
        let r = Reader { f: &f, frame: k };
        let (frame, step) = r.frame().map_err(|e| error(path, k, e))?;
        finite(&frame).map_err(|what| error(path, k, what))?;
        frames.push(frame);
        steps.push(step);
    }
    if frames.is_empty() {
        return Err(error(path, 0, "the file holds no frame"));
    }
    Ok((frames, steps))
}

/// Every position finite, and every velocity, polarity and radius given: a NaN or an infinity
/// would pass into the observables unseen.
fn finite(f: &Frame) -> Result<(), String> {
    let bad = |v: &[Vec2]| v.iter().position(|p| !(p.x.is_finite() && p.y.is_finite()));
    let columns = [
        ("particles/position", Some(&f.positions)),
        ("particles/velocity", f.velocities.as_ref()),
        ("particles/orientation", f.polarities.as_ref()),
    ];
    for (what, v) in columns {
        if let Some(i) = v.and_then(|v| bad(v)) {
            return Err(format!(
                "{what} of particle {i} is not finite (NaN or infinite)"
            ));
        }
    }
    if let Some(i) = f
        .radii
        .as_ref()
        .and_then(|r| r.iter().position(|r| !r.is_finite()))
    {
        return Err(format!("particles/diameter of particle {i} is not finite"));
    }
    Ok(())
}

/// A chunk of `width` columns of `$t` read flat, for the widths a type-name table takes
/// (`iter_arrays` needs its width at compile time).
macro_rules! by_width {
    ($f:expr, $k:expr, $name:expr, $width:expr, $t:ty) => {
        by_width!(@ $f, $k, $name, $width, $t, [
            1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24,
            25, 26, 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40, 41, 42, 43, 44, 45, 46,
            47, 48, 49, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59, 60, 61, 62, 63, 64
        ])
    };
    (@ $f:expr, $k:expr, $name:expr, $width:expr, $t:ty, [$($m:literal),*]) => {
        match $width {
            $($m => $f.iter_arrays::<$t, $m>($k, $name)?.flatten().collect::<Vec<$t>>(),)*
            w => return Err(format!("{} is {w} bytes wide (at most 64 read)", $name).into()),
        }
    };
}

/// Reads the chunks of one frame, falling back to frame 0's.
struct Reader<'a> {
    f: &'a GsdFile,
    frame: u64,
}

type Failure = Box<dyn std::error::Error>;

impl Reader<'_> {
    /// The frame that holds `name`: this one, or frame 0.
    fn at(&self, name: &str) -> Option<u64> {
        [self.frame, 0]
            .into_iter()
            .find(|&k| self.f.find_chunk(k, name).is_some())
    }

    fn scalars<T: hoomd_gsd::file_layer::Type>(
        &self,
        name: &str,
    ) -> Result<Option<Vec<T>>, Failure> {
        let Some(k) = self.at(name) else {
            return Ok(None);
        };
        Ok(Some(self.f.iter_scalars::<T>(k, name)?.collect()))
    }

    fn arrays<T: hoomd_gsd::file_layer::Type, const M: usize>(
        &self,
        name: &str,
    ) -> Result<Option<Vec<[T; M]>>, Failure> {
        let Some(k) = self.at(name) else {
            return Ok(None);
        };
        Ok(Some(self.f.iter_arrays::<T, M>(k, name)?.collect()))
    }

    /// Exact f64 pairs from swirl's log, else the schema's float32 triples.
    fn pairs(&self, exact: &str, schema: &str) -> Result<Option<Vec<Vec2>>, Failure> {
        if let Some(v) = self.arrays::<f64, 2>(exact)? {
            return Ok(Some(v.iter().map(|p| Vec2::new(p[0], p[1])).collect()));
        }
        let v = self.arrays::<f32, 3>(schema)?;
        Ok(v.map(|v| {
            v.iter()
                .map(|p| Vec2::new(p[0].into(), p[1].into()))
                .collect()
        }))
    }

    fn frame(&self) -> Result<(Frame, u64), Failure> {
        let n = self
            .scalars::<u32>("particles/N")?
            .and_then(|v| v.first().copied())
            .unwrap_or(0) as usize;
        let step = self
            .scalars::<u64>("configuration/step")?
            .and_then(|v| v.first().copied())
            .unwrap_or(0);
        let positions = self
            .pairs("log/particles/position_f64", "particles/position")?
            .unwrap_or_default();
        let count = |what: &str, len: usize| -> Result<(), Failure> {
            match len == n {
                true => Ok(()),
                false => Err(format!("{what} holds {len} particles, particles/N is {n}").into()),
            }
        };
        count("particles/position", positions.len())?;
        let velocities = self.pairs("log/particles/velocity_f64", "particles/velocity")?;
        let polarities = match self.arrays::<f64, 2>("log/particles/polarity_f64")? {
            Some(v) => Some(v.iter().map(|p| Vec2::new(p[0], p[1])).collect()),
            None => self.arrays::<f32, 4>("particles/orientation")?.map(|q| {
                q.iter()
                    .map(|q| {
                        let angle = 2.0 * f64::from(q[3]).atan2(f64::from(q[0]));
                        Vec2::new(angle.cos(), angle.sin())
                    })
                    .collect()
            }),
        };
        let radii = match self.scalars::<f64>("log/particles/radius_f64")? {
            Some(r) => Some(r),
            None => self
                .scalars::<f32>("particles/diameter")?
                .map(|d| d.iter().map(|&d| 0.5 * f64::from(d)).collect()),
        };
        for (what, len) in [
            ("particles/velocity", velocities.as_ref().map(Vec::len)),
            ("particles/orientation", polarities.as_ref().map(Vec::len)),
            ("particles/diameter", radii.as_ref().map(Vec::len)),
        ] {
            if let Some(len) = len {
                count(what, len)?;
            }
        }
        let periodic = self
            .scalars::<u8>("log/periodic")?
            .is_none_or(|p| p.first() != Some(&0));
        let exact_box = self.scalars::<f64>("log/configuration/box_f64")?;
        let schema_box = self.scalars::<f32>("configuration/box")?;
        self.flat_2d(schema_box.as_deref())?;
        let side = match (exact_box, schema_box) {
            (Some(b), _) if b.len() == 2 => Some([b[0], b[1]]),
            (_, Some(b)) if b.len() >= 2 => Some([f64::from(b[0]), f64::from(b[1])]),
            _ => None,
        };
        let domain = side.filter(|_| periodic);
        let frame = Frame {
            time: self
                .scalars::<f64>("log/time")?
                .and_then(|t| t.first().copied()),
            domain,
            species: self.species(n)?,
            positions,
            velocities,
            radii,
            polarities,
            ids: self.scalars::<u64>("log/particles/swirl_id")?,
        };
        if let Some(ids) = &frame.ids {
            count("log/particles/swirl_id", ids.len())?;
        }
        Ok((frame, step))
    }

    /// Refuses a tilted box and a frame that is not 2-D (`configuration/dimensions`).
    fn flat_2d(&self, schema_box: Option<&[f32]>) -> Result<(), Failure> {
        if let Some(b) = schema_box
            && let Some(t) = b.get(3..6).filter(|t| t.iter().any(|&x| x != 0.0))
        {
            return Err(format!(
                "configuration/box has tilt factors xy = {}, xz = {}, yz = {}: a tilted box is \
                 not supported (swirl's periodic boxes are rectangular)",
                t[0], t[1], t[2]
            )
            .into());
        }
        if let Some(d) = self.scalars::<u8>("configuration/dimensions")?
            && d.first().is_some_and(|&d| d != 2)
        {
            return Err(format!(
                "configuration/dimensions = {}: swirl analyses 2-D frames only",
                d[0]
            )
            .into());
        }
        Ok(())
    }

    /// Each particle's type name (`A` when the file names none, as HOOMD does).
    fn species(&self, n: usize) -> Result<Vec<String>, Failure> {
        let ids = self
            .scalars::<u32>("particles/typeid")?
            .unwrap_or_else(|| vec![0; n]);
        let names = self.type_names()?.unwrap_or_else(|| vec!["A".to_string()]);
        ids.iter()
            .map(|&i| {
                names.get(i as usize).cloned().ok_or_else(|| {
                    format!(
                        "typeid {i} but only {} types in particles/types",
                        names.len()
                    )
                    .into()
                })
            })
            .collect()
    }

    /// `particles/types`: N names of width M, int8 (GSD's Python package) or uint8.
    fn type_names(&self) -> Result<Option<Vec<String>>, Failure> {
        let Some(k) = self.at("particles/types") else {
            return Ok(None);
        };
        let entry = self
            .f
            .find_chunk(k, "particles/types")
            .ok_or("particles/types vanished")?;
        let width = entry.columns() as usize;
        let name = "particles/types";
        let bytes: Vec<u8> = match entry.data_type() {
            Some(hoomd_gsd::file_layer::DataType::I8) => by_width!(self.f, k, name, width, i8)
                .into_iter()
                .map(|b| b as u8)
                .collect(),
            _ => by_width!(self.f, k, name, width, u8),
        };
        let names = bytes
            .chunks(width.max(1))
            .map(|c| {
                String::from_utf8_lossy(c.split(|&b| b == 0).next().unwrap_or(&[])).into_owned()
            })
            .collect();
        Ok(Some(names))
    }
}
