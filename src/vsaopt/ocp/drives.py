"""The two designs' drives on one mesh segment, as CasADi SX (physics from vsaopt.actuators).

A *drive* is (position, force) at the segment's collocation points: its power is
force * rate of the position's interpolant (vsaopt.ocp.works). Antagonistic (Section
III.A): drives q1, q2 [m], either the closed form of eqs. (8)-(9) in k (``eliminated``)
or algebraic variables with eqs. (6)-(7) as constraints; forces eqs. (20)-(21). Serial
(Section III.B): the tuning drive x (eq. (19) or a variable with eq. (15)), force eq.
(13); the output drive T = J theta_dd (eq. (12)) at theta_out (the paper's eq. (24)) or
at theta_in = theta_out + T/k (eq. (10)), with the compliance reaction -T^2/2 d(1/k)/dt
as a second work term of the tuning drive (``extras``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import casadi as ca

from vsaopt.actuators import antagonistic as ant
from vsaopt.actuators import serial as ser
from vsaopt.evaluate import Model
from vsaopt.ocp.nlp import Nlp


@dataclass
class SegmentDrives:
    """One segment's drives {name: (position, force)} and second work terms {name:
    (position, force)} of the same drives."""

    drives: dict
    extras: dict = field(default_factory=dict)


def antagonistic_drives(
    nlp: Nlp, sd: dict, si: int, th, al, k, kg, spec, model: Model, out: Callable
) -> SegmentDrives:
    """Drives q1, q2 with forces F1, F2 (eqs. (6)-(9), (20), (21)); compressions bounded
    by ``spec.compression_bounds`` when given."""
    law, r, jj = model.law, model.actuator.pulley_radius, sd["J"]
    npt = sd["pts"].size
    if spec.drives == "eliminated":
        q1, q2 = ant.drive_positions(th, al, k, jj, law, r)  # eqs. (8), (9)
    else:
        q1g, q2g = ant.drive_positions(sd["theta"], sd["theta_dd"], kg, jj, law, r)
        q1 = nlp.var(f"q1_{si}", npt, scale=1e-3, x0=q1g)
        q2 = nlp.var(f"q2_{si}", npt, scale=1e-3, x0=q2g)
        nlp.con(ant.link_residual(th, al, q1, q2, jj, law, r), scale=100.0)  # eq. (7)
        nlp.con(ant.torsional_stiffness(q1, q2, law, r) - k, scale=100.0)  # eq. (6)
    f1, f2 = ant.forces(th, q1, q2, law, r)
    x1, x2 = ant.compressions(th, q1, q2, r)
    if spec.compression_bounds is not None:
        lo, hi = spec.compression_bounds
        nlp.con(x1, scale=1e-3, lb=lo, ub=hi)
        nlp.con(x2, scale=1e-3, lb=lo, ub=hi)
    out("x1", x1)
    out("x2", x2)
    out("torque", ant.joint_torque(th, q1, q2, law, r))
    return SegmentDrives({"q1": (q1, f1), "q2": (q2, f2)})


def serial_drives(
    nlp: Nlp, sd: dict, si: int, th, al, k, kg, spec, model: Model, out: Callable
) -> SegmentDrives:
    """Tuning drive x (eqs. (13), (15), (19), (23)) and output drive (eqs. (10), (12),
    (24)) in the form ``model.serial_drive``."""
    law, r, jj = model.law, model.actuator.pulley_radius, sd["J"]
    npt = sd["pts"].size
    elim = spec.drives == "eliminated"
    lo, hi = spec.compression_bounds or (0.0, law.max_compression)
    if elim:
        x = ser.preload(k, law, r)  # eq. (19)
        st = spec.stiffness
        implied = (
            lo <= ser.preload(st.k_min, law, r) and ser.preload(st.k_max, law, r) <= hi
        )  # eq. (19) is monotone in k
        if st.mode == "free" and not implied:
            nlp.con(x, scale=1e-3, lb=lo, ub=hi)
    else:
        x = nlp.var(f"x{si}", npt, scale=1e-3, lb=lo, ub=hi, x0=ser.preload(kg, law, r))
        nlp.con(ser.torsional_stiffness(x, law, r) - k, scale=100.0)  # eq. (15)
    torque = ser.drive_torque(al, jj)  # eq. (12)
    drives = {"tune": (x, ser.tuning_force(x, law))}  # eqs. (13), (23)
    extras = {}
    if model.serial_drive == "input" and elim:
        drives["drive"] = (ser.input_angle(th, torque, k), torque)
    elif model.serial_drive == "input":
        torque_guess = jj * sd["theta_dd"]
        th_in = nlp.var(
            f"theta_in{si}", npt, scale=1.0, x0=ser.input_angle(sd["theta"], torque_guess, kg)
        )
        nlp.con(k * (th_in - th) - torque, scale=100.0)  # eq. (10)
        drives["drive"] = (th_in, torque)
    else:
        drives["drive"] = (th, torque)  # eq. (24) with eq. (12)
    if model.serial_drive == "input":
        # changing the stiffness of the deflected springs works against them: the tuning
        # drive's share -T^2/2 d(1/k), which eq. (13) omits (as in
        # vsaopt.evaluate.evaluate_serial): without it the input form is not conservative
        extras["tune"] = (1.0 / k, ser.compliance_reaction(torque))
    out("x_tune", x)
    out("torque", torque)
    return SegmentDrives(drives, extras)


DESIGN_DRIVES = {"antagonistic": antagonistic_drives, "serial": serial_drives}


def _at(v, i: int):
    """Element i (0 or -1) of a column."""
    return ca.vec(v)[i]


def exact_jump(design: str, name: str, left: dict, right: dict, model: Model):
    """The 'exact' (integral of F dq) work of a drive across a duplicated node."""
    law, r = model.law, model.actuator.pulley_radius
    if design == "antagonistic":
        idx = {"q1": 0, "q2": 1}[name]

        def compression(sx, i):
            dr = sx["drives"]
            return ant.compressions(_at(sx["th"], i), _at(dr["q1"][0], i), _at(dr["q2"][0], i), r)

        xl, xr = compression(left, -1)[idx], compression(right, 0)[idx]
        return law.energy(xr) - law.energy(xl)
    if name == "tune":
        xl, xr = _at(left["drives"]["tune"][0], -1), _at(right["drives"]["tune"][0], 0)
        return ser.tuning_energy(xr, law) - ser.tuning_energy(xl, law)
    if model.serial_drive == "output":
        return 0.0 * _at(left["th"], -1)
    t_lo, t_hi = _at(left["drives"]["drive"][1], -1), _at(right["drives"]["drive"][1], 0)
    return ser.input_drive_jump_work(t_lo, t_hi, _at(left["k"], -1), _at(right["k"], 0))


def spring_energy(design: str, sx: dict, i: int, model: Model):
    """Energy stored in the springs at point i (0 or -1) of a segment [J]."""
    law, r = model.law, model.actuator.pulley_radius
    th, k = _at(sx["th"], i), _at(sx["k"], i)
    dr = sx["drives"]
    if design == "antagonistic":
        return ant.spring_energy(th, _at(dr["q1"][0], i), _at(dr["q2"][0], i), law, r)
    e = ser.tuning_energy(_at(dr["tune"][0], i), law)
    if model.serial_drive == "input":
        e = e + ser.deflection_energy(_at(dr["drive"][1], i), k)
    return e


def torque_jump(left_sd: dict, right_sd: dict) -> tuple:
    """(J- a-, J+ a+) at the duplicated node between two segments."""
    t_l = left_sd["J"] * _at(left_sd["sx"]["al"], -1)
    t_r = right_sd["J"] * _at(right_sd["sx"]["al"], 0)
    return t_l, t_r
