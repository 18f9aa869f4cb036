"""Observables of particle trajectories as compute objects, freud's way: configure once, call
``compute(box, positions, velocities, reset=...)`` per frame, read the results as numpy arrays.

* ``VelocityStructure(q_max, blocks=10)``: ``G(q) = ⟨|v(q)|²⟩`` with
  ``v(q) = N^{-1/2} Σ_j e^{iq·r_j} v_j`` (length²/time²) over the shells of the periodic box's
  q-lattice ``q = 2π(m/Lx, n/Ly)``, ``0 < |q| ≤ q_max`` (one of each ``±q`` pair; shells of width
  ``Δ = 2π/min(Lx, Ly)``, shell ``s`` holding ``(s + ½)Δ ≤ |q| < (s + 3/2)Δ``), averaged over
  frames, with standard errors from ``blocks`` blocks of consecutive frames
  (``min(blocks, frames)``; NaN with one frame). Results: ``q`` (mean ``|q|`` of each shell),
  ``shell_centre``, ``vectors``, ``G``, ``standard_error``, ``frames``.
"""

import numpy as np

from . import _swirl

__all__ = ["VelocityStructure"]


def _rows(x):
    # float64 (N, 2) in numpy's own layout: no copy when x already is one.
    return np.asarray(x, dtype=np.float64)


class VelocityStructure:
    """The velocity structure factor G(q) over frames; see the module's docstring."""

    __slots__ = ("_inner",)

    def __init__(self, q_max, blocks=10):
        self._inner = _swirl.VelocityStructure(float(q_max), int(blocks))

    def compute(self, box, positions, velocities, reset=True):
        """Adds one frame: box = (Lx, Ly) (length), positions and velocities of shape (N, 2).
        reset=True (the default) starts the average over. Returns self."""
        lx, ly = (float(s) for s in box)
        self._inner.compute((lx, ly), _rows(positions), _rows(velocities), bool(reset))
        return self

    @property
    def frames(self):
        """Frames averaged so far."""
        return self._inner.frames

    @property
    def q(self):
        """Mean |q| of each shell's vectors (1/length)."""
        return self._inner.q

    @property
    def shell_centre(self):
        """Each shell's centre (s + 1)·2π/min(Lx, Ly) (1/length)."""
        return self._inner.shell_centre

    @property
    def vectors(self):
        """Lattice vectors (of the half plane) in each shell."""
        return self._inner.vectors

    @property
    def G(self):
        """G(q) per shell (length²/time²)."""
        return self._inner.G

    @property
    def standard_error(self):
        """Standard errors of G from blocks of consecutive frames (NaN with one frame)."""
        return self._inner.standard_error
