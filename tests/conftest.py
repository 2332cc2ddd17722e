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
  test_device_ocp, test_figures_style, test_ocp_free_throw, test_ocp_optimal,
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
"""

import matplotlib
import pytest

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


@pytest.hookimpl(trylast=True)
def pytest_collection_modifyitems(config, items):
    """The tests marked slow first, the rest after, each in collection order (a stable
    sort, after pytest's own reordering by fixture parameters)."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)
