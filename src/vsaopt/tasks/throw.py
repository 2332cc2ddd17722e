"""Reconstruction of the fast-throw elbow trajectory (Section V, Fig. 7).

The data of the paper's ref. [13] are not available. The throw is rebuilt as the paper
reads its own Fig. 8: in each pushing/braking phase the joint torque T = J*theta_dd
(eq. (12)) is a linear function of the angle whose slope is the Table I stiffness, and
the forearm obeys J*theta_dd = T. Each phase is then a closed-form solution
(cosh for phase 1, whose torque grows with the angle; cos for phases 2 and 3):

* loading (0 .. t_push): from rest, a backward (flexion) motion whose acceleration is a
  cubic, ending with theta_d = 0 and the torque T0 that starts phase 1;
* phase 1 (t_push .. t_peak): T = T0 + k1*(theta - theta_push), J = J_before;
* phase 2 (t_peak .. t_zero): T = T_peak - k2*(theta - theta_peak), until T = 0. t_zero
  is *computed*, not imposed: with the paper's numbers it falls ~9.5 ms before release,
  matching "power positive until approximately 0.01 s before the release" (Fig. 12);
* phase 3 (t_zero .. t_min): T = -k3*(theta - theta_zero), a tension spring; at the
  release the inertia drops to J_after with theta, theta_d and T continuous;
* settling (t_min .. t_rest): the braking torque returns linearly in time to zero and the
  forearm reaches rest; its duration follows from momentum, 2*J_after*theta_d/|T_min|.

Where the window ends is a named choice of the reconstruction (``window_end``), since the
paper's data window is not stated and the joint torque at its end enters the energies
(vsaopt.studies.readings):

* ``rest``: as above; the window ends at t_rest with the forearm at rest and the torque
  relaxed to zero: a rest-to-rest motion, nothing left in the springs' deflection.
* ``stop``: the phase-3 law T = -k3*(theta - theta_zero) keeps acting after the release
  until the forearm's velocity returns to zero (t_stop); the window ends there, at the
  largest braking torque, the follow-through's deflection energy still in the springs.
  ``t_torque_min`` plays no part.
* ``cut``: the ``rest`` motion cut at ``t_window_end`` (after the torque zero, at most
  t_rest): a data window ending inside the braking phase, the forearm still moving and
  the braking torque still acting.

Free parameters: ``release_speed`` (the amplitude; the slopes of Table I are invariant
when the angle is scaled, so the amplitude needs its own anchor: it is the one scalar
calibrated against Table III), ``t_torque_min`` (when the braking torque peaks; not
stated by the paper, assumed) and ``theta_push`` (an angle offset that changes no energy).
The phase laws involve the inertia, so the motion depends on the ball held;
``reference_ball_mass`` builds it with a given ball and holds it (sweeps over the ball).
"""

from __future__ import annotations

import dataclasses
import enum
import itertools
import math
from dataclasses import asdict, dataclass
from typing import Any, ClassVar

import numpy as np

from vsaopt.core.errors import InputError
from vsaopt.core.fields import check_section, choice, custom, is_number, number
from vsaopt.core.params import RELEASE_TIME, TABLE_I_STIFFNESS, BodyParams
from vsaopt.physics.trajectory import Trajectory
from vsaopt.tasks.throw_shape import UNIT_STATES, ThrowShape
from vsaopt.tasks.throw_shape import sample as sample_shape

#: Named endings of the reconstructed window (module docstring).
WINDOW_ENDS = ("rest", "stop", "cut")
#: Physical bounds of the throw (checked at load time).
SPEED_MAX = 500.0  # rad/s: far above any human elbow (~50 rad/s)
ANGLE_MAX = 2 * math.pi  # rad: one turn either way
TIME_MAX = 10.0  # s


class Calibrate(enum.Enum):
    """``throw.release_speed = "calibrate"``: the speed is the result of the baseline's
    calibration (vsaopt.studies.baseline.calibrate_release_speed), not known before it."""

    CALIBRATE = "calibrate"

    def __repr__(self) -> str:
        return repr(self.value)


CALIBRATE = Calibrate.CALIBRATE


def _speed_check(v: Any) -> bool:
    return v == "calibrate" or is_number(v, 0.0, SPEED_MAX)


def _stiffness_check(v: Any) -> bool:
    return isinstance(v, list | tuple) and len(v) == 3 and all(is_number(x, 0.0, 1e5) for x in v)


def _time(default: float, doc: str) -> Any:
    return number(default, doc, hi=TIME_MAX, unit="s")


