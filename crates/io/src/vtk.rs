//! VTK XML PolyData (`.vtp`, ASCII) for ParaView, as SAMoS users open their runs: soft disks as
//! points with their radius, velocity and polarity; SPV cells as their Voronoi tiles (polygons)
//! with per-cell area, perimeter, shape index, velocity and polarity. A series is one file per
//! frame plus a ParaView collection (`.pvd`) that gives each file its time. Numbers are written
//! in their shortest exact form (`{:e}`), so a reader gets back the same bits.
//!
//! Written by hand: the format is a few nested XML elements, and the crates that write VTK
//! (`vtkio`) pull a parser and compression stack for what is here ~150 lines.

use std::fmt::Write as _;
use std::path::Path;

use swirl_geometry::{PeriodicBox, Tessellation, Vec2};

use crate::Frame;

/// A frame that cannot be written as PolyData, or a file that cannot be written.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {what}")]
pub struct VtkError {
    /// The file.
    pub file: String,
    /// What went wrong.
    pub what: String,
}

/// How the particles of a frame are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shapes {
    /// One vertex per particle (soft disks): point data `radius` (when the frame has radii),
    /// `velocity`, `polarity` (3 components, z = 0) and `type` (0 a cell, 1 a ring particle).
    Points,
    /// One polygon per cell (species `C`), its Voronoi tile of the frame's positions (periodic in
    /// the frame's box, else open; an open tile on the hull is left out): cell data `id` (the
    /// particle's index), `area` (length²), `perimeter` (length), `shape_index` (`P/√A`),
    /// `velocity`, `polarity`. A periodic tile is drawn whole about its cell, so it may reach
    /// past the box.
    Tiles,
}

/// `frame` as a VTK PolyData document.
pub fn vtp_text(frame: &Frame, shapes: Shapes) -> Result<String, String> {
    let mut out = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" \
         byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n",
    );
    match shapes {
        Shapes::Points => points(&mut out, frame),
        Shapes::Tiles => tiles(&mut out, frame)?,
    }
    out.push_str("</PolyData>\n</VTKFile>\n");
    Ok(out)
}

/// A data array of `components`-tuples.
fn array(out: &mut String, name: &str, kind: &str, components: usize, values: &[String]) {
    let _ = write!(
        out,
        "<DataArray type=\"{kind}\" Name=\"{name}\" NumberOfComponents=\"{components}\" \
         format=\"ascii\">\n{}\n</DataArray>\n",
        values.join(" ")
    );
}

fn floats(v: impl Iterator<Item = f64>) -> Vec<String> {
    v.map(|x| format!("{x:e}")).collect()
}

fn xyz(v: &[Vec2]) -> Vec<String> {
    floats(v.iter().flat_map(|p| [p.x, p.y, 0.0]))
}

fn ints(v: impl Iterator<Item = usize>) -> Vec<String> {
    v.map(|k| k.to_string()).collect()
}

fn points(out: &mut String, f: &Frame) {
    let n = f.positions.len();
    let _ = writeln!(out, "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\">");
    out.push_str("<Points>\n");
    array(out, "position", "Float64", 3, &xyz(&f.positions));
    out.push_str("</Points>\n<Verts>\n");
    array(out, "connectivity", "Int64", 1, &ints(0..n));
    array(out, "offsets", "Int64", 1, &ints(1..=n));
    out.push_str("</Verts>\n<PointData>\n");
    if let Some(r) = &f.radii {
        array(out, "radius", "Float64", 1, &floats(r.iter().copied()));
    }
    if let Some(v) = &f.velocities {
        array(out, "velocity", "Float64", 3, &xyz(v));
    }
    if let Some(p) = &f.polarities {
        array(out, "polarity", "Float64", 3, &xyz(p));
    }
    let ring = (0..n).map(|i| usize::from(f.species.get(i).is_some_and(|s| s == "R")));
    array(out, "type", "Int32", 1, &ints(ring));
    out.push_str("</PointData>\n</Piece>\n");
}

