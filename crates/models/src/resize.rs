//! Potentials whose cells are born and removed during a run (division and extrusion, physics
//! §1): the cell list grows and shrinks, and newborn cells phase their stiffness in.

use swirl_geometry::Domain;

use crate::{Error, SoftDisks, Vec2};

/// A potential whose cells can be added and removed between steps. Cells are labelled
/// `0..len()`; a new cell takes the label `len()`, and removing cell `i` moves every later cell
/// down one label (the order of the others is kept, so per-cell streams stay reproducible).
pub trait Resizable {
    /// Radii `σ_i` (length).
    fn radii(&self) -> &[f64];

    /// Appends a cell of radius `radius` (finite, > 0; length); the neighbour list is rebuilt
    /// (with a longer range when the new cell is the largest) at the next evaluation.
    fn push_cell(&mut self, radius: f64) -> Result<(), Error>;

    /// Removes cell `i` (`i < len()`, and never the last cell); the neighbour list is rebuilt at
    /// the next evaluation.
    fn remove_cell(&mut self, i: usize) -> Result<(), Error>;

    /// Replaces every radius (a restart: the radii a checkpoint recorded).
    fn set_radii(&mut self, radii: Vec<f64>) -> Result<(), Error>;

    /// The phase-in factors `α_i ∈ [½, 1]` of the young cells, as `(label, α_i)` in increasing
    /// label order; every other cell is at 1 (an empty list: all). The stiffness of pair
    /// `(i, j)` becomes `k α_ij` with `α_ij = α_i + α_j − 1` when both are below 1 (two sisters
    /// just born at `α = ½` start at 0) and `α_i α_j` otherwise (SAMoS's rule). Costs
    /// O(young cells) when the young cells are the same as at the last call; a birth or removal
    /// forgets the factors (set them again before the next evaluation).
    fn set_phase_in(&mut self, young: &[(usize, f64)]) -> Result<(), Error>;

    /// Coordination `z_i`: how many cells lie within the interaction's reach of cell `i`
    /// (`r_ij < σ_i + σ_j` for harmonic disks, `< (2ε − 1)(σ_i + σ_j)` with attraction),
    /// written into `out` (length `len()`).
    fn coordination(&mut self, positions: &[Vec2], out: &mut Vec<u32>) -> Result<(), Error>;
}

fn check_radius(index: usize, value: f64) -> Result<(), Error> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidCellParameter {
            name: "radius",
            index,
            value,
            expected: "finite and positive",
        })
    }
}

impl<D: Domain> SoftDisks<D> {
    /// Drops the phase-in factors (the labels they were given under have changed).
    fn forget_phase(&mut self) {
        self.phase.clear();
        self.young.clear();
        self.young_epoch += 1;
    }
}

impl<D: Domain + Sync> Resizable for SoftDisks<D> {
    fn radii(&self) -> &[f64] {
        &self.radii
    }

    fn push_cell(&mut self, radius: f64) -> Result<(), Error> {
        check_radius(self.radii.len(), radius)?;
        self.radii.push(radius);
        self.smallest_radius = self.smallest_radius.min(radius);
        self.forget_phase();
        if 2.0 * radius * self.law().range_factor() > self.list.cutoff() {
            self.list = self.fresh_list()?;
            self.list_epoch += 1;
        }
        self.sync_reaches()
    }

    fn remove_cell(&mut self, i: usize) -> Result<(), Error> {
        let n = self.radii.len();
        if i >= n || n == 1 {
            return Err(Error::InvalidParameter {
                name: "cell to remove",
                value: i as f64,
                expected: "a label below the cell count, and not the last cell",
            });
        }
        self.radii.remove(i);
        self.smallest_radius = super::soft_disks::smallest(&self.radii);
        self.forget_phase();
        self.sync_reaches()
    }

    fn set_radii(&mut self, radii: Vec<f64>) -> Result<(), Error> {
        if radii.is_empty() {
            return Err(Error::InvalidParameter {
                name: "number of disks",
                value: 0.0,
                expected: "at least 1",
            });
        }
        for (i, &r) in radii.iter().enumerate() {
            check_radius(i, r)?;
        }
        self.smallest_radius = super::soft_disks::smallest(&radii);
        self.radii = radii;
        self.forget_phase();
        self.list = self.fresh_list()?;
        self.list_epoch += 1;
        Ok(())
    }

    fn set_phase_in(&mut self, young: &[(usize, f64)]) -> Result<(), Error> {
        let n = self.radii.len();
        let mut last = None;
        for &(index, value) in young {
            if index >= n || last.is_some_and(|l| index <= l) {
                return Err(Error::InvalidCellParameter {
                    name: "phase-in label",
                    index,
                    value,
                    expected: "labels below the cell count, in increasing order",
                });
            }
            if !(0.5..=1.0).contains(&value) {
                return Err(Error::InvalidCellParameter {
                    name: "phase-in factor",
                    index,
                    value,
                    expected: "in [0.5, 1]",
                });
            }
            last = Some(index);
        }
        if young.is_empty() {
            self.phase.clear();
            self.young.clear();
            return Ok(());
        }
        if self.phase.len() != n {
            self.phase.clear();
            self.phase.resize(n, 1.0);
            self.young.clear();
        }
        // The pairs to correct are found again only when the young cells change.
        let same = self.young.len() == young.len()
            && self.young.iter().zip(young).all(|(a, (b, _))| a == b);
        if !same {
            for &l in &self.young {
                self.phase[l] = 1.0;
            }
            self.young.clear();
            self.young.extend(young.iter().map(|(l, _)| *l));
            self.young_epoch += 1;
        }
        for &(l, a) in young {
            self.phase[l] = a;
        }
        Ok(())
    }

    fn coordination(&mut self, positions: &[Vec2], out: &mut Vec<u32>) -> Result<(), Error> {
        out.clear();
        out.resize(self.radii.len(), 0);
        self.for_contacts(positions, |i, j, _, _, _, _| {
            out[i] += 1;
            out[j] += 1;
        })
    }
}
