"""A user's motion with the ball released (task.release_time_s: the inertia drops, eq. (12)) and
an imposed piecewise-linear stiffness (decisions.stiffness_breakpoints_*), the kind-based
motion's release_time and stiffness_form = "breakpoints" in the composed layout: hand-computed
torques and works, energy identities, and refusals naming the key."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
#: the paper's forearm and hand holding the ball (the default body, Section IV) [kg m^2]
J_HELD = 0.09199388


# --- the ball released at task.release_time_s, and an imposed breakpoint stiffness --------

FLEXION = ROOT / "problems" / "flexion.csv"  # A = 1.5 rad in T = 0.5 s
#: the paper's ball, J_ball = m_ball (l_forearm + l_COG_hand)^2 (Section IV) [kg m^2]
J_BALL = 0.15 * (0.257 + 0.095) ** 2


def _problem(tmp_path, extra: str = "", designs='["rigid", "sea", "antagonistic", "serial"]'):
    from vsaopt.compose.problem import load_composed

    path = tmp_path / "p.toml"
    path.write_text(
        f'designs = {designs}\n[task]\nkind = "motion"\ncsv = "{FLEXION}"\n{extra}\n'
        '[[objective]]\nquantity = "drive_power"\nactivation = "positive"\n'
    )
    return load_composed(path)


def _min_jerk(t: float, a: float = 1.5, T: float = 0.5) -> tuple[float, float]:
    """omega, theta_dd of the minimum-jerk motion at t (closed form)."""
    s = t / T
    return a / T * 30 * s**2 * (1 - s) ** 2, a / T**2 * 60 * s * (1 - s) * (1 - 2 * s)


def test_a_release_drops_the_torque_by_the_ball_s_inertia_times_theta_dd(tmp_path):
    """eq. (12) on both sides of t_r: T- - T+ = J_ball theta_dd(t_r), the motion smooth."""
    prob = _problem(tmp_path, "release_time_s = 0.2\n[decisions]\nstiffness_Nm_per_rad = 250.0")
    task = prob.task
    assert task.released_inertia_kg_m2 == pytest.approx(J_BALL, rel=1e-12)
    assert 0.2 in task.breaks
    kin = task.kinematics(np.array([0.2, 0.2]))  # left limit, then right limit
    jt = task.joint_torque(kin)
    _, alpha = _min_jerk(0.2)  # 17.28 rad/s^2
    assert kin.alpha[0] == kin.alpha[1] == pytest.approx(alpha, rel=1e-6)
    assert jt.tau[0] - jt.tau[1] == pytest.approx(J_BALL * alpha, rel=1e-6)
    assert jt.tau[0] == pytest.approx(J_HELD * alpha, rel=1e-6)


def test_a_release_s_works_by_hand(tmp_path):
    """Rigid: positive work J_b w_r^2 / 2 + J_a (w_max^2 - w_r^2) / 2 (accelerating with the
    ball, then without it), net work the ball's kinetic energy (J_b - J_a) w_r^2 / 2; the sea
    gives back c/2 (T+^2 - T-^2) < 0 at the release (its drive's exact jump work), so its positive
    work is the rigid's less that; every design's energy identity holds to round-off."""
    from vsaopt.compose.cases import StudyCase
    from vsaopt.compose.study import solve_cases

    prob = _problem(tmp_path, "release_time_s = 0.2\n[decisions]\nstiffness_Nm_per_rad = 250.0")
    (res,) = solve_cases([StudyCase("", prob)], 1)
    m = {r.design: r.metrics for r in res}
    w_r, alpha = _min_jerk(0.2)
    w_max, j_a = 5.625, J_HELD - J_BALL
    rigid = 0.5 * J_HELD * w_r**2 + 0.5 * j_a * (w_max**2 - w_r**2)
    assert m["rigid"]["positive_drive_work_J"] == pytest.approx(rigid, rel=1e-6)
    for d in m:
        assert m[d]["net_drive_work_J"] == pytest.approx(0.5 * J_BALL * w_r**2, rel=1e-6)
        assert abs(m[d]["energy_identity_residual_J"]) < 1e-9
    jump = 0.5 / 250.0 * ((j_a * alpha) ** 2 - (J_HELD * alpha) ** 2)
    assert m["sea"]["positive_drive_work_J"] == pytest.approx(rigid - jump, rel=1e-6)
    assert m["serial"]["positive_drive_work_J"] == pytest.approx(rigid - jump, rel=1e-6)


def test_a_payload_is_the_ball_released(tmp_path):
    """With body.inertia_kg_m2 given, the ball is the payload: J drops by m d^2 and the weight
    by g m d; without a payload there is nothing to release (refused naming the key)."""
    from vsaopt.core.errors import InputError

    body = "[body]\ninertia_kg_m2 = 0.05\npayload_kg = 0.5\npayload_distance_m = 0.3\n"
    prob = _problem(tmp_path, "release_time_s = 0.2\n" + body, designs='["rigid"]')
    assert prob.task.released_inertia_kg_m2 == pytest.approx(0.5 * 0.09, rel=1e-12)
    assert prob.task.released_moment_Nm == pytest.approx(9.81 * 0.5 * 0.3, rel=1e-12)
    assert prob.task.inertia(np.array([0.1]))[0] == pytest.approx(0.05 + 0.045)
    assert prob.task.inertia(np.array([0.3]))[0] == pytest.approx(0.05)
    for extra, key in (
        ("release_time_s = 0.2\n[body]\ninertia_kg_m2 = 0.05\n", "task.release_time_s"),
        ("release_time_s = 0.7\n", "task.release_time_s must lie inside"),
    ):
        with pytest.raises(InputError, match=key):
            _problem(tmp_path, extra, designs='["rigid"]')


BREAKS = "[decisions]\nstiffness_breakpoints_s = [0.1, 0.4]\n"


def test_an_imposed_breakpoint_stiffness(tmp_path):
    """k(t) linear between the breakpoints (200 Nm/rad at 0.1 s, 300 at 0.4 s), held outside;
    the drives' works add up to the springs' energy change plus the link's work."""
    from vsaopt.compose.cases import StudyCase
    from vsaopt.compose.designs import get_face
    from vsaopt.compose.evaluate import histories
    from vsaopt.compose.nlp import parameters
    from vsaopt.compose.study import solve_cases

    dec = BREAKS + "stiffness_breakpoints_Nm_per_rad = [200.0, 300.0]"
    prob = _problem(tmp_path, dec, designs='["antagonistic", "serial"]')
    assert prob.decisions.stiffness_knots_s == (0.0, 0.1, 0.4, 0.5)
    assert prob.decisions.stiffness_knot_values_Nm_per_rad == (200.0, 200.0, 300.0, 300.0)
    face = get_face("serial")
    h = histories(prob, face, parameters(prob, face, {}), 400)
    k = np.interp([0.05, 0.25, 0.45], h["t_s"], h["stiffness_Nm_per_rad"])
    assert k == pytest.approx([200.0, 250.0, 300.0], rel=1e-9)
    (res,) = solve_cases([StudyCase("", prob)], 1)
    for r in res:
        assert abs(r.metrics["energy_identity_residual_J"]) < 1e-9
        assert r.metrics["link_work_J"] == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize(
    ("extra", "designs", "needle"),
    [
        (
            BREAKS + "stiffness_breakpoints_Nm_per_rad = [200.0, 250.0, 300.0]",
            '["serial"]',
            "expected 2 values",
        ),
        (
            BREAKS + "stiffness_breakpoints_Nm_per_rad = [200.0, 300.0]",
            '["sea"]',
            "sea has one spring",
        ),
        (
            "[decisions]\nstiffness_breakpoints_s = [0.1, 0.4]",
            '["serial"]',
            "stiffness_breakpoints_Nm_per_rad is required",
        ),
        ('release_time_s = 0.2\n[device]\nmotor = "medium"', '["sea"]', "task.release_time_s"),
    ],
)
def test_breakpoints_and_release_refusals_name_the_key(tmp_path, extra, designs, needle):
    from vsaopt.core.errors import InputError

    with pytest.raises(InputError, match=needle):
        _problem(tmp_path, extra, designs)
