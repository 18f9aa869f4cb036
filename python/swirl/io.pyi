import os
from typing import Any, Dict, List, Union

def read_gsd(path: Union[str, "os.PathLike[str]"]) -> List[Dict[str, Any]]: ...
