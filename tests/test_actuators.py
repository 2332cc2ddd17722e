"""Each equation of Section III against an independent evaluation."""

import numpy as np
import pytest

from vsaopt.physics.actuators import antagonistic as ant
from vsaopt.physics.actuators import serial
from vsaopt.physics.spring import consistent_law, paper_law

R = 0.05
RNG = np.random.default_rng(7)


@pytest.fixture(params=["paper", "consistent"])
def law(request):
    if request.param == "paper":
        return paper_law()
    return consistent_law(anchor_compression=0.02, anchor_force=1000.0)


def test_eq9_rewritten_equals_printed_form():
    law = paper_law()
    th, al = RNG.uniform(-1, 2, 50), RNG.uniform(-4000, 2000, 50)
    k, j = RNG.uniform(124, 549, 50), RNG.uniform(0.07, 0.09, 50)
    printed = ant.q2_eq9_verbatim(th, al, k, j, law.k_rate, law.k_offset, R)
    np.testing.assert_allclose(ant.q2_from_motion(th, al, k, j, law, R), printed, rtol=1e-12)


def test_eq6_is_the_derivative_of_eq1(law):
    # eq. (6) against a central finite difference of T(theta) from eq. (1); T is quadratic
    # in theta so the central difference is exact up to rounding (h = 1e-4 rad).
    q1, q2, h = 0.011, 0.009, 1e-4
    for th in (-0.3, 0.0, 0.4):
        fd = ant.joint_torque(th + h, q1, q2, law, R) - ant.joint_torque(th - h, q1, q2, law, R)
        assert fd / (2 * h) == pytest.approx(ant.torsional_stiffness(q1, q2, law, R), rel=1e-7)


def test_drives_of_eqs_8_9_satisfy_link_dynamics_eq7(law):
    th, al = RNG.uniform(-1, 2, 20), RNG.uniform(-4000, 2000, 20)
    k, j = RNG.uniform(124, 549, 20), 0.092
    q1, q2 = ant.drive_positions(th, al, k, j, law, R)
    resid = ant.link_residual(th, al, q1, q2, j, law, R)
    scale = np.abs(j * al).max()
    assert np.max(np.abs(resid)) < 1e-9 * scale
    np.testing.assert_allclose(ant.torsional_stiffness(q1, q2, law, R), k, rtol=1e-12)


def test_spring_energy_derivative_is_force(law):
    x, h = np.linspace(0.005, 0.022, 9), 1e-7
    fd = (law.energy(x + h) - law.energy(x - h)) / (2 * h)
    np.testing.assert_allclose(fd, law.force(x), rtol=1e-6, atol=1e-6)


def test_consistent_law_tangent_equals_eq17():
    law = consistent_law(anchor_compression=0.02, anchor_force=1000.0)
    x = np.linspace(0.018, 0.0225, 5)
    np.testing.assert_allclose(law.tangent_stiffness(x), law.stiffness(x), rtol=1e-12)
    assert law.force(0.02) == pytest.approx(1000.0)


def test_paper_law_tangent_differs_from_its_k():
    # the inconsistency the paper carries: dF/dx = 2 k_rate x + k_offset != k(x)
    law = paper_law()
    assert law.tangent_stiffness(0.02) - law.stiffness(0.02) == pytest.approx(2.4e7 * 0.02)


def test_serial_eq15_inverts_eq19(law):
    k = np.array([124.0, 252.0, 549.0])
    x = serial.preload(k, law, R)
    np.testing.assert_allclose(serial.torsional_stiffness(x, law, R), k, rtol=1e-12)
    np.testing.assert_allclose(serial.tuning_force(x, law), 2 * law.force(x), rtol=1e-12)


def test_functions_build_casadi_expressions():
    import casadi as ca

    law = paper_law()
    th, al, k = ca.SX.sym("th"), ca.SX.sym("al"), ca.SX.sym("k")
    q1, q2 = ant.drive_positions(th, al, k, 0.09, law, R)
    f = ca.Function("f", [th, al, k], [q1, q2])
    n1, n2 = ant.drive_positions(0.3, -200.0, 300.0, 0.09, law, R)
    out = f(0.3, -200.0, 300.0)
    assert float(out[0]) == pytest.approx(n1, rel=1e-14)
    assert float(out[1]) == pytest.approx(n2, rel=1e-14)
