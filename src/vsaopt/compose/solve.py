"""One solve path: each design's NLP from several starts, the smoothing continuation, and the
checks every optimum carries (exact re-evaluation, the convex optimum, the re-simulation).

Starts: the convex optimum first where the convex path applies (vsaopt.compose.convex), then
stiffnesses log-spaced over the decided range (gear ratios at the range's middle); the lowest
objective of the converged starts is kept and the spread of all is reported. Continuation: the
tanh widths of the signs start at 1 % of the quantity's peak and shrink tenfold, from the best
start of the first round, until the NLP's value agrees with the exact-sign value on its own
points within 1e-3 relative (at most ``ROUNDS`` rounds; the residual is reported either way).
A design none of whose starts converged is a failure, never a result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vsaopt.compose import convex, evaluate, resim
from vsaopt.compose.designs import get_face
from vsaopt.compose.motor import exact_sign
from vsaopt.compose.nlp import (
    K_REF,
    WIDTHS,
    build,
    decided_variables,
    fixed_problem,
    motion_decided,
    motion_start,
    parameters,
    physical,
)
from vsaopt.compose.pair_screen import pair_starts, range_infeasible
from vsaopt.compose.quantities import quantities
from vsaopt.compose.task import quadrature
from vsaopt.compose.terms import KEYS, objective_value

ROUNDS = 5
AGREE = 1e-3


@dataclass(frozen=True)
class DesignResult:
    """One design's optimum and its checks (the report's row)."""

    design: str
    success: bool
    status: str
    params: dict
    decided: dict
    objective_nlp: float
    smoothing_residual: float
    starts: list
    metrics: dict = field(default_factory=dict)
    convex: dict | None = None
    resim: dict | None = None
    active: list = field(default_factory=list)
    infeasible: bool = False
    #: the motor of the row, and (device.motor = "catalogue") every size solved
    motor: str = ""
    candidates: list = field(default_factory=list)
    #: the decided motion's coefficients (vsaopt.compose.point_to_point), else empty
    motion: tuple = ()


#: a decided value within this share of its range from a bound is at the bound
AT_BOUND = 1e-6


def active_bounds(problem, face, values: dict) -> list[str]:
    """The decided variables at a bound (no finding may rest on one unstated)."""
    out = []
    for v in decided_variables(problem, face):
        x, span = values[v.name], v.ub - v.lb
        name = {
            "compliance": "stiffness",
            "stiffness": "stiffness",
            "rest_angle": "rest angle",
            "ratio": "gear ratio",
        }.get(v.name, v.name.replace("stiffness_", "stiffness of phase "))
        if v.name.startswith(("ratio_", "capstan_")):  # a drive's gear ratio or capstan
            kind, drive = v.name.split("_", 1)
            name = f"{drive}'s {'gear ratio' if kind == 'ratio' else 'capstan radius'}"
        low, high = ("upper", "lower") if v.name == "compliance" else ("lower", "upper")
        if x - v.lb <= AT_BOUND * span:
            out.append(f"{name} at its {low} bound")
        elif v.ub - x <= AT_BOUND * span:
            out.append(f"{name} at its {high} bound")
    return out


def _widths(q: dict) -> dict:
    def peak(key):
        return max(float(np.max(np.abs(q[key]))), 1e-6) if key in q else 1.0

    return {"power": 1e-2 * peak("drive_power_W"), "speed": 1e-2 * peak("motor_speed_rad_per_s")}


def _start_values(problem, face, conv) -> list[dict]:
    """The starts (module docstring): the convex optimum, then log-spaced stiffnesses, each at
    both ends of a decided gear ratio's range."""
    dv = decided_variables(problem, face)
    if not dv:
        return [{}]
    if hasattr(face, "drives"):
        return pair_starts(problem, face, dv)
    d = problem.decisions
    n = problem.mesh.starts
    names = {v.name for v in dv}
    ks: list = [None]
    phased = sorted(nm for nm in names if nm.startswith("stiffness_"))  # one per phase
    if names & {"compliance", "stiffness"} or phased:
        grid = np.geomspace(
            max(d.stiffness_min_Nm_per_rad, 1e-3), d.stiffness_max_Nm_per_rad, n + 2
        )[1:-1]
        ks = ([conv.params["k"]] if conv is not None else []) + list(grid)
        ks = ks[:n]
    ratios = [None]
    var_of = {v.name: v for v in dv}
    if "ratio" in names:
        ratios = [var_of["ratio"].lb, var_of["ratio"].ub]
    out = []
    for k in ks:
        for r in ratios:
            v = {}
            if "compliance" in names:
                v["compliance"] = K_REF / k
            if "stiffness" in names:
                v["stiffness"] = k / K_REF
            for nm in phased:
                v[nm] = k / K_REF
            if "rest_angle" in names:
                v["rest_angle"] = (
                    conv.params["theta0"] if conv is not None and k == ks[0] else d.rest_angle_rad
                )
            if r is not None:
                v["ratio"] = r
            for j, cj in enumerate(motion_start(problem)):
                v[f"motion_{j}"] = cj  # the minimum-jerk move, or the task's own start
            out.append({nm: float(np.clip(x, var_of[nm].lb, var_of[nm].ub)) for nm, x in v.items()})
    return out


