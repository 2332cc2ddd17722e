"""The task owns the joint torque: a body, an imposed motion, and what the actuator must supply.

The actuator must supply (SI units, theta [rad] positive as the motion file's angle)

    tau(t) = J theta_dd + b theta_d + W sin(theta + phi) + tau_ext(t)

with J the body's inertia about the joint [kg m^2], b a viscous joint damping [Nm s/rad],
W = g * sum(m l) the gravity moment's amplitude [Nm] (phi the angle offset: theta + phi = 0 with
the centre of mass straight below the joint) and tau_ext the external torque of the motion file
(an inverse-dynamics moment; with J = 0 it is the whole required torque).

The motion is represented by a quintic interpolating spline of its samples (periodic when the task
is a cycle; the file's last sample is then the first's repeat, and its mismatch is reported, not
hidden), so theta and its derivatives up to the fourth exist everywhere: the series spring's motor
side needs tau's second derivative (vsaopt.compose.designs).

A release (``task.release_time_s``: the ball leaves the hand at t_r) drops the inertia by the
ball's, J -> J - J_ball, and the gravity moment by its weight's, as the paper's eq. (12) does at
its throw's release (J_total_before -> J_total_after, Section IV). The imposed motion stays
smooth, so the torque steps there by J_ball theta_dd(t_r) (+ W_ball sin(theta + phi)): t_r is a
break of the quadrature (``breaks``), the points before and after it the left and right limits,
and a drive that moves with the torque (a series spring) jumps at a fixed joint state, its exact
work the change of its spring's energy (vsaopt.compose.phases.jump_works).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vsaopt.compose.motion_file import MotionSamples
from vsaopt.compose.terms import simpson


@dataclass(frozen=True)
class Body:
    """The body about the joint: inertia [kg m^2], gravity moment amplitude W = g sum(m l)
    [Nm], angle offset phi [rad], viscous joint damping b [Nm s/rad]."""

    inertia_kg_m2: float
    gravity_moment_Nm: float = 0.0
    angle_offset_rad: float = 0.0
    damping_Nm_s_per_rad: float = 0.0


@dataclass(frozen=True)
class Kinematics:
    """theta and its first four time derivatives at times t [s], each shape (n,)."""

    t: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray
    jerk: np.ndarray
    snap: np.ndarray


@dataclass(frozen=True)
class JointTorque:
    """The torque the actuator must supply and its first two derivatives, each shape (n,)."""

    tau: np.ndarray
    tau_d: np.ndarray
    tau_dd: np.ndarray


def _trig(x):
    """(sin, cos) of x: numpy arrays or CasADi symbols alike."""
    if isinstance(x, np.ndarray | float | int):
        return np.sin(x), np.cos(x)
    import casadi as ca

    return ca.sin(x), ca.cos(x)


def body_torque(b: Body, kin, ext) -> JointTorque:
    """tau, tau_d, tau_dd of the module docstring for kinematics kin (numpy or CasADi) and the
    external torque's value and first two derivatives ``ext``."""
    sin, cos = _trig(kin.theta + b.angle_offset_rad)
    w, J, damp = b.gravity_moment_Nm, b.inertia_kg_m2, b.damping_Nm_s_per_rad
    tau = J * kin.alpha + damp * kin.omega + w * sin
    tau_d = J * kin.jerk + damp * kin.alpha + w * cos * kin.omega
    tau_dd = J * kin.snap + damp * kin.jerk + w * (cos * kin.alpha - sin * kin.omega**2)
    return JointTorque(tau + ext[0], tau_d + ext[1], tau_dd + ext[2])


def _spline(t: np.ndarray, y: np.ndarray, periodic: bool):
    from scipy.interpolate import make_interp_spline

    if periodic:
        return make_interp_spline(t, y, k=5, bc_type="periodic")
    return make_interp_spline(t, y, k=5)


