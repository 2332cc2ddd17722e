"""Every quantity a term or a report can take, from one design's face and its device.

``quantities(problem, face, kin, jt, p, sign)`` returns name -> values at the kinematics'
times (numpy arrays, or CasADi columns when ``p`` holds symbols): the drive's output motion and
torque (vsaopt.compose.designs), its mechanical power, and with a motor the motor's speed, torque,
current, voltage, electrical power and copper loss (vsaopt.compose.motor). One function serves
the NLP, the exact re-evaluation and the histories, so peak values and energies come from the same
quantities (no second, staircase computation).
"""

from __future__ import annotations

import numpy as np

from vsaopt.compose import profile
from vsaopt.compose.motor import motor_side
from vsaopt.compose.phases import jump_pairs, jump_works, stiffness_at
from vsaopt.compose.readings import drive_jump_works

#: the quantities a design of several drives has on ideal drives (vsaopt.compose.paper_designs);
#: with a motor it has every quantity, each drive's motor its own
PAIR_QUANTITIES = ("drive_power", "joint_power", "spring_energy")

#: the motor quantities stacked over the drives (per drive: ``<drive>_<key>``); the rotors'
#: energy is summed (it is one store of the design)
PAIR_MOTOR_KEYS = (
    "motor_speed_rad_per_s",
    "motor_torque_Nm",
    "current_A",
    "voltage_V",
    "electrical_power_W",
    "copper_loss_W",
    "output_torque_Nm",
)


def _stack(parts: list):
    """Per-drive values stacked: numpy (n_drives, m), CasADi a column of n_drives * m."""
    if isinstance(parts[0], np.ndarray):
        return np.vstack(parts)
    import casadi as ca

    return ca.vertcat(*parts)


def drive_ratio(p: dict, name: str):
    """A drive's gear ratio: its own (``ratio_<drive>``) or the design's."""
    return p.get(f"ratio_{name}", p.get("ratio"))


def drive_capstan(face, p: dict, name: str):
    """The radius [m] of the capstan that turns a linear drive's gearhead output (1 on a rotary
    drive: its output is the drive itself)."""
    if name not in face.linear_drives:
        return 1.0
    return p.get(f"capstan_{name}", p.get("capstan", 1.0))


def _pair_motors(train, face, m, p: dict, sign) -> dict:
    """Each drive's motor side (vsaopt.compose.motor.motor_side): a linear drive at position q
    [m] with force F [N] turns its gearhead's output by q / rho at the torque F rho, a rotary
    one directly; stacked over the drives, and per drive by name."""
    per: dict[str, list] = {k: [] for k in PAIR_MOTOR_KEYS}
    out: dict = {}
    rotor = 0.0
    for name, d in m.drives.items():
        rho = drive_capstan(face, p, name)
        ms = motor_side(train, drive_ratio(p, name), d.q_d / rho, d.q_dd / rho, d.tau_o * rho, sign)
        ms["output_torque_Nm"] = d.tau_o * rho
        for k in PAIR_MOTOR_KEYS:
            per[k].append(ms[k])
            out[f"{name}_{k}"] = ms[k]
        rotor = rotor + ms["rotor_energy_J"]
    out |= {k: _stack(v) for k, v in per.items()}
    out["rotor_energy_J"] = rotor
    return out


def _pair(face, kin, jt, p: dict, train=None, sign=None, reading=None) -> dict:
    """The quantities of a design of several drives: each drive's position, rate, force and
    power by name, ``drive_power_W`` stacked over the drives (an activation acts on each drive:
    one drive cannot take another's negative work), each spring's compression and the stack
    ``spring_compression_m`` its range is checked on; ``reading`` the paper's readings
    (vsaopt.compose.readings)."""
    m = face.drives(kin, jt, p, reading) if reading is not None else face.drives(kin, jt, p)
    out = {
        "theta_rad": kin.theta,
        "stiffness_Nm_per_rad": p["k"] + 0.0 * kin.theta,  # constant, in phases or free
        "joint_torque_Nm": jt.tau,
        "joint_power_W": jt.tau * kin.omega,
        "spring_energy_J": m.spring_energy,
    }
    powers = []
    for name, d in m.drives.items():
        out |= {
            f"{name}_position": d.q,
            f"{name}_rate": d.q_d,
            f"{name}_force": d.tau_o,
            f"{name}_power_W": d.tau_o * d.q_d,
        }
        powers.append(d.tau_o * d.q_d)
    out["drive_power_W"] = _stack(powers)
    if "t" in p:  # the drives' exact works where the stiffness steps
        left, right = jump_pairs(p["t"])
        if left.size:
            works = jump_works(face, m, jt, p, left.tolist(), right.tolist())
            if reading is not None:  # the step-work convention
                works = drive_jump_works(reading, m, works, left.tolist(), right.tolist())
            out["drive_jump_work_J"] = _stack(works)
    out |= {f"{name}_compression_m": x for name, x in m.compressions.items()}
    out["spring_compression_m"] = _stack(list(m.compressions.values()))
    if train is not None:
        out |= _pair_motors(train, face, m, p, sign)
    return out


def quantities(problem, face, kin, jt, p: dict, sign) -> dict:
    """name -> values (module docstring); ``p``: the face's parameters and ``ratio``."""
    if "k_knots" in p:  # a free profile: k and dk/dt at each point (vsaopt.compose.profile)
        t = np.asarray(kin.t, float).ravel()
        k, k_dot = profile.at(t, problem.decisions.stiffness_knots_s, p["k_knots"])
        p = p | {"k": k, "c": 1.0 / k, "k_dot": k_dot, "t": t}
    elif "k_phases" in p:  # a stiffness in phases: k at each point (vsaopt.compose.phases)
        t = np.asarray(kin.t, float).ravel()
        k = stiffness_at(t, problem.decisions.stiffness_steps_s, p["k_phases"])
        p = p | {"k": k, "c": 1.0 / k, "t": t}
    if getattr(problem.task, "torque_steps", False) and "t" not in p:  # a release: the drives'
        p = p | {"t": np.asarray(kin.t, float).ravel()}  # jumps (vsaopt.compose.phases)
    if hasattr(face, "drives"):
        return _pair(face, kin, jt, p, problem.device.train, sign, problem.reading)
    d = face.drive(kin, jt, p)
    out = {
        "theta_rad": kin.theta,
        "drive_angle_rad": d.q,
        "drive_speed_rad_per_s": d.q_d,
        "output_torque_Nm": d.tau_o,
        "joint_torque_Nm": jt.tau,
        "drive_power_W": d.tau_o * d.q_d,
        "joint_power_W": jt.tau * kin.omega,
        "spring_energy_J": d.spring_energy,
        "spring_deflection_rad": d.deflection,
    }
    if "t" in p and face.coupling == "series":  # the sea's exact work where the torque steps
        left, right = jump_pairs(p["t"])
        if left.size:
            works = jump_works(face, d, jt, p, left.tolist(), right.tolist())
            works = drive_jump_works(problem.reading, d, works, left.tolist(), right.tolist())
            out["drive_jump_work_J"] = _stack(works)
    train = problem.device.train
    if train is not None:
        out |= motor_side(train, p["ratio"], d.q_d, d.q_dd, d.tau_o, sign)
    return out
