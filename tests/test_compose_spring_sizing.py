"""The springs that realise a sea's or pea's ideal linear spring (vsaopt.compose.spring_sizing),
checked with Shigley's formulas written here and against an energy bound no helical spring can
beat (the wire stores at most tau^2 / (4 G) per unit volume in pure torsion, and the Wahl factor
only raises the stress)."""

from __future__ import annotations

import math

import pytest

from vsaopt.compose.spring_sizing import size_pair
from vsaopt.physics.spring_design import MUSIC_WIRE as M


@pytest.mark.parametrize(("k", "deflection"), [(5.57, 0.57), (57.99, 0.5), (2.3, 1.39), (300, 0.2)])
def test_the_pair_has_the_stiffness_and_holds_its_stress_and_stability(k, deflection):
    """Tolerances: 1e-12 on the rate (the same formula), the limits as inequalities."""
    s = size_pair(k, deflection)
    assert s["realizable"]
    d, big_d, n = s["wire_diameter_mm"] * 1e-3, s["mean_diameter_mm"] * 1e-3, s["active_coils"]
    r = s["pulley_radius_mm"] * 1e-3
    rate = M.shear_modulus * d**4 / (8 * big_d**3 * n)  # Shigley eq. 10-9
    assert math.isclose(2 * r * r * rate, k, rel_tol=1e-12)
    x0 = r * deflection  # preload: both springs push at either extreme
    assert math.isclose(s["preload_mm"] * 1e-3, x0, rel_tol=1e-12)
    c = big_d / d
    assert 4.0 - 1e-12 <= c <= 12.0 + 1e-12
    assert n >= 2.0
    wahl = (4 * c - 1) / (4 * c - 4) + 0.615 / c  # Shigley eq. 10-4
    stress = wahl * 8 * rate * 2 * x0 * big_d / (math.pi * d**3)  # eq. 10-3
    allow = 0.45 * 2211e6 / (d * 1e3) ** 0.145  # Tables 10-4, 10-6 (music wire)
    assert stress <= allow * (1 + 1e-12)
    assert s["free_length_mm"] * 1e-3 <= 2.63 * big_d / 0.5 * (1 + 1e-12)  # eq. 10-13
    # no spring stores more than tau_allow^2 / (4 G) per unit volume of wire: each of the two
    # reaches 2 x0 at one extreme and stores rate (2 x0)^2 / 2 there
    energy = rate * (2 * x0) ** 2 / 2
    bound = 2 * energy * 4 * M.shear_modulus * M.density / allow**2
    assert s["mass_kg"] >= bound


def test_an_impossible_spring_is_said_to_be():
    s = size_pair(1e5, 1.0)  # 100 kNm/rad over a radian: 50 kJ in the springs
    assert not s["realizable"]
    assert "grid" in s["premise"]
