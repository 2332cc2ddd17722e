"""The device study's starts (issue 31): drawn from a seeded generator, so that they differ
from each other and are the same on every machine, and the spread over them reported per
row with a best that no converged start beats (what the choice guarantees, not an
iteration path)."""

from __future__ import annotations

import numpy as np
import pytest

from vsaopt.core.params import BodyParams
from vsaopt.ocp.device import DeviceOcp, build
from vsaopt.ocp.device_colloc import START_SEED, start_guess
from vsaopt.physics.designs import get_design
from vsaopt.specs.device import DeviceParams
from vsaopt.studies.device_throw import Case, solve_case, template
from vsaopt.studies.multistart import TIE

BODY = BodyParams()
PULLEY = 0.05


def _x0(design: str, start: int) -> np.ndarray:
    params = DeviceParams(nodes_push=10, nodes_brake=10, starts=1)
    *_, base = template(params, BODY, PULLEY)
    ocp = DeviceOcp(
        design=get_design(design),
        objective="max_speed",
        target_speed=None,
        counts=None,
        spring_count=None,
        start=start,
        **base,
    )
    return np.concatenate(build(ocp).nlp.x0)


def test_the_drawn_guesses_are_seeded_and_within_their_stated_ranges():
    assert start_guess(5, 2) == start_guess(5, 2)  # the same draw every time
    g = start_guess(5, 2)
    rng = np.random.default_rng([START_SEED, 5])  # the stated generator, the stated order
    assert g["push_s"] == rng.uniform(0.10, 0.24)
    for s in range(1, 9):
        g = start_guess(s, 2)
        assert 0.10 <= g["push_s"] <= 0.24
        assert 0.08 <= g["brake_s"] <= 0.16
        assert all(0.3 <= x <= 0.8 for x in g["share"])
        assert 5.0 <= g["coil_D"] / g["wire_d"] <= 10.0


@pytest.mark.parametrize("design", ["rigid", "sea", "antagonistic", "serial"])
def test_nine_starts_give_nine_different_initial_guesses(design):
    x = [_x0(design, s) for s in range(9)]
    for a in range(9):
        for b in range(a + 1, 9):
            assert not np.allclose(x[a], x[b]), (design, a, b)
    assert np.array_equal(x[3], _x0(design, 3))  # deterministic


@pytest.mark.slow
def test_the_reported_best_is_no_worse_than_any_converged_start():
    """A small rigid case from 8 starts: its start_spread lists 8 starts; the kept solve's
    NLP objective is at most every converged start's (it is their minimum with the
    enumerated device's); best >= median >= worst in release speed, and best is the
    largest converged value."""
    params = DeviceParams(nodes_push=12, nodes_brake=10, starts=8, refinements=0)
    row = solve_case(Case("rigid", "max_speed", None), params, BODY, PULLEY)["row"]
    sp = row["start_spread"]
    assert sp["seed"] == START_SEED
    assert sp["starts"] == 8
    assert len(sp["values"]) == 8
    done = [v for v in sp["values"] if v is not None]
    assert sp["converged"] == len(done) >= 1
    for f in sp["nlp_objectives"]:
        if f is not None:
            assert sp["kept_nlp_objective"] <= f + TIE
    assert sp["best"] == max(done)
    assert sp["worst"] == min(done)
    assert sp["best"] >= sp["median"] >= sp["worst"]
    assert row["starts_converged"] == sp["converged"]
    assert row["starts_best"] == sp["best"]
