"""The rigid drive, a reference design (not in the paper): one drive moves the joint through
a lossless, stiff transmission.

Its drive position is the joint angle and its force the joint torque T = J theta_dd
(eq. (12) without a spring), so its input work is the link work: no energy is stored, a
stiffness profile has no effect, and no jump of the torque does work. It is the reference
that tells whether compliance pays at all (Braun et al. 2012; Haddadin et al. 2011).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from vsaopt.physics.actuators import serial as ser
from vsaopt.physics.designs.base import ClosedForm, Drive, SegmentDrives, SingleDrive, at
from vsaopt.physics.model import Model


class Rigid(SingleDrive):
    """One drive at the joint, no spring."""

    name = "rigid"

    def closed_form(self, th, al, k, j, model: Model) -> ClosedForm:
        """Drive at theta with torque J theta_dd (eq. (12)); nothing stored."""
        torque = ser.drive_torque(al, j)
        return ClosedForm(
            drives={"drive": Drive(th, torque, None)},
            extras={},
            histories={"torque": torque, "theta_drive": th},
            spring_energy=0.0 * th,
            springs={},
        )

    def torque_moves_drives(self, model: Model) -> bool:
        """The drive is the joint: a torque jump moves nothing."""
        return False

    def ocp_drives(
        self, nlp: Any, sd: dict, si: int, th, al, k, kg, spec: Any, model: Model, out: Callable
    ) -> SegmentDrives:
        """The drive at theta with torque J theta_dd on one segment."""
        torque = ser.drive_torque(al, sd["J"])
        out("torque", torque)
        return SegmentDrives({"drive": (th, torque)})

    def ocp_exact_jump(self, name: str, left: dict, right: dict, model: Model):
        """The joint angle is continuous: no jump work [J]."""
        return 0.0 * at(left["th"], -1)

    # the device OCP (vsaopt.ocp.device) ----------------------------------------------
    #: the drive is the joint
    device_drives = {"drive": "joint"}
    device_springs = None

    def device_compressions(self, p: dict, theta, springs: Any, r: float) -> tuple:
        """No spring."""
        return ()

    def device_positions(self, theta, compression, springs: Any, r: float) -> dict:
        """The drive is the joint: no state of its own."""
        return {}

    def ocp_spring_energy(self, sx: dict, i: int, model: Model):
        """No spring: zero [J]."""
        return 0.0 * at(sx["th"], i)
