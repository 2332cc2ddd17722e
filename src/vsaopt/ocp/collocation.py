"""Transcriptions: trapezoidal and Hermite-Simpson direct collocation, physics-free.

On one mesh segment with m intervals of lengths h (shape (m,)), a transcription places
*collocation points*: the m+1 nodes (trapezoidal) or the nodes and the m midpoints,
interleaved node, mid, node, ... (Hermite-Simpson, 2m+1 points). Every quantity is a
CasADi column (SX or DM) of values at these points. Per interval the transcription gives

* ``quadrature(values)``: the interval integrals, trapezoid h/2 (f0 + f1) or Simpson
  h/6 (f0 + 4 fm + f1), shape (m,);
* ``interval_values(values)``: the values at the interval's quadrature points (2 or 3
  columns of shape (m,)); a node shared by two intervals appears in both;
* ``rates(p)``: the time derivative at the quadrature points of the interpolating
  polynomial of an *algebraic* variable p (a drive position): linear through the nodes
  (trapezoidal) or quadratic through node, mid, node (Hermite-Simpson);
* ``acceleration(p)``: the second derivative of that interpolant per interval
  (Hermite-Simpson only);
* ``defects(x, f)``: collocation defects of a differential state x with x' = f, trapezoid
  x1 - x0 - h/2 (f0 + f1), or Hermite-Simpson in separated form x_m - (x0 + x1)/2 -
  h/8 (f0 - f1) and x1 - x0 - h/6 (f0 + 4 f_m + f1);
* ``control_defects(x, u)``: defects of x' = u for a rate control u. The control is
  piecewise constant per interval (trapezoidal, u of shape (m,)) or piecewise linear
  through the nodes (Hermite-Simpson, u of shape (m+1,), u_m = (u0 + u1)/2). Both choices
  leave no null space in u (node controls with the trapezoidal rule, or free midpoint
  controls with Hermite-Simpson, would let u oscillate without moving x).

Orders: trapezoidal 2, Hermite-Simpson 4 on smooth data (Simpson integrates the product
of a quadratic force and the linear rate of a quadratic position exactly).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from vsaopt.core.solver_options import TRANSCRIPTION_MIDPOINTS as _MIDPOINTS
from vsaopt.core.solver_options import TRANSCRIPTIONS


@dataclass(frozen=True)
class Transcription:
    """A direct-collocation scheme registered by ``name`` (TRANSCRIPTIONS)."""

    name: str
    midpoints: bool = field(init=False)

    def __post_init__(self) -> None:
        if self.name not in _MIDPOINTS:
            raise ValueError(f"transcription must be one of {', '.join(TRANSCRIPTIONS)}")
        object.__setattr__(self, "midpoints", _MIDPOINTS[self.name])

    @property
    def hs(self) -> bool:
        """True for the Hermite-Simpson scheme (nodes and midpoints)."""
        return self.midpoints

    @property
    def has_interior_acceleration(self) -> bool:
        """Whether a drive's acceleration exists inside an interval (motor inertia needs
        it): the quadratic node-mid-node interpolant has one, the linear one has not."""
        return self.midpoints

    def require_acceleration(self, what: str = "motor inertia") -> None:
        """Refuse a scheme without interior acceleration for ``what`` (ValueError)."""
        if not self.has_interior_acceleration:
            names = [n for n, m in _MIDPOINTS.items() if m]
            raise ValueError(f"{what} needs the {' or '.join(names)} transcription")

    @property
    def order(self) -> int:
        """Nominal order of accuracy on smooth problems."""
        return 4 if self.hs else 2

    @property
    def weights(self) -> tuple[float, ...]:
        """Quadrature weights per interval, as fractions of h."""
        return (1 / 6, 4 / 6, 1 / 6) if self.hs else (0.5, 0.5)

    def points(self, nodes: np.ndarray) -> np.ndarray:
        """Collocation point times of a segment, shape (m+1,) or (2m+1,)."""
        if not self.hs:
            return np.asarray(nodes, dtype=float)
        pts = np.empty(2 * nodes.size - 1)
        pts[0::2] = nodes
        pts[1::2] = 0.5 * (nodes[:-1] + nodes[1:])
        return pts

    def n_controls(self, m: int) -> int:
        """Number of rate-control values on a segment of m intervals."""
        return m + 1 if self.hs else m

    def interval_values(self, v):
        """Values at each interval's quadrature points: (start, end) or (start, mid, end)."""
        n = v.numel() if hasattr(v, "numel") else len(v)
        # explicit stops: CasADi mis-slices [0:-1:2] (negative stop with a step)
        if self.hs:
            return v[0 : n - 1 : 2], v[1:n:2], v[2:n:2]
        return v[0 : n - 1], v[1:n]

    def quadrature(self, v, h):
        """Interval integrals of the point values v, shape (m,)."""
        parts = self.interval_values(v)
        out = 0
        for w, p in zip(self.weights, parts, strict=True):
            out = out + w * p
        return out * h

    def weighted(self, parts, h):
        """Interval integrals from per-quadrature-point columns (as interval_values gives)."""
        out = 0
        for w, p in zip(self.weights, parts, strict=True):
            out = out + w * p
        return out * h

    def rates(self, p, h):
        """d/dt of the interpolant of p at each interval's quadrature points."""
        if self.hs:
            p0, pm, p1 = self.interval_values(p)
            return (-3 * p0 + 4 * pm - p1) / h, (p1 - p0) / h, (p0 - 4 * pm + 3 * p1) / h
        p0, p1 = self.interval_values(p)
        d = (p1 - p0) / h
        return d, d

    def acceleration(self, p, h):
        """d2/dt2 of the interpolant of p per interval, shape (m,): constant on each
        interval of the Hermite-Simpson quadratic, 4 (p0 - 2 p_m + p1) / h^2. The
        trapezoidal interpolant is linear (its acceleration is all at the nodes), so it
        has none to offer: ValueError."""
        self.require_acceleration()
        p0, pm, p1 = self.interval_values(p)
        return 4 * (p0 - 2 * pm + p1) / (h * h)

    def defects(self, x, f, h):
        """Collocation defects of x' = f, a list of columns (one or two per interval)."""
        if self.hs:
            x0, xm, x1 = self.interval_values(x)
            f0, fm, f1 = self.interval_values(f)
            return [xm - 0.5 * (x0 + x1) - h / 8 * (f0 - f1), x1 - x0 - h / 6 * (f0 + 4 * fm + f1)]
        x0, x1 = self.interval_values(x)
        f0, f1 = self.interval_values(f)
        return [x1 - x0 - 0.5 * h * (f0 + f1)]

    def control_defects(self, x, u, h):
        """Defects of x' = u for the rate control u (see module docstring)."""
        if self.hs:
            x0, xm, x1 = self.interval_values(x)
            nu = u.numel()
            u0, u1 = u[0 : nu - 1], u[1:nu]
            return [xm - 0.5 * (x0 + x1) - h / 8 * (u0 - u1), x1 - x0 - 0.5 * h * (u0 + u1)]
        x0, x1 = self.interval_values(x)
        return [x1 - x0 - h * u]

    def control_at_points(self, u):
        """The rate control at the collocation points (for histories), numpy in, numpy out."""
        u = np.asarray(u, dtype=float).ravel()
        if self.hs:
            out = np.empty(2 * u.size - 1)
            out[0::2] = u
            out[1::2] = 0.5 * (u[:-1] + u[1:])
            return out
        return np.concatenate([u, u[-1:]])


def column(values) -> ca.DM:
    """A numpy array as a CasADi DM column."""
    return ca.DM(np.asarray(values, dtype=float).reshape(-1, 1))
