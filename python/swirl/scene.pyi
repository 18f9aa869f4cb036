import os
from typing import Any, Callable, Dict, List, Mapping, Union

import numpy as np
import numpy.typing as npt

class Curve:
    """One measured curve with its predictions (read-only arrays)."""

    name: str
    x_label: str
    y_label: str
    x: npt.NDArray[np.float64]
    y: npt.NDArray[np.float64]
    se: npt.NDArray[np.float64]
    columns: Dict[str, npt.NDArray[np.float64]]
    predictions: Dict[str, npt.NDArray[np.float64]]
    notes: List[str]

class Results:
    """What a run produced: curves by name, results.json as a dict, the output folder."""

    raw: Dict[str, Any]
    curves: Dict[str, Curve]
    out: str
    def __getitem__(self, name: str) -> Curve: ...

def run(
    scene: Union[str, "os.PathLike[str]", Mapping[str, Any]],
    out: Union[str, "os.PathLike[str]", None] = None,
    progress: Union[bool, Callable[[int, int], Any]] = True,
) -> Results: ...
