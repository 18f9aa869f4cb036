from typing import Dict, Optional, Tuple

import numpy as np
import numpy.typing as npt

class _Minimum:
    """A configuration at its minimum, its modes and moduli."""

    @property
    def positions(self) -> npt.NDArray[np.float64]: ...
    def hessian(self) -> npt.NDArray[np.float64]: ...
    def structure(
        self,
        q_max: float,
        drive: Tuple[float, float, float],
        chain: str = "continuous",
        dt: Optional[float] = None,
        solver: str = "auto",
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def mean_square_velocity(
        self,
        drive: Tuple[float, float, float],
        chain: str = "continuous",
        dt: Optional[float] = None,
        solver: str = "auto",
    ) -> float: ...
    def moduli(
        self, q_fit: float = 1.5, origin_shells: Optional[int] = None
    ) -> Dict[str, Dict[str, float]]: ...

class SoftDisks(_Minimum):
    """A soft-disk packing at its minimum, its modes and moduli."""

    def __init__(
        self,
        box: Tuple[float, float],
        positions: npt.ArrayLike,
        radii: npt.ArrayLike,
        stiffness: float = 1.0,
        relax: bool = True,
        tolerance: float = 1e-12,
    ) -> None: ...

class Spv(_Minimum):
    """A periodic SPV sheet at its minimum, its tiles, modes and moduli."""

    def __init__(
        self,
        box: Tuple[float, float],
        positions: npt.ArrayLike,
        target_areas: npt.ArrayLike,
        shape_index: float = 3.6,
        area_stiffness: float = 1.0,
        perimeter_stiffness: float = 1.0,
        relax: bool = True,
        tolerance: float = 1e-12,
    ) -> None: ...
    def energy(self, positions: Optional[npt.ArrayLike] = None) -> float: ...
    def forces(self, positions: Optional[npt.ArrayLike] = None) -> npt.NDArray[np.float64]: ...
    def areas_perimeters(self) -> npt.NDArray[np.float64]: ...
