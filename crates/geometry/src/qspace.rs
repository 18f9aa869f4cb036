//! Wave vectors of a periodic box and their radial shells, shared by the mode predictions and
//! the measured correlations so that both average over exactly the same vectors.

use crate::{Error, PeriodicBox, Vec2};

/// The wave vectors `q = 2π (m/Lx, n/Ly)` with `0 < |q| ≤ q_max`, one of each `±q` pair (the
/// half plane `n > 0`, or `n = 0, m > 0`: every quantity averaged here is even in `q`), grouped
/// into radial shells of width `Δ = 2π/min(Lx, Ly)`: shell `s` holds `(s + ½)Δ ≤ |q| < (s + 3/2)Δ`,
/// so the first shell is centred on the fundamental `2π/L`.
#[derive(Debug, Clone)]
pub struct QLattice {
    vectors: Vec<Vec2>,
    indices: Vec<[i32; 2]>,
    shell_of: Vec<u32>,
    shells: Vec<Shell>,
}

/// One radial shell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shell {
    /// Mean `|q|` of its vectors (1/length).
    pub q: f64,
    /// Its centre `(s + 1)Δ` (1/length): the shell holds `centre − Δ/2 ≤ |q| < centre + Δ/2`.
    pub centre: f64,
    /// Number of vectors (of the half plane) in it.
    pub count: usize,
}

impl QLattice {
    /// All lattice vectors of `domain` with `|q| ≤ q_max` (finite, ≥ 2π/max(Lx, Ly)).
    pub fn new(domain: &PeriodicBox, q_max: f64) -> Result<Self, Error> {
        let (lx, ly) = (domain.lx(), domain.ly());
        let tau = std::f64::consts::TAU;
        if !(q_max.is_finite() && q_max >= tau / lx.max(ly)) {
            return Err(Error::InvalidParameter {
                name: "q_max",
                value: q_max,
                expected: "finite and at least the smallest wave number 2π/max(Lx, Ly)",
            });
        }
        let mmax = (q_max * lx / tau).floor() as i32;
        let nmax = (q_max * ly / tau).floor() as i32;
        let width = tau / lx.min(ly);
        let mut raw: Vec<([i32; 2], Vec2, usize)> = Vec::new();
        for n in 0..=nmax {
            for m in -mmax..=mmax {
                if n == 0 && m <= 0 {
                    continue;
                }
                let q = Vec2::new(tau * m as f64 / lx, tau * n as f64 / ly);
                let norm = q.norm();
                if norm <= q_max {
                    let s = ((norm / width) - 0.5).floor().max(0.0) as usize;
                    raw.push(([m, n], q, s));
                }
            }
        }
        // Sort by |q| so shells are contiguous and ascending.
        raw.sort_by(|a, b| a.1.norm().total_cmp(&b.1.norm()));
        let nshell = raw.iter().map(|r| r.2).max().map_or(0, |s| s + 1);
        let mut sum = vec![0.0; nshell];
        let mut count = vec![0usize; nshell];
        for r in &raw {
            sum[r.2] += r.1.norm();
            count[r.2] += 1;
        }
        // Drop empty shells (possible in very elongated boxes) and renumber.
        let mut renumber = vec![u32::MAX; nshell];
        let mut shells = Vec::new();
        for s in 0..nshell {
            if count[s] > 0 {
                renumber[s] = shells.len() as u32;
                shells.push(Shell {
                    q: sum[s] / count[s] as f64,
                    centre: (s + 1) as f64 * width,
                    count: count[s],
                });
            }
        }
        Ok(Self {
            vectors: raw.iter().map(|r| r.1).collect(),
            indices: raw.iter().map(|r| r.0).collect(),
            shell_of: raw.iter().map(|r| renumber[r.2]).collect(),
            shells,
        })
    }

    /// The wave vectors, ascending in `|q|`.
    pub fn vectors(&self) -> &[Vec2] {
        &self.vectors
    }

    /// Integer lattice indices `(m, n)` of each vector.
    pub fn indices(&self) -> &[[i32; 2]] {
        &self.indices
    }

    /// The shell of each vector.
    pub fn shell_of(&self) -> &[u32] {
        &self.shell_of
    }

    /// The shells, ascending in `|q|`.
    pub fn shells(&self) -> &[Shell] {
        &self.shells
    }

    /// The vectors of each shell, as `[q_x, q_y]` (1/length): what a model that depends on the
    /// direction of `q` (a PIV window's transfer function) averages over a shell.
    pub fn vectors_by_shell(&self) -> Vec<Vec<[f64; 2]>> {
        let mut out = vec![Vec::new(); self.shells.len()];
        for (&s, v) in self.shell_of.iter().zip(&self.vectors) {
            out[s as usize].push([v.x, v.y]);
        }
        out
    }

