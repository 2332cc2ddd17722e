"""Motors on the paper's two-drive designs (vsaopt.compose.quantities, vsaopt.compose.pair_resim):
each drive's current from its force through the capstan and the gearhead, the supply's energy
identity, the serial output drive against the sea, the forward re-simulation, the refusals.

The motion is the sinusoid of tests/test_compose_physics.py, the body pure inertia; the motor a
user motor whose constants the test states, so every expected value follows from the formulas
here rather than from the code under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from test_compose_physics import IDEAL_MOTOR, J, problem_file, sinusoid_csv
from vsaopt.compose import pair_resim
from vsaopt.compose.designs import get_face
from vsaopt.compose.evaluate import grid_values
from vsaopt.compose.problem import load_composed
from vsaopt.compose.solve import solve_design
from vsaopt.compose.study import jobs
from vsaopt.core.errors import InputError

KT, R_OHM, G, RHO = 0.05, 0.5, 20.0, 0.02  # IDEAL_MOTOR's constants, the capstan [m]
K = 2000.0  # Nm/rad: the sinusoid's 4 Nm peak keeps two paper springs a side in range


def _problem(tmp_path, designs: str, extra: str = "", jr: float = 0.0, decisions: str = ""):
    sinusoid_csv(tmp_path / "m.csv")
    motor = IDEAL_MOTOR.format(jr=jr)
    if "capstan_radius = true" not in decisions or "serial" in designs:
        motor = motor.replace('motor = "user"', f'motor = "user"\ncapstan_radius_m = {RHO}')
    body = f"[body]\ninertia_kg_m2 = {J}\n[spring]\ncount = 2\n"
    body += f"[decisions]\n{decisions or f'stiffness_Nm_per_rad = {K}'}\n"
    body += '[[objective]]\nquantity = "electrical_power"\nactivation = "positive"\n'
    body += "[ocp]\nintervals = 100\nstarts = 2\n" + motor + extra
    return load_composed(problem_file(tmp_path, designs, body, periodic=True))


@pytest.mark.parametrize("design", ["antagonistic", "serial"])
def test_each_drives_current_is_its_force_through_capstan_and_gear(tmp_path, design):
    """Massless rotor, efficiency 1, no friction: a linear drive's current is F rho / (G k_t)
    and its motor speed G q_d / rho; a rotary one's tau / (G k_t) and G q_d; the supply's net
    energy is the drives' net work plus the copper loss R i^2 (a cycle). Forces and rates from
    the face (vsaopt.compose.paper_designs), the motor written here. Tolerance 1e-10: the same
    arithmetic in another order."""
    prob = _problem(tmp_path, f'["{design}"]')
    face = get_face(design)
    p = {"k": K, "c": 1 / K, "springs": 2} | {f"ratio_{d}": G for d in face.drive_names}
    p |= {f"capstan_{d}": RHO for d in face.linear_drives}
    t, w, q = grid_values(prob, face, p, 400)
    kin = prob.task.kinematics(t)
    m = face.drives(kin, prob.task.joint_torque(kin), p)
    supply = 0.0
    for name, d in m.drives.items():
        rho = RHO if name in face.linear_drives else 1.0
        i = d.tau_o * rho / (G * KT)
        np.testing.assert_allclose(q[f"{name}_current_A"], i, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(q[f"{name}_motor_speed_rad_per_s"], G * d.q_d / rho, rtol=1e-10)
        supply += float(w @ (d.tau_o * d.q_d + R_OHM * i * i))
    net = float(np.sum(np.asarray(q["electrical_power_W"]) * w))
    assert math.isclose(net, supply, rel_tol=1e-10, abs_tol=1e-12)


def test_serial_output_drive_is_the_sea_at_the_same_stiffness(tmp_path):
    """At a constant k the serial design's output drive turns theta + tau / k with the torque
    tau (eq. (10)), which is the sea's drive: their motors' currents agree at every point, with
    a rotor and a gearhead efficiency (two faces, one motor model). Tolerance 1e-9: round-off."""
    prob = _problem(tmp_path, '["sea", "serial"]', jr=1e-5, decisions=f"stiffness_Nm_per_rad = {K}")
    p = {"k": K, "c": 1 / K, "springs": 2, "ratio": G}
    _, _, sea = grid_values(prob, get_face("sea"), p, 200)
    ser = {"k": K, "c": 1 / K, "springs": 2, "ratio_tune": G, "ratio_drive": G, "capstan_tune": RHO}
    _, _, serial = grid_values(prob, get_face("serial"), ser, 200)
    np.testing.assert_allclose(serial["drive_current_A"], sea["current_A"], rtol=1e-9, atol=1e-12)


def test_pair_optimum_resimulates_and_a_changed_current_does_not(tmp_path, monkeypatch):
    """The antagonistic optimum (stiffness, both gear ratios and capstans decided, a rotor of
    1e-5 kg m^2) fed forward through the joint and both drives (scipy Radau, exact signs,
    rtol 1e-9) reproduces the joint's angle and speed and the supply's energy within 1e-4 (the
    currents are a cubic spline of 4x the points: errors ~1e-6 seen); the same currents 5 %
    higher miss the motion by more than 1 %: the check can fail."""
    prob = _problem(
        tmp_path,
        '["antagonistic"]',
        jr=1e-5,
        decisions="stiffness = 'constant'\nstiffness_max_Nm_per_rad = 1e4\ngear_ratio = true\n"
        "capstan_radius = true",
        extra="ratio_min = 5.0\nratio_max = 50.0\n",
    )
    res = solve_design(prob, "antagonistic")
    assert res.success
    rs = res.resim
    for key in ("angle_error", "speed_error", "energy_error", "q1_position_error"):
        assert rs[key] < 1e-4, key
    face, p = get_face("antagonistic"), res.params
    base = pair_resim.PairDrives._drive

    def louder(self, t, y, j):
        return 1.05 * base(self, t, y, j) + 0.05 * self.n * self.b * self.N[j] * y[3 + 2 * j]

    monkeypatch.setattr(pair_resim.PairDrives, "_drive", louder)
    off = pair_resim.resimulate(prob, face, p, 2 * prob.mesh.intervals)
    assert off["speed_error"] > 1e-2


@pytest.mark.parametrize(
    ("designs", "extra", "decisions", "message"),
    [
        (
            '["antagonistic"]',
            "",
            "stiffness_phases_Nm_per_rad = [1000.0, 2000.0]\nstiffness_steps_s = [0.2]",
            "a stiffness that changes along the task",
        ),
        (
            '["serial"]',
            "",
            "stiffness_breakpoints_s = [0.1, 0.4]\nstiffness_breakpoints_Nm_per_rad = [1e3, 2e3]",
            "a stiffness that changes along the task",
        ),
        ('["sea"]', "", f"stiffness_Nm_per_rad = {K}", "capstan_radius_m has no effect"),
        (
            '["serial"]',
            "",
            f"stiffness_Nm_per_rad = {K}\ncapstan_radius = true",
            "capstan_radius_m has no effect: the capstan radius is decided",
        ),
    ],
)
def test_refusals_of_motors_on_two_drive_designs(tmp_path, designs, extra, decisions, message):
    with pytest.raises(InputError, match=message):
        _problem(tmp_path, designs, extra, decisions=decisions)


def test_sold_ratios_enumerate_every_combination_of_a_pairs_drives(tmp_path):
    """decisions.gear_ratio = "catalogue": a one-drive design gets each sold ratio, a two-drive
    design each pair of them (each candidate solved, none rounded)."""
    sinusoid_csv(tmp_path / "m.csv")
    body = f"[body]\ninertia_kg_m2 = {J}\n[decisions]\ngear_ratio = 'catalogue'\n"
    body += '[device]\nmotor = "medium"\n[[objective]]\nquantity = "copper_loss"\n'
    prob = load_composed(problem_file(tmp_path, '["rigid", "antagonistic"]', body, True))
    sold = prob.device.train.gearhead.ratios
    got = jobs(prob)
    assert [j[2] for j in got if j[0] == "rigid"] == list(sold)
    pairs = [j[2] for j in got if j[0] == "antagonistic"]
    assert sorted(pairs) == sorted((a, b) for a in sold for b in sold)


def test_a_decided_motion_with_a_two_drive_design_solves_and_resimulates(tmp_path):
    """A point-to-point move (the motion decided, vsaopt.compose.point_to_point) on the
    antagonistic design with a catalogue motor: no closed-form range screen may claim
    infeasibility (its torque is the NLP's), the optimum keeps its springs in range and
    re-simulates (joint and both drives forward, exact signs) within 1e-3 (seen 3e-5)."""
    p = tmp_path / "p.toml"
    p.write_text(
        'designs = ["antagonistic"]\n[task]\nkind = "point-to-point"\n'
        "theta_start_rad = -0.5\ntheta_end_rad = 0.5\nduration_s = 0.6\n"
        '[device]\nmotor = "medium"\ncount = 2\n[spring]\ncount = 2\n'
        '[decisions]\nstiffness = "constant"\nstiffness_max_Nm_per_rad = 20000.0\n'
        "gear_ratio = true\ncapstan_radius = true\n"
        '[[objective]]\nquantity = "electrical_power"\n[ocp]\nintervals = 60\nstarts = 1\n'
    )
    res = solve_design(load_composed(p), "antagonistic")
    assert res.success, res.status
    assert res.metrics["valid"]
    for key in ("angle_error", "speed_error", "energy_error"):
        assert res.resim[key] < 1e-3, key
