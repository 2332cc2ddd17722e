"""Solve a loaded problem: dispatch on its kind, write its results, return its document."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vsaopt.errors import InputError, SolverFailed
from vsaopt.problem import Problem, to_baseline_spec


def ipopt_options(settings: dict) -> dict:
    """Ipopt options from a problem's [ocp] settings."""
    ocp = settings["ocp"]
    return {"max_iter": ocp["ipopt_max_iter"], "tol": ocp["ipopt_tol"]}


def confirm_by_ocp(result, settings: dict) -> dict:
    """Each design's baseline solved as an OCP (stiffness fixed, motion imposed) by Ipopt.

    Returns per design ocp_energy_J, ocp_status, ocp_iterations and the relative
    difference to the closed form; a failed solve raises SolverFailed.
    """
    from vsaopt.ocp import solve_baseline_ocp

    ocp = settings["ocp"]
    out = {}
    for design, ev in result.evaluations.items():
        res = solve_baseline_ocp(
            design,
            result.trajectory,
            result.profile,
            result.spec.model,
            transcription=ocp["transcription"],
            n=ocp["intervals"],
        )
        if not res.success:
            raise SolverFailed(
                f"{design} baseline OCP: Ipopt returned {res.status} "
                f"after {res.iterations} iterations"
            )
        closed = ev.totals["energy_J"]
        out[design] = {
            "ocp_energy_J": res.energy_J,
            "ocp_status": res.status,
            "ocp_iterations": res.iterations,
            "ocp_solve_time_s": res.solve_time_s,
            "ocp_transcription": ocp["transcription"],
            "ocp_intervals": ocp["intervals"],
            "ocp_rel_diff_to_closed_form": (res.energy_J - closed) / max(abs(closed), 1e-12),
        }
    return out


def solve_baseline(problem: Problem, out: Path | None, *, figures: bool = True):
    """Closed-form baseline (Table III) for both designs, confirmed by the OCP."""
    from vsaopt.baseline import run_baseline
    from vsaopt.report import baseline_document, summary_text, write_baseline

    result = run_baseline(to_baseline_spec(problem))
    doc = baseline_document(result, problem.name)
    if problem.settings["ocp"].get("confirm_baseline", True):
        for design, extra in confirm_by_ocp(result, problem.settings).items():
            doc["designs"][design] |= extra
    if out is not None:
        write_baseline(result, out, doc, figures=figures)
    return doc, summary_text(result, doc)


@dataclass(frozen=True)
class WarmVector:
    """A finished NLP's primal and dual solution: plain arrays, safe to send to a worker."""

    x: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray


def losses_from_settings(settings: dict):
    """ActuatorLosses of a problem's [losses] table, or None when every loss is zero.

    Linear drives (antagonistic q1, q2; serial preload ``tune``) take the ``*_linear``
    values, the serial output drive ``drive`` the ``*_rotary`` ones.
    """
    from vsaopt.ocp import ActuatorLosses, MotorLosses

    ls = settings["losses"]
    eta = ls["regen_efficiency"]

    def motor(kind: str) -> MotorLosses:
        return MotorLosses(
            viscous=ls[f"viscous_{kind}"],
            coulomb=ls[f"coulomb_{kind}"],
            coulomb_eps=ls[f"coulomb_eps_{kind}"],
            copper=ls[f"copper_{kind}"],
            regen_efficiency=eta,
        )

    lin, rot = motor("linear"), motor("rotary")
    if lin.is_zero and rot.is_zero:
        return None
    return ActuatorLosses(default=lin, per_drive=(("drive", rot),))


def solve_optimal(problem: Problem, out: Path | None, *, figures: bool, warm_start):
    """Optimal stiffness per design x objective (trajectory imposed), vs the Table I baseline.

    Returns (document, text, warm) with warm = {"design/objective": WarmVector}.
    """
    from vsaopt.baseline import run_baseline
    from vsaopt.ocp import StiffnessSpec, write_optimal_stiffness
    from vsaopt.ocp.optimal import run_one
    from vsaopt.report import write_atomically
    from vsaopt.tables import to_markdown

    s = problem.settings
    ocp = s["ocp"]
    spec = dataclasses.replace(to_baseline_spec(problem), grid_points=1001)
    base = run_baseline(spec)
    losses = losses_from_settings(s)
    stiff = StiffnessSpec(
        mode="free",
        k_min=s["stiffness"]["k_min"],
        k_max=s["stiffness"]["k_max"],
        rate_max=s["stiffness"]["rate_max"],
    )
    results, warm_out = [], {}
    for design in ocp["designs"]:
        for objective in ocp["objectives"]:
            key = f"{design}/{objective}"
            res = run_one(
                design,
                objective,
                base.trajectory,
                base.profile,
                base.spec.model,
                n=ocp["intervals"],
                transcription=ocp["transcription"],
                stiffness=stiff,
                losses=losses,
                ipopt_options=ipopt_options(s),
                warm_start=(warm_start or {}).get(key),
            )
            if not res.success:
                raise SolverFailed(
                    f"{key}: Ipopt returned {res.status} after {res.iterations} iterations"
                )
            results.append(res)
            o = res.optimal
            warm_out[key] = WarmVector(o.x, o.lam_x, o.lam_g)
    rows = [r.row() for r in results]
    doc = {
        "problem": problem.name,
        "tuning_work_convention": base.spec.model.tuning_work_convention,
        "release_speed_rad_per_s": base.release_speed,
        "stiffness_bounds_Nm_per_rad": [stiff.k_min, stiff.k_max],
        "stiffness_rate_max_Nm_per_rad_s": stiff.rate_max,
        "losses": s["losses"],
        "results": rows,
    }
    if out is not None:

        def writer(tmp: Path) -> None:
            write_optimal_stiffness(
                results, tmp, profile=base.profile, meta={"problem": problem.name}
            )

        write_atomically(out, writer)
    cols = [
        "design",
        "objective",
        "baseline_energy_J",
        "optimal_energy_J",
        "saving_pct",
        "reevaluated_energy_J",
        "status",
        "iterations",
        "solve_time_s",
    ]
    text = f"problem: {problem.name}\n\n" + to_markdown(rows, cols)
    return doc, text, warm_out


def solve_problem_full(
    problem: Problem, out: Path | None, *, figures: bool = True, warm_start: dict | None = None
):
    """Solve any problem kind; returns (document, printable summary, warm-start data)."""
    if problem.kind == "sweep":
        raise InputError(f"{problem.name} is a sweep: run it with `vsaopt sweep`")
    if problem.kind == "baseline":
        doc, text = solve_baseline(problem, out, figures=figures)
        return doc, text, None
    if problem.kind == "optimal-stiffness":
        return solve_optimal(problem, out, figures=figures, warm_start=warm_start)
    raise InputError(f"problem kind {problem.kind!r} is not available yet")


def solve_problem(
    problem: Problem, out: Path | None, *, figures: bool = True, warm_start: dict | None = None
):
    """Solve any problem kind; returns (JSON document, printable summary)."""
    doc, text, _ = solve_problem_full(problem, out, figures=figures, warm_start=warm_start)
    return doc, text
