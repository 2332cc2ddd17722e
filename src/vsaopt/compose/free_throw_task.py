"""The throw with its motion decided: the paper's throw as a free motion from rest to rest that
releases the ball at the human's speed (issue 3 item 5 of the kind-based free-throw, composed).

On the reconstruction's window [t0, t1] (vsaopt.compose.throw_task) the elbow angle is the
human throw plus a decided correction, a clamped quintic B-spline on uniform knots (a direct
transcription by a local basis: well conditioned at any number of coefficients),
theta(t) = theta_h(t) + sum_i B_i(t) P_i, whose first five control points are 0 and last five
equal c_0 (the correction's end angle): the correction is at rest to the fourth derivative at
both ends (a series spring's motor side too); the n - 1 control points between are c_1 ..
c_{n-1}. Every derivative is affine in c (the same task serves the NLP, c symbolic, and every
evaluation, c fixed), and c = 0 is the human throw itself: a start that meets every constraint,
from which a design's tracked optimum (its stiffness decided on the human motion) is reachable.
The ball
is released at the human's release time: the inertia drops from J_before to J_after there
(the torque J theta_dd steps; theta and its rates stay continuous), so the window is two smooth
segments (``breaks``; the stiffness steps add theirs). The NLP holds (``constraints``):

* the human release speed at the release, theta_d(t_r) = w (the ball carries off the same
  energy, J_ball w^2 / 2);
* the human throw's range of motion, min theta_h <= theta <= max theta_h, and
  |theta_dd| <= 2 max |theta_dd_h| (the kind-based free throw's bounds), at the quadrature's
  points.

Its start is the human throw (``start_coefficients``: c = 0). The mesh must resolve the knots
(vsaopt.compose.problem: at least 2 intervals per knot span): between coarser points the
spline's oscillations go unseen by the NLP and are paid for in the re-evaluation (80
coefficients on 100 intervals: 401 J in the NLP, 958 J re-evaluated).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from vsaopt.compose.task import Body, JointTorque, Kinematics

#: the bound on |theta_dd| as a multiple of the human throw's peak (the kind-based free throw's)
ACCEL_FACTOR = 2.0


#: the B-spline's degree and the control points held at each end (rest to the 4th derivative)
DEGREE = 5
HELD = 5


def _design(t: np.ndarray, window: tuple[float, float], n: int) -> list[np.ndarray]:
    """d^k theta / dt^k = M_k @ c (plus theta0 for k = 0), k = 0..4: the matrices M_k of the
    module docstring's spline with n coefficients at times t."""
    from scipy.interpolate import BSpline

    t0, t1 = window
    m = n - 1 + 2 * HELD  # control points
    inner = np.linspace(t0, t1, m - DEGREE + 1)
    knots = np.r_[[t0] * DEGREE, inner, [t1] * DEGREE]
    lift = np.zeros((m, n))  # control points from the coefficients
    lift[m - HELD :, 0] = 1.0
    lift[HELD : m - HELD, 1:] = np.eye(n - 1)
    t = np.clip(np.asarray(t, float), t0, t1)
    out = []
    for k in range(5):
        cols = []
        for i in range(m):
            e = np.zeros(m)
            e[i] = 1.0
            b = BSpline(knots, e, DEGREE, extrapolate=False)
            cols.append(np.nan_to_num((b.derivative(k) if k else b)(t)))
        out.append(np.column_stack(cols) @ lift)
    return out


