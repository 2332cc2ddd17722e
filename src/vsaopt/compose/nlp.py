"""One design's NLP: the decided parameters, the terms with their slacks, the device's limits.

The motion is imposed, so the drive's and the motor's histories follow from the decided
parameters in closed form (vsaopt.compose.designs, vsaopt.compose.motor): the NLP's unknowns
are the decisions and the slacks of the nonsmooth activations. Decision vector layout
z = [decided parameters (scaled to order one) | term slacks, one block per term].

* stiffness of a sea: its compliance c = z / K_REF (the motor angle is affine in c, the
  electrical energy a convex quadratic in c: vsaopt.compose.convex); of a pea: k = K_REF z;
* a pea's rest angle: theta0 = z [rad]; the gear ratio: G = ratio_max z (a design of several
  drives: one per drive, ``ratio_<drive>``, and a capstan radius per linear drive,
  rho = rho_max z, ``capstan_<drive>``);
* positive / negative / absolute activations: a slack s_j >= x_j (and >= 0, or >= -x_j) at each
  quadrature point, exact at the optimum (the cost decreases with s); a peak: one slack above
  every point's activation;
* a design of several drives (vsaopt.compose.paper_designs) with its stiffness decided: every
  spring's compression within [x_push, x_max] at every point;
* limits (device.limits): |V| <= V_supply, |i| <= I_peak, |omega_m| <= omega_max, |tau_o| <=
  the intermittent gearhead torque at every point; RMS i <= I_cont and RMS tau_o <= the
  continuous gearhead torque over the window.

Signs of power (gearhead efficiency) and motor speed (no-load current friction) are tanh of a
width; vsaopt.compose.solve shrinks the widths until the exact-sign value agrees.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from vsaopt.compose import profile
from vsaopt.compose.quantities import quantities
from vsaopt.compose.task import JointTorque, Kinematics
from vsaopt.compose.terms import KEYS, is_energy, stored_energy

#: scale of a decided stiffness [Nm/rad]
K_REF = 100.0


@dataclass(frozen=True)
class Variable:
    name: str
    lb: float
    ub: float


def decided_variables(problem, face) -> list[Variable]:
    """The decided parameters of one design, in the order of z (module docstring)."""
    d, out = problem.decisions, []
    if "stiffness" in face.parameters and d.stiffness == "free":
        lo, hi = d.stiffness_min_Nm_per_rad, d.stiffness_max_Nm_per_rad
        out += [
            Variable(f"knot_{j}", lo / K_REF, hi / K_REF) for j in range(len(d.stiffness_knots_s))
        ]
    if "stiffness" in face.parameters and d.stiffness == "phases":
        lo, hi = d.stiffness_min_Nm_per_rad, d.stiffness_max_Nm_per_rad
        n = len(d.stiffness_steps_s) + 1
        out += [Variable(f"stiffness_{j}", lo / K_REF, hi / K_REF) for j in range(n)]
    if "stiffness" in face.parameters and d.stiffness == "constant":
        lo, hi = d.stiffness_min_Nm_per_rad, d.stiffness_max_Nm_per_rad
        if face.name == "sea" or face.coupling == "series":
            out.append(Variable("compliance", K_REF / hi, K_REF / max(lo, 1e-12)))
        else:
            out.append(Variable("stiffness", lo / K_REF, hi / K_REF))
    if "rest_angle" in face.parameters and d.rest_angle:
        out.append(Variable("rest_angle", -2 * math.pi, 2 * math.pi))
    if problem.device.train is not None and d.gear_ratio is True:
        lo, hi = problem.device.train.gearhead.ratio_range
        if hasattr(face, "drives"):  # each drive its own ratio
            out += [Variable(f"ratio_{n}", lo / hi, 1.0) for n in face.drive_names]
        else:
            out.append(Variable("ratio", lo / hi, 1.0))
    if problem.device.train is not None and d.capstan_radius and hasattr(face, "drives"):
        lo, hi = problem.device.capstan_range_m
        out += [Variable(f"capstan_{n}", lo / hi, 1.0) for n in face.linear_drives]
    if motion_decided(problem):
        out += [
            Variable(f"motion_{j}", -MOTION_BOUND, MOTION_BOUND)
            for j in range(problem.task.n_motion)
        ]
    return out


#: bound on a motion coefficient (vsaopt.compose.point_to_point; the basis peaks at 1/1024)
MOTION_BOUND = 2000.0


def motion_decided(problem) -> bool:
    """Whether the task's motion is decided (a point-to-point move not yet fixed)."""
    return problem.task.n_motion > 0 and problem.task.coefficients is None


