"""Observables of particle trajectories as compute objects, freud's way: configure once, call
``compute(box, positions, velocities, reset=...)`` per frame, read the results as numpy arrays.

* ``VelocityStructure(q_max, blocks=10)``: ``G(q) = ⟨|v(q)|²⟩`` with
  ``v(q) = N^{-1/2} Σ_j e^{iq·r_j} v_j`` (length²/time²) over the shells of the periodic box's
  q-lattice ``q = 2π(m/Lx, n/Ly)``, ``0 < |q| ≤ q_max`` (one of each ``±q`` pair; shells of width
  ``Δ = 2π/min(Lx, Ly)``, shell ``s`` holding ``(s + ½)Δ ≤ |q| < (s + 3/2)Δ``), averaged over
  frames, with standard errors from ``blocks`` blocks of consecutive frames
  (``min(blocks, frames)``; NaN with one frame). Results: ``q`` (mean ``|q|`` of each shell),
  ``shell_centre``, ``vectors``, ``G``, ``standard_error``, ``frames``.
* ``VelocityCorrelation(r_max, bin_width, blocks=10)``: ``C_vv(r) = ⟨v_i·v_j⟩`` over pairs
  ``i ≠ j`` at minimum-image separation ``r`` (length²/time²) in bins of ``bin_width`` up to
  ``r_max`` (at most half the box), by blocks of ``⌊T/B⌋`` consecutive frames (the last
  ``T mod B`` left out), ``B = min(blocks, frames)``. Results: ``r``, ``C``, ``standard_error``,
  ``normalised`` (each frame over its own ``⟨|v|²⟩``), ``normalised_standard_error``, ``pairs``.
* ``SpeedDistribution(bins=40, s_max=4.0)``: the density of ``s = |v|/√⟨|v|²⟩`` over
  ``[0, s_max)``; ``compute(velocities, reset=True)``. Results: ``s``, ``density``, ``beyond``
  (the fraction with ``s ≥ s_max``), ``samples``.

The time correlations follow cells by index; ``compute`` takes one frame ``(N, 2)`` or a whole
trajectory ``(T, N, 2)``, frames ``dt`` apart (time), lags ``0 … max_lag`` frames, standard
errors from ``blocks`` blocks of consecutive time origins (swirl's block errors, each block
weighted by its share of the pairs):

* ``VelocityAutocorrelation(max_lag, dt=1.0, blocks=10)``: ``⟨v_i(t0 + t)·v_i(t0)⟩``
  (length²/time²) over cells and every origin; ``compute(velocities)``. Results: ``lag``,
  ``C``, ``standard_error``, ``normalised``.
* ``MeanSquareDisplacement(max_lag, dt=1.0, box=None, blocks=10, keep_drift=False)``:
  ``⟨|Δr(t)|²⟩`` (length²); positions may be folded into ``box = (Lx, Ly)`` (each step the
  minimum image), the centre-of-mass drift removed unless ``keep_drift``;
  ``compute(positions)``. Results: ``lag``, ``msd``, ``standard_error``.
* ``SelfIntermediateScattering(q, max_lag, dt=1.0, box=None, blocks=10, keep_drift=False)``:
  ``F_s(q, t) = ⟨N⁻¹ Σ_j cos(q·Δr_j(t))⟩`` over the lattice shell ``|q| ± π/min(Lx, Ly)`` of
  ``box`` (or 32 directions in ``[0, π)`` in the open plane), at most 32 vectors evenly spaced
  in angle. Results: ``lag``, ``F_s``, ``standard_error``, ``wave_vectors``, ``tau_alpha``
  (the first lag with ``F_s < 0.5``) and ``tau_alpha_reached`` (false: ``τ_α ≥`` the longest
  lag).

Every array result is a read-only numpy array.
"""

import numpy as np

from . import _swirl

__all__ = [
    "MeanSquareDisplacement",
    "SelfIntermediateScattering",
    "SpeedDistribution",
    "VelocityAutocorrelation",
    "VelocityCorrelation",
    "VelocityStructure",
]


def _rows(x):
    # float64 (N, 2) in numpy's own layout: no copy when x already is one.
    return np.asarray(x, dtype=np.float64)


def _ro(a):
    # Results are read-only, as freud's: a view of the fresh array with writes refused.
    a.flags.writeable = False
    return a


def _result(name, doc):
    # A read-only property forwarding to the extension's result `name`.
    return property(lambda self: _ro(getattr(self._inner, name)), doc=doc)


def _scalar(name, doc):
    return property(lambda self: getattr(self._inner, name), doc=doc)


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
        return _ro(self._inner.q)

    @property
    def shell_centre(self):
        """Each shell's centre (s + 1)·2π/min(Lx, Ly) (1/length)."""
        return _ro(self._inner.shell_centre)

    @property
    def vectors(self):
        """Lattice vectors (of the half plane) in each shell."""
        return _ro(self._inner.vectors)

    @property
    def G(self):
        """G(q) per shell (length²/time²)."""
        return _ro(self._inner.G)

    @property
    def standard_error(self):
        """Standard errors of G from blocks of consecutive frames (NaN with one frame)."""
        return _ro(self._inner.standard_error)


