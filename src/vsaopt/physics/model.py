"""The model both evaluations share: body, actuator geometry, spring law and the named
choices of how energy is counted (step work, serial drive form). Bottom layer: it holds no
motion and no solver; the closed form (vsaopt.closed_form.evaluate) and the OCP (vsaopt.ocp) build
on it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from vsaopt.core.energy import check_step_convention
from vsaopt.core.params import ActuatorParams, BodyParams, SeaParams
from vsaopt.physics.spring import SpringLaw, paper_law

#: Power forms of the serial output drive: T*theta_out_d (eq. (24), the paper's) or
#: T*theta_in_d (eq. (10)'s input angle).
SERIAL_DRIVES = ("output", "input")


@dataclass(frozen=True)
class Model:
    """Everything an evaluation needs besides the motion and the stiffness."""

    body: BodyParams = field(default_factory=BodyParams)
    actuator: ActuatorParams = field(default_factory=ActuatorParams)
    law: SpringLaw = field(default_factory=paper_law)
    tuning_work_convention: str = "exact"
    serial_drive: str = "output"
    sea: SeaParams = field(default_factory=SeaParams)

    def __post_init__(self) -> None:
        check_step_convention(self.tuning_work_convention)
        if self.serial_drive not in SERIAL_DRIVES:
            raise ValueError(f"serial_drive must be one of {', '.join(SERIAL_DRIVES)}")
