"""Shared fixtures: the reconstructed throw and its Table I profile."""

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
