//! The wave vectors `F_s` is averaged over (an isotropic fan, or a shell of a periodic box's
//! lattice) and the structural relaxation time read off `F_s`.

use swirl_geometry::{PeriodicBox, Vec2};

use super::TimeCorrelation;
use crate::Error;

/// `n` wave vectors of modulus `q` at equally spaced angles in `[0, π)` (F_s is even in q), for
/// systems without a periodic box.
pub fn isotropic_wave_vectors(q: f64, n: usize) -> Vec<Vec2> {
    (0..n)
        .map(|a| {
            let th = std::f64::consts::PI * a as f64 / n as f64;
            Vec2::new(q * th.cos(), q * th.sin())
        })
        .collect()
}

/// The wave vectors of one shell of a periodic box's lattice, for `F_s`.
#[derive(Debug, Clone, PartialEq)]
pub struct WaveShell {
    /// The shell's centre `q` (1/length).
    pub q: f64,
    /// Its width: vectors with `q − w/2 ≤ |q| < q + w/2`.
    pub width: f64,
    /// Lattice vectors of the half plane in the shell.
    pub in_shell: usize,
    /// The vectors used: all of the shell's, or `max_vectors` of them evenly spaced in angle.
    pub vectors: Vec<Vec2>,
    /// Mean `|q|` of the vectors used.
    pub mean: f64,
}

/// The lattice vectors of `domain` (half plane, `F_s` being even in q) with
/// `q − width/2 ≤ |q| < q + width/2`, thinned to at most `max_vectors` evenly spaced in angle
/// (neighbouring directions give nearly the same `F_s`, and each vector costs one transform per
/// cell). An empty shell is an error: widen it.
pub fn wave_shell(
    domain: &PeriodicBox,
    q: f64,
    width: f64,
    max_vectors: usize,
) -> Result<WaveShell, Error> {
    if !(width.is_finite() && width > 0.0) || max_vectors == 0 {
        return Err(Error::InvalidParameter {
            name: "shell width",
            value: width,
            expected: "finite and positive, with at least one vector allowed",
        });
    }
    let mut found = shell_vectors(domain, q, width)?;
    if found.is_empty() {
        return Err(Error::InvalidParameter {
            name: "shell width",
            value: width,
            expected: "wide enough to hold a lattice vector (at least 2π/L)",
        });
    }
    // By angle, then |q| (collinear vectors in a wide shell).
    found.sort_by(|a, b| {
        let by_angle = a.y.atan2(a.x).total_cmp(&b.y.atan2(b.x));
        by_angle.then(a.norm().total_cmp(&b.norm()))
    });
    let n = found.len();
    let keep = max_vectors.min(n);
    let vectors: Vec<Vec2> = (0..keep).map(|k| found[k * n / keep]).collect();
    let mean = vectors.iter().map(|v| v.norm()).sum::<f64>() / keep as f64;
    Ok(WaveShell {
        q,
        width,
        in_shell: n,
        vectors,
        mean,
    })
}

/// Most lattice vectors a shell may hold (a wide shell at large q in a big box would otherwise
/// ask for billions).
const MOST_SHELL_VECTORS: f64 = 1e7;

/// The half-plane lattice vectors `2π(m/Lx, n/Ly)` with `q − w/2 ≤ |q| < q + w/2`, row by row
/// over the annulus only (cost ∝ its vectors, not the disk's).
fn shell_vectors(domain: &PeriodicBox, q: f64, width: f64) -> Result<Vec<Vec2>, Error> {
    if !(q.is_finite() && q > 0.0) {
        return Err(Error::InvalidParameter {
            name: "shell wave number q",
            value: q,
            expected: "finite and positive",
        });
    }
    let tau = std::f64::consts::TAU;
    let (lx, ly) = (domain.lx(), domain.ly());
    let (lo, hi) = (q - 0.5 * width, q + 0.5 * width);
    let inner = lo.max(0.0);
    let estimate = 0.5 * std::f64::consts::PI * (hi * hi - inner * inner) * lx * ly / (tau * tau);
    if estimate > MOST_SHELL_VECTORS {
        return Err(Error::InvalidParameter {
            name: "shell width",
            value: width,
            expected: "narrow enough that the shell holds at most 1e7 lattice vectors",
        });
    }
    let mut found = Vec::new();
    for n in 0..=(hi * ly / tau).floor() as i64 {
        let ky = tau * n as f64 / ly;
        // |kx| between these, with a step's margin for rounding; the exact test follows.
        let near = ((inner * inner - ky * ky).max(0.0).sqrt() * lx / tau).floor() as i64 - 1;
        let far = ((hi * hi - ky * ky).max(0.0).sqrt() * lx / tau).ceil() as i64 + 1;
        for m in (-far..=-near.max(0)).chain(near.max(0)..=far) {
            if n == 0 && m <= 0 {
                continue;
            }
            let k = Vec2::new(tau * m as f64 / lx, ky);
            if k.norm() >= lo && k.norm() < hi {
                found.push(k);
            }
        }
    }
    // m = 0 sits in both ranges when near ≤ 0: keep one.
    found.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    found.dedup();
    Ok(found)
}

/// The structural relaxation time from `F_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Relaxation {
    /// `τ_α`: the first lag time at which `F_s < 0.5`.
    Reached(f64),
    /// `F_s` never fell below 0.5: `τ_α ≥` this (the longest lag computed).
    AtLeast(f64),
}

/// `τ_α` = first lag with `F_s < 0.5`, or "≥ the longest lag" if it is never reached.
pub fn relaxation_time(fs: &TimeCorrelation) -> Relaxation {
    match fs.value.iter().position(|&f| f < 0.5) {
        Some(l) => Relaxation::Reached(fs.lag[l]),
        None => Relaxation::AtLeast(*fs.lag.last().unwrap_or(&0.0)),
    }
}
