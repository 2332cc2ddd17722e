"""A composed problem's study: every independent NLP on the worker pool, then its files.

``solve_study`` runs each (design, motor size) NLP (vsaopt.compose.solve.jobs) on up to
``workers`` processes (the numbers do not depend on how many: each NLP is solved alone, in the
same order of starts) and keeps each design's enumeration choice; ``solve_cases`` does so for
every case of a study (vsaopt.compose.cases) on one pool. ``write_study`` / ``write_cases`` write
the directory atomically as one output session (vsaopt.reports.outdir), the run's input protected.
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


def solve_cases(cases, workers: int, client=None) -> list[list]:
    """Each case's results (``solve_study``), every case's NLPs on one pool: ``workers`` local
    processes, or a Dask distributed ``client``'s workers (the numbers do not depend on the
    pool: each NLP is solved alone, in the same order of starts)."""
    from vsaopt.core.parallel import ordered_map

    todo = [(i, job) for i, c in enumerate(cases) for job in jobs(c.problem)]
    if client is not None:
        flat = _on_cluster(client, [(cases[i].problem, job) for i, job in todo])
    else:
        flat = ordered_map(
            lambda n: solve_job(cases[todo[n][0]].problem, todo[n][1]), len(todo), workers
        )
    return [
        choose(c.problem, [r for (j, _), r in zip(todo, flat, strict=True) if j == i])
        for i, c in enumerate(cases)
    ]


def _on_cluster(client, work: list) -> list:
    """solve_job of each (problem, job) on the cluster, in order; a lost cluster or worker is
    one line (SolverFailed), nothing written."""
    from vsaopt.core.errors import SolverFailed

    futures = [client.submit(solve_job, prob, job, pure=False) for prob, job in work]
    try:
        return client.gather(futures)
    except Exception as exc:  # noqa: BLE001 - any loss of the cluster is one line
        reason = " ".join(str(exc).split())[:160] or exc.__class__.__name__
        raise SolverFailed(f"the Dask cluster did not return every NLP ({reason})") from None


def _extras(problem, results: list) -> tuple[dict, dict]:
    """The stiffness curves and histories of the successful designs."""
    from vsaopt.compose.designs import get_face
    from vsaopt.compose.evaluate import histories
    from vsaopt.compose.solve import stiffness_curve

    curves, hist = {}, {}
    for r in results:
        if r.success:
            prob = result_problem(problem, r)
            curves[r.design] = stiffness_curve(prob, r.design, r.params)
            hist[r.design] = histories(
                prob, get_face(r.design), r.params, 2 * problem.mesh.intervals
            )
    return curves, hist


def write_study(problem, results: list, out: Path, *, figures: bool = True) -> dict:
    """Write out/ (result.json, designs.csv, summary.md, histories, the figure); the document."""
    return write_cases([_One(problem)], [results], out, figures=figures)


class _One:
    """A problem as the one case of a file without cases."""

    name = ""
    report = None

    def __init__(self, problem) -> None:
        self.problem = problem


def write_cases(cases, results: list[list], out: Path, *, figures: bool = True) -> dict:
    """Write out/: a file without cases as ``write_study`` does; a study of cases one directory
    per case (the same files) and at the top study.json, cases.csv and summary.md with every
    case's rows and validity (vsaopt.compose.report.study_files). Returns the document."""
    from vsaopt.compose import report
    from vsaopt.compose.figures import for_case
    from vsaopt.reports.outdir import output_session, write_atomically

    holder: dict = {}

    def writer(tmp: Path) -> None:
        docs = {}
        for c, res in zip(cases, results, strict=True):
            curves, hist = _extras(c.problem, res)
            where = tmp / c.name if c.name else tmp
            where.mkdir(exist_ok=True)
            keep = not (c.report and c.report.get("histories") is False)  # a sweep's choice
            drawn = for_case(c.problem.figures, getattr(c, "group", ""))
            docs[c.name] = report.write(
                c.problem, res, curves, hist if keep else {}, where, figures and keep, drawn
            )
        if (cases[0].problem.paper or {}).get("table_iii"):  # the paper's (vsaopt.paper)
            from vsaopt.paper import table_iii

            table_iii.write(cases, docs, tmp)
        if len(cases) == 1 and not cases[0].name:
            holder["doc"] = docs[""]
            return
        holder["doc"] = report.study_files(cases, results, docs, tmp)
        if cases[0].report:  # a sweep's curves (vsaopt.compose.sweep_report)
            from vsaopt.compose import sweep_report

            sweep_report.write(cases, results, tmp, figures=figures)

    inputs = sorted({Path(f) for c in cases for f in c.problem.task.inputs})
    with output_session(out, tuple(inputs)):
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
    import itertools

    from vsaopt.compose.designs import get_face
    from vsaopt.compose.motor import catalogue_train

    out = []
    for d in problem.designs:
        face = get_face(d)
        for z in problem.device.candidates or ("",):
            if problem.decisions.gear_ratio == "catalogue":
                train = catalogue_train(z, 1) if z else problem.device.train
                ratios = [float(r) for r in train.gearhead.ratios]
                if hasattr(face, "drives"):  # every combination of its drives' ratios
                    n = len(face.drive_names)
                    out += [(d, z, c) for c in itertools.product(ratios, repeat=n)]
                else:
                    out += [(d, z, r) for r in ratios]
            else:
                out.append((d, z, None))
    return out


def solve_job(problem, job: tuple) -> DesignResult:
    """One (design, size, ratio) NLP (``jobs``)."""
    from dataclasses import replace

    from vsaopt.compose.designs import get_face

    design, size, ratio = job
    prob = with_motor(problem, size) if size else problem
    chosen: dict = {}
    if isinstance(ratio, tuple):  # one ratio per drive (a design of several drives)
        prob = replace(
            prob,
            device=replace(prob.device, drive_ratios=ratio),
            decisions=replace(prob.decisions, gear_ratio=False),
        )
        names = get_face(design).drive_names
        chosen = {f"gear_ratio_{n}": r for n, r in zip(names, ratio, strict=True)}
    elif ratio is not None:
        train = prob.device.train
        train = replace(train, gearhead=replace(train.gearhead, ratio=ratio))
        prob = replace(
            prob,
            device=replace(prob.device, train=train),
            decisions=replace(prob.decisions, gear_ratio=False),
        )
        chosen = {"gear_ratio": ratio}
    res = solve_design(prob, design)
    decided = res.decided | (chosen if res.success else {})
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