class VelocityCorrelation:
    """C_vv(r) over frames; see the module's docstring."""

    __slots__ = ("_inner",)

    def __init__(self, r_max, bin_width, blocks=10):
        self._inner = _swirl.VelocityCorrelation(float(r_max), float(bin_width), int(blocks))

    def compute(self, box, positions, velocities, reset=True):
        """Adds one frame: box = (Lx, Ly) (length), positions and velocities of shape (N, 2).
        reset=True (the default) starts over. Returns self."""
        lx, ly = (float(s) for s in box)
        self._inner.compute((lx, ly), _rows(positions), _rows(velocities), bool(reset))
        return self

    frames = _scalar("frames", "Frames accumulated.")
    r = _result("r", "Bin centres (k + ½)·bin_width (length).")
    C = _result("C", "C_vv(r) per bin (length²/time²; NaN in a bin without pairs).")
    standard_error = _result("standard_error", "Block standard errors of C (NaN with one block).")
    normalised = _result("normalised", "C_vv(r)/⟨|v|²⟩, each frame by its own ⟨|v|²⟩.")
    normalised_standard_error = _result("normalised_standard_error", "Block standard errors of normalised.")
    pairs = _result("pairs", "Unordered pairs i < j counted per bin over the frames used.")


class SpeedDistribution:
    """The distribution of s = |v|/√⟨|v|²⟩; see the module's docstring."""

    __slots__ = ("_inner",)

    def __init__(self, bins=40, s_max=4.0):
        self._inner = _swirl.SpeedDistribution(int(bins), float(s_max))

    def compute(self, velocities, reset=True):
        """Adds one frame of velocities (N, 2). reset=True starts over. Returns self."""
        self._inner.compute(_rows(velocities), bool(reset))
        return self

    s = _result("s", "Bin centres of s (dimensionless).")
    density = _result("density", "Probability density p(s) per bin.")
    beyond = _scalar("beyond", "Fraction of samples with s ≥ s_max.")
    samples = _scalar("samples", "Velocities counted.")


class _TimeCorrelation:
    __slots__ = ("_inner",)

    def compute(self, frames, reset=True):
        """Adds one frame (N, 2) or a trajectory (T, N, 2), in time order. reset=True (the
        default) starts over. Returns self."""
        self._inner.compute(_rows(frames), bool(reset))
        return self

    frames = _scalar("frames", "Frames accumulated.")
    lag = _result("lag", "Lag times l·dt (time).")
    standard_error = _result("standard_error", "Standard errors from blocks of time origins.")


class VelocityAutocorrelation(_TimeCorrelation):
    """⟨v_i(t0 + t)·v_i(t0)⟩ over cells and origins; see the module's docstring."""

    __slots__ = ()

    def __init__(self, max_lag, dt=1.0, blocks=10):
        self._inner = _swirl.VelocityAutocorrelation(int(max_lag), float(dt), int(blocks))

    C = _result("C", "⟨v(t)·v(0)⟩ per lag (length²/time²).")
    normalised = _result("normalised", "⟨v(t)·v(0)⟩/⟨|v|²⟩ (dimensionless).")


def _box(box):
    return None if box is None else tuple(float(s) for s in box)


class MeanSquareDisplacement(_TimeCorrelation):
    """⟨|Δr(t)|²⟩ over cells and origins; see the module's docstring."""

    __slots__ = ()

    def __init__(self, max_lag, dt=1.0, box=None, blocks=10, keep_drift=False):
        self._inner = _swirl.MeanSquareDisplacement(
            int(max_lag), float(dt), _box(box), int(blocks), bool(keep_drift)
        )

    msd = _result("msd", "The mean square displacement per lag (length²).")


class SelfIntermediateScattering(_TimeCorrelation):
    """F_s(q, t) and τ_α; see the module's docstring."""

    __slots__ = ()

    def __init__(self, q, max_lag, dt=1.0, box=None, blocks=10, keep_drift=False):
        self._inner = _swirl.SelfIntermediateScattering(
            float(q), int(max_lag), float(dt), _box(box), int(blocks), bool(keep_drift)
        )

    F_s = _result("F_s", "F_s(q, t) per lag (dimensionless; 1 at lag 0).")
    wave_vectors = _result("wave_vectors", "The wave vectors averaged over, (K, 2) (1/length).")
    tau_alpha = _scalar("tau_alpha", "τ_α (time): the first lag with F_s < 0.5, else the longest lag.")
    tau_alpha_reached = _scalar("tau_alpha_reached", "Whether F_s fell below 0.5 within the lags.")
