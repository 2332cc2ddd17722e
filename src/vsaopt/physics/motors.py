"""Motors and gearheads from their makers' data, and what they mean for one drive.

A drive (antagonistic q1, q2; serial ``tune``; serial output ``drive``) is taken as
``count`` identical motor + gearhead units working on it together through a final
transmission: a capstan of radius rho [m] for the linear drives, a reduction 1/rho for
the rotary output drive. Its lever u = rho / G [m/rad or rad/rad] maps the motor's angle
to the drive coordinate (G the gearhead ratio). Referred to the drive coordinate, with
eta the gearhead's efficiency and each unit carrying 1/count of the force f:

* motor torque tau = f u / (count eta) (the torque a motoring unit holds; braking needs
  only f u eta / count, so the copper loss below is an upper bound while braking);
* reflected inertia m = count J_rotor / u^2 (the gearhead's own inertia is not published
  in the data used here and is left out);
* copper loss c f^2 with c = R u^2 / (count eta^2 k_t^2) (R phase to phase, k_t the torque
  constant: i = tau / k_t per unit, count R i^2 in all);
* Coulomb friction count k_t I_0 / u (the no-load current's friction torque at the motor);
* gearhead loss: vsaopt.physics.losses.shaft_power with eta.

Limits of one unit, as constraints on the motor force f_m and velocity v of the drive
(vsaopt.ocp.works): the supply voltage, |R i + k_t omega| <= V with omega = v / u, taken at
both the motoring (1/eta) and the braking (eta) torque, so that the true torque between
them is inside (the condition is linear in i); the speed, |omega| <= the smaller of the
motor's and the gearhead's permitted speeds; the gearhead's output torque, |f| rho / count
<= its continuous torque (short overloads beyond it are not in the data used here).

The data (``MOTORS``, ``GEARHEADS``) are maxon's published values as transcribed in
public code found with the project's search tool, not read from maxon's PDF here; their
self-consistency (stall torque = k_t V / R, no-load speed = (V - R I_0) / k_t) is tested.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vsaopt.physics.losses import MotorLosses

RPM = 2.0 * math.pi / 60.0


@dataclass(frozen=True)
class MotorSheet:
    """A DC motor's datasheet values (SI units; speeds rad/s)."""

    name: str
    voltage_V: float
    torque_constant_Nm_per_A: float
    resistance_ohm: float
    rotor_inertia_kg_m2: float
    no_load_speed_rad_s: float
    no_load_current_A: float
    stall_torque_Nm: float
    nominal_current_A: float
    max_speed_rad_s: float
    mass_kg: float
    source: str

    @property
    def max_power_W(self) -> float:
        """Largest shaft power on the voltage line, V^2 / (4 R) [W] (at half the stall
        torque, friction left out)."""
        return self.voltage_V**2 / (4.0 * self.resistance_ohm)


@dataclass(frozen=True)
class GearheadSheet:
    """A gearhead's datasheet values."""

    name: str
    ratio: float
    efficiency: float
    continuous_torque_Nm: float
    max_input_speed_rad_s: float
    mass_kg: float
    source: str


MAXON_SOURCE = (
    "maxon catalogue data (maxongroup.com) as transcribed in public code found with the "
    "project's search tool (two independent transcriptions agree); not read from the PDF here"
)

MOTORS: dict[str, MotorSheet] = {
    "maxon-re40-148867": MotorSheet(
        name="maxon RE 40, graphite brushes, 150 W, 24 V winding (order no. 148867)",
        voltage_V=24.0,
        torque_constant_Nm_per_A=30.2e-3,
        resistance_ohm=0.299,
        rotor_inertia_kg_m2=142e-7,
        no_load_speed_rad_s=7580 * RPM,
        no_load_current_A=0.137,
        stall_torque_Nm=2.42,
        nominal_current_A=6.0,
        max_speed_rad_s=12000 * RPM,
        mass_kg=0.48,
        source=MAXON_SOURCE,
    ),
}

GEARHEADS: dict[str, GearheadSheet] = {
    "maxon-gp42c-203115": GearheadSheet(
        name="maxon GP 42 C planetary gearhead, 12:1, 2 stages (order no. 203115)",
        ratio=12.0,
        efficiency=0.81,
        continuous_torque_Nm=7.5,
        max_input_speed_rad_s=8000 * RPM,
        mass_kg=0.36,
        source=MAXON_SOURCE,
    ),
}


