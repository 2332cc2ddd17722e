"""The Python API's functions: load_problem, solve, sweep (re-exported by ``vsaopt``).

Each checks its arguments before any work, as the CLI checks its options: TypeError for a
wrong type and InputError (a ValueError) for a bad value, each naming the argument.
"""

from __future__ import annotations

import os
from pathlib import Path

from vsaopt.core.fields import got


def _out_arg(out: object) -> Path:
    """An ``out=`` argument as a Path: a str or os.PathLike path, checked like --out
    (TypeError or InputError naming ``out``), in which a directory can be made."""
    from vsaopt.core.files import check_path_arg
    from vsaopt.reports.common import check_out_dir

    if not isinstance(out, str | os.PathLike):
        raise TypeError(f"out: expected a path (str or os.PathLike) or None, got {got(out)}")
    text = os.fspath(out)
    if not isinstance(text, str):
        raise TypeError("out: expected a str path, got bytes")
    check_path_arg("out", text)
    check_out_dir(Path(text), "out")
    return Path(text)


def _flag(value: object, name: str) -> bool:
    if not isinstance(value, bool):
        raise TypeError(f"{name}: expected True or False, got {got(value)}")
    return value


def load_problem(name_or_path: str | os.PathLike, overrides: dict | None = None):
    """A validated Problem from problems/NAME.toml or a path (a str or os.PathLike; see
    vsaopt.config.problem); ``overrides`` a dict of settings tables, e.g.
    ``{"throw": {"release_speed": 30.0}}``. TypeError naming the argument of a wrong type,
    InputError (a ValueError) for a bad value."""
    from vsaopt.config.problem import load as _load

    return _load(name_or_path, overrides, source="overrides")


def solve(problem, out: str | os.PathLike | None = None, *, figures: bool = False):
    """Solve a Problem (or a name/path) into its result object (vsaopt.results:
    ``.to_dict()`` is the JSON document, ``.histories`` the time histories); writes its
    files to ``out`` if given (checked before solving)."""
    from vsaopt.config.problem import Problem
    from vsaopt.run.runner import inputs_of, run_problem, write_run

    if not isinstance(problem, Problem | str | os.PathLike):
        raise TypeError(
            "problem: expected a Problem (vsaopt.load_problem), a problem name or a path, got "
            f"{got(problem)}"
        )
    _flag(figures, "figures")
    out_path = None if out is None else _out_arg(out)
    if not isinstance(problem, Problem):
        problem = load_problem(problem)
    run = run_problem(problem, studies=out_path is not None)
    if out_path is not None:
        write_run(run, out_path, figures=figures, protect=inputs_of(problem))
    return run


def sweep(
    name_or_path: str | os.PathLike,
    out: str | os.PathLike | None = None,
    *,
    workers: int = 1,
    scheduler: str | None = None,
    resume: bool = False,
) -> list[dict]:
    """Run a sweep file; returns the tidy table (one dict per point, in sweep order). The
    arguments are checked before any work, as the CLI checks its options (TypeError for a
    wrong type, InputError for a bad value, each naming the argument)."""
    import tempfile

    from vsaopt.config.problem import name_arg
    from vsaopt.run import check_workers
    from vsaopt.run.sweeps import check_scheduler_address, load_sweep, run_sweep

    name = name_arg(name_or_path)
    check_workers(workers)
    _flag(resume, "resume")
    if scheduler is not None:
        if not isinstance(scheduler, str):
            raise TypeError(f"scheduler: expected a str or None, got {got(scheduler)}")
        check_scheduler_address(scheduler, "scheduler")
        if workers != 1:
            from vsaopt.core.errors import InputError

            raise InputError(
                "workers: local processes do not apply with scheduler (the cluster's workers "
                "run the sweep); give one of them"
            )
    out_path = None if out is None else _out_arg(out)
    from vsaopt.config.layout import composed_path

    if composed_path(name) is not None:
        return _composed_sweep(composed_path(name), out_path, workers, scheduler, resume)
    sw = load_sweep(name)
    if out_path is None:
        with tempfile.TemporaryDirectory() as tmp:
            return run_sweep(sw, Path(tmp), workers=workers, scheduler=scheduler, progress=False)
    return run_sweep(
        sw, out_path, workers=workers, scheduler=scheduler, resume=resume, progress=False
    )


def _composed_sweep(path: Path, out: Path | None, workers: int, scheduler, resume: bool):
    """A composed study's [sweep] (vsaopt.compose.cases): solved whole on ``workers`` local
    processes or the ``scheduler``'s cluster; its rows (vsaopt.compose.sweep_report.rows)."""
    from vsaopt.compose.cases import load_cases
    from vsaopt.compose.study import solve_cases, write_cases
    from vsaopt.compose.sweep_report import rows
    from vsaopt.core.errors import InputError

    if resume:
        raise InputError("resume: has no effect on a composed study (it is solved whole)")
    cases = load_cases(path)
    if cases[0].swept is None:
        raise InputError(f"{path}: not a sweep (no [sweep] table): solve it with vsaopt.solve")
    client = None
    if scheduler is not None:
        from vsaopt.run.sweep_workers import connect

        client = connect(scheduler)
    try:
        results = solve_cases(cases, workers, client=client)
    finally:
        if client is not None:
            client.close()
    if out is not None:
        write_cases(cases, results, out)
    return rows(cases, results)
