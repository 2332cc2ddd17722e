"""Hand-written CasADi SX + nlpsol script of the optimal-stiffness ``positive`` OCP.

Comparison only (tests/benchmarks/bench_ocp.py): the same discrete problem as
vsaopt.ocp with OcpSpec(design, 'positive', transcription, n, stiffness=free,
drives='eliminated') and the paper's spring law, written out flat with the physics
inlined (eqs. (6), (8), (9), (13), (19), (20), (21), (23), (24)), to measure what the
layered builder costs. Only the mesh (vsaopt.ocp.mesh) and the data sampling are shared.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from vsaopt.ocp.mesh import build_mesh


@dataclass(frozen=True)
class HandNlp:
    """The hand-written NLP: nlpsol's dict (f scaled by ``scale``), bounds, guess, the
    variables' names and sizes in order, and the rate penalty as a function of x."""

    nlp: dict
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    x0: np.ndarray
    scale: float
    penalty: ca.Function
    names: list
    build_s: float


def build(
    design,
    traj,
    profile,
    model,
    n,
    *,
    transcription="hermite-simpson",
    k_min=124.0,
    k_max=549.0,
    rate_max=5e4,
    rate_penalty=1.0,
    k_start=None,
) -> HandNlp:
    """The NLP of the OCP, written out flat (see the module docstring)."""
    t0 = time.perf_counter()
    hs = transcription == "hermite-simpson"
    a, b = model.law.a, model.law.b
    c = model.law.c
    r = model.actuator.pulley_radius
    mesh = build_mesh(
        traj.t_start,
        traj.t_end,
        n,
        hard=[traj.release_time],
        soft=[*traj.events.values(), *profile.times[1:-1]],
    )
    w = (1 / 6, 4 / 6, 1 / 6) if hs else (0.5, 0.5)
    xs, lbx, ubx, x0, g, lbg, ubg = [], [], [], [], [], [], []
    obj = 0
    pen = 0
    ends = []

    names = []

    def var(name, m, lo, hi, guess, scale):
        s = ca.SX.sym(name, m)
        xs.append(s)
        names.append((name, m))
        lbx.append(np.full(m, lo / scale))
        ubx.append(np.full(m, hi / scale))
        x0.append(np.broadcast_to(np.asarray(guess, float) / scale, (m,)))
        return scale * s

    def con(e, scale, lo=0.0, hi=0.0):
        g.append(e / scale)
        lbg.append(np.full(e.numel(), lo))
        ubg.append(np.full(e.numel(), hi))

    def split(v):
        m = v.numel()
        return (v[0 : m - 1 : 2], v[1:m:2], v[2:m:2]) if hs else (v[0 : m - 1], v[1:m])

    def rates(p, h):
        if hs:
            p0, pm, p1 = split(p)
            return (-3 * p0 + 4 * pm - p1) / h, (p1 - p0) / h, (p0 - 4 * pm + 3 * p1) / h
        p0, p1 = split(p)
        return (p1 - p0) / h, (p1 - p0) / h

    def force(x):
        return (a * x + b) * x + c

    def energy(x):
        return ((a / 3 * x + b / 2) * x + c) * x

    p_scale = 1e4 if design == "antagonistic" else 1e3
    e_scale = 1e2 if design == "antagonistic" else 1e1
    for si, nodes in enumerate(mesh.segments):
        if hs:
            pts = np.empty(2 * nodes.size - 1)
            pts[0::2], pts[1::2] = nodes, 0.5 * (nodes[:-1] + nodes[1:])
        else:
            pts = nodes
        th, _om, al = traj.sample(pts, "left")
        th0, _o, al0 = traj.sample(pts[:1], "right")
        th[0], al[0] = th0[0], al0[0]
        j = model.body.j_after if nodes.mean() > traj.release_time else model.body.j_before
        kg = profile.value(pts)
        kg[0] = profile.value(pts[:1], "right")[0]
        h = ca.DM(np.diff(nodes))
        m = nodes.size - 1
        k = var(f"k{si}", pts.size, k_min, k_max, np.clip(kg, k_min, k_max), 100.0)
        u = var(f"u{si}", m + 1 if hs else m, -rate_max, rate_max, 0.0, 1e4)
        if hs:
            k0, km, k1 = split(k)
            u0, u1 = u[0:m], u[1 : m + 1]
            con(km - 0.5 * (k0 + k1) - h / 8 * (u0 - u1), 1.0)
            con(k1 - k0 - 0.5 * h * (u0 + u1), 1.0)
            ur0, ur1 = u0 / rate_max, u1 / rate_max
            pen += rate_penalty * ca.sum1(h / 3 * (ur0 * ur0 + ur0 * ur1 + ur1 * ur1))
        else:
            k0, k1 = split(k)
            con(k1 - k0 - h * u, 1.0)
            pen += rate_penalty * ca.sum1(h * (u / rate_max) ** 2)
        if ends:
            con(k[0] - ends[-1]["k"], 1.0)
        elif k_start is not None:
            con(k[0] - k_start, 100.0)
        thd, ald = ca.DM(th), ca.DM(al)
        if design == "antagonistic":
            qsum = (k / (2 * r * r) - b) / a  # eq. (6) solved, eq. (8)
            q2 = 0.5 * qsum + thd * r + r * j * ald / k  # eq. (9)
            q1 = qsum - q2
            x1, x2 = thd * r + q1, q2 - thd * r
            drives = {"q1": (q1, force(x1), x1), "q2": (q2, force(x2), x2)}
        else:
            x = (k / (2 * r * r) - model.law.k_offset) / model.law.k_rate  # eq. (19)
            drives = {"tune": (x, 2 * force(x), x)}  # eq. (13)
            tq = split(j * ald)  # eq. (12), power (24) with the rate of theta's interpolant
            pm = [
                np.maximum(np.asarray(t_ * v).ravel(), 0)
                for t_, v in zip(tq, rates(thd, h), strict=True)
            ]
            obj += float(np.sum(sum(wi * v for wi, v in zip(w, pm, strict=True)) * np.diff(nodes)))
        for name, (pos, f, _x) in drives.items():
            fs, vs = split(f), rates(pos, h)
            slacks = []
            for qi, (fq, vq) in enumerate(zip(fs, vs, strict=True)):
                s = var(f"s{name}{si}_{qi}", m, 0.0, np.inf, 0.0, p_scale)
                con(s - fq * vq, p_scale, 0.0, np.inf)
                slacks.append(s)
            obj += ca.sum1(sum(wi * s for wi, s in zip(w, slacks, strict=True)) * h)
        ends.append(
            {
                "k": k[pts.size - 1],
                "x": {nm: (v[2][0], v[2][pts.size - 1]) for nm, v in drives.items()},
            }
        )
    for bnd in range(len(ends) - 1):
        for nm in ends[bnd]["x"]:
            xl, xr = ends[bnd]["x"][nm][1], ends[bnd + 1]["x"][nm][0]
            wj = (energy(xr) - energy(xl)) * (2.0 if design == "serial" else 1.0)
            s = var(f"j{nm}{bnd}", 1, 0.0, np.inf, 0.0, e_scale)
            con(s - wj, e_scale, 0.0, np.inf)
            obj += s
    obj += pen
    xv = ca.vertcat(*xs)
    x0v = np.concatenate(x0)
    scale = max(1.0, abs(float(ca.Function("f", [xv], [obj])(x0v))))
    return HandNlp(
        {"x": xv, "f": obj / scale, "g": ca.vertcat(*g)},
        np.concatenate(lbx),
        np.concatenate(ubx),
        np.concatenate(lbg),
        np.concatenate(ubg),
        x0v,
        scale,
        ca.Function("p", [xv], [pen]),
        names,
        time.perf_counter() - t0,
    )


