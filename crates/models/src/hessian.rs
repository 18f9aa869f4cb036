//! Sparse symmetric Hessians made of 2×2 blocks.

use crate::Vec2;

/// A 2×2 block `[[xx, xy], [yx, yy]]`, row-major.
pub type Block = [f64; 4];

/// Sparse symmetric Hessian `K = ∂²V/∂r∂r` (force/length) of `N` cells, stored as the `N`
/// diagonal blocks `K_ii` and the upper off-diagonal blocks `K_ij`, `i < j` (with
/// `K_ji = K_ijᵀ`). A pair of cells that interacts through several periodic images has one block
/// holding the sum.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockHessian {
    diagonal: Vec<Block>,
    upper: Vec<(u32, u32, Block)>,
}

impl BlockHessian {
    /// An all-zero Hessian of `n` cells.
    pub fn zeros(n: usize) -> Self {
        Self {
            diagonal: vec![[0.0; 4]; n],
            upper: Vec::new(),
        }
    }

    /// Number of cells `N` (the matrix is `2N × 2N`).
    pub fn cells(&self) -> usize {
        self.diagonal.len()
    }

    /// Diagonal blocks `K_ii`.
    pub fn diagonal(&self) -> &[Block] {
        &self.diagonal
    }

    /// Off-diagonal blocks `(i, j, K_ij)` with `i < j`, each pair at most once after
    /// [`BlockHessian::compress`].
    pub fn upper(&self) -> &[(u32, u32, Block)] {
        &self.upper
    }

    /// Adds `b` to `K_ii`.
    pub fn add_diagonal(&mut self, i: usize, b: Block) {
        for (d, x) in self.diagonal[i].iter_mut().zip(b) {
            *d += x;
        }
    }

    /// Adds `b` to `K_ij` (and so `bᵀ` to `K_ji`); `i ≠ j`.
    pub fn add_pair(&mut self, i: usize, j: usize, b: Block) {
        debug_assert_ne!(i, j);
        if i < j {
            self.upper.push((i as u32, j as u32, b));
        } else {
            self.upper
                .push((j as u32, i as u32, [b[0], b[2], b[1], b[3]]));
        }
    }

    /// Sorts the off-diagonal blocks by `(i, j)` and merges duplicates.
    pub fn compress(&mut self) {
        self.upper.sort_unstable_by_key(|&(i, j, _)| (i, j));
        let mut out: Vec<(u32, u32, Block)> = Vec::with_capacity(self.upper.len());
        for &(i, j, b) in &self.upper {
            match out.last_mut() {
                Some(last) if last.0 == i && last.1 == j => {
                    for (d, x) in last.2.iter_mut().zip(b) {
                        *d += x;
                    }
                }
                _ => out.push((i, j, b)),
            }
        }
        self.upper = out;
    }

    /// `y = K x` for displacement vectors `x` (one `Vec2` per cell).
    pub fn mul(&self, x: &[Vec2], y: &mut [Vec2]) {
        for ((yi, xi), d) in y.iter_mut().zip(x).zip(&self.diagonal) {
            *yi = Vec2::new(d[0] * xi.x + d[1] * xi.y, d[2] * xi.x + d[3] * xi.y);
        }
        for &(i, j, b) in &self.upper {
            let (i, j) = (i as usize, j as usize);
            let (xi, xj) = (x[i], x[j]);
            y[i] += Vec2::new(b[0] * xj.x + b[1] * xj.y, b[2] * xj.x + b[3] * xj.y);
            y[j] += Vec2::new(b[0] * xi.x + b[2] * xi.y, b[1] * xi.x + b[3] * xi.y);
        }
    }

    /// The dense `2N × 2N` matrix, row-major, coordinates ordered `(x_0, y_0, x_1, y_1, …)`.
    pub fn to_dense(&self) -> Vec<f64> {
        let m = 2 * self.cells();
        let mut a = vec![0.0; m * m];
        let mut put = |r: usize, c: usize, b: Block| {
            a[2 * r * m + 2 * c] += b[0];
            a[2 * r * m + 2 * c + 1] += b[1];
            a[(2 * r + 1) * m + 2 * c] += b[2];
            a[(2 * r + 1) * m + 2 * c + 1] += b[3];
        };
        for (i, &d) in self.diagonal.iter().enumerate() {
            put(i, i, d);
        }
        for &(i, j, b) in &self.upper {
            put(i as usize, j as usize, b);
            put(j as usize, i as usize, [b[0], b[2], b[1], b[3]]);
        }
        a
    }
}
