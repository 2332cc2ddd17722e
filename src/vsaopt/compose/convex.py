"""The global optimum where the problem is convex: sea and pea energy as a quadratic.

For an imposed motion, a linear spring, a fixed gear ratio, an efficiency of 1 and full
regeneration, the motor's current i and speed omega_m are affine in the decided variable x
(Bolivar-Nieto, Rezazadeh & Gregg 2019): the sea's compliance c (q = theta + c tau), or the pea's
stiffness k and spring moment m = k theta0 (tau_o = tau + k theta - m). Every term made of
integrals of x-affine quantities and their products is then a quadratic in x:
net electrical energy (R i^2 + k_t omega_m i), copper loss, squared current or torque, net drive
work. J(x) = J0 + g.x + x.H.x/2 is recovered exactly from its values at 1 + n + n(n+1)/2 points
(a quadratic's differences are exact), and minimised in closed form over the stiffness bounds
(the pea's m free): the global optimum of the same quadrature the NLP takes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vsaopt.compose.motor import exact_sign
from vsaopt.compose.nlp import K_REF
from vsaopt.compose.quantities import quantities
from vsaopt.compose.task import quadrature
from vsaopt.compose.terms import is_energy, objective_value

#: (quantity, activation) pairs whose integral is a quadratic in x
QUADRATIC = {
    ("electrical_power", "net"),
    ("copper_loss", "net"),
    ("motor_current", "square"),
    ("motor_torque", "square"),
    ("output_torque", "square"),
    ("drive_power", "net"),
}


@dataclass(frozen=True)
class ConvexOptimum:
    """The global optimum: the design's parameters (the face's p), the objective, H's
    eigenvalues (>= 0: convex) and the variable's bounds hit (if any)."""

    params: dict
    objective: float
    curvature: tuple[float, ...]
    at_bound: bool


def applies(problem, face) -> str | None:
    """None when the convex path applies to this design, else why not (one phrase)."""
    if "stiffness" not in face.parameters:
        return "no spring"
    if hasattr(face, "drives"):
        return "several drives on nonlinear springs (vsaopt.compose.paper_designs)"
    if problem.task.n_motion and problem.task.coefficients is None:
        return "the motion is decided"
    if problem.decisions.stiffness != "constant":
        return "the stiffness is not decided"
    train = problem.device.train
    if train is not None:
        if problem.decisions.gear_ratio is True:
            return "the gear ratio is decided"
        if train.gearhead.efficiency != 1.0:
            return "the gearhead's efficiency is below 1 (its losses switch with the power's sign)"
        if face.coupling == "series" and train.motor.no_load_current_A > 0:
            return "the no-load current's friction switches with the motor speed's sign"
    for t in problem.terms:
        if not problem.task.periodic and is_energy(t):
            return "a one-way task's spring-energy debt, max(0, E0 - E1), is not a quadratic"
        if t.mode != "cost" or t.where != "integral" or (t.quantity, t.activation) not in QUADRATIC:
            return f"term {t.label} is not a quadratic integral"
        if t.quantity == "electrical_power" and problem.device.regen_efficiency != 1.0:
            return "regeneration is below 1 (the supply's energy is not a quadratic)"
    return None


def regen_bound(problem, face) -> ConvexOptimum | None:
    """With regeneration r < 1 the only obstacle: the optimum of the same problem at r = 1, a
    lower bound (P+ - r P- >= P+ - P- at every point, so every objective value is at least its
    value at r = 1, and so is the minimum); None where r = 1 would not make the problem convex."""
    from dataclasses import replace

    if problem.device.train is None or problem.device.regen_efficiency == 1.0:
        return None
    if not all(t.weight > 0 for t in problem.terms):
        return None
    relaxed = replace(problem, device=replace(problem.device, regen_efficiency=1.0))
    if applies(relaxed, face) is not None:
        return None
    return solve_convex(relaxed, face, problem.mesh.intervals)


