"""A point-to-point task: from rest at one angle to rest at another within a duration, the motion
decided.

The motion is a polynomial in the normalised time s = (t - t0)/T that is at rest at both ends
to its fourth derivative, so that a series spring's motor side, q = theta + c tau with tau's
first two derivatives, is at rest there too (a drive that starts spinning would take its
rotors' kinetic energy from before the move):

    theta(s) = theta_a + D (b(s) + s^5 (1 - s)^5 sum_j c_j P_j(2 s - 1)),
    b(s) = 126 s^5 - 420 s^6 + 540 s^7 - 315 s^8 + 70 s^9,

with D = theta_b - theta_a and P_j the Legendre polynomials (j = 0 .. n-1). c = 0 is the
smoothest such move; the n coefficients c are the motion's decisions (a direct transcription of
the motion by a polynomial basis, as pseudospectral methods do). theta and its derivatives up to
the fourth are affine in c at any time, so the same task serves the NLP (c symbolic) and every
evaluation (c fixed, ``fixed``). The body and its torque are those of vsaopt.compose.task.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.polynomial import Polynomial
from numpy.polynomial import legendre as leg

from vsaopt.compose.task import Body, Kinematics, body_torque

#: the blend at rest to the fourth derivative at both ends, and the weight s^5 (1 - s)^5 that
#: keeps the basis there
_BLEND = Polynomial([0, 0, 0, 0, 0, 126, -420, 540, -315, 70])
_WEIGHT = Polynomial([0, 0, 0, 0, 0, 1]) * Polynomial([1, -1]) ** 5


def _basis(n: int) -> list[Polynomial]:
    """The n basis polynomials s^5 (1-s)^5 P_j(2s - 1) in s."""
    out = []
    for j in range(n):
        c = np.zeros(j + 1)
        c[j] = 1.0
        pj = Polynomial(leg.leg2poly(c))  # P_j(x)
        out.append(_WEIGHT * pj(Polynomial([-1.0, 2.0])))
    return out


@dataclass(frozen=True)
class PointToPoint:
    """Rest at theta_a [rad] at t = 0 to rest at theta_b at t = duration [s] (module docstring);
    ``coefficients`` None: decided; a tuple: the motion fixed."""

    theta_a: float
    theta_b: float
    duration: float
    body: Body
    n_motion: int = 6
    coefficients: tuple[float, ...] | None = None
    periodic: bool = False

    @property
    def window(self) -> tuple[float, float]:
        return 0.0, self.duration

    @property
    def inputs(self) -> tuple[str, ...]:
        return ()

    def fixed(self, c) -> PointToPoint:
        """The task with its motion fixed at coefficients c."""
        return replace(self, coefficients=tuple(float(x) for x in c))

    def kinematics(self, t: np.ndarray, c=None) -> Kinematics:
        """theta and its derivatives up to the fourth at times t, for coefficients c (a CasADi
        column in an NLP; default: the fixed ones, or 0, the minimum-jerk move)."""
        if c is None:
            c = np.asarray(self.coefficients or np.zeros(self.n_motion), float)
        s = np.asarray(t, float) / self.duration
        d = self.theta_b - self.theta_a
        basis = _basis(self.n_motion)
        out = []
        for k in range(5):
            scale = d / self.duration**k
            blend = _BLEND.deriv(k)(s) if k else _BLEND(s)
            mat = np.column_stack([(b.deriv(k) if k else b)(s) for b in basis])
            if isinstance(c, np.ndarray):
                val = scale * (blend + mat @ c)
            else:
                import casadi as ca

                val = scale * (ca.DM(blend) + ca.mtimes(ca.DM(mat), c))
            out.append(val + (self.theta_a if k == 0 else 0.0))
        return Kinematics(np.asarray(t, float), *out)

    def joint_torque(self, kin: Kinematics):
        """The torque the body requires (vsaopt.compose.task.body_torque), no external load."""
        zero = 0.0 * kin.theta
        return body_torque(self.body, kin, (zero, zero, zero))

    def load_torque(self, t, theta, omega):
        """b omega + W sin(theta + phi) (the re-simulation's load)."""
        b = self.body
        return b.damping_Nm_s_per_rad * omega + b.gravity_moment_Nm * np.sin(
            theta + b.angle_offset_rad
        )

    def describe(self) -> dict:
        return {
            "kind": "point-to-point",
            "theta_start_rad": self.theta_a,
            "theta_end_rad": self.theta_b,
            "duration_s": self.duration,
            "motion_coefficients": list(self.coefficients) if self.coefficients else None,
            "window_s": list(self.window),
            "periodic": False,
        }
