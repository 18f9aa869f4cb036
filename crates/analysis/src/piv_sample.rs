//! Cells seen through PIV: the velocities of the cells of a periodic box averaged over square
//! interrogation windows centred on a regular grid, the way a PIV cross-correlation averages
//! the motion of the image texture inside each window. The weighting is by number: every cell
//! whose centre lies inside a window counts once (PIV weights by texture, roughly by area; for
//! cells of similar size the two agree to the size spread).

use swirl_geometry::{PeriodicBox, Vec2};

use crate::{Error, VelocityField};

/// The grid and windows of a PIV view of a periodic box: `nx × ny` points tiling the box
/// (spacing `L/n` along each side) and square windows of side `window`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PivView {
    domain: PeriodicBox,
    n: [usize; 2],
    window: f64,
}

impl PivView {
    /// The grid whose spacing is the closest to `spacing` that tiles `domain`
    /// (`n = round(L/spacing)` points per side, at least 4), with windows of side
    /// `spacing_actual / (1 − overlap)`, `overlap ∈ [0, 1)` (0.5: windows overlapping by half).
    pub fn new(domain: PeriodicBox, spacing: f64, overlap: f64) -> Result<Self, Error> {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(Error::InvalidParameter {
                name: "PIV grid spacing",
                value: spacing,
                expected: "finite and positive",
            });
        }
        if !(overlap.is_finite() && (0.0..1.0).contains(&overlap)) {
            return Err(Error::InvalidParameter {
                name: "window overlap",
                value: overlap,
                expected: "a fraction in [0, 1)",
            });
        }
        let n = [domain.lx(), domain.ly()].map(|l| (l / spacing).round() as usize);
        if n.iter().any(|&k| k < 4) {
            return Err(Error::InvalidParameter {
                name: "PIV grid spacing",
                value: spacing,
                expected: "at most a quarter of the box's shorter side (4 grid points)",
            });
        }
        let actual = (domain.lx() / n[0] as f64).max(domain.ly() / n[1] as f64);
        if actual / (1.0 - overlap) > 0.5 * domain.lx().min(domain.ly()) {
            return Err(Error::InvalidParameter {
                name: "window overlap",
                value: overlap,
                expected: "windows no wider than half the box (lower the overlap or the spacing)",
            });
        }
        Ok(Self {
            domain,
            n,
            window: actual / (1.0 - overlap),
        })
    }

    /// Grid points `[nx, ny]`.
    pub fn shape(&self) -> [usize; 2] {
        self.n
    }

    /// The spacing `[Lx/nx, Ly/ny]` (length).
    pub fn spacing(&self) -> [f64; 2] {
        [
            self.domain.lx() / self.n[0] as f64,
            self.domain.ly() / self.n[1] as f64,
        ]
    }

    /// The windows' side (length).
    pub fn window(&self) -> f64 {
        self.window
    }

    /// The field PIV would see: at grid point `(i, j)`, at `(i Δx, j Δy)`, the mean velocity of
    /// the cells whose (wrapped) centres lie within the window around it (half-open:
    /// `−w/2 ≤ x − x_i < w/2`, minimum image). A window without cells is masked.
    pub fn sample(&self, positions: &[Vec2], velocities: &[Vec2]) -> Result<VelocityField, Error> {
        if positions.len() != velocities.len() {
            return Err(Error::LengthMismatch {
                what: "velocities (one per position)",
                expected: positions.len(),
                got: velocities.len(),
            });
        }
        let [nx, ny] = self.n;
        let d = self.spacing();
        let mut sum = vec![Vec2::zeros(); nx * ny];
        let mut count = vec![0usize; nx * ny];
        for (k, (r, v)) in positions.iter().zip(velocities).enumerate() {
            if !(r.x.is_finite() && r.y.is_finite() && v.x.is_finite() && v.y.is_finite()) {
                return Err(Error::NonFinite {
                    what: "cell positions or velocities",
                    index: k,
                });
            }
            let ix = self.covering(r.x, d[0], nx);
            let iy = self.covering(r.y, d[1], ny);
            for &j in &iy {
                for &i in &ix {
                    sum[j * nx + i] += v;
                    count[j * nx + i] += 1;
                }
            }
        }
        let field = sum
            .iter()
            .zip(&count)
            .map(|(s, &c)| match c {
                0 => Vec2::new(f64::NAN, f64::NAN),
                c => s / c as f64,
            })
            .collect();
        VelocityField::new(nx, ny, d, Vec2::zeros(), field)
    }

    /// The grid indices along one axis whose windows hold coordinate `x`: `i` with
    /// `−w/2 ≤ x − i Δ < w/2` modulo the box side `n Δ`.
    fn covering(&self, x: f64, spacing: f64, n: usize) -> Vec<usize> {
        let side = spacing * n as f64;
        let x = x.rem_euclid(side);
        let half = 0.5 * self.window;
        // i Δ ∈ (x − w/2, x + w/2]: the integers from ⌈(x − w/2)/Δ⌉ (exclusive bound) on.
        let lo = ((x - half) / spacing).floor() as i64 + 1;
        let hi = ((x + half) / spacing).floor() as i64;
        (lo..=hi)
            .filter(|&i| {
                let u = x - i as f64 * spacing;
                (-half..half).contains(&u)
            })
            .map(|i| i.rem_euclid(n as i64) as usize)
            .collect()
    }
}
