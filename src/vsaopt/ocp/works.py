"""Drive powers, works and objective terms on the collocation mesh (SX).

Per drive and segment (``segment_terms``): the power P = F q' at the transcription's
quadrature points, q' being the rate of q's interpolant (eqs. (20)-(21), (23)-(24)); the
motor's force adds its inertia m a (a: the interpolant's second derivative) and its
power the mechanical losses (vsaopt.physics.losses); the objective's quadrature with its
slacks (vsaopt.ocp.nlp.objective_terms). Across a duplicated node (``jump_terms``) a
drive position may jump: its work follows Model.tuning_work_convention
(vsaopt.core.energy.jump_work). With motor inertia the interpolant's velocity jumps at nodes
are impulses ½ m (v+^2 - v-^2) split at v = 0, the motors starting and ending at rest
(``impulse_terms``).
"""

from __future__ import annotations

from collections.abc import Callable

import casadi as ca
import numpy as np

from vsaopt.core.energy import jump_work
from vsaopt.core.fast_sx import vec
from vsaopt.ocp.collocation import Transcription
from vsaopt.ocp.nlp import Nlp, jump_objective, objective_terms
from vsaopt.ocp.objectives import get_objective
from vsaopt.physics.designs import SegmentDrives, get_design
from vsaopt.physics.losses import (
    ActuatorLosses,
    electrical_power,
    impulse_works,
    loss_power,
    motor_force,
    shaft_power,
)
from vsaopt.physics.model import Model


def _second_term(tr: Transcription, extra, h) -> list:
    """Power of a second work term (position, force) of the same drive."""
    pos, force = extra
    return [f * v for f, v in zip(tr.interval_values(force), tr.rates(pos, h), strict=True)]


def segment_terms(
    nlp: Nlp,
    tr: Transcription,
    sdr: SegmentDrives,
    h,
    si: int,
    objective: str,
    losses: ActuatorLosses,
    p_scale: float,
    out: Callable,
    limits: dict | None = None,
) -> tuple:
    """Objective terms of one segment's drives; returns (objective, velocity ends
    {drive: (v at the first point, v at the last point)} of the drives with inertia).
    ``limits`` {drive: vsaopt.physics.motors.DriveLimits}: the motors' limits as constraints at
    every quadrature point (``motor_limit_constraints``)."""
    obj, v_ends = 0, {}
    for name, (pos, force) in sdr.drives.items():
        ml = losses.for_drive(name)
        rates = tr.rates(pos, h)
        forces = tr.interval_values(force)
        p_mech = [f * v for f, v in zip(forces, rates, strict=True)]
        p_extra = [0, 0, 0][: len(p_mech)]
        if name in sdr.extras:
            p_extra = _second_term(tr, sdr.extras[name], h)
            p_mech = [p + q for p, q in zip(p_mech, p_extra, strict=True)]
        out(f"work_{name}", tr.weighted(p_mech, h))
        for j, p in enumerate(p_mech):
            out(f"P_{name}_{j}", p)
        # the motor force: the spring's plus its inertia m a (vsaopt.physics.losses); the
        # interpolant's velocity jumps at nodes are impulses (impulse_terms)
        f_motor, p_inertia = forces, [0, 0, 0][: len(p_mech)]
        if ml.inertia:
            acc = tr.acceleration(pos, h)
            f_motor = [f + ml.inertia * acc for f in forces]
            if ml.copper and get_objective(objective).electrical:
                f_motor = _lifted(nlp, f_motor, f"fm_{name}{si}", p_scale)
            p_inertia = [ml.inertia * acc * v for v in rates]
            out(f"inertial_{name}", tr.weighted(p_inertia, h))
            v_l, v_r = vec(rates[-1]), vec(rates[0])
            v_ends[name] = (v_r, v_l)
        if limits and name in limits:
            if name in sdr.extras:
                raise ValueError(
                    f"motor limits on drive {name!r}: its second work term (the serial input "
                    "form's tuning reaction) is not a force on the drive; use the output form"
                )
            motor_limit_constraints(nlp, limits[name], f_motor, rates, ml)
        if not ml.is_zero:
            out(f"loss_{name}", tr.weighted([loss_power(v, ml) for v in rates], h))
            pe = [electrical_power(f, v, ml) for f, v in zip(f_motor, rates, strict=True)]
            if ml.gear_efficiency == 1.0:
                copper = [
                    pe_j - f * v - loss_power(v, ml)
                    for pe_j, f, v in zip(pe, f_motor, rates, strict=True)
                ]
            else:  # the gearhead's loss apart from the copper loss
                pm = [motor_force(f, v, ml) * v for f, v in zip(f_motor, rates, strict=True)]
                copper = [pe_j - shaft_power(p, ml) for pe_j, p in zip(pe, pm, strict=True)]
                out(f"gear_{name}", tr.weighted([shaft_power(p, ml) - p for p in pm], h))
            out(f"copper_{name}", tr.weighted(copper, h))
            pe = [p + q for p, q in zip(pe, p_extra, strict=True)]
        else:
            pe = p_mech
        for j, p in enumerate(pe):
            out(f"Pe_{name}_{j}", p)
        # the motor supplies the spring's power plus its own mechanical losses (b v^2 +
        # smoothed Coulomb) and inertial power: mechanical objectives count all
        p_motor = (
            p_mech
            if ml.is_zero
            else [
                p + loss_power(v, ml) + q for p, v, q in zip(p_mech, rates, p_inertia, strict=True)
            ]
        )
        for j, p in enumerate(p_motor):
            out(f"Pm_{name}_{j}", p)
        obj = obj + objective_terms(
            nlp, objective, p_motor, pe, ml, h, tr, p_scale, f"s_{name}{si}"
        )
    return obj, v_ends


