"""Solving the device OCP (vsaopt.ocp.device): Ipopt on a build, the smoothing
continuation, the energy from a solution's powers, a solution as another mesh's start."""

from __future__ import annotations

from dataclasses import replace

import casadi as ca
import numpy as np

from vsaopt.ocp.device import Built, DeviceOcp, build
from vsaopt.physics.motor_unit import Smoothing


def solve_nlp(
    built: Built,
    *,
    x0: np.ndarray | None = None,
    max_iter: int = 3000,
    solvers: dict | None = None,
) -> dict:
    """Ipopt on the built NLP: {status, success, iterations, x, values (out names)}.

    ``solvers``: a cache of nlpsol objects by the NLP's layout. The builds of one case
    that differ only in the start, the fixed counts or the mesh's guess differ only in x0
    and the bounds (DeviceOcp: counts fixed by equal bounds), so they share one solver
    (its setup, the derivatives' generation, is about a third of a solve)."""
    from vsaopt.core import progress
    from vsaopt.ocp.solve import SUCCESS

    nlp = built.nlp
    x = ca.vertcat(*nlp.x)
    g = ca.vertcat(*nlp.g)
    opts = {
        "ipopt": {
            "print_level": 5 if progress.VERBOSE.get() else 0,
            "sb": "yes",
            "max_iter": max_iter,
            "tol": 1e-8,
            "acceptable_iter": 0,
            "mu_strategy": "adaptive",
            "linear_solver": "mumps",
        },
        "print_time": False,
    }
    key = (
        tuple((n, k) for n, _, k, _ in nlp.layout),
        g.numel(),
        built.ocp.nodes,
        built.ocp.smoothing,
    )
    solver = None if solvers is None else solvers.get(key)
    if solver is None:
        solver = ca.nlpsol("device", "ipopt", {"x": x, "f": built.f, "g": g}, opts)
        if solvers is not None:
            solvers[key] = solver
    start = np.concatenate(nlp.x0) if x0 is None else x0
    sol = solver(
        x0=start,
        lbx=np.concatenate(nlp.lbx),
        ubx=np.concatenate(nlp.ubx),
        lbg=np.concatenate(nlp.lbg),
        ubg=np.concatenate(nlp.ubg),
    )
    stats = solver.stats()
    status = str(stats.get("return_status", "unknown"))
    xv = np.asarray(sol["x"]).ravel()
    names = list(built.out)
    fout = ca.Function("out", [x], [built.out[k] for k in names])
    vals = {k: np.asarray(v).ravel() for k, v in zip(names, fout(xv), strict=True)}
    return {
        "status": status,
        "success": status in SUCCESS,
        "iterations": int(stats.get("iter_count", -1)),
        "x": xv,
        "f": float(sol["f"]),
        "values": vals,
    }


#: The smoothing continuation's widths (Smoothing.speed_rad_s = Smoothing.power_W), each
#: solve started from the last: the tanh signs of friction and efficiency narrow until
#: the exact-sign re-evaluation agrees (vsaopt.studies.device_resim).
CONTINUATION = (20.0, 2.0, 0.2)


def solve_continued(
    ocp: DeviceOcp,
    *,
    x0: np.ndarray | None = None,
    solvers: dict | None = None,
    widths: tuple[float, ...] = CONTINUATION,
) -> tuple[dict, DeviceOcp, Built]:
    """``ocp`` solved at each smoothing width of ``widths`` in turn, each from the last
    (the first from ``x0``): (solution, the OCP of the last width, its build). A failed
    solve ends the continuation and is returned (its ``success`` False, ``width`` set)."""
    sol, o, built = None, ocp, None
    for w in widths:
        o = replace(ocp, smoothing=Smoothing(w, w))
        built = build(o)
        start = x0 if sol is None else sol["x"]
        sol = solve_nlp(built, x0=start, solvers=solvers)
        sol["width"] = w
        if not sol["success"]:
            break
    return sol, o, built


def node_energy(values: dict, drives, regen_efficiency: float) -> float:
    """The electrical energy of a solution from its powers at the nodes, quarter points and
    midpoints with the exact max() (composite Simpson on the halves of each interval, as
    the OCP), free of how tight the slacks are [J]."""
    total = 0.0
    for k in range(2):
        n = values[f"th{k}"].size - 1
        h = float(values["T"][k]) / n
        for d in drives:
            e, em, e1, e3 = (
                (1.0 - regen_efficiency) * np.maximum(p, 0.0) + regen_efficiency * p
                for p in (
                    values[f"P_{d}{k}"],
                    values[f"Pm_{d}{k}"],
                    values[f"Pq1_{d}{k}"],
                    values[f"Pq3_{d}{k}"],
                )
            )
            total += (
                h
                / 12.0
                * (
                    float(np.sum(e[:-1] + e[1:]))
                    + 2.0 * float(np.sum(em))
                    + 4.0 * float(np.sum(e1 + e3))
                )
            )
    return total


def interpolated_start(x: np.ndarray, layout_from: list, layout_to: list) -> np.ndarray:
    """A solution x of one mesh as the starting point of another of the same case: each
    variable block by its name, copied when the sizes agree, else linearly interpolated
    over its normalised index (nodes onto nodes, interval values onto intervals)."""
    blocks = {name: x[off : off + n] for name, off, n, _ in layout_from}
    out = np.zeros(sum(n for _, _, n, _ in layout_to))
    for name, off, n, _ in layout_to:
        v = blocks[name]
        out[off : off + n] = (
            v
            if v.size == n
            else np.interp(np.linspace(0.0, 1.0, n), np.linspace(0.0, 1.0, v.size), v)
        )
    return out
