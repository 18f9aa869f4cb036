"""swirl from Python: numpy in, numpy out.

``swirl.continuum`` holds the continuum theory of active elasticity (Henkes et al.,
Nat. Commun. 11, 1405 (2020); physics §5 of swirl's ``docs/physics.md``) on numpy arrays of
any shape; ``swirl.analysis`` the observables of trajectories as compute objects (freud's way);
``swirl.scene`` runs scenes as ``swirl run`` does; ``swirl.experiment`` fits PIV series;
``swirl.modes`` the normal modes and moduli of packings; ``swirl.io`` reads GSD trajectories.
Bad input raises ``ValueError`` with swirl's own message, a file error ``OSError``.
"""

from . import analysis, continuum, experiment, io, modes, scene

__all__ = ["analysis", "continuum", "experiment", "io", "modes", "scene"]