def motion_start(problem) -> list[float]:
    """A decided motion's start coefficients: the task's own (``start_coefficients``, e.g. the
    free throw's fit of the human one), else 0 (a point-to-point's minimum-jerk move)."""
    if not motion_decided(problem):
        return []
    own = getattr(problem.task, "start_coefficients", None)
    return [float(x) for x in own()] if own else [0.0] * problem.task.n_motion


def fixed_problem(problem, values: dict):
    """The problem with its motion fixed at the decided coefficients (itself if imposed)."""
    from dataclasses import replace

    if not motion_decided(problem):
        return problem
    c = [values[f"motion_{j}"] for j in range(problem.task.n_motion)]
    return replace(problem, task=problem.task.fixed(c))


def parameters(problem, face, values: dict) -> dict:
    """The face's parameters and the gear ratio from decided values by name (numbers or symbols)
    and the problem's data for the others."""
    d = problem.decisions
    p: dict = {}
    if "stiffness" in face.parameters and d.stiffness == "free":
        # a free profile (vsaopt.compose.profile): the quantities take k and dk/dt at each point
        n = len(d.stiffness_knots_s)
        p["k_knots"] = tuple(values[f"knot_{j}"] * K_REF for j in range(n))
    elif "stiffness" in face.parameters and d.stiffness_knot_values_Nm_per_rad is not None:
        p["k_knots"] = d.stiffness_knot_values_Nm_per_rad  # imposed (vsaopt.compose.phases)
    elif "stiffness" in face.parameters and (
        d.stiffness == "phases" or d.stiffness_phases_Nm_per_rad
    ):
        # one stiffness per phase (vsaopt.compose.phases): the quantities take k at each point
        n = len(d.stiffness_steps_s) + 1
        p["k_phases"] = (
            tuple(values[f"stiffness_{j}"] * K_REF for j in range(n))
            if d.stiffness == "phases"
            else d.stiffness_phases_Nm_per_rad
        )
    elif "stiffness" in face.parameters:
        if "compliance" in values:
            p["c"] = values["compliance"] / K_REF
            p["k"] = 1.0 / p["c"]
        elif "stiffness" in values:
            p["k"] = values["stiffness"] * K_REF
            p["c"] = 1.0 / p["k"]
        else:
            p["k"] = d.stiffness_Nm_per_rad
            p["c"] = 1.0 / p["k"]
    if "rest_angle" in face.parameters:
        p["theta0"] = values.get("rest_angle", d.rest_angle_rad)
    if hasattr(face, "drives"):  # the paper's designs: springs in parallel on each side
        p["springs"] = problem.device.spring_count
    train = problem.device.train
    if train is not None:
        hi = train.gearhead.ratio_range[1]
        if "ratio" in values:
            p["ratio"] = values["ratio"] * hi
        else:
            p["ratio"] = train.gearhead.ratio
        if hasattr(face, "drives"):  # the paper's designs: a ratio and a capstan per drive
            base = p.pop("ratio")
            fixed = problem.device.drive_ratios or (base,) * len(face.drive_names)
            for name, r in zip(face.drive_names, fixed, strict=True):
                key = f"ratio_{name}"
                p[key] = values[key] * hi if key in values else r
            top = problem.device.capstan_range_m[1]
            for name in face.linear_drives:
                key = f"capstan_{name}"
                p[key] = values[key] * top if key in values else problem.device.capstan_radius_m
    return p


def physical(problem, face, p: dict) -> dict:
    """The parameters a report states: stiffness [Nm/rad], rest angle [rad], gear ratio."""
    out = {}
    if "k_knots" in p:
        ks = [float(k) for k in p["k_knots"]]
        out["stiffness_range_Nm_per_rad"] = [min(ks), max(ks)]
    elif "k_phases" in p:
        out["stiffness_phases_Nm_per_rad"] = [float(k) for k in p["k_phases"]]
    elif "stiffness" in face.parameters:
        out["stiffness_Nm_per_rad"] = float(p["k"])
    if "rest_angle" in face.parameters:
        out["rest_angle_rad"] = float(p["theta0"])
    if "ratio" in p:
        out["gear_ratio"] = float(p["ratio"])
    for key in sorted(p):
        if key.startswith("ratio_"):
            out[f"gear_ratio_{key[6:]}"] = float(p[key])
        elif key.startswith("capstan_"):
            out[f"capstan_radius_{key[8:]}_m"] = float(p[key])
    return out


