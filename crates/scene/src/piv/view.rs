//! A trajectory seen through PIV (`swirl analyse --piv-spacing`): each frame's cell velocities
//! averaged over square windows on a grid tiling the box ([`swirl_analysis::PivView`], number
//! weighting), written as the PIV CSV that PIV scenes read (`frame,x,y,vx,vy`, units in the
//! header when known). With a frame interval, each frame's vectors are instead its cells'
//! displacements to the next frame over that interval, as PIV measures them.

use std::fmt::Write as _;
use std::path::Path;

use swirl_analysis::PivView;
use swirl_geometry::{Domain, PeriodicBox, Vec2};

use crate::error::SceneError;
use crate::output::write_atomic;
use swirl_io::Frame;

/// What was written.
#[derive(Debug, Clone, PartialEq)]
pub struct PivViewReport {
    /// Grid points `[nx, ny]`.
    pub shape: [usize; 2],
    /// Grid spacing (length).
    pub spacing: [f64; 2],
    /// Window side (length).
    pub window: f64,
    /// Frames written.
    pub frames: usize,
    /// Windows without a cell, over all frames (masked, written as NaN).
    pub masked: usize,
}

/// How a trajectory is seen through PIV: its periodic box, the grid spacing asked for (length;
/// the grid closest to it that tiles the box is used), the overlap of neighbouring windows (0 to
/// 1), and the units `(length, time)` the CSV header states, if any.
#[derive(Debug, Clone, Copy)]
pub struct PivGrid<'a> {
    /// The periodic box of the frames.
    pub domain: PeriodicBox,
    /// Grid spacing asked for (length).
    pub spacing: f64,
    /// Overlap of neighbouring windows (window side `spacing / (1 − overlap)`).
    pub overlap: f64,
    /// `(length, time)` unit names for the header, or none.
    pub units: Option<(&'a str, &'a str)>,
    /// `None`: each frame's own velocities (instantaneous). `Some(Δt)` (time): each frame's
    /// displacements to the next frame over `Δt`, `(r_i(k+1) − r_i(k))/Δt` by the minimum image,
    /// placed at `r_i(k)` (PIV's vectors; one frame fewer, cells matched by id when the frames
    /// carry ids).
    pub displacement_interval: Option<f64>,
    /// `Some([nx, ny])`: only the grid points `(i, j)` with `i < nx`, `j < ny`, a field of view
    /// inside the box (not periodic, as a microscope sees part of a larger sheet); `None`: the
    /// whole box.
    pub field_of_view: Option<[usize; 2]>,
}

/// The vectors a frame's view averages and the positions they sit at.
struct FrameVectors {
    /// Where each vector sits (length).
    at: Vec<Vec2>,
    /// The vectors (length/time).
    u: Vec<Vec2>,
}

/// The vectors of frame `k` of `frames` that the view through `grid` averages: its velocities,
/// or (with `grid.displacement_interval`) its cells' displacements to frame `k + 1` over it.
fn frame_vectors(
    frames: &[&Frame],
    k: usize,
    grid: &PivGrid<'_>,
    file: &str,
) -> Result<FrameVectors, SceneError> {
    let (domain, interval) = (grid.domain, grid.displacement_interval);
    let f = frames[k];
    let err = |frame: usize, what: &str| SceneError::Trajectory {
        file: file.into(),
        frame,
        what: what.into(),
    };
    let Some(dt) = interval else {
        let v = f
            .velocities
            .as_ref()
            .ok_or_else(|| err(k, "no velocities: PIV needs a trajectory written with them"))?;
        return Ok(FrameVectors {
            at: f.positions[..v.len()].to_vec(),
            u: v.clone(),
        });
    };
    let next = frames[k + 1];
    // Cells matched by their stable ids (a dividing population), else by their index.
    let index: Option<std::collections::HashMap<u64, usize>> = next
        .ids
        .as_ref()
        .map(|ids| ids.iter().enumerate().map(|(j, &id)| (id, j)).collect());
    let mut at = Vec::with_capacity(f.positions.len());
    let mut u = Vec::with_capacity(f.positions.len());
    for (i, &r) in f.positions.iter().enumerate() {
        let j = match (&index, &f.ids) {
            (Some(map), Some(ids)) => map.get(&ids[i]).copied(),
            (None, None) => (next.positions.len() == f.positions.len()).then_some(i),
            _ => return Err(err(k, "ids in some frames and not in others")),
        };
        let Some(j) = j else {
            // A cell extruded (or, without ids, a changed count) has no displacement.
            if index.is_none() {
                return Err(err(
                    k + 1,
                    "a different number of cells and no ids to match them",
                ));
            }
            continue;
        };
        at.push(r);
        u.push(domain.displacement(r, next.positions[j]) / dt);
    }
    Ok(FrameVectors { at, u })
}

