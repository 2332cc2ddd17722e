"""The paper's throw as a composed task (vsaopt.compose.throw_task): its torque, its quadrature by
smooth segments, and agreement with the kind-based closed form.

Hand values: over a rest-to-rest window the link's net work is the kinetic energy the ball
carries away, (J_before - J_after) omega_r^2 / 2 (the arm is at rest at both ends; the ball
leaves at the release with the elbow's speed omega_r).
"""

from __future__ import annotations

import numpy as np
import pytest

from vsaopt.compose.designs import get_face
from vsaopt.compose.evaluate import metrics
from vsaopt.compose.problem import load_composed
from vsaopt.compose.solve import solve_design
from vsaopt.config.problem import load_problem
from vsaopt.core.errors import InputError
from vsaopt.core.params import BodyParams
from vsaopt.run.runner import run_problem

SPEED = 22.0  # rad/s, a selected release speed


def throw_file(tmp_path, designs: str, extra: str = "", task: str = "") -> object:
    p = tmp_path / "throw.toml"
    p.write_text(
        f'designs = {designs}\n[task]\nkind = "throw"\nrelease_speed_rad_per_s = {SPEED}\n'
        + task
        + extra
        + '[[objective]]\nquantity = "drive_power"\nactivation = "positive"\n'
    )
    return p


def test_net_work_is_the_balls_kinetic_energy_with_fourth_order_convergence(tmp_path):
    """Rigid drive: the net work over the rest-to-rest throw tends to (J_b - J_a) w_r^2 / 2 as
    the mesh is refined, at Simpson's fourth order on each smooth segment (the error falls by
    more than 4^4 / 2 = 128 per factor 4 of intervals; with a mesh across the release or the
    phase boundaries it would fall at first or second order)."""
    prob = load_composed(throw_file(tmp_path, '["rigid"]'))
    b = BodyParams()
    ke = 0.5 * (b.j_before - b.j_after) * SPEED**2
    errs = [
        abs(metrics(prob, get_face("rigid"), {}, n)["net_drive_work_J"] - ke) for n in (100, 400)
    ]
    assert errs[1] < 1e-6 * ke
    assert errs[0] / errs[1] > 128


def test_torque_is_continuous_and_the_acceleration_jumps_at_the_release(tmp_path):
    """At the release (a repeated time: left, then right limit) the torque J theta_dd is
    continuous and theta_dd jumps by J_before / J_after (vsaopt.tasks.throw). Tolerance 1e-9
    relative (the reconstruction's closed form)."""
    task = load_composed(throw_file(tmp_path, '["rigid"]')).task
    tr = task.release_time
    kin = task.kinematics(np.array([tr, tr]))
    tau = task.joint_torque(kin).tau
    b = BodyParams()
    assert tau[1] == pytest.approx(tau[0], rel=1e-9)
    assert kin.alpha[1] / kin.alpha[0] == pytest.approx(b.j_before / b.j_after, rel=1e-9)
    assert kin.omega[1] == pytest.approx(kin.omega[0], rel=1e-12)
    assert kin.omega[0] == pytest.approx(SPEED, rel=1e-9)


def test_agrees_with_the_kind_based_closed_form(tmp_path):
    """The rigid drive's positive work along the same reconstruction (release 22 rad/s, rest
    window): the composed segmented Simpson quadrature and the kind-based closed form on its own
    nodes agree to 1e-6 relative (measured 5e-9 on 1600 intervals)."""
    prob = load_composed(throw_file(tmp_path, '["rigid", "sea"]'))
    kind = load_problem(
        "paper-baseline-exact",
        {
            "throw": {"release_speed": SPEED},
            "designs": ["rigid"],
            "evaluation": {"readings": False},
        },
    )
    ref = run_problem(kind, studies=False).to_dict()["designs"]["rigid"]["energy_positive_J"]
    m = metrics(prob, get_face("rigid"), {}, 1600)
    assert m["positive_drive_work_J"] == pytest.approx(ref, rel=1e-6)


def test_energy_identity_of_every_design_on_the_throw(tmp_path):
    """For every design at a constant stiffness the drives' net work is the link's work plus
    the springs' energy change (over the rest-to-rest window: the ball's kinetic energy).
    Tolerance 1e-6 J (Simpson's error on 1600 intervals, measured ~1e-9 J)."""
    prob = load_composed(throw_file(tmp_path, '["rigid", "sea", "pea", "antagonistic", "serial"]'))
    b = BodyParams()
    ke = 0.5 * (b.j_before - b.j_after) * SPEED**2
    for d in prob.designs:
        p = {"k": 3000.0, "c": 1 / 3000.0, "theta0": 0.3}
        m = metrics(prob, get_face(d), p, 1600)
        assert abs(m["energy_identity_residual_J"]) < 1e-6, d
        assert m["link_work_J"] == pytest.approx(ke, abs=1e-6), d


def test_motor_optimum_on_the_throw_re_simulates(tmp_path):
    """A pea with a motor on the throw (limits off: one catalogue motor cannot throw at this
    speed): the optimum's current, fed segment by segment to the forward dynamics with the
    inertia dropping at the release, reproduces the joint's motion within 1e-4 of its speed
    and the energy within 1e-4 (the integrator's rtol 1e-9; the current's cubic spline on a
    mesh four times finer)."""
    extra = (
        '[device]\nmotor = "large"\ncount = 6\nlimits = false\n'
        '[decisions]\nstiffness = "constant"\nrest_angle = true\n'
        "[ocp]\nintervals = 200\nstarts = 2\n"
    )
    p = tmp_path / "t.toml"
    p.write_text(
        'designs = ["pea"]\n[task]\nkind = "throw"\nrelease_speed_rad_per_s = 12.0\n'
        + extra
        + '[[objective]]\nquantity = "electrical_power"\n'
    )
    res = solve_design(load_composed(p), "pea")
    assert res.success, res.status
    rs = res.resim
    assert "failed" not in rs, rs
    assert "skipped" not in rs, rs
    assert rs["speed_error"] < 1e-4
    assert rs["energy_error"] < 1e-4


@pytest.mark.parametrize(
    ("designs", "extra", "task", "message"),
    [
        ('["rigid"]', "[body]\ninertia_kg_m2 = 0.1\n", "", "body.inertia_kg_m2 has no effect"),
        ('["rigid"]', "", 'csv = "m.csv"\n', "task.csv has no effect"),
        ('["sea"]', '[device]\nmotor = "large"\n', "", "device.motor: sea on the throw"),
    ],
)
def test_refusals_on_the_throw(tmp_path, designs, extra, task, message):
    with pytest.raises(InputError, match=message):
        load_composed(throw_file(tmp_path, designs, extra, task))


def test_release_speed_is_required(tmp_path):
    p = tmp_path / "t.toml"
    p.write_text(
        'designs = ["rigid"]\n[task]\nkind = "throw"\n[[objective]]\nquantity = "drive_power"\n'
    )
    with pytest.raises(InputError, match="task.release_speed_rad_per_s is required"):
        load_composed(p)
