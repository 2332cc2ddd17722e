"""The CLI's commands on a problem file of the composed layout (vsaopt.config.layout).

``vsaopt solve FILE`` loads the whole problem (vsaopt.compose.problem), solves each design
(vsaopt.compose.solve) on ``--workers`` processes (the numbers do not depend on how many),
prints one table with every design's validity, writes the directory atomically, and exits 1 if
any design's NLP failed. Flags a composed problem has no use for are refused, naming the flag.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from vsaopt.core.errors import InputError, SolverFailed

#: flags of `vsaopt solve` with no effect on a composed problem, and why
NO_EFFECT = {
    "histories": "a composed problem writes its histories as its histories key says "
    "(default true; --set histories=true)",
    "columns": "a composed problem prints its one table",
    "all_columns": "a composed problem prints its one table",
    "verbose": "Ipopt's log is not shown for composed problems",
}


def _load(args):
    from vsaopt.compose.cases import load_cases
    from vsaopt.config.layout import composed_path
    from vsaopt.config.problem import merge, parse_override

    path = composed_path(args.problem)
    ov: dict = {}
    for item in getattr(args, "set", []) or []:
        ov = merge(ov, parse_override(item))
    traj = getattr(args, "trajectory", None)
    if traj is not None:
        ov = merge(ov, {"task": {"csv": str(Path(traj).resolve()), "opensim": None}})
    return path, load_cases(path, overrides=ov)


def written_names(problem) -> tuple[str, ...]:
    """The files a composed run writes at the top of its directory (an input of the run under
    one of these names in --out would be replaced: refused before solving)."""
    fixed = ("result.json", "designs.csv", "summary.md", "study.json", "cases.csv")
    return fixed + tuple(f"histories_{d}.csv" for d in problem.designs)


def solve_composed(args) -> int:
    """`vsaopt solve FILE` for a composed problem file (module docstring)."""
    from vsaopt.compose import report
    from vsaopt.compose.study import solve_cases, write_cases
    from vsaopt.core.parallel import default_workers
    from vsaopt.reports.common import check_out_dir
    from vsaopt.run import WORKERS_MAX, outputs

    for flag, why in NO_EFFECT.items():
        if getattr(args, flag, None):
            raise InputError(f"--{flag.replace('_', '-')} has no effect: {why}")
    workers = args.workers if args.workers is not None else default_workers()
    if not 1 <= workers <= WORKERS_MAX:
        raise InputError(f"--workers must be an integer in 1..{WORKERS_MAX}")
    scheduler = getattr(args, "scheduler", None)
    if scheduler is not None:
        from vsaopt.run.sweep_workers import check_scheduler_address

        check_scheduler_address(scheduler)
        if args.workers is not None:
            raise InputError(
                "--workers: local processes do not apply with --scheduler (the cluster's "
                "workers solve the study); give one of them"
            )
    path, cases = _load(args)
    problem = cases[0].problem
    changed = outputs.changes(
        path, problem.name, sets=bool(args.set), trajectory=args.trajectory is not None
    )
    out = Path(args.out) if args.out else outputs.default_out(problem.name, changed)
    check_out_dir(out)
    outputs.check_replace(out, problem.name, changed, force=getattr(args, "force", False))
    inputs = tuple(sorted({Path(f) for c in cases for f in c.problem.task.inputs}))
    outputs.check_inputs(out, inputs, written_names(problem))
    client = None
    if scheduler is not None:
        from vsaopt.run.sweep_workers import connect

        client = connect(scheduler)
    if not args.quiet and not args.json:
        what = ", ".join(problem.designs) if len(cases) == 1 else f"{len(cases)} cases"
        pool = f"the cluster at {scheduler}" if client else f"{workers} workers"
        print(f"solving {problem.name}: {what} ({pool})", file=sys.stderr)
    try:
        results = solve_cases(cases, workers, client=client)
    finally:
        if client is not None:
            client.close()
    doc = write_cases(cases, results, out, figures=not args.no_figures)
    if args.json:
        print(json.dumps(doc, indent=2))
    elif len(cases) == 1 and not cases[0].name:
        if problem.calibration:
            print(report.calibration_line(problem.calibration))
        rows = [report.row(r) for r in results[0]]
        print(report.table_text(rows), end="")
        for r in results[0]:
            for line in report.notes(problem, r):
                print(line)
        print(f"results written to {out}/")
    else:
        for c in cases:
            if c.problem.calibration:
                print(f"[{c.name}] {report.calibration_line(c.problem.calibration)}")
        print(report.table_text(report.study_rows(cases, results)), end="")
        for line in report.study_notes(cases, results):
            print(line)
        if cases[0].report:  # a sweep's finding (vsaopt.compose.sweep_report)
            print((out / "finding.md").read_text().partition("\n\n")[2], end="")
        print(f"results written to {out}/")
    failed = [
        f"{c.name + ': ' if c.name else ''}{r.design}"
        for c, res in zip(cases, results, strict=True)
        for r in res
        if not r.success and not r.infeasible
    ]
    if failed:
        raise SolverFailed(f"{problem.name}: no start converged for {', '.join(failed)}")
    return 0


def show_composed(args) -> int:
    """`vsaopt show FILE` for a composed problem: the resolved problem as JSON."""
    from vsaopt.compose.report import document

    _, cases = _load(args)
    docs = {}
    for c in cases:
        doc = document(c.problem, [], {})
        doc.pop("designs")
        doc.pop("best")
        doc.pop("stiffness_curves")
        doc["designs"] = list(c.problem.designs)
        docs[c.name] = doc
    print(json.dumps(docs[""] if list(docs) == [""] else {"cases": docs}, indent=2))
    return 0
