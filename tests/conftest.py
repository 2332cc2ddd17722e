"""Shared fixtures: the reconstructed throw and its Table I profile; the baseline of the
optimal-stiffness problem (the OCP tests' throw); the baseline on a 2001-point grid and the
serial design sized on it (a spring search of ~10 s, run once for test_sizing and
test_realizable); the realizable-designs problem run on a small mesh (its four spring
searches, ~60 s, run once for test_realizable and test_bench_sized).

Parallel runs (pyproject: ``-n auto --dist loadgroup``, pytest-xdist). Each worker is a
process of its own: session fixtures are computed once per worker that needs them, and a
module-scoped fixture once per run of consecutive tests of its module in a worker. So:

* a module whose module-scoped fixtures cost seconds carries
  ``pytestmark = pytest.mark.xdist_group(<module name>)``: its tests run in one worker, in
  order, and each such fixture is computed once per run (test_cli, test_benchmark,
  test_device_ocp with test_device_resim, test_figures_style, test_ocp_free_throw, test_ocp_optimal,
  test_readings, test_sweep, test_tasks_and_designs, test_terminal);
* the spring searches (serial_sized, realizable_run) are shared by test_realizable,
  test_sizing, test_bench_sized and test_motor_starts' worker-count test, all in the
  group "sized-springs" (and within a worker the searches of one throw share their shape
  screens: vsaopt.studies.sizing_screen.feasible_shapes is cached);
* tests marked ``slow`` are collected first (pytest_collection_modifyitems below): xdist
  hands tests out in collection order, groups of more tests first, so a long test handed
  out last would leave the other worker idle while it runs.

No test may depend on the worker or the order it runs in: every test writes under its own
tmp_path, ports are asked of the OS, and process-wide state a test changes is restored.

One BLAS thread per process (OPENBLAS_NUM_THREADS=1 unless the environment sets it, before
numpy or casadi is imported; inherited by the xdist workers, the CLI subprocesses and the
pools): xdist already runs one worker per CPU, and OpenBLAS' own threads (numpy's and the
one under casadi's MUMPS) only oversubscribe the CPUs and spin. The OCPs' systems are far
too small to gain from them: tests/test_device_ocp.py -n 0 spent 46.1 CPU-s with them
(5.8 s of it system time, the spinning) and 39.7 without, side by side on the shared
machine, same results.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import matplotlib  # noqa: E402
import pytest  # noqa: E402

matplotlib.use("Agg")

from vsaopt.physics.stiffness import identify_stiffness  # noqa: E402
from vsaopt.tasks.throw import ThrowParams, reconstruct_throw  # noqa: E402


@pytest.fixture(scope="session")
def throw():
    return reconstruct_throw(ThrowParams(release_speed=30.0))


@pytest.fixture(scope="session")
def profile(throw):
    return identify_stiffness(throw).profile(throw.t_start, throw.t_end)


@pytest.fixture(scope="session")
def optimal_result_keys():
    """Keys the issue asks of every optimal-stiffness result (``--json`` ``results``)."""
    return frozenset(
        {
            "design",
            "objective",
            "baseline_energy_J",
            "optimal_energy_J",
            "status",
            "iterations",
            "solve_time_s",
            "reevaluated_energy_J",
        }
    )


@pytest.fixture(scope="session")
def optimal_base():
    """run_baseline of the optimal-stiffness problem (its calibrated throw and profile)."""
    from vsaopt.config.problem import load_problem, to_baseline_spec
    from vsaopt.studies.baseline import run_baseline

    return run_baseline(to_baseline_spec(load_problem("optimal-stiffness")))


@pytest.fixture(scope="session")
def base_2001():
    from vsaopt.studies.baseline import BaselineSpec, run_baseline

    return run_baseline(BaselineSpec(grid_points=2001))


@pytest.fixture(scope="session")
def serial_sized(base_2001):
    """The serial design on the search's bank of springs (SizingSettings(refine=False)),
    its compression window with a 1 % margin: vsaopt.studies.realizable.SizedDesign, whose
    ``sizing`` is size_design's result."""
    from vsaopt.studies.realizable import sized_design
    from vsaopt.studies.sizing import SizingSettings

    return sized_design("serial", base_2001, SizingSettings(refine=False), margin=0.01)


@pytest.fixture(scope="session")
def rigid_device_case():
    """The device study's whole chain for the rigid drive's fastest throw on 16 + 12
    intervals, two starts, one refinement (vsaopt.studies.device_throw.solve_case): shared
    by test_device_ocp (the chain's row) and test_device_resim (its re-simulation report),
    one xdist group, so solved once."""
    from vsaopt.core.params import BodyParams
    from vsaopt.specs.device import DeviceParams
    from vsaopt.studies.device_throw import Case, solve_case

    params = DeviceParams(nodes_push=16, nodes_brake=12, starts=2, refinements=1)
    return params, solve_case(Case("rigid", "max_speed", None), params, BodyParams(), 0.05)


@pytest.fixture(scope="session")
def realizable_problem():
    """realizable-designs on 120 intervals (the mesh is not what its tests are about: the
    sizing, the keys, the re-evaluation, the findings), two objectives."""
    from vsaopt.config.problem import load_problem

    return load_problem(
        "realizable-designs", {"ocp": {"intervals": 120, "objectives": ["net", "positive"]}}
    )


@pytest.fixture(scope="session")
def realizable_run(realizable_problem):
    from vsaopt.run.runner import run_problem

    return run_problem(realizable_problem)


@pytest.fixture(autouse=True)
def _run_context_restored():
    """The run's context variables (the worker count, the progress reporter, verbosity, the
    table view) back as they were after each test: the CLI's main(), which some tests call
    in-process, sets them for the rest of the process, and a later test in the same xdist
    worker would otherwise run with --workers' default (2 on two CPUs: run_problem then
    starts process pools, e.g. the device tests' small runs, ~10 CPU-s more each)."""
    from vsaopt.core import progress
    from vsaopt.reports import terminal

    saved = [
        (v, v.get()) for v in (progress.WORKERS, progress.VERBOSE, progress.REPORTER, terminal.VIEW)
    ]
    yield
    for var, value in saved:
        if var.get() is not value:
            var.set(value)


@pytest.hookimpl(trylast=True)
def pytest_collection_modifyitems(config, items):
    """The tests marked slow first, the rest after, each in collection order (a stable
    sort, after pytest's own reordering by fixture parameters)."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)
