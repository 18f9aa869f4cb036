//! Scalars for code written once and evaluated two ways: in `f64` for energies and forces, and in
//! forward-mode dual numbers `a + a'ε` (ε² = 0) to differentiate those forces exactly — the
//! Hessian of the Voronoi model is the derivative of its analytic forces, column by column.

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// The arithmetic the generic kernels need.
pub(crate) trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
{
    /// A constant.
    fn c(x: f64) -> Self;
    /// The value (the real part of a dual number).
    fn value(self) -> f64;
    /// Square root (derivative taken as 0 at 0, where callers never differentiate).
    fn sqrt(self) -> Self;
    /// `atan2(self, x)`.
    fn atan2(self, x: Self) -> Self;
}

impl Real for f64 {
    #[inline]
    fn c(x: f64) -> Self {
        x
    }
    #[inline]
    fn value(self) -> f64 {
        self
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
}

/// A dual number `v + d·ε`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Dual {
    pub v: f64,
    pub d: f64,
}

impl Dual {
    pub fn new(v: f64, d: f64) -> Self {
        Self { v, d }
    }
}

impl Add for Dual {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self::new(self.v + o.v, self.d + o.d)
    }
}
impl Sub for Dual {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self::new(self.v - o.v, self.d - o.d)
    }
}
impl Mul for Dual {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        Self::new(self.v * o.v, self.d * o.v + self.v * o.d)
    }
}
impl Div for Dual {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        let q = self.v / o.v;
        Self::new(q, (self.d - q * o.d) / o.v)
    }
}
impl Neg for Dual {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self::new(-self.v, -self.d)
    }
}
impl AddAssign for Dual {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl SubAssign for Dual {
    #[inline]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}

impl Real for Dual {
    #[inline]
    fn c(x: f64) -> Self {
        Self::new(x, 0.0)
    }
    #[inline]
    fn value(self) -> f64 {
        self.v
    }
    #[inline]
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        Self::new(s, if s > 0.0 { 0.5 * self.d / s } else { 0.0 })
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        let r2 = x.v * x.v + self.v * self.v;
        Self::new(self.v.atan2(x.v), (x.v * self.d - self.v * x.d) / r2)
    }
}

/// A 2-vector of [`Real`]s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct V2<T> {
    pub x: T,
    pub y: T,
}

impl<T: Real> V2<T> {
    #[inline]
    pub fn new(x: T, y: T) -> Self {
        Self { x, y }
    }
    #[inline]
    pub fn zero() -> Self {
        Self::new(T::c(0.0), T::c(0.0))
    }
    #[inline]
    pub fn from_f64(p: crate::Vec2) -> Self {
        Self::new(T::c(p.x), T::c(p.y))
    }
    #[inline]
    pub fn dot(self, o: Self) -> T {
        self.x * o.x + self.y * o.y
    }
    #[inline]
    pub fn cross(self, o: Self) -> T {
        self.x * o.y - self.y * o.x
    }
    #[inline]
    pub fn scale(self, s: T) -> Self {
        Self::new(self.x * s, self.y * s)
    }
    #[inline]
    pub fn norm(self) -> T {
        self.dot(self).sqrt()
    }
}

impl<T: Real> Add for V2<T> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y)
    }
}
impl<T: Real> Sub for V2<T> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y)
    }
}
impl<T: Real> AddAssign for V2<T> {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        self.x += o.x;
        self.y += o.y;
    }
}
impl<T: Real> SubAssign for V2<T> {
    #[inline]
    fn sub_assign(&mut self, o: Self) {
        self.x -= o.x;
        self.y -= o.y;
    }
}

/// A 2×2 matrix `[[xx, xy], [yx, yy]]` of [`Real`]s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct M2<T> {
    pub xx: T,
    pub xy: T,
    pub yx: T,
    pub yy: T,
}

impl<T: Real> M2<T> {
    /// `Mᵀ v`.
    #[inline]
    pub fn t_mul(self, v: V2<T>) -> V2<T> {
        V2::new(self.xx * v.x + self.yx * v.y, self.xy * v.x + self.yy * v.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dual_derivatives_match_calculus() {
        // f(x) = atan2(x², 1 + x) / sqrt(x) at x = 0.7, f' by hand.
        let x = Dual::new(0.7, 1.0);
        let f = (x * x).atan2(Dual::c(1.0) + x) / x.sqrt();
        let (a, b) = (0.49_f64, 1.7_f64);
        let g = a.atan2(b);
        let dg = (b * 1.4 - a * 1.0) / (a * a + b * b);
        let s = 0.7_f64.sqrt();
        let expected = (dg * s - g * 0.5 / s) / 0.7;
        assert!((f.v - g / s).abs() < 1e-15);
        assert!((f.d - expected).abs() < 1e-14, "{} vs {expected}", f.d);
    }
}