def _solve_start(
    problem, face, t, w, built, widths0: dict, z0: dict, rounds_max: int = ROUNDS
) -> tuple:
    """One start with its continuation: (status, success, decided values, nlp value, residual,
    rounds)."""
    dv = decided_variables(problem, face)
    widths = dict(widths0)
    values = dict(z0)
    f_nlp, f_exact, residual, status, ok, rounds = math.nan, math.nan, math.inf, "not run", False, 0
    while rounds < rounds_max:
        rounds += 1
        x0 = np.ones(built.lbz.size)  # slacks (scaled) start at one
        for i, var in enumerate(dv):
            x0[i] = values[var.name]
        sol = built.solver(
            x0=x0,
            p=[widths[k] for k in WIDTHS],
            lbx=built.lbz,
            ubx=built.ubz,
            lbg=built.lbg,
            ubg=built.ubg,
        )
        stats = built.solver.stats()
        if not stats["success"]:
            if ok:  # a later round failed: the last converged round stands, and says so
                status = f"{status} (a narrower round: {stats['return_status']})"
            else:  # where the solver stopped (for the infeasibility report)
                status = stats["return_status"]
                z = np.asarray(sol["x"]).ravel()
                values = {var.name: float(z[i]) for i, var in enumerate(dv)}
            break
        status, ok = stats["return_status"], True
        z = np.asarray(sol["x"]).ravel()
        values = {var.name: float(z[i]) for i, var in enumerate(dv)}
        f_nlp = float(sol["f"])
        q = _exact(problem, face, t, values)
        f_exact = objective_value(problem.terms, q, w, problem.device, not problem.task.periodic)
        residual = abs(f_nlp - f_exact) / max(abs(f_exact), 1e-12)
        if residual <= AGREE:
            break
        widths = {k: v * 0.1 for k, v in widths.items()}
    return status, ok, values, (f_nlp, f_exact), residual, rounds


def _pea_least_peak(problem, t: np.ndarray) -> float:
    """The smallest peak |tau_o| = |tau + k (theta - theta0)| any decided pea spring can give
    on the points t: a linear program (Chebyshev fit) over k in its bounds and, when the rest
    angle is decided, the spring moment m = k theta0 free; its optimum is global."""
    from scipy.optimize import linprog

    kin = problem.task.kinematics(t)
    tau = problem.task.joint_torque(kin).tau
    d = problem.decisions
    free_m = d.rest_angle
    dev = kin.theta - (0.0 if free_m else d.rest_angle_rad)
    ones = np.ones_like(tau)
    # variables (k, m, s): minimise s with -s <= tau + k dev - m <= s
    mcol = -ones if free_m else 0 * ones
    a_ub = np.vstack([np.column_stack([dev, mcol, -ones]), np.column_stack([-dev, -mcol, -ones])])
    b_ub = np.concatenate([-tau, tau])
    bounds = [
        (d.stiffness_min_Nm_per_rad, d.stiffness_max_Nm_per_rad),
        (None, None) if free_m else (0, 0),
        (0, None),
    ]
    res = linprog([0, 0, 1], A_ub=a_ub, b_ub=b_ub, bounds=bounds, method="highs")
    return float(res.fun) if res.success else 0.0


def _unsolved(face, status: str, p: dict, m: dict, starts: list, infeasible: bool):
    """A design without an optimum: its status, the point reported and its metrics."""
    return DesignResult(
        design=face.name,
        success=False,
        status=status,
        params=_plain(p),
        decided={},
        objective_nlp=math.nan,
        smoothing_residual=math.nan,
        starts=starts,
        metrics=m if infeasible else {},
        infeasible=infeasible,
    )


def _infeasible(problem, face, status: str) -> DesignResult:
    p = parameters(problem, face, {})
    m = evaluate.metrics(problem, face, p, evaluate.REFINE * problem.mesh.intervals)
    return _unsolved(face, status, p, m, [], True)


