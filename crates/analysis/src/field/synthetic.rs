//! Gaussian random velocity fields with prescribed longitudinal and transverse spectra.

use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use rustfft::num_complex::Complex64;
use swirl_geometry::Vec2;

use super::{Fft2, VelocityField};
use crate::Error;

/// A Gaussian random velocity field on a periodic `nx × ny` grid of spacing `(dx, dy)` whose
/// longitudinal and transverse parts have the prescribed spectra: with `v(q) = a_L q̂ + a_T q̂⊥`,
/// `⟨|a_L(q)|²⟩ = g_long(|q|)` and `⟨|a_T(q)|²⟩ = g_trans(|q|)`, so `G(q) = g_long + g_trans`
/// (the `N^{-1/2}` convention of physics §4; velocity² units). The `q = 0` mode is zero (no
/// mean flow), and so are the Nyquist lines `m = nx/2`, `n = ny/2` of an even grid (each is its
/// own mirror image, so it has no consistent direction `q̂`). Its exact correlation is
/// `C_vv(Δ) = N⁻¹ Σ_q G(q) cos(q·Δ)` over the other modes. Seeded with
/// `rand_pcg`: the same seed gives the same field.
pub fn synthetic_field(
    nx: usize,
    ny: usize,
    spacing: [f64; 2],
    g_long: impl Fn(f64) -> f64,
    g_trans: impl Fn(f64) -> f64,
    seed: u64,
) -> Result<VelocityField, Error> {
    // Validates the grid (with a placeholder field).
    VelocityField::new(nx, ny, spacing, Vec2::zeros(), vec![Vec2::zeros(); nx * ny])?;
    let mut rng = Pcg64::seed_from_u64(seed);
    let n = nx * ny;
    let mut wx: Vec<Complex64> = (0..n)
        .map(|_| Complex64::new(StandardNormal.sample(&mut rng), 0.0))
        .collect();
    let mut wy: Vec<Complex64> = (0..n)
        .map(|_| Complex64::new(StandardNormal.sample(&mut rng), 0.0))
        .collect();
    let mut fft = Fft2::new(nx, ny);
    fft.run(&mut wx, false);
    fft.run(&mut wy, false);
    let tau = std::f64::consts::TAU;
    let (lx, ly) = (nx as f64 * spacing[0], ny as f64 * spacing[1]);
    for iy in 0..ny {
        for ix in 0..nx {
            let k = iy * nx + ix;
            // Signed indices, so that q(−k) = −q(k); the Nyquist bin maps to itself.
            let m = if 2 * ix > nx {
                ix as f64 - nx as f64
            } else {
                ix as f64
            };
            let nn = if 2 * iy > ny {
                iy as f64 - ny as f64
            } else {
                iy as f64
            };
            let q = Vec2::new(tau * m / lx, tau * nn / ly);
            let qn = q.norm();
            // The Nyquist lines of an even grid are their own mirror images: no consistent q̂.
            let nyquist =
                (nx.is_multiple_of(2) && 2 * ix == nx) || (ny.is_multiple_of(2) && 2 * iy == ny);
            if qn == 0.0 || nyquist {
                wx[k] = Complex64::new(0.0, 0.0);
                wy[k] = Complex64::new(0.0, 0.0);
                continue;
            }
            let (gl, gt) = (g_long(qn), g_trans(qn));
            if !(gl.is_finite() && gl >= 0.0 && gt.is_finite() && gt >= 0.0) {
                return Err(Error::InvalidParameter {
                    name: "prescribed spectrum",
                    value: if gl.is_finite() && gl >= 0.0 { gt } else { gl },
                    expected: "finite and ≥ 0 at every grid wave number",
                });
            }
            let u = q / qn;
            // White noise has ⟨|w(q)|²⟩ = N per component in the unnormalised FFT.
            let a_l = (wx[k] * u.x + wy[k] * u.y) * gl.sqrt();
            let a_t = (-wx[k] * u.y + wy[k] * u.x) * gt.sqrt();
            wx[k] = a_l * u.x - a_t * u.y;
            wy[k] = a_l * u.y + a_t * u.x;
        }
    }
    fft.run(&mut wx, true);
    fft.run(&mut wy, true);
    // v_k = N^{-1} Σ_q e^{iq·r} ṽ(q) with ⟨|ṽ|²⟩ = N G: then ⟨|N^{-1/2} Σ_k e^{−iq·r} v_k|²⟩ = G.
    let inv = 1.0 / n as f64;
    let velocity = wx
        .iter()
        .zip(&wy)
        .map(|(x, y)| Vec2::new(x.re * inv, y.re * inv))
        .collect();
    VelocityField::new(nx, ny, spacing, Vec2::zeros(), velocity)
}
