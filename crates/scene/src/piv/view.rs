//! A trajectory seen through PIV (`swirl analyse --piv-spacing`): each frame's cell velocities
//! averaged over square windows on a grid tiling the box ([`swirl_analysis::PivView`], number
//! weighting), written as the PIV CSV that PIV scenes read (`frame,x,y,vx,vy`, units in the
//! header when known).

use std::fmt::Write as _;
use std::path::Path;

use swirl_analysis::PivView;
use swirl_geometry::PeriodicBox;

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
    } = *grid;
    // The grid, and the CSV text of every frame held until it is written (64 B a vector).
    let points = (domain.lx() / spacing).ceil() * (domain.ly() / spacing).ceil();
    let bytes = points * (48.0 + 64.0 * frames.len() as f64);
    // A spacing that is no length is PivView's to refuse.
    let bytes = if spacing > 0.0 && spacing.is_finite() {
        bytes
    } else {
        0.0
    };
    crate::memory::check(bytes).map_err(|e| SceneError::Value {
        file: file.into(),
        key: "--piv-spacing (piv spacing)".into(),
        value: format!(
            "{spacing} ({points:.3e} grid points, {} frames)",
            frames.len()
        ),
        allowed: format!("the PIV view {e}"),
    })?;
    let view = PivView::new(domain, spacing, overlap)?;
    let mut text = match units {
        Some((l, t)) => format!("frame,x [{l}],y [{l}],vx [{l}/{t}],vy [{l}/{t}]\n"),
        None => "frame,x,y,vx,vy\n".to_string(),
    };
    let mut masked = 0;
    for (k, f) in frames.iter().enumerate() {
        let Some(v) = &f.velocities else {
            return Err(SceneError::Trajectory {
                file: file.into(),
                frame: k,
                what: "no velocities: PIV needs a trajectory written with them".into(),
            });
        };
        let field = view.sample(&f.positions[..v.len()], v)?;
        for (i, (r, u)) in field.positions().iter().zip(field.velocity()).enumerate() {
            masked += usize::from(!field.is_valid(i));
            // Rust's shortest round-trip form: the reader gets the same f64s back.
            let _ = writeln!(text, "{k},{:?},{:?},{:?},{:?}", r.x, r.y, u.x, u.y);
        }
    }
    write_atomic(path, text.as_bytes())?;
    Ok(PivViewReport {
        shape: view.shape(),
        spacing: view.spacing(),
        window: view.window(),
        frames: frames.len(),
        masked,
    })
}
