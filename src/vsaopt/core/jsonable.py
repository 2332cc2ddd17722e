"""JSON-safe values of result documents (the results layer builds them, the reports write
them)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

#: Significant digits of every float written to a file (JSON, CSV): enough for every check
#: (the committed results are compared to 1e-6), few enough that the last-digit differences
#: between machines (round-off of ~1e-13 relative) leave the written bytes unchanged.
FILE_DIGITS = 10


def file_float(v: float) -> float:
    """v rounded to FILE_DIGITS significant digits (written as its shortest repr)."""
    return float(f"{v:.{FILE_DIGITS}g}")


def rounded(v: Any) -> Any:
    """A cleaned document with every float at FILE_DIGITS significant digits."""
    if isinstance(v, dict):
        return {k: rounded(x) for k, x in v.items()}
    if isinstance(v, list):
        return [rounded(x) for x in v]
    if isinstance(v, float):
        return file_float(v)
    return v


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