def _lifted(nlp: Nlp, exprs: list, tag: str, p_scale: float) -> list:
    """The motor force as variables f = F + m a (one constraint each): the copper loss c f^2
    of an inertial force m a, a second difference of the drive positions over h^2, is
    otherwise a badly scaled term of the Lagrangian's Hessian (measured: entries of 4e11,
    Ipopt's step computation failing). Scale: the power scale over 1 m/s."""
    x, p = ca.vertcat(*nlp.x), ca.vertcat(*nlp.p) if nlp.p else ca.SX(0, 1)
    x0 = np.concatenate(nlp.x0) if nlp.x0 else np.zeros(0)
    p0 = np.concatenate(nlp.p0) if nlp.p0 else np.zeros(0)
    exprs = [vec(e) for e in exprs]
    guesses = ca.Function("f0", [x, p], exprs)(x0, p0)  # the guess's forces, in one call
    guesses = guesses if isinstance(guesses, (list, tuple)) else [guesses]
    out = []
    for j, (e, g) in enumerate(zip(exprs, guesses, strict=True)):
        fv = nlp.var(f"{tag}_{j}", e.numel(), scale=p_scale, x0=np.asarray(g).ravel())
        nlp.con(fv - e, scale=p_scale)
        out.append(fv)
    return out


def motor_limit_constraints(nlp: Nlp, lim, forces: list, rates: list, ml) -> None:
    """The motors' limits (vsaopt.physics.motors.DriveLimits) at the quadrature points: supply
    voltage at both torque estimates, speed, gearhead torque, on the motor force
    f_m = F + m a + friction (vsaopt.physics.losses.motor_force)."""
    for f, v in zip(forces, rates, strict=True):
        fm = motor_force(f, v, ml)
        for row in lim.voltage_rows(fm, v):
            nlp.con(row, scale=lim.voltage, lb=-lim.voltage, ub=lim.voltage)
        nlp.con(v, scale=lim.speed_max, lb=-lim.speed_max, ub=lim.speed_max)
        nlp.con(fm, scale=lim.force_max, lb=-lim.force_max, ub=lim.force_max)


