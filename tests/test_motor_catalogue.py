"""The motor catalogue (vsaopt.physics.motors.CATALOGUE_MOTORS, GEARHEAD_FAMILIES,
MOTOR_CATALOGUE): each motor's transcribed values agree with its own constants, the catalogue
spans sizes, and the gearhead families are well formed and usable by MotorDrive."""

from __future__ import annotations

import pytest

from vsaopt.physics.motors import (
    CATALOGUE_MOTORS,
    GEARHEAD_FAMILIES,
    GEARHEADS,
    MOTOR_CATALOGUE,
    MOTORS,
    MotorDrive,
    unit_output_power,
)

MOTOR_KEYS = sorted(CATALOGUE_MOTORS)
FAMILY_KEYS = sorted(GEARHEAD_FAMILIES)
SIZES = ("small", "medium", "large")


def test_existing_keys_unchanged():
    """The catalogue adds to MOTORS/GEARHEADS without changing them."""
    assert set(MOTORS) == {"maxon-re40-148867"}
    assert set(GEARHEADS) == {"maxon-gp42c-203115"}
    re40, cat = MOTORS["maxon-re40-148867"], CATALOGUE_MOTORS["maxon-re40-148867"]
    for f in ("voltage_V", "torque_constant_Nm_per_A", "resistance_ohm", "rotor_inertia_kg_m2"):
        assert getattr(cat, f) == getattr(re40, f)
    assert re40.speed_constant_rad_s_per_V is None  # new fields default to None


@pytest.mark.parametrize("key", MOTOR_KEYS)
def test_stall_torque(key):
    """Stall torque k_t V / R: maxon's stall values are at 25 C, three figures: 5 %."""
    m = CATALOGUE_MOTORS[key]
    stall = m.torque_constant_Nm_per_A * m.voltage_V / m.resistance_ohm
    assert stall == pytest.approx(m.stall_torque_Nm, rel=0.05)


@pytest.mark.parametrize("key", MOTOR_KEYS)
def test_no_load_speed(key):
    """No-load speed (V - R I_0) / k_t within 3 % (graphite brushes: the brush drop is not in R)."""
    m = CATALOGUE_MOTORS[key]
    kt, r = m.torque_constant_Nm_per_A, m.resistance_ohm
    assert (m.voltage_V - r * m.no_load_current_A) / kt == pytest.approx(
        m.no_load_speed_rad_s, rel=0.03
    )


@pytest.mark.parametrize("key", MOTOR_KEYS)
def test_speed_constant(key):
    """Speed constant 1 / k_t (both transcribed, rounded to three figures): 1 %."""
    m = CATALOGUE_MOTORS[key]
    assert m.speed_constant_rad_s_per_V is not None
    assert m.speed_constant_rad_s_per_V == pytest.approx(1.0 / m.torque_constant_Nm_per_A, rel=0.01)


@pytest.mark.parametrize(
    "key", [k for k in MOTOR_KEYS if CATALOGUE_MOTORS[k].mechanical_time_constant_s is not None]
)
def test_mechanical_time_constant(key):
    """Mechanical time constant R J / k_t^2 where transcribed: 2 %."""
    m = CATALOGUE_MOTORS[key]
    tau = m.resistance_ohm * m.rotor_inertia_kg_m2 / m.torque_constant_Nm_per_A**2
    assert tau == pytest.approx(m.mechanical_time_constant_s, rel=0.02)


@pytest.mark.parametrize("key", MOTOR_KEYS)
def test_motor_sheet_sane(key):
    m = CATALOGUE_MOTORS[key]
    assert m.no_load_speed_rad_s <= m.max_speed_rad_s
    assert 0 < m.no_load_current_A < m.nominal_current_A
    assert m.nominal_current_A < m.voltage_V / m.resistance_ohm
    assert m.mass_kg > 0
    assert m.rotor_inertia_kg_m2 > 0
    assert m.source


def test_catalogue_spans_sizes():
    """Largest shaft power V^2 / (4 R) at least doubles from one size to the next, and so do
    rotor inertia and mass."""
    assert tuple(MOTOR_CATALOGUE) == SIZES
    motors = [CATALOGUE_MOTORS[MOTOR_CATALOGUE[s][0]] for s in SIZES]
    for a, b in zip(motors, motors[1:], strict=False):
        assert b.max_power_W >= 2.0 * a.max_power_W
        assert b.rotor_inertia_kg_m2 > a.rotor_inertia_kg_m2
        assert b.mass_kg > a.mass_kg


def test_catalogue_pairs_resolve():
    for motor_key, family_key in MOTOR_CATALOGUE.values():
        assert motor_key in CATALOGUE_MOTORS
        assert family_key in GEARHEAD_FAMILIES


@pytest.mark.parametrize("key", FAMILY_KEYS)
def test_gearhead_family_well_formed(key):
    g = GEARHEAD_FAMILIES[key]
    assert 1.0 < g.ratio_min < g.ratio_max
    assert 0.0 < g.efficiency < 1.0
    assert 0.0 < g.continuous_torque_Nm <= g.intermittent_torque_Nm
    assert g.max_input_speed_rad_s > 0
    assert g.mass_kg > 0
    assert g.stages >= 1
    assert g.source


def test_more_stages_less_efficient_more_torque():
    """Within a series, an added stage costs efficiency and carries at least as much torque."""
    a, b = GEARHEAD_FAMILIES["maxon-gp42c-2"], GEARHEAD_FAMILIES["maxon-gp42c-3"]
    assert b.efficiency < a.efficiency
    assert b.continuous_torque_Nm >= a.continuous_torque_Nm
    assert b.ratio_min > a.ratio_max


def test_existing_gearhead_inside_its_family():
    g, fam = GEARHEADS["maxon-gp42c-203115"], GEARHEAD_FAMILIES["maxon-gp42c-2"]
    s = fam.sheet(g.ratio)
    for f in ("ratio", "efficiency", "continuous_torque_Nm", "max_input_speed_rad_s", "mass_kg"):
        assert getattr(s, f) == getattr(g, f)


@pytest.mark.parametrize("size", SIZES)
def test_family_sheet_in_a_drive(size):
    """Each pair builds a MotorDrive at the family's end ratios; out-of-range ratios refused."""
    motor_key, family_key = MOTOR_CATALOGUE[size]
    m, fam = CATALOGUE_MOTORS[motor_key], GEARHEAD_FAMILIES[family_key]
    for ratio in (fam.ratio_min, fam.ratio_max):
        d = MotorDrive(m, fam.sheet(ratio), 1, 0.05)
        assert d.lever == pytest.approx(0.05 / ratio)
        assert 0 < unit_output_power(m, d.gearhead) <= fam.efficiency * m.max_power_W
    with pytest.raises(ValueError, match="outside"):
        fam.sheet(fam.ratio_max * 1.5)
    with pytest.raises(ValueError, match="outside"):
        fam.sheet(fam.ratio_min / 1.5)
