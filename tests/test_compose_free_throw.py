"""The throw with its motion decided (vsaopt.compose.free_throw_task, decisions.motion = true).

What the mathematics guarantees, checked on the rigid drive's optimum (40 spline coefficients,
100 intervals, about 2 s):

* a lower bound: any motion from rest that reaches w at the release has given the forearm and
  ball at least J_before w^2 / 2 before it, so the positive work is at least that (the exact
  re-evaluation on a 4x finer mesh: 1e-6 J of quadrature error allowed; the optimum found sits
  3e-4 above it);
* the constraints between the quadrature's points (the spline on 20001 points): the release
  speed exactly at the release (1e-9), the human range of motion and acceleration bound (within
  1 % of their spans: they are held at the points only), rest at both ends (1e-6);
* the energy identity of a rest-to-rest throw: the link work is the ball's kinetic energy
  J_ball w^2 / 2 (1e-5 relative: Simpson on 400 intervals across the spline's knots, where its
  fifth derivative jumps; 1.4e-6 seen).
"""

from __future__ import annotations

import numpy as np
import pytest

from vsaopt.compose.cases import load_cases
from vsaopt.compose.study import solve_cases
from vsaopt.core.errors import InputError
from vsaopt.core.params import BodyParams

SPEED = 31.0
FREE = f"""designs = ["rigid"]
[task]
kind = "throw"
release_speed_rad_per_s = {SPEED}
basis = 40
[decisions]
motion = true
[[objective]]
quantity = "drive_power"
activation = "positive"
[ocp]
intervals = 100
starts = 1
"""


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    p = tmp_path_factory.mktemp("free") / "f.toml"
    p.write_text(FREE)
    (case,) = load_cases(p)
    (res,) = solve_cases([case], 1)[0]
    return case.problem, res


def test_the_positive_work_is_at_least_the_kinetic_energy_at_the_release(solved):
    prob, res = solved
    assert res.success
    bound = 0.5 * BodyParams().j_before * SPEED**2
    assert res.metrics["objective"] >= bound - 1e-6
    assert res.metrics["objective"] == pytest.approx(res.objective_nlp, rel=1e-3)


def test_the_motion_holds_its_constraints_between_the_points(solved):
    prob, res = solved
    task = prob.task.fixed(res.motion)
    t0, t1 = task.window
    t = np.linspace(t0, t1, 20001)
    kin, human = task.kinematics(t), task.base.kinematics(t)
    rel = task.kinematics(np.array([task.release_time])).omega[0]
    assert rel == pytest.approx(SPEED, rel=1e-9)
    lo, hi = human.theta.min(), human.theta.max()
    assert kin.theta.min() >= lo - 0.01 * (hi - lo)
    assert kin.theta.max() <= hi + 0.01 * (hi - lo)
    amax = 2.0 * np.abs(human.alpha).max()
    assert np.abs(kin.alpha).max() <= 1.01 * amax
    ends = task.kinematics(np.array([t0, t1]))
    for x in (ends.omega, ends.alpha / amax):
        assert np.abs(x).max() <= 1e-6


def test_the_link_work_of_a_rest_to_rest_throw_is_the_balls_kinetic_energy(solved):
    prob, res = solved
    j_ball = BodyParams().j_before - BodyParams().j_after
    assert res.metrics["link_work_J"] == pytest.approx(0.5 * j_ball * SPEED**2, rel=1e-5)


@pytest.mark.parametrize(
    ("change", "needle"),
    [
        (("basis = 40", "basis = 6"), "the free throw needs at least 8"),
        (('kind = "throw"', 'kind = "point-to-point"'), "a point-to-point move's motion is"),
        (("intervals = 100", "intervals = 80"), "need at least 88 mesh intervals"),
    ],
)
def test_a_motion_that_cannot_be_decided_so_is_refused(tmp_path, change, needle):
    p = tmp_path / "f.toml"
    p.write_text(FREE.replace(*change))
    with pytest.raises(InputError, match=needle):
        load_cases(p)