def build_and_solve(design, traj, profile, model, n, *, ipopt=None, **kw):
    """Build (``kw``: those of ``build``) and solve with the Ipopt options ``ipopt`` (the
    library's, for a fair comparison) and nlpsol's ``no_nlp_grad`` as the library sets it.

    Returns a dict: objective_J, build_s (the symbolic NLP), setup_s (nlpsol: derivative
    generation), solve_s, iterations, status; with ``keep_x`` also the optimum ``x`` and
    its multipliers ``lam_x``, ``lam_g``.
    """
    keep_x = kw.pop("keep_x", False)
    hand = build(design, traj, profile, model, n, **kw)
    ip = {"print_level": 0, "sb": "yes", "tol": 1e-9, "acceptable_tol": 1e-6} | dict(ipopt or {})
    t_built = time.perf_counter()
    solver = ca.nlpsol(
        "hand",
        "ipopt",
        hand.nlp,
        # no_nlp_grad as in vsaopt.ocp.solve.make_solver: no Lagrangian gradient function
        {"ipopt": ip, "print_time": False, "no_nlp_grad": True},
    )
    t1 = time.perf_counter()
    sol = solver(x0=hand.x0, lbx=hand.lbx, ubx=hand.ubx, lbg=hand.lbg, ubg=hand.ubg)
    t2 = time.perf_counter()
    st = solver.stats()
    f = float(sol["f"]) * hand.scale - float(hand.penalty(sol["x"]))
    out = {
        "objective_J": f,
        "build_s": hand.build_s,
        "setup_s": t1 - t_built,
        "solve_s": t2 - t1,
        "iterations": int(st["iter_count"]),
        "status": str(st["return_status"]),
    }
    if keep_x:
        out |= {k: np.asarray(sol[k]).ravel() for k in ("x", "lam_x", "lam_g")}
    return out