def _dm(x: Kinematics | JointTorque):
    return type(x)(*[ca.DM(np.asarray(v, float)) for v in vars(x).values()])


@dataclass
class BuiltNLP:
    """A built solver with its bounds and the map from z to the decided values."""

    solver: object
    lbz: np.ndarray
    ubz: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    names: list[str]
    n_slack: int
    slack_scale: list[tuple[int, int, float]]


#: the order of the sign widths in the NLP's parameter vector
WIDTHS = ("power", "speed")


def build(problem, face, t: np.ndarray, weights: np.ndarray, scales: dict) -> BuiltNLP:
    """The NLP of one design on the quadrature points t (module docstring), its parameters the
    sign widths in the order of WIDTHS. ``scales``: a typical magnitude per quantity key (slack
    scaling)."""
    dv = decided_variables(problem, face)
    z_dec = ca.SX.sym("z", len(dv))
    values = {v.name: z_dec[i] for i, v in enumerate(dv)}
    p = parameters(problem, face, values)
    if motion_decided(problem):
        c = ca.vertcat(*[values[f"motion_{j}"] for j in range(problem.task.n_motion)])
        kin = problem.task.kinematics(t, c)
        jt = problem.task.joint_torque(kin)
    else:
        kin = _dm(problem.task.kinematics(t))
        jt = _dm(problem.task.joint_torque(problem.task.kinematics(t)))
    width = ca.SX.sym("width", len(WIDTHS))

    def sign(x, name):
        return ca.tanh(x / width[WIDTHS.index(name)])

    q = quantities(problem, face, kin, jt, p, sign)
    w = ca.DM(weights)
    m = weights.size
    slacks, g, lbg, ubg = [], [], [], []
    if motion_decided(problem) and hasattr(problem.task, "constraints"):
        for expr, lo, hi in problem.task.constraints(kin, c):  # e.g. the free throw's
            g += [expr]
            lbg += [lo] * int(expr.numel())
            ubg += [hi] * int(expr.numel())
    cost = 0
    slack_scale = []
    offset = len(dv)

    slack_lb: list[float] = []

    def new_slack(n: int, scale: float, lb: float):
        nonlocal offset
        s = ca.SX.sym(f"s{len(slacks)}", n)
        slacks.append(s)
        slack_scale.append((offset, n, scale))
        slack_lb.extend([lb] * n)
        offset += n
        return s * scale

    w_one, m_one = w, m
    for term in problem.terms:
        x = q[KEYS[term.quantity]]
        # a quantity of several drives (vsaopt.compose.quantities) is integrated per drive
        m = int(x.numel())
        w = ca.repmat(w_one, m // m_one, 1)
        sc = max(scales.get(KEYS[term.quantity], 1.0), 1e-9)
        act, regen = term.activation, None
        if term.quantity == "electrical_power" and act == "net":
            regen = problem.device.regen_efficiency
        if term.where == "integral":
            if act == "square":
                val = ca.dot(w, x * x)
            elif act == "net" and (regen is None or regen == 1.0):
                val = ca.dot(w, x)
            else:
                s = new_slack(m, sc, 0.0)  # every integral slack bounds a part >= 0
                lower = {"net": x, "positive": x, "negative": -x, "absolute": x}[act]
                g += [s - lower]
                lbg += [0.0] * m
                ubg += [math.inf] * m
                if act == "absolute":
                    g += [s + x]
                    lbg += [0.0] * m
                    ubg += [math.inf] * m
                pos = ca.dot(w, s)
                val = regen * ca.dot(w, x) + (1.0 - regen) * pos if regen is not None else pos
        else:  # peak: one slack above every point's activation
            s = new_slack(1, sc * sc if act == "square" else sc, -math.inf)
            rows = {
                "net": [x],
                "positive": [x, 0 * x],
                "negative": [-x, 0 * x],
                "absolute": [x, -x],
                "square": [x * x],
            }[act]
            for r in rows:
                g += [s - r]
                lbg += [0.0] * m
                ubg += [math.inf] * m
            val = s
        if term.where == "integral" and term.quantity == "drive_power" and "drive_jump_work_J" in q:
            jw = q["drive_jump_work_J"]  # the drives' exact jump works (vsaopt.compose.phases)
            if act == "net":
                val = val + ca.sum1(jw)
            else:
                sj = new_slack(int(jw.numel()), sc * 1e-2, 0.0)
                rows = {"positive": [jw], "negative": [-jw], "absolute": [jw, -jw]}[act]
                for r in rows:
                    g += [sj - r]
                    lbg += [0.0] * int(jw.numel())
                    ubg += [math.inf] * int(jw.numel())
                val = val + ca.sum1(sj)
        if not problem.task.periodic and is_energy(term):
            e = stored_energy(q)  # the one-way move's debt: d >= E0 - E1, d >= 0
            d = new_slack(1, max(scales.get("spring_energy_J", 1.0), 1e-9), 0.0)
            g += [d - (e[0] - e[e.numel() - 1])]
            lbg += [0.0]
            ubg += [math.inf]
            val = val + d
        if term.mode == "cost":
            cost = cost + term.weight * val
        else:
            g += [val]
            lbg += [-math.inf]
            ubg += [term.bound]
    w, m = w_one, m_one
    # the springs push and stay within their range (a decided stiffness of several drives)
    if (
        "spring_compression_m" in q
        and problem.device.hold_spring_range
        and any(v.name.startswith(("compliance", "stiffness", "knot_")) for v in dv)
    ):
        lo, hi = face.spring_range_m
        x = q["spring_compression_m"]
        g += [(x - lo) / (hi - lo)]
        lbg += [0.0] * int(x.numel())
        ubg += [1.0] * int(x.numel())
    rate = problem.decisions.stiffness_rate_max_Nm_per_rad_s
    if "k_knots" in p and rate is not None:  # |dk/dt| <= rate on every knot interval
        rows = ca.vertcat(*profile.rates(problem.decisions.stiffness_knots_s, p["k_knots"]))
        g += [rows / rate]
        lbg += [-1.0] * int(rows.numel())
        ubg += [1.0] * int(rows.numel())
    train = problem.device.train
    if train is not None and problem.device.limits:
        g_lim, lo_lim, hi_lim = limit_rows(q, train, w, float(np.sum(weights)))
        g += g_lim
        lbg += lo_lim
        ubg += hi_lim
    z = ca.vertcat(z_dec, *slacks)
    nlp = {"x": z, "p": width, "f": cost, "g": ca.vertcat(*g) if g else ca.SX(0, 1)}
    opts = {
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "print_time": False,
        "ipopt.tol": problem.mesh.tol,
        "ipopt.max_iter": problem.mesh.max_iter,
    }
    solver = ca.nlpsol("composed", "ipopt", nlp, opts)
    n_slack = int(z.numel()) - len(dv)
    lbz = np.concatenate([[v.lb for v in dv], slack_lb])
    ubz = np.concatenate([[v.ub for v in dv], np.full(n_slack, np.inf)])
    return BuiltNLP(
        solver,
        lbz,
        ubz,
        np.asarray(lbg, float),
        np.asarray(ubg, float),
        [v.name for v in dv],
        n_slack,
        slack_scale,
    )


def limit_rows(q: dict, train, w, duration: float):
    """The device's limits as rows g with bounds (module docstring), each scaled by its limit."""
    mo, ge = train.motor, train.gearhead
    rows, lo, hi = [], [], []

    def both(expr, limit):
        if math.isfinite(limit):
            rows.append(expr / limit)
            n = expr.numel()
            lo.extend([-1.0] * n)
            hi.extend([1.0] * n)

    # a design of several drives stacks each drive's values (vsaopt.compose.quantities): the
    # point limits hold on every row, the RMS limits on each drive's block
    blocks = int(q["current_A"].numel()) // int(w.numel())
    m = int(w.numel())
    both(q["voltage_V"], mo.supply_voltage_V)
    both(q["current_A"], mo.max_current_A)
    both(q["motor_speed_rad_per_s"], min(mo.max_speed_rad_per_s, ge.max_input_speed_rad_per_s))
    n = train.count  # each unit's gearhead carries 1/n of the output torque
    both(q["output_torque_Nm"], n * ge.intermittent_torque_Nm)
    for key, limit in (
        ("current_A", mo.continuous_current_A),
        ("output_torque_Nm", n * ge.continuous_torque_Nm),
    ):
        if math.isfinite(limit):
            for b in range(blocks):
                x = q[key][b * m : (b + 1) * m]
                rows.append(ca.dot(w, x * x) / (duration * limit * limit))
                lo.append(-math.inf)
                hi.append(1.0)
    return rows, lo, hi
