"""swirl from Python: numpy in, numpy out.

``swirl.continuum`` holds the continuum theory of active elasticity (Henkes et al.,
Nat. Commun. 11, 1405 (2020); physics §5 of swirl's ``docs/physics.md``) on numpy arrays of
any shape. Bad input raises ``ValueError`` with swirl's own message.
"""

from . import continuum

__all__ = ["continuum"]
