"""The device's spring elements (vsaopt.physics.device_springs) against the spring design
module they are built from (vsaopt.physics.spring_design)."""

import numpy as np
import pytest

from vsaopt.physics.device_springs import (
    CLASH_ALLOWANCE,
    conical_bank,
    conical_bank_report,
    conical_unit,
    linear_pair,
    linear_pair_report,
)
from vsaopt.physics.spring_design import (
    MUSIC_WIRE,
    HelicalSpring,
    cylindrical_rate,
    table_ii_design,
    wire_shear_stress,
)

#: same formulas evaluated in a different order: only float rounding may differ
REL = 1e-12

GEOMETRIES = (
    # wire d, mean coil D, active coils n, travel to solid, preload [m, m, -, m, m]
    (3e-3, 24e-3, 6.0, 0.03, 0.012),
    (1.5e-3, 12e-3, 10.0, 0.02, 0.0),
    (5e-3, 45e-3, 3.5, 0.06, 0.03),
)


@pytest.mark.parametrize(("d", "big_d", "n", "travel", "preload"), GEOMETRIES)
def test_linear_pair_rate_and_mass(d, big_d, n, travel, preload):
    el = linear_pair(d, big_d, n, travel, preload)
    rate = cylindrical_rate(MUSIC_WIRE.shear_modulus, d, big_d, n)
    assert el.sizes["rate"] == pytest.approx(rate, rel=REL)
    assert el.law.k_offset == pytest.approx(rate, rel=REL)
    # a linear law: F = k x
    x = np.linspace(0.0, travel, 7)
    np.testing.assert_allclose(el.law.force(x), rate * x, rtol=REL, atol=1e-12)
    spring = HelicalSpring(d, big_d, big_d, n, d * (n + 2.0) + travel, "squared-ground", MUSIC_WIRE)
    assert spring.travel_to_solid == pytest.approx(travel, rel=REL)
    assert spring.initial_rate == pytest.approx(rate, rel=REL)
    assert el.mass == pytest.approx(2.0 * spring.mass, rel=REL)
    assert el.preload == preload
    report = linear_pair_report(el.sizes, 0.05)
    assert report["mass_kg"] == pytest.approx(el.mass, rel=REL)
    assert report["sea_stiffness_Nm_per_rad"] == pytest.approx(2 * 0.05**2 * rate, rel=REL)
    assert report["buckling_safe"] == spring.buckling_safe


@pytest.mark.parametrize(("d", "big_d", "n", "travel", "preload"), GEOMETRIES)
def test_linear_pair_stress_limit(d, big_d, n, travel, preload):
    """x_stress is where the Wahl-corrected stress (Shigley eq. 10-3) of the force k x
    reaches the static allowable (Table 10-6 share of S_ut = A / d^m)."""
    el = linear_pair(d, big_d, n, travel, preload)
    x_s, k = el.sizes["x_stress"], el.sizes["rate"]
    allow = MUSIC_WIRE.allowable_shear_stress(d)
    assert wire_shear_stress(k * x_s, big_d, d) == pytest.approx(allow, rel=REL)
    # below it the stress is below the allowable, above it above (stress linear in x)
    assert wire_shear_stress(k * 0.99 * x_s, big_d, d) < allow
    assert wire_shear_stress(k * 1.01 * x_s, big_d, d) > allow


@pytest.mark.parametrize(("d", "big_d", "n", "travel", "preload"), GEOMETRIES)
def test_linear_pair_range_and_constraints(d, big_d, n, travel, preload):
    el = linear_pair(d, big_d, n, travel, preload)
    assert el.x_lo == 0.0
    assert el.x_hi == pytest.approx((1.0 - CLASH_ALLOWANCE) * travel, rel=REL)
    assert 0.0 <= el.x_lo < el.x_hi <= travel
    (index, lo, hi), (stab, _, ub) = el.size_constraints
    assert index == pytest.approx(big_d / d, rel=REL)
    assert (lo, hi) == (4.0, 12.0)
    # free length against absolute stability 2.63 D / alpha, alpha = 0.5 (Shigley 10-13)
    assert stab == pytest.approx(d * (n + 2.0) + travel - 2.63 * big_d / 0.5, rel=REL)
    assert ub == 0.0


def test_linear_pair_takes_casadi_symbols():
    import casadi as ca

    d, big_d, n, travel, x0 = (ca.SX.sym(s) for s in ("d", "D", "n", "s", "x0"))
    el = linear_pair(d, big_d, n, travel, x0)
    f = ca.Function("f", [d, big_d, n, travel, x0], [el.mass, el.sizes["rate"]])
    mass, rate = (float(v) for v in f(*GEOMETRIES[0]))
    num = linear_pair(*GEOMETRIES[0])
    assert mass == pytest.approx(num.mass, rel=REL)
    assert rate == pytest.approx(num.sizes["rate"], rel=REL)


@pytest.mark.parametrize("count", [1.0, 2.0, 3.0, 2.5])
def test_conical_bank_scales_with_count(count):
    """count springs side by side share the compression: force, rate and energy are count
    times one spring's, the allowed range is one spring's, the mass 2 count masses."""
    one, many = conical_bank(1.0), conical_bank(count)
    x = np.linspace(float(one.x_lo), float(one.x_hi), 11)
    for name in ("force", "tangent_stiffness", "energy"):
        np.testing.assert_allclose(
            getattr(many.law, name)(x), count * getattr(one.law, name)(x), rtol=REL, atol=1e-12
        )
    assert many.x_lo == one.x_lo
    assert many.x_hi == one.x_hi
    assert many.mass == pytest.approx(count * one.mass, rel=REL)
    assert one.mass == pytest.approx(2.0 * table_ii_design().mass, rel=REL)
    assert many.preload is None


def test_conical_bank_range():
    """Allowed compressions inside [0, travel to solid]: from the fitted law's zero force
    (or 0) to the smaller of the clash allowance and the stress limit."""
    spring, x_hi, fit = conical_unit()
    el = conical_bank(1.0)
    travel = spring.travel_to_solid
    assert 0.0 <= el.x_lo < el.x_hi <= travel
    assert el.x_hi == x_hi <= (1.0 - CLASH_ALLOWANCE) * travel
    # the wire stress at x_hi is within the allowable (4001-point search, one step below)
    assert spring.shear_stress(spring.force(x_hi))[0] <= spring.allowable_shear_stress
    # the fitted law pushes over the range (F >= 0 from x_lo on, up to the fit's offset)
    xs = np.linspace(el.x_lo, el.x_hi, 101)
    f = el.law.force(xs)
    assert np.all(f[1:] > 0.0)
    assert f[0] >= -1e-9 * float(np.max(f))


@pytest.mark.parametrize("count", [1, 3])
def test_conical_bank_report(count):
    report = conical_bank_report(count)
    assert report["buckling_safe"] == table_ii_design().buckling_safe
    assert report["mass_kg"] == pytest.approx(conical_bank(float(count)).mass, rel=REL)
    lo, hi = report["allowed_compression_mm"]
    el = conical_bank(float(count))
    assert lo == pytest.approx(el.x_lo * 1e3, rel=REL, abs=1e-15)
    assert hi == pytest.approx(el.x_hi * 1e3, rel=REL)