@dataclass(frozen=True)
class ThrowParams:
    """Settings of the reconstructed throw; times [s], stiffness [Nm/rad], speed [rad/s].

    The [throw] section of a problem's settings (vsaopt.config.settings). ``release_speed`` is
    CALIBRATE until the baseline's calibration gives it; ``reference_ball_mass`` None is
    the body's ball (``"body"`` in a problem file).
    """

    #: The schema's key order (problems/README.md); the fields' order is the documents'.
    SCHEMA_ORDER: ClassVar[tuple[str, ...]] = (
        "t_push",
        "t_peak",
        "t_release",
        "t_torque_min",
        "stiffness",
        "release_speed",
        "reference_ball_mass",
        "theta_push",
        "window_end",
        "t_window_end",
    )

    t_push: float = _time(0.16, "end of the loading motion")
    t_peak: float = _time(0.203, "torque peak (stored energy peak)")
    t_release: float = _time(RELEASE_TIME, "ball release")
    t_torque_min: float = _time(0.230, "braking torque peak (assumed)")
    stiffness: tuple[float, float, float] = custom(
        TABLE_I_STIFFNESS,
        "a list of three numbers > 0 and <= 1e+05 [Nm/rad]",
        _stiffness_check,
        "Table I torque-angle slopes",
        to_toml=list,
        from_toml=lambda v: tuple(float(x) for x in v),
    )
    release_speed: float | Calibrate = custom(
        CALIBRATE,
        f'a number > 0 and <= {SPEED_MAX:g} [rad/s] or "calibrate"',
        _speed_check,
        "elbow speed at release: the amplitude anchor",
        to_toml=lambda v: v.value if isinstance(v, Calibrate) else v,
        from_toml=lambda v: CALIBRATE if v == "calibrate" else float(v),
    )
    theta_push: float = number(
        0.0,
        "angle at the push start",
        lo=-ANGLE_MAX,
        hi=ANGLE_MAX,
        strict=False,
        form="a number in [-2pi, 2pi] [rad]",
    )
    window_end: str = choice(
        "rest",
        WINDOW_ENDS,
        "where the window ends: forearm at rest with the torque relaxed to zero; at the "
        "forearm's stop with the phase-3 law acting; or cut at t_window_end (vsaopt.tasks.throw)",
    )
    t_window_end: float | None = number(
        None,
        'end of the window with window_end = "cut" (in the braking phase)',
        hi=TIME_MAX,
        unit="s",
    )
    reference_ball_mass: float | None = custom(
        None,
        'a number >= 0 and <= 100 [kg] or "body"',
        lambda v: v == "body" or is_number(v, 0.0, 100.0, strict=False),
        "ball mass the motion is reconstructed with (then held); body: body.m_ball",
        to_toml=lambda v: "body" if v is None else v,
        from_toml=lambda v: None if v == "body" else float(v),
    )

    def __post_init__(self) -> None:
        check_section(self, "throw")
        times = ("t_push", "t_peak", "t_release", "t_torque_min")
        if not all(getattr(self, a) < getattr(self, b) for a, b in itertools.pairwise(times)):
            got = ", ".join(f"throw.{t} = {getattr(self, t):g}" for t in times)
            raise InputError(
                "throw times must satisfy t_push < t_peak < t_release < t_torque_min "
                f"[s], got {got}"
            )
        if (self.window_end == "cut") != (self.t_window_end is not None):
            raise InputError(
                'throw.t_window_end [s] is required with throw.window_end = "cut" and only '
                f"then; got window_end = {self.window_end!r}, t_window_end = "
                f"{self.t_window_end!r}"
            )

    @property
    def calibrated(self) -> bool:
        """True once the release speed is a number."""
        return not isinstance(self.release_speed, Calibrate)


