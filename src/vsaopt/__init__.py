"""vsaopt: energy-optimal stiffness for antagonistic and series elastic actuators.

Reproduces and extends Laffranchi et al., "Antagonistic and Series Elastic Actuators:
a Comparative Analysis on the Energy Consumption" (IROS 2009).

Python API (same shape as the CLI):

    import vsaopt
    prob = vsaopt.load_problem("paper-baseline", {"throw": {"release_speed": 30.0}})
    doc = vsaopt.solve(prob)                    # the JSON document of `vsaopt solve --json`
    rows = vsaopt.sweep("sweep-ball-mass")      # tidy table: one dict per point
"""

from __future__ import annotations

from pathlib import Path

__version__ = "0.1.0"


def load_problem(name_or_path: str, overrides: dict | None = None):
    """A validated Problem from problems/NAME.toml or a path (see vsaopt.problem)."""
    from vsaopt.problem import load_problem as _load

    return _load(name_or_path, overrides)


def solve(problem, out: str | Path | None = None, *, figures: bool = False) -> dict:
    """Solve a Problem (or a name/path); returns its JSON document; writes to out if given."""
    from vsaopt.runner import solve_problem

    if isinstance(problem, str):
        problem = load_problem(problem)
    doc, _ = solve_problem(problem, Path(out) if out else None, figures=figures)
    return doc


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

    from vsaopt.sweeps import load_sweep, run_sweep

    sw = load_sweep(name_or_path)
    if out is None:
        with tempfile.TemporaryDirectory() as tmp:
            return run_sweep(sw, Path(tmp), workers=workers, scheduler=scheduler, progress=False)
    return run_sweep(
        sw, Path(out), workers=workers, scheduler=scheduler, resume=resume, progress=False
    )
