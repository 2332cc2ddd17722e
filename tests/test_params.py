"""Hand-computed values of the paper (Sections IV and VI)."""

import pytest

from vsaopt.core.params import TABLE_I_STIFFNESS, BodyParams, SpringParams
from vsaopt.physics.actuators import serial
from vsaopt.physics.spring import paper_law


def test_linear_stiffness_range_section_vi():
    # k_lin = k_tors / (2 r^2), r = 50 mm: the paper prints 24.8 and 109.8 kN/m (exact here)
    assert serial.spring_stiffness_for(124.0, 0.05) == pytest.approx(24.8e3, rel=1e-12)
    assert serial.spring_stiffness_for(549.0, 0.05) == pytest.approx(109.8e3, rel=1e-12)


def test_inertias_section_iv():
    b = BodyParams()
    # hand products: 1.254*0.11^2, 0.47*(0.257+0.095)^2, 0.15*0.352^2
    assert b.j_forearm == pytest.approx(0.0151734, rel=1e-12)
    assert b.j_hand == pytest.approx(0.05823488, rel=1e-12)
    assert b.j_ball == pytest.approx(0.0185856, rel=1e-12)
    assert b.j_before == pytest.approx(0.09199388, rel=1e-12)
    assert b.j_after == pytest.approx(0.07340828, rel=1e-12)


def test_serial_preloads_eq19_inside_spring_range():
    law = paper_law()
    x = [serial.preload(k, law, 0.05) for k in TABLE_I_STIFFNESS]
    # (k/(2r^2) + 4.3e5) / 2.4e7 by hand, rounded to 9 digits: 18.95, 20.0167, 22.4917 mm
    assert x == pytest.approx([0.01895, 0.0200166667, 0.0224916667], rel=1e-8)
    assert max(x) <= SpringParams().max_compression


def test_paper_law_zero_force_compression():
    # F = x (k_rate x + k_offset) vanishes at -k_offset/k_rate = 17.917 mm
    assert paper_law().zero_force_compression == pytest.approx(4.3e5 / 2.4e7, rel=1e-12)


@pytest.mark.parametrize("bad", [{"k_rate": 0.0}, {"max_compression": -1.0}])
def test_spring_params_reject_nonphysical(bad):
    with pytest.raises(ValueError, match="spring"):
        SpringParams(**bad)
