"""The experiment's fits of a PIV series, the checked way ``swirl run`` fits a PIV scene: the
paper's single-parameter ``ξ_T`` and ``τ`` at it, and the windowed fits (the PIV windows'
sampling modelled; physics §6 of ``docs/physics.md``) of ``ξ_T``, ``τ`` and ``v0`` with their
jackknife intervals over blocks of frames chosen from the data.

* ``fit(source, frame_interval, spacing=None, piv=None, fit=None)``: ``source`` is a PIV CSV's
  path (``frame,x,y,vx,vy``, units in brackets), a folder of frames (``piv={"format":
  "openpiv" | "pivlab" | "imagej", "pixel_size": ...}``) or an array ``(T, ny, nx, 2)`` of
  vectors (length/time; NaN masked) on a grid of ``spacing = (Δx, Δy)`` (length), frames
  ``frame_interval`` apart (time). ``piv`` holds further keys of the scene's ``[piv]`` table
  (``velocity``: ``"displacement"``, the default, as PIV measures, or ``"instantaneous"``;
  ``length_unit``, ``time_unit``: default µm and h); ``fit`` the keys of its ``[fit]`` table
  (``window``, ``overlap``, ``modulus_ratio``, ``cell_size``, ``blocks``, ``max_lag``, ...).
  Returns ``PivFit``.

Bad input raises ``ValueError`` naming the key; a file that cannot be read ``OSError``. Nothing
is written.
"""

import json
import math
import os
from collections import namedtuple

import numpy as np

from . import _swirl
from .scene import Curve

__all__ = ["Estimate", "PivFit", "fit"]

Estimate = namedtuple("Estimate", ["value", "standard_error", "low", "high"])
Estimate.__doc__ = "A fitted value, its standard error and its 95 % interval [low, high]."


def _estimate(e):
    if e is None:
        return None
    return Estimate(*(math.nan if x is None else float(x) for x in e))


class PivFit:
    """What the fits of one series gave: ``windowed`` (``{"xi_transverse", "persistence_time",
    "self_propulsion_speed"}`` as ``Estimate`` or None where a fit failed), ``paper`` (the
    paper's ``xi_transverse`` and ``persistence_time``), ``blocks`` (how the frames were cut and
    whether the series is long enough to trust the intervals), ``failures`` (each failed fit
    and why), ``units`` (``(length, time)``), ``curves`` (``{name: Curve}``) and ``raw`` (the
    whole result as ``results.json`` has it)."""

    __slots__ = ("raw", "windowed", "paper", "blocks", "failures", "units", "curves")

    def __init__(self, raw):
        self.raw = raw
        w = raw.get("windowed") or {}
        self.windowed = {
            k: _estimate(w.get(k)) for k in ("xi_transverse", "persistence_time", "self_propulsion_speed")
        }
        self.paper = {k: _estimate(raw.get(k)) for k in ("xi_transverse", "persistence_time")}
        self.blocks = raw["blocks"]
        self.failures = raw["failures"]
        self.units = tuple(raw["units"])
        self.curves = {c["name"]: Curve(c) for c in raw["curves"]}

    def __repr__(self):
        xi, tau = self.windowed["xi_transverse"], self.windowed["persistence_time"]
        show = lambda e: "failed" if e is None else f"{e.value:.4g} [{e.low:.4g}, {e.high:.4g}]"
        return f"PivFit(ξ_T {show(xi)} {self.units[0]}, τ {show(tau)} {self.units[1]})"


def fit(source, frame_interval, spacing=None, piv=None, fit=None):
    """Fits the series ``source`` (a file, a folder or an array); see the module's docstring."""
    tables = {
        "name": "python-fit",
        "piv": {"frame_interval": float(frame_interval), **dict(piv or {})},
        "fit": dict(fit or {}),
    }
    if isinstance(source, (str, os.PathLike)):
        key = "frames" if os.path.isdir(source) else "csv"
        tables["piv"][key] = os.fspath(source)
        text = _swirl.fit_piv_file(json.dumps(tables), os.getcwd())
    else:
        if spacing is None:
            raise ValueError("spacing: an array of vectors needs its grid spacing (Δx, Δy)")
        tables["piv"]["csv"] = "<arrays>"
        units = (tables["piv"].get("length_unit", "µm"), tables["piv"].get("time_unit", "h"))
        dx, dy = (float(s) for s in spacing)
        vectors = np.asarray(source, dtype=np.float64)
        text = _swirl.fit_piv_arrays(vectors, (dx, dy), json.dumps(tables), units)
    return PivFit(json.loads(text))
