"""[device]: the device-limited throw's settings (problem kind ``device-limited-throw``)."""

from __future__ import annotations

from dataclasses import dataclass

from vsaopt.core.errors import InputError
from vsaopt.core.fields import check_section, choice, custom, integer, is_number, number

#: Catalogue sizes (vsaopt.physics.motors.MOTOR_CATALOGUE).
MOTOR_SIZES = ("small", "medium", "large")
FRACTIONS_MAX = 8


def _fractions_ok(v) -> bool:
    return (
        isinstance(v, list | tuple)
        and 1 <= len(v) <= FRACTIONS_MAX
        and all(is_number(x, 0.0, 1.0) for x in v)
        and list(v) == sorted(set(v))
    )


@dataclass(frozen=True)
class DeviceParams:
    """The device budget, its motor, the joint range and the solver's mesh and starts."""

    motor: str = choice("medium", MOTOR_SIZES, "catalogue size of every drive's motor + gearhead")
    motor_mass_kg: float = number(
        3.4, "budget of motor + gearhead mass per design", hi=100.0, unit="kg"
    )
    spring_mass_kg: float = number(0.3, "budget of spring mass per design", hi=20.0, unit="kg")
    current_factor: float = number(
        3.0, "current limit as a multiple of the nominal current", hi=20.0
    )
    regen_efficiency: float = number(
        0.0, "share of braking power returned to the supply", hi=1.0, strict=False, unit="-"
    )
    capstan_min_m: float = number(
        0.004, "smallest capstan radius of a linear drive", hi=1.0, unit="m"
    )
    capstan_max_m: float = number(
        0.05, "largest capstan radius of a linear drive", hi=1.0, unit="m"
    )
    theta_start_rad: float = number(
        0.3,
        "joint angle at the start (the flexed end of the range)",
        hi=3.2,
        strict=False,
        unit="rad",
    )
    theta_max_rad: float = number(2.5, "extended end of the joint range", hi=3.2, unit="rad")
    nodes_push: int = integer(40, 10, 400, "trapezoidal intervals of the push (until the release)")
    nodes_brake: int = integer(30, 10, 400, "trapezoidal intervals of the braking")
    starts: int = integer(
        3,
        1,
        20,
        "starts of the chosen device's OCP: 0 the nominal guess, the others drawn by a "
        "seeded generator (the same on every machine); the relaxed OCP the first 2",
    )
    rms_cycle_s: float = number(
        1.0,
        "duty cycle of the throw: the continuous current and torque limits on its RMS",
        hi=100.0,
        unit="s",
    )
    gear_ratios: str = choice(
        "catalogue",
        ("catalogue", "continuous"),
        "gear ratios: the family's sold reductions next to the continuous optimum, each solved "
        "(catalogue), or the continuous optimum itself",
    )
    refinements: int = integer(
        1, 0, 3, "refinements (narrower signs or twice the intervals) until an optimum re-simulates"
    )
    target_fractions: tuple[float, ...] = custom(
        (0.5, 0.75, 0.9),
        f"an increasing list of 1 to {FRACTIONS_MAX} numbers in (0, 1]",
        _fractions_ok,
        "min_energy's release speeds, as shares of the slowest design's largest",
        to_toml=list,
        from_toml=lambda v: tuple(float(x) for x in v),
    )
    limit_margin: float = number(
        0.05,
        "share of each limit (motor, spring range) the OCP keeps free at its nodes",
        hi=0.5,
        strict=False,
    )

    def __post_init__(self) -> None:
        check_section(self, "device")
        if not self.capstan_min_m < self.capstan_max_m:
            raise InputError("device.capstan_min_m must be below device.capstan_max_m")
        if not self.theta_start_rad < self.theta_max_rad:
            raise InputError("device.theta_start_rad must be below device.theta_max_rad")
