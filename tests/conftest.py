"""Shared fixtures: the reconstructed throw and its Table I profile."""

import matplotlib
import pytest

matplotlib.use("Agg")

from vsaopt.stiffness import identify_stiffness  # noqa: E402
from vsaopt.throw import ThrowParams, reconstruct_throw  # noqa: E402


@pytest.fixture(scope="session")
def throw():
    return reconstruct_throw(ThrowParams(release_speed=30.0))


@pytest.fixture(scope="session")
def profile(throw):
    return identify_stiffness(throw).profile(throw.t_start, throw.t_end)
