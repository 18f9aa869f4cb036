//! The cells of the SPV energy: their targets and stiffnesses, and the paper's open boundary.

use crate::{Error, check_len};

/// Per-cell targets and stiffnesses of the SPV energy.
#[derive(Debug, Clone, PartialEq)]
pub struct SpvCells {
    pub(super) target_areas: Vec<f64>,
    pub(super) target_perimeters: Vec<f64>,
    pub(super) area_stiffness: f64,
    pub(super) perimeter_stiffness: f64,
}

pub(super) fn positive(name: &'static str, x: f64) -> Result<f64, Error> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(Error::InvalidParameter {
            name,
            value: x,
            expected: "finite and positive",
        })
    }
}

pub(super) fn non_negative(name: &'static str, x: f64) -> Result<f64, Error> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(Error::InvalidParameter {
            name,
            value: x,
            expected: "finite and ≥ 0",
        })
    }
}

impl SpvCells {
    /// Cells with target areas `A0_i` (length², finite, > 0), the shape index `p0 = P0/√A0`
    /// (finite, ≥ 0) giving `P0_i = p0·√A0_i`, area stiffness `K` (energy/length⁴, ≥ 0) and
    /// perimeter stiffness `Γ` (energy/length², ≥ 0).
    pub fn new(
        target_areas: Vec<f64>,
        shape_index: f64,
        area_stiffness: f64,
        perimeter_stiffness: f64,
    ) -> Result<Self, Error> {
        non_negative("shape index p0", shape_index)?;
        let p0 = target_areas
            .iter()
            .map(|a| shape_index * a.max(0.0).sqrt())
            .collect();
        Self::with_target_perimeters(target_areas, p0, area_stiffness, perimeter_stiffness)
    }

    /// Cells with target areas `A0_i` (> 0) and target perimeters `P0_i` (≥ 0) given one by one.
    pub fn with_target_perimeters(
        target_areas: Vec<f64>,
        target_perimeters: Vec<f64>,
        area_stiffness: f64,
        perimeter_stiffness: f64,
    ) -> Result<Self, Error> {
        if target_areas.is_empty() {
            return Err(Error::InvalidParameter {
                name: "number of cells",
                value: 0.0,
                expected: "at least 1",
            });
        }
        check_len(
            "target perimeters",
            target_areas.len(),
            target_perimeters.len(),
        )?;
        for (index, &value) in target_areas.iter().enumerate() {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidCellParameter {
                    name: "target area A0",
                    index,
                    value,
                    expected: "finite and positive",
                });
            }
        }
        for (index, &value) in target_perimeters.iter().enumerate() {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::InvalidCellParameter {
                    name: "target perimeter P0",
                    index,
                    value,
                    expected: "finite and ≥ 0",
                });
            }
        }
        Ok(Self {
            target_areas,
            target_perimeters,
            area_stiffness: non_negative("area stiffness K", area_stiffness)?,
            perimeter_stiffness: non_negative("perimeter stiffness Γ", perimeter_stiffness)?,
        })
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.target_areas.len()
    }

    /// Whether there are no cells (never, for a constructed value).
    pub fn is_empty(&self) -> bool {
        self.target_areas.is_empty()
    }

    /// Target areas `A0_i` (length²).
    pub fn target_areas(&self) -> &[f64] {
        &self.target_areas
    }

    /// Target perimeters `P0_i` (length).
    pub fn target_perimeters(&self) -> &[f64] {
        &self.target_perimeters
    }

    /// Area stiffness `K`.
    pub fn area_stiffness(&self) -> f64 {
        self.area_stiffness
    }

    /// Perimeter stiffness `Γ`.
    pub fn perimeter_stiffness(&self) -> f64 {
        self.perimeter_stiffness
    }
}

/// The open boundary of the paper's simulations (SAMoS; physics §2): a closed chain of `M`
/// boundary particles around the sheet, without area or perimeter energy, with
///
/// * zero-rest-length springs `(λ/2) l²` between consecutive boundary particles,
/// * bending `(κ/2) ψ²` at each boundary particle, `ψ = θ − π` the turning angle of the chain
///   (θ the interior angle),
/// * a soft repulsion `(k_r/2)(a − r)²` for `r < a` between every pair of particles, cells and
///   boundary alike.
///
/// Self-propulsion acts on the cells only ([`crate::Potential::active_count`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperBoundary {
    /// Line tension λ of the boundary springs (energy/length²); paper: 0.3.
    pub line_tension: f64,
    /// Bending stiffness κ (energy); paper: 0.5.
    pub bending: f64,
    /// Repulsion stiffness `k_r` (energy/length²); paper: 10.
    pub repulsion_stiffness: f64,
    /// Repulsion range `a` (length); paper: 0.5.
    pub repulsion_range: f64,
}

impl Default for PaperBoundary {
    fn default() -> Self {
        Self {
            line_tension: 0.3,
            bending: 0.5,
            repulsion_stiffness: 10.0,
            repulsion_range: 0.5,
        }
    }
}