@dataclass(frozen=True)
class ImposedMotion:
    """A task with its motion imposed: the samples, whether it is one cycle, and the body."""

    samples: MotionSamples
    body: Body
    periodic: bool = False
    #: times where a stiffness in phases steps (vsaopt.compose.phases): breaks of the quadrature
    steps: tuple[float, ...] = ()
    #: the ball's release [s] (None: held throughout), and what leaves with it: its inertia
    #: about the joint [kg m^2] and its weight's moment amplitude [Nm] (module docstring)
    release_time: float | None = None
    released_inertia_kg_m2: float = 0.0
    released_moment_Nm: float = 0.0
    #: an imposed motion has no motion coefficients to decide
    n_motion = 0
    coefficients = None
    _theta: object = field(init=False, repr=False, compare=False)
    _torque: object = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        s = self.samples
        th, tq = s.theta, s.torque
        if self.periodic:  # the last sample repeats the first (the cycle's closure)
            th, tq = th.copy(), tq.copy()
            th[-1], tq[-1] = th[0], tq[0]
        object.__setattr__(self, "_theta", _spline(s.t, th, self.periodic))
        object.__setattr__(self, "_torque", _spline(s.t, tq, self.periodic))

    @property
    def window(self) -> tuple[float, float]:
        """[t_start, t_end] [s] (one period when periodic)."""
        return float(self.samples.t[0]), float(self.samples.t[-1])

    @property
    def closure(self) -> dict:
        """How far the file's last sample is from a closed cycle (angle [rad], torque [Nm])."""
        s = self.samples
        return {
            "angle_rad": float(s.theta[-1] - s.theta[0]),
            "torque_Nm": float(s.torque[-1] - s.torque[0]),
        }

    def fixed(self, c) -> ImposedMotion:
        return self

    @property
    def breaks(self) -> tuple[float, ...] | None:
        """The window's ends, the stiffness steps and the release (None without either: one
        smooth piece)."""
        inner = set(self.steps) | ({self.release_time} if self.release_time is not None else set())
        if not inner:
            return None
        return (self.window[0], *sorted(inner), self.window[1])

    @property
    def torque_steps(self) -> bool:
        """Whether the required torque steps inside the window (a release)."""
        return self.release_time is not None

    def _after(self, t) -> np.ndarray:
        """1.0 at the points after the release (its right limit included), else 0.0."""
        t = np.asarray(t, float)
        if self.release_time is None:
            return np.zeros(t.shape)
        tr = self.release_time
        return ((t > tr) | ((t == tr) & right_limits(t))).astype(float)

    def inertia(self, t) -> np.ndarray:
        """J at each time [kg m^2]: the body's, less the ball's after the release."""
        return self.body.inertia_kg_m2 - self.released_inertia_kg_m2 * self._after(t)

    def _body_at(self, t) -> Body:
        b, after = self.body, self._after(t)
        return Body(
            self.inertia(t),
            b.gravity_moment_Nm - self.released_moment_Nm * after,
            b.angle_offset_rad,
            b.damping_Nm_s_per_rad,
        )

    def kinematics(self, t: np.ndarray, c=None) -> Kinematics:
        """theta and its derivatives up to the fourth at times t (inside the window)."""
        d = [self._theta(t, nu=k) for k in range(5)]
        return Kinematics(np.asarray(t, float), *d)

    def joint_torque(self, kin: Kinematics) -> JointTorque:
        """tau, tau_d, tau_dd of the module docstring at the kinematics' times."""
        ext = [self._torque(kin.t, nu=k) for k in range(3)]
        body = self.body if self.release_time is None else self._body_at(kin.t)
        return body_torque(body, kin, ext)

    @property
    def inputs(self) -> tuple[str, ...]:
        """The files the task was read from (never replaced by a run's outputs)."""
        return (self.samples.path,)

    def describe(self) -> dict:
        """The task's summary for the result document."""
        from pathlib import Path

        out = {
            "kind": "motion",
            "file": Path(self.samples.path).name,
            "window_s": list(self.window),
            "periodic": self.periodic,
            "closure": self.closure if self.periodic else None,
            "has_torque": self.samples.has_torque,
        }
        if self.release_time is not None:  # only then has the motion a release at all
            out |= {
                "release_s": self.release_time,
                "released_inertia_kg_m2": self.released_inertia_kg_m2,
                "released_gravity_moment_Nm": self.released_moment_Nm,
            }
        return out

    def load_torque(self, t, theta, omega):
        """The torque the body and the load take at a state, beyond J theta_dd (for the forward
        re-simulation): b omega + W sin(theta + phi) + tau_ext(t) [Nm]."""
        b = self.body if self.release_time is None else self._body_at(np.atleast_1d(t))
        w = b.gravity_moment_Nm if self.release_time is None else float(b.gravity_moment_Nm[0])
        return (
            b.damping_Nm_s_per_rad * omega
            + w * np.sin(theta + b.angle_offset_rad)
            + self._torque(t)
        )


