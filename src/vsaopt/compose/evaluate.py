"""The exact re-evaluation of one design at its decided parameters: numpy, exact signs.

On a mesh four times finer than the NLP's (its own Simpson points), the same quantities
(vsaopt.compose.quantities) and terms (vsaopt.compose.terms) are evaluated with exact signs, and
the report's figures are taken from them: the energies (the headline: the supply's energy with a
motor, P+ - r P-; the positive drive work for ideal drives; never the net work alone; a one-way
task's spring-energy debt added, vsaopt.compose.terms.spring_debt), RMS and
peak values, the device's limits with their margins, the spring's deflection, and the energy
identity of an ideal drive (net drive work = link work + the spring's energy change).
"""

from __future__ import annotations

import math

import numpy as np

from vsaopt.compose.motor import exact_sign
from vsaopt.compose.quantities import quantities
from vsaopt.compose.spring_sizing import size_pair
from vsaopt.compose.task import quadrature
from vsaopt.compose.terms import activate, integral, spring_debt, term_value

#: the scalar metrics a report may name (a sweep's curves, a calibration's target): those
#: ``metrics`` writes, the objective first
SCALARS = (
    "objective",
    "energy_J",
    "net_drive_work_J",
    "positive_drive_work_J",
    "link_work_J",
    "spring_energy_change_J",
    "spring_energy_debt_J",
    "energy_identity_residual_J",
    "peak_drive_power_W",
    "peak_joint_torque_Nm",
    "peak_output_torque_Nm",
    "peak_spring_energy_J",
    "max_spring_deflection_rad",
    "positive_electrical_J",
    "net_electrical_J",
    "copper_loss_J",
    "rms_current_A",
    "peak_current_A",
    "peak_motor_torque_Nm",
    "peak_electrical_power_W",
)
#: the re-evaluation's mesh, as a multiple of the NLP's intervals
REFINE = 4
#: a limit counts as held when its margin is at least this (between-point overshoot of a
#: limit held at the NLP's points: 0.1 % of the limit)
MARGIN_TOL = -1e-3


def grid_values(problem, face, p: dict, intervals: int) -> tuple[np.ndarray, np.ndarray, dict]:
    """(t, Simpson weights, quantities) on ``intervals`` equal intervals of the window."""
    t, w = quadrature(problem.task, intervals)
    kin = problem.task.kinematics(t)
    jt = problem.task.joint_torque(kin)
    return t, w, quantities(problem, face, kin, jt, p, exact_sign)


def kin_omega(problem, t: np.ndarray) -> np.ndarray:
    return problem.task.kinematics(np.asarray(t, float)).omega


def _rms(x: np.ndarray, w: np.ndarray) -> float:
    """The RMS over the window; of a design of several drives (rows), the largest drive's."""
    x2 = np.atleast_2d(np.asarray(x, float))
    return math.sqrt(max(float(np.max(x2 * x2 @ w)) / float(np.sum(w)), 0.0))


def limits(problem, q: dict, w: np.ndarray) -> dict:
    """Each device limit: its value along the motion, the limit and the margin 1 - value/limit
    (the gearheads' output torque: n units carry n times one unit's limit)."""
    train = problem.device.train
    if train is None:
        return {}
    mo, ge = train.motor, train.gearhead
    rows = {
        "voltage_V": (float(np.max(np.abs(q["voltage_V"]))), mo.supply_voltage_V),
        "peak_current_A": (float(np.max(np.abs(q["current_A"]))), mo.max_current_A),
        "rms_current_A": (_rms(q["current_A"], w), mo.continuous_current_A),
        "motor_speed_rad_per_s": (
            float(np.max(np.abs(q["motor_speed_rad_per_s"]))),
            min(mo.max_speed_rad_per_s, ge.max_input_speed_rad_per_s),
        ),
        "peak_output_torque_Nm": (
            float(np.max(np.abs(q["output_torque_Nm"]))),
            train.count * ge.intermittent_torque_Nm,
        ),
        "rms_output_torque_Nm": (
            _rms(q["output_torque_Nm"], w),
            train.count * ge.continuous_torque_Nm,
        ),
    }
    out = {}
    for name, (value, limit) in rows.items():
        if math.isfinite(limit):
            out[name] = {"value": value, "limit": limit, "margin": 1.0 - value / limit}
    return out


def springs(face, q: dict) -> dict:
    """A design of several drives: its springs' least and largest compression against the range
    where they push and their law holds (vsaopt.compose.paper_designs), with the margins
    (x_min - x_push) / span and 1 - x_max / x_range."""
    if "spring_compression_m" not in q:
        return {}
    lo, hi = face.spring_range_m
    x = np.asarray(q["spring_compression_m"], float)
    least, most = float(np.min(x)), float(np.max(x))
    return {
        "spring_pushing_m": {"value": least, "limit": lo, "margin": (least - lo) / (hi - lo)},
        "spring_range_m": {"value": most, "limit": hi, "margin": 1.0 - most / hi},
    }


