//! Potentials without interactions, for the exact results of physics §7: free cells and
//! cells in a harmonic trap.

use crate::{BlockHessian, Error, Potential, Vec2, check_len};

/// Non-interacting cells: `V = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Free {
    n: usize,
}

impl Free {
    /// `n ≥ 1` free cells.
    pub fn new(n: usize) -> Result<Self, Error> {
        if n == 0 {
            return Err(Error::InvalidParameter {
                name: "number of cells",
                value: 0.0,
                expected: "at least 1",
            });
        }
        Ok(Self { n })
    }
}

impl Potential for Free {
    fn len(&self) -> usize {
        self.n
    }
    fn energy(&mut self, positions: &[Vec2]) -> Result<f64, Error> {
        check_len("positions", self.n, positions.len())?;
        Ok(0.0)
    }
    fn forces(&mut self, positions: &[Vec2], forces: &mut [Vec2]) -> Result<f64, Error> {
        check_len("positions", self.n, positions.len())?;
        check_len("forces", self.n, forces.len())?;
        forces.fill(Vec2::zeros());
        Ok(0.0)
    }
    fn hessian(&mut self, _: &[Vec2]) -> Result<BlockHessian, Error> {
        crate::count_hessian();
        Ok(BlockHessian::zeros(self.n))
    }
    fn contacts(&mut self, _: &[Vec2]) -> Result<Vec<[u32; 2]>, Error> {
        Ok(Vec::new())
    }
    fn max_stiffness_bound(&mut self, _: &[Vec2]) -> Result<f64, Error> {
        Ok(0.0)
    }
    fn smallest_size(&self) -> f64 {
        f64::INFINITY
    }
}

/// Independent cells, each in the harmonic trap `V = Σ_i (k/2)|r_i − c|²` (open plane).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HarmonicTrap {
    n: usize,
    stiffness: f64,
    centre: Vec2,
}

impl HarmonicTrap {
    /// `n ≥ 1` cells in a trap of stiffness `k > 0` (force/length) centred at `centre`.
    pub fn new(n: usize, stiffness: f64, centre: Vec2) -> Result<Self, Error> {
        Free::new(n)?;
        if !(stiffness.is_finite() && stiffness > 0.0) {
            return Err(Error::InvalidParameter {
                name: "stiffness",
                value: stiffness,
                expected: "finite and positive",
            });
        }
        if !(centre.x.is_finite() && centre.y.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "trap centre",
                value: f64::NAN,
                expected: "finite",
            });
        }
        Ok(Self {
            n,
            stiffness,
            centre,
        })
    }
}

impl Potential for HarmonicTrap {
    fn len(&self) -> usize {
        self.n
    }
    fn energy(&mut self, positions: &[Vec2]) -> Result<f64, Error> {
        check_len("positions", self.n, positions.len())?;
        let s: f64 = positions
            .iter()
            .map(|r| (r - self.centre).norm_squared())
            .sum();
        Ok(0.5 * self.stiffness * s)
    }
    fn forces(&mut self, positions: &[Vec2], forces: &mut [Vec2]) -> Result<f64, Error> {
        check_len("forces", self.n, forces.len())?;
        for (f, r) in forces.iter_mut().zip(positions) {
            *f = -(r - self.centre) * self.stiffness;
        }
        self.energy(positions)
    }
    fn hessian(&mut self, _: &[Vec2]) -> Result<BlockHessian, Error> {
        crate::count_hessian();
        let mut h = BlockHessian::zeros(self.n);
        for i in 0..self.n {
            h.add_diagonal(i, [self.stiffness, 0.0, 0.0, self.stiffness]);
        }
        Ok(h)
    }
    fn contacts(&mut self, _: &[Vec2]) -> Result<Vec<[u32; 2]>, Error> {
        Ok(Vec::new())
    }
    fn max_stiffness_bound(&mut self, _: &[Vec2]) -> Result<f64, Error> {
        Ok(self.stiffness)
    }
    fn smallest_size(&self) -> f64 {
        f64::INFINITY
    }
}
