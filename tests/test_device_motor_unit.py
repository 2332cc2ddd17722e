"""The device motor model (vsaopt.physics.motor_unit) against hand-computed datasheet cases.

Every catalogue size goes through catalogue_unit, so the Unit's constants are the ones the
device OCP uses; the expected values are written out from the DC-motor equations
V = R i + k_t omega_m, tau = k_t (i - I_0 sgn omega_m), not taken from the module.
"""

import math

import numpy as np
import pytest

from vsaopt.physics.motor_unit import Smoothing, catalogue_unit
from vsaopt.physics.motors import CATALOGUE_MOTORS, GEARHEAD_FAMILIES, MOTOR_CATALOGUE

SIZES = tuple(MOTOR_CATALOGUE)


def _unit(size):
    unit, ratios, about = catalogue_unit(size, current_factor=3.0)
    return unit, ratios, CATALOGUE_MOTORS[about["motor_key"]], about


@pytest.mark.parametrize("size", SIZES)
def test_catalogue_unit_carries_the_sheets(size):
    unit, ratios, sheet, about = _unit(size)
    gear = GEARHEAD_FAMILIES[about["gearhead_key"]]
    assert unit.resistance_ohm == sheet.resistance_ohm
    assert unit.torque_constant_Nm_per_A == sheet.torque_constant_Nm_per_A
    assert unit.no_load_current_A == sheet.no_load_current_A
    assert unit.rotor_inertia_kg_m2 == sheet.rotor_inertia_kg_m2
    assert unit.supply_voltage_V == sheet.voltage_V
    assert unit.efficiency == gear.efficiency
    assert unit.max_current_A == pytest.approx(3.0 * sheet.nominal_current_A, rel=1e-15)
    assert unit.max_speed_rad_s == min(sheet.max_speed_rad_s, gear.max_input_speed_rad_s)
    assert unit.max_output_torque_Nm == gear.intermittent_torque_Nm
    assert unit.mass_kg == pytest.approx(sheet.mass_kg + gear.mass_kg, rel=1e-15)
    assert ratios == (gear.ratio_min, gear.ratio_max)


@pytest.mark.parametrize("size", SIZES)
def test_stall(size):
    """omega_m = 0 at the full supply: i = V / R and the shaft torque k_t V / R (sgn 0 = 0,
    so no friction at standstill). 5 %: the sheets' stall torques are rounded values and
    maxon's R is the terminal resistance at 25 C; the transcriptions agree to ~0.5 %."""
    unit, _, sheet, _ = _unit(size)
    v, r, kt = unit.supply_voltage_V, unit.resistance_ohm, unit.torque_constant_Nm_per_A
    i = v / r
    assert unit.voltage(i, 0.0) == pytest.approx(v, rel=1e-12)
    tau = unit.shaft_torque(i, 0.0, None)
    assert tau == pytest.approx(kt * v / r, rel=1e-12)
    assert tau == pytest.approx(sheet.stall_torque_Nm, rel=0.05)


@pytest.mark.parametrize("size", SIZES)
def test_no_load(size):
    """Zero shaft torque at omega_m > 0 needs i = I_0; the voltage then sets the speed
    (V - R I_0) / k_t. 3 %: the sheet's no-load speed is rounded to ~10 rpm and comes from
    the speed constant, which is k_t's reciprocal only to the sheet's rounding."""
    unit, _, sheet, _ = _unit(size)
    v, r, kt, i0 = (
        unit.supply_voltage_V,
        unit.resistance_ohm,
        unit.torque_constant_Nm_per_A,
        unit.no_load_current_A,
    )
    omega = (v - r * i0) / kt
    assert unit.shaft_torque(i0, omega, None) == pytest.approx(0.0, abs=1e-15)
    assert unit.voltage(i0, omega) == pytest.approx(v, rel=1e-12)
    assert omega == pytest.approx(sheet.no_load_speed_rad_s, rel=0.03)


