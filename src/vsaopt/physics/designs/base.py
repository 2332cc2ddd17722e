"""The design protocol: what each actuator design gives the closed form and the OCP.

A design (vsaopt.physics.designs.antagonistic, vsaopt.physics.designs.serial) holds the paper's
relations
of one setup, written once for numpy and CasADi SX: its drives' positions and forces along
a motion (the closed form, Section III), the exact work of a jump of each drive, the
energy held in its springs, the springs' compressions and forces (for range and
realizability checks), and its drives on one OCP mesh segment. The closed-form evaluation
(vsaopt.closed_form.evaluate) and the OCP (vsaopt.ocp) are generic above it: neither compares design
names.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from vsaopt.physics.model import Model


@dataclass(frozen=True)
class Drive:
    """One drive along the closed form's nodes, shape (n,) each.

    ``position`` [m or rad], ``force`` [N or Nm]; ``exact_jump(lo, hi)`` is the exact work
    [J] of the jumps from nodes ``lo`` to ``hi`` (index arrays), or None when the position
    cannot jump (its jumps do no work under any convention).
    """

    position: np.ndarray
    force: np.ndarray
    exact_jump: Callable[[np.ndarray, np.ndarray], np.ndarray] | None


@dataclass(frozen=True)
class ClosedForm:
    """A design's drives along a motion (closed form) and what the evaluation reports.

    ``drives``: name -> Drive; ``extras``: second work terms added to the named drive;
    ``histories``: extra time histories (ordered); ``spring_energy``: the energy the model
    holds in its springs [J], shape (n,); ``springs``: range-report name -> (compression
    [m], force [N]) arrays.
    """

    drives: dict[str, Drive]
    extras: dict[str, Drive]
    histories: dict[str, np.ndarray]
    spring_energy: np.ndarray
    springs: dict[str, tuple[np.ndarray, np.ndarray]]


@dataclass
class SegmentDrives:
    """One OCP segment's drives {name: (position, force)} and second work terms {name:
    (position, force)} of the same drives."""

    drives: dict
    extras: dict = field(default_factory=dict)


def at(v, i: int):
    """Element i (0 or -1) of a CasADi column (CasADi is loaded here, not by the designs:
    the settings name them without a solver)."""
    from vsaopt.core.fast_sx import vec

    return vec(v)[i]


class Design(Protocol):
    """What a design gives the closed form and the OCP (see the module docstring)."""

    name: str
    drive_names: tuple[str, ...]
    #: names of the totals the design adds, in the order they are reported
    total_keys: tuple[str, ...]
    #: history key of each drive's position
    position_keys: dict[str, str]
    #: history key of each drive's force
    force_keys: dict[str, str]
    #: history key of the preload, or None (the antagonistic pair has none)
    preload_key: str | None
    #: compression histories of its springs (OCP histories), for figures
    compression_keys: tuple[str, ...]
    #: whether the serial drive form (Model.serial_drive) applies to it
    has_drive_forms: bool
    #: OCP scaling of (jump works, power slacks)
    ocp_scales: tuple[float, float]
    #: the two drives whose works can cancel (antagonistic), or None
    opposed_drives: tuple[str, str] | None

    def closed_form(self, th, al, k, j, model: Model) -> ClosedForm: ...

    def spring_tracks(self, history: dict, law: Any, pulley_radius: float | None) -> dict: ...

    def torque_moves_drives(self, model: Model) -> bool: ...

    def ocp_drives(
        self, nlp: Any, sd: dict, si: int, th, al, k, kg, spec: Any, model: Model, out: Callable
    ) -> SegmentDrives: ...

    def ocp_exact_jump(self, name: str, left: dict, right: dict, model: Model): ...

    def ocp_spring_energy(self, sx: dict, i: int, model: Model): ...


class SingleDrive:
    """What a design of one drive at the joint shares (rigid, sea): the drive ``drive`` at
    the history keys theta_drive / torque, no compression spring to track, no drive forms,
    and a stiffness profile that does not act on it."""

    drive_names = ("drive",)
    total_keys = (
        "step_work_J",
        "stored_energy_end_J",
        "spring_energy_change_J",
        "energy_identity_residual_J",
    )
    position_keys = {"drive": "theta_drive"}
    force_keys = {"drive": "torque"}
    preload_key = None
    compression_keys = ()
    has_drive_forms = False
    ocp_scales = (1e2, 1e1)
    opposed_drives = None
    #: the stiffness profile does not act on it (its stiffness, if any, is its own)
    uses_stiffness = False

    def spring_tracks(self, history: dict, law: Any, pulley_radius: float | None) -> dict:
        """No compression spring."""
        return {}
