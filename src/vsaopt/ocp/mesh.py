"""Time meshes whose nodes fall on every discontinuity.

A mesh is a tuple of *segments*; each segment is a strictly increasing array of node
times between two consecutive breakpoints. The last node of a segment and the first node
of the next one are the same instant: the node is duplicated, so each side keeps its own
one-sided limits (the inertia drop at the release, a stiffness step, the preload jump it
causes). Breakpoints are of two kinds:

* *hard*: true discontinuities (release, steps of a piecewise-constant stiffness); kept
  exactly;
* *soft*: instants where the data are continuous but not smooth (the reconstructed throw's
  phase events, where theta_dd has a kink and the drive velocities jump); a soft
  breakpoint closer than ``merge_tol`` (relative to the window) to another breakpoint is
  dropped, so that two nearly coincident events never make a micro-segment.

Intervals are distributed over segments in proportion to their length, at least
``min_intervals`` each, so the total is close to (not exactly) the requested n; then
every segment's count is multiplied by ``refine`` (exact halving of every interval, for
mesh-convergence studies).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Mesh:
    """Segments of node times [s] (each an array of shape (m_s+1,)) and their boundaries."""

    segments: tuple[np.ndarray, ...]
    hard: tuple[float, ...]

    @property
    def n_intervals(self) -> int:
        """Total number of mesh intervals."""
        return int(sum(s.size - 1 for s in self.segments))

    @property
    def boundaries(self) -> tuple[float, ...]:
        """Interior segment boundaries [s] (the duplicated nodes)."""
        return tuple(float(s[-1]) for s in self.segments[:-1])

    @property
    def t_start(self) -> float:
        return float(self.segments[0][0])

    @property
    def t_end(self) -> float:
        return float(self.segments[-1][-1])

    def nodes(self) -> np.ndarray:
        """All nodes, duplicated at the boundaries, shape (n_intervals + n_segments,)."""
        return np.concatenate(self.segments)


def build_mesh(
    t_start: float,
    t_end: float,
    n: int,
    *,
    hard: Iterable[float] = (),
    soft: Iterable[float] = (),
    min_intervals: int = 1,
    merge_tol: float = 1e-9,
    refine: int = 1,
) -> Mesh:
    """A mesh of about n intervals on [t_start, t_end] with nodes on every breakpoint."""
    if not t_end > t_start:
        raise ValueError("mesh: t_end must exceed t_start")
    if n < 1:
        raise ValueError("mesh: n must be >= 1")
    span = t_end - t_start
    inside = [float(t) for t in hard if t_start < t < t_end]
    hard_pts = sorted(set(inside))
    cuts = [t_start, *hard_pts, t_end]
    for t in sorted(float(t) for t in soft if t_start < t < t_end):
        if min(abs(t - c) for c in cuts) > merge_tol * span:
            cuts.append(t)
            cuts.sort()
    segs = []
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        m = refine * max(min_intervals, int(round(n * (b - a) / span)))
        segs.append(np.linspace(a, b, m + 1))
    return Mesh(tuple(segs), tuple(hard_pts))
