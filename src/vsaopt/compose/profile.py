"""A free stiffness profile: k(t) continuous and piecewise linear between knots, its knot values
decided (decisions.stiffness = "free"), for the paper's variable-stiffness designs.

The knots are the task's breaks (the throw's events) and a uniform grid of half the mesh's
intervals; each knot interval is a segment of the quadrature (vsaopt.compose.task.quadrature:
two Simpson intervals at least, the boundary points twice), so within a segment k is linear,
dk/dt constant and d2k/dt2 zero, and Simpson's rule meets no kink. At a repeated point the left
copy takes the slope of the interval before, the right copy the next one's. The faces
(vsaopt.compose.paper_designs) add the terms of dk/dt to their drives' rates, so the drives'
powers integrate to the springs' energy change plus the link's work (tested). A bound on |dk/dt|
(decisions.stiffness_rate_max_Nm_per_rad_s) holds on every knot interval.
"""

from __future__ import annotations

import numpy as np

from vsaopt.compose.task import right_limits


def knots(task, intervals: int) -> tuple[float, ...]:
    """The profile's knots: the window's ends, the task's own breaks and a uniform grid of
    intervals // 2 intervals (module docstring)."""
    t0, t1 = task.window
    grid = np.linspace(t0, t1, max(intervals // 2, 1) + 1)
    own = getattr(task, "breaks", None) or ()
    return tuple(sorted({float(x) for x in grid} | {float(x) for x in own}))


def _interval(t: np.ndarray, kn: np.ndarray) -> np.ndarray:
    """The knot interval of each point (a repeated time: left copy before, right copy after)."""
    inner = kn[1:-1]
    i = np.where(
        right_limits(t), np.searchsorted(inner, t, side="right"), np.searchsorted(inner, t)
    )
    return np.clip(i, 0, kn.size - 2)


def at(t: np.ndarray, kn: tuple[float, ...], values) -> tuple:
    """(k, dk/dt) at the points t: numpy for numbers, CasADi columns for symbols."""
    t = np.asarray(t, float)
    kn_a = np.asarray(kn, float)
    i = _interval(t, kn_a)
    h = kn_a[i + 1] - kn_a[i]
    s = (t - kn_a[i]) / h
    if all(isinstance(v, int | float | np.floating) for v in values):
        v = np.asarray(values, float)
        return v[i] * (1 - s) + v[i + 1] * s, (v[i + 1] - v[i]) / h
    import casadi as ca

    # two nonzeros per row: the interval's end knots (a sparse map, not a dense one)
    rows = np.concatenate([np.arange(t.size)] * 2).tolist()
    cols = np.concatenate([i, i + 1]).tolist()
    n, m = t.size, kn_a.size
    interp = ca.DM.triplet(rows, cols, np.concatenate([1 - s, s]).tolist(), n, m)
    slope = ca.DM.triplet(rows, cols, np.concatenate([-1 / h, 1 / h]).tolist(), n, m)
    v = ca.vertcat(*values)
    return ca.mtimes(interp, v), ca.mtimes(slope, v)


def rates(kn: tuple[float, ...], values) -> list:
    """dk/dt on each knot interval (numbers or symbols)."""
    return [(values[j + 1] - values[j]) / (kn[j + 1] - kn[j]) for j in range(len(kn) - 1)]
