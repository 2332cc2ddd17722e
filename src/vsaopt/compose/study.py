"""A composed problem's study: every independent NLP on the worker pool, then its files.

``solve_study`` runs each (design, motor size) NLP (vsaopt.compose.solve.jobs) on up to
``workers`` processes (the numbers do not depend on how many: each NLP is solved alone, in the
same order of starts) and keeps each design's enumeration choice; ``write_study`` writes the
directory atomically as one output session (vsaopt.reports.outdir), the run's input protected.
"""

from __future__ import annotations

import math
from pathlib import Path

from vsaopt.compose.solve import DesignResult, solve_design


def solve_study(problem, workers: int) -> list:
    """Each design's result (vsaopt.compose.solve.DesignResult), in the problem's order."""
    from vsaopt.core.parallel import ordered_map

    todo = jobs(problem)
    return choose(problem, ordered_map(lambda i: solve_job(problem, todo[i]), len(todo), workers))


def write_study(problem, results: list, out: Path, *, figures: bool = True) -> dict:
    """Write out/ (result.json, designs.csv, summary.md, histories, the figure); the document."""
    from vsaopt.compose import report
    from vsaopt.compose.designs import get_face
    from vsaopt.compose.evaluate import histories
    from vsaopt.compose.solve import stiffness_curve
    from vsaopt.reports.outdir import output_session, write_atomically

    curves, hist = {}, {}
    for r in results:
        if r.success:
            prob = result_problem(problem, r)
            curves[r.design] = stiffness_curve(prob, r.design, r.params)
            hist[r.design] = histories(
                prob, get_face(r.design), r.params, 2 * problem.mesh.intervals
            )
    holder: dict = {}

    def writer(tmp: Path) -> None:
        holder["doc"] = report.write(problem, results, curves, hist, tmp, figures=figures)

    with output_session(out, tuple(Path(f) for f in problem.task.inputs)):
        write_atomically(out, writer)
    return holder["doc"]


def with_motor(problem, size: str):
    """The problem with every drive on the catalogue size ``size``."""
    from dataclasses import replace

    from vsaopt.compose.motor import catalogue_train

    train = catalogue_train(size, problem.device.train.count)
    return replace(problem, device=replace(problem.device, train=train, motor=size))


def result_problem(problem, res: DesignResult):
    """The problem a result was evaluated on: its motor size, its decided motion."""
    from dataclasses import replace

    prob = with_motor(problem, res.motor) if problem.device.candidates else problem
    if res.motion:
        prob = replace(prob, task=prob.task.fixed(res.motion))
    return prob


def jobs(problem) -> list[tuple[str, str, float | None]]:
    """The independent NLPs of a problem: (design, motor size or "", gear ratio or None), one
    per catalogue size when the device enumerates them, and per sold ratio when
    decisions.gear_ratio = "catalogue" (each candidate solved, none rounded)."""
    from vsaopt.compose.motor import catalogue_train

    out = []
    for d in problem.designs:
        for z in problem.device.candidates or ("",):
            if problem.decisions.gear_ratio == "catalogue":
                train = catalogue_train(z, 1) if z else problem.device.train
                out += [(d, z, float(r)) for r in train.gearhead.ratios]
            else:
                out.append((d, z, None))
    return out


def solve_job(problem, job: tuple) -> DesignResult:
    """One (design, size, ratio) NLP (``jobs``)."""
    from dataclasses import replace

    design, size, ratio = job
    prob = with_motor(problem, size) if size else problem
    if ratio is not None:
        train = prob.device.train
        train = replace(train, gearhead=replace(train.gearhead, ratio=ratio))
        prob = replace(
            prob,
            device=replace(prob.device, train=train),
            decisions=replace(prob.decisions, gear_ratio=False),
        )
    res = solve_design(prob, design)
    decided = res.decided | ({"gear_ratio": ratio} if ratio is not None and res.success else {})
    return replace(res, motor=size or problem.device.motor, decided=decided)


def choose(problem, results: list[DesignResult]) -> list[DesignResult]:
    """Per design, the enumeration's row: the valid success of lowest (exact) objective, else
    the lowest success, else the first candidate; every candidate listed in ``candidates``."""
    from dataclasses import replace

    out = []
    for d in problem.designs:
        rows = [r for r in results if r.design == d]  # every size and ratio of the design
        if len(rows) == 1:
            out.append(rows[0])
            continue
        ok = [r for r in rows if r.success]
        valid = [r for r in ok if r.metrics["valid"]]
        if ok:
            pick = min(valid or ok, key=lambda r: r.metrics["objective"])
        else:  # the least violated candidate
            pick = max(rows, key=lambda r: _worst_margin(r.metrics))
        table = [
            {
                "motor": r.motor,
                "status": r.status,
                "valid": bool(r.success and r.metrics["valid"]),
                "objective": r.metrics.get("objective") if r.success else None,
                **r.decided,
            }
            for r in rows
        ]
        out.append(replace(pick, candidates=table))
    return out


def _worst_margin(m: dict) -> float:
    return min([v["margin"] for v in m.get("limits", {}).values()] or [-math.inf])