def test_re40_operating_point_by_hand():
    """RE 40 (medium) at i = 5 A, omega_m = 500 rad/s, G = 20, a capstan rho = 0.02 m and
    two units: every number below is worked out by hand from the sheet's constants
    (R = 0.299 ohm, k_t = 30.2 mNm/A, I_0 = 0.137 A, eta = 0.81, J = 142 g cm^2); 1e-12:
    the same arithmetic in a different order, only rounding differs."""
    unit, _, _, about = _unit("medium")
    assert about["motor_key"] == "maxon-re40-148867"
    i, om, ratio, rho, count = 5.0, 500.0, 20.0, 0.02, 2
    v_drive = om * rho / ratio  # drive velocity giving omega_m = 500 rad/s
    assert unit.motor_speed(v_drive, ratio, rho) == pytest.approx(om, rel=1e-12)
    volt = 0.299 * 5.0 + 30.2e-3 * 500.0  # 1.495 + 15.1 = 16.595 V
    assert volt == pytest.approx(16.595, rel=1e-12)
    assert unit.voltage(i, om) == pytest.approx(volt, rel=1e-12)
    assert unit.electrical_power(i, om) == pytest.approx(16.595 * 5.0, rel=1e-12)  # 82.975 W
    assert unit.copper_loss(i) == pytest.approx(0.299 * 25.0, rel=1e-12)  # 7.475 W
    # motoring: tau = k_t (i - I_0) = 0.0302 * 4.863 Nm, f = 2 (20 / 0.02) 0.81 tau
    tau = 30.2e-3 * (5.0 - 0.137)
    assert unit.shaft_torque(i, om, None) == pytest.approx(tau, rel=1e-12)
    f_motor = count * (ratio / rho) * 0.81 * tau
    assert f_motor == pytest.approx(237.9, rel=1e-3)  # about 238 N at the capstan
    assert unit.drive_force(i, v_drive, ratio, rho, count, None) == pytest.approx(
        f_motor, rel=1e-12
    )
    # braking: the same current against omega_m = -500 rad/s: friction adds,
    # tau = k_t (i + I_0), tau omega_m < 0, so the gearhead passes G tau / eta
    tau_b = 30.2e-3 * (5.0 + 0.137)
    assert unit.shaft_torque(i, -om, None) == pytest.approx(tau_b, rel=1e-12)
    f_brake = count * (ratio / rho) * tau_b / 0.81
    assert unit.drive_force(i, -v_drive, ratio, rho, count, None) == pytest.approx(
        f_brake, rel=1e-12
    )
    assert unit.voltage(i, -om) == pytest.approx(1.495 - 15.1, rel=1e-12)
    # reflected inertia count J (G / rho)^2 = 2 * 142e-7 * 1000^2 = 28.4 kg at the capstan
    assert unit.reflected_inertia(ratio, rho, count) == pytest.approx(28.4, rel=1e-12)
    # rotary drive (rho = 1): count J G^2
    assert unit.reflected_inertia(ratio, 1.0, count) == pytest.approx(2 * 142e-7 * 400.0, rel=1e-12)


@pytest.mark.parametrize("size", SIZES)
def test_efficiency_factor_exact(size):
    unit, _, _, _ = _unit(size)
    eta = unit.efficiency
    assert unit.efficiency_factor(1.0, 100.0, None) == pytest.approx(eta, rel=1e-15)
    assert unit.efficiency_factor(-1.0, -100.0, None) == pytest.approx(eta, rel=1e-15)
    assert unit.efficiency_factor(1.0, -100.0, None) == pytest.approx(1.0 / eta, rel=1e-15)
    assert unit.efficiency_factor(-1.0, 100.0, None) == pytest.approx(1.0 / eta, rel=1e-15)


@pytest.mark.parametrize("size", SIZES)
def test_smoothed_agrees_with_exact_at_large_power(size):
    """|tau omega_m| >> Smoothing.power_W and |omega_m| >> Smoothing.speed_rad_s (at the
    unit's current and speed limits: x = |tau omega_m| / width is 3.4 for the small unit,
    over 10 for the others): the tanh signs are +-1 up to 1 - tanh(x) < 2 exp(-2 x), so the
    efficiency factor differs by at most (1/eta - eta)/2 * 2 exp(-2 x) and the friction
    torque by k_t I_0 * 2 exp(-2 |omega_m| / width). The tolerances are these analytic
    bounds (times 1.01 for rounding), not fitted numbers."""
    unit, _, _, _ = _unit(size)
    sm = Smoothing()
    eta = unit.efficiency
    half = 0.5 * (1.0 / eta - eta)
    om = unit.max_speed_rad_s
    i = unit.max_current_A
    fr = unit.torque_constant_Nm_per_A * unit.no_load_current_A
    for sign_i, sign_w in ((1, 1), (-1, -1), (1, -1), (-1, 1)):
        ii, ww = sign_i * i, sign_w * om
        tau = unit.shaft_torque(ii, ww, None)
        x = abs(tau * ww) / sm.power_W
        assert x >= 3.0, "the case must be far from the switch"
        assert abs(ww) / sm.speed_rad_s >= 10.0
        d_fac = 1.01 * half * 2.0 * math.exp(-2.0 * x) + 1e-15
        d_tau = 1.01 * fr * 2.0 * math.exp(-2.0 * abs(ww) / sm.speed_rad_s) + 1e-15
        exact = unit.efficiency_factor(tau, ww, None)
        assert abs(unit.efficiency_factor(tau, ww, sm) - exact) <= d_fac
        t_s = unit.shaft_torque(ii, ww, sm)
        assert abs(t_s - tau) <= d_tau
        # the drive force: f = n (G / rho) factor tau, so its relative error is at most
        # the factor's plus the torque's (first order; 1.01 above covers the product)
        v = ww / 20.0
        f_exact = unit.drive_force(ii, v, 20.0, 1.0, 3, None)
        f_smooth = unit.drive_force(ii, v, 20.0, 1.0, 3, sm)
        rel = d_fac / min(eta, exact) + d_tau / abs(tau)
        assert abs(f_smooth - f_exact) <= 1.01 * rel * abs(f_exact)
    # near zero power they do differ: the smoothed factor is the mean of eta and 1/eta
    assert unit.efficiency_factor(1e-3, 1e-3, sm) == pytest.approx(
        0.5 * (eta + 1.0 / eta), rel=1e-6
    )


