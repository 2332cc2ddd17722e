"""One drive of a device: ``count`` identical DC motor + gearhead units in parallel.

Per unit (motor constants from its datasheet, vsaopt.physics.motors; Verstraten et al.
2016 for the DC-motor energy model), with i the winding current [A], omega_m the motor
speed [rad/s], G the gear ratio, rho the final transmission (a capstan radius [m] for a
linear drive, 1 rad/rad for a rotary one), v the drive's velocity and f its force:

* motor speed omega_m = G v / rho;
* shaft torque tau = k_t i - k_t I_0 sgn(omega_m) (the no-load current's friction);
* gearhead output torque: while motoring (tau omega_m >= 0) it passes eta G tau, while
  braking G tau / eta (the load drives the motor through the losses): the efficiency in
  the direction the power flows (``gear_output_torque``); the drive's force is
  f = count (G / rho) eta_eff tau;
* voltage V = R i + k_t omega_m (the winding's inductance is left out: L/R is well below a
  millisecond, the throw lasts tenths of a second);
* electrical power V i per unit, copper loss R i^2;
* reflected inertia of the rotors count J_rotor (G / rho)^2 (the gearhead's own inertia is
  not in the data used here).

An OCP needs these smooth: ``smooth`` replaces the two signs by tanh with the stated
widths (vsaopt.ocp.device); the same functions with ``smooth=None`` give the exact
values that the re-evaluation uses. Plain arithmetic (numpy and CasADi SX alike) except
the sign functions, which are chosen by the argument types.

Limits as the datasheets state them (``catalogue_unit``): the gearhead's OUTPUT torque,
its continuous value on the RMS over the motion and its intermittent value on the peak;
the winding current, the nominal (continuous) current on the RMS and ``current_factor``
times it on the peak; the motor speed (the smaller of the motor's and the gearhead's
permitted input speeds) and the supply voltage on the peak.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np


def _sign(x, width):
    """sgn(x), or tanh(x / width) when a width is given (SX or numpy)."""
    if width is None:
        return np.sign(x)
    if isinstance(x, np.ndarray | float | int):
        return np.tanh(x / width)
    import casadi as ca

    return ca.tanh(x / width)


@dataclass(frozen=True)
class Smoothing:
    """Widths of the smoothed signs: the motor speed of the friction [rad/s] and the
    shaft power of the gearhead's efficiency switch [W]."""

    speed_rad_s: float = 20.0
    power_W: float = 20.0


@dataclass(frozen=True)
class Unit:
    """A motor + gearhead unit's constants (SI) and the limits a device gives it."""

    resistance_ohm: float
    torque_constant_Nm_per_A: float
    no_load_current_A: float
    rotor_inertia_kg_m2: float
    efficiency: float
    supply_voltage_V: float
    max_current_A: float
    max_speed_rad_s: float
    max_output_torque_Nm: float
    mass_kg: float
    #: the continuous limits, on the RMS over the motion (module docstring)
    continuous_current_A: float = float("inf")
    continuous_output_torque_Nm: float = float("inf")

    def motor_speed(self, v, ratio, rho: float):
        """omega_m = G v / rho [rad/s]."""
        return ratio * v / rho

    def shaft_torque(self, i, omega_m, smooth: Smoothing | None):
        """tau = k_t (i - I_0 sgn(omega_m)) [Nm]."""
        w = None if smooth is None else smooth.speed_rad_s
        kt = self.torque_constant_Nm_per_A
        return kt * (i - self.no_load_current_A * _sign(omega_m, w))

    def efficiency_factor(self, tau, omega_m, smooth: Smoothing | None):
        """eta while motoring, 1/eta while braking (module docstring)."""
        eta = self.efficiency
        mean, half = 0.5 * (eta + 1.0 / eta), 0.5 * (1.0 / eta - eta)
        w = None if smooth is None else smooth.power_W
        return mean - half * _sign(tau * omega_m, w)

    def gear_output_torque(self, i, omega_m, ratio, smooth: Smoothing | None):
        """The gearhead's output torque of one unit, G eta tau motoring and G tau / eta
        braking (tau the shaft torque) [Nm]."""
        tau = self.shaft_torque(i, omega_m, smooth)
        return ratio * self.efficiency_factor(tau, omega_m, smooth) * tau

    def drive_force(self, i, v, ratio, rho: float, count, smooth: Smoothing | None):
        """f = count (G / rho) eta_eff tau [N or Nm] at the drive."""
        om = self.motor_speed(v, ratio, rho)
        return count / rho * self.gear_output_torque(i, om, ratio, smooth)

    def voltage(self, i, omega_m):
        """V = R i + k_t omega_m [V]."""
        return self.resistance_ohm * i + self.torque_constant_Nm_per_A * omega_m

    def electrical_power(self, i, omega_m):
        """V i [W] per unit (negative: regenerating)."""
        return self.voltage(i, omega_m) * i

    def copper_loss(self, i):
        """R i^2 [W] per unit."""
        return self.resistance_ohm * i * i

    def reflected_inertia(self, ratio, rho: float, count):
        """count J_rotor (G / rho)^2 [kg or kg m^2] at the drive."""
        return count * self.rotor_inertia_kg_m2 * (ratio / rho) ** 2

    def output_torque(self, f, rho: float, count):
        """The gearhead's output torque per unit |f| rho / count, signed [Nm]."""
        return f * rho / count


