"""vsaopt: energy-optimal stiffness for antagonistic and series elastic actuators.

Reproduces and extends Laffranchi et al., "Antagonistic and Series Elastic Actuators:
a Comparative Analysis on the Energy Consumption" (IROS 2009).

Python API (same shape as the CLI):

    import vsaopt
    prob = vsaopt.load_problem("paper-baseline", {"throw": {"release_speed": 30.0}})
    run = vsaopt.solve(prob)                    # a result object (vsaopt.results)
    doc = run.to_dict()                         # the JSON document of `vsaopt solve --json`
    t = run.histories["serial"]["t"]            # design -> column -> array over time
    rows = vsaopt.sweep("sweep-ball-mass")      # tidy table: one dict per point

Importing vsaopt imports neither matplotlib nor CasADi; figures are drawn on their own
Figure objects, so the user's matplotlib backend is left alone.
"""

from __future__ import annotations

from pathlib import Path

from vsaopt.core.version import __version__ as __version__


def load_problem(name_or_path: str, overrides: dict | None = None):
    """A validated Problem from problems/NAME.toml or a path (see vsaopt.config.problem)."""
    from vsaopt.config.problem import load_problem as _load

    return _load(name_or_path, overrides)


def solve(problem, out: str | Path | None = None, *, figures: bool = False):
    """Solve a Problem (or a name/path) into its result object (vsaopt.results:
    ``.to_dict()`` is the JSON document, ``.histories`` the time histories); writes its
    files to ``out`` if given."""
    from vsaopt.run.runner import run_problem, write_run

    if isinstance(problem, str):
        problem = load_problem(problem)
    run = run_problem(problem, studies=out is not None)
    if out is not None:
        write_run(run, Path(out), figures=figures)
    return run


def sweep(
    name_or_path: str,
    out: str | Path | None = None,
    *,
    workers: int = 1,
    scheduler: str | None = None,
    resume: bool = False,
) -> list[dict]:
    """Run a sweep file; returns the tidy table (one dict per point, in sweep order)."""
    import tempfile

    from vsaopt.run.sweeps import load_sweep, run_sweep

    sw = load_sweep(name_or_path)
    if out is None:
        with tempfile.TemporaryDirectory() as tmp:
            return run_sweep(sw, Path(tmp), workers=workers, scheduler=scheduler, progress=False)
    return run_sweep(
        sw, Path(out), workers=workers, scheduler=scheduler, resume=resume, progress=False
    )