fn tiles(out: &mut String, f: &Frame) -> Result<(), String> {
    let t = match f.domain {
        Some([lx, ly]) => {
            let b = PeriodicBox::new(lx, ly).map_err(|e| e.to_string())?;
            Tessellation::periodic(&b, &f.positions)
        }
        None => Tessellation::open(&f.positions),
    }
    .map_err(|e| e.to_string())?;
    let cell = |i: usize| f.species.get(i).is_none_or(|s| s != "R");
    let drawn: Vec<usize> = (0..t.len())
        .filter(|&i| cell(i) && !t.is_boundary(i))
        .collect();
    let vertices: Vec<Vec2> = drawn.iter().flat_map(|&i| t.vertices(i).to_vec()).collect();
    let mut offsets = Vec::with_capacity(drawn.len());
    for &i in &drawn {
        offsets.push(offsets.last().copied().unwrap_or(0) + t.vertices(i).len());
    }
    let _ = writeln!(
        out,
        "<Piece NumberOfPoints=\"{}\" NumberOfPolys=\"{}\">",
        vertices.len(),
        drawn.len()
    );
    out.push_str("<Points>\n");
    array(out, "position", "Float64", 3, &xyz(&vertices));
    out.push_str("</Points>\n<Polys>\n");
    array(out, "connectivity", "Int64", 1, &ints(0..vertices.len()));
    array(out, "offsets", "Int64", 1, &ints(offsets.into_iter()));
    out.push_str("</Polys>\n<CellData>\n");
    let (area, perimeter): (Vec<f64>, Vec<f64>) = drawn
        .iter()
        .map(|&i| {
            (
                t.area(i).unwrap_or(f64::NAN),
                t.perimeter(i).unwrap_or(f64::NAN),
            )
        })
        .unzip();
    array(out, "id", "Int64", 1, &ints(drawn.iter().copied()));
    array(out, "area", "Float64", 1, &floats(area.iter().copied()));
    array(
        out,
        "perimeter",
        "Float64",
        1,
        &floats(perimeter.iter().copied()),
    );
    let p0 = area.iter().zip(&perimeter).map(|(a, p)| p / a.sqrt());
    array(out, "shape_index", "Float64", 1, &floats(p0));
    let pick = |v: &[Vec2]| -> Vec<Vec2> { drawn.iter().map(|&i| v[i]).collect() };
    if let Some(v) = &f.velocities {
        array(out, "velocity", "Float64", 3, &xyz(&pick(v)));
    }
    if let Some(p) = &f.polarities {
        array(out, "polarity", "Float64", 3, &xyz(&pick(p)));
    }
    out.push_str("</CellData>\n</Piece>\n");
    Ok(())
}

/// Writes `frames` into `dir` as `frame_000000.vtp`, … and `trajectory.pvd` (the collection,
/// each file at its frame's time, else its index), every file through a temporary name and a
/// rename.
pub fn write_vtp_series(dir: &Path, frames: &[Frame], shapes: Shapes) -> Result<(), VtkError> {
    let fail = |path: &Path, what: String| VtkError {
        file: path.display().to_string(),
        what,
    };
    std::fs::create_dir_all(dir).map_err(|e| fail(dir, e.to_string()))?;
    let mut pvd = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n<Collection>\n",
    );
    for (k, f) in frames.iter().enumerate() {
        let name = format!("frame_{k:06}.vtp");
        let path = dir.join(&name);
        let text = vtp_text(f, shapes).map_err(|e| fail(&path, format!("frame {k}: {e}")))?;
        atomic(&path, text.as_bytes()).map_err(|e| fail(&path, e.to_string()))?;
        let t = f.time.unwrap_or(k as f64);
        let _ = writeln!(
            pvd,
            "<DataSet timestep=\"{t:e}\" part=\"0\" file=\"{name}\"/>"
        );
    }
    pvd.push_str("</Collection>\n</VTKFile>\n");
    let path = dir.join("trajectory.pvd");
    atomic(&path, pvd.as_bytes()).map_err(|e| fail(&path, e.to_string()))
}

fn atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    crate::atomic::write(path, bytes)
}
