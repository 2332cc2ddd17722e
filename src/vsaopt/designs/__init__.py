"""Designs registered by name (vsaopt.designs.base: the protocol)."""

from __future__ import annotations

from vsaopt.designs.antagonistic import Antagonistic
from vsaopt.designs.base import ClosedForm, Design, Drive, SegmentDrives
from vsaopt.designs.serial import Serial

#: Every design, by name, in the order results list them.
DESIGNS: dict[str, Design] = {d.name: d for d in (Antagonistic(), Serial())}
DESIGN_NAMES = tuple(DESIGNS)


def get_design(design: str | Design) -> Design:
    """The design registered as ``design`` (a name or a design object)."""
    if not isinstance(design, str):
        return design
    try:
        return DESIGNS[design]
    except KeyError:
        raise ValueError(f"design must be one of {', '.join(DESIGNS)}, got {design!r}") from None


__all__ = [
    "DESIGNS",
    "DESIGN_NAMES",
    "ClosedForm",
    "Design",
    "Drive",
    "SegmentDrives",
    "get_design",
]
