//! The open sheet's ring terms: the soft repulsion between particles and the bending of the
//! boundary chain, generic over the number type (values, or dual numbers for the Hessian).

use crate::dual::{Real, V2};

/// Soft repulsion `(k/2)(a − r)²` for `r < a`: energy and the force on the first particle.
#[inline]
pub(super) fn repulsion<T: Real>(pi: V2<T>, pj: V2<T>, k: f64, a: f64) -> (T, V2<T>) {
    let d = pj - pi;
    let r = d.norm();
    let rv = r.value();
    if rv >= a || rv == 0.0 {
        return (T::c(0.0), V2::zero());
    }
    let overlap = T::c(a) - r;
    // F_i = −k·overlap·d/r.
    (
        T::c(0.5 * k) * overlap * overlap,
        d.scale(-(T::c(k) * overlap) / r),
    )
}

/// Bending `(κ/2)ψ²` at `b` between `a` and `c`, `ψ = atan2(e₁×e₂, e₁·e₂)` with `e₁ = b − a`,
/// `e₂ = c − b`: energy and forces on `(a, b, c)`.
#[inline]
pub(super) fn bending<T: Real>(a: V2<T>, b: V2<T>, c: V2<T>, kappa: f64) -> (T, [V2<T>; 3]) {
    let e1 = b - a;
    let e2 = c - b;
    let s = e1.cross(e2);
    let d = e1.dot(e2);
    let psi = s.atan2(d);
    let w = s * s + d * d;
    if w.value() == 0.0 {
        return (T::c(0.0), [V2::zero(); 3]);
    }
    // ∂ψ = (d ∂s − s ∂d)/(s² + d²); ∂s/∂e₁ = (e₂y, −e₂x), ∂d/∂e₁ = e₂; ∂s/∂e₂ = (−e₁y, e₁x),
    // ∂d/∂e₂ = e₁.
    let g1 = (V2::new(e2.y, -e2.x).scale(d) - e2.scale(s)).scale(T::c(1.0) / w);
    let g2 = (V2::new(-e1.y, e1.x).scale(d) - e1.scale(s)).scale(T::c(1.0) / w);
    let f = T::c(-kappa) * psi;
    // ∂ψ/∂a = −g₁, ∂ψ/∂b = g₁ − g₂, ∂ψ/∂c = g₂; F = −κψ ∂ψ/∂r.
    (
        T::c(0.5 * kappa) * psi * psi,
        [g1.scale(-f), (g1 - g2).scale(f), g2.scale(f)],
    )
}