@dataclass(frozen=True)
class DriveLimits:
    """One drive's limits on its motor force f [N or Nm] and velocity v [m/s or rad/s]:
    |volt_force[i] f + volt_speed v| <= voltage for both torque estimates i (motoring,
    braking), |v| <= speed_max, |f| <= force_max (module docstring)."""

    volt_force: tuple[float, float]
    volt_speed: float
    voltage: float
    speed_max: float
    force_max: float

    def voltage_rows(self, f, v) -> list:
        """The two supply-voltage expressions (each to lie in [-voltage, voltage])."""
        return [a * f + self.volt_speed * v for a in self.volt_force]

    def margins(self, f: np.ndarray, v: np.ndarray) -> dict:
        """Smallest share of each limit left free along a motion (negative: violated)."""
        f, v = np.asarray(f, float), np.asarray(v, float)
        volt = max(float(np.max(np.abs(r))) for r in self.voltage_rows(f, v))
        return {
            "voltage": 1.0 - volt / self.voltage,
            "speed": 1.0 - float(np.max(np.abs(v))) / self.speed_max,
            "gear_torque": 1.0 - float(np.max(np.abs(f))) / self.force_max,
        }


@dataclass(frozen=True)
class MotorDrive:
    """``count`` motor + gearhead units on one drive through a final transmission
    ``rho`` [m for a capstan, rad/rad for a rotary reduction] (module docstring)."""

    motor: MotorSheet
    gearhead: GearheadSheet
    count: int
    rho: float

    def __post_init__(self) -> None:
        if self.count < 1:
            raise ValueError("a drive needs at least one motor")
        if not self.rho > 0:
            raise ValueError("the final transmission rho must be > 0")

    @property
    def lever(self) -> float:
        """u = rho / G: drive coordinate per motor radian."""
        return self.rho / self.gearhead.ratio

    @property
    def mass_kg(self) -> float:
        return self.count * (self.motor.mass_kg + self.gearhead.mass_kg)

    def losses(self, regen_efficiency: float = 0.0) -> MotorLosses:
        """The drive's MotorLosses referred to its coordinate (module docstring)."""
        m, u, eta, n = self.motor, self.lever, self.gearhead.efficiency, self.count
        kt = m.torque_constant_Nm_per_A
        return MotorLosses(
            coulomb=n * kt * m.no_load_current_A / u,
            coulomb_eps=1e-3 * m.no_load_speed_rad_s * u,
            copper=m.resistance_ohm * u * u / (n * eta * eta * kt * kt),
            regen_efficiency=regen_efficiency,
            inertia=n * m.rotor_inertia_kg_m2 / (u * u),
            gear_efficiency=eta,
        )

    def limits(self, margin: float = 0.0) -> DriveLimits:
        """The drive's DriveLimits (module docstring), each limit reduced by the share
        ``margin`` (kept free by an OCP whose solution is checked between its points)."""
        if not 0.0 <= margin < 1.0:
            raise ValueError("the limits' margin must lie in [0, 1)")
        m, g, u, n = self.motor, self.gearhead, self.lever, self.count
        kt, r, eta = m.torque_constant_Nm_per_A, m.resistance_ohm, g.efficiency
        per_force = r * u / (n * kt)  # R i per unit drive force, before the efficiency
        keep = 1.0 - margin
        return DriveLimits(
            volt_force=(per_force / eta, per_force * eta),
            volt_speed=kt / u,
            voltage=keep * m.voltage_V,
            speed_max=keep * min(m.max_speed_rad_s, g.max_input_speed_rad_s) * u,
            force_max=keep * n * g.continuous_torque_Nm / self.rho,
        )


def unit_output_power(motor: MotorSheet, gearhead: GearheadSheet) -> float:
    """Largest power one unit delivers at the gearhead's output while motoring [W]: on the
    voltage line at the torque min(stall/2, continuous gearhead torque/(G eta)), times eta,
    and no more than that torque at the permitted speed."""
    kt, r, v = motor.torque_constant_Nm_per_A, motor.resistance_ohm, motor.voltage_V
    eta, ratio = gearhead.efficiency, gearhead.ratio
    tau = min(0.5 * kt * v / r, gearhead.continuous_torque_Nm / (ratio * eta))
    omega = min((v - r * tau / kt) / kt, motor.max_speed_rad_s, gearhead.max_input_speed_rad_s)
    return eta * tau * omega


def count_lower_bound(peak_motoring_power_W: float, motor: MotorSheet, gear: GearheadSheet) -> int:
    """Fewest units that can deliver a motion's peak motoring drive power, whatever the
    transmission (the power a unit can give does not depend on it)."""
    return max(1, math.ceil(peak_motoring_power_W / unit_output_power(motor, gear) - 1e-12))


def best_rho(
    f: np.ndarray,
    v: np.ndarray,
    motor: MotorSheet,
    gear: GearheadSheet,
    count: int,
    *,
    rho_range: tuple[float, float],
    samples: int = 2001,
) -> tuple[float, float]:
    """The final transmission rho (log grid over ``rho_range``) with the largest smallest
    margin of a motion (f, v) under ``count`` units, and that margin."""
    best = (float("nan"), -float("inf"))
    for rho in np.geomspace(*rho_range, samples):
        lim = MotorDrive(motor, gear, count, float(rho)).limits()
        m = min(lim.margins(f, v).values())
        if m > best[1]:
            best = (float(rho), m)
    return best
