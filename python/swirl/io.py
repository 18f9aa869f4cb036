"""Trajectories in and out of swirl's files.

* ``read_gsd(path)``: every frame of a GSD file (HOOMD-blue's schema, as swirl, HOOMD and GSD's
  own package write it) as a list of dicts: ``step``, ``time`` (time, or None), ``box``
  (``(Lx, Ly)``, length; None for an open sheet), ``species``, ``positions`` ``(N, 2)`` (length)
  and, when the file has them, ``velocities`` (length/time), ``polarities`` (unit vectors),
  ``radii`` (length) and ``ids``. swirl's own files read back to the bit (it logs its float64
  values beside the schema's float32); others give the float32 values. A file that cannot be
  opened raises ``OSError``, one that is not a readable trajectory ``ValueError`` naming the
  frame.
"""

import os

from . import _swirl

__all__ = ["read_gsd"]


def read_gsd(path):
    """Every frame of the GSD file at ``path``; see the module's docstring."""
    return _swirl.read_gsd(os.fspath(path))
