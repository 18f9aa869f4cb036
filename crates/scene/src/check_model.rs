//! The `[model]` section of a scene: soft disks or SPV, periodic or open, each key checked.

use serde::{Deserialize, Serialize};
use swirl_models::SoftDisks;

use crate::checker::Checker;
use crate::error::SceneError;
use crate::schema::{Model, OpenSheet, SoftDiskModel, SpvBoundary, SpvModel};

/// `[model]` as written: one flat table for both models, so that a key of the other model is
/// named as such. Every key is optional but `kind`; [`SceneFile::check`](crate::SceneFile::check)
/// applies the defaults and the ranges the scene file documents (the typed [`Model`] it gives
/// states each default it took).
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Soft disks or SPV.
    pub kind: ModelKind,
    /// Side `Lx` of the disks' box (length; N = round(φ Lx Ly/(π σ̄²))).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub box_side: Option<f64>,
    /// Height `Ly` of the box (length; soft disks; default `box_side`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub box_height: Option<f64>,
    /// `Ly/Lx` of a periodic SPV box (default 1, square).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub box_aspect: Option<f64>,
    /// Mean cell radius (length; default 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Soft attraction `ε ∈ (1, 2]` of the disks (reach `(2ε − 1)(σ_i + σ_j)`; none: purely
    /// repulsive).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub attraction: Option<f64>,
    /// Packing fraction `φ` of the disks (default [`SoftDiskModel::new`]'s, the paper's 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub packing_fraction: Option<f64>,
    /// Polydispersity of the disks' radii (default [`SoftDiskModel::new`]'s, the paper's 0.3).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub polydispersity: Option<f64>,
    /// Pair stiffness `k` of the disks (force/length; default [`SoftDiskModel::new`]'s, 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<f64>,
    /// Number of SPV cells.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cells: Option<usize>,
    /// SPV target shape index `p0` (default [`SpvModel::new`]'s, the paper's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shape_index: Option<f64>,
    /// Relative spread of the SPV target areas (default [`SpvModel::new`]'s, the paper's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub area_spread: Option<f64>,
    /// SPV area stiffness `K` (default [`SpvModel::new`]'s, the paper's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub area_stiffness: Option<f64>,
    /// SPV perimeter stiffness `Γ` (default [`SpvModel::new`]'s, the paper's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub perimeter_stiffness: Option<f64>,
    /// Periodic box or open sheet (SPV; default periodic).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub boundary: Option<BoundaryKind>,
    /// Line tension of an open sheet's ring (default [`OpenSheet::default`]'s, the paper's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub line_tension: Option<f64>,
    /// Bending stiffness of an open sheet's ring (default [`OpenSheet::default`]'s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bending: Option<f64>,
    /// Ring particles of an open sheet (default: from its perimeter).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub boundary_particles: Option<usize>,
    /// Force tolerance of the initial relaxation (default: [`Model::relax_tolerance`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relax_tolerance: Option<f64>,
}

impl ModelFile {
    /// The paper's soft disks (φ = 1, polydispersity 0.3, k = 1, each a default) in a square
    /// box of side `box_side` (length), relaxed to a force tolerance `relax_tolerance` (force).
    pub fn soft_disks(box_side: f64, relax_tolerance: f64) -> Self {
        Self {
            kind: ModelKind::SoftDisks,
            box_side: Some(box_side),
            relax_tolerance: Some(relax_tolerance),
            ..Self::default()
        }
    }
}

/// `model.kind`.
#[derive(Debug, Deserialize, Serialize, Clone, Copy, Default, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// Soft harmonic disks.
    #[default]
    SoftDisks,
    /// The self-propelled Voronoi model.
    Spv,
}

/// `model.boundary`.
#[derive(Debug, Deserialize, Serialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BoundaryKind {
    /// A periodic box.
    Periodic,
    /// An open sheet with its ring of boundary particles.
    Open,
}

/// `model.radius`, the mean cell radius of either model (length).
pub(crate) fn mean_radius(c: &Checker, r: f64) -> Result<(), SceneError> {
    c.range(
        "model.radius",
        r,
        1e-6..=1e6,
        "must be in [1e-6, 1e6] (length)",
    )
}

