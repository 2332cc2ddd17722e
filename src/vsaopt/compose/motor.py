"""One motor model: a DC motor's datasheet values, a gearhead, units in parallel.

Referred to the drive's output side (the gearhead's output shaft, angle q [rad], torque
tau_o [Nm]), with G the ratio, eta the gearhead's efficiency and n identical units (Verstraten
et al. 2016, the geared DC-motor energy model):

* motor speed and acceleration omega_m = G q_d, alpha_m = G q_dd;
* the torque the gearhead takes at its input, by the direction the power flows:
  tau_in = tau_o / (G eta) when tau_o q_d >= 0 (motoring), tau_in = tau_o eta / G when braking;
* the motors' torque n k_t i = n (J_r + J_g) alpha_m + n b omega_m + n k_t I_0 sgn(omega_m) + tau_in
  (rotor and gearhead inertia, viscous friction, the no-load current's Coulomb torque);
* per unit: current i, voltage V = R i + k_t omega_m; all units: electrical power n V i,
  copper loss n R i^2.

Every relation is written once on numpy arrays and CasADi symbols alike; ``sign`` is the exact
sign in numpy and, in an NLP, a tanh of the given width (the width is shrunk by the caller
until the exact-sign re-evaluation agrees, vsaopt.compose.solve).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from vsaopt.core.errors import InputError

#: the sign function of one evaluation: exact (numpy) or smoothed (CasADi)
SignFn = Callable[[object, str], object]


@dataclass(frozen=True)
class MotorData:
    """A DC motor's datasheet values, SI units (one unit)."""

    name: str
    terminal_resistance_ohm: float
    torque_constant_Nm_per_A: float
    rotor_inertia_kg_m2: float
    viscous_friction_Nm_s_per_rad: float
    no_load_current_A: float
    supply_voltage_V: float
    max_current_A: float
    continuous_current_A: float
    max_speed_rad_per_s: float
    mass_kg: float
    source: str = "the user's datasheet values"


@dataclass(frozen=True)
class GearheadData:
    """A gearhead: the ratio (or the ratios it is sold in), efficiency, inertia at its input,
    output torque limits (continuous: on the RMS over the motion; intermittent: on the peak)."""

    name: str
    ratio: float
    efficiency: float
    inertia_kg_m2: float = 0.0
    continuous_torque_Nm: float = math.inf
    intermittent_torque_Nm: float = math.inf
    max_input_speed_rad_per_s: float = math.inf
    mass_kg: float = 0.0
    ratio_min: float | None = None
    ratio_max: float | None = None
    ratios: tuple[float, ...] = ()
    source: str = "the user's datasheet values"

    @property
    def ratio_range(self) -> tuple[float, float]:
        """The ratios a decided gear ratio may take (the family's, or the given one)."""
        lo = self.ratio_min if self.ratio_min is not None else self.ratio
        hi = self.ratio_max if self.ratio_max is not None else self.ratio
        return lo, hi


@dataclass(frozen=True)
class Drivetrain:
    """``count`` motor + gearhead units on one drive (module docstring)."""

    motor: MotorData
    gearhead: GearheadData
    count: int = 1

    @property
    def mass_kg(self) -> float:
        return self.count * (self.motor.mass_kg + self.gearhead.mass_kg)


def exact_sign(x, _name: str = ""):
    """sgn(x) on numpy arrays (0 at 0)."""
    return np.sign(x)


def efficiency_factor(power, eta: float, sign: SignFn):
    """The gearhead's input-torque factor: 1/eta motoring (power >= 0), eta braking; written as
    eta^(-s) with s = sgn(power) so that one expression serves numpy and CasADi."""
    if eta == 1.0:
        return 1.0 + 0.0 * power
    s = sign(power, "power")
    log_eta = math.log(eta)
    if isinstance(s, np.ndarray | float | int):
        return np.exp(-s * log_eta)
    import casadi as ca  # a CasADi symbol

    return ca.exp(-s * log_eta)


