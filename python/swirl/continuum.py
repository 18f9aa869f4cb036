"""The continuum theory of active elasticity (physics §5), vectorised over numpy arrays.

``Elastic(friction=ζ, speed=v0, persistence_time=τ, bulk_modulus=B, shear_modulus=μ,
cell_size=a, cutoff="paper")`` is the solid; its methods take wave numbers, distances or lags
as numbers, sequences or arrays of any shape, and return float64 arrays of that shape:

* ``velocity_structure(q)``: ``G(q) = (v0²/2) [1/(1 + ξ_L² q²) + 1/(1 + ξ_T² q²)]``
  (length²/time²), ``ξ_T² = μτ/ζ``, ``ξ_L² = (B + μ)τ/ζ``;
* ``mean_square_velocity()``: ``⟨|v|²⟩ = (v0² a²/8π) Σ ξ⁻² ln(1 + ξ² q_m²)``;
* ``velocity_correlation(r)``: ``C_vv(r) = (a² v0²/4π) Σ K0(r/ξ)/ξ²`` for ``r ≳ a``;
* ``velocity_autocorrelation(t)`` and its quadrature error ``velocity_autocorrelation_error(t)``.

The cut-off ``q_m`` is ``"paper"`` (``2π/a``), ``"mode_count"`` (``2√π/a``) or a number.
"""

import numpy as np

from . import _swirl

__all__ = ["Elastic"]


def _f64(x):
    # float64 in numpy's own layout: no copy when x already is one (strided views included).
    return np.asarray(x, dtype=np.float64)


class Elastic:
    """A continuum active elastic solid (physics §5); see the module's docstring."""

    __slots__ = ("_inner",)

    def __init__(self, *, friction, speed, persistence_time, bulk_modulus, shear_modulus,
                 cell_size, cutoff="paper"):
        self._inner = _swirl.Elastic(
            friction=float(friction), speed=float(speed),
            persistence_time=float(persistence_time), bulk_modulus=float(bulk_modulus),
            shear_modulus=float(shear_modulus), cell_size=float(cell_size), cutoff=cutoff)

    @property
    def xi_transverse(self):
        """ξ_T = √(μτ/ζ) (length)."""
        return self._inner.xi_transverse

    @property
    def xi_longitudinal(self):
        """ξ_L = √((B + μ)τ/ζ) (length)."""
        return self._inner.xi_longitudinal

    @property
    def q_max(self):
        """The cut-off q_m (1/length)."""
        return self._inner.q_max

    def velocity_structure(self, q):
        """G(q) = (v0²/2)[1/(1 + ξ_L²q²) + 1/(1 + ξ_T²q²)] (length²/time²), q ≥ 0 (1/length)."""
        return self._inner.velocity_structure(_f64(q))

    def mean_square_velocity(self):
        """⟨|v|²⟩ = (v0²a²/8π)[ξ_L⁻² ln(1 + ξ_L²q_m²) + ξ_T⁻² ln(1 + ξ_T²q_m²)] (length²/time²)."""
        return self._inner.mean_square_velocity()

    def velocity_correlation(self, r):
        """C_vv(r) = (a²v0²/4π)[K0(r/ξ_L)/ξ_L² + K0(r/ξ_T)/ξ_T²] (length²/time²), r > 0."""
        return self._inner.velocity_correlation(_f64(r))

    def velocity_autocorrelation(self, t):
        """⟨v(t)·v(0)⟩ (length²/time²) at lags t ≥ 0 (time), by adaptive quadrature."""
        return self._inner.velocity_autocorrelation(_f64(t))

    def velocity_autocorrelation_error(self, t):
        """The quadrature's absolute error estimate of velocity_autocorrelation at each lag."""
        return self._inner.velocity_autocorrelation_error(_f64(t))

    def __repr__(self):
        return repr(self._inner)
