"""A series elastic actuator of fixed stiffness, a reference design (not in the paper).

One drive turns the input side theta_in of one linear torsional spring of stiffness
k_s [Nm/rad] (``[sea] stiffness``), whose output side is the joint: T = k_s (theta_in -
theta), T = J theta_dd (eqs. (10), (12) with a constant k_tors). The drive's power is
T theta_in_d, so its input work is the link work plus the spring's energy change
(T_f^2 - T_0^2) / (2 k_s); a torque jump (the release) moves theta_in and does the exact
work (T+^2 - T-^2) / (2 k_s). The stiffness profile of a task does not act on it: its
stiffness is its own (reported as ``stiffness_Nm_per_rad``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from vsaopt.physics.actuators import serial as ser
from vsaopt.physics.designs.base import ClosedForm, Drive, SegmentDrives, SingleDrive, at
from vsaopt.physics.model import Model


class Sea(SingleDrive):
    """One drive in series with one linear spring of fixed stiffness."""

    name = "sea"

    @staticmethod
    def stiffness(model: Model) -> float:
        """The spring's stiffness k_s [Nm/rad]."""
        return model.sea.stiffness

    def closed_form(self, th, al, k, j, model: Model) -> ClosedForm:
        """theta_in = theta + T/k_s (eq. (10)), torque (12), spring energy T^2/(2 k_s)."""
        ks = self.stiffness(model)
        torque = ser.drive_torque(al, j)
        th_in = ser.input_angle(th, torque, ks)

        def exact(lo, hi):
            return ser.deflection_energy(torque[hi], ks) - ser.deflection_energy(torque[lo], ks)

        return ClosedForm(
            drives={"drive": Drive(th_in, torque, exact)},
            extras={},
            histories={"torque": torque, "theta_drive": th_in},
            spring_energy=ser.deflection_energy(torque, ks),
            springs={},
        )

    def torque_moves_drives(self, model: Model) -> bool:
        """A torque jump moves theta_in = theta + T/k_s."""
        return True

    def ocp_drives(
        self, nlp: Any, sd: dict, si: int, th, al, k, kg, spec: Any, model: Model, out: Callable
    ) -> SegmentDrives:
        """The drive at theta_in = theta + T/k_s with torque J theta_dd on one segment."""
        torque = ser.drive_torque(al, sd["J"])
        out("torque", torque)
        th_in = ser.input_angle(th, torque, self.stiffness(model))  # eq. (10)
        return SegmentDrives({"drive": (th_in, torque)})

    def ocp_exact_jump(self, name: str, left: dict, right: dict, model: Model):
        """(T+^2 - T-^2) / (2 k_s) across a duplicated node [J]."""
        ks = self.stiffness(model)
        t_lo, t_hi = at(left["drives"]["drive"][1], -1), at(right["drives"]["drive"][1], 0)
        return ser.deflection_energy(t_hi, ks) - ser.deflection_energy(t_lo, ks)

    # the device OCP (vsaopt.ocp.device) ----------------------------------------------
    device_drives = {"drive": "rotary"}
    #: realised as a preloaded push-pull pair of cylindrical springs on a pulley
    #: (k_s = 2 r^2 k_spring), whose geometry the device OCP chooses
    device_springs = "linear-pair"

    def device_compressions(self, p: dict, theta, springs: Any, r: float) -> tuple:
        """Both springs at their fixed preload plus/minus r (theta_in - theta)."""
        d = r * (p["drive"] - theta)
        return springs.preload + d, springs.preload - d

    def device_positions(self, theta, compression, springs: Any, r: float) -> dict:
        """No deflection (the preload is the springs' own)."""
        return {"drive": theta}

    def ocp_spring_energy(self, sx: dict, i: int, model: Model):
        """T^2 / (2 k_s) at point i (0 or -1) of a segment [J]."""
        return ser.deflection_energy(at(sx["drives"]["drive"][1], i), self.stiffness(model))
