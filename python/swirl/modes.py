"""Normal modes of a soft-disk packing or a periodic SPV sheet at its minimum (physics §3–§5 of
``docs/physics.md``).

* ``SoftDisks(box, positions, radii, stiffness=1.0, relax=True, tolerance=1e-12)``: harmonic
  disks ``V = Σ_{i<j} (k/2)(σ_i + σ_j − r_ij)²`` (overlaps only; radii ``σ_i`` and positions in
  length, ``k`` force/length) in the periodic ``box = (Lx, Ly)``, relaxed by FIRE to
  ``max |F| ≤ tolerance`` unless ``relax=False``, and checked to be a minimum.

  - ``positions``: the relaxed positions ``(N, 2)``; ``hessian()``: the dense ``(2N, 2N)``
    Hessian (force/length), coordinates ``(x_0, y_0, x_1, …)``.
  - ``structure(q_max, drive, chain="continuous", dt=None, solver="auto")``: the mode-predicted
    ``G(q)`` of the active dynamics with ``drive = (ζ, v0, τ)``, shell-averaged over the box's
    lattice ``0 < |q| ≤ q_max``: ``(q, G)`` (1/length, length²/time²). Each mode ``ν`` of
    eigenvalue ``λ_ν`` carries ``⟨ȧ_ν²⟩ = v0²/(2(1 + λ_ν τ/ζ))`` in continuous time;
    ``chain="euler"`` or ``"heun"`` with ``dt`` gives the chain a run integrates.
  - ``mean_square_velocity(drive, chain="continuous", dt=None, solver="auto")``:
    ``⟨|v|²⟩ = N⁻¹ Σ_ν ⟨ȧ_ν²⟩`` (length²/time²).
  - ``moduli(q_fit=1.5, origin_shells=None)``: ``B`` and ``μ`` (force/length per cell) by every
    route: ``"dq"`` (intercept of ``λ/q²`` of ``D(q)`` over ``|q| ≤ q_fit``), ``"origin"``
    (through the origin over ``origin_shells`` shells, default those with ``|q| ≤ q_fit``; the
    paper took 15 in its box of side 100), ``"per_component"``, ``"strain"`` (relaxed strain) and ``"strain_affine"``, each
    ``{"B", "B_se", "mu", "mu_se", "shells"}``.

* ``Spv(box, positions, target_areas, shape_index=3.6, area_stiffness=1.0,
  perimeter_stiffness=1.0, relax=True, tolerance=1e-12)``: self-propelled Voronoi cells
  ``V = Σ_i (K/2)(A_i − A0_i)² + (Γ/2)(P_i − P0_i)²`` with ``P0_i = p0 √A0_i`` (``A0_i``
  length², ``K`` energy/length⁴, ``Γ`` energy/length²) in the periodic ``box``, relaxed and
  checked as above. The same ``positions``, ``hessian()``, ``structure``,
  ``mean_square_velocity`` and ``moduli`` (energy/length² per cell), and ``energy(positions=None)``,
  ``forces(positions=None)`` ``(N, 2)`` and ``areas_perimeters()`` ``(N, 2)`` (each tile's ``A_i``
  and ``P_i`` at the minimum).

Bad input (a packing that is not a minimum, a relaxation that stalls) raises ``ValueError``.
"""

import numpy as np

from . import _swirl

__all__ = ["SoftDisks", "Spv"]


class _Minimum:
    """What both configurations give at their minimum; see the module's docstring."""

    __slots__ = ("_inner",)

    @property
    def positions(self):
        """The positions at the minimum, (N, 2) (length)."""
        return self._inner.positions

    def hessian(self):
        """The dense (2N, 2N) Hessian at the minimum (force/length)."""
        return self._inner.hessian()

    def structure(self, q_max, drive, chain="continuous", dt=None, solver="auto"):
        """(q, G): the mode-predicted G(q) per shell; drive = (ζ, v0, τ)."""
        return self._inner.structure(float(q_max), _drive(drive), chain, dt, solver)

    def mean_square_velocity(self, drive, chain="continuous", dt=None, solver="auto"):
        """The mode-predicted ⟨|v|²⟩; drive = (ζ, v0, τ)."""
        return self._inner.mean_square_velocity(_drive(drive), chain, dt, solver)

    def moduli(self, q_fit=1.5, origin_shells=None):
        """B and μ by every route, {route: {B, B_se, mu, mu_se, shells}}."""
        shells = None if origin_shells is None else int(origin_shells)
        return self._inner.moduli(float(q_fit), shells)


class SoftDisks(_Minimum):
    """A soft-disk packing at its minimum; see the module's docstring."""

    __slots__ = ()

    def __init__(self, box, positions, radii, stiffness=1.0, relax=True, tolerance=1e-12):
        lx, ly = (float(s) for s in box)
        self._inner = _swirl.SoftDisks(
            (lx, ly),
            np.asarray(positions, dtype=np.float64),
            np.asarray(radii, dtype=np.float64),
            float(stiffness),
            bool(relax),
            float(tolerance),
        )


class Spv(_Minimum):
    """A periodic SPV sheet at its minimum; see the module's docstring."""

    __slots__ = ()

    def __init__(
        self,
        box,
        positions,
        target_areas,
        shape_index=3.6,
        area_stiffness=1.0,
        perimeter_stiffness=1.0,
        relax=True,
        tolerance=1e-12,
    ):
        lx, ly = (float(s) for s in box)
        self._inner = _swirl.Spv(
            (lx, ly),
            np.asarray(positions, dtype=np.float64),
            np.asarray(target_areas, dtype=np.float64),
            float(shape_index),
            float(area_stiffness),
            float(perimeter_stiffness),
            bool(relax),
            float(tolerance),
        )

    def energy(self, positions=None):
        """V (energy) at positions (N, 2), default the minimum."""
        return self._inner.energy(_maybe(positions))

    def forces(self, positions=None):
        """F = −∂V/∂r, (N, 2) (force), at positions, default the minimum."""
        return self._inner.forces(_maybe(positions))

    def areas_perimeters(self):
        """Each tile's area A_i (length²) and perimeter P_i (length) at the minimum, (N, 2)."""
        return self._inner.areas_perimeters()


def _maybe(positions):
    return None if positions is None else np.asarray(positions, dtype=np.float64)


def _drive(drive):
    friction, speed, tau = (float(x) for x in drive)
    return (friction, speed, tau)