def metrics(problem, face, p: dict, intervals: int) -> dict:
    """Everything a report states of one design at parameters p (module docstring)."""
    t, w, q = grid_values(problem, face, p, intervals)
    pd = q["drive_power_W"]  # (m,), or (n_drives, m): each drive's positive work counts
    jw = np.asarray(q.get("drive_jump_work_J", 0.0), float)  # at stiffness steps
    out = {
        "link_work_J": float(w @ q["joint_power_W"]),
        "positive_drive_work_J": integral(w, np.maximum(pd, 0.0))
        + float(np.sum(np.maximum(jw, 0))),
        "net_drive_work_J": integral(w, pd) + float(np.sum(jw)),
        "peak_drive_power_W": float(np.max(np.abs(pd))),
    }
    if "output_torque_Nm" in q:
        out["peak_output_torque_Nm"] = float(np.max(np.abs(q["output_torque_Nm"])))
    out["peak_joint_torque_Nm"] = float(np.max(np.abs(q["joint_torque_Nm"])))
    if "spring_deflection_rad" in q and "stiffness" in face.parameters:
        out["max_spring_deflection_rad"] = float(np.max(np.abs(q["spring_deflection_rad"])))
    if "stiffness" in face.parameters:
        out["peak_spring_energy_J"] = float(np.max(q["spring_energy_J"]))
    if "max_spring_deflection_rad" in out and np.ndim(p["k"]) == 0:  # an ideal linear spring
        out["spring_sizing"] = size_pair(float(p["k"]), out["max_spring_deflection_rad"])
    de = float(q["spring_energy_J"][-1] - q["spring_energy_J"][0])
    out["spring_energy_change_J"] = de
    out["energy_identity_residual_J"] = out["net_drive_work_J"] - out["link_work_J"] - de
    if problem.device.train is not None:
        pe = q["electrical_power_W"]
        r = problem.device.regen_efficiency
        out |= {  # each drive's supply (rows of a design of several drives) summed
            "energy_J": integral(w, activate(pe, "net", r)),
            "positive_electrical_J": integral(w, np.maximum(pe, 0.0)),
            "net_electrical_J": integral(w, pe),
            "copper_loss_J": integral(w, q["copper_loss_W"]),
            "rms_current_A": _rms(q["current_A"], w),
            "peak_current_A": float(np.max(np.abs(q["current_A"]))),
            "peak_motor_torque_Nm": float(np.max(np.abs(q["motor_torque_Nm"]))),
            "peak_electrical_power_W": float(np.max(np.abs(pe))),
        }
    else:
        out["energy_J"] = out["positive_drive_work_J"]
    if "motor_speed_rad_per_s" in q:
        om = np.atleast_2d(np.abs(q["motor_speed_rad_per_s"]))  # the fastest drive's
        out["drive_speed_at_ends_rad_per_s"] = [float(np.max(om[:, 0])), float(np.max(om[:, -1]))]
        peak = max(float(np.max(np.abs(kin_omega(problem, t)))), 1e-12)
        ends = np.abs(kin_omega(problem, np.array([t[0], t[-1]])))
        out["joint_at_rest_at_ends"] = bool(np.max(ends) <= 1e-6 * peak)  # spline round-off
    one_way = not problem.task.periodic
    out["spring_energy_debt_J"] = spring_debt(q) if one_way else 0.0
    out["energy_J"] += out["spring_energy_debt_J"]
    out["terms"] = {tm.label: term_value(tm, q, w, problem.device, one_way) for tm in problem.terms}
    out["objective"] = sum(
        tm.weight * out["terms"][tm.label] for tm in problem.terms if tm.mode == "cost"
    )
    lim = limits(problem, q, w) | springs(face, q)
    out["limits"] = lim
    bad = [n for n, v in lim.items() if v["margin"] < MARGIN_TOL]
    bad += [
        tm.label
        for tm in problem.terms
        if tm.mode == "constraint" and out["terms"][tm.label] > tm.bound * (1 + 1e-3) + 1e-9
    ]
    out["violations"] = bad
    out["valid"] = not bad
    return out


def histories(problem, face, p: dict, intervals: int) -> dict:
    """Time histories on the quadrature's points of ``intervals`` intervals: t, the joint's
    speed, every quantity, and the running works of the paper's Figs. 11 and 13: the drives'
    total power, their work W_in (each drive's exact work where it jumps, a stiffness step or
    the release, added at the jump), the link work W_out and the energy stored W_in - W_out
    (vsaopt.compose.terms.cumulative: their last values are the quadrature's)."""
    from vsaopt.compose.phases import jump_pairs
    from vsaopt.compose.terms import cumulative

    t, _, q = grid_values(problem, face, p, intervals)
    kin = problem.task.kinematics(t)
    out = {"t_s": t, "omega_rad_per_s": kin.omega, "alpha_rad_per_s2": kin.alpha}
    for k, v in q.items():
        v = np.asarray(v, float)
        if v.ndim == 1:  # a stack over several drives is written drive by drive
            out[k] = v
    power = np.atleast_2d(np.asarray(q["drive_power_W"], float)).sum(axis=0)
    work = cumulative(t, power)
    if "drive_jump_work_J" in q:
        jumps = np.atleast_2d(np.asarray(q["drive_jump_work_J"], float)).sum(axis=0)
        _, right = jump_pairs(t)
        for i, w in zip(right, jumps, strict=True):
            work[i:] += w
    out["total_drive_power_W"] = power
    out["drive_work_J"] = work
    out["link_work_J"] = cumulative(t, q["joint_power_W"])
    out["stored_energy_J"] = work - out["link_work_J"]
    return out
