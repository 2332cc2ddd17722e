"""JSON-safe values of result documents (the results layer builds them, the reports write
them)."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import numpy as np

#: Significant digits of every float written to a file (JSON, CSV): enough for every check
#: (the committed results are compared to 1e-6), few enough that the last-digit differences
#: between machines (round-off of ~1e-13 relative) leave the written bytes unchanged.
FILE_DIGITS = 10
#: Diagnostics that compare nearly equal numbers (residuals, relative differences, fit
#: errors, the convergence orders fitted to errors, the spread of local optima): their
#: digits beyond these are the round-off of the numbers compared, and differ on another
#: machine (a run with other CPU kernels moved them in the 6th digit).
DIAGNOSTIC = re.compile(r"residual|rel_diff|error|order|spread")
DIAGNOSTIC_DIGITS = 3
#: Decimals kept by unit (key suffix): an energy is a sum of thousands of work increments
#: of up to ~1e3 J, so its round-off is ~1e-12 J, and a digit below 1e-9 J is noise (an
#: energy that is zero by construction is written 0, not 2.5e-14); percentages likewise.
DECIMALS = {"_J": 9, "_pct": 8}


def file_float(v: float, key: str | None = None) -> float:
    """v as written to a file: FILE_DIGITS significant digits (DIAGNOSTIC_DIGITS for a
    DIAGNOSTIC key), at most DECIMALS[suffix] decimals for a key with that unit; no -0."""
    if not math.isfinite(v):
        return v
    digits = FILE_DIGITS
    if key is not None:
        if DIAGNOSTIC.search(key):
            digits = DIAGNOSTIC_DIGITS
        for suffix, decimals in DECIMALS.items():
            if key.endswith(suffix):
                v = round(v, decimals)
    return float(f"{v:.{digits}g}") + 0.0


def rounded(v: Any, key: str | None = None) -> Any:
    """A cleaned document with every float as file_float writes it (its key: the nearest
    mapping key above it)."""
    if isinstance(v, dict):
        return {k: rounded(x, k) for k, x in v.items()}
    if isinstance(v, list):
        return [rounded(x, key) for x in v]
    if isinstance(v, float):
        return file_float(v, key)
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
