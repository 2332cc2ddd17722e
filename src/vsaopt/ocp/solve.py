"""Solving a BuiltProblem with Ipopt, and reading the solution.

Every result carries Ipopt's return status and iteration count; ``success`` is True only
for Ipopt's 'Solve_Succeeded' (or 'Solved_To_Acceptable_Level' when allowed). A failed
solve is returned with success=False, or raised as vsaopt.core.errors.SolverFailed when
``raise_on_failure``. Warm start: pass a previous OcpResult of the same layout; its primal
and dual solution seed Ipopt (warm_start_init_point). JIT: CasADi compiles the NLP's
functions to C with the system compiler before the solve (``jit=True``); build_time_s
includes the compilation. JIT is off by default: the compilation costs seconds already at
n = 40 and grows with n, while function evaluations are only a small share of a solve
(Ipopt's linear algebra dominates); results/benchmarks/bench_ocp.md measures both.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from vsaopt.core import progress
from vsaopt.core.errors import SolverFailed
from vsaopt.core.solver_options import CHECK_TOL
from vsaopt.ocp.builders import BuiltProblem
from vsaopt.ocp.cache import SolverCache, active_cache
from vsaopt.ocp.collocation import Transcription
from vsaopt.ocp.objectives import get_objective

#: Ipopt's tolerance for solves given no options of a problem: the checks of the closed
#: form (the baseline confirmed as an OCP, the agreement and mesh-convergence studies),
#: whose published agreements are measured at it. A problem's optimisation solves pass
#: their own, ``ocp.ipopt_tol`` (vsaopt.config.settings.OcpSettings), over these defaults.
#: Ipopt max_iter of the optimisation solves (ocp.ipopt_max_iter; the free throw also).
DEFAULT_IPOPT = {"print_level": 0, "sb": "yes", "tol": CHECK_TOL, "acceptable_tol": 1e-6}
SUCCESS = ("Solve_Succeeded",)
#: Ipopt's status at its acceptable tolerance (accepted where a caller allows it).
ACCEPTABLE = "Solved_To_Acceptable_Level"


@dataclass(frozen=True)
class OcpResult:
    """One solved OCP: status, timing, energies [J], histories (numpy) and the solution."""

    design: str
    objective: str
    transcription: str
    n: int
    success: bool
    status: str
    iterations: int
    solve_time_s: float
    build_time_s: float
    energy_J: float
    totals: dict
    histories: dict = field(repr=False)
    x: np.ndarray = field(repr=False)
    lam_x: np.ndarray = field(repr=False)
    lam_g: np.ndarray = field(repr=False)
    meta: dict = field(default_factory=dict, repr=False)


JIT_FLAGS = ("-O1",)


def solver_options(
    *,
    ipopt_options: dict | None = None,
    jit: bool = False,
    warm: bool = False,
    jit_flags: tuple[str, ...] = JIT_FLAGS,
) -> dict:
    """nlpsol's options: DEFAULT_IPOPT, the warm-start settings, ``ipopt_options``."""
    ip = dict(DEFAULT_IPOPT)
    if warm:
        ip |= {
            "warm_start_init_point": "yes",
            "warm_start_bound_push": 1e-9,
            "warm_start_slack_bound_push": 1e-9,
            "warm_start_mult_bound_push": 1e-9,
            "mu_init": 1e-6,
        }
    ip |= dict(ipopt_options or {})
    if progress.VERBOSE.get():  # vsaopt solve -v: Ipopt's own iteration log
        ip |= {"print_level": 5}
    # no_nlp_grad: CasADi would otherwise build the Lagrangian's gradient function (for
    # lam_p, not needed), about 0.1 s of the setup at n = 400; Ipopt
    # returns lam_x and lam_g itself; calc_lam_p off with it (parametric NLPs)
    opts = {"ipopt": ip, "print_time": False, "no_nlp_grad": True, "calc_lam_p": False}
    if jit:
        opts |= {
            "jit": True,
            "compiler": "shell",
            "jit_options": {"flags": list(jit_flags), "verbose": False},
        }
    return opts


def make_solver(
    built: BuiltProblem,
    *,
    ipopt_options: dict | None = None,
    jit: bool = False,
    warm: bool = False,
    jit_flags: tuple[str, ...] = JIT_FLAGS,
    cache: SolverCache | None = None,
):
    """An nlpsol('ipopt') for the built NLP; printing off unless ipopt_options say so.
    With ``cache``, the solver of the same structure and options when there is one."""
    opts = solver_options(ipopt_options=ipopt_options, jit=jit, warm=warm, jit_flags=jit_flags)
    if built.derivatives is not None and not jit:  # vsaopt.ocp.structured
        opts |= built.derivatives
    if cache is None:
        return ca.nlpsol("ocp", "ipopt", built.nlp, opts)
    return cache.get(built.nlp, opts, lambda: ca.nlpsol("ocp", "ipopt", built.nlp, opts))