    /// Averages a per-vector quantity over each shell.
    pub fn radial_average(&self, per_vector: &[f64]) -> Vec<f64> {
        let mut sum = vec![0.0; self.shells.len()];
        for (&s, v) in self.shell_of.iter().zip(per_vector) {
            sum[s as usize] += v;
        }
        sum.iter()
            .zip(&self.shells)
            .map(|(s, sh)| s / sh.count as f64)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_box_lattice_by_hand() {
        let b = PeriodicBox::square(10.0).unwrap();
        let d = std::f64::consts::TAU / 10.0;
        let q = QLattice::new(&b, 2.0 * d).unwrap();
        // Half plane with |q| ≤ 2Δ: (1,0), (0,1) at Δ; (±1,1) at √2Δ — all in the shell
        // [0.5Δ, 1.5Δ) — and (2,0), (0,2) at 2Δ in the shell [1.5Δ, 2.5Δ).
        assert_eq!(q.vectors().len(), 6);
        assert_eq!(q.shells().len(), 2);
        assert_eq!((q.shells()[0].count, q.shells()[1].count), (4, 2));
        assert!((q.shells()[0].q - (2.0 + 2.0 * 2f64.sqrt()) * d / 4.0).abs() < 1e-15);
        assert!((q.shells()[1].q - 2.0 * d).abs() < 1e-15);
        assert_eq!((q.shells()[0].centre, q.shells()[1].centre), (d, 2.0 * d));
        let avg = q.radial_average(&[1.0, 3.0, 5.0, 7.0, 10.0, 20.0]);
        assert_eq!(avg, vec![4.0, 15.0]);
        assert!(QLattice::new(&b, 0.1).is_err());
    }

    #[test]
    fn counts_grow_like_the_half_disk_area() {
        let b = PeriodicBox::new(100.0, 80.0).unwrap();
        let q = QLattice::new(&b, std::f64::consts::PI).unwrap();
        // Half disk of radius π over the reciprocal cell (2π)²/(Lx Ly).
        let expected = 0.5 * std::f64::consts::PI.powi(3) * 100.0 * 80.0
            / (4.0 * std::f64::consts::PI.powi(2));
        let n = q.vectors().len() as f64;
        assert!((n / expected - 1.0).abs() < 0.01, "{n} vs {expected}");
    }
}

/// The phase factors `e^{i q·r_j}` of every lattice vector and cell, built without a trig call per
/// `(q, j)` pair: `e^{i q·r} = X_j^m Y_j^n` with `X_j = e^{2πi x_j/Lx}`, `Y_j = e^{2πi y_j/Ly}`, whose
/// powers are tabulated per cell by repeated multiplication (error ~ m·ε).
#[derive(Debug, Clone)]
pub struct Phases {
    mmax: i32,
    // Power-major: entry (power, cell) at `power * cells + cell`, so that a loop over the cells
    // for one vector reads contiguous memory.
    cells: usize,
    x: Vec<[f64; 2]>,
    y: Vec<[f64; 2]>,
}

impl Phases {
    /// Tables for the vectors of `lattice` (of `domain`) and the given positions.
    pub fn new(lattice: &QLattice, domain: &PeriodicBox, positions: &[Vec2]) -> Self {
        let mmax = lattice
            .indices
            .iter()
            .map(|i| i[0].abs())
            .max()
            .unwrap_or(0);
        let nmax = lattice
            .indices
            .iter()
            .map(|i| i[1].abs())
            .max()
            .unwrap_or(0);
        let (wm, wn) = ((2 * mmax + 1) as usize, (nmax + 1) as usize);
        let cells = positions.len();
        let mut x = vec![[0.0; 2]; cells * wm];
        let mut y = vec![[0.0; 2]; cells * wn];
        let tau = std::f64::consts::TAU;
        let mul = |a: [f64; 2], b: [f64; 2]| [a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]];
        for (j, r) in positions.iter().enumerate() {
            let (sx, cx) = (tau * r.x / domain.lx()).sin_cos();
            let (sy, cy) = (tau * r.y / domain.ly()).sin_cos();
            let c = mmax as usize;
            let mut p = [1.0, 0.0];
            x[c * cells + j] = p;
            for m in 1..=c {
                p = mul(p, [cx, sx]);
                x[(c + m) * cells + j] = p;
                x[(c - m) * cells + j] = [p[0], -p[1]];
            }
            let mut p = [1.0, 0.0];
            y[j] = p;
            for n in 1..wn {
                p = mul(p, [cy, sy]);
                y[n * cells + j] = p;
            }
        }
        Self { mmax, cells, x, y }
    }

    /// `(cos q·r_j, sin q·r_j)` for the vector with lattice indices `[m, n]`.
    #[inline]
    pub fn get(&self, j: usize, [m, n]: [i32; 2]) -> (f64, f64) {
        let a = self.x[(m + self.mmax) as usize * self.cells + j];
        let b = self.y[n as usize * self.cells + j];
        (a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0])
    }
}

#[cfg(test)]
mod phase_tests {
    use super::*;

    #[test]
    fn recurrence_matches_direct_trig() {
        let b = PeriodicBox::new(30.0, 20.0).unwrap();
        let q = QLattice::new(&b, std::f64::consts::PI).unwrap();
        let pos = [
            Vec2::new(1.234, 17.9),
            Vec2::new(29.99, 0.01),
            Vec2::new(-3.0, 45.5),
        ];
        let ph = Phases::new(&q, &b, &pos);
        for (k, v) in q.vectors().iter().enumerate() {
            for (j, r) in pos.iter().enumerate() {
                let (c, s) = ph.get(j, q.indices()[k]);
                let (s0, c0) = v.dot(r).sin_cos();
                assert!((c - c0).abs() < 1e-12 && (s - s0).abs() < 1e-12);
            }
        }
    }
}
