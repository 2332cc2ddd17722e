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
#: Dimensionless diagnostics that compare nearly equal numbers (relative differences, fit
#: errors, the convergence orders fitted to errors, the spread of local optima): their
#: digits beyond these are the round-off of the numbers compared, and differ on another
#: machine (a run with other CPU kernels moved them in the 6th digit).
DIAGNOSTIC = re.compile(r"rel_diff|relative_difference|error|order|spread")
DIAGNOSTIC_DIGITS = 3
#: A DIAGNOSTIC below this in magnitude is written 0: it is the round-off of a zero (the
#: calibrated design's relative difference to its paper value, 3.7e-16 here, -5.6e-16 or 0
#: on another machine).
DIAGNOSTIC_ZERO = 5e-13
#: Decimals kept by unit (key suffix): an energy is a sum of thousands of work increments
#: of up to ~1e3 J, so its round-off is ~1e-12 J, and a digit below 1e-9 J is noise (an
#: energy that is zero by construction is written 0, not 2.5e-14; a residual of 6e-8 J
#: keeps two digits); percentages likewise. A key with a unit here is not a DIAGNOSTIC.
DECIMALS = {"_J": 9, "_pct": 8}


def file_float(v: float, key: str | None = None) -> float:
    """v as written to a file, rounded once: to FILE_DIGITS significant digits, and no
    further than DECIMALS[suffix] decimals for a key with that unit, or DIAGNOSTIC_DIGITS
    for a DIAGNOSTIC key (0 below DIAGNOSTIC_ZERO); never -0."""
    if not math.isfinite(v) or v == 0:
        return v + 0.0
    digits = FILE_DIGITS
    decimals = next((d for s, d in DECIMALS.items() if key and key.endswith(s)), None)
    if decimals is not None:
        digits = min(digits, decimals + math.floor(math.log10(abs(v))) + 1)
        if digits < 1:  # below the resolution: 0 or one unit of the last decimal
            return round(v, decimals) + 0.0
    elif key is not None and DIAGNOSTIC.search(key):
        if abs(v) < DIAGNOSTIC_ZERO:
            return 0.0
        digits = DIAGNOSTIC_DIGITS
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