def solve(
    built: BuiltProblem,
    *,
    ipopt_options: dict | None = None,
    warm_start: OcpResult | None = None,
    jit: bool = False,
    raise_on_failure: bool = False,
    accept_acceptable: bool = False,
    jit_flags: tuple[str, ...] = JIT_FLAGS,
    cache: SolverCache | None = None,
) -> OcpResult:
    """Solve with Ipopt; see the module docstring for failure and warm-start semantics.
    ``cache`` (vsaopt.ocp.cache.SolverCache): reuse the solver of a problem of the same
    structure (build it with ``parametric=True`` so that data are parameters); None: the
    cache of the enclosing vsaopt.ocp.cache.reusing scope, if any."""
    cache = cache if cache is not None else active_cache()
    t0 = time.perf_counter()
    warm = warm_start is not None and warm_start.x.size == built.x0.size
    solver = make_solver(
        built, ipopt_options=ipopt_options, jit=jit, warm=warm, jit_flags=jit_flags, cache=cache
    )
    t_setup = time.perf_counter() - t0
    args = {"x0": built.x0, "lbx": built.lbx, "ubx": built.ubx, "lbg": built.lbg, "ubg": built.ubg}
    if "p" in built.nlp:
        args["p"] = built.p
    if warm:
        args |= {"x0": warm_start.x, "lam_x0": warm_start.lam_x, "lam_g0": warm_start.lam_g}
    t1 = time.perf_counter()
    sol = solver(**args)
    solve_time = time.perf_counter() - t1
    stats = solver.stats()
    status = str(stats.get("return_status", "unknown"))
    ok = status in SUCCESS or (accept_acceptable and status == ACCEPTABLE)
    x = np.asarray(sol["x"]).ravel()
    res = read_result(
        built,
        x,
        sol,
        status=status,
        success=ok,
        iterations=int(stats.get("iter_count", -1)),
        solve_time=solve_time,
        build_time=built.build_time_s + t_setup,
    )
    if raise_on_failure and not ok:
        raise SolverFailed(
            f"Ipopt did not converge for {built.spec.design}/{built.spec.objective} "
            f"(status {status}, {res.iterations} iterations)"
        )
    return res


def _quad(tr: Transcription, cols: list[np.ndarray], h: np.ndarray) -> float:
    return float(np.sum(sum(w * c for w, c in zip(tr.weights, cols, strict=True)) * h))


