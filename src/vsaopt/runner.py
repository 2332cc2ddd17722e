"""Solve a loaded problem: dispatch on its kind, write its results, return its document."""

from __future__ import annotations

from pathlib import Path

from vsaopt.errors import InputError
from vsaopt.problem import Problem, to_baseline_spec


def solve_baseline(problem: Problem, out: Path | None, *, figures: bool = True):
    """Closed-form baseline (Table III) for both designs; returns (document, text)."""
    from vsaopt.baseline import run_baseline
    from vsaopt.report import baseline_document, summary_text, write_baseline

    result = run_baseline(to_baseline_spec(problem))
    doc = baseline_document(result, problem.name)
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
