"""Physics of the composed problem (vsaopt.compose) against hand calculations and an
independently written convex solve.

Each case writes its own motion (a sinusoid of amplitude A and angular frequency W over one
period, or a held angle) and problem file, so that the expected value follows from the
formula in the test, not from the code under test.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from vsaopt.compose.designs import get_face
from vsaopt.compose.evaluate import metrics
from vsaopt.compose.problem import load_composed
from vsaopt.compose.solve import solve_design

A, W = 0.5, 2 * math.pi * 2.0  # rad, rad/s: a 2 Hz oscillation
PERIOD = 2 * math.pi / W
J = 0.05  # kg m^2


def sinusoid_csv(path: Path, rows: int = 201) -> Path:
    t = np.linspace(0.0, PERIOD, rows)
    with open(path, "w") as f:
        f.write("t_s,theta_rad\n")
        for a, b in zip(t, A * np.sin(W * t), strict=True):
            f.write(f"{a:.17g},{b:.17g}\n")
    return path


def problem_file(tmp: Path, designs: str, body: str, periodic: bool = False) -> Path:
    """designs (a TOML list), then [task] on m.csv beside it, then the other tables."""
    p = tmp / "p.toml"
    task = f'[task]\nkind = "motion"\ncsv = "m.csv"\nperiodic = {str(periodic).lower()}\n'
    p.write_text(f"designs = {designs}\n" + task + body)
    return p


IDEAL_MOTOR = """
[device]
motor = "user"
[device.user_motor]
terminal_resistance_ohm = 0.5
torque_constant_Nm_per_A = 0.05
rotor_inertia_kg_m2 = {jr}
supply_voltage_V = 1000.0
max_current_A = 1000.0
max_speed_rad_per_s = 100000.0
[device.user_gearhead]
ratio = 20.0
efficiency = 1.0
"""


def test_pea_copper_loss_optimum_is_resonance(tmp_path):
    """Pure inertia, sinusoid, massless rotor: tau_o = (k - J W^2) theta, so the copper loss
    R i^2 is zero at k = J W^2 (the spring carries the whole inertial torque). Tolerance 1e-4:
    the spline of 201 samples of a sinusoid and Simpson's rule on 200 intervals are exact to
    ~1e-8, Ipopt's tol 1e-10."""
    sinusoid_csv(tmp_path / "m.csv")
    p = problem_file(
        tmp_path,
        '["pea"]',
        f"""[body]
inertia_kg_m2 = {J}
[decisions]
stiffness = "constant"
stiffness_max_Nm_per_rad = 1e4
[[objective]]
quantity = "copper_loss"
[ocp]
intervals = 200
starts = 2
"""
        + IDEAL_MOTOR.format(jr=0.0),
        periodic=True,
    )
    prob = load_composed(p)
    res = solve_design(prob, "pea")
    assert res.success
    assert res.params["k"] == pytest.approx(J * W**2, rel=1e-4)
    assert res.convex["applies"]
    assert res.convex["stiffness_Nm_per_rad"] == pytest.approx(J * W**2, rel=1e-6)
    assert res.metrics["copper_loss_J"] < 1e-8


def test_sea_positive_work_optimum_holds_the_motor_still(tmp_path):
    """Pure inertia, sinusoid, ideal drive: q = theta + c tau = theta (1 - c J W^2), so the
    drive stands still (no positive work at all) at k = 1/c = J W^2."""
    sinusoid_csv(tmp_path / "m.csv")
    p = problem_file(
        tmp_path,
        '["sea"]',
        f"""[body]
inertia_kg_m2 = {J}
[decisions]
stiffness = "constant"
stiffness_max_Nm_per_rad = 1e4
[[objective]]
quantity = "drive_power"
activation = "positive"
[ocp]
intervals = 200
starts = 3
""",
        periodic=True,
    )
    res = solve_design(load_composed(p), "sea")
    assert res.success
    assert res.params["k"] == pytest.approx(J * W**2, rel=1e-4)
    assert res.metrics["positive_drive_work_J"] < 1e-6