def read_result(
    built: BuiltProblem,
    x,
    sol=None,
    *,
    status="not solved",
    success=False,
    iterations=0,
    solve_time=0.0,
    build_time=0.0,
) -> OcpResult:
    """Evaluate the outputs at x: histories, energies under every convention, balance."""
    spec = built.spec
    tr = Transcription(spec.transcription)
    out = {k: np.asarray(v).ravel() for k, v in built.outputs(x=x).items()}
    h = np.concatenate([np.diff(nd) for nd in built.static["nodes"]])
    nq = len(tr.weights)
    drives = sorted({k.split("_")[1] for k in out if k.startswith("work_")})
    tot: dict = {}
    net = pos = neg = elec = unrec_elec = mech = copper = 0.0
    for d in drives:
        # motor power: the spring's power plus the motor's mechanical losses and inertial
        # power (equal to the spring's power when there are none); the conventions count it
        p = [out.get(f"Pm_{d}_{j}", out[f"P_{d}_{j}"]) for j in range(nq)]
        pe = [out[f"Pe_{d}_{j}"] for j in range(nq)]
        # jumps at duplicated nodes and, with motor inertia, the motor's impulses
        jump = np.concatenate(
            [out.get(f"jump_{d}", np.zeros(0)), out.get(f"impulse_{d}", np.zeros(0))]
        )
        d_mech = float(np.sum(out.get(f"loss_{d}", 0.0)))
        d_copper = float(np.sum(out.get(f"copper_{d}", 0.0)))
        # net motor work: spring work + jumps + mechanical losses + inertial work
        # (quadrature and impulses; it cancels from rest to rest)
        w_net = float(
            np.sum(out[f"work_{d}"]) + np.sum(jump) + np.sum(out.get(f"inertial_{d}", 0.0)) + d_mech
        )
        jp, jn = float(np.sum(np.maximum(jump, 0))), float(np.sum(np.maximum(-jump, 0)))
        w_pos = _quad(tr, [np.maximum(c, 0) for c in p], h) + jp
        w_neg = _quad(tr, [np.maximum(-c, 0) for c in p], h) + jn
        eta_g = _gear_eta(built, d)  # the gearhead between the jumps' drive and motor
        e_pos = _quad(tr, [np.maximum(c, 0) for c in pe], h) + jp / eta_g
        e_neg = _quad(tr, [np.maximum(-c, 0) for c in pe], h) + jn * eta_g
        d_copper += float(np.sum(out.get(f"gear_{d}", 0.0)))
        d_copper += jp * (1.0 / eta_g - 1.0) + jn * (1.0 - eta_g)
        eta = _eta(built, d)
        tot[f"work_{d}_J"] = w_net
        tot[f"jump_work_{d}_J"] = float(np.sum(out.get(f"jump_{d}", 0.0)))
        if f"impulse_{d}" in out:
            tot[f"impulse_work_{d}_J"] = float(np.sum(out[f"impulse_{d}"]))
            tot[f"impulse_positive_{d}_J"] = float(np.sum(np.maximum(out[f"impulse_{d}"], 0)))
            tot[f"inertial_work_{d}_J"] = float(np.sum(out[f"inertial_{d}"]))
        tot[f"positive_work_{d}_J"] = w_pos
        tot[f"electrical_positive_{d}_J"] = e_pos
        net, pos, neg = net + w_net, pos + w_pos, neg + w_neg
        # electrical: what the supply gives minus the recovered share of what it gets back
        elec, unrec_elec = elec + e_pos - eta * e_neg, unrec_elec + (1 - eta) * e_neg
        mech, copper = mech + d_mech, copper + d_copper
    tot |= {
        "energy_net_J": net,
        "energy_positive_J": pos,
        "energy_absolute_J": pos + neg,
        "energy_electrical_J": elec,
        "losses_J": mech + copper,
        "mechanical_losses_J": mech,
        "step_work_J": float(sum(np.sum(out.get(f"jump_{d}", 0.0)) for d in drives)),
    }
    pen = float(out["penalty"][0])
    f = float(sol["f"]) * built.objective_scale - pen if sol is not None else float("nan")
    tot["objective_J"] = f
    tot["penalty_J"] = pen
    # balance: input = link KE + ball + springs + losses + not recovered, where net
    # already holds the mechanical losses (and the copper loss is electrical only)
    objective = get_objective(spec.objective)
    unrec = objective.unrecovered(pos, neg, net, unrec_elec)
    losses_obj = mech + copper if objective.electrical else mech
    ke, ball, spring = (float(out[k][0]) for k in ("E_link_ke_change", "E_ball", "E_spring_change"))
    rhs = ke + ball + spring + losses_obj + unrec
    tot["balance"] = {
        "input_work_J": f,
        "link_ke_change_J": ke,
        "ball_energy_J": ball,
        "spring_energy_change_J": spring,
        "losses_J": losses_obj,
        "not_recovered_J": unrec,
        "residual_J": f - rhs,
        "quadrature_net_residual_J": net - (ke + ball + spring + mech),
    }
    tot["link_work_J"] = ke + ball
    hist = _histories(built, out, tr)
    lam_x = np.asarray(sol["lam_x"]).ravel() if sol is not None else np.zeros_like(x)
    lam_g = np.asarray(sol["lam_g"]).ravel() if sol is not None else np.zeros(built.lbg.size)
    return OcpResult(
        spec.design,
        spec.objective,
        spec.transcription,
        int(h.size),
        bool(success),
        status,
        int(iterations),
        float(solve_time),
        float(build_time),
        f,
        tot,
        hist,
        np.asarray(x),
        lam_x,
        lam_g,
        {
            "layout": built.layout,
            "objective_scale": built.objective_scale,
            "net_form": spec.net_form,
            "mesh_boundaries": built.static["mesh"].boundaries,
        },
    )


def _eta(built: BuiltProblem, drive: str) -> float:
    """The regeneration efficiency of one drive's motor (0 without losses)."""
    losses = built.spec.losses
    return losses.for_drive(drive).regen_efficiency if losses is not None else 0.0


def _gear_eta(built: BuiltProblem, drive: str) -> float:
    """The gearhead efficiency of one drive's motor (1 without losses)."""
    losses = built.spec.losses
    return losses.for_drive(drive).gear_efficiency if losses is not None else 1.0


def _histories(built: BuiltProblem, out: dict, tr: Transcription) -> dict:
    """Point histories (duplicated nodes at boundaries) and quadrature-point powers."""
    t = np.concatenate(built.static["points"])
    hist = {"t": t}
    for k in ("theta", "theta_d", "theta_dd", "k", "torque", "x1", "x2", "x_tune"):
        if k in out:
            hist[k] = out[k]
    for k in out:
        if k.startswith(("pos_", "force_")):
            hist[k] = out[k]
    nodes = built.static["nodes"]
    starts = np.concatenate([nd[:-1] for nd in nodes])
    ends = np.concatenate([nd[1:] for nd in nodes])
    qt = [starts, 0.5 * (starts + ends), ends] if tr.hs else [starts, ends]
    hist["power_t"] = np.column_stack(qt).ravel()
    total = 0
    for k in sorted(out):
        if k.startswith("P_") and k.endswith("_0"):
            d = k[2:-2]
            cols = [out[f"P_{d}_{j}"] for j in range(len(qt))]
            hist[f"power_{d}"] = np.column_stack(cols).ravel()
            total = total + hist[f"power_{d}"]
    hist["power_total"] = total
    if "u" in out:
        hist["k_rate_control"] = out["u"]
    return hist