/// The frames a view of `count` frames through `grid` writes (one fewer for displacements),
/// once its interval is a time and its CSV fits in memory.
fn checked_frames(count: usize, grid: &PivGrid<'_>, file: &str) -> Result<usize, SceneError> {
    let (domain, spacing) = (grid.domain, grid.spacing);
    let displacement_interval = grid.displacement_interval;
    if let Some(dt) = displacement_interval
        && !(dt.is_finite() && dt > 0.0)
    {
        return Err(SceneError::Value {
            file: file.into(),
            key: "frame interval".into(),
            value: format!("{dt}"),
            allowed: "finite and positive: the time over which each displacement is taken".into(),
        });
    }
    // Displacements pair each frame with the next: one frame fewer.
    let written = match displacement_interval {
        Some(_) => count.saturating_sub(1),
        None => count,
    };
    // The grid, and the CSV text of every frame held until it is written (64 B a vector).
    let points = (domain.lx() / spacing).ceil() * (domain.ly() / spacing).ceil();
    let bytes = points * (48.0 + 64.0 * written as f64);
    // A spacing that is no length is PivView's to refuse.
    let bytes = if spacing > 0.0 && spacing.is_finite() {
        bytes
    } else {
        0.0
    };
    crate::memory::check(bytes).map_err(|e| SceneError::Value {
        file: file.into(),
        key: "--piv-spacing (piv spacing)".into(),
        value: format!("{spacing} ({points:.3e} grid points, {} frames)", written),
        allowed: format!("the PIV view {e}"),
    })?;
    Ok(written)
}

/// Writes `frames` of `file` (all with velocities) seen through the windows of `grid` to `path`.
pub fn write_piv_view(
    frames: &[&Frame],
    file: &str,
    grid: &PivGrid<'_>,
    path: &Path,
) -> Result<PivViewReport, SceneError> {
    let PivGrid {
        domain,
        spacing,
        overlap,
        units,
        field_of_view,
        ..
    } = *grid;
    let written = checked_frames(frames.len(), grid, file)?;
    let view = PivView::new(domain, spacing, overlap)?;
    let [nx, ny] = view.shape();
    let [fx, fy] = field_of_view.unwrap_or([nx, ny]);
    if fx == 0 || fy == 0 || fx > nx || fy > ny {
        return Err(SceneError::Value {
            file: file.into(),
            key: "field of view".into(),
            value: format!("{fx} × {fy} grid points"),
            allowed: format!("at least 1 × 1 and at most the box's {nx} × {ny}"),
        });
    }
    let mut text = match units {
        Some((l, t)) => format!("frame,x [{l}],y [{l}],vx [{l}/{t}],vy [{l}/{t}]\n"),
        None => "frame,x,y,vx,vy\n".to_string(),
    };
    let mut masked = 0;
    for k in 0..written {
        let v = frame_vectors(frames, k, grid, file)?;
        let field = view.sample(&v.at, &v.u)?;
        for (i, (r, u)) in field.positions().iter().zip(field.velocity()).enumerate() {
            if i % nx >= fx || i / nx >= fy {
                continue;
            }
            masked += usize::from(!field.is_valid(i));
            // Rust's shortest round-trip form: the reader gets the same f64s back.
            let _ = writeln!(text, "{k},{:?},{:?},{:?},{:?}", r.x, r.y, u.x, u.y);
        }
    }
    write_atomic(path, text.as_bytes())?;
    Ok(PivViewReport {
        shape: [fx, fy],
        spacing: view.spacing(),
        window: view.window(),
        frames: written,
        masked,
    })
}
