//! Bessel functions from `pxfm` (correctly rounded to ≤ 1e-16 relative from 1e-8 to 700, with
//! correct underflow): thin wrappers so the rest of the crate names them by their physics.

/// Modified Bessel function of the second kind `K0(x)`, `x > 0` (diverges as `−ln x` at 0,
/// underflows to 0 beyond `x ≈ 745`).
#[inline]
pub fn k0(x: f64) -> f64 {
    pxfm::f_k0(x)
}

/// Scaled `e^x K0(x)`, `x > 0`: finite where `K0` underflows.
#[inline]
pub fn k0_scaled(x: f64) -> f64 {
    pxfm::f_k0e(x)
}

/// `K1(x)`, `x > 0`.
#[inline]
pub fn k1(x: f64) -> f64 {
    pxfm::f_k1(x)
}

/// Scaled `e^x K1(x)`, `x > 0`.
#[inline]
pub fn k1_scaled(x: f64) -> f64 {
    pxfm::f_k1e(x)
}

/// Bessel function of the first kind `J0(x)`.
#[inline]
pub fn j0(x: f64) -> f64 {
    pxfm::f_j0(x)
}