def right_limits(t: np.ndarray) -> np.ndarray:
    """Which points are right limits: at a break of the quadrature the time appears twice, the
    first copy the left limit, the second the right one (``quadrature``)."""
    t = np.asarray(t, float)
    right = np.zeros(t.size, bool)
    right[1:] = t[1:] == t[:-1]
    return right


def quadrature(task, intervals: int) -> tuple[np.ndarray, np.ndarray]:
    """Simpson points and weights of the task's window (vsaopt.compose.terms.simpson): one mesh
    of ``intervals`` equal intervals, or, for a task of smooth segments (``breaks``, e.g. the
    paper's throw, vsaopt.compose.throw_task), each segment its own mesh with a share of the
    intervals by its length (at least 2), a boundary time twice (left then right limit)."""
    breaks = getattr(task, "breaks", None)
    if breaks is None:
        return simpson(*task.window, intervals)
    ts, ws = [], []
    for (a, b), n in zip(_pairs(breaks), _shares(breaks, intervals), strict=True):
        t, w = simpson(a, b, n)
        ts.append(t)
        ws.append(w)
    return np.concatenate(ts), np.concatenate(ws)


def _pairs(breaks) -> list:
    return list(zip(breaks[:-1], breaks[1:], strict=True))


def _shares(breaks, intervals: int) -> list[int]:
    """Each segment's intervals: its share of ``intervals`` by length, at least 2."""
    span = breaks[-1] - breaks[0]
    return [max(2, round(intervals * (b - a) / span)) for a, b in _pairs(breaks)]


def segment_slices(task, intervals: int) -> list[slice]:
    """Where each smooth segment's points lie in ``quadrature(task, intervals)`` (one slice
    for a task without segments)."""
    breaks = getattr(task, "breaks", None)
    if breaks is None:
        return [slice(0, 2 * intervals + 1)]
    out, start = [], 0
    for n in _shares(breaks, intervals):
        out.append(slice(start, start + 2 * n + 1))
        start += 2 * n + 1
    return out


def released(samples, body: Body, t_release: float, periodic: bool, raw_body: dict, where: str):
    """The motion whose ball leaves the hand at task.release_time_s (module docstring): the
    ball is body.payload_kg at payload_distance_m (its inertia m d^2, its weight's moment g m d),
    or, with the default body, the paper's ball (J_ball = m_ball (l_forearm + l_COG_hand)^2,
    Section IV; no weight, as in eq. (12)); InputError naming the key otherwise."""
    from vsaopt.core.errors import InputError
    from vsaopt.core.params import BodyParams

    t0, t1 = float(samples.t[0]), float(samples.t[-1])
    if not t0 < t_release < t1 or periodic:
        raise InputError(
            f"{where}: task.release_time_s must lie inside the motion's window ({t0:g}, {t1:g}) s"
            + (" of a motion that is not periodic" if periodic else "")
        )
    m, d = raw_body.get("payload_kg", 0.0), raw_body.get("payload_distance_m", 0.0)
    if m > 0:
        dj, dw = m * d * d, raw_body.get("gravity_m_s2", 9.81) * m * d
    elif "inertia_kg_m2" not in raw_body:
        dj, dw = BodyParams().j_ball, 0.0
    else:
        raise InputError(
            f"{where}: task.release_time_s: no ball to release (body.inertia_kg_m2 is given: "
            "give the ball as body.payload_kg at body.payload_distance_m)"
        )
    return ImposedMotion(samples, body, False, (), t_release, dj, dw)
