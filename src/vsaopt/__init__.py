"""vsaopt: energy-optimal stiffness for antagonistic and series elastic actuators.

Reproduces and extends Laffranchi et al., "Antagonistic and Series Elastic Actuators:
a Comparative Analysis on the Energy Consumption" (IROS 2009).

Python API (same shape as the CLI; docs/api.md):

    import vsaopt
    prob = vsaopt.load_problem("paper-baseline", {"throw": {"release_speed": 30.0}})
    run = vsaopt.solve(prob)                    # a result object (vsaopt.BaselineRun, ...)
    doc = run.to_dict()                         # the JSON document of `vsaopt solve --json`
    t = run.histories["serial"]["t_s"]          # design -> column -> array over time
    rows = vsaopt.sweep("sweep-ball-mass")      # tidy table: one dict per point
    p = vsaopt.load_composed("problems/gait.toml")  # a composed problem (vsaopt.compose)
    best = vsaopt.solve_study(p, workers=1)     # one vsaopt.DesignResult per design
    cases = vsaopt.load_cases("problems/throw-stiffness.toml")  # a study's cases
    per_case = vsaopt.solve_cases(cases, workers=2)  # [[DesignResult, ...] per case]

``__all__`` lists the public names: the functions, the exception classes, the problem and
result types (imported when first asked, so that importing vsaopt loads neither numpy,
matplotlib nor CasADi). Figures are drawn on their own Figure objects, so the user's
matplotlib backend is left alone.
"""

from vsaopt.api import load_problem, solve, sweep
from vsaopt.core.errors import InputError, SolverFailed, SweepInterrupted, VsaoptError

#: public name -> the module that defines it (imported on first access)
_LAZY = {
    "Problem": "vsaopt.config.problem",
    "Settings": "vsaopt.config.settings",
    "Case": "vsaopt.results.cases",
    "BaselineRun": "vsaopt.results",
    "OptimalRun": "vsaopt.results",
    "FreeThrowRun": "vsaopt.results",
    "RealizableRun": "vsaopt.results",
    "DeviceRun": "vsaopt.results",
    # the composed layout (vsaopt.compose; docs/architecture.md)
    "ComposedProblem": "vsaopt.compose.problem",
    "load_composed": "vsaopt.compose.problem",
    "DesignResult": "vsaopt.compose.solve",
    "solve_study": "vsaopt.compose.study",
    "StudyCase": "vsaopt.compose.cases",
    "load_cases": "vsaopt.compose.cases",
    "solve_cases": "vsaopt.compose.study",
    "write_cases": "vsaopt.compose.study",
}

__all__ = [
    "load_problem",
    "solve",
    "sweep",
    "VsaoptError",
    "InputError",
    "SolverFailed",
    "SweepInterrupted",
    *_LAZY,
]


def __getattr__(name: str):
    """The lazily imported public types, and ``vsaopt.__version__`` (read when first
    asked, vsaopt.core.version)."""
    if name == "__version__":
        from vsaopt.core.version import version

        return version()
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*__all__, "__version__"])