@dataclass(frozen=True)
class FreeThrow:
    """The throw ``base`` (a vsaopt.compose.throw_task.ThrowTask: its window, release, inertias
    and the human motion the bounds come from) with n_motion coefficients decided (module
    docstring); ``coefficients`` a tuple once fixed."""

    base: object
    n_motion: int = 16
    coefficients: tuple[float, ...] | None = None
    #: times where a stiffness steps or a free profile has a knot (vsaopt.compose.phases)
    steps: tuple[float, ...] = ()
    periodic = False

    @property
    def window(self) -> tuple[float, float]:
        return self.base.window

    @property
    def breaks(self) -> tuple[float, ...]:
        """The human throw's smooth pieces (its events), the release, the stiffness's steps."""
        t0, t1 = self.window
        inner = sorted({*self.base.breaks[1:-1], self.release_time, *self.steps} - {t0, t1})
        return (t0, *inner, t1)

    @property
    def events(self) -> dict:
        """The human throw's events (Table I's phases step at its torque peak and zero)."""
        return self.base.events

    @property
    def release_time(self) -> float:
        return self.base.release_time

    @property
    def release_speed(self) -> float:
        return self.base.release_speed

    @property
    def body(self) -> Body:
        return self.base.body

    @property
    def j_after(self) -> float:
        return self.base.j_after

    @property
    def inputs(self) -> tuple[str, ...]:
        return ()

    def fixed(self, c) -> FreeThrow:
        return replace(self, coefficients=tuple(float(x) for x in c))

    def _matrices(self, t: np.ndarray) -> list[np.ndarray]:
        """d^k theta / dt^k = M_k @ c + (theta0 for k = 0), k = 0..4 (``_design``)."""
        return _design(t, self.window, self.n_motion)

    def kinematics(self, t: np.ndarray, c=None) -> Kinematics:
        """theta and its derivatives to the fourth at times t for coefficients c (a CasADi
        column in an NLP; default the fixed ones, or the start's fit)."""
        if c is None:
            c = np.asarray(self.coefficients or self.start_coefficients(), float)
        h = self.base.kinematics(np.asarray(t, float))  # the human throw (its sides at breaks)
        human = (h.theta, h.omega, h.alpha, h.jerk, h.snap)
        out = []
        for k, mat in enumerate(self._matrices(t)):
            if isinstance(c, np.ndarray):
                val = mat @ c
            else:
                import casadi as ca

                val = ca.mtimes(ca.DM(mat), c)
            out.append(val + human[k])
        return Kinematics(np.asarray(t, float), *out)

    def inertia(self, t: np.ndarray) -> np.ndarray:
        """J_before up to the release (its left limit), J_after from it (ThrowTask's)."""
        return self.base.inertia(t)

    def joint_torque(self, kin: Kinematics) -> JointTorque:
        """T = J(t) theta_dd (eq. (12)) and its first two derivatives (J constant on a segment)."""
        j = self.inertia(kin.t)
        if not isinstance(kin.alpha, np.ndarray):
            import casadi as ca

            j = ca.DM(j)
        return JointTorque(j * kin.alpha, j * kin.jerk, j * kin.snap)

    def load_torque(self, t, theta, omega):
        """No load beyond J theta_dd (eq. (12))."""
        return 0.0 * theta

    def _human(self, n: int = 2001) -> Kinematics:
        t0, t1 = self.window
        return self.base.kinematics(np.linspace(t0, t1, n))

    def start_coefficients(self) -> np.ndarray:
        """The human throw itself (c = 0: it meets every constraint)."""
        return np.zeros(self.n_motion)

    def constraints(self, kin, c) -> list[tuple]:
        """(expression, lower, upper) rows the NLP holds (module docstring), scaled to O(1)."""

        h = self._human()
        lo, hi = float(np.min(h.theta)), float(np.max(h.theta))
        amax = ACCEL_FACTOR * float(np.max(np.abs(h.alpha)))
        tr = np.array([self.release_time])
        rel = self.kinematics(tr, c).omega  # theta_d is continuous at the release
        w = self.release_speed
        return [
            (rel / w, 1.0, 1.0),
            ((kin.theta - lo) / (hi - lo), 0.0, 1.0),
            (kin.alpha / amax, -1.0, 1.0),
        ]

    def describe(self) -> dict:
        d = self.base.describe()
        return d | {
            "kind": "throw, motion decided",
            "motion_basis": self.n_motion,
            "motion_coefficients": list(self.coefficients) if self.coefficients else None,
            "bounds": "the human throw's range of motion; |theta_dd| <= "
            f"{ACCEL_FACTOR:g} x its peak; theta_d(release) = {self.release_speed:g} rad/s",
        }