pub(crate) fn model(c: &Checker, m: &ModelFile) -> Result<Model, SceneError> {
    let model = match m.kind {
        ModelKind::SoftDisks => Model::SoftDisks(soft_disks(c, m)?),
        ModelKind::Spv => Model::Spv(spv(c, m)?),
    };
    if let Some(t) = m.relax_tolerance {
        c.range(
            "model.relax_tolerance",
            t,
            1e-14..=1.0,
            "must be in [1e-14, 1]",
        )?;
    }
    Ok(model)
}

pub(crate) fn soft_disks(c: &Checker, m: &ModelFile) -> Result<SoftDiskModel, SceneError> {
    let why = "applies to `kind = \"spv\"` only";
    c.forbid("model.cells", &m.cells, why)?;
    c.forbid("model.box_aspect", &m.box_aspect, why)?;
    c.forbid("model.shape_index", &m.shape_index, why)?;
    c.forbid("model.area_spread", &m.area_spread, why)?;
    c.forbid("model.area_stiffness", &m.area_stiffness, why)?;
    c.forbid("model.perimeter_stiffness", &m.perimeter_stiffness, why)?;
    c.forbid("model.boundary", &m.boundary, why)?;
    c.forbid("model.line_tension", &m.line_tension, why)?;
    c.forbid("model.bending", &m.bending, why)?;
    c.forbid("model.boundary_particles", &m.boundary_particles, why)?;
    let Some(l) = m.box_side else {
        return Err(c.fail(
            "model.box_side",
            "(missing)",
            "soft disks need the box side",
        ));
    };
    let d = SoftDiskModel::new(l);
    let out = SoftDiskModel {
        box_height: m.box_height,
        radius: m.radius,
        attraction: m.attraction,
        packing_fraction: m.packing_fraction.unwrap_or(d.packing_fraction),
        polydispersity: m.polydispersity.unwrap_or(d.polydispersity),
        stiffness: m.stiffness.unwrap_or(d.stiffness),
        relax_tolerance: m.relax_tolerance,
        ..d
    };
    let r = out.mean_radius();
    mean_radius(c, r)?;
    c.range(
        "model.box_side",
        l,
        r..=1e5 * r,
        "must be in [1, 1e5] radii",
    )?;
    let ly = out.sides()[1];
    c.range(
        "model.box_height",
        ly,
        r..=1e5 * r,
        "must be in [1, 1e5] radii",
    )?;
    if let Some(e) = out.attraction {
        let key = "model.attraction";
        c.range(
            key,
            e,
            1.0 + 1e-9..=2.0,
            "ε must be in (1, 2]: the reach is (2ε − 1)(σ_i + σ_j)",
        )?;
    }
    let phi = out.packing_fraction;
    let key = "model.packing_fraction";
    c.range(key, phi, 1e-3..=3.0, "must be in [0.001, 3]")?;
    let n = (phi * l * ly / (std::f64::consts::PI * r * r)).round();
    if n < 1.0 {
        return Err(c.fail(
            "model.box_side",
            l,
            "too small to hold one disk at this packing fraction",
        ));
    }
    soft_disk_box(c, &out)?;
    let k = out.stiffness;
    c.range("model.stiffness", k, 1e-6..=1e6, "must be in [1e-6, 1e6]")?;
    Ok(out)
}

/// The box must hold a disk and exceed twice the largest reach plus skin, so that no disk meets
/// two images of another.
pub(crate) fn soft_disk_box(c: &Checker, out: &SoftDiskModel) -> Result<(), SceneError> {
    let (r, [l, ly], phi) = (out.mean_radius(), out.sides(), out.packing_fraction);
    let p = out.polydispersity;
    c.range("model.polydispersity", p, 0.0..=1.9, "must be in [0, 1.9]")?;
    // Radii are uniform in σ̄[1 − p/2, 1 + p/2]: the largest σ̄(1 + p/2); the attraction
    // reaches (2ε − 1) times further.
    let reach = out.law().range_factor();
    let smallest = SoftDisks::smallest_box_side(reach * r * (1.0 + p / 2.0), r);
    if l.min(ly) <= smallest {
        let range = smallest / 2.0;
        let key = if l <= smallest {
            "model.box_side"
        } else {
            "model.box_height"
        };
        return Err(c.fail(
            key,
            l.min(ly),
            &format!(
                "must exceed {smallest:.2} (twice the largest contact distance plus skin) so \
                 that no disk meets two images of another; at this packing fraction that means \
                 N ≥ {}",
                (phi * 4.0 * range * range / (std::f64::consts::PI * r * r)).ceil()
            ),
        ));
    }
    Ok(())
}