def jump_terms(
    nlp: Nlp, b: int, left: dict, right: dict, spec, model: Model, e_scale: float, out: Callable
):
    """Objective terms of the drives' jumps across the duplicated node after segment b."""
    losses = spec.losses or ActuatorLosses()
    conv = model.tuning_work_convention
    obj = 0
    for name in left["drives"]:
        pos_l, f_l = (vec(v)[-1] for v in left["drives"][name])
        pos_r, f_r = (vec(v)[0] for v in right["drives"][name])
        exact = get_design(spec.design).ocp_exact_jump(name, left, right, model)
        w = jump_work(conv, f_l, f_r, pos_r - pos_l, exact)
        if name in left["extras"]:
            c_l, g_l = (vec(v)[-1] for v in left["extras"][name])
            c_r, g_r = (vec(v)[0] for v in right["extras"][name])
            # path: k steps at the left torque (exact = g_l * dc), as in vsaopt.closed_form.evaluate
            w = w + jump_work(conv, g_l, g_r, c_r - c_l, g_l * (c_r - c_l))
        out(f"jump_{name}", w)
        obj = obj + jump_objective(
            nlp, spec.objective, w, losses.for_drive(name), e_scale, f"j_{name}{b}"
        )
    return obj


def velocity_continuity(nlp: Nlp, segs: list, losses: ActuatorLosses) -> None:
    """A motor with inertia and copper loss cannot change its velocity instantly: an
    impulse m dv in a time tau costs c (m dv / tau)^2 tau of copper loss, unbounded as tau
    goes to 0, so under ``electrical`` the drives' interpolated velocities are continuous
    at every node and zero at both ends (the motors start and stop at rest). Velocities
    that are data (the serial output drive along an imposed motion) are left as they are:
    their jumps are the interpolant's O(h^2) mismatches, counted as impulses."""
    ends = [s["sx"]["v_ends"] for s in segs]
    for name in ends[0]:
        ml = losses.for_drive(name)
        if not (ml.inertia and ml.copper):
            continue
        rows = []
        for i, e in enumerate(ends):
            v_first, v_last = e[name]
            nv = v_last.numel()
            if nv > 1:
                rows.append(v_last[0 : nv - 1] - v_first[1:nv])
            if i + 1 < len(ends):
                rows.append(v_last[nv - 1] - ends[i + 1][name][0][0])
        rows += [ends[0][name][0][0], ends[-1][name][1][-1]]
        expr = ca.vertcat(*rows)
        free = [expr[j] for j in range(expr.numel()) if not nlp.is_data(expr[j])]
        if free:
            nlp.con(ca.vertcat(*free), scale=1.0)


def impulse_terms(
    nlp: Nlp, segs: list, objective: str, losses: ActuatorLosses, e_scale: float, out: Callable
):
    """Objective terms of the motors' impulses: velocity jumps at every node (inside and
    between segments), the start from rest and the stop at rest."""
    obj = 0
    ends = [s["sx"]["v_ends"] for s in segs]
    for name in ends[0]:
        m = losses.for_drive(name).inertia
        inside, between = [], []
        for i, e in enumerate(ends):
            v_first, v_last = e[name]
            nv = v_last.numel()
            if nv > 1:
                inside.append(impulse_works(v_last[0 : nv - 1], v_first[1:nv], m))
            if i + 1 < len(ends):
                between.append(impulse_works(v_last[nv - 1], ends[i + 1][name][0][0], m))
        v0, v1 = ends[0][name][0][0], ends[-1][name][1][-1]
        w = ca.vertcat(
            impulse_works(0 * v0, v0, m), *inside, *between, impulse_works(v1, 0 * v1, m)
        )
        out(f"impulse_{name}", w)
        obj = obj + jump_objective(nlp, objective, w, losses.for_drive(name), e_scale, f"i_{name}")
    return obj
