"""The task protocol: the motion a design must carry and what it is judged against.

A task gives the motion (imposed samples, or None where an OCP frees it), its events (the
ball's release, or none), the inertia schedule (J before and after the release), the window
[t_start, t_end], the stiffness profile a user imposed (or None where the study identifies
or optimises one), and its references: the published numbers it is compared with. The
paper's numbers (Tables I and III) belong to the paper's throw (vsaopt.tasks.throw) only.
"""

from __future__ import annotations

from typing import Protocol

from vsaopt.core.params import BodyParams
from vsaopt.physics.stiffness import StiffnessProfile
from vsaopt.physics.trajectory import Trajectory


class Task(Protocol):
    """What a study asks of a task (see the module docstring)."""

    kind: str

    def trajectory(self, body: BodyParams) -> Trajectory: ...

    def inertia(self, body: BodyParams) -> dict[str, float]: ...

    def profile(self, traj: Trajectory) -> StiffnessProfile | None: ...

    def references(self) -> dict: ...

    def to_dict(self, body: BodyParams, traj: Trajectory) -> dict: ...