def _params(face, x: np.ndarray) -> dict:
    if face.coupling == "series":
        return {"c": x[0], "k": 1.0 / x[0] if x[0] else np.inf}
    k = x[0]
    m = x[1] if x.size > 1 else None
    return {"k": k, "m": m}


class _AffinePea:
    """The pea's face with the spring moment m = k theta0 as its variable (tau_o affine)."""

    def __init__(self, face, theta0: float):
        self.face, self.theta0 = face, theta0

    def drive(self, kin, jt, p):
        k, m = p["k"], p["m"]
        th0 = self.theta0
        d = self.face.drive(kin, jt, {"k": k, "theta0": th0 if m is None else 0.0})
        if m is None:
            return d
        return type(d)(d.q, d.q_d, d.q_dd, d.tau_o - m, d.spring_energy, d.deflection)


def solve_convex(problem, face, intervals: int) -> ConvexOptimum:
    """The global optimum of one design (module docstring); ``applies`` must be None."""
    t, w = quadrature(problem.task, intervals)
    kin = problem.task.kinematics(t)
    jt = problem.task.joint_torque(kin)
    d = problem.decisions
    rest_free = face.coupling == "joint" and d.rest_angle
    series = face.coupling == "series"
    n = 2 if rest_free else 1
    ratio = problem.device.train.gearhead.ratio if problem.device.train else None
    shape = face if series else _AffinePea(face, d.rest_angle_rad)
    if series:
        lo, hi = 1.0 / d.stiffness_max_Nm_per_rad, 1.0 / max(d.stiffness_min_Nm_per_rad, 1e-12)
    else:
        lo, hi = d.stiffness_min_Nm_per_rad, d.stiffness_max_Nm_per_rad
    unit = np.array([1.0 / K_REF if series else K_REF, 1.0])[:n]

    def value(x: np.ndarray) -> float:
        p = _params(face, x) | ({"ratio": ratio} if ratio else {})
        q = quantities(problem, shape, kin, jt, p, exact_sign)
        return objective_value(problem.terms, q, w, problem.device, not problem.task.periodic)

    # J on a stencil of unit steps (exact for a quadratic up to rounding)
    x0 = np.zeros(n)
    j0 = value(x0)
    e = np.eye(n) * unit
    jp = np.array([value(x0 + e[i]) for i in range(n)])
    jm = np.array([value(x0 - e[i]) for i in range(n)])
    h = np.zeros((n, n))
    g = np.zeros(n)
    for i in range(n):
        h[i, i] = (jp[i] - 2 * j0 + jm[i]) / unit[i] ** 2
        g[i] = (jp[i] - jm[i]) / (2 * unit[i])
    if n == 2:
        jpp = value(x0 + e[0] + e[1])
        h[0, 1] = h[1, 0] = (jpp - jp[0] - jp[1] + j0) / (unit[0] * unit[1])
    # minimise over x[0] in [lo, hi] (x[1] free: eliminated through its stationarity)
    if n == 2 and h[1, 1] > 0:
        hr = h[0, 0] - h[0, 1] ** 2 / h[1, 1]
        gr = g[0] - h[0, 1] * g[1] / h[1, 1]
    else:
        hr, gr = h[0, 0], g[0]
    x_star = -gr / hr if hr > 0 else (lo if gr > 0 else hi)
    x1 = float(np.clip(x_star, lo, hi))
    x = np.array([x1] + ([-(h[0, 1] * x1 + g[1]) / h[1, 1]] if n == 2 else []))
    objective = j0 + g @ x + 0.5 * x @ h @ x
    if series:
        params = {"c": float(x[0]), "k": 1.0 / float(x[0])}
    else:
        params = {"k": float(x[0]), "theta0": float(x[1] / x[0]) if n == 2 else d.rest_angle_rad}
    return ConvexOptimum(params, float(objective), tuple(np.linalg.eigvalsh(h)), x1 != x_star)