def test_damping_work_per_cycle(tmp_path):
    """A rigid ideal drive on a periodic sinusoid with viscous damping b: the net work per
    cycle is b int(omega^2) = b A^2 W^2 T / 2 = pi b A^2 W (inertia and spring return theirs);
    the link work equals the drive work (no spring) to quadrature error (1e-8 relative)."""
    sinusoid_csv(tmp_path / "m.csv")
    b = 0.3
    p = problem_file(
        tmp_path,
        '["rigid", "sea"]',
        f"""[body]
inertia_kg_m2 = {J}
damping_Nm_s_per_rad = {b}
[[objective]]
quantity = "drive_power"
activation = "positive"
""",
        periodic=True,
    )
    prob = load_composed(p)
    expected = math.pi * b * A**2 * W
    for design in ("rigid", "sea"):
        m = metrics(prob, get_face(design), {"k": 250.0, "c": 1 / 250.0}, 400)
        assert m["net_drive_work_J"] == pytest.approx(expected, rel=1e-6)
        assert abs(m["energy_identity_residual_J"]) < 1e-8 * expected
    rigid = metrics(prob, get_face("rigid"), {}, 400)
    assert rigid["spring_energy_change_J"] == 0.0
    assert rigid["link_work_J"] == pytest.approx(rigid["net_drive_work_J"], rel=1e-12)


def test_gravity_static_hold(tmp_path):
    """Holding a mass m at l from the joint at theta with offset phi for T seconds: tau = m g
    l sin(theta + phi); with gear G, n units, k_t, R and efficiency 1 the current is
    i = tau / (G n k_t) and the copper loss n R i^2 T (all exact: a constant motion)."""
    m_kg, l_m, g, th, phi, T = 2.0, 0.3, 9.81, 0.4, 0.2, 1.5
    with open(tmp_path / "m.csv", "w") as f:
        f.write("t_s,theta_rad\n")
        for t in np.linspace(0, T, 11):
            f.write(f"{t:.17g},{th}\n")
    p = problem_file(
        tmp_path,
        '["rigid"]',
        f"""[body]
inertia_kg_m2 = 0.1
mass_kg = {m_kg}
com_m = {l_m}
angle_offset_rad = {phi}
[[objective]]
quantity = "copper_loss"
"""
        + IDEAL_MOTOR.format(jr=1e-5).replace("[device]\n", "[device]\ncount = 2\n"),
    )
    prob = load_composed(p)
    mt = metrics(prob, get_face("rigid"), {"ratio": 20.0}, 100)
    tau = m_kg * g * l_m * math.sin(th + phi)
    i = tau / (20.0 * 2 * 0.05)
    assert mt["peak_joint_torque_Nm"] == pytest.approx(tau, rel=1e-12)
    assert mt["rms_current_A"] == pytest.approx(i, rel=1e-12)
    assert mt["copper_loss_J"] == pytest.approx(2 * 0.5 * i * i * T, rel=1e-12)
    assert mt["link_work_J"] == pytest.approx(0.0, abs=1e-12)


def _sea_energy_by_hand(c: float, t: np.ndarray, jr: float) -> float:
    """Net electrical energy of the sea along the sinusoid, written from first principles:
    theta = A sin(W t), tau = J theta_dd = -J A W^2 sin, q = theta + c tau, the motor torque
    n k_t i = J_r G^2 q_dd + tau / G, V = R i + k_t G q_d; E = int V i dt (trapezoid)."""
    R, kt, G = 0.5, 0.05, 20.0
    s, co = np.sin(W * t), np.cos(W * t)
    tau = -J * A * W**2 * s
    q_d = A * W * co + c * (-J * A * W**3 * co)
    q_dd = -A * W**2 * s + c * (J * A * W**4 * s)
    i = (jr * G * q_dd + tau / G) / kt
    p = (R * i + kt * G * q_d) * i
    return float(np.trapezoid(p, t))


def test_sea_convex_and_nlp_agree_with_an_independent_solve(tmp_path):
    """For a fixed gear, efficiency 1 and full regeneration the sea's electrical energy is a
    convex quadratic in the compliance: the NLP, the package's convex path and a bounded scalar
    minimisation of the hand-written energy above (scipy) agree within 0.1 %, the issue's
    tolerance (the hand formula's trapezoid on 20001 points and the package's Simpson on 400
    intervals differ by ~1e-7)."""
    from scipy.optimize import minimize_scalar

    jr = 2e-5
    sinusoid_csv(tmp_path / "m.csv", rows=401)
    p = problem_file(
        tmp_path,
        '["sea"]',
        f"""[body]
inertia_kg_m2 = {J}
[decisions]
stiffness = "constant"
stiffness_min_Nm_per_rad = 1.0
stiffness_max_Nm_per_rad = 1e4
[[objective]]
quantity = "electrical_power"
[ocp]
intervals = 400
starts = 3
"""
        + IDEAL_MOTOR.format(jr=jr).replace("[device]\n", "[device]\nregen_efficiency = 1.0\n"),
        periodic=True,
    )
    res = solve_design(load_composed(p), "sea")
    t = np.linspace(0.0, PERIOD, 20001)
    ref = minimize_scalar(
        lambda c: _sea_energy_by_hand(c, t, jr),
        bounds=(1e-4, 1.0),
        method="bounded",
        options={"xatol": 1e-12},
    )
    assert res.success
    assert res.convex["applies"]
    assert 1.0 / res.params["k"] == pytest.approx(ref.x, rel=1e-3)
    assert res.convex["stiffness_Nm_per_rad"] == pytest.approx(1.0 / ref.x, rel=1e-3)
    assert res.metrics["objective"] == pytest.approx(ref.fun, rel=1e-3, abs=1e-6)
    assert abs(res.convex["nlp_gap"]) < 1e-3


