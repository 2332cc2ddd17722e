"""The paper's readings as options of the composed problem (the ``[reading]`` table).

Where the paper is ambiguous or inconsistent (docs/model.md, "Where the paper is ambiguous"),
the composed faces take the springs' mechanics by default; a reading implements the paper as
published instead, so that the paper's own numbers (Table III) come out of the composed path:

* ``serial_preload``: ``tangent`` (default) sets the preload x so that the springs' torque
  2 r^2 F'(x) (theta_in - theta) gives the stiffness k; ``secant`` takes eq. (19), x with
  k / (2 r^2) = F(x) / x = k_rate x + k_offset, the tuning drive then pulling with
  F_tune = 2 F(x) (eq. (13)) and the springs' energy 2 U(x) (the paper's model; its springs'
  torque is then not k (theta_in - theta): the inconsistency, implemented as published);
* ``serial_power``: ``input`` (default) charges the output drive tau theta_in_d, the motor
  side's; ``output`` charges tau theta_out_d, eq. (24) with eq. (12) as printed (it does not
  pay for deflecting the springs; defined with the secant preload only, as the paper has it);
* ``step_work``: where a stiffness steps (or the torque, at a release) a drive jumps by dq at
  a fixed joint state; ``exact`` (default) counts the work along the jump (the spring's energy
  change, vsaopt.compose.phases), ``zoh-before`` / ``zoh-after`` the force before / after the
  jump times dq (a sampled simulator differentiating the preload), ``trapezoid`` their mean,
  ``ignore`` nothing (vsaopt.core.energy.jump_work).
"""

from __future__ import annotations

from dataclasses import dataclass

from vsaopt.core.energy import jump_work
from vsaopt.core.errors import InputError

SERIAL_PRELOADS = ("tangent", "secant")
SERIAL_POWERS = ("input", "output")


@dataclass(frozen=True)
class Reading:
    """How the composed faces read the paper (module docstring); the defaults are mechanics."""

    serial_preload: str = "tangent"
    serial_power: str = "input"
    step_work: str = "exact"

    @property
    def papers_serial(self) -> bool:
        """Whether the serial design follows the paper's eqs. (13), (19) (and maybe (24))."""
        return self.serial_preload == "secant"


def drive_jump_works(reading: Reading, m, exact: list, left, right) -> list:
    """Each drive's work at each jump under the reading's step-work convention: the exact works
    ``exact`` (in the drives' order), or the force before / after times the jump dq; ``m`` a
    PairMotion (vsaopt.compose.paper_designs) or one DriveMotion."""
    if reading.step_work == "exact":
        return exact
    drives = m.drives.values() if hasattr(m, "drives") else [m]  # one drive: its DriveMotion
    out = []
    for d, ex in zip(drives, exact, strict=True):
        dq = d.q[right] - d.q[left]
        out.append(jump_work(reading.step_work, d.tau_o[left], d.tau_o[right], dq, ex))
    return out


def check_reading(reading: Reading, raw: dict, designs, dec, device, task, where: str) -> None:
    """Refuse, in one line naming it, a reading that takes no effect or is not defined."""

    def no_effect(key: str, why: str) -> None:
        if key in raw:
            raise InputError(f"{where}: reading.{key} has no effect: {why}")

    if "serial" not in designs:
        for key in ("serial_preload", "serial_power"):
            no_effect(key, "serial is not among the designs")
    if reading.serial_power == "output" and not reading.papers_serial:
        raise InputError(
            f"{where}: reading.serial_power = 'output' (eq. (24)) is the paper's reading: "
            "expected reading.serial_preload = 'secant' with it"
        )
    if reading.papers_serial and "serial" in designs and device.train is not None:
        raise InputError(
            f"{where}: reading.serial_preload = 'secant' runs on ideal drives (the paper's "
            "model): expected device.motor = 'ideal' with it"
        )
    steps = (
        dec.stiffness_steps_s is not None
        or getattr(task, "breaks", None) is not None
        or getattr(task, "torque_steps", False)
    )
    if not steps:
        no_effect("step_work", "nothing jumps (no stiffness step, no release)")