def catalogue_unit(size: str, *, current_factor: float, supply_voltage_V: float | None = None):
    """The Unit of a catalogue size (vsaopt.physics.motors.MOTOR_CATALOGUE), its gear
    ratio range and a description: the current limit is ``current_factor`` times the
    nominal (continuous) current (a short-time overload the datasheets leave to the
    amplifier) on the peak and the nominal current on the RMS, the speed the smaller of the
    motor's and the gearhead's permitted input speeds, the output torque the gearhead's
    intermittent torque on the peak and its continuous torque on the RMS, the supply the
    motor's nominal voltage unless given. ``about["limits"]`` lists each limit with its
    datasheet value and source."""
    from vsaopt.physics.motors import CATALOGUE_MOTORS, GEARHEAD_FAMILIES, MOTOR_CATALOGUE

    motor_key, gear_key = MOTOR_CATALOGUE[size]
    m, g = CATALOGUE_MOTORS[motor_key], GEARHEAD_FAMILIES[gear_key]
    unit = Unit(
        resistance_ohm=m.resistance_ohm,
        torque_constant_Nm_per_A=m.torque_constant_Nm_per_A,
        no_load_current_A=m.no_load_current_A,
        rotor_inertia_kg_m2=m.rotor_inertia_kg_m2,
        efficiency=g.efficiency,
        supply_voltage_V=m.voltage_V if supply_voltage_V is None else supply_voltage_V,
        max_current_A=current_factor * m.nominal_current_A,
        max_speed_rad_s=min(m.max_speed_rad_s, g.max_input_speed_rad_s),
        max_output_torque_Nm=g.intermittent_torque_Nm,
        mass_kg=m.mass_kg + g.mass_kg,
        continuous_current_A=m.nominal_current_A,
        continuous_output_torque_Nm=g.continuous_torque_Nm,
    )
    limits = {
        "supply_voltage_V": (unit.supply_voltage_V, "peak", m.source),
        "peak_current_A": (
            unit.max_current_A,
            "peak",
            f"{current_factor:g} x the nominal current of: {m.source}",
        ),
        "continuous_current_A": (unit.continuous_current_A, "rms", m.source),
        "motor_speed_rad_per_s": (
            unit.max_speed_rad_s,
            "peak",
            f"min(motor {m.max_speed_rad_s:.6g}, gearhead input {g.max_input_speed_rad_s:.6g}"
            f" rad/s): {m.source} | {g.source}",
        ),
        "intermittent_output_torque_Nm": (unit.max_output_torque_Nm, "peak", g.source),
        "continuous_output_torque_Nm": (unit.continuous_output_torque_Nm, "rms", g.source),
    }
    about = {
        "size": size,
        "motor_key": motor_key,
        "gearhead_key": gear_key,
        "motor_name": m.name,
        "gearhead_name": g.name,
        "gear_ratio_range": [g.ratio_min, g.ratio_max],
        "unit": asdict(unit),
        "motor_source": m.source,
        "gearhead_source": g.source,
        "limits": {k: {"value": v, "on": on, "source": src} for k, (v, on, src) in limits.items()},
    }
    return unit, (g.ratio_min, g.ratio_max), about
