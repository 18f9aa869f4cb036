"""Scenes run from Python: the checked way ``swirl run`` runs them (the same checks and
messages, the same output files, the same bits), with a progress bar.

* ``run(scene, out=None, progress=True)``: ``scene`` is a scene file's path (TOML) or a dict of
  the same tables (``{"name": ..., "model": {...}, "dynamics": {...}, "observables": {...}}``);
  the run writes ``results.json``, ``timing.json`` and one CSV per curve into ``out`` (default
  ``runs/NAME``, as the command) and resumes from a checkpoint of the same scene found there.
  Returns ``Results``. ``progress``: ``True`` draws the command's bar on a terminal's stderr and,
  elsewhere (a notebook), tqdm's ``tqdm.auto`` bar when tqdm is installed; ``False`` nothing; a
  callable ``progress(done, total)`` (steps) is called with the run's progress, at most every
  0.1 s and always at the last step (an exception it raises is raised when the run returns).

A file that cannot be read or written raises ``OSError``; a scene with a bad key or value raises
``ValueError`` naming the key and its line; the run releases the GIL.
"""

import json
import math
import os
import sys
from collections.abc import Mapping

import numpy as np

from . import _swirl

__all__ = ["Curve", "Results", "run"]


def _float(x):
    # results.json writes NaN as null and infinities as "inf"/"-inf".
    if x is None:
        return math.nan
    if isinstance(x, str):
        return float(x)
    return x


def _array(values):
    a = np.array([_float(x) for x in values], dtype=np.float64)
    a.flags.writeable = False
    return a


class Curve:
    """One measured curve: ``x``, ``y`` and ``se`` (read-only arrays, in the units of
    ``x_label`` and ``y_label``), further measured ``columns`` and the ``predictions`` drawn
    beside it (``{label: values at x}``), with the CSV's ``notes``."""

    __slots__ = ("name", "x_label", "y_label", "x", "y", "se", "columns", "predictions", "notes")

    def __init__(self, c):
        self.name = c["name"]
        self.x_label, self.y_label = c["x_label"], c["y_label"]
        self.x, self.y, self.se = _array(c["x"]), _array(c["y"]), _array(c["se"])
        self.columns = {h: _array(v) for h, v in c["columns"]}
        self.predictions = {label: _array(v) for label, v in c["predictions"]}
        self.notes = list(c["notes"])

    def __repr__(self):
        return f"Curve({self.name!r}, {len(self.x)} points, predictions={list(self.predictions)})"


class Results:
    """What a run produced: ``curves`` (``{name: Curve}``, e.g. ``"velocity_structure"``),
    ``raw`` (``results.json`` as a dict: moduli, ``⟨|v|²⟩`` and its predictions, ``τ_α``, the
    scene as run) and ``out``, the folder its files are in."""

    __slots__ = ("raw", "curves", "out")

    def __init__(self, raw, out):
        self.raw = raw
        self.curves = {c["name"]: Curve(c) for c in raw["curves"]}
        self.out = out

    def __getitem__(self, name):
        return self.curves[name]

    def __repr__(self):
        return f"Results({self.raw['scene']['name']!r}, curves={list(self.curves)})"


def run(scene, out=None, progress=True):
    """Runs ``scene`` (a TOML file's path or a dict of its tables) into ``out`` (default
    ``runs/NAME``) and returns its ``Results``; see the module's docstring."""
    folder = None if out is None else os.fspath(out)
    is_dict = isinstance(scene, Mapping)
    name = f"<dict {scene.get('name', '')}>" if is_dict else os.fspath(scene)
    report, bar = _progress(progress, name)
    try:
        if is_dict:
            text, folder = _swirl.run_scene_json(json.dumps(scene), name, folder, report)
        else:
            text, folder = _swirl.run_scene_file(os.fspath(scene), folder, report)
    finally:
        if bar is not None:
            bar.close()
    return Results(json.loads(text), os.fspath(folder))


def _progress(progress, name):
    """(what the run is given: True, False or a callable; a tqdm bar to close, or None)."""
    if callable(progress):
        return progress, None
    if not progress:
        return False, None
    if sys.stderr is not None and sys.stderr.isatty():
        return True, None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return False, None
    bar = tqdm(total=1, desc=name, unit="step")

    def update(done, total):
        bar.total = total
        bar.n = done
        bar.refresh()

    return update, bar