def test_point_to_point_net_work_is_the_change_of_potential_energy(tmp_path):
    """From rest to rest, an ideal rigid drive's net work is the change of the weight's
    potential energy, W (sin theta_b - sin theta_a) with theta + phi = theta + pi/2 (the kinetic
    energy is zero at both ends), whatever the motion; here the minimum-jerk move (no motion
    decided yet: coefficients 0). Simpson on 400 intervals of a polynomial motion: 1e-9."""
    from vsaopt.compose.point_to_point import PointToPoint
    from vsaopt.compose.task import Body

    W_ = 9.81 * 0.48
    (tmp_path / "p.toml").write_text(
        'designs = ["rigid"]\n[task]\nkind = "point-to-point"\ntheta_start_rad = -0.7\n'
        "theta_end_rad = 0.9\nduration_s = 0.5\n[body]\ninertia_kg_m2 = 0.1\nmass_kg = 0.48\n"
        f"com_m = 1.0\nangle_offset_rad = {math.pi / 2!r}\n"
        '[[objective]]\nquantity = "drive_power"\nactivation = "positive"\n'
    )
    prob = load_composed(tmp_path / "p.toml")
    assert isinstance(prob.task, PointToPoint)
    assert prob.task.body == Body(0.1, pytest.approx(W_), math.pi / 2, 0.0)
    m = metrics(prob, get_face("rigid"), {}, 400)
    assert m["net_drive_work_J"] == pytest.approx(W_ * (math.sin(0.9) - math.sin(-0.7)), rel=1e-9)
    kin = prob.task.kinematics(np.array([0.0, 0.5]))
    assert list(kin.theta) == pytest.approx([-0.7, 0.9], abs=1e-12)
    assert list(kin.omega) == pytest.approx([0.0, 0.0], abs=1e-12)
    assert list(kin.alpha) == pytest.approx([0.0, 0.0], abs=1e-9)


def test_opensim_file_honours_in_degrees(tmp_path):
    """An OpenSim .mot with inDegrees=yes: the coordinate's angle in rad, the moment column as
    the external torque (its spline reproduces the samples)."""
    from vsaopt.compose.motion_file import read_opensim

    t = np.linspace(0, 1, 11)
    rows = "\n".join(f"{a:.6f}\t{30 * a:.6f}\t{5 * a:.6f}" for a in t)
    (tmp_path / "ik.mot").write_text(
        "Coordinates\nversion=1\nnRows=11\nnColumns=3\ninDegrees=yes\nendheader\n"
        f"time\tknee_angle_r\tknee_angle_r_moment\n{rows}\n"
    )
    s = read_opensim(tmp_path / "ik.mot", "knee_angle_r", "knee_angle_r_moment")
    assert s.theta == pytest.approx(np.radians(30 * t), rel=1e-6)
    assert s.torque == pytest.approx(5 * t, rel=1e-6)
    assert s.has_torque


def test_regeneration_below_one_is_bounded_by_the_convex_optimum(tmp_path):
    """With regeneration 0.5 the sea's supply energy is not a quadratic; the same problem's
    full-regeneration optimum (convex) bounds every objective value from below, the NLP's
    optimum included (P+ - r P- >= P+ - P- pointwise): a bound the mathematics guarantees."""
    sinusoid_csv(tmp_path / "m.csv", rows=401)
    motor = IDEAL_MOTOR.format(jr=2e-5).replace("[device]\n", "[device]\nregen_efficiency = 0.5\n")
    p = problem_file(
        tmp_path,
        '["sea"]',
        f"""[body]
inertia_kg_m2 = {J}
[decisions]
stiffness = "constant"
stiffness_max_Nm_per_rad = 1e4
[[objective]]
quantity = "electrical_power"
[ocp]
intervals = 200
starts = 3
"""
        + motor,
        periodic=True,
    )
    res = solve_design(load_composed(p), "sea")
    assert res.success
    assert not res.convex["applies"]
    assert res.convex["lower_bound"] <= res.metrics["objective"] + 1e-9
    assert res.convex["lower_bound"] <= res.objective_nlp + 1e-9
