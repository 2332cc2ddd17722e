"""The free throw: motion and stiffness optimised together (issue 3, item 5)."""

import numpy as np
import pytest

from vsaopt.evaluate import Model
from vsaopt.ocp import run_free_throw, write_free_throw


@pytest.fixture(scope="module")
def free(throw, profile):
    return run_free_throw(throw, profile, Model(), n=60)


def test_free_throw_solves_and_beats_tracked(free):
    for r in free:
        assert r.success, (r.design, r.status)
        # freeing the motion enlarges the feasible set: never worse than the tracked optimum
        # up to discretisation (1e-3 relative)
        assert r.free_energy_J <= r.tracked_energy_J * (1 + 1e-3)


def test_free_throw_boundary_conditions(free, throw):
    om_r = throw.sample(np.array([throw.release_time]))[1][0]
    for r in free:
        h = r.free.histories
        assert h["theta_d"][0] == pytest.approx(0.0, abs=1e-8)
        assert h["theta_d"][-1] == pytest.approx(0.0, abs=1e-8)
        i = int(np.nonzero(h["t"] == throw.release_time)[0][-1])  # right side of the node
        assert h["theta_d"][i] == pytest.approx(om_r, rel=1e-8)
        # ball carries off the same energy as in the human throw
        assert r.balance["ball_energy_J"] == pytest.approx(r.tracked.balance["ball_energy_J"])
        # energy balance: residual is discretisation error (< 1 % of the input at n = 60)
        assert abs(r.balance["residual_J"]) < 1e-2 * r.free_energy_J


def test_write_free_throw(free, tmp_path):
    write_free_throw(free, tmp_path)
    assert (tmp_path / "free_throw.png").stat().st_size > 0
    assert (tmp_path / "results.json").exists()
