"""Objective terms in numpy: the mesh's quadrature and each term's exact value.

A term is weight x where(activation(quantity)) (vsaopt.compose.problem.Term). The activations:
net x, positive max(x, 0), negative max(-x, 0), absolute |x|, square x^2; for the electrical
power, net is what the supply gives: P+ - r P- with r the regeneration efficiency (the plain
net integral when r = 1). Where: the integral over the window (one cycle when periodic), or the
peak (largest value over the window's points).

The quadrature is Simpson's rule on a uniform mesh of N intervals: 2N+1 points (nodes and
midpoints), weights h/6 (1, 4, 2, 4, ..., 4, 1) * ... (``simpson``). The NLP (vsaopt.compose.nlp)
takes the same points; the re-evaluation takes a mesh four times finer.
"""

from __future__ import annotations

import numpy as np

#: quantity name (schema) -> key in the dict ``quantities`` returns
KEYS = {
    "drive_power": "drive_power_W",
    "joint_power": "joint_power_W",
    "electrical_power": "electrical_power_W",
    "copper_loss": "copper_loss_W",
    "motor_current": "current_A",
    "motor_torque": "motor_torque_Nm",
    "motor_speed": "motor_speed_rad_per_s",
    "voltage": "voltage_V",
    "output_torque": "output_torque_Nm",
    "spring_energy": "spring_energy_J",
}


def simpson(t0: float, t1: float, intervals: int) -> tuple[np.ndarray, np.ndarray]:
    """Points (2N+1,) and Simpson weights (2N+1,) of [t0, t1] in N equal intervals."""
    t = np.linspace(t0, t1, 2 * intervals + 1)
    h = (t1 - t0) / intervals
    w = np.full(t.size, 2.0)
    w[1::2] = 4.0
    w[0] = w[-1] = 1.0
    return t, w * h / 6.0


def activate(x: np.ndarray, activation: str, regen: float | None = None) -> np.ndarray:
    """The activation of values x (exact signs); ``regen`` for the supply's net."""
    if activation == "net":
        if regen is None:
            return x
        return np.maximum(x, 0.0) - regen * np.maximum(-x, 0.0)
    if activation == "positive":
        return np.maximum(x, 0.0)
    if activation == "negative":
        return np.maximum(-x, 0.0)
    if activation == "absolute":
        return np.abs(x)
    if activation == "square":
        return x * x
    raise ValueError(f"unknown activation {activation!r}")


def regen_of(term, device) -> float | None:
    """The regeneration efficiency a term's net activation applies (electrical power only)."""
    if term.quantity == "electrical_power" and term.activation == "net":
        return device.regen_efficiency
    return None


def is_energy(term) -> bool:
    """Whether a term is an energy drawn (the integral of the electrical or drive power, net or
    positive): a one-way move's spring-energy debt is added to it (``spring_debt``)."""
    return (
        term.quantity in ("electrical_power", "drive_power")
        and term.where == "integral"
        and term.activation in ("net", "positive")
    )


def stored_energy(values: dict):
    """The energy the drive holds: its spring's and its rotors' kinetic energy [J]."""
    e = values["spring_energy_J"]
    return e + values["rotor_energy_J"] if "rotor_energy_J" in values else e


def spring_debt(values: dict) -> float:
    """The energy a one-way move takes from its drive's store (spring and rotors):
    max(0, E(start) - E(end)) [J]. A move that ends with less stored than it began with spent
    energy stored before it; restoring it costs at least this much (at a conversion efficiency
    of 1), so it is added to every energy term of a task that is not a cycle."""
    e = np.asarray(stored_energy(values), float)
    return max(float(e[0] - e[-1]), 0.0)


def term_value(term, values: dict, weights: np.ndarray, device, one_way: bool = False) -> float:
    """A term's value (unweighted) from the quantities' values at the quadrature points, with
    the spring-energy debt of a one-way task (``spring_debt``) in an energy term."""
    debt = spring_debt(values) if one_way and is_energy(term) else 0.0
    a = activate(
        np.asarray(values[KEYS[term.quantity]], float), term.activation, regen_of(term, device)
    )
    if term.where == "integral":
        return integral(weights, a) + debt + jumps(term, values)
    return float(np.max(a))


def jumps(term, values: dict) -> float:
    """The activated exact works of the drives' jumps where a stiffness steps (an integral of
    the drive power only; vsaopt.compose.phases), summed over drives and steps."""
    if term.quantity != "drive_power" or "drive_jump_work_J" not in values:
        return 0.0
    return float(np.sum(activate(np.asarray(values["drive_jump_work_J"], float), term.activation)))


def integral(weights: np.ndarray, values: np.ndarray) -> float:
    """The quadrature of values (m,), or of each row of (n_drives, m) summed over the rows."""
    return float(np.sum(np.asarray(values, float) * weights))


def objective_value(terms, values: dict, weights: np.ndarray, device, one_way: bool) -> float:
    """The weighted sum of the cost terms (``one_way``: the task is not a cycle)."""
    return sum(
        t.weight * term_value(t, values, weights, device, one_way)
        for t in terms
        if t.mode == "cost"
    )


def cumulative(t: np.ndarray, f: np.ndarray) -> np.ndarray:
    """The running integral of f from t[0] on the quadrature's points (``simpson`` per smooth
    segment: nodes and midpoints; a repeated time starts a segment, vsaopt.compose.task.
    quadrature): Simpson's rule at each node, h (5 f0 + 8 f1 - f2) / 24 (the quadratic through
    the three points) at each midpoint, so the last value is the quadrature's integral."""
    t, f = np.asarray(t, float), np.asarray(f, float)
    out = np.zeros(t.size)
    starts = [0, *np.nonzero(t[1:] == t[:-1])[0] + 1, t.size]
    total = 0.0
    for a, b in zip(starts[:-1], starts[1:], strict=True):
        out[a] = total
        for i in range(a, b - 2, 2):
            h = t[i + 2] - t[i]
            f0, f1, f2 = f[i], f[i + 1], f[i + 2]
            out[i + 1] = total + h * (5.0 * f0 + 8.0 * f1 - f2) / 24.0
            total += h * (f0 + 4.0 * f1 + f2) / 6.0
            out[i + 2] = total
    return out