def unit_throw(p: ThrowParams, jb: float, ja: float) -> dict:
    """Phase end states of the throw for T0 = 1 Nm (everything is linear in T0)."""
    k1, k2, k3 = p.stiffness
    w1 = math.sqrt(k1 / jb)
    tau1 = p.t_peak - p.t_push
    th_k = (math.cosh(w1 * tau1) - 1.0) / k1
    om_k = math.sinh(w1 * tau1) * w1 / k1
    t_k = math.cosh(w1 * tau1)
    w2 = math.sqrt(k2 / jb)
    tau2 = math.atan2(t_k * w2, k2 * om_k) / w2
    t_zero = p.t_peak + tau2
    if not t_zero < p.t_release:
        raise InputError(
            f"throw: phase 2 ends at {t_zero:.4f} s, after the release; Table I and the "
            "event times are inconsistent"
        )
    th_z = th_k + t_k / k2
    om_z = (t_k * w2 * math.sin(w2 * tau2) + k2 * om_k * math.cos(w2 * tau2)) / k2
    w3b = math.sqrt(k3 / jb)
    tau3 = p.t_release - t_zero
    d_r = om_z / w3b * math.sin(w3b * tau3)
    om_r = om_z * math.cos(w3b * tau3)
    w3a = math.sqrt(k3 / ja)
    tau4 = p.t_torque_min - p.t_release
    d_m = d_r * math.cos(w3a * tau4) + om_r / w3a * math.sin(w3a * tau4)
    om_m = -d_r * w3a * math.sin(w3a * tau4) + om_r * math.cos(w3a * tau4)
    if not om_r > 0 or (p.window_end != "stop" and not om_m > 0):
        raise InputError(
            "throw: the forearm stops before t_torque_min; choose an earlier t_torque_min"
        )
    t_min = -k3 * d_m
    settle = 2.0 * ja * om_m / abs(t_min)
    # phase-3 law continued after the release: theta_d = 0 where tan(w3a*tau) = om_r/(w3a*d_r)
    tau_stop = math.atan2(om_r, w3a * d_r) / w3a
    return {
        "w": (w1, w2, w3b, w3a),
        "th_k": th_k,
        "om_k": om_k,
        "t_k": t_k,
        "t_zero": t_zero,
        "th_z": th_z,
        "om_z": om_z,
        "d_r": d_r,
        "om_r": om_r,
        "d_m": d_m,
        "om_m": om_m,
        "t_min": t_min,
        "t_rest": p.t_torque_min + settle,
        "t_stop": p.t_release + tau_stop,
    }


def reconstruct_throw(
    params: ThrowParams | None = None, body: BodyParams | None = None
) -> Trajectory:
    """The reconstructed fast throw as a Trajectory (closed form in every phase)."""
    p = params or ThrowParams()
    b = body or BodyParams()
    if p.reference_ball_mass is not None:
        # the motion is built with this ball (e.g. the paper's) and then held, whatever
        # ball the actuators later throw with it
        b = dataclasses.replace(b, m_ball=p.reference_ball_mass)
    jb, ja = b.j_before, b.j_after
    u = unit_throw(p, jb, ja)
    k1, k2, k3 = p.stiffness
    w1, w2, w3b, w3a = u["w"]
    tp, tk, tz, tr, tm, te = (
        p.t_push,
        p.t_peak,
        u["t_zero"],
        p.t_release,
        p.t_torque_min,
        u["t_rest"],
    )
    if p.window_end == "stop":
        # the phase-3 law acts to the forearm's stop: no settling piece
        tm = te = u["t_stop"]
    t_end = te
    if p.window_end == "cut":
        if not tz < p.t_window_end <= te:
            raise InputError(
                f"throw.t_window_end must lie in the braking phase, ({tz:.6g}, {te:.6g}] s "
                f"(after the torque zero, at most the rest); got {p.t_window_end:.6g}"
            )
        t_end = p.t_window_end
    if not p.calibrated:
        raise InputError(
            'throw.release_speed is "calibrate": calibrate it first (vsaopt.studies.baseline)'
        )
    t0 = p.release_speed / u["om_r"]  # the torque at push start [Nm] that gives release_speed
    a0 = t0 / jb
    th_start = p.theta_push + a0 * tp**2 / 20.0
    settle = te - tm

    shape = ThrowShape(
        tp,
        tk,
        tz,
        tr,
        tm,
        settle,
        (k1, k2, k3),
        jb,
        ja,
        (w1, w2, w3b, w3a),
        **{key: u[key] for key in UNIT_STATES},
        stop=p.window_end == "stop",
    )

    def sampler(t: np.ndarray, side: str):
        return sample_shape(shape, t, side, t0=t0, theta_push=p.theta_push, th_start=th_start)

    events = {
        "push_start": tp,
        "torque_peak": tk,
        "torque_zero": tz,
        "release": tr,
        "torque_min": tm,
        "stop" if p.window_end == "stop" else "rest": te,
    }
    events = {k: v for k, v in events.items() if v <= t_end}
    record = asdict(p) | {"torque_at_push_start_Nm": t0, "t_end": t_end}
    return Trajectory(
        0.0, t_end, tr, sampler, source="reconstructed-throw", events=events, parameters=record
    )
