"""Designs registered by name (vsaopt.physics.designs.base: the protocol).

A design is one module here plus its registration: the paper's ``antagonistic`` and
``serial`` setups, and the references ``rigid`` (no spring) and ``sea`` (one linear spring
of fixed stiffness). ``register`` adds one at run time (a user's or a test's design).
"""

from __future__ import annotations

from vsaopt.physics.designs.antagonistic import Antagonistic
from vsaopt.physics.designs.base import ClosedForm, Design, Drive, SegmentDrives
from vsaopt.physics.designs.rigid import Rigid
from vsaopt.physics.designs.sea import Sea
from vsaopt.physics.designs.serial import Serial

#: Every design, by name, in the order results list them.
DESIGNS: dict[str, Design] = {}
#: The paper's two designs (Table III; its readings and its springs are theirs).
PAPER_DESIGNS = ("antagonistic", "serial")


def register(design: Design) -> Design:
    """Add ``design`` under its ``name`` (ValueError if the name is taken or not a plain
    name); returns it."""
    name = getattr(design, "name", None)
    if not (isinstance(name, str) and name.replace("-", "").replace("_", "").isalnum()):
        raise ValueError(f"a design's name must be a plain name, got {name!r}")
    if name in DESIGNS:
        raise ValueError(f"design {name!r} is registered already")
    DESIGNS[name] = design
    return design


def unregister(name: str) -> None:
    """Remove the design registered as ``name`` (KeyError if none)."""
    del DESIGNS[name]


def design_names() -> tuple[str, ...]:
    """The registered designs' names, in registration order."""
    return tuple(DESIGNS)


def get_design(design: str | Design) -> Design:
    """The design registered as ``design`` (a name or a design object)."""
    if not isinstance(design, str):
        return design
    try:
        return DESIGNS[design]
    except KeyError:
        raise ValueError(f"design must be one of {', '.join(DESIGNS)}, got {design!r}") from None


def has_springs(design: str | Design) -> bool:
    """Whether the design has compression springs to check (antagonistic, serial)."""
    return bool(get_design(design).compression_keys)


def has_device(design: str | Design) -> bool:
    """Whether the design has a device model for the device-limited throw (its drives'
    kinds and springs' compressions, vsaopt.ocp.device)."""
    return hasattr(get_design(design), "device_drives")


def uses_stiffness(design: str | Design) -> bool:
    """Whether a task's stiffness profile acts on the design (False: rigid, sea)."""
    return getattr(get_design(design), "uses_stiffness", True)


for _d in (Rigid(), Sea(), Antagonistic(), Serial()):
    register(_d)

#: The paper's designs (kept for the studies of the paper's two setups).
DESIGN_NAMES = PAPER_DESIGNS

__all__ = [
    "DESIGNS",
    "DESIGN_NAMES",
    "PAPER_DESIGNS",
    "ClosedForm",
    "Design",
    "Drive",
    "SegmentDrives",
    "design_names",
    "get_design",
    "has_springs",
    "register",
    "unregister",
    "uses_stiffness",
]