def motor_side(train: Drivetrain, ratio, q_d, q_dd, tau_o, sign: SignFn) -> dict:
    """The motor's speed, torque, current, voltage and powers for the output motion (q_d [rad/s],
    q_dd [rad/s^2]) and output torque tau_o [Nm] (module docstring); a dict of arrays, per unit
    where the name says so (``current_A``, ``voltage_V``), else for all units."""
    m, g, n = train.motor, train.gearhead, train.count
    omega = ratio * q_d
    alpha = ratio * q_dd
    tau_in = tau_o / ratio * efficiency_factor(tau_o * q_d, g.efficiency, sign)
    friction = m.torque_constant_Nm_per_A * m.no_load_current_A * sign(omega, "speed")
    torque = (
        n * (m.rotor_inertia_kg_m2 + g.inertia_kg_m2) * alpha
        + n * m.viscous_friction_Nm_s_per_rad * omega
        + n * friction
        + tau_in
    )
    current = torque / (n * m.torque_constant_Nm_per_A)
    voltage = m.terminal_resistance_ohm * current + m.torque_constant_Nm_per_A * omega
    return {
        "motor_speed_rad_per_s": omega,
        "motor_torque_Nm": torque,
        "current_A": current,
        "voltage_V": voltage,
        "electrical_power_W": n * voltage * current,
        "rotor_energy_J": 0.5 * n * (m.rotor_inertia_kg_m2 + g.inertia_kg_m2) * omega * omega,
        "copper_loss_W": n * m.terminal_resistance_ohm * current * current,
    }


# --- the catalogue ---------------------------------------------------------------------------


#: Peak current of a catalogue motor as a multiple of its nominal (continuous) current: maxon
#: states no peak current for these brushed motors; the device-limited throw uses the same 3x.
CATALOGUE_PEAK_CURRENT_FACTOR = 3.0


def catalogue_train(size: str, count: int = 1) -> Drivetrain:
    """The catalogue's motor + gearhead family of a size (vsaopt.physics.motors.MOTOR_CATALOGUE),
    the family's smallest ratio as the gearhead's ratio."""
    from vsaopt.physics.motors import CATALOGUE_MOTORS, GEARHEAD_FAMILIES, MOTOR_CATALOGUE

    if size not in MOTOR_CATALOGUE:
        raise InputError(
            f"device.motor: expected ideal, user or one of {', '.join(MOTOR_CATALOGUE)}, "
            f"got {size!r}"
        )
    mkey, gkey = MOTOR_CATALOGUE[size]
    s, f = CATALOGUE_MOTORS[mkey], GEARHEAD_FAMILIES[gkey]
    motor = MotorData(
        name=s.name,
        terminal_resistance_ohm=s.resistance_ohm,
        torque_constant_Nm_per_A=s.torque_constant_Nm_per_A,
        rotor_inertia_kg_m2=s.rotor_inertia_kg_m2,
        viscous_friction_Nm_s_per_rad=0.0,
        no_load_current_A=s.no_load_current_A,
        supply_voltage_V=s.voltage_V,
        max_current_A=CATALOGUE_PEAK_CURRENT_FACTOR * s.nominal_current_A,
        continuous_current_A=s.nominal_current_A,
        max_speed_rad_per_s=s.max_speed_rad_s,
        mass_kg=s.mass_kg,
        source=s.source + "; viscous friction not in the data used here (0); peak current "
        f"{CATALOGUE_PEAK_CURRENT_FACTOR:g} x nominal (assumed, not a datasheet value)",
    )
    gear = GearheadData(
        name=f.name,
        ratio=f.ratio_min,
        efficiency=f.efficiency,
        inertia_kg_m2=0.0,
        continuous_torque_Nm=f.continuous_torque_Nm,
        intermittent_torque_Nm=f.intermittent_torque_Nm,
        max_input_speed_rad_per_s=f.max_input_speed_rad_s,
        mass_kg=f.mass_kg,
        ratio_min=f.ratio_min,
        ratio_max=f.ratio_max,
        ratios=f.catalogue_ratios(),
        source=f.source + "; gearhead inertia not in the data used here (0)",
    )
    return Drivetrain(motor, gear, count)
