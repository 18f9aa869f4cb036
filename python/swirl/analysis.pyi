from typing import Tuple

import numpy as np
import numpy.typing as npt

class VelocityStructure:
    """G(q) = ⟨|v(q)|²⟩, v(q) = N^{-1/2} Σ_j e^{iq·r_j} v_j, over the box's q-lattice shells."""

    def __init__(self, q_max: float, blocks: int = 10) -> None: ...
    def compute(
        self,
        box: Tuple[float, float],
        positions: npt.ArrayLike,
        velocities: npt.ArrayLike,
        reset: bool = True,
    ) -> "VelocityStructure": ...
    @property
    def frames(self) -> int: ...
    @property
    def q(self) -> npt.NDArray[np.float64]: ...
    @property
    def shell_centre(self) -> npt.NDArray[np.float64]: ...
    @property
    def vectors(self) -> npt.NDArray[np.uint64]: ...
    @property
    def G(self) -> npt.NDArray[np.float64]: ...
    @property
    def standard_error(self) -> npt.NDArray[np.float64]: ...
