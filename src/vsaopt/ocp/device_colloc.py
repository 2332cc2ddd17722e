"""The device OCP's building blocks (vsaopt.ocp.device): the springs as design variables,
the compressions' slopes, Hermite-Simpson collocation and its interpolant, and the
gearhead output torque as the OCP limits it."""

from __future__ import annotations

import casadi as ca
import numpy as np

from vsaopt.core.fast_sx import vec
from vsaopt.ocp.nlp import INF, Nlp
from vsaopt.physics.device_springs import SpringElement, conical_bank, linear_pair
from vsaopt.physics.motor_unit import Smoothing, Unit

#: The band of shaft power [W] after a power reversal over which the output torque limit
#: is held at the braking factor (held_torque): 0.5 Nm at 20 rad/s of motor speed, a
#: few ms of a reversal under load.
HOLD_BAND_W = 10.0


#: The seed of the device OCP's drawn starts (start_guess).
START_SEED = 31


def start_guess(start: int, drives: int) -> dict:
    """The initial guess's factors of start ``start`` of a device OCP: start 0 the nominal
    guess (push 0.12 s, braking 0.13 s, motor speed shares 0.35 + 0.2 (i mod 3) of the
    limit, the springs' preload at half their range, wire 3 mm, coil 24 mm, 6 coils);
    every later start draws them from numpy.random.default_rng([START_SEED, start]) (the
    same on every machine; no two starts alike): push 0.10-0.24 s, braking 0.08-0.16 s,
    shares 0.3-0.8 per drive, preload share 0.4-0.9, wire 2-5 mm, spring index 5-10,
    4-12 coils."""
    if start == 0:
        share = [0.35 + 0.2 * (i % 3) for i in range(drives)]
        return {
            "push_s": 0.12,
            "brake_s": 0.13,
            "share": share,
            "preload_share": 0.5,
            "wire_d": 3e-3,
            "coil_D": 24e-3,
            "coils": 6.0,
        }
    rng = np.random.default_rng([START_SEED, start])  # drawn in the order listed
    out = {
        "push_s": float(rng.uniform(0.10, 0.24)),
        "brake_s": float(rng.uniform(0.08, 0.16)),
        "share": [float(x) for x in rng.uniform(0.3, 0.8, drives)],
        "preload_share": float(rng.uniform(0.4, 0.9)),
        "wire_d": float(rng.uniform(2e-3, 5e-3)),
    }
    out["coil_D"] = out["wire_d"] * float(rng.uniform(5.0, 10.0))
    out["coils"] = float(rng.uniform(4.0, 12.0))
    return out


def springs_of(nlp: Nlp, ocp, guess: dict) -> SpringElement | None:
    kind = ocp.design.device_springs
    if kind is None:
        return None
    if kind == "conical-bank":
        top = ocp.spring_mass_budget / conical_bank(1.0).mass
        lo = hi = guess = ocp.spring_count
        if lo is None:
            lo, hi, guess = 1.0, max(1.0, top), min(4.0, max(1.0, top))
        count = nlp.var("spring_count", 1, scale=1.0, lb=lo, ub=hi, x0=guess)
        el = conical_bank(count)
    elif kind == "linear-pair":
        d = nlp.var("wire_d", 1, scale=1e-3, lb=0.5e-3, ub=6.5e-3, x0=guess["wire_d"])
        big = nlp.var("coil_D", 1, scale=1e-2, lb=4e-3, ub=80e-3, x0=guess["coil_D"])
        n = nlp.var("coils", 1, scale=1.0, lb=2.0, ub=30.0, x0=guess["coils"])
        travel = nlp.var("travel", 1, scale=1e-2, lb=2e-3, ub=0.1, x0=0.03)
        x0 = nlp.var("preload", 1, scale=1e-2, lb=0.0, ub=0.1, x0=0.012)
        el = linear_pair(d, big, n, travel, x0)
        nlp.con(x0, scale=1e-2, lb=0.0, ub=INF)
    else:
        raise ValueError(f"unknown spring element {kind!r}")
    for expr, lb, ub in el.size_constraints:
        nlp.con(expr, scale=1.0, lb=lb, ub=ub)
    nlp.con(el.mass, scale=0.1, lb=-INF, ub=ocp.spring_mass_budget)
    return el


class _Zero:
    """A spring element stand-in whose preload is zero (for the compressions' slopes)."""

    preload = 0.0


def slopes(design, drives: tuple[str, ...], r: float) -> tuple[np.ndarray, np.ndarray]:
    """d x_s / d theta and d x_s / d p_d of the design's compressions (affine in both):
    the springs' torque on the joint is sum_s F_s dx_s/dtheta, a drive's reaction
    sum_s F_s dx_s/dp_d (U = sum_s U_s(x_s))."""
    th = ca.SX.sym("th")
    p = ca.SX.sym("p", len(drives))
    xs = design.device_compressions({d: p[i] for i, d in enumerate(drives)}, th, _Zero(), r)
    if not xs:
        return np.zeros(0), np.zeros((0, len(drives)))
    x = ca.vertcat(*xs)
    jac = ca.Function("j", [th, p], [ca.jacobian(x, th), ca.jacobian(x, p)])
    a, b = jac(0.0, np.zeros(len(drives)))
    return np.asarray(a).reshape(-1), np.asarray(b).reshape(len(xs), len(drives))


def held_torque(unit: Unit, i, omega_m, ratio, smooth: Smoothing):
    """The gearhead's output torque as the OCP limits it: G eta_c tau with the efficiency
    factor's switch moved into motoring, eta_c = mean - half tanh((tau omega_m - 3 b) / b),
    b = max(HOLD_BAND_W, the smoothing's power width). Where the exact factor is 1/eta
    (braking) eta_c is within 0.5 % of it, and from a power reversal on it stays near 1/eta
    for about b: where the motor's speed reverses under load the exact output jumps from
    G tau / eta to G eta tau, and a re-simulation (or the device) reverses a little
    earlier or later than the optimum; the band keeps the braking limit over that
    margin. From 6 b of motoring power on eta_c is eta to 1e-5."""
    import casadi as ca

    tau = unit.shaft_torque(i, omega_m, smooth)
    eta, b = unit.efficiency, max(HOLD_BAND_W, smooth.power_W)
    mean, half = 0.5 * (eta + 1.0 / eta), 0.5 * (1.0 / eta - eta)
    return ratio * (mean - half * ca.tanh((tau * omega_m - 3.0 * b) / b)) * tau


def hermite_simpson(nlp: Nlp, x, xd, xc, xdc, h, scale: float) -> None:
    """Hermite-Simpson collocation (separated form): Simpson's rule
    x_{k+1} - x_k = h/6 (x'_k + 4 x'_c + x'_{k+1}) and the Hermite midpoint
    x_c = (x_k + x_{k+1}) / 2 + h/8 (x'_k - x'_{k+1})."""
    x, xd, xc, xdc = vec(x), vec(xd), vec(xc), vec(xdc)
    nlp.con(x[1:] - x[:-1] - h / 6.0 * (xd[:-1] + 4.0 * xdc + xd[1:]), scale=scale)
    nlp.con(xc - 0.5 * (x[:-1] + x[1:]) - h / 8.0 * (xd[:-1] - xd[1:]), scale=scale)


def hermite(x, xd, h, s: float):
    """The cubic Hermite interpolant of node values x and derivatives xd at the share s
    of each interval (the Hermite-Simpson solution between its nodes)."""
    x, xd = vec(x), vec(xd)
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    return h00 * x[:-1] + h10 * h * xd[:-1] + h01 * x[1:] + h11 * h * xd[1:]