def test_exact_functions_work_on_arrays():
    unit, _, _, _ = _unit("medium")
    i = np.array([-5.0, 0.0, 5.0])
    om = np.array([-500.0, 0.0, 500.0])
    np.testing.assert_allclose(unit.voltage(i, om), 0.299 * i + 30.2e-3 * om, rtol=1e-12)
    np.testing.assert_allclose(unit.shaft_torque(i, om, None), 30.2e-3 * (i - 0.137 * np.sign(om)))


def test_gear_output_torque_both_power_directions_by_hand():
    """The gearhead's output torque of the medium unit (RE 40: k_t 30.2 mNm/A, I_0 0.137 A;
    GP 42 C: eta 0.81) at G = 15 and omega_m = +100 rad/s, worked out by hand:

    * motoring, i = +10 A: tau = 0.0302 (10 - 0.137) = 0.2978626 Nm, tau omega_m > 0, so
      the output is G eta tau = 15 * 0.81 * 0.2978626 = 3.6190306 Nm;
    * braking, i = -10 A: tau = 0.0302 (-10 - 0.137) = -0.3061374 Nm, tau omega_m < 0 (the
      load drives the gearhead), so the output is G tau / eta = -5.6692111 Nm.

    The braking output is larger than G tau by 1/eta: a limit on G tau / eta (the braking
    factor) put on motoring would cap the motoring output at eta^2 of the gearhead's limit.
    The OCP (vsaopt.ocp.device) constrains exactly this function, the re-evaluation checks
    it with exact signs."""
    unit, _, _, _ = _unit("medium")
    assert unit.torque_constant_Nm_per_A == 30.2e-3
    assert unit.no_load_current_A == 0.137
    assert unit.efficiency == 0.81
    motoring = unit.gear_output_torque(10.0, 100.0, 15.0, None)
    braking = unit.gear_output_torque(-10.0, 100.0, 15.0, None)
    assert motoring == pytest.approx(3.6190306, rel=1e-7)
    assert braking == pytest.approx(-5.6692111, rel=1e-7)
    # the same with both signs reversed (omega_m < 0): motoring at -i, braking at +i
    assert unit.gear_output_torque(-10.0, -100.0, 15.0, None) == pytest.approx(-3.6190306, 1e-7)
    assert unit.gear_output_torque(10.0, -100.0, 15.0, None) == pytest.approx(5.6692111, 1e-7)
    # the drive force is count / rho times it (a 0.02 m capstan, 2 units)
    f = unit.drive_force(10.0, 100.0 * 0.02 / 15.0, 15.0, 0.02, 2, None)
    assert f == pytest.approx(2 / 0.02 * 3.6190306, rel=1e-7)


@pytest.mark.parametrize("size", SIZES)
def test_catalogue_limits_carry_values_and_sources(size):
    """Each limit of a catalogue unit with its datasheet value, peak or RMS, and source."""
    unit, _, sheet, about = _unit(size)
    gear = GEARHEAD_FAMILIES[about["gearhead_key"]]
    lim = about["limits"]
    assert lim["continuous_current_A"]["value"] == sheet.nominal_current_A
    assert lim["continuous_current_A"]["on"] == "rms"
    assert lim["peak_current_A"]["value"] == pytest.approx(3.0 * sheet.nominal_current_A)
    assert lim["intermittent_output_torque_Nm"]["value"] == gear.intermittent_torque_Nm
    assert lim["continuous_output_torque_Nm"]["value"] == gear.continuous_torque_Nm
    assert lim["continuous_output_torque_Nm"]["on"] == "rms"
    assert unit.continuous_output_torque_Nm == gear.continuous_torque_Nm
    assert unit.continuous_current_A == sheet.nominal_current_A
    for entry in lim.values():
        assert entry["source"]
        assert entry["value"] > 0
