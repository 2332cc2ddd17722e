"""One face per design of the composed problem: what its drive's output does for a joint motion.

A face maps the task's kinematics (theta, its derivatives) and required torque (tau, tau_d,
tau_dd; vsaopt.compose.task) and the design's parameters (``k`` stiffness [Nm/rad] or ``c``
compliance [rad/Nm], ``theta0`` rest angle [rad]) to the drive's output side: its angle q, rate
q_d, acceleration q_dd and the torque tau_o the drive delivers, with the spring's energy and
deflection. Written with arithmetic only, so the same function runs on numpy arrays and CasADi
symbols.

* ``rigid``: the drive is the joint: q = theta, tau_o = tau.
* ``sea``: a linear spring of compliance c between the drive and the joint (the motor side of
  the paper's eqs. (10), (12) with a constant k): q = theta + c tau, tau_o = tau, energy c tau^2/2.
* ``pea``: the drive on the joint and a linear spring of stiffness k and rest angle theta0 in
  parallel: q = theta, tau_o = tau + k (theta - theta0), energy k (theta - theta0)^2 / 2.

``register`` adds a face (a new design: one module with its face plus this call).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from vsaopt.core.errors import InputError


@dataclass(frozen=True)
class DriveMotion:
    """A drive's output along the task: q [rad], q_d, q_dd, tau_o [Nm], the spring's energy [J]
    and deflection [rad] (0 without a spring)."""

    q: object
    q_d: object
    q_dd: object
    tau_o: object
    spring_energy: object
    deflection: object


class Face(Protocol):
    """What a design gives the composed problem (module docstring)."""

    name: str
    #: the parameters it takes: a subset of ("stiffness", "rest_angle")
    parameters: tuple[str, ...]
    #: "joint": the drive moves with the joint (rigid, pea); "series": through a spring (sea)
    coupling: str

    def drive(self, kin, jt, p: dict) -> DriveMotion: ...


class Rigid:
    name = "rigid"
    parameters: tuple[str, ...] = ()
    coupling = "joint"

    def drive(self, kin, jt, p: dict) -> DriveMotion:
        zero = 0.0 * kin.theta
        return DriveMotion(kin.theta, kin.omega, kin.alpha, jt.tau, zero, zero)


class Sea:
    name = "sea"
    parameters: tuple[str, ...] = ("stiffness",)
    coupling = "series"

    def drive(self, kin, jt, p: dict) -> DriveMotion:
        c = p["c"]
        return DriveMotion(
            kin.theta + c * jt.tau,
            kin.omega + c * jt.tau_d,
            kin.alpha + c * jt.tau_dd,
            jt.tau,
            0.5 * c * jt.tau * jt.tau,
            c * jt.tau,
        )


class Pea:
    name = "pea"
    parameters: tuple[str, ...] = ("stiffness", "rest_angle")
    coupling = "joint"

    def drive(self, kin, jt, p: dict) -> DriveMotion:
        k, th0 = p["k"], p["theta0"]
        d = kin.theta - th0
        return DriveMotion(kin.theta, kin.omega, kin.alpha, jt.tau + k * d, 0.5 * k * d * d, d)


FACES: dict[str, Face] = {}


def register(face: Face) -> Face:
    """Add a face under its name (ValueError if taken)."""
    if face.name in FACES:
        raise ValueError(f"design {face.name!r} has a face already")
    FACES[face.name] = face
    return face


def get_face(name: str) -> Face:
    """The face of a design; InputError naming the designs the composed layout has."""
    try:
        return FACES[name]
    except KeyError:
        raise InputError(
            f"designs: {name!r} has no face in the composed layout (expected one of "
            f"{', '.join(FACES)})"
        ) from None


for _f in (Rigid(), Sea(), Pea()):
    register(_f)
