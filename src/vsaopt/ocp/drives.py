"""The designs' drives on one mesh segment, as CasADi SX (vsaopt.physics.designs holds them).

A *drive* is (position, force) at the segment's collocation points: its power is
force * rate of the position's interpolant (vsaopt.ocp.works). Each design object gives
its drives on a segment (``ocp_drives``), the exact work of a jump across a duplicated
node (``ocp_exact_jump``) and its springs' energy (``ocp_spring_energy``); this module
adds what is design-independent.
"""

from __future__ import annotations

from vsaopt.physics.designs.base import SegmentDrives, at

__all__ = ["SegmentDrives", "torque_jump"]


def torque_jump(left_sd: dict, right_sd: dict) -> tuple:
    """(J- a-, J+ a+) at the duplicated node between two segments."""
    t_l = left_sd["J"] * at(left_sd["sx"]["al"], -1)
    t_r = right_sd["J"] * at(right_sd["sx"]["al"], 0)
    return t_l, t_r