pub(crate) fn spv(c: &Checker, m: &ModelFile) -> Result<SpvModel, SceneError> {
    let why = "applies to `kind = \"soft_disks\"` only";
    c.forbid("model.box_side", &m.box_side, why)?;
    c.forbid("model.box_height", &m.box_height, why)?;
    c.forbid("model.attraction", &m.attraction, why)?;
    c.forbid("model.packing_fraction", &m.packing_fraction, why)?;
    c.forbid("model.polydispersity", &m.polydispersity, why)?;
    c.forbid("model.stiffness", &m.stiffness, why)?;
    let Some(n) = m.cells else {
        return Err(c.fail("model.cells", "(missing)", "SPV needs the number of cells"));
    };
    if !(4..=2_000_000).contains(&n) {
        return Err(c.fail("model.cells", n, "must be in [4, 2000000]"));
    }
    let d = SpvModel::new(n);
    let out = SpvModel {
        radius: m.radius,
        box_aspect: m.box_aspect,
        shape_index: m.shape_index.unwrap_or(d.shape_index),
        area_spread: m.area_spread.unwrap_or(d.area_spread),
        area_stiffness: m.area_stiffness.unwrap_or(d.area_stiffness),
        perimeter_stiffness: m.perimeter_stiffness.unwrap_or(d.perimeter_stiffness),
        relax_tolerance: m.relax_tolerance,
        ..d
    };
    let p0 = out.shape_index;
    c.range("model.shape_index", p0, 0.0..=10.0, "must be in [0, 10]")?;
    let s = out.area_spread;
    c.range("model.area_spread", s, 0.0..=1.9, "must be in [0, 1.9]")?;
    c.non_negative("model.area_stiffness", out.area_stiffness)?;
    c.non_negative("model.perimeter_stiffness", out.perimeter_stiffness)?;
    if let Some(r) = out.radius {
        mean_radius(c, r)?;
    }
    if let Some(a) = out.box_aspect {
        c.range(
            "model.box_aspect",
            a,
            0.1..=10.0,
            "must be in [0.1, 10] (Ly/Lx)",
        )?;
    }
    let boundary = spv_boundary(c, m)?;
    if boundary != SpvBoundary::Periodic && out.box_aspect.is_some() {
        return Err(c.fail(
            "model.box_aspect",
            "(set)",
            "applies to a periodic box only: an open sheet is a disk",
        ));
    }
    Ok(SpvModel { boundary, ..out })
}

pub(crate) fn spv_boundary(c: &Checker, m: &ModelFile) -> Result<SpvBoundary, SceneError> {
    if m.boundary != Some(BoundaryKind::Open) {
        let why = "applies to `boundary = \"open\"` only";
        c.forbid("model.line_tension", &m.line_tension, why)?;
        c.forbid("model.bending", &m.bending, why)?;
        c.forbid("model.boundary_particles", &m.boundary_particles, why)?;
        return Ok(SpvBoundary::Periodic);
    }
    let d = OpenSheet::default();
    let sheet = OpenSheet {
        line_tension: m.line_tension.unwrap_or(d.line_tension),
        bending: m.bending.unwrap_or(d.bending),
        boundary_particles: m.boundary_particles,
    };
    c.non_negative("model.line_tension", sheet.line_tension)?;
    c.non_negative("model.bending", sheet.bending)?;
    if let Some(k) = sheet.boundary_particles
        && k < 3
    {
        return Err(c.fail("model.boundary_particles", k, "must be at least 3"));
    }
    Ok(SpvBoundary::Open(sheet))
}
