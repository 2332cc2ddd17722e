"""Solve a loaded problem: dispatch on its kind, write its results, return its document."""

from __future__ import annotations

from pathlib import Path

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


def solve_problem(
    problem: Problem, out: Path | None, *, figures: bool = True, warm_start: dict | None = None
):
    """Solve any problem kind; returns (JSON document, printable summary).

    ``warm_start`` is a previous document's ``warm_start`` entry (used by sweeps); kinds
    without an iterative solve ignore it.
    """
    if problem.kind == "sweep":
        raise InputError(f"{problem.name} is a sweep: run it with `vsaopt sweep`")
    if problem.kind == "baseline":
        return solve_baseline(problem, out, figures=figures)
    raise InputError(f"problem kind {problem.kind!r} is not available yet")
