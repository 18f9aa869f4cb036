import os
from typing import Any, Dict, List, Mapping, NamedTuple, Optional, Tuple, Union

import numpy.typing as npt

from .scene import Curve

class Estimate(NamedTuple):
    value: float
    standard_error: float
    low: float
    high: float

class PivFit:
    raw: Dict[str, Any]
    windowed: Dict[str, Optional[Estimate]]
    paper: Dict[str, Optional[Estimate]]
    blocks: Dict[str, Any]
    failures: List[Any]
    units: Tuple[str, str]
    curves: Dict[str, Curve]

def fit(
    source: Union[str, "os.PathLike[str]", npt.ArrayLike],
    frame_interval: float,
    spacing: Optional[Tuple[float, float]] = None,
    piv: Optional[Mapping[str, Any]] = None,
    fit: Optional[Mapping[str, Any]] = None,
) -> PivFit: ...
