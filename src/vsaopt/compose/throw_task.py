"""The paper's throw as a task of the composed problem: the reconstructed elbow motion of ref. [13]
(vsaopt.tasks.throw, Section V, Fig. 7) and the torque it requires, T = J(t) theta_dd (eq. (12)),
the inertia dropping from J_before to J_after when the ball is released.

The reconstruction is closed form within each of its pieces (loading, three stiffness phases with
the release inside phase 3, settling), and only piecewise smooth across them: at the release the
acceleration jumps (T stays continuous), at each phase boundary the torque's rate does. The task is
therefore a sequence of smooth segments between those events (``breaks``), and the quadrature
(vsaopt.compose.task.quadrature) puts each segment's own Simpson points on it, the boundary times
twice: the first of two equal times is the left limit, the second the right one
(vsaopt.compose.task.right_limits).
theta, theta_d and theta_dd are the reconstruction's exact values; the jerk and the snap (which
a series spring's motor side needs) are the derivatives of a quintic spline of theta_dd on 201
exact samples of each segment (relative error ~1e-9 on these smooth pieces).

The release speed is the reconstruction's amplitude: a setting here (the paper states none; the
kind-based paper-baseline calibrates it against Table III, a step of the paper's layer).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vsaopt.compose.task import Body, JointTorque, Kinematics, right_limits
from vsaopt.core.params import BodyParams
from vsaopt.tasks.throw import ThrowParams, reconstruct_throw

#: exact samples of theta_dd per segment for the spline of its derivatives
SPLINE_SAMPLES = 201


@dataclass(frozen=True)
class ThrowTask:
    """The reconstructed throw at a release speed [rad/s] with the window's ending
    (vsaopt.tasks.throw.WINDOW_ENDS), the paper's body (BodyParams) throwing its ball."""

    release_speed: float
    window_end: str = "rest"
    #: the ball thrown [kg] (None: the paper's, BodyParams) and the ball the motion is
    #: reconstructed with and then held (None: the ball thrown; vsaopt.tasks.throw)
    ball_mass: float | None = None
    motion_ball_mass: float | None = None
    #: times where a stiffness in phases steps (vsaopt.compose.phases): breaks of the quadrature
    steps: tuple[float, ...] = ()
    periodic = False
    n_motion = 0
    coefficients = None
    _traj: object = field(init=False, repr=False, compare=False)
    _splines: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        from scipy.interpolate import make_interp_spline

        traj = reconstruct_throw(
            ThrowParams(
                release_speed=self.release_speed,
                window_end=self.window_end,
                reference_ball_mass=self.motion_ball_mass,
            ),
            self._params,
        )
        object.__setattr__(self, "_traj", traj)
        splines = []
        for a, b in zip(self.breaks[:-1], self.breaks[1:], strict=True):
            ts = np.linspace(a, b, SPLINE_SAMPLES)
            al = traj.sample(ts, "left")[2]
            al[0] = traj.sample(ts[:1], "right")[2][0]  # the segment's own start
            splines.append(make_interp_spline(ts, al, k=5))
        object.__setattr__(self, "_splines", tuple(splines))

    @property
    def _params(self) -> BodyParams:
        """The paper's forearm and hand (Section IV) holding the ball thrown."""
        if self.ball_mass is None:
            return BodyParams()
        return BodyParams(m_ball=self.ball_mass)

    @property
    def body(self) -> Body:
        """The body before the release (the report's inertia); after it: ``j_after``."""
        return Body(self._params.j_before)

    @property
    def j_after(self) -> float:
        return self._params.j_after

    @property
    def release_time(self) -> float:
        return float(self._traj.release_time)

    @property
    def window(self) -> tuple[float, float]:
        return float(self._traj.t_start), float(self._traj.t_end)

    @property
    def breaks(self) -> tuple[float, ...]:
        """The window's ends and every event inside it (module docstring)."""
        t0, t1 = self.window
        inner = sorted({v for v in self._traj.events.values() if t0 < v < t1} | set(self.steps))
        return (t0, *inner, t1)

    @property
    def events(self) -> dict:
        """The reconstruction's events by name [s] (vsaopt.tasks.throw)."""
        return dict(self._traj.events)

    def _segment(self, t: np.ndarray, right: np.ndarray) -> np.ndarray:
        inner = np.asarray(self.breaks[1:-1])
        left_i = np.searchsorted(inner, t, side="left")
        right_i = np.searchsorted(inner, t, side="right")
        return np.where(right, right_i, left_i)

    def fixed(self, c) -> ThrowTask:
        return self

    def kinematics(self, t: np.ndarray, c=None) -> Kinematics:
        """theta and its derivatives to the fourth at times t (module docstring: sides)."""
        t = np.asarray(t, float)
        right = right_limits(t)
        th, om, al = (np.empty(t.size) for _ in range(3))
        for side, mask in (("left", ~right), ("right", right)):
            if mask.any():
                th[mask], om[mask], al[mask] = self._traj.sample(t[mask], side)
        seg = self._segment(t, right)
        jerk, snap = np.empty(t.size), np.empty(t.size)
        for i, sp in enumerate(self._splines):
            m = seg == i
            if m.any():
                jerk[m], snap[m] = sp(t[m], nu=1), sp(t[m], nu=2)
        return Kinematics(t, th, om, al, jerk, snap)

    def inertia(self, t: np.ndarray) -> np.ndarray:
        """J at each time [kg m^2]: J_before up to the release (its left limit), then J_after."""
        t = np.asarray(t, float)
        tr = self.release_time
        after = (t > tr) | ((t == tr) & right_limits(t))
        return np.where(after, self.j_after, self.body.inertia_kg_m2)

    def joint_torque(self, kin: Kinematics) -> JointTorque:
        """T = J(t) theta_dd (eq. (12)) and its first two derivatives (J constant on a segment)."""
        j = self.inertia(kin.t)
        return JointTorque(j * kin.alpha, j * kin.jerk, j * kin.snap)

    def load_torque(self, t, theta, omega):
        """No load beyond J theta_dd (the paper's eq. (12): no gravity, no damping)."""
        return 0.0 * theta

    @property
    def inputs(self) -> tuple[str, ...]:
        return ()

    def describe(self) -> dict:
        return {
            "kind": "throw",
            "source": "the reconstruction of the paper's ref. [13] (vsaopt.tasks.throw)",
            "window_s": list(self.window),
            "release_s": self.release_time,
            "release_speed_rad_per_s": self.release_speed,
            "window_end": self.window_end,
            "ball_mass_kg": self._params.m_ball,
            "motion_ball_mass_kg": self._params.m_ball
            if self.motion_ball_mass is None
            else self.motion_ball_mass,
            "inertia_after_release_kg_m2": self.j_after,
            "events_s": dict(self._traj.events),
            "periodic": False,
        }