def _torque_screen(problem, face) -> DesignResult | None:
    """A design whose gearheads' output torque must exceed their limit whatever its decisions
    is reported infeasible without an NLP (a proof: the limit is broken at every value of the
    decisions): rigid and sea (tau_o = tau does not depend on them), and a pea whose least
    possible peak output torque (``_pea_least_peak``) exceeds the intermittent limit."""
    train = problem.device.train
    if train is None or not problem.device.limits or motion_decided(problem):
        return None
    if hasattr(face, "drives"):  # its drives' torques depend on the stiffness and capstans
        return None
    limit = train.count * train.gearhead.intermittent_torque_Nm
    if face.coupling == "joint" and face.parameters:
        if problem.decisions.stiffness != "constant" or not math.isfinite(limit):
            return None
        t, _ = quadrature(problem.task, evaluate.REFINE * problem.mesh.intervals)
        least = _pea_least_peak(problem, t)
        if least <= limit:
            return None
        return _infeasible(
            problem,
            face,
            f"infeasible (no spring within the bounds brings the peak output torque below "
            f"{limit:.4g} Nm: at best {least:.4g} Nm, a linear program's global optimum)",
        )
    p = parameters(problem, face, {})
    m = evaluate.metrics(problem, face, p, evaluate.REFINE * problem.mesh.intervals)
    broken = [n for n in ("peak_output_torque_Nm", "rms_output_torque_Nm") if n in m["violations"]]
    if not broken:
        return None
    return _infeasible(
        problem, face, "infeasible (the output torque does not depend on the decisions: a proof)"
    )


def _range_screen(problem, face) -> DesignResult | None:
    """A design of several drives whose decided stiffness cannot keep its springs in range in
    some phase is reported infeasible without an NLP (vsaopt.compose.pair_screen: a proof)."""
    why = range_infeasible(problem, face)
    if why is None:
        return None
    m = {"violations": [], "limits": {}, "valid": False}
    return _unsolved(face, f"infeasible ({why}: a proof, closed form)", {}, m, [], True)


def _exact(problem, face, t, values: dict) -> dict:
    """The quantities at decided values with exact signs (the motion fixed where decided)."""
    prob = fixed_problem(problem, values)
    kin = prob.task.kinematics(t)
    p = parameters(prob, face, values)
    return quantities(prob, face, kin, prob.task.joint_torque(kin), p, exact_sign)


def solve_design(problem, design: str) -> DesignResult:
    """One design's optimum and its checks (module docstring)."""
    face = get_face(design)
    screened = _torque_screen(problem, face) or _range_screen(problem, face)
    if screened is not None:
        return screened
    t, w = quadrature(problem.task, problem.mesh.intervals)
    why_not = convex.applies(problem, face)
    conv = convex.solve_convex(problem, face, problem.mesh.intervals) if why_not is None else None
    bound = convex.regen_bound(problem, face) if why_not is not None else None
    starts = _start_values(problem, face, conv or bound)
    q0 = _exact(problem, face, t, starts[0])
    scales = {k: float(np.max(np.abs(v))) for k, v in q0.items() if np.ndim(v)}
    built = build(problem, face, t, w, scales)
    runs = []
    widths = _widths(q0)
    for z0 in starts:
        status, ok, values, f_nlp, residual, rounds = _solve_start(
            problem, face, t, w, built, widths, z0, 1
        )
        runs.append(
            {
                "start": physical(problem, face, parameters(problem, face, z0)),
                "status": status,
                "success": ok,
                "objective": f_nlp[0],
                "objective_exact": f_nlp[1],
                "smoothing_residual": residual,
                "continuation_rounds": rounds,
                "values": values,
            }
        )
    good = [r for r in runs if r["success"]]
    if good:  # the continuation, from the best start
        first = _lowest(good)
        if first["smoothing_residual"] > AGREE:
            status, ok, values, f_nlp, residual, rounds = _solve_start(
                problem,
                face,
                t,
                w,
                built,
                {k: v * 0.1 for k, v in widths.items()},
                first["values"],
                ROUNDS - 1,
            )
            first.update(
                status=status,
                success=ok,
                values=values,
                objective=f_nlp[0],
                objective_exact=f_nlp[1],
                smoothing_residual=residual,
                continuation_rounds=1 + rounds,
            )
        good = [r for r in runs if r["success"]]
    if not good:
        return _failed(problem, face, runs)
    best = _lowest(good)
    active = active_bounds(problem, face, best["values"])
    problem = fixed_problem(problem, best["values"])
    p = parameters(problem, face, best["values"])
    res = DesignResult(
        design=design,
        success=True,
        status=best["status"],
        params=_plain(p),
        decided={
            k: v for k, v in physical(problem, face, p).items() if _is_decided(problem, face, k)
        },
        objective_nlp=best["objective"],
        smoothing_residual=best["smoothing_residual"],
        starts=_starts(runs),
        metrics=evaluate.metrics(problem, face, p, evaluate.REFINE * problem.mesh.intervals),
        convex=_convex_doc(conv, why_not, best["objective"], bound),
        resim=resim.resimulate(problem, face, p, 2 * problem.mesh.intervals),
        active=active,
        motion=problem.task.coefficients or (),
    )
    return res


