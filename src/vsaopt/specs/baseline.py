"""What a baseline run needs (the specification of Table III's run) and the body its
stiffness is identified with; no solver, so that vsaopt.config can read the defaults."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

from vsaopt.core.params import TABLE_III_ENERGY
from vsaopt.physics.model import Model
from vsaopt.tasks.throw import ThrowParams


@dataclass(frozen=True)
class BaselineSpec:
    """What a baseline run needs; ``calibrate`` is a design name or None."""

    model: Model = field(default_factory=Model)
    #: the designs evaluated (vsaopt.physics.designs), in order
    designs: tuple[str, ...] = ("antagonistic", "serial")
    throw: ThrowParams = field(default_factory=ThrowParams)
    calibrate: str | None = "serial"
    calibration_target_J: float = TABLE_III_ENERGY["serial"]
    calibration_quantity: str = "energy_J"
    trajectory_csv: Path | None = None
    csv_half_window: int = 3
    grid_points: int = 4001
    readings: bool = False


def identification_body(throw: ThrowParams, model: Model):
    """The body whose inertia turns the motion into torque for the identification (eq. 12).

    With ``throw.reference_ball_mass`` the motion and its stiffness profile are those of the
    reference ball (held, e.g. across a ball-mass sweep); otherwise the model's own body.
    """
    if throw.reference_ball_mass is None:
        return model.body
    return dataclasses.replace(model.body, m_ball=throw.reference_ball_mass)
