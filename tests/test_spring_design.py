"""Helical spring formulas (vsaopt.physics.spring_design) against handbook values."""

import numpy as np
import pytest

from vsaopt.physics import conical_spring as cs
from vsaopt.physics import spring_design as sd

IN, LBF, KPSI = 0.0254, 4.4482216, 6.894757e6


@pytest.mark.parametrize(("c", "k_w"), [(4, 1.404), (6, 1.253), (8, 1.184), (10, 1.145)])
def test_wahl_factor_against_its_table(c, k_w):
    # Wahl's factor as tabulated (Wahl, Mechanical Springs; Shigley eq. 10-4), 3 decimals:
    # rounding error <= 5e-4 absolute
    assert sd.wahl_factor(c) == pytest.approx(k_w, abs=5e-4)


def test_shigley_problem_10_3():
    """Shigley 9th ed., Problem 10-3 (solutions manual): music wire, d = 0.105 in,
    OD = 1.225 in, plain and ground ends, N_t = 12: N_a = 11, L_s = 1.26 in,
    S_ut = 278.7 kpsi, S_sy = 0.45 S_ut = 125.4 kpsi, C = 10.67, K_B = 1.126,
    F at S_sy = 45.2 lbf, k = 11.55 lbf/in (G = 11.75 Mpsi). The book rounds to 3-4
    digits: tolerances 0.3 %."""
    d, big_d = 0.105 * IN, (1.225 - 0.105) * IN
    mat = sd.Material(
        "A228", 11.75e6 * 6894.757, 28.5e6 * 6894.757, 7850, 2211.0, 0.145, 0.45, 0.1e-3, 6.5e-3
    )
    s = sd.HelicalSpring(d, big_d, big_d, 11.0, 5.17 * IN, "plain-ground", mat)
    assert s.total_coils == 12
    assert s.solid_length == pytest.approx(1.26 * IN, rel=1e-9)
    assert mat.tensile_strength(d) == pytest.approx(278.7 * KPSI, rel=3e-3)
    assert s.allowable_shear_stress == pytest.approx(125.4 * KPSI, rel=3e-3)
    assert sd.bergstrasser_factor(big_d / d) == pytest.approx(1.126, rel=1e-3)
    f = np.pi * d**3 * s.allowable_shear_stress / (8 * sd.bergstrasser_factor(big_d / d) * big_d)
    assert f == pytest.approx(45.2 * LBF, rel=3e-3)
    assert s.initial_rate == pytest.approx(11.55 * LBF / IN, rel=3e-3)
    # a cylinder: stress is K_W 8 F D / (pi d^3) at any force, and F = k x up to solid
    assert s.shear_stress(f) == pytest.approx(
        sd.wahl_factor(big_d / d) * 8 * f * big_d / (np.pi * d**3), rel=1e-12
    )
    assert s.force(0.5 * s.travel_to_solid)[0] == pytest.approx(
        s.initial_rate * 0.5 * s.travel_to_solid, rel=1e-12
    )
    assert np.isnan(s.force(1.01 * s.travel_to_solid)[0])


@pytest.mark.parametrize(
    ("end", "extra_total", "solid_d"),
    [("plain", 0, 1), ("plain-ground", 1, 1), ("squared", 2, 3), ("squared-ground", 2, 2)],
)
def test_end_types_shigley_table_10_1(end, extra_total, solid_d):
    s = sd.HelicalSpring(2e-3, 20e-3, 20e-3, 8.0, 60e-3, end)
    assert s.total_coils == 8 + extra_total
    assert s.solid_length == pytest.approx((8 + solid_d) * 2e-3, rel=1e-12)


def test_table_ii_instance_is_the_conical_spring_model():
    s, ref = sd.table_ii_design(), cs.table_ii_spring()
    assert s.travel_to_solid == pytest.approx(22.5e-3, rel=1e-12)
    assert s.solid_length == pytest.approx(19.5e-3, rel=1e-12)
    x = np.linspace(0, 0.999 * 22.5e-3, 500)
    np.testing.assert_allclose(s.force(x), ref.force(x), rtol=1e-12)  # same model, same G
    np.testing.assert_allclose(s.stiffness(x), ref.stiffness(x), rtol=1e-12)
    # mass: 7850 * pi/4 * (3 mm)^2 * pi * 21.5 mm * 6.5 coils, by hand = 24.36 g
    assert s.mass == pytest.approx(7850 * np.pi / 4 * 9e-6 * np.pi * 21.5e-3 * 6.5, rel=1e-12)


def test_conical_tends_to_cylindrical():
    d, big_d = 4e-3, 40e-3
    cyl = sd.HelicalSpring(d, big_d, big_d, 6.0, 80e-3)
    con = sd.HelicalSpring(d, big_d * (1 - 1e-7), big_d, 6.0, 80e-3)
    assert con.is_conical
    assert not cyl.is_conical
    assert con.initial_rate == pytest.approx(cyl.initial_rate, rel=1e-6)


def test_conical_derivative_and_stress():
    s = sd.HelicalSpring(4e-3, 16e-3, 48e-3, 6.0, 90e-3, material=sd.CHROME_SILICON)
    x = np.linspace(1e-3, 0.97 * s.travel_to_solid, 400)
    h = 1e-7
    fd = (s.force(x + h) - s.force(x - h)) / (2 * h)
    np.testing.assert_allclose(fd, s.stiffness(x), rtol=1e-5)  # central differences, h^2
    f = s.force(x)
    tau, bound = s.shear_stress(f), s.shear_stress_bound(f)
    x_b, f_b = s.conical_model.first_bottoming
    lin = f <= f_b
    np.testing.assert_allclose(tau[lin], bound[lin], rtol=1e-12)  # largest coil active
    assert np.all(tau[~lin] <= bound[~lin] * (1 + 1e-12))
    # after bottoming the largest active coil R* solves F = g G d^4 / (64 R*^3)
    g = s.travel_to_solid / s.active_coils
    rs = s.active_radius(f[-1])
    assert g * s.material.shear_modulus * s.wire_diameter**4 / (64 * rs**3) == pytest.approx(
        f[-1], rel=1e-9
    )


def test_fitted_law_is_consistent_and_its_error_is_stated():
    s = sd.table_ii_design()
    fit = sd.fit_quadratic_law(s, 10e-3, 20e-3)
    x = np.linspace(10e-3, 20e-3, 401)
    np.testing.assert_allclose(fit.law.tangent_stiffness(x), fit.law.stiffness(x), rtol=1e-12)
    f, _ = s.state(x)
    assert fit.max_force_error == pytest.approx(np.max(np.abs(fit.law.force(x) - f)), rel=1e-9)
    assert fit.law.max_compression == s.max_compression
    assert 0 < fit.max_force_error_rel < 1
