"""Joint stiffness profiles and the paper's stiffness identification (Section V.A, Fig. 8).

Identification: the torque follows from the motion by inverse dynamics, T = J*theta_dd
(eq. (12)); the pitch is split automatically into the three phases of Section V.A and one
stiffness per phase is the least-squares slope of the torque-angle relation:

1. pushing with increasing torque: from the start of the forward motion (theta_d turns
   positive) to the torque peak;
2. pushing with decreasing torque: from the torque peak to the torque's zero crossing
   (where the power T*theta_d turns negative);
3. braking: from that zero crossing to the torque minimum ("negative decreasing effort,
   positive flow").

The paper reports magnitudes (its phase-2 slope is negative in the torque-angle plane).
It does not say which stiffness holds during the loading motion before phase 1 nor after
the torque minimum; here phase 1 starts with the trajectory and phase 3 lasts to its end.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vsaopt.core.errors import InputError
from vsaopt.core.params import BodyParams
from vsaopt.physics.trajectory import Trajectory, inertia_at


@dataclass(frozen=True)
class StiffnessProfile:
    """Joint stiffness k_tors(t) [Nm/rad].

    ``times`` (shape (m+1,)) are the breakpoints from start to end; ``values`` (shape (m,))
    the stiffness of each piece for ``kind='piecewise_constant'``, or (shape (m+1,)) the
    nodal values for ``kind='piecewise_linear'`` and ``kind='cubic_hermite'``. The cubic
    Hermite kind also takes ``slopes`` [Nm/rad/s], shape (2m,): dk/dt at the start and at
    the end of each piece, so that a rate control read off a collocation solution (equal
    on both sides of a node inside a mesh segment) gives a C1 profile.
    """

    times: tuple[float, ...]
    values: tuple[float, ...]
    kind: str = "piecewise_constant"
    slopes: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in ("piecewise_constant", "piecewise_linear", "cubic_hermite"):
            raise ValueError(f"unknown stiffness profile kind {self.kind!r}")
        need = len(self.times) - (1 if self.kind == "piecewise_constant" else 0)
        if len(self.values) != need:
            raise ValueError("stiffness profile: wrong number of values for its breakpoints")
        if any(b <= a for a, b in zip(self.times, self.times[1:], strict=False)):
            raise ValueError("stiffness profile: breakpoints must increase")
        if self.kind == "cubic_hermite" and len(self.slopes) != 2 * (len(self.times) - 1):
            raise ValueError("stiffness profile: cubic_hermite needs 2 slopes per piece")

    @property
    def steps(self) -> tuple[float, ...]:
        """Interior times where the stiffness jumps [s]."""
        return self.times[1:-1] if self.kind == "piecewise_constant" else ()

    @property
    def corners(self) -> tuple[float, ...]:
        """Interior breakpoints where k is continuous but dk/dt jumps [s]: every one of a
        piecewise-linear profile, those of a cubic Hermite one whose two slopes differ."""
        if self.kind == "piecewise_linear":
            return tuple(self.times[1:-1])
        if self.kind == "cubic_hermite":
            sl = np.asarray(self.slopes).reshape(-1, 2)
            jump = np.abs(sl[1:, 0] - sl[:-1, 1]) > 1e-9 * max(1.0, float(np.max(np.abs(sl))))
            return tuple(float(t) for t, j in zip(self.times[1:-1], jump, strict=True) if j)
        return ()

    def value(self, t, side: str = "left") -> np.ndarray:
        """k_tors at times t (shape (n,)); at a step, side picks the left/right limit."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if self.kind == "piecewise_linear":
            return np.interp(t, self.times, self.values)
        if self.kind == "cubic_hermite":
            return self._hermite(t)
        inner = np.asarray(self.times[1:-1])
        idx = np.searchsorted(inner, t, side="right" if side == "right" else "left")
        return np.asarray(self.values)[idx]

    def _hermite(self, t: np.ndarray) -> np.ndarray:
        tk, kk = np.asarray(self.times), np.asarray(self.values)
        sl = np.asarray(self.slopes).reshape(-1, 2)
        i = np.clip(np.searchsorted(tk, t, side="right") - 1, 0, tk.size - 2)
        h = tk[i + 1] - tk[i]
        s = np.clip((t - tk[i]) / h, 0.0, 1.0)
        h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
        h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
        return h00 * kk[i] + h10 * h * sl[i, 0] + h01 * kk[i + 1] + h11 * h * sl[i, 1]


