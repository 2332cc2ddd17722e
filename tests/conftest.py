"""Shared fixtures: the reconstructed throw and its Table I profile; the baseline of the
optimal-stiffness problem (the OCP tests' throw); the baseline on a 2001-point grid and the
serial design sized on it (a spring search of ~10 s, run once for test_sizing and
test_realizable)."""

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
