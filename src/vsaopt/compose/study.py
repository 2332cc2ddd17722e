"""A composed problem's study: every independent NLP on the worker pool, then its files.

``solve_study`` runs each (design, motor size) NLP (vsaopt.compose.solve.jobs) on up to
``workers`` processes (the numbers do not depend on how many: each NLP is solved alone, in the
same order of starts) and keeps each design's enumeration choice; ``write_study`` writes the
directory atomically as one output session (vsaopt.reports.outdir), the run's input protected.
"""

from __future__ import annotations

from pathlib import Path


def solve_study(problem, workers: int) -> list:
    """Each design's result (vsaopt.compose.solve.DesignResult), in the problem's order."""
    from vsaopt.compose.solve import choose, jobs, solve_job
    from vsaopt.core.parallel import ordered_map

    todo = jobs(problem)
    return choose(problem, ordered_map(lambda i: solve_job(problem, todo[i]), len(todo), workers))


def write_study(problem, results: list, out: Path, *, figures: bool = True) -> dict:
    """Write out/ (result.json, designs.csv, summary.md, histories, the figure); the document."""
    from vsaopt.compose import report
    from vsaopt.compose.designs import get_face
    from vsaopt.compose.evaluate import histories
    from vsaopt.compose.solve import result_problem, stiffness_curve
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