def _failed(problem, face, runs: list) -> DesignResult:
    """No start converged. Where every start's last point breaks a device limit or a
    constraint term (exact re-evaluation) the design is reported infeasible under them, with
    the point of least violation: for a design with nothing decided this is a proof; with
    decisions it is what a local solver found from these starts, not a proof that no feasible
    point exists. Any other failure is a solver failure."""
    evaluated = []
    for r in runs:
        prob = fixed_problem(problem, r["values"])
        p = parameters(prob, face, r["values"])
        m = evaluate.metrics(prob, face, p, evaluate.REFINE * problem.mesh.intervals)
        worst = min([v["margin"] for v in m["limits"].values()] or [0.0])
        evaluated.append((worst, p, m, r))
    worst, p, m, r = max(evaluated, key=lambda e: e[0])
    infeasible = all(e[2]["violations"] for e in evaluated)
    proof = not decided_variables(problem, face)
    status = "infeasible" if infeasible else r["status"]
    if infeasible:
        status += " (nothing decided: a proof)" if proof else f" (from {len(runs)} starts)"
    return _unsolved(face, status, p, m, _starts(runs), infeasible)


#: starts whose exact objectives lie within this share of the lowest are a tie: the first wins
TIE = 1e-9


def _lowest(runs: list) -> dict:
    """The first run whose exact objective is the lowest up to TIE (starts that converge to
    the same point differ by round-off; the order of the starts decides, not the round-off)."""
    f = min(r["objective_exact"] for r in runs)
    return next(r for r in runs if r["objective_exact"] <= f + TIE * max(abs(f), 1e-12))


def _plain(p: dict) -> dict:
    """The parameters as numbers (a stiffness in phases: a list)."""
    return {k: [float(x) for x in v] if isinstance(v, tuple) else float(v) for k, v in p.items()}


def _is_decided(problem, face, key: str) -> bool:
    names = {v.name for v in decided_variables(problem, face)}
    if key.startswith("gear_ratio_"):  # a drive's own (a design of several drives)
        return f"ratio_{key[len('gear_ratio_') :]}" in names
    if key.startswith("capstan_radius_"):
        return f"capstan_{key[len('capstan_radius_') : -2]}" in names
    return {
        "stiffness_phases_Nm_per_rad": "stiffness_0" in names,
        "stiffness_range_Nm_per_rad": "knot_0" in names,
        "stiffness_Nm_per_rad": bool(names & {"compliance", "stiffness"}),
        "rest_angle_rad": "rest_angle" in names,
        "gear_ratio": "ratio" in names,
    }[key]


def _starts(runs: list) -> list:
    return [{k: v for k, v in r.items() if k != "values"} for r in runs]


def _convex_doc(conv, why_not: str | None, f_nlp: float, bound=None) -> dict:
    if conv is None:
        out = {"applies": False, "why_not": why_not}
        if bound is not None:  # regeneration below 1: the full-regeneration optimum bounds it
            out |= {
                "lower_bound": bound.objective,
                "lower_bound_stiffness_Nm_per_rad": bound.params["k"],
                "lower_bound_premise": "the same problem with full regeneration: at every "
                "point the supply's energy P+ - r P- is at least the net energy P+ - P-",
            }
        return out
    return {
        "applies": True,
        "objective": conv.objective,
        "stiffness_Nm_per_rad": conv.params["k"],
        **({"rest_angle_rad": conv.params["theta0"]} if "theta0" in conv.params else {}),
        "curvature": list(conv.curvature),
        "at_bound": conv.at_bound,
        "nlp_gap": (f_nlp - conv.objective) / max(abs(conv.objective), 1e-12),
    }


def stiffness_curve(problem, design: str, params: dict, points: int = 41) -> dict | None:
    """The objective against stiffness around the optimum (the other parameters held), for the
    figure; None for a design without a spring."""
    face = get_face(design)
    if "stiffness" not in face.parameters or "k_phases" in params or "k_knots" in params:
        return None
    k0 = params["k"]
    d = problem.decisions
    lo = max(d.stiffness_min_Nm_per_rad, k0 / 10, 1e-6)
    hi = min(d.stiffness_max_Nm_per_rad, k0 * 10)
    ks = np.geomspace(lo, max(hi, lo * 1.01), points)
    t, w = quadrature(problem.task, problem.mesh.intervals)
    kin = problem.task.kinematics(t)
    jt = problem.task.joint_torque(kin)
    vals = []
    for k in ks:
        p = dict(params) | {"k": float(k), "c": 1.0 / float(k)}
        q = quantities(problem, face, kin, jt, p, exact_sign)
        vals.append(objective_value(problem.terms, q, w, problem.device, not problem.task.periodic))
    return {"stiffness_Nm_per_rad": ks.tolist(), "objective": vals}


__all__ = ["KEYS", "DesignResult", "solve_design", "stiffness_curve"]
