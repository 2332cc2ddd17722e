"""JSON-safe values of result documents (the results layer builds them, the reports write
them)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np


def clean(v: Any) -> Any:
    """JSON-safe values: NaN/inf -> None, numpy scalars and arrays -> Python, tuples ->
    lists, Paths -> str, mapping keys -> str (recursively)."""
    if isinstance(v, dict):
        return {str(k): clean(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [clean(x) for x in v]
    if isinstance(v, np.ndarray):
        return [clean(x) for x in v.tolist()]
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, Path):
        return str(v)
    return v