def ramped(profile: StiffnessProfile, ramp_time: float) -> StiffnessProfile:
    """The profile with every step replaced by a linear ramp of ``ramp_time`` [s],
    centred on the step (a piecewise-linear profile; unchanged if it has no steps).

    A stiffness step moves the drives instantly, which a motor with inertia cannot do
    (infinite force and kinetic energy); the ramp is the modelling choice that makes the
    Table I baseline defined when motor inertia is modelled.
    """
    if not profile.steps or ramp_time <= 0:
        return profile
    t, v = profile.times, profile.values
    gaps = np.diff(t)
    if ramp_time >= float(np.min(gaps)):
        raise InputError(
            f"stiffness.ramp_time = {ramp_time:g} s must be shorter than the shortest "
            f"stiffness phase ({float(np.min(gaps)):g} s)"
        )
    times, values = [t[0]], [v[0]]
    for s, a, b in zip(t[1:-1], v[:-1], v[1:], strict=True):
        times += [s - 0.5 * ramp_time, s + 0.5 * ramp_time]
        values += [a, b]
    times.append(t[-1])
    values.append(v[-1])
    return StiffnessProfile(tuple(times), tuple(values), kind="piecewise_linear")


@dataclass(frozen=True)
class PhaseFit:
    """One identified phase: window [s], slope magnitude [Nm/rad], fit's R^2."""

    phase: int
    t_start: float
    t_end: float
    stiffness: float
    signed_slope: float
    r_squared: float


@dataclass(frozen=True)
class Identification:
    """The result of identify_stiffness: fits and the detected events [s]."""

    phases: tuple[PhaseFit, PhaseFit, PhaseFit]
    events: dict

    def profile(self, t_start: float, t_end: float) -> StiffnessProfile:
        """The three-phase piecewise-constant profile over [t_start, t_end]."""
        e = self.events
        return StiffnessProfile(
            (t_start, e["torque_peak"], e["torque_zero"], t_end),
            tuple(ph.stiffness for ph in self.phases),
        )


def _crossing(t: np.ndarray, y: np.ndarray, i: int) -> float:
    """Linear-interpolated zero of y between samples i and i+1."""
    return float(t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i]))


def _vertex(t: np.ndarray, y: np.ndarray, i: int) -> float:
    """Refined time of the extremum at sample i by a parabola through i-1, i, i+1."""
    if i <= 0 or i >= t.size - 1:
        return float(t[i])
    h0, h1 = t[i] - t[i - 1], t[i + 1] - t[i]
    a = np.polynomial.polynomial.polyfit([-h0, 0.0, h1], y[i - 1 : i + 2], 2)
    if a[2] == 0:
        return float(t[i])
    return float(t[i] + np.clip(-a[1] / (2 * a[2]), -h0, h1))


def identify_stiffness(
    traj: Trajectory, body: BodyParams | None = None, *, n: int = 20001
) -> Identification:
    """Three stiffness values from a trajectory's torque-angle curve (Section V.A)."""
    b = body or BodyParams()
    t = traj.grid(n)
    th, om, al = traj.sample(t)
    torque = inertia_at(t, "left", traj.release_time, b.j_before, b.j_after) * al
    i_fast = int(np.argmax(om))
    neg = np.nonzero(om[:i_fast] <= 0)[0]
    i_push = int(neg[-1]) if neg.size else 0
    t_push = _crossing(t, om, i_push) if neg.size else float(t[0])
    i_rel = int(np.searchsorted(t, traj.release_time))
    if i_rel <= i_push + 2:
        raise InputError(f"{traj.source}: no forward (pushing) motion before the release")
    i_peak = i_push + int(np.argmax(torque[i_push:i_rel]))
    t_peak = _vertex(t, torque, i_peak)
    after = np.nonzero(torque[i_peak:] <= 0)[0]
    if not after.size:
        raise InputError(f"{traj.source}: the torque never turns negative (no braking phase)")
    i_zero = i_peak + int(after[0]) - 1
    t_zero = _crossing(t, torque, i_zero)
    pos = np.nonzero(om[i_zero:] <= 0)[0]
    i_stop = i_zero + int(pos[0]) if pos.size else t.size - 1
    i_min = i_zero + int(np.argmin(torque[i_zero : i_stop + 1]))
    t_min = _vertex(t, torque, i_min)
    windows = ((t_push, t_peak), (t_peak, t_zero), (t_zero, t_min))
    fits = []
    for k, (a, bnd) in enumerate(windows, start=1):
        m = (t >= a) & (t <= bnd)
        if np.count_nonzero(m) < 3:
            raise InputError(f"{traj.source}: phase {k} is too short to fit a stiffness")
        slope, icpt = np.polyfit(th[m], torque[m], 1)
        resid = torque[m] - (slope * th[m] + icpt)
        ss = float(np.sum((torque[m] - torque[m].mean()) ** 2))
        r2 = 1.0 - float(np.sum(resid**2)) / ss if ss > 0 else 1.0
        fits.append(PhaseFit(k, a, bnd, abs(float(slope)), float(slope), r2))
    events = {
        "push_start": t_push,
        "torque_peak": t_peak,
        "torque_zero": t_zero,
        "release": traj.release_time,
        "torque_min": t_min,
    }
    return Identification(tuple(fits), events)
