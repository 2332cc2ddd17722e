"""Studies of the baseline OCP (issue 3, item 2): agreement with the closed form and mesh
convergence. They compute rows only; vsaopt.reports.optimal writes them."""

from __future__ import annotations

import numpy as np

from vsaopt.closed_form.evaluate import evaluate
from vsaopt.ocp.builders import OcpSpec, build_problem
from vsaopt.ocp.solve import solve
from vsaopt.physics.designs import get_design
from vsaopt.physics.model import Model


def baseline_agreement(
    traj,
    profile,
    model: Model,
    *,
    n_hs: int = 200,
    n_trap: int = 1600,
    objectives=("net", "positive", "absolute"),
    designs=("antagonistic", "serial"),
) -> list[dict]:
    """Baseline OCP (Ipopt) vs the closed form at n = 64001, per design x objective x
    transcription (issue 3, item 2)."""
    from vsaopt.ocp import solve_baseline_ocp

    rows = []
    for d in designs:
        ref = evaluate(d, traj, profile, model, n=64001).totals
        for o in objectives:
            for tr, n in (("hermite-simpson", n_hs), ("trapezoidal", n_trap)):
                r = solve_baseline_ocp(d, traj, profile, model, objective=o, transcription=tr, n=n)
                e = ref[f"energy_{o}_J"]
                rows.append(
                    {
                        "design": d,
                        "serial_drive": model.serial_drive
                        if get_design(d).has_drive_forms
                        else None,
                        "objective": o,
                        "transcription": tr,
                        "n_intervals": r.n,
                        "closed_form_J": e,
                        "ocp_J": r.energy_J,
                        "rel_diff": (r.energy_J - e) / abs(e),
                        "status": r.status,
                        "iterations": r.iterations,
                        "solve_time_s": r.solve_time_s,
                        "balance_residual_J": r.totals["balance"]["residual_J"],
                    }
                )
    return rows


def convergence_study(
    traj,
    profile,
    model: Model,
    *,
    levels: int = 5,
    objectives=("net", "positive"),
    designs=("antagonistic", "serial"),
) -> list[dict]:
    """Energies on meshes halved per level and the observed orders (self-convergence,
    log2 |E_l - E_l+1| / |E_l+1 - E_l+2|, and against the closed form at n = 64001)."""
    rows = []
    for d in designs:
        ref = evaluate(d, traj, profile, model, n=64001).totals
        for o in objectives:
            for tr, n0 in (("trapezoidal", 50), ("hermite-simpson", 25)):
                es, ns = [], []
                for lev in range(levels):
                    spec = OcpSpec(d, o, tr, n0, refine=2**lev)
                    r = solve(build_problem(spec, traj, model, profile=profile))
                    es.append(r.energy_J)
                    ns.append(r.n)
                diffs = np.abs(np.diff(es))
                self_p = [None, None] + [
                    float(np.log2(diffs[i] / diffs[i + 1])) if diffs[i + 1] > 0 else None
                    for i in range(len(diffs) - 1)
                ]
                err = [abs(e - ref[f"energy_{o}_J"]) for e in es]
                ref_p = [None] + [
                    float(np.log2(err[i] / err[i + 1])) if err[i + 1] > 0 else None
                    for i in range(len(err) - 1)
                ]
                for i in range(levels):
                    rows.append(
                        {
                            "design": d,
                            "objective": o,
                            "transcription": tr,
                            "n_intervals": ns[i],
                            "energy_J": es[i],
                            "error_vs_closed_form_J": err[i],
                            "order_vs_closed_form": ref_p[i],
                            "self_convergence_order": self_p[i],
                        }
                    )
    return rows
