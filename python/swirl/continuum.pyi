from typing import Literal, Union

import numpy as np
import numpy.typing as npt

class Elastic:
    """A continuum active elastic solid (physics §5)."""

    def __init__(
        self,
        *,
        friction: float,
        speed: float,
        persistence_time: float,
        bulk_modulus: float,
        shear_modulus: float,
        cell_size: float,
        cutoff: Union[Literal["paper", "mode_count"], float, None] = None,
    ) -> None: ...
    @property
    def xi_transverse(self) -> float:
        """ξ_T = √(μτ/ζ) (length)."""
    @property
    def xi_longitudinal(self) -> float:
        """ξ_L = √((B + μ)τ/ζ) (length)."""
    @property
    def q_max(self) -> float:
        """The cut-off q_m (1/length)."""
    def velocity_structure(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """G(q) = (v0²/2)[1/(1 + ξ_L²q²) + 1/(1 + ξ_T²q²)] (length²/time²), q ≥ 0."""
    def mean_square_velocity(self) -> float:
        """⟨|v|²⟩ = (v0²a²/8π)[ξ_L⁻² ln(1 + ξ_L²q_m²) + ξ_T⁻² ln(1 + ξ_T²q_m²)]."""
    def velocity_correlation(self, r: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """C_vv(r) = (a²v0²/4π)[K0(r/ξ_L)/ξ_L² + K0(r/ξ_T)/ξ_T²] (length²/time²), r > 0."""
    def velocity_autocorrelation(self, t: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """⟨v(t)·v(0)⟩ (length²/time²) at lags t ≥ 0 (time)."""
    def velocity_autocorrelation_error(self, t: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """The quadrature's absolute error estimate of velocity_autocorrelation."""
