"""Brent's method for a bracketed scalar root, in pure Python.

``brentq`` follows scipy.optimize.brentq (its C routine, after Brent 1973, "Algorithms for
Minimization without Derivatives", ch. 4) step for step, in the same floating-point
operations, so it returns the same root to the last bit (tests/test_roots.py checks it
against scipy). It is here because importing scipy.optimize costs about 0.6 s, a fifth of
the main job's budget, for this one routine.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from vsaopt.core.errors import VsaoptError


class RootNotConverged(VsaoptError, RuntimeError):
    """Brent's method did not meet its tolerance within ``maxiter`` iterations."""


def _checked(f: Callable[[float], float], x: float) -> float:
    fx = float(f(x))
    if math.isnan(fx):
        raise ValueError(f"the function is NaN at {x!r}")
    return fx


def brentq(
    f: Callable[[float], float],
    a: float,
    b: float,
    *,
    xtol: float = 2e-12,
    rtol: float = 8.881784197001252e-16,
    maxiter: int = 100,
) -> float:
    """A root of ``f`` in [a, b], where f(a) and f(b) differ in sign, to within
    ``xtol + rtol * |x|`` (scipy.optimize.brentq's defaults and result)."""
    if xtol <= 0:
        raise ValueError(f"xtol must be > 0, got {xtol!r}")
    if rtol < 4 * 2.220446049250313e-16:
        raise ValueError(f"rtol must be >= 4 eps, got {rtol!r}")
    xpre, xcur = float(a), float(b)
    xblk = fblk = spre = scur = 0.0
    fpre, fcur = _checked(f, xpre), _checked(f, xcur)
    if fpre * fcur > 0:
        raise ValueError("f(a) and f(b) must have different signs")
    if fpre == 0:
        return xpre
    if fcur == 0:
        return xcur
    for _ in range(maxiter):
        if fpre != 0 and fcur != 0 and math.copysign(1.0, fpre) != math.copysign(1.0, fcur):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:  # interpolate
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:  # extrapolate
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):  # good short step
                spre, scur = scur, stry
            else:  # bisect
                spre = scur = sbis
        else:  # bisect
            spre = scur = sbis
        xpre, fpre = xcur, fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0 else -delta
        fcur = _checked(f, xcur)
    raise RootNotConverged(f"Brent's method: no convergence in {maxiter} iterations")
